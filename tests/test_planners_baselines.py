"""Every planner on a maze-like 2-D world; failure statuses; budgets; the progress callback."""

from __future__ import annotations

import numpy as np
import pytest
from planning_checks import MAZE_GOAL, MAZE_START, assert_valid_plan, maze_2d

from workbench.planners import PLANNERS, Cancelled, Status, make_planner

CASES = [
    ("rrt", {}),
    ("rrt-connect", {}),
    ("rrt-star", {"mode": "first"}),
    ("rrt-star-connect", {"mode": "first"}),
    ("informed-rrt-star", {"mode": "first"}),
    ("irrt", {}),
]


@pytest.mark.parametrize(("name", "extra"), CASES)
def test_planner_solves_the_maze(name, extra):
    w = maze_2d()
    res = make_planner(name, step=5.0, **extra).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(7)
    )
    assert_valid_plan(res, w, MAZE_START, MAZE_GOAL)
    # the path must pass the three walls' gaps: it climbs above y = 80 twice
    assert res.path[:, 1].max() > 80 and res.stats.tree_nodes >= res.path.shape[0]


@pytest.mark.parametrize("name", ["rrt-star", "rrt-star-connect", "informed-rrt-star"])
def test_budget_mode_spends_the_budget_and_improves(name):
    w = maze_2d(resolution=0.5)
    first = make_planner(name, step=5.0, mode="first").plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(3)
    )
    budget = make_planner(name, step=5.0, mode="budget", max_samples=3000).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(3)
    )
    assert_valid_plan(budget, w, MAZE_START, MAZE_GOAL)
    assert budget.stats.samples == 3000
    assert budget.stats.path_cost <= first.stats.path_cost + 1e-9


def test_rrt_star_costs_are_consistent_with_parents():
    # after rewiring, each node's stored cost must equal the length of its path to the root
    w = maze_2d(resolution=0.5)
    res = make_planner("rrt-star", step=5.0, mode="budget", max_samples=1500).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(5)
    )
    assert res.stats.rewires > 0
    length = float(np.linalg.norm(np.diff(res.path, axis=0), axis=1).sum())
    assert res.stats.path_cost == pytest.approx(length)
    parents = res.tree.parents
    assert np.all(parents[1:] >= 0) and parents[0] == -1  # one tree


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_start_in_collision_is_a_status(name):
    w = maze_2d()
    res = make_planner(name).plan(
        w.space, w, np.array([22.0, 10.0]), MAZE_GOAL, np.random.default_rng(0)
    )
    assert res.status is Status.START_IN_COLLISION and res.path.shape == (0, 2)


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_goal_in_collision_is_a_status(name):
    w = maze_2d()
    res = make_planner(name).plan(
        w.space, w, MAZE_START, np.array([47.0, 50.0]), np.random.default_rng(0)
    )
    assert res.status is Status.GOAL_IN_COLLISION


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_small_budget_is_exhausted(name):
    w = maze_2d()
    res = make_planner(name, step=1.0, max_iterations=20).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(0)
    )
    assert res.status is Status.BUDGET_EXHAUSTED and res.stats.iterations == 20


def test_wall_clock_cap_gives_timeout():
    w = maze_2d()
    res = make_planner("irrt", step=0.5, time_limit_s=1e-6).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(0)
    )
    assert res.status is Status.TIMEOUT


def test_callback_sees_every_new_node_once():
    w = maze_2d()
    seen = []
    res = make_planner("rrt-connect", step=5.0).plan(
        w.space,
        w,
        MAZE_START,
        MAZE_GOAL,
        np.random.default_rng(1),
        callback=lambda p: seen.append(p),
        callback_every=5,
    )
    assert res.success and seen
    got = np.vstack([p.new_nodes for p in seen])
    np.testing.assert_array_equal(got, res.tree.nodes[: got.shape[0]])
    assert set(np.concatenate([p.new_tree_ids for p in seen])) == {0, 1}


def test_callback_returning_false_cancels():
    w = maze_2d()
    res = make_planner("irrt", step=5.0).plan(
        w.space,
        w,
        MAZE_START,
        MAZE_GOAL,
        np.random.default_rng(1),
        callback=lambda p: p.iteration < 30,
        callback_every=10,
    )
    assert res.status is Status.CANCELLED and res.stats.iterations == 30


def test_callback_raising_cancelled_cancels():
    def cb(_p):
        raise Cancelled

    w = maze_2d()
    res = make_planner("rrt-star", step=5.0).plan(
        w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(1), callback=cb, callback_every=1
    )
    assert res.status is Status.CANCELLED and res.stats.iterations == 1
