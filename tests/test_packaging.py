"""The distribution: its name, version, license and the data files it ships (the wheel itself
is built, installed and run outside the checkout by `.ci/wheel-check`)."""

from __future__ import annotations

import importlib.metadata
from pathlib import Path

import pytest

import workbench
from workbench.cli import main
from workbench.resources import asset_path, scene_path
from workbench.robot.ur3 import SRDF_PATH, URDF_PATH

ROOT = Path(__file__).resolve().parents[1]


def test_version_option_prints_the_installed_distributions_version(capsys):
    with pytest.raises(SystemExit) as exit_info:
        main(["--version"])
    assert exit_info.value.code == 0
    out = capsys.readouterr().out
    assert out.split()[:2] == ["workbench", importlib.metadata.version("vsirrt-workbench")]
    assert workbench.__version__ == importlib.metadata.version("vsirrt-workbench")


def test_license_is_an_spdx_expression():
    meta = importlib.metadata.metadata("vsirrt-workbench")
    assert meta["License-Expression"] == "BSD-3-Clause"


def test_robot_model_files_are_found_through_the_package_resources():
    assert URDF_PATH == asset_path("ur3", "ur3.urdf") and URDF_PATH.is_file()
    assert SRDF_PATH == asset_path("ur3", "ur3.srdf") and SRDF_PATH.is_file()
    # in this (editable) install the package's assets are the repository's top-level folder
    assert URDF_PATH.read_bytes() == (ROOT / "assets" / "ur3" / "ur3.urdf").read_bytes()


def test_demo_and_point_scenes_are_found_through_the_package_resources():
    for parts in (("demo.json",), ("points", "table1-2d.json"), ("points", "table1-3d.json")):
        assert scene_path(*parts).read_bytes() == ROOT.joinpath("scenes", *parts).read_bytes()


def test_benchmark_versions_record_this_package():
    from workbench.bench.common import package_versions

    assert package_versions()["workbench"] == workbench.__version__
