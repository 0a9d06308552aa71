"""The kernel world's exact fallback (workbench.world.exact): where the padded spheres touch an
obstacle, the true shapes decide, so the kernel's states are coal's and its edges stay certified.

Hand-made cases use the upright arm's upper-arm tube (axis x = 0, y = 0.1198, radius 0.033)
and a ball beside it; random cases are checked against coal, the exact reference."""

import coal
import numpy as np
import pinocchio as pin
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from workbench import api
from workbench.kernel import arm as K
from workbench.kernel import certify as C
from workbench.kernel.geometry import point_distances
from workbench.robot import UR3
from workbench.robot.ur3 import collision_geometry
from workbench.scene import random_scene
from workbench.scene.model import Sphere
from workbench.world import ArmWorld, KernelWorld, SphereWorld
from workbench.world.exact import (
    OUTSIDE,
    CompiledFallback,
    ExactFallback,
    ExactParts,
    inscribed_radius,
)
from workbench.world.shapes import sphere_obstacle

UPRIGHT = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0])
TUBE_X, TUBE_Y, TUBE_Z, TUBE_R = 0.0, 0.1198, 0.27, 0.033
BALL_R = 0.02


def ball_with_gap(gap: float):
    """A ball beside the tube, `gap` (m) from its true surface."""
    x = TUBE_X + TUBE_R + BALL_R + gap
    return [sphere_obstacle("ball", Sphere(center=(x, TUBE_Y, TUBE_Z), radius=BALL_R))]


# -- hand-made cases ------------------------------------------------------------------------
def test_a_state_whose_spheres_touch_but_whose_shapes_do_not_is_free():
    ball = ball_with_gap(0.001)  # 1 mm: inside the spheres' 2.6 mm overhang of the tube
    assert SphereWorld(UR3(), ball).clearances(UPRIGHT)[0] < 0.0  # the spheres touch
    assert KernelWorld(UR3(), ball).is_state_valid(UPRIGHT)


def test_a_state_whose_true_shape_touches_is_a_collision():
    assert not KernelWorld(UR3(), ball_with_gap(-0.001)).is_state_valid(UPRIGHT)


def test_an_edge_along_a_ball_within_the_padding_is_certified_on_the_true_shapes():
    ball = ball_with_gap(0.001)
    wrists = UPRIGHT + np.array([0.0, 0.0, 0.0, 0.8, 0.8, 0.8])  # the tube stays where it is
    assert not SphereWorld(UR3(), ball).is_motion_valid(UPRIGHT, wrists)
    assert KernelWorld(UR3(), ball).is_motion_valid(UPRIGHT, wrists)
    assert ArmWorld(UR3(), ball, resolution=0.005).is_motion_valid(UPRIGHT, wrists)


def test_an_edge_that_sweeps_the_tube_through_the_ball_is_invalid():
    ball = ball_with_gap(0.001)
    swung = UPRIGHT.copy()
    swung[0] = -1.2  # base rotation: the tube swings through the ball and out past it
    world = KernelWorld(UR3(), ball)
    assert world.is_state_valid(UPRIGHT) and world.is_state_valid(swung)
    assert not world.is_motion_valid(UPRIGHT, swung)
    assert not ArmWorld(UR3(), ball, resolution=0.005).is_motion_valid(UPRIGHT, swung)


def test_a_ball_a_millimetre_into_the_tube_collides_without_asking_coal():
    # The tube's middle spheres overhang it by 2.6 mm and their inner spheres are the tube's
    # own radius: 1 mm into the true shape, the inner sphere touches and the kernel decides.
    world = KernelWorld(UR3(), ball_with_gap(-0.001))
    wrists = UPRIGHT + np.array([0.0, 0.0, 0.0, 0.8, 0.8, 0.8])
    assert not world.is_motion_valid(wrists, UPRIGHT)
    assert not world.is_state_valid(UPRIGHT)
    assert world.exact_distance_calls == 0


def test_spheres_checker_is_the_kernel_without_fallback():
    world = SphereWorld(UR3(), ball_with_gap(0.001))
    assert world.checker == "spheres" and not world.exact_fallback
    assert not world.is_state_valid(UPRIGHT)
    assert world.copy().checker == "spheres"


def test_the_fallback_counts_its_states_and_coal_calls():
    world = KernelWorld(UR3(), ball_with_gap(0.001))
    world.is_state_valid(UPRIGHT)
    assert world.exact_states == 1 and world.exact_distance_calls >= 1
    world.reset_counters()
    assert world.exact_states == 0 and world.exact_distance_calls == 0


# -- inner spheres --------------------------------------------------------------------------
def test_inscribed_radius_by_hand():
    cylinder = coal.Cylinder(0.03, 0.1)  # radius 3 cm, half length 5 cm, axis z
    assert inscribed_radius(cylinder, np.array([0.01, 0.0, 0.02])) == pytest.approx(0.02)
    assert inscribed_radius(cylinder, np.array([0.0, 0.0, 0.045])) == pytest.approx(0.005)
    assert inscribed_radius(cylinder, np.array([0.0, 0.04, 0.0])) < 0.0
    box = coal.Box(0.08, 0.02, 0.04)  # half sides 4, 1, 2 cm
    assert inscribed_radius(box, np.array([0.01, 0.0, 0.015])) == pytest.approx(0.005)
    assert inscribed_radius(box, np.array([0.0, 0.0, 0.0])) == pytest.approx(0.01)


def test_every_inner_sphere_lies_inside_its_parts_true_shape():
    model = SphereWorld(UR3()).model
    parts = ExactParts(model)
    directions = np.random.default_rng(0).normal(size=(40, 3))
    directions /= np.linalg.norm(directions, axis=1, keepdims=True)
    probe, request = coal.Sphere(1e-9), coal.DistanceRequest()
    for k, (s0, s1) in enumerate(model.link_i[:, :2]):
        M = parts.placement[k]
        shape_pose = coal.Transform3s(M[:3, :3], M[:3, 3])
        for s in range(s0, s1):
            centre, radius = parts.inner[s, :3], parts.inner[s, 3]
            if radius == OUTSIDE:
                continue
            for point in centre + radius * directions:  # on the inner sphere's surface
                at = coal.Transform3s(np.eye(3), point)
                d = coal.distance(parts.geometry[k], shape_pose, probe, at, request,
                                  coal.DistanceResult())  # fmt: skip
                assert d <= 1e-9, (model.link_names[k], s, d)


# -- compiled helpers against numpy references ----------------------------------------------
def test_segment_test_by_hand():
    # Entry 0: 0.01 m at 0.1 m per unit t lasts 0.1, 0.02 m lasts 0.2: free up to length 0.3.
    # Entry 1: exact at b (NaN at a): 0.03 / 0.2 (exact bound) + 0.04 / 0.1 = 0.55.
    a_clear, a_exact = np.array([0.01, 0.04]), np.array([np.nan, np.nan])
    b_clear, b_exact = np.array([0.02, -0.01]), np.array([np.nan, 0.03])
    unit_spheres, unit_exact = np.array([0.1, 0.1]), np.array([0.15, 0.2])
    zero, out = np.zeros(2), np.empty(2, dtype=np.int64)
    args = (a_clear, a_exact, b_clear, b_exact, unit_spheres, unit_exact)
    assert K.segment_failing(*args, zero, zero, 0.29, out) == 0
    n = K.segment_failing(*args, zero, zero, 0.31, out)
    assert list(out[:n]) == [0]
    n = K.segment_failing(*args, zero, zero, 0.56, out)
    assert list(out[:n]) == [0, 1]
    # A shift (an exempt end's margin) of 0.005 at a: entry 0 lasts 0.05 + 0.2 = 0.25.
    n = K.segment_failing(*args, np.array([0.005, 0.0]), zero, 0.26, out)
    assert list(out[:n]) == [0]
    # A clearance <= 0 at an end never certifies.
    n = K.segment_failing(a_clear, a_exact, b_clear, np.full(2, np.nan), *args[4:], zero, zero,
                          0.01, out)  # fmt: skip
    assert list(out[:n]) == [1]


def test_part_poses_are_pinocchios_geometry_placements():
    robot = UR3()
    world = KernelWorld(robot, [])
    parts = ExactParts(world.model)
    gm = collision_geometry()
    gd = gm.createData()
    rng = np.random.default_rng(3)
    for q in rng.uniform(-np.pi, np.pi, size=(5, 6)):
        T = np.empty((7, 3, 4))
        K.forward(q, world.model.frames0, world.model.axes, world.model.sph, world.model.link_i,
                  world.model.link_bound, T, np.empty((len(world.model.sph), 3)),
                  np.empty((len(world.model.link_i), 3)))  # fmt: skip
        poses = np.empty((len(world.model.link_i), 3, 4))
        K.part_poses(T, world.model.link_i, parts.placement, poses)
        pin.framesForwardKinematics(robot.model, robot.data, q)
        pin.updateGeometryPlacements(robot.model, robot.data, gm, gd)
        expected = {}
        for g, placed in zip(gm.geometryObjects, gd.oMg, strict=True):
            expected.setdefault(g.name.rsplit("_", 1)[0], []).append(placed.homogeneous[:3])
        seen: dict[str, int] = {}
        for k, name in enumerate(world.model.link_names):
            i = seen.get(name, 0)
            seen[name] = i + 1
            np.testing.assert_allclose(poses[k], expected[name][i], atol=1e-12)


def test_part_obstacles_are_those_within_reach_of_the_parts_spheres():
    scene = random_scene(5)
    world = KernelWorld.from_scene(scene)
    m, g = world.model, world._grid
    q = np.asarray(scene.robot.start, dtype=float)
    centres = world.sphere_centres(q)
    T, bounds = np.empty((7, 3, 4)), np.empty((len(m.link_i), 3))
    K.forward(q, m.frames0, m.axes, m.sph, m.link_i, m.link_bound, T, np.empty_like(centres),
              bounds)  # fmt: skip
    distances = point_distances(world.records, centres) - m.sph[:, 3:4]  # (spheres, obstacles)
    for k in range(len(m.link_i)):
        s0, s1 = m.link_i[k, :2]
        for delta in (0.01, 0.05, 0.2):
            expected = np.flatnonzero(distances[s0:s1].min(axis=0) <= delta)
            found = K.part_obstacles(k, centres, bounds, m.sph, m.link_i, m.link_bound,
                                     world.records, g.f, g.i, g.cell_start, g.cell_items,
                                     g.global_items, delta)  # fmt: skip
            assert list(found) == list(expected)


# -- against coal, the exact reference ------------------------------------------------------
@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_seed=st.integers(0, 400), state_seed=st.integers(0, 2**31))
def test_the_kernel_calls_a_state_free_exactly_when_coal_does(scene_seed, state_seed):
    scene = random_scene(scene_seed)
    kernel, coal_world = KernelWorld.from_scene(scene), ArmWorld.from_scene(scene)
    rng = np.random.default_rng(state_seed)
    for q in rng.uniform(kernel.robot.lower, kernel.robot.upper, size=(150, 6)):
        free = kernel.is_state_valid(q)
        if free != coal_world.is_state_valid(q):
            # coal's collide and distance can disagree (scene 0 has a cylinder 49 mm deep in
            # a box that collide misses): then the kernel must side with the distance
            assert not free and _coal_min_distance(coal_world, q) <= 0.0, q


def _coal_min_distance(world: ArmWorld, q: np.ndarray) -> float:
    model, data = world.geometry_model, world.geometry_data
    pin.computeDistances(world.robot.model, world.robot.data, model, data, q)
    return min(data.distanceResults[i].min_distance for i in range(len(model.collisionPairs)))


@settings(max_examples=12, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_seed=st.integers(0, 400), state_seed=st.integers(0, 2**31))
def test_a_state_whose_inner_spheres_touch_collides_under_coal(scene_seed, state_seed):
    scene = random_scene(scene_seed)
    spheres, coal_world = SphereWorld.from_scene(scene), ArmWorld.from_scene(scene)
    inner = ExactParts(spheres.model).inner
    m = spheres.model
    clear = np.empty(len(m.link_i) + len(m.self_pairs))
    T, centres = np.empty((7, 3, 4)), np.empty((len(m.sph), 3))
    bounds = np.empty((len(m.link_i), 3))
    rng = np.random.default_rng(state_seed)
    for q in rng.uniform(spheres.robot.lower, spheres.robot.upper, size=(150, 6)):
        K.forward(q, m.frames0, m.axes, m.sph, m.link_i, m.link_bound, T, centres, bounds)
        if K.placed_clearance(inner, m.link_i, m.link_bound, m.self_pairs,
                              *spheres._world_args(), spheres._params, False, True, clear,
                              centres, bounds):  # fmt: skip
            assert not coal_world.is_state_valid(q), q


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_seed=st.integers(0, 400), edge_seed=st.integers(0, 2**31))
def test_an_edge_the_fallback_certifies_is_free_under_coal_at_a_fine_resolution(
    scene_seed, edge_seed
):
    """Edges between random free states near each other, where the spheres often touch."""
    scene = random_scene(scene_seed)
    kernel = KernelWorld.from_scene(scene)
    fine = ArmWorld.from_scene(scene, resolution=0.002)
    rng = np.random.default_rng(edge_seed)
    for _ in range(60):
        a = rng.uniform(kernel.robot.lower, kernel.robot.upper)
        b = a + rng.normal(scale=0.15, size=6)
        if kernel.is_motion_valid(a, b):
            assert fine.is_motion_valid(a, b), (a, b)


def test_a_start_the_spheres_call_colliding_is_planned_from_with_the_kernel():
    # Orchard scene 10: the start's spheres touch (its true shapes are clear, as generated).
    scene = random_scene(10)
    assert api.plan(scene, "irrt", seed=10, checker="spheres").status == "start_in_collision"
    result = api.plan(scene, "irrt", seed=10)
    assert result.success and result.stats["checker"] == "kernel"
    assert result.stats["coal_recheck_valid"]


# -- the compiled fallback against its Python + coal reference -------------------------------
def test_placed_part_shapes_are_pinocchios_geometry_placements():
    world = KernelWorld(UR3())
    m, parts = world.model, ExactParts(world.model)
    q = np.array([0.3, -1.1, 0.7, -0.4, 1.2, 0.5])
    T, centres, bounds = (
        np.empty((7, 3, 4)),
        np.empty((len(m.sph), 3)),
        np.empty((len(m.link_i), 3)),
    )
    K.forward(q, m.frames0, m.axes, m.sph, m.link_i, m.link_bound, T, centres, bounds)
    placed = np.empty_like(parts.records)
    C.place_parts(T, m.link_i, parts.records, placed)
    reference = np.empty((len(m.link_i), 3, 4))
    K.part_poses(T, m.link_i, parts.placement, reference)
    np.testing.assert_allclose(placed[:, 1:4], reference[:, :, 3], atol=1e-12)
    np.testing.assert_allclose(placed[:, 8:17].reshape(-1, 3, 3), reference[:, :, :3], atol=1e-12)


def test_the_kernel_world_runs_the_compiled_fallback_unless_the_reference_is_asked_for():
    ball = ball_with_gap(0.001)
    assert isinstance(KernelWorld(UR3(), ball)._exact, CompiledFallback)
    reference = KernelWorld(UR3(), ball, exact_reference=True)
    assert isinstance(reference._exact, ExactFallback)
    assert isinstance(reference.copy()._exact, ExactFallback)


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_seed=st.integers(0, 400), edge_seed=st.integers(0, 2**31))
def test_the_compiled_fallback_decides_states_and_edges_as_its_reference(scene_seed, edge_seed):
    """Short edges between random states, where the spheres often touch: the same verdicts,
    and on nearly every edge the same number of states (the same algorithm step for step).
    Not on every one: GJK here converges to 1e-9 m and coal to 1e-6, and coal's distance can
    report 0 for shapes its own collide calls apart (scene 0), so a state a hair's breadth
    from contact may collide in one and be bisected around in the other (scene 237 has an
    edge with 11 states against 12, scene 0 one with 15 against 1)."""
    scene = random_scene(scene_seed)
    compiled = KernelWorld.from_scene(scene)
    reference = KernelWorld(compiled.robot.copy(), compiled.obstacles, exact_reference=True)
    rng = np.random.default_rng(edge_seed)
    same_states = 0
    for _ in range(60):
        a = rng.uniform(compiled.robot.lower, compiled.robot.upper)
        b = a + rng.normal(scale=0.15, size=6)
        assert compiled.is_state_valid(a) == reference.is_state_valid(a), a
        before = compiled.exact_states, reference.exact_states
        assert compiled.is_motion_valid(a, b) == reference.is_motion_valid(a, b), (a, b)
        same_states += (compiled.exact_states - before[0]) == (reference.exact_states - before[1])
    assert same_states >= 57
