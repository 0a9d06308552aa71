"""X_end: the shell, the field-of-view test, orientations and IK (algorithm.md section 4)."""

import numpy as np
import pytest

from workbench.endpoint import (
    EndpointOptions,
    EndpointStatus,
    aim,
    choose_endpoint,
    line_of_sight_endpoint,
    look_at,
    quaternion_to_matrix,
    sample_shell,
    shell_radii,
    shoemake_quaternions,
    sphere_in_view,
)
from workbench.robot import CAMERA
from workbench.scene.model import Box, Camera, Capsule, RobotPlacement, Scene, Sphere
from workbench.world import ArmWorld

CAM = Camera()
SCENE = Scene(
    name="endpoint-test",
    robot=RobotPlacement(),
    target=Sphere(center=(0.32, 0.10, 0.35), radius=0.043),
    fruits=(Sphere(center=(0.28, 0.02, 0.30), radius=0.04),),
    branches=(Capsule(p0=(0.40, -0.20, 0.10), p1=(0.25, 0.25, 0.55), radius=0.012),),
    boxes=(Box(center=(0, 0, -0.01), size=(1.2, 1.2, 0.02)),),
)


def test_shell_radii_follow_eq_9():
    r_min, r_max = shell_radii(CAM, 0.043)
    assert r_min == pytest.approx(0.16 + 0.043)
    assert r_max == pytest.approx(1.5 * (0.16 + 0.043))


def test_shell_samples_are_uniform_in_volume():
    rng = np.random.default_rng(0)
    center = np.array([0.1, 0.2, 0.3])
    n, r0, r1 = 40000, 0.2, 0.3
    radii = np.linalg.norm(sample_shell(rng, center, r0, r1, n) - center, axis=1)
    assert radii.min() >= r0 - 1e-12 and radii.max() <= r1 + 1e-12
    rm = 0.25
    expected = (rm**3 - r0**3) / (r1**3 - r0**3)  # volume fraction inside rm
    sigma = np.sqrt(expected * (1 - expected) / n)
    assert abs(np.mean(radii <= rm) - expected) < 4 * sigma


def test_shoemake_quaternions_are_unit_and_rotations_proper():
    q = shoemake_quaternions(np.random.default_rng(1), 500)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1.0)
    R = quaternion_to_matrix(q)
    np.testing.assert_allclose(
        R @ np.transpose(R, (0, 2, 1)), np.broadcast_to(np.eye(3), R.shape), atol=1e-12
    )
    np.testing.assert_allclose(np.linalg.det(R), 1.0)


def test_look_at_puts_the_target_on_the_optical_axis():
    target = np.array([0.3, 0.1, 0.35])
    for roll in (0.0, 1.0, -2.5):
        oMcam = look_at(np.array([0.1, -0.1, 0.5]), target, roll)
        in_cam = np.linalg.inv(oMcam) @ np.append(target, 1.0)
        np.testing.assert_allclose(in_cam[:2], 0.0, atol=1e-12)
        assert in_cam[2] > 0


@pytest.mark.parametrize(
    "center, inside",
    [
        ((0.0, 0.0, 1.0), True),
        ((0.0, 0.0, 0.18), False),  # front surface nearer than d_min = 0.16
        ((0.0, 0.0, 1.97), False),  # back surface beyond d_max = 2.0
        ((0.0, 0.0, -1.0), False),  # behind the camera
    ],
)
def test_sphere_in_view_depth_range(center, inside):
    assert bool(sphere_in_view(CAM, np.array(center), 0.043)[0]) is inside


def test_sphere_in_view_edge_cases_against_the_left_image_border():
    # The left frustum plane u = 0 has inward normal (fx, 0, cx) / |.|; a sphere whose centre is
    # exactly r from it touches the border.
    r, Z = 0.05, 1.0
    n = np.array([CAM.fx, 0.0, CAM.cx]) / np.hypot(CAM.fx, CAM.cx)
    X_touch = (r - n[2] * Z) / n[0]
    assert sphere_in_view(CAM, np.array([X_touch + 1e-6, 0, Z]), r)[0]
    assert not sphere_in_view(CAM, np.array([X_touch - 1e-6, 0, Z]), r)[0]


def test_sphere_in_view_agrees_with_projecting_the_sphere_surface():
    rng = np.random.default_rng(7)
    centers = np.column_stack(
        [rng.uniform(-0.6, 0.6, 400), rng.uniform(-0.5, 0.5, 400), rng.uniform(0.3, 1.5, 400)]
    )
    r = 0.05
    dirs = rng.normal(size=(4000, 3))
    dirs /= np.linalg.norm(dirs, axis=1, keepdims=True)
    exact = sphere_in_view(CAM, centers, r)
    agree = 0
    for c, e in zip(centers, exact, strict=True):
        pts = c + r * dirs
        u = CAM.fx * pts[:, 0] / pts[:, 2] + CAM.cx
        v = CAM.fy * pts[:, 1] / pts[:, 2] + CAM.cy
        margin = np.min([u, CAM.width - u, v, CAM.height - v])
        if abs(margin) < 2.0:
            continue  # too near the border for a sampled surface to decide
        agree += int(e == (margin > 0))
        assert e == (margin > 0), c
    assert agree > 300


@pytest.mark.parametrize("orientation", ["look-at", "paper"])
def test_chosen_endpoint_sees_the_fruit_and_is_collision_free(orientation):
    world = ArmWorld.from_scene(SCENE)
    q0 = np.array(SCENE.robot.start)
    ep = choose_endpoint(
        SCENE,
        world.robot,
        world.is_state_valid,
        q0,
        np.random.default_rng(3),
        EndpointOptions(orientation=orientation),
    )
    assert ep.status is EndpointStatus.SUCCESS
    assert world.is_state_valid(ep.q)
    oMcam = world.robot.frame_pose(ep.q, CAMERA)
    np.testing.assert_allclose(oMcam, ep.oMcam, atol=1e-9)
    distance = np.linalg.norm(oMcam[:3, 3] - SCENE.target.center)
    assert ep.r_min - 1e-9 <= distance <= ep.r_max + 1e-9
    fruit_cam = np.linalg.inv(oMcam) @ np.append(SCENE.target.center, 1.0)
    assert sphere_in_view(CAM, fruit_cam[:3], SCENE.target.radius)[0]


def test_endpoint_is_the_ik_solution_nearest_the_start():
    world = ArmWorld.from_scene(SCENE)
    q0 = np.array(SCENE.robot.start)
    ep = choose_endpoint(SCENE, world.robot, world.is_state_valid, q0, np.random.default_rng(4))
    others = world.robot.ik_within_limits(ep.oMcam, q0, CAMERA)
    valid = [q for q in others if world.is_state_valid(q)]
    best = min(valid, key=lambda q: np.linalg.norm(q - q0))
    np.testing.assert_allclose(ep.q, best)


def test_aim_turns_the_z_axis_onto_the_axis_by_the_least_rotation():
    R = np.eye(3)
    axis = np.array([0.0, np.sin(0.3), np.cos(0.3)])  # z tilted by 0.3 rad about x
    turned = aim(R, axis)
    np.testing.assert_allclose(turned[:, 2], axis, atol=1e-12)
    np.testing.assert_allclose(turned[:, 0], [1.0, 0.0, 0.0], atol=1e-12)  # x is the turn axis
    np.testing.assert_allclose(turned.T @ turned, np.eye(3), atol=1e-12)


def test_line_of_sight_endpoint_puts_the_camera_on_the_line_the_fruit_was_seen_along():
    world = ArmWorld.from_scene(SCENE)
    robot = world.robot
    q0 = np.array(SCENE.robot.start)
    view = robot.frame_pose(q0, CAMERA)
    ep = line_of_sight_endpoint(SCENE, robot, world.is_state_valid, q0, view)
    assert ep.status is EndpointStatus.SUCCESS and world.is_state_valid(ep.q)
    oMcam = robot.frame_pose(ep.q, CAMERA)
    centre = np.asarray(SCENE.target.center)
    seen = (view[:3, 3] - centre) / np.linalg.norm(view[:3, 3] - centre)
    offset = oMcam[:3, 3] - centre
    distance = np.linalg.norm(offset)
    np.testing.assert_allclose(offset / distance, seen, atol=1e-9)  # on the line of sight
    assert ep.r_min - 1e-9 <= distance <= ep.r_max + 1e-9
    np.testing.assert_allclose(oMcam[:3, 2], -seen, atol=1e-9)  # looking at the centre
    # the view's own roll first: its x axis turned by the least rotation only
    np.testing.assert_allclose(oMcam[:3, :3], aim(view[:3, :3], -seen), atol=1e-9)


def test_line_of_sight_endpoint_keeps_the_posture_of_a_valid_picking_pose():
    world = ArmWorld.from_scene(SCENE)
    robot = world.robot
    q0 = np.array(SCENE.robot.start)
    view = robot.frame_pose(q0, CAMERA)
    postures = []

    def pick_valid(q):
        postures.append(q)
        return len(postures) == 2  # only the second posture at the first roll may pick

    ep = line_of_sight_endpoint(
        SCENE, robot, world.is_state_valid, q0, view, pick_distance=0.06, pick_valid=pick_valid
    )
    assert ep.status is EndpointStatus.SUCCESS
    nearest = robot.ik_within_limits(ep.oMcam, q_ref=postures[1], frame=CAMERA)[0]
    np.testing.assert_allclose(ep.q, nearest)


def test_fruit_out_of_reach_is_goal_unreachable():
    far = SCENE.with_target((1.5, 0.0, 0.4))
    world = ArmWorld.from_scene(SCENE)
    ep = choose_endpoint(
        far,
        world.robot,
        world.is_state_valid,
        np.array(SCENE.robot.start),
        np.random.default_rng(0),
        EndpointOptions(max_attempts=20),
    )
    assert ep.status is EndpointStatus.GOAL_UNREACHABLE and ep.q is None


def test_same_seed_same_endpoint():
    world = ArmWorld.from_scene(SCENE)
    q0 = np.array(SCENE.robot.start)
    a = choose_endpoint(SCENE, world.robot, world.is_state_valid, q0, np.random.default_rng(9))
    b = choose_endpoint(SCENE, world.robot, world.is_state_valid, q0, np.random.default_rng(9))
    np.testing.assert_array_equal(a.q, b.q)


@pytest.mark.parametrize(
    "kwargs, field",
    [
        ({"orientation": "random"}, "orientation"),
        ({"fov": "wide"}, "fov"),
        ({"shell_ratio": 0.5}, "shell_ratio"),
        ({"max_attempts": 0}, "max_attempts"),
    ],
)
def test_bad_endpoint_options_name_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f"^{field}:"):
        EndpointOptions(**kwargs)
