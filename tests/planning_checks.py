"""Reusable checks and worlds for planner tests (point spaces now; the UR3 joint-space tests
can call the same `assert_valid_plan` with an ArmWorld)."""

from __future__ import annotations

import numpy as np

from workbench.planners import PlanResult, Status
from workbench.world.points import PointWorld


def assert_valid_plan(result: PlanResult, checker, start, goal, *, atol: float = 0.0) -> None:
    """A successful result's path starts at start, ends at goal, and every edge is valid."""
    assert result.status is Status.SUCCESS, result.status
    path = result.path
    assert path.ndim == 2 and path.shape[0] >= 2
    np.testing.assert_allclose(path[0], start, atol=atol, rtol=0)
    np.testing.assert_allclose(path[-1], goal, atol=atol, rtol=0)
    for a, b in zip(path[:-1], path[1:], strict=True):
        assert checker.is_motion_valid(a, b), (a, b)


def assert_path_valid(path: np.ndarray, checker) -> None:
    for a, b in zip(path[:-1], path[1:], strict=True):
        assert checker.is_motion_valid(a, b), (a, b)


def assert_same_result(r1: PlanResult, r2: PlanResult) -> None:
    """Bit-identical outcome (everything but wall-clock time)."""
    assert r1.status is r2.status
    assert np.array_equal(r1.path, r2.path)
    assert np.array_equal(r1.tree.nodes, r2.tree.nodes)
    assert np.array_equal(r1.tree.parents, r2.tree.parents)
    assert np.array_equal(r1.tree.collided, r2.tree.collided)
    d1, d2 = r1.stats.to_dict(), r2.stats.to_dict()
    d1.pop("planning_time_s")
    d2.pop("planning_time_s")
    assert d1 == d2


def maze_2d(resolution: float = 0.25) -> PointWorld:
    """A 100 x 100 maze of three walls with alternating gaps; start (5, 5), goal (95, 95)."""
    return PointWorld(
        [0, 0],
        [100, 100],
        box_mins=[[20, 0], [45, 25], [70, 0]],
        box_maxs=[[25, 80], [50, 100], [75, 80]],
        disc_centers=[[60, 40], [85, 90]],
        disc_radii=[6, 4],
        resolution=resolution,
    )


MAZE_START = np.array([5.0, 5.0])
MAZE_GOAL = np.array([95.0, 95.0])


def discs_world(dim: int, resolution: float = 0.5) -> PointWorld:
    """Fruit-like discs/balls on the diagonal of a 100-unit box (like the Table 1 scenes)."""
    c = [[30.0] * dim, [52.0] * dim, [72.0] * dim]
    c[1][0] -= 4.0
    return PointWorld(
        [0] * dim, [100] * dim, disc_centers=c, disc_radii=[12, 14, 10], resolution=resolution
    )
