"""The picking run: error model, approach geometry, perception, and whole runs."""

import json
from pathlib import Path

import numpy as np
import pytest

from workbench.cli import main
from workbench.perceive import perceive
from workbench.picking import NO_ERRORS, ErrorModel, PickOptions, TrueArm, cartesian_approach, pick
from workbench.picking.run import servo_depth
from workbench.robot import CAMERA, TCP, TOOL0, UR3
from workbench.scene import load_scene
from workbench.scene.model import Camera

DEMO = Path(__file__).resolve().parents[1] / "scenes" / "demo.json"


@pytest.fixture(scope="module")
def demo():
    return load_scene(DEMO)


def test_true_arm_applies_the_joint_and_hand_eye_errors():
    robot = UR3()
    errors = ErrorModel().sample(np.random.default_rng(0))
    arm = TrueArm(robot, errors)
    q = np.array([0.2, -1.2, 1.1, -1.0, -1.5, 0.3])
    np.testing.assert_allclose(arm.frame_pose(q, TCP), robot.frame_pose(q + errors.joint_bias, TCP))
    expected_cam = robot.frame_pose(q + errors.joint_bias, TOOL0) @ robot.tool0_M_camera
    np.testing.assert_allclose(arm.frame_pose(q, CAMERA), expected_cam @ errors.camera_offset)
    np.testing.assert_allclose(
        arm.frame_jacobian(q, CAMERA, local=True), robot.frame_jacobian(q, CAMERA, local=True)
    )


def test_error_model_samples_have_the_documented_spread():
    rng = np.random.default_rng(1)
    samples = [ErrorModel().sample(rng) for _ in range(4000)]
    bias = np.array([s.joint_bias for s in samples])
    offsets = np.array([s.camera_offset[:3, 3] for s in samples])
    assert np.std(bias) == pytest.approx(np.radians(0.3), rel=0.05)
    assert np.std(offsets) == pytest.approx(0.002, rel=0.05)
    for s in samples[:50]:
        R = s.camera_offset[:3, :3]
        np.testing.assert_allclose(R @ R.T, np.eye(3), atol=1e-12)


@pytest.mark.parametrize("field", ["joint_bias_deg", "hand_eye_translation_m"])
def test_negative_error_spread_is_refused(field):
    with pytest.raises(ValueError, match=field):
        ErrorModel(**{field: -1.0})


def test_servo_depth_is_where_the_fruit_just_fits_the_narrow_field_of_view():
    cam = Camera()  # 480 rows, fy 609: half the vertical field of view is atan(240 / 609)
    expected = 1.1 * 0.043 / np.sin(np.arctan2(240, 609))
    assert servo_depth(cam, 0.043) == pytest.approx(expected)


def test_cartesian_approach_ends_with_the_tcp_on_the_fruit_centre():
    robot = UR3()
    q = np.array([0.0, -1.57, 1.2, -1.2, -1.57, 0.0])
    oMcam = robot.frame_pose(q, CAMERA)
    fruit = oMcam[:3, 3] + 0.25 * oMcam[:3, 2] + np.array([0.01, -0.02, 0.0])
    d_bar = float(robot.camera_M_tcp[2, 3])
    path = cartesian_approach(robot, q, fruit, d_bar)
    assert path is not None
    np.testing.assert_allclose(robot.frame_pose(path[-1], TCP)[:3, 3], fruit, atol=1e-9)
    axis = robot.frame_pose(path[-1], CAMERA)[:3, 2]
    to_fruit = fruit - robot.frame_pose(path[-1], CAMERA)[:3, 3]
    np.testing.assert_allclose(axis, to_fruit / np.linalg.norm(to_fruit), atol=1e-9)
    steps = np.linalg.norm(np.diff([robot.frame_position(p, CAMERA) for p in path], axis=0), axis=1)
    assert steps.max() <= 0.0051


def test_perceived_fruit_centre_without_errors_is_within_a_millimetre(demo):
    robot = UR3()
    oMcam = robot.frame_pose(np.array(demo.robot.start), CAMERA)
    seen = perceive(demo, oMcam, oMcam, rng=None)
    assert seen.detection.found
    assert np.linalg.norm(seen.fruit_center - demo.target.center) < 1e-3
    assert len(seen.points_world) > 1000


@pytest.mark.parametrize("method", ["vs-irrt", "rrt-connect"])
def test_pick_without_errors_succeeds_within_tolerance(demo, method):
    out = pick(demo, method=method, seed=1, options=PickOptions(errors=NO_ERRORS))
    assert out.success, out.failure
    assert out.final_error_m < 0.01
    assert out.trajectory.shape[1] == 7 and np.all(np.diff(out.trajectory[:, 0]) >= 0)


def test_vs_irrt_servo_corrects_what_the_open_loop_approach_misses(demo):
    # A large joint encoder error: the open-loop estimate and approach are off; the camera
    # sees the truth, so the servo closes the gap. (A hand-eye *translation* error it cannot
    # correct: the TCP sits on the calibrated optical axis.)
    errors = ErrorModel(hand_eye_translation_m=0.0, hand_eye_rotation_deg=0.0, joint_bias_deg=1.0)
    options = PickOptions(errors=errors)
    closed = pick(demo, method="vs-irrt", seed=5, options=options)
    open_loop = pick(demo, method="irrt", seed=5, options=options)
    assert closed.estimate_error_m > 0.005
    assert closed.final_error_m is not None and open_loop.final_error_m is not None
    assert closed.final_error_m < open_loop.final_error_m


def test_target_the_camera_cannot_see_is_a_status_not_an_exception(demo):
    hidden = demo.with_target((-0.3, -0.3, 0.3))  # behind the arm
    out = pick(hidden, method="vs-irrt", seed=1)
    assert not out.success and out.failure == "fruit_lost_from_view"


def test_a_pick_that_never_planned_still_writes_every_result_field(demo):
    # interfaces.md: `pick` is the plan's result document plus the `pick` block, also when
    # the fruit is not seen from the start and no plan starts
    hidden = demo.with_target((-0.3, -0.3, 0.3))
    doc = pick(hidden, method="vs-irrt", seed=1, gamma=0.6).to_json()
    planned = pick(demo, method="vs-irrt", seed=1, gamma=0.6).to_json()
    assert set(doc) == set(planned)
    assert set(planned["stats"]) >= set(doc["stats"])
    assert doc["status"] == "goal_unreachable" and doc["pick"]["failure"] == "fruit_lost_from_view"
    assert doc["planner"] == "irrt" and doc["seed"] == 1 and doc["params"] == {"gamma": 0.6}
    assert doc["start"] == list(demo.robot.start) and doc["goal"] == doc["path"] == []
    json.dumps(doc)  # plain JSON values


def test_pick_plans_at_the_resolution_it_is_given(demo):
    out = pick(demo, method="vs-irrt", seed=1, resolution=0.04)
    assert out.plan is not None and out.plan.world.resolution == 0.04


@pytest.mark.parametrize("param", ["resolution=5", "voxel=0"])
def test_cli_pick_refuses_a_pipeline_option_out_of_range(param, capsys):
    assert main(["pick", str(DEMO), "--param", param]) == 2
    assert param.split("=")[0] in capsys.readouterr().err


def test_cli_pick_bad_gain_exits_2(capsys):
    assert main(["pick", str(DEMO), "--param", "gamma=0"]) == 2
    assert "gamma" in capsys.readouterr().err
