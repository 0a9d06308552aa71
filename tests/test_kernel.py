"""The compiled sphere kernel against hand-worked geometry, pinocchio and coal."""

import json
import math

import coal
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from workbench.kernel.geometry import BOX, CAPSULE, RECORD, SPHERE, point_distances
from workbench.robot import UR3
from workbench.robot.ur3 import URDF_PATH, pose_from_xyz_rpy
from workbench.scene import random_scene
from workbench.scene.model import Sphere
from workbench.world import ArmWorld, KernelWorld, octree_obstacle
from workbench.world.kernel_world import obstacle_records
from workbench.world.shapes import sphere_obstacle
from workbench.world.spheres import SPHERES_PATH

UPRIGHT = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0])
TUBE_Y, TUBE_Z = 0.1198, 0.27  # the upright upper-arm tube's axis: x=0, y=0.1198 (r 0.033)


def record(kind, a, b=(0, 0, 0), radius=0.0, R=None):
    R = np.eye(3) if R is None else R
    row = np.zeros((1, RECORD))
    row[0, 0], row[0, 1:4], row[0, 4:7], row[0, 7], row[0, 8:17] = kind, a, b, radius, np.ravel(R)
    return row


def distance(row, point) -> float:
    return float(point_distances(row, np.array([point], dtype=float))[0, 0])


# -- distances, by hand ---------------------------------------------------------------------
def test_point_to_sphere_is_centre_distance_minus_radius():
    assert distance(record(SPHERE, (1, 2, 3), radius=0.5), (1, 2, 6)) == pytest.approx(2.5)


def test_point_inside_sphere_is_negative():
    assert distance(record(SPHERE, (0, 0, 0), radius=0.5), (0.1, 0, 0)) == pytest.approx(-0.4)


def test_point_beside_capsule_middle_is_perpendicular_distance_minus_radius():
    capsule = record(CAPSULE, (0, 0, 0), (1, 0, 0), radius=0.1)
    assert distance(capsule, (0.5, 0.3, 0.4)) == pytest.approx(0.5 - 0.1)


def test_point_beyond_capsule_end_measures_to_the_cap():
    capsule = record(CAPSULE, (0, 0, 0), (1, 0, 0), radius=0.1)
    assert distance(capsule, (1.3, 0.4, 0)) == pytest.approx(0.5 - 0.1)


def test_zero_length_capsule_is_a_sphere():
    capsule = record(CAPSULE, (0, 0, 0), (0, 0, 0), radius=0.1)
    assert distance(capsule, (0, 0.3, 0)) == pytest.approx(0.2)


def test_point_outside_box_face_edge_and_corner():
    box = record(BOX, (0, 0, 0), (0.5, 1.0, 1.5))  # half extents
    assert distance(box, (0.8, 0, 0)) == pytest.approx(0.3)  # face
    assert distance(box, (0.8, 1.4, 0)) == pytest.approx(0.5)  # edge: hypot(0.3, 0.4)
    assert distance(box, (1.5, 3.0, 3.5)) == pytest.approx(3.0)  # corner: (1, 2, 2)


def test_point_inside_box_is_minus_the_distance_to_the_nearest_face():
    box = record(BOX, (0, 0, 0), (0.5, 1.0, 1.5))
    assert distance(box, (0.1, 0.2, 0.0)) == pytest.approx(-0.4)


def test_rotated_box_is_measured_in_its_own_axes():
    # Half extents (1, 0.1, 0.1), turned 45 degrees about z: its long axis along (1, 1, 0).
    c = math.cos(math.pi / 4)
    R = np.array([[c, -c, 0], [c, c, 0], [0, 0, 1]])
    box = record(BOX, (0, 0, 0), (1.0, 0.1, 0.1), R=R)
    # (0.5, 0.5, 0) lies on the long axis, 0.707 from the centre: inside, 0.1 from the side.
    assert distance(box, (0.5, 0.5, 0)) == pytest.approx(-0.1)
    # (1, 0, 0): 0.707 along the long axis, 0.707 across it: 0.607 outside the side face.
    assert distance(box, (1.0, 0, 0)) == pytest.approx(c - 0.1)


def test_octree_voxels_are_coal_boxes_of_the_voxel_edge():
    tree = octree_obstacle(np.array([[0.105, 0.105, 0.105]]), voxel=0.02)
    records, source = obstacle_records([tree])
    boxes = np.asarray(tree.geometry.toBoxes())
    assert len(records) == len(boxes) == 1 and source.tolist() == [0]
    centre, half = boxes[0, :3], boxes[0, 3] / 2
    assert half == pytest.approx(0.01)
    # Hand-computed: 0.05 beyond the voxel's +x face.
    point = centre + np.array([half + 0.05, 0, 0])
    assert distance(records, point) == pytest.approx(0.05)


def test_distances_agree_with_coal_for_each_primitive():
    rng = np.random.default_rng(3)
    R = pin.rpy.rpyToMatrix(0.3, -0.5, 1.1)
    M = np.eye(4)
    M[:3, :3], M[:3, 3] = R, (0.1, -0.2, 0.3)
    shapes = [coal.Sphere(0.2), coal.Capsule(0.1, 0.6), coal.Box(0.3, 0.2, 0.5)]
    from workbench.world.shapes import Obstacle

    records, _ = obstacle_records([Obstacle(f"o{i}", g, M) for i, g in enumerate(shapes)])
    points = rng.uniform(-1, 1, size=(40, 3))
    ours = point_distances(records, points)
    probe = coal.Sphere(1e-9)
    for k, p in enumerate(points):
        for i, g in enumerate(shapes):
            result = coal.DistanceResult()
            coal.distance(
                g, coal.Transform3s(R, M[:3, 3]), probe, coal.Transform3s(np.eye(3), p),
                coal.DistanceRequest(), result,
            )  # fmt: skip
            if result.min_distance > 0:  # coal's inside depths are not exact distances
                assert ours[k, i] == pytest.approx(result.min_distance, abs=1e-6)
            else:
                assert ours[k, i] <= 1e-6


# -- the sphere model ---------------------------------------------------------------------
def _spheres_by_joint(robot: UR3) -> dict[int, np.ndarray]:
    """Spheres (x, y, z, r) in their joint's frame, by joint, read from spheres.json."""
    doc = json.loads(SPHERES_PATH.read_text())
    out: dict[int, list] = {}
    for link, entry in doc["links"].items():
        frame = robot.model.frames[robot.model.getFrameId(link)]
        s = np.asarray(entry["spheres"])
        c = s[:, :3] @ frame.placement.rotation.T + frame.placement.translation
        out.setdefault(frame.parentJoint, []).append(np.column_stack([c, s[:, 3]]))
    return {j: np.vstack(v) for j, v in out.items()}


def test_every_collision_shape_lies_inside_its_spheres():
    robot = UR3()
    gm = pin.buildGeomFromUrdf(robot.model, str(URDF_PATH), pin.COLLISION)
    spheres = _spheres_by_joint(robot)
    rng = np.random.default_rng(0)
    for g in gm.geometryObjects:
        shape = g.geometry
        n = 3000
        if isinstance(shape, coal.Cylinder):
            # Inside, and on the rims of the end faces (the hardest points to cover).
            rho = shape.radius * np.sqrt(rng.uniform(size=n))
            rho[: n // 3] = shape.radius
            phi = rng.uniform(0, 2 * np.pi, n)
            z = rng.uniform(-shape.halfLength, shape.halfLength, n)
            z[: n // 6] = shape.halfLength
            z[n // 6 : n // 3] = -shape.halfLength
            local = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), z])
        else:
            h = np.asarray(shape.halfSide)
            local = rng.uniform(-h, h, size=(n, 3))
            local[:8] = h * np.array(np.meshgrid(*[[-1, 1]] * 3)).reshape(3, -1).T  # corners
        points = local @ g.placement.rotation.T + g.placement.translation
        s = spheres[g.parentJoint]
        gap = np.linalg.norm(points[:, None, :] - s[None, :, :3], axis=2) - s[:, 3]
        assert (gap.min(axis=1) <= 0).all(), g.name


def test_sphere_centres_follow_pinocchio_forward_kinematics():
    robot = UR3(np.array([[0, -1, 0, 0.1], [1, 0, 0, 0.2], [0, 0, 1, 0.05], [0, 0, 0, 1.0]]))
    world = KernelWorld(robot, [])
    doc = json.loads(SPHERES_PATH.read_text())
    rng = np.random.default_rng(1)
    for q in rng.uniform(robot.lower, robot.upper, size=(5, 6)):
        expected = []
        for link, entry in doc["links"].items():
            oMl = robot.frame_pose(q, link)
            s = np.asarray(entry["spheres"])
            expected.append(s[:, :3] @ oMl[:3, :3].T + oMl[:3, 3])
        np.testing.assert_allclose(world.sphere_centres(q), np.vstack(expected), atol=1e-12)


def test_self_pairs_are_the_coal_worlds_link_pairs():
    robot = UR3()
    coal_world = ArmWorld(robot, [])
    gm = coal_world.geometry_model
    link = coal_world.link_of_geometry
    coal_pairs = {frozenset((link[cp.first], link[cp.second])) for cp in gm.collisionPairs}
    m = KernelWorld(robot, []).model
    ours = {frozenset((m.link_names[a], m.link_names[b])) for a, b in m.self_pairs}
    assert ours == coal_pairs


# -- states --------------------------------------------------------------------------------
def ball_at(x: float, radius: float = 0.02):
    return sphere_obstacle("ball", Sphere(center=(x, TUBE_Y, TUBE_Z), radius=radius))


def test_kernel_clearance_is_at_most_coals_and_within_the_padding():
    # coal: the upper-arm tube (r 0.033) to a ball (r 0.02) at x = 0.08: 27 mm gap.
    world = KernelWorld(UR3(), [ball_at(0.08)])
    clear, _ = world.clearances(UPRIGHT)
    pad = json.loads(SPHERES_PATH.read_text())["links"]["upper_arm_link"]["padding_max_m"]
    assert 0.027 - pad - 1e-9 <= clear <= 0.027


def test_margin_inflates_the_spheres():
    world = KernelWorld(UR3(), [ball_at(0.08)], margin=0.03)  # more than the 27 mm gap
    assert not world.is_state_valid(UPRIGHT)
    assert KernelWorld(UR3(), [ball_at(0.08)], margin=0.01).is_state_valid(UPRIGHT)


def test_states_near_the_exempt_start_are_checked_without_margin():
    world = KernelWorld(UR3(), [ball_at(0.08)], margin=0.03, exempt=UPRIGHT, exempt_radius=0.1)
    assert world.is_state_valid(UPRIGHT)
    moved = UPRIGHT + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.2])  # wrist 3: the tube stays
    assert not world.is_state_valid(moved)


def test_edge_leaving_the_exempt_start_needs_the_margin_outside_the_exemption():
    world = KernelWorld(UR3(), [ball_at(0.08)], margin=0.03, exempt=UPRIGHT, exempt_radius=0.1)
    inside = UPRIGHT + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.05])
    assert world.is_motion_valid(UPRIGHT, inside)
    assert not world.is_motion_valid(UPRIGHT, UPRIGHT + np.array([0, 0, 0, 0, 0, 0.2]))


def test_folded_elbow_is_a_self_collision():
    world = KernelWorld(UR3(), [])
    assert world.is_state_valid(UPRIGHT)
    assert not world.is_state_valid(UPRIGHT + np.array([0, 0, 2.9, 0, 0, 0]))


def test_configuration_outside_joint_limits_is_invalid():
    q = UPRIGHT.copy()
    q[2] = 3.2
    assert not KernelWorld(UR3(), []).is_state_valid(q)


def _numpy_world_clearance(world: KernelWorld, q: np.ndarray) -> float:
    """Reference: every sphere of every world-checked link against every obstacle."""
    m = world.model
    centres = world.sphere_centres(q)
    d = point_distances(world.records, centres) - m.sph[:, 3:4]
    rows = [d[s0:s1] for s0, s1, _, checked in m.link_i if checked]
    return float(np.vstack(rows).min())


def test_the_grid_finds_the_same_collisions_as_visiting_every_obstacle():
    rng = np.random.default_rng(5)
    balls = [
        sphere_obstacle(f"fruits[{i}]", Sphere(center=tuple(c), radius=0.03))
        for i, c in enumerate(rng.uniform([-0.6, -0.6, 0.0], [0.6, 0.6, 0.7], size=(300, 3)))
    ]
    world = KernelWorld(UR3(), balls, self_collision=False)
    assert len(world._grid.cell_items) > 0  # the grid is in use
    for q in rng.uniform(world.robot.lower, world.robot.upper, size=(300, 6)):
        reference = _numpy_world_clearance(world, q)
        assert world.is_state_valid(q) is (reference > 0.0)
        clear, _ = world.clearances(q)
        if reference <= 0.0:
            assert clear <= 0.0
        else:  # exact, or a far link's bounding-sphere distance: a lower bound
            assert 0.0 < clear <= min(reference, world._grid.cap) + 1e-12


# -- edges ----------------------------------------------------------------------------------
def test_edge_through_a_thin_obstacle_is_invalid_though_both_ends_are_free():
    angle = np.pi / 4
    centre = (-0.1198 * math.sin(angle), 0.1198 * math.cos(angle), TUBE_Z)
    world = KernelWorld(UR3(), [sphere_obstacle("ball", Sphere(center=centre, radius=0.01))])
    a, b = UPRIGHT.copy(), UPRIGHT.copy()
    b[0] = 2 * angle
    assert world.is_state_valid(a) and world.is_state_valid(b)
    assert not world.is_motion_valid(a, b)


def test_far_from_obstacles_an_edge_needs_fewer_states_than_the_coal_grid():
    world = KernelWorld(UR3(), [])
    a = UPRIGHT.copy()
    b = UPRIGHT + np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.5])  # coal: 10 intervals, 11 states
    world.reset_counters()
    assert world.is_motion_valid(a, b)
    assert world.motion_checks == 1
    assert world.state_checks < 11


def test_first_invalid_motion_and_path_validity():
    angle = np.pi / 4
    centre = (-0.1198 * math.sin(angle), 0.1198 * math.cos(angle), TUBE_Z)
    world = KernelWorld(UR3(), [sphere_obstacle("ball", Sphere(center=centre, radius=0.01))])
    step = np.array([0.2, 0, 0, 0, 0, 0])
    targets = np.array([UPRIGHT + step, UPRIGHT - step, UPRIGHT + 4 * step, UPRIGHT])
    assert world.first_invalid_motion(UPRIGHT, targets) == 2
    assert world.first_invalid_motion(UPRIGHT, targets[:2]) == 2
    assert world.is_path_valid(np.array([UPRIGHT, UPRIGHT - step, UPRIGHT - 2 * step]))
    assert not world.is_path_valid(np.array([UPRIGHT - step, UPRIGHT + 4 * step]))


# -- against coal, the exact reference -----------------------------------------------------
@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_seed=st.integers(0, 400), state_seed=st.integers(0, 2**31))
def test_a_state_the_kernel_calls_free_coal_calls_free(scene_seed, state_seed):
    scene = random_scene(scene_seed)
    kernel, exact = KernelWorld.from_scene(scene), ArmWorld.from_scene(scene)
    rng = np.random.default_rng(state_seed)
    for q in rng.uniform(kernel.robot.lower, kernel.robot.upper, size=(100, 6)):
        if kernel.is_state_valid(q):
            assert exact.is_state_valid(q), q


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_seed=st.integers(0, 400), edge_seed=st.integers(0, 2**31))
def test_a_certified_free_edge_is_free_under_coal_at_a_fine_resolution(scene_seed, edge_seed):
    scene = random_scene(scene_seed)
    kernel = KernelWorld.from_scene(scene)
    fine = ArmWorld.from_scene(scene, resolution=0.005)
    rng = np.random.default_rng(edge_seed)
    start = np.asarray(scene.robot.start)
    for _ in range(20):
        d = rng.normal(size=6)
        end = start + 0.6 * d / np.linalg.norm(d)
        if kernel.is_motion_valid(start, end):
            assert fine.is_motion_valid(start, end)


def test_path_states_are_each_segments_ends_and_interior_at_the_resolution():
    # per segment a -> b: n = ceil(max |b - a| / resolution) (at least 1) and the states
    # a + (k / n) (b - a), k = 1 .. n, after the first vertex (the coal checker's own grid)
    kernel = KernelWorld.from_scene(random_scene(2))
    rng = np.random.default_rng(3)
    path = np.vstack([rng.uniform(-2, 2, size=(4, 6)), np.zeros((2, 6))])  # ends on a repeat
    path[2] = path[1] + 0.01  # a segment shorter than the resolution: one step
    expected = [path[0]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, math.ceil(float(np.max(np.abs(b - a))) / kernel.resolution))
        expected += [a + (k / n) * (b - a) for k in range(1, n + 1)]
    states = kernel.path_states(path)
    assert np.array_equal(states, np.array(expected))
    assert np.array_equal(kernel.path_states(path[:1]), path[:1])
    hand = kernel.path_states(np.array([[0.0] * 6, [0.12] + [0.0] * 5]))  # 0.12 / 0.05: 3 steps
    assert np.allclose(hand[:, 0], [0.0, 0.04, 0.08, 0.12]) and np.all(hand[:, 1:] == 0.0)


def test_local_coal_world_agrees_with_the_whole_coal_world_along_a_path():
    scene = random_scene(2)
    kernel, exact = KernelWorld.from_scene(scene), ArmWorld.from_scene(scene)
    rng = np.random.default_rng(2)
    path = np.vstack([scene.robot.start, rng.uniform(-2, 2, size=(3, 6))])
    states = kernel.path_states(path)
    local = kernel.local_coal_world(states)
    assert len(local.obstacles) <= len(exact.obstacles)
    assert [local.is_state_valid(q) for q in states] == [exact.is_state_valid(q) for q in states]


def test_same_seed_same_plan_with_the_kernel():
    import workbench

    scene = random_scene(3)
    a = workbench.plan(scene, planner="irrt", seed=4, checker="kernel")
    b = workbench.plan(scene, planner="irrt", seed=4, checker="kernel")
    assert a.success and a.stats["checker"] == "kernel" and a.stats["certified_edges"]
    assert np.array_equal(a.path, b.path) and np.array_equal(a.smoothed_path, b.smoothed_path)
    assert a.stats["coal_recheck_valid"]


def test_scene_records_match_the_records_of_the_coal_obstacles():
    from workbench.world.kernel_world import SceneObstacles
    from workbench.world.shapes import scene_obstacles

    scene = random_scene(7)
    lazy = SceneObstacles(scene)
    coal_records, _ = obstacle_records(scene_obstacles(scene))
    np.testing.assert_allclose(lazy.records(), coal_records, atol=1e-12)
    assert lazy.names == [o.name for o in scene_obstacles(scene)]


def test_worlds_on_one_base_share_one_arm_model_and_plan_as_a_freshly_built_one():
    import workbench
    from workbench.world import kernel_world

    scene = random_scene(3)
    a, b = KernelWorld.from_scene(scene), KernelWorld.from_scene(scene)
    assert a.model is b.model and a._shared[4] is b._shared[4]
    cached = workbench.plan(scene, planner="irrt", seed=4, checker="kernel")
    kernel_world._ARM_MODELS.clear()
    fresh = workbench.plan(scene, planner="irrt", seed=4, checker="kernel")
    assert cached.success and np.array_equal(cached.smoothed_path, fresh.smoothed_path)
    assert np.array_equal(cached.path, fresh.path)


def test_a_world_on_another_base_gets_its_own_arm_model():
    scene = random_scene(3)
    a = KernelWorld.from_scene(scene)
    moved = UR3(
        a.robot.base @ np.array([[1, 0, 0, 0.2], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1.0]])
    )
    b = KernelWorld(moved, [])
    assert a.model is not b.model
    assert np.array_equal(b.model.frames0[0], moved.base)
    assert np.array_equal(a.model.frames0[0], a.robot.base)
    assert KernelWorld(moved, [], self_collision=False).model.self_pairs.shape == (0, 2)


def test_compiled_frame_positions_are_pinocchios():
    from workbench.robot import CAMERA, TCP, TOOL0
    from workbench.world.kernel_world import frame_positions

    robot = UR3(pose_from_xyz_rpy((0.1, -0.2, 0.3), (0.0, 0.1, 0.5)))
    qs = np.random.default_rng(5).uniform(-np.pi, np.pi, size=(50, 6))
    for frame in (CAMERA, TOOL0, TCP):
        expected = np.array([robot.frame_pose(q, frame)[:3, 3] for q in qs])
        assert np.allclose(frame_positions(robot, qs, frame), expected, atol=1e-12)
    assert frame_positions(robot, np.zeros((0, 6)), CAMERA).shape == (0, 3)
