"""IRRT skips the density rule's nearest-neighbour query where the rule cannot reject (clamped
steering, Euclidean metric): same seeds give bit-identical results with the skip on and off."""

from __future__ import annotations

import numpy as np
import pytest
from planning_checks import MAZE_GOAL, MAZE_START, assert_same_result, discs_world, maze_2d

from workbench.api import make_problem
from workbench.planners import IRRT, IRRTOptions
from workbench.planners._core import Nodes
from workbench.planners.irrt import density_can_reject
from workbench.planners.space import Space
from workbench.scene import random_scene


class IRRTAlwaysQuerying(IRRT):
    """IRRT that runs the density rule's query even where it cannot reject."""

    skip_futile_density = False


@pytest.fixture
def nearest_calls(monkeypatch):
    """Counts `Nodes.nearest` calls (the only thing the skip may change)."""
    count = [0]
    original = Nodes.nearest

    def counted(self, q):
        count[0] += 1
        return original(self, q)

    monkeypatch.setattr(Nodes, "nearest", counted)
    return count


def plan_both(options, space, world, start, goal, seed, nearest_calls):
    calls = []
    results = []
    for planner in (IRRT(options), IRRTAlwaysQuerying(options)):
        nearest_calls[0] = 0
        results.append(planner.plan(space, world, start, goal, np.random.default_rng(seed)))
        calls.append(nearest_calls[0])
    return results, calls


def test_the_rule_can_reject_only_under_fixed_steps_or_weighted_metrics():
    plain = Space([0, 0], [1, 1])
    weighted = Space([0, 0], [1, 1], weights=[1.0, 2.0])
    assert not density_can_reject(plain, "clamped")
    assert density_can_reject(plain, "fixed")
    assert density_can_reject(weighted, "clamped")


@pytest.mark.parametrize("dim", [2, 3])
@pytest.mark.parametrize("before_collision", [False, True])
def test_skipping_the_query_changes_no_point_space_result(dim, before_collision, nearest_calls):
    world = discs_world(dim)
    space = world.space
    start, goal = np.full(dim, 5.0), np.full(dim, 95.0)
    options = IRRTOptions(step=5.0, density_before_collision=before_collision)
    skipped = 0
    for seed in range(40):
        (fast, full), (calls_fast, calls_full) = plan_both(
            options, space, world, start, goal, seed, nearest_calls
        )
        assert_same_result(fast, full)
        assert fast.stats.density_rejected == 0
        skipped += calls_full - calls_fast
    assert skipped > 0  # the skip did skip queries


def test_skipping_the_query_changes_no_ur3_result(nearest_calls):
    skipped = 0
    for scene_seed in range(6):
        scene = random_scene(scene_seed)
        problem = make_problem(scene, np.random.default_rng(scene_seed))
        assert problem.endpoint.success
        for seed in (0, 1):
            (fast, full), (calls_fast, calls_full) = plan_both(
                IRRTOptions(max_iterations=3000),
                problem.space,
                problem.world,
                problem.start,
                problem.goal,
                seed,
                nearest_calls,
            )
            assert_same_result(fast, full)
            skipped += calls_full - calls_fast
    assert skipped > 0


def test_the_query_still_runs_and_rejects_with_the_papers_fixed_step(nearest_calls):
    world = maze_2d()
    (fast, full), (calls_fast, calls_full) = plan_both(
        IRRTOptions(step=5.0, steer="fixed"),
        world.space,
        world,
        MAZE_START,
        MAZE_GOAL,
        2,
        nearest_calls,
    )
    assert_same_result(fast, full)
    assert calls_fast == calls_full
    assert fast.stats.density_rejected > 0
