"""Planner invariants in the UR3's joint space on random orchard scenes (hypothesis)."""

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import workbench
from workbench.scene import random_scene

PLANNERS = ["irrt", "rrt", "rrt-connect", "rrt-star", "rrt-star-connect", "informed-rrt-star"]
SETTINGS = settings(
    max_examples=12, deadline=None, derandomize=True, suppress_health_check=[HealthCheck.too_slow]
)


@SETTINGS
@given(scene_seed=st.integers(0, 40), planner=st.sampled_from(PLANNERS), seed=st.integers(0, 99))
def test_every_returned_path_is_a_valid_motion_from_start_to_goal(scene_seed, planner, seed):
    scene = random_scene(scene_seed)
    out = workbench.plan(scene, planner=planner, seed=seed, max_iterations=4000)
    if out.status != "success":
        assert out.status in ("budget_exhausted", "goal_unreachable", "goal_in_collision")
        return
    world = out.world
    for path in (out.path, out.shortcut_path, out.smoothed_path):
        np.testing.assert_array_equal(path[0], scene.robot.start)
        np.testing.assert_allclose(path[-1], out.goal, atol=1e-12)
        for a, b in zip(path[:-1], path[1:], strict=True):
            assert world.is_motion_valid(a, b)
    s = out.stats
    assert s["shortcut_path_cost_rad"] <= s["raw_path_cost_rad"] + 1e-9
    assert s["path_cost_rad"] <= s["shortcut_path_cost_rad"] + 1e-9


@settings(max_examples=4, deadline=None, derandomize=True)
@given(scene_seed=st.integers(0, 40), planner=st.sampled_from(PLANNERS))
def test_same_seed_same_plan_in_joint_space(scene_seed, planner):
    scene = random_scene(scene_seed)
    a = workbench.plan(scene, planner=planner, seed=3, max_iterations=3000)
    b = workbench.plan(scene, planner=planner, seed=3, max_iterations=3000)
    assert a.status == b.status
    assert np.array_equal(a.smoothed_path, b.smoothed_path)
    assert np.array_equal(a.raw.tree.nodes, b.raw.tree.nodes)
