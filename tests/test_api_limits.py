"""Options that look valid but asked for unbounded work or crashed (issue 12, item 4)."""

from __future__ import annotations

from pathlib import Path

import pytest

import workbench
from workbench.planners import PLANNERS
from workbench.points_api import plan_points
from workbench.scene import load_point_scene, load_scene

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def demo():
    return load_scene(ROOT / "scenes" / "demo.json")


@pytest.mark.parametrize("planner", sorted(PLANNERS))
def test_a_tiny_time_limit_ends_with_timeout_in_the_arm(demo, planner):
    result = workbench.plan(demo, planner=planner, seed=1, time_limit_s=1e-9)
    assert result.status == "timeout"
    assert result.path.shape == (0, 6)


@pytest.mark.parametrize("planner", sorted(PLANNERS))
def test_a_tiny_time_limit_ends_with_timeout_in_point_spaces(planner):
    scene = load_point_scene(ROOT / "scenes" / "points" / "table1-2d.json")
    assert plan_points(scene, planner=planner, seed=1, time_limit_s=1e-9).status == "timeout"


@pytest.mark.parametrize(
    ("key", "value"), [("resolution", 1e-9), ("resolution", 5.0), ("voxel", 1e-9)]
)
def test_arm_pipeline_options_out_of_range_are_refused_naming_them(demo, key, value):
    with pytest.raises(ValueError, match=rf"option {key}=.*out of range"):
        workbench.plan(demo, seed=1, **{key: value})


def test_point_resolution_below_the_minimum_is_refused():
    scene = load_point_scene(ROOT / "scenes" / "points" / "table1-2d.json")
    with pytest.raises(
        ValueError, match=r"option resolution=1e-09 is out of range: allowed \[0.01"
    ):
        plan_points(scene, seed=1, resolution=1e-9)


@pytest.mark.parametrize("seed", [-5, 1.5, True])
def test_a_bad_seed_is_refused_naming_seed(demo, seed):
    with pytest.raises(ValueError, match="seed: must be an integer >= 0"):
        workbench.plan(demo, seed=seed)
