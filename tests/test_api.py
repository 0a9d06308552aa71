"""The headless API `workbench.plan` on UR3 scenes: contract, determinism, failures as status."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import workbench
from workbench.api import joint_path_cost
from workbench.cli import main
from workbench.robot import CAMERA
from workbench.scene import load_scene

ROOT = Path(__file__).resolve().parents[1]
DEMO = ROOT / "scenes" / "demo.json"


@pytest.fixture(scope="module")
def demo():
    return load_scene(DEMO)


@pytest.fixture(scope="module")
def result(demo):
    return workbench.plan(demo, planner="irrt", seed=1)


def test_plan_succeeds_from_the_start_to_x_end(demo, result):
    assert result.status == "success"
    np.testing.assert_array_equal(result.smoothed_path[0], demo.robot.start)
    np.testing.assert_allclose(result.smoothed_path[-1], result.goal, atol=1e-12)
    np.testing.assert_allclose(
        result.world.robot.frame_pose(result.goal, CAMERA), result.endpoint.oMcam, atol=1e-9
    )


def test_every_row_and_segment_of_every_path_is_collision_free(result):
    world = result.world
    for path in (result.path, result.shortcut_path, result.smoothed_path):
        assert all(world.is_motion_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True))


def test_smoothed_rows_are_within_the_collision_resolution(result):
    # "straight segments between consecutive rows are what the robot executes"
    steps = np.abs(np.diff(result.smoothed_path, axis=0)).max(axis=1)
    assert steps.max() <= result.world.resolution + 1e-12


def test_costs_never_rise_through_shortcut_and_smoothing(result):
    s = result.stats
    assert s["shortcut_path_cost_rad"] <= s["raw_path_cost_rad"] + 1e-9
    assert s["path_cost_rad"] <= s["shortcut_path_cost_rad"] + 1e-9
    assert s["path_cost_rad"] == pytest.approx(joint_path_cost(result.smoothed_path))


def test_joint_path_cost_is_the_sum_of_absolute_joint_changes():
    path = np.array([[0.0, 0.0], [1.0, -2.0], [0.5, -2.0]])
    assert joint_path_cost(path) == pytest.approx(1 + 2 + 0.5)


def test_same_seed_gives_the_same_result_bit_for_bit(demo, result):
    again = workbench.plan(demo, planner="irrt", seed=1)
    assert np.array_equal(again.smoothed_path, result.smoothed_path)
    assert np.array_equal(again.raw.tree.nodes, result.raw.tree.nodes)


def test_result_json_has_the_interface_fields(result):
    doc = json.loads(result.to_json_text())
    assert doc["format"] == "vsirrt-result/1"
    for key in (
        "status",
        "planner",
        "seed",
        "params",
        "start",
        "goal",
        "path",
        "shortcut_path",
        "smoothed_path",
        "stats",
    ):
        assert key in doc
    for key in (
        "planning_time_s",
        "smoothing_time_s",
        "iterations",
        "samples",
        "tree_nodes",
        "collision_checks",
        "collided_samples",
        "density_rejected",
        "raw_path_cost_rad",
        "path_cost_rad",
        "smoothing_fell_back",
    ):
        assert key in doc["stats"]
    assert len(doc["start"]) == 6 and all(len(row) == 6 for row in doc["smoothed_path"])


def test_bad_option_raises_value_error_naming_it(demo):
    with pytest.raises(ValueError, match="gamma"):
        workbench.plan(demo, gamma=1.5)


def test_fruit_out_of_reach_is_a_status(demo):
    far = demo.with_target((1.2, 0.0, 0.4))
    out = workbench.plan(far, seed=1, max_attempts=20)
    assert out.status == "goal_unreachable"
    assert out.smoothed_path.shape == (0, 6)


def test_start_in_collision_is_a_status(demo):
    from dataclasses import replace

    folded = replace(demo, robot=replace(demo.robot, start=(0.0, -1.5708, 2.9, -1.5708, 0.0, 0.0)))
    out = workbench.plan(folded, seed=1)
    assert out.status == "start_in_collision"


def test_cli_plan_prints_a_summary_and_exits_0(capsys):
    assert main(["plan", str(DEMO), "--planner", "irrt", "--seed", "2"]) == 0
    assert "status: success" in capsys.readouterr().out


def test_cli_plan_json_to_stdout(capsys):
    assert main(["plan", str(DEMO), "--planner", "rrt-connect", "--json", "-"]) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["planner"] == "rrt-connect" and doc["status"] == "success"


@pytest.mark.parametrize("param", ["gamma=2", "nonsense=1", "gamma"])
def test_cli_plan_bad_param_exits_2_with_one_line(param, capsys):
    assert main(["plan", str(DEMO), "--param", param]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and err.startswith("workbench plan:")


def test_cli_plan_does_not_import_the_server_stack():
    code = (
        "import sys; from workbench.cli import main; "
        f"rc = main(['plan', {str(DEMO)!r}, '--json', '-']); "
        "assert 'viser' not in sys.modules, 'viser imported'; sys.exit(rc)"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert done.returncode == 0, done.stderr


def test_top_level_names_stay_the_functions_after_their_modules_load():
    import workbench.picking  # noqa: F401 - importing the package must not shadow the function

    assert callable(workbench.plan) and callable(workbench.pick)
    assert workbench.pick.__module__ == "workbench.picking.run"


def test_cli_plan_valid_params_of_every_group_are_typed_and_used(capsys):
    argv = ["plan", str(DEMO), "--json", "-", "--param", "gamma=0.4", "--param", "lambda=1.5"]
    argv += [
        "--param",
        "bspline=off",
        "--param",
        "orientation=paper",
        "--param",
        "speed_factor=0.5",
    ]
    assert main(argv) == 0
    doc = json.loads(capsys.readouterr().out)
    assert doc["params"] == {
        "gamma": 0.4,
        "lambda": 1.5,
        "bspline": False,
        "orientation": "paper",
        "speed_factor": 0.5,
    }
