"""`workbench bench planning`: its `--param` groups reach the problems and the planners."""

import json

import pytest

from workbench.cli import main


def test_endpoint_and_irrt_params_are_used_and_recorded(tmp_path):
    argv = ["bench", "planning", "--runs", "2", "--out", str(tmp_path)]
    argv += ["--param", "endpoint_tries=1", "--param", "gamma=0.6", "--param", "bspline=false"]
    assert main(argv) == 0
    doc = json.loads((tmp_path / "results.json").read_text())
    assert doc["params"]["endpoint_params"] == {"endpoint_tries": 1}
    assert doc["params"]["irrt_params"] == {"gamma": 0.6}
    assert doc["params"]["smoothing_params"]["bspline"] is False
    assert [r["planner"] for r in doc["rows"]][0] == "irrt"


@pytest.mark.parametrize(
    "param, named",
    [
        ("endpoint_tries=0", "endpoint_tries"),
        ("speed_factor=2", "speed_factor"),
        ("gamma=2", "gamma"),
    ],
)
def test_bad_or_unsupported_params_exit_2_naming_them(param, named, tmp_path, capsys):
    assert main(["bench", "planning", "--runs", "1", "--out", str(tmp_path), "--param", param]) == 2
    assert named in capsys.readouterr().err
    assert not (tmp_path / "results.json").exists()


@pytest.mark.parametrize("bench", ["harvest", "servo"])
def test_benches_without_params_refuse_them(bench, tmp_path, capsys):
    assert (
        main(["bench", bench, "--runs", "1", "--out", str(tmp_path), "--param", "gamma=0.4"]) == 2
    )
    assert "--param" in capsys.readouterr().err
