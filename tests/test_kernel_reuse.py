"""The kernel's reuse of a free state's clearances (an edge from a state another free edge
ended at, a path's vertices, a shortcut's origin): the same answers, fewer states."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import workbench
from workbench.kernel.arm import on_edge
from workbench.robot import UR3
from workbench.scene import random_scene
from workbench.world import KernelWorld

UPRIGHT = np.array([0.0, -np.pi / 2, 0.0, -np.pi / 2, 0.0, 0.0])
SMALL = np.array([0.01, -0.01, 0.01, 0.0, 0.01, 0.0])  # far from self-contact in an empty world


def test_an_edge_ends_at_q1_itself_where_q0_plus_dq_rounds_elsewhere():
    q0 = np.full(6, 0.1)
    q1 = np.array([-0.3, 0.7, 1e-17, 3.3, -2.9, 0.2])
    dq = q1 - q0
    assert not np.array_equal(q0 + dq, q1)  # the reason for the rule: 0.1 + (1e-17 - 0.1) == 0
    q = np.empty(6)
    on_edge(q0, q1, dq, 1.0, q)
    assert np.array_equal(q, q1)
    on_edge(q0, q1, dq, 0.0, q)
    assert np.array_equal(q, q0)
    on_edge(q0, q1, dq, 0.25, q)
    assert np.array_equal(q, q0 + 0.25 * dq)


def test_a_path_check_evaluates_each_vertex_once():
    world = KernelWorld(UR3(), [])
    path = UPRIGHT + np.arange(5)[:, None] * SMALL
    world.reset_counters()
    assert world.is_path_valid(path)
    assert world.motion_checks == 4
    assert world.state_checks == 5  # segment by segment: 8


def test_a_shortcut_batch_evaluates_its_origin_once():
    world = KernelWorld(UR3(), [])
    targets = UPRIGHT + np.arange(1, 4)[:, None] * SMALL
    world.reset_counters()
    assert world.first_invalid_motion(UPRIGHT, targets) == 3
    assert world.state_checks == 4  # one edge at a time: 6


def test_an_edge_from_the_end_of_a_free_edge_evaluates_one_state():
    world = KernelWorld(UR3(), [])
    a, b, c = UPRIGHT, UPRIGHT + SMALL, UPRIGHT + 2 * SMALL
    assert world.is_motion_valid(a, b)
    before = world.state_checks
    assert world.is_motion_valid(b, c)
    assert world.state_checks - before == 1


def test_reset_counters_forgets_the_free_states():
    world = KernelWorld(UR3(), [])
    a, b, c = UPRIGHT, UPRIGHT + SMALL, UPRIGHT + 2 * SMALL
    assert world.is_motion_valid(a, b)
    world.reset_counters()  # as every plan starts: its cost does not depend on earlier queries
    assert world.is_motion_valid(b, c)
    assert world.state_checks == 2


def test_an_edge_the_exact_fallback_decided_is_not_decided_again():
    scene = random_scene(3)
    world = KernelWorld.from_scene(scene)
    rng = np.random.default_rng(0)
    start = np.asarray(scene.robot.start, dtype=float)
    for _ in range(50):  # seed 3: the fourth such edge is one the spheres leave to the fallback
        end = start + rng.normal(scale=0.6, size=6)
        before = world.exact_states
        verdict = world.is_motion_valid(start, end)
        if world.exact_states > before:
            break
    assert world.exact_states > before
    decided = world.exact_states
    assert world.is_motion_valid(start, end) == verdict
    assert world.exact_states == decided
    fresh = KernelWorld.from_scene(scene)
    fresh.remember = False
    assert fresh.is_motion_valid(start, end) == verdict


@pytest.mark.parametrize("planner", ["irrt", "rrt-connect"])
@pytest.mark.parametrize("scene_seed", [0, 5])
def test_reusing_free_states_changes_no_plan(monkeypatch, planner, scene_seed):
    scene = random_scene(scene_seed)
    reused = workbench.plan(scene, planner=planner, seed=1, checker="kernel")
    monkeypatch.setattr(KernelWorld, "remember", False)
    fresh = workbench.plan(scene, planner=planner, seed=1, checker="kernel")
    assert reused.success and fresh.success
    for field in ("path", "shortcut_path", "smoothed_path", "trajectory"):
        assert np.array_equal(getattr(reused, field), getattr(fresh, field)), field
    assert reused.stats["collision_checks"] < fresh.stats["collision_checks"]


@settings(max_examples=10, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scene_seed=st.integers(0, 400), walk_seed=st.integers(0, 2**31))
def test_a_random_walk_gets_the_same_answers_with_and_without_reuse(scene_seed, walk_seed):
    """Edges from states already met (a tree's pattern): each answer as a fresh world's."""
    scene = random_scene(scene_seed)
    reusing = KernelWorld.from_scene(scene)
    fresh = KernelWorld.from_scene(scene)
    fresh.remember = False
    rng = np.random.default_rng(walk_seed)
    nodes = [np.asarray(scene.robot.start, dtype=float)]
    for _ in range(40):
        a = nodes[int(rng.integers(len(nodes)))]
        b = a + rng.normal(scale=0.15, size=6)
        answer = reusing.is_motion_valid(a, b)
        assert answer == fresh.is_motion_valid(a, b)
        if answer:
            nodes.append(b)
    path = np.array(nodes if len(nodes) > 1 else nodes * 2)  # valid or not, the same answer
    by_edges = all(fresh.is_motion_valid(p, r) for p, r in zip(path[:-1], path[1:], strict=True))
    assert reusing.is_path_valid(path) == by_edges
    first = next((k for k, r in enumerate(path) if not fresh.is_motion_valid(path[0], r)), None)
    assert reusing.first_invalid_motion(path[0], path) == (len(path) if first is None else first)


def test_a_full_store_starts_again_and_keeps_the_answers(monkeypatch):
    import workbench.world.kernel_world as kernel_world

    monkeypatch.setattr(kernel_world, "REMEMBERED", 2)
    scene = random_scene(4)
    small = KernelWorld.from_scene(scene)
    fresh = KernelWorld.from_scene(scene)
    fresh.remember = False
    rng = np.random.default_rng(4)
    q = np.asarray(scene.robot.start, dtype=float)
    for _ in range(12):  # a chain: each edge starts where the last ended, through the wrap
        end = q + rng.normal(scale=0.1, size=6)
        assert small.is_motion_valid(q, end) == fresh.is_motion_valid(q, end)
        q = end if fresh.is_motion_valid(q, end) else q
    assert len(small._free_states) <= 2
    assert small.state_checks < fresh.state_checks
