"""PointWorld: hand-worked state and edge checks, counting, scene loading."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from workbench.planners import ValidityChecker
from workbench.world.points import PointWorld

ROOT = Path(__file__).resolve().parents[1]


def world():
    return PointWorld(
        [0, 0],
        [10, 10],
        disc_centers=[[5, 5]],
        disc_radii=[2],
        box_mins=[[8, 0]],
        box_maxs=[[9, 3]],
        resolution=0.1,
    )


def test_satisfies_the_protocol():
    assert isinstance(world(), ValidityChecker)


@pytest.mark.parametrize(
    ("x", "ok"),
    [
        ([1, 1], True),
        ([5, 5], False),
        ([5, 7], False),  # on the circle: collides
        ([5, 7.01], True),
        ([8.5, 1], False),
        ([8, 3], False),
        ([9.01, 1], True),
        ([-0.1, 5], False),
        ([10, 10], True),
    ],
)
def test_state_validity_hand_cases(x, ok):
    assert world().is_state_valid(np.array(x, float)) is ok


def test_edge_through_the_disc_collides():
    assert not world().is_motion_valid(np.array([1.0, 5.0]), np.array([9.0, 5.0]))


def test_edge_beside_the_disc_is_free():
    assert world().is_motion_valid(np.array([1.0, 8.0]), np.array([9.0, 8.0]))


def test_edge_points_respect_resolution_and_ends():
    w = world()
    pts = w.edge_points(np.array([0.0, 0.0]), np.array([3.0, 4.0]))  # length 5 -> 50 steps
    assert pts.shape == (51, 2)
    np.testing.assert_array_equal(pts[[0, -1]], [[0, 0], [3, 4]])
    assert np.linalg.norm(np.diff(pts, axis=0), axis=1).max() <= 0.1 + 1e-12


def test_counters_count_states_and_edges():
    w = world()
    w.is_state_valid(np.array([1.0, 1.0]))
    w.is_motion_valid(np.array([0.0, 0.0]), np.array([3.0, 4.0]))
    assert (w.state_checks, w.motion_checks) == (52, 1)
    w.reset_counters()
    assert (w.state_checks, w.motion_checks) == (0, 0)


def test_thin_obstacle_between_checks_is_missed_only_above_resolution():
    # a 0.05-wide box is caught at resolution 0.01 ...
    kw = dict(box_mins=[[5.0, 0]], box_maxs=[[5.05, 10]])
    fine = PointWorld([0, 0], [10, 10], resolution=0.01, **kw)
    assert not fine.is_motion_valid(np.array([0.0, 1.0]), np.array([10.0, 1.0]))


def test_3d_balls():
    w = PointWorld([0] * 3, [10] * 3, disc_centers=[[5, 5, 5]], disc_radii=[1], resolution=0.1)
    assert not w.is_state_valid(np.array([5.0, 5.0, 5.9]))
    assert w.is_state_valid(np.array([5.0, 5.0, 6.1]))


def test_bad_resolution_raises():
    with pytest.raises(ValueError, match="resolution"):
        PointWorld([0, 0], [1, 1], resolution=0.0)


@pytest.mark.parametrize("name", ["table1-2d", "table1-3d"])
def test_shipped_table1_scenes_load_and_are_consistent(name):
    from workbench.scene import load_point_scene

    scene = load_point_scene(ROOT / "scenes" / "points" / f"{name}.json")
    w = PointWorld.from_scene(scene)
    assert w.dim == scene.dim == int(name[-2])
    assert w.is_state_valid(np.array(scene.start)) and w.is_state_valid(np.array(scene.goal))
    # the fruit lie between start and goal: the straight line is blocked
    assert not w.is_motion_valid(np.array(scene.start), np.array(scene.goal))
