"""The image-based servo loop on the UR3: render -> detect -> control -> joints."""

from __future__ import annotations

import numpy as np
import pytest

from workbench.robot import CAMERA, UR3
from workbench.scene.model import RobotPlacement, Scene, Sphere
from workbench.servo.controller import ControllerOptions
from workbench.servo.loop import DepthSource, LoopOptions, ServoStatus, joint_velocity, servo

Q0 = np.array([0.0, -1.57, 1.2, -1.2, -1.57, 0.0])


@pytest.fixture(scope="module")
def robot():
    return UR3()


def scene_at(robot, p_cam, radius=0.04) -> Scene:
    """A scene whose only fruit sits at `p_cam` (3,) in the camera frame at Q0."""
    oMc = robot.frame_pose(Q0, CAMERA)
    C = oMc[:3, :3] @ np.asarray(p_cam) + oMc[:3, 3]
    return Scene(name="s", robot=RobotPlacement(), target=Sphere(center=tuple(C), radius=radius))


def fruit_in_camera(robot, q, scene) -> np.ndarray:
    oMc = robot.frame_pose(q, CAMERA)
    return oMc[:3, :3].T @ (np.asarray(scene.target.center) - oMc[:3, 3])


@pytest.fixture(scope="module")
def converged(robot):
    scene = scene_at(robot, (0.04, -0.03, 0.32))
    return scene, servo(robot, scene, Q0, rng=np.random.default_rng(0))


def test_servo_converges_onto_the_fruit(robot, converged):
    scene, res = converged
    assert res.status is ServoStatus.CONVERGED
    p = fruit_in_camera(robot, res.q, scene)
    # the true fruit centre is on the optical axis at d_bar = 0.2 m (within the stop tolerances)
    assert np.hypot(*(609 * p[:2] / p[2])) < 1.5
    assert p[2] == pytest.approx(0.2, abs=0.003)


def test_servo_translates_only(robot, converged):
    _, res = converged
    R0 = robot.frame_pose(Q0, CAMERA)[:3, :3]
    R1 = robot.frame_pose(res.q, CAMERA)[:3, :3]
    angle = np.arccos(np.clip((np.trace(R0.T @ R1) - 1) / 2, -1, 1))
    assert angle < np.radians(0.1)


def test_history_records_every_frame_and_its_depth_source(converged):
    _, res = converged
    h = res.history
    assert len(h.t) == res.frames == h.q.shape[0] == h.v.shape[0]
    assert set(h.depth_source) == {DepthSource.DEPTH.value}
    assert np.all(np.diff(h.t) > 0)


def test_joint_velocity_realises_the_twist_and_respects_limits(robot):
    J = robot.frame_jacobian(Q0, CAMERA, local=True)
    twist = np.array([0.05, -0.02, 0.1, 0, 0, 0])
    qdot = joint_velocity(J, twist, 0.0, robot.velocity_limits)
    assert J @ qdot == pytest.approx(twist, abs=1e-9)
    slow = joint_velocity(J, twist * 100, 0.0, np.full(6, 0.1))
    assert np.max(np.abs(slow)) == pytest.approx(0.1)
    assert J @ slow / np.linalg.norm(J @ slow) == pytest.approx(twist / np.linalg.norm(twist))


def test_below_d_min_the_depth_comes_from_the_radius(robot):
    # d_bar = 0.15 m puts the fruit's front surface 0.11 m away: no depth from the sensor
    scene = scene_at(robot, (0.0, 0.0, 0.25))
    opts = LoopOptions(controller=ControllerOptions(d_bar=0.15), timeout_s=12.0)
    res = servo(robot, scene, Q0, opts)
    assert res.status is ServoStatus.CONVERGED
    assert DepthSource.RADIUS.value in res.history.depth_source
    assert res.history.depth_source[0] == DepthSource.DEPTH.value
    assert fruit_in_camera(robot, res.q, scene)[2] == pytest.approx(0.15, abs=0.004)


def test_timeout_is_its_own_status(robot):
    scene = scene_at(robot, (0.04, -0.03, 0.32))
    res = servo(robot, scene, Q0, LoopOptions(timeout_s=0.2))
    assert res.status is ServoStatus.TIMEOUT and res.frames == 7


def test_collision_is_its_own_status(robot):
    scene = scene_at(robot, (0.0, 0.0, 0.32))
    z0 = robot.frame_pose(Q0, CAMERA)[2, 3]

    # a wall 5 cm below the start: the camera looks down (z world = -1), so it approaches it
    def valid(q):
        return robot.frame_pose(q, CAMERA)[2, 3] > z0 - 0.05

    res = servo(robot, scene, Q0, is_valid=valid)
    assert res.status is ServoStatus.COLLISION
    assert robot.frame_pose(res.q, CAMERA)[2, 3] <= z0 - 0.05


def test_a_refused_step_is_not_taken_and_stops_the_loop_as_blocked(robot):
    scene = scene_at(robot, (0.0, 0.0, 0.32))
    z0 = robot.frame_pose(Q0, CAMERA)[2, 3]

    # the same wall as a guard: the step that would reach it is refused, not taken
    def guard(q):
        return robot.frame_pose(q, CAMERA)[2, 3] > z0 - 0.05

    res = servo(robot, scene, Q0, guard=guard)
    assert res.status is ServoStatus.BLOCKED
    assert robot.frame_pose(res.q, CAMERA)[2, 3] > z0 - 0.05
    np.testing.assert_array_equal(res.q, res.history.q[-1])
    assert res.time_s == pytest.approx(res.history.t[-1])


def test_fruit_out_of_view_is_lost(robot):
    scene = scene_at(robot, (0.0, 0.0, -0.3))  # behind the camera
    res = servo(robot, scene, Q0, LoopOptions(max_lost_frames=2))
    assert res.status is ServoStatus.FRUIT_LOST and res.frames == 3
    assert set(res.history.depth_source) == {DepthSource.NONE.value}
