"""Pinocchio's forward kinematics of our URDF against an independent numpy chain written from
the joint table in the foundation issue (not from the URDF file, nor from DH parameters)."""

import numpy as np
import pytest

from workbench.robot import CAMERA, JOINT_NAMES, LINK_NAMES, TCP, UR3, UR3_DH, dh_forward

HALF_PI = np.pi / 2
# (xyz, rpy, axis) of each joint in its parent link's frame, as the issue lists them.
CHAIN = [
    ((0, 0, 0.1519), (0, 0, 0), "z"),
    ((0, 0.1198, 0), (0, HALF_PI, 0), "y"),
    ((0, -0.0925, 0.24365), (0, 0, 0), "y"),
    ((0, 0, 0.21325), (0, HALF_PI, 0), "y"),
    ((0, 0.08505, 0), (0, 0, 0), "z"),
    ((0, 0, 0.08535), (0, 0, 0), "y"),
]
TOOL0_IN_WRIST3 = ((0, 0.0819, 0), (-HALF_PI, 0, 0))


def rot(axis: str, angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    if axis == "x":
        return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])
    if axis == "y":
        return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]])
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def transform(xyz, rpy) -> np.ndarray:
    T = np.eye(4)
    # URDF rpy: fixed-axis roll about x, then pitch about y, then yaw about z.
    T[:3, :3] = rot("z", rpy[2]) @ rot("y", rpy[1]) @ rot("x", rpy[0])
    T[:3, 3] = xyz
    return T


def numpy_chain(q: np.ndarray) -> dict[str, np.ndarray]:
    """World pose of every link frame and tool0 at q."""
    poses = {"base_link": np.eye(4)}
    T = np.eye(4)
    for (xyz, rpy, axis), angle, link in zip(CHAIN, q, LINK_NAMES[1:7], strict=True):
        R = np.eye(4)
        R[:3, :3] = rot(axis, angle)
        T = T @ transform(xyz, rpy) @ R
        poses[link] = T
    poses["tool0"] = T @ transform(*TOOL0_IN_WRIST3)
    return poses


@pytest.fixture(scope="module")
def robot() -> UR3:
    return UR3()


def test_joint_names_and_limits(robot):
    assert tuple(robot.model.names[1:]) == JOINT_NAMES
    np.testing.assert_allclose(robot.upper, [2 * np.pi] * 2 + [np.pi] + [2 * np.pi] * 3)
    np.testing.assert_allclose(robot.lower, -robot.upper)
    np.testing.assert_allclose(np.degrees(robot.velocity_limits), [180] * 3 + [360] * 3)


def test_fk_matches_independent_chain_at_500_configurations(robot):
    rng = np.random.default_rng(2026)
    for q in rng.uniform(robot.lower, robot.upper, size=(500, 6)):
        expected = numpy_chain(q)
        got = robot.frame_poses(q, tuple(expected))
        for name, pose in expected.items():
            np.testing.assert_allclose(got[name], pose, atol=1e-9, err_msg=name)


def test_dh_model_equals_urdf_up_to_the_base_turn(robot):
    # base_link is the DH base turned by pi about z (ROS ur_description convention).
    rng = np.random.default_rng(5)
    turn = np.diag([-1.0, -1.0, 1.0, 1.0])
    for q in rng.uniform(-np.pi, np.pi, size=(50, 6)):
        np.testing.assert_allclose(
            robot.frame_pose(q, "tool0"), turn @ dh_forward(UR3_DH, q), atol=1e-12
        )


def test_camera_looks_along_tool0_z_and_tcp_lies_on_the_optical_axis(robot):
    tool0Mcam = robot.tool0_M_camera
    np.testing.assert_allclose(tool0Mcam[:3, :3], np.eye(3), atol=1e-12)
    np.testing.assert_allclose(tool0Mcam[:3, 3], [0, 0, 0.031], atol=1e-12)
    camMtcp = robot.camera_M_tcp
    np.testing.assert_allclose(camMtcp[:2, 3], [0, 0], atol=1e-12)
    assert camMtcp[2, 3] == pytest.approx(0.059)


def test_base_placement_moves_every_frame(robot):
    base = transform((0.1, -0.2, 0.3), (0, 0, 0.7))
    placed = UR3(base)
    q = np.array([0.3, -1.0, 1.2, -0.4, 0.9, 0.1])
    for frame in ("tool0", CAMERA, TCP):
        np.testing.assert_allclose(placed.frame_pose(q, frame), base @ robot.frame_pose(q, frame))


@pytest.mark.parametrize("frame", ["tool0", CAMERA])
@pytest.mark.parametrize("local", [False, True])
def test_frame_jacobian_matches_finite_differences(robot, frame, local):
    rng = np.random.default_rng(11)
    q = rng.uniform(-2, 2, 6)
    J = robot.frame_jacobian(q, frame, local=local)
    h = 1e-6
    oMf = robot.frame_pose(q, frame)
    for k in range(6):
        dq = np.zeros(6)
        dq[k] = h
        plus, minus = robot.frame_pose(q + dq, frame), robot.frame_pose(q - dq, frame)
        v_world = (plus[:3, 3] - minus[:3, 3]) / (2 * h)
        dR = (plus[:3, :3] - minus[:3, :3]) / (2 * h)
        w_hat = dR @ oMf[:3, :3].T  # world angular velocity, skew form
        w_world = np.array([w_hat[2, 1], w_hat[0, 2], w_hat[1, 0]])
        R = oMf[:3, :3].T if local else np.eye(3)
        np.testing.assert_allclose(J[:3, k], R @ v_world, atol=1e-6)
        np.testing.assert_allclose(J[3:, k], R @ w_world, atol=1e-6)


def test_unknown_frame_is_named(robot):
    with pytest.raises(ValueError, match="frame: unknown frame 'nose'"):
        robot.frame_pose(np.zeros(6), "nose")
