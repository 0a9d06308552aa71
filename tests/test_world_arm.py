"""The arm's collision world against hand-worked geometry (coal doing the work)."""

import math

import coal
import numpy as np
import pinocchio as pin
import pytest

from workbench.robot import UR3
from workbench.scene.model import Box, Capsule, RobotPlacement, Scene, Sphere
from workbench.world import ArmWorld, octree_obstacle
from workbench.world.arm import _bisection_order
from workbench.world.shapes import capsule_obstacle, sphere_obstacle

# Shoulder lift -pi/2 undoes the URDF's pi/2 pitch: the upper arm and forearm stand vertical.
UPRIGHT = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0])
# In UPRIGHT the upper-arm tube (radius 0.033) has its axis on x=0, y=0.1198, z in [0.194, 0.354].
TUBE_Y, TUBE_Z, TUBE_RADIUS = 0.1198, 0.27, 0.033


def world_with(*obstacles) -> ArmWorld:
    return ArmWorld(UR3(), list(obstacles))


def ball_at(x: float, radius: float = 0.02):
    return sphere_obstacle("ball", Sphere(center=(x, TUBE_Y, TUBE_Z), radius=radius))


@pytest.mark.parametrize(
    "x, collides", [(0.050, True), (0.052, True), (0.054, False), (0.08, False)]
)
def test_sphere_beside_the_upper_arm_collides_iff_closer_than_the_radii(x, collides):
    world = world_with(ball_at(x))
    assert world.is_state_valid(UPRIGHT) is (not collides)


@pytest.mark.parametrize("x", [0.06, 0.08, 0.12])
def test_coal_distance_from_upper_arm_tube_to_sphere_is_analytic(x):
    world = world_with(ball_at(x))
    gm, gd = world.geometry_model, world.geometry_data
    tube, ball = gm.getGeometryId("upper_arm_link_1"), gm.getGeometryId("ball")
    pin.updateGeometryPlacements(world.robot.model, world.robot.data, gm, gd, UPRIGHT)
    result = coal.DistanceResult()
    coal.distance(
        gm.geometryObjects[tube].geometry,
        coal.Transform3s(gd.oMg[tube]),
        gm.geometryObjects[ball].geometry,
        coal.Transform3s(gd.oMg[ball]),
        coal.DistanceRequest(),
        result,
    )
    assert result.min_distance == pytest.approx(x - TUBE_RADIUS - 0.02, abs=1e-6)


def test_upright_pose_has_no_self_collision():
    assert world_with().colliding_links(UPRIGHT) == []


def test_folded_elbow_is_a_self_collision():
    folded = UPRIGHT + np.array([0, 0, 2.9, 0, 0, 0])  # forearm folded back onto the upper arm
    world = world_with()
    assert not world.is_state_valid(folded)
    assert ("upper_arm_link", "wrist_1_link") in world.colliding_links(folded)


def test_branch_through_the_forearm_blocks_upright_but_not_the_turned_arm():
    # The forearm stands on x=0, y=0.0273 from z=0.3955 upwards; a horizontal branch at z=0.5
    # along x through it, from x=-0.1 to 0.1.
    branch = capsule_obstacle(
        "b", Capsule(p0=(-0.1, 0.0273, 0.5), p1=(0.1, 0.0273, 0.5), radius=0.01)
    )
    world = world_with(branch)
    assert not world.is_state_valid(UPRIGHT)
    assert world.colliding_links(UPRIGHT)[0] == ("forearm_link", "b")
    turned = UPRIGHT + np.array([np.pi / 2, 0, 0, 0, 0, 0])  # arm plane now along x
    lowered = turned + np.array([0, 0.6, 0, 0, 0, 0])  # and leaning away from the branch
    assert world.is_state_valid(lowered)


def test_configuration_outside_joint_limits_is_invalid():
    q = UPRIGHT.copy()
    q[2] = 3.2  # elbow limit is pi
    assert not world_with().is_state_valid(q)


def test_broad_phase_agrees_with_all_pairs_on_an_orchard_scene():
    scene = Scene(
        name="t",
        robot=RobotPlacement(),
        target=Sphere(center=(0.32, 0.10, 0.35), radius=0.043),
        fruits=(Sphere(center=(0.28, 0.02, 0.30), radius=0.04),),
        branches=(Capsule(p0=(0.40, -0.20, 0.10), p1=(0.25, 0.25, 0.55), radius=0.012),),
        boxes=(Box(center=(0, 0, -0.01), size=(1.2, 1.2, 0.02)),),
    )
    world = ArmWorld.from_scene(scene)
    rng = np.random.default_rng(0)
    qs = rng.uniform(world.robot.lower, world.robot.upper, size=(2000, 6))
    fast = [world.is_state_valid(q) for q in qs]
    slow = [world.is_state_valid_all_pairs(q) for q in qs]
    assert fast == slow
    assert 0.05 < np.mean(fast) < 0.95  # both outcomes exercised


def test_edge_through_a_thin_obstacle_is_invalid_though_both_ends_are_free():
    # Swinging the pan joint sweeps the upright upper arm (at radius 0.1198) through a ball on
    # the circle, half-way between the two ends.
    angle = np.pi / 4
    centre = (-0.1198 * math.sin(angle), 0.1198 * math.cos(angle), TUBE_Z)
    world = world_with(sphere_obstacle("ball", Sphere(center=centre, radius=0.01)))
    a, b = UPRIGHT.copy(), UPRIGHT.copy()
    b[0] = 2 * angle
    assert world.is_state_valid(a) and world.is_state_valid(b)
    assert not world.is_motion_valid(a, b)


def test_free_edge_checks_every_resolution_step_and_both_ends():
    world = world_with()
    a = UPRIGHT.copy()
    b = UPRIGHT + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.33])
    world.reset_counters()
    assert world.is_motion_valid(a, b)
    n = math.ceil(0.33 / world.resolution)  # 7 intervals of at most 0.05 rad
    assert world.state_checks == n + 1
    assert world.motion_checks == 1


def test_bisection_order_visits_each_interior_index_once():
    assert _bisection_order(8) == [4, 2, 6, 1, 3, 5, 7]
    for n in range(1, 40):
        assert sorted(_bisection_order(n)) == list(range(1, n))


def test_octree_wall_blocks_the_arm_it_stands_in():
    # A wall of points on the plane x = 0 across the upright arm's upper-arm tube.
    ys, zs = np.meshgrid(np.linspace(0.05, 0.2, 30), np.linspace(0.2, 0.35, 30))
    points = np.column_stack([np.zeros(ys.size), ys.ravel(), zs.ravel()])
    world = ArmWorld(UR3(), [octree_obstacle(points, voxel=0.01)])
    assert not world.is_state_valid(UPRIGHT)
    away = UPRIGHT + np.array([np.pi, 0, 0, 0, 0, 0])  # turned to face the other way: y < 0
    assert world.is_state_valid(away)


def test_perceived_world_keeps_static_boxes_and_drops_true_obstacles():
    ground = Box(center=(0, 0, -0.01), size=(1.2, 1.2, 0.02))
    scene = Scene(
        name="t",
        robot=RobotPlacement(),
        target=Sphere(center=(0.32, 0.10, 0.35), radius=0.043),
        boxes=(ground,),
    )
    world = ArmWorld.from_scene(scene).with_octree(np.array([[2.0, 2.0, 2.0]]), voxel=0.02)
    assert [o.name for o in world.obstacles] == ["boxes[0]", "octree"]


@pytest.mark.parametrize(
    "x, margin, collides", [(0.06, 0.0, False), (0.06, 0.01, True), (0.065, 0.01, False)]
)
def test_margin_keeps_the_arm_clear_of_obstacles(x, margin, collides):
    # Gap between the upper-arm tube and the ball: x - 0.033 - 0.02 = 7 mm at x = 0.06.
    world = ArmWorld(UR3(), [ball_at(x)], margin=margin)
    assert world.is_state_valid(UPRIGHT) is (not collides)


def test_margin_does_not_apply_to_self_collision():
    # The upright arm's self-collision pairs are closer than 2 cm somewhere; still valid.
    assert ArmWorld(UR3(), [], margin=0.02).is_state_valid(UPRIGHT)


def test_states_near_the_exempt_start_are_checked_without_clearance():
    # 7 mm gap to the ball at the start: inside a 1 cm margin, yet the start itself is allowed,
    # and a state moved 0.2 rad away (beyond the 0.1 rad exemption) keeps the margin.
    world = ArmWorld(UR3(), [ball_at(0.06)], margin=0.01, exempt=UPRIGHT, exempt_radius=0.1)
    assert world.is_state_valid(UPRIGHT)
    moved = UPRIGHT + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.2])  # wrist 3 turns: tube unmoved
    assert not world.is_state_valid(moved)


@pytest.mark.parametrize("margin, self_margin", [(0.0, 0.0), (0.01, 0.0), (0.01, 0.004)])
def test_every_collision_request_asks_one_contact_with_its_pairs_margin(margin, self_margin):
    # world pairs (arm against an obstacle) carry the world margin, arm-arm pairs the self
    # margin; the build relies on pinocchio's requests asking for one contact by default
    world = ArmWorld(UR3(), [ball_at(0.3), ball_at(0.5)], margin=margin, self_margin=self_margin)
    gm, data = world.geometry_model, world.geometry_data
    arm = set(world.link_of_geometry)
    pairs = list(zip(gm.collisionPairs, data.collisionRequests, strict=True))
    assert any(cp.second not in arm for cp, _ in pairs) and any(cp.second in arm for cp, _ in pairs)
    for cp, request in pairs:
        assert request.num_max_contacts == 1
        with_world = cp.first not in arm or cp.second not in arm
        assert request.security_margin == (margin if with_world else self_margin)


def test_self_collision_pairs_are_every_pair_on_two_bodies_not_disabled_by_the_srdf():
    from workbench.world.arm import disabled_link_pairs

    world = ArmWorld(UR3(), [])
    gm = world.geometry_model
    link = world.link_of_geometry
    body = {i: gm.geometryObjects[i].parentJoint for i in link}
    disabled = disabled_link_pairs()
    expected = {
        (a, b)
        for a in link
        for b in link
        if a < b and body[a] != body[b] and frozenset((link[a], link[b])) not in disabled
    }
    assert {(cp.first, cp.second) for cp in gm.collisionPairs} == expected
    assert len(expected) > 0
