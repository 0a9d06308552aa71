"""`try_direct`: every planner may first try the straight start -> goal motion."""

from __future__ import annotations

import numpy as np
import pytest
from planning_checks import MAZE_GOAL, MAZE_START, maze_2d

from workbench.planners import PLANNERS, Status, make_planner

# In the maze the straight line crosses the walls; near the start the space is open.
NEAR = MAZE_START + np.array([3.0, 4.0])  # 5 units away, free line


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_a_free_straight_motion_is_returned_without_sampling(name):
    w = maze_2d()
    assert w.is_motion_valid(MAZE_START, NEAR)
    res = make_planner(name, try_direct=True).plan(
        w.space, w, MAZE_START, NEAR, np.random.default_rng(1)
    )
    assert res.status is Status.SUCCESS
    np.testing.assert_array_equal(res.path, np.stack([MAZE_START, NEAR]))
    assert res.stats.samples == 0 and res.stats.iterations == 0
    assert res.stats.path_cost == pytest.approx(5.0)  # 3-4-5 triangle
    assert res.tree.nodes.shape == (2, 2) and res.tree.parents.tolist() == [-1, 0]


@pytest.mark.parametrize("name", sorted(PLANNERS))
def test_a_blocked_straight_motion_leaves_the_planner_s_run_unchanged(name):
    w = maze_2d()
    assert not w.is_motion_valid(MAZE_START, MAZE_GOAL)
    plain, tried = (
        make_planner(name, step=5.0, try_direct=flag).plan(
            w.space, w, MAZE_START, MAZE_GOAL, np.random.default_rng(4)
        )
        for flag in (False, True)
    )
    np.testing.assert_array_equal(tried.path, plain.path)
    assert tried.stats.samples == plain.stats.samples
    assert tried.stats.motion_checks == plain.stats.motion_checks + 1


def test_try_direct_must_be_a_boolean():
    with pytest.raises(ValueError, match="try_direct"):
        make_planner("irrt", try_direct="yes")
