"""PointWorld: hand-worked state and exact edge checks, counting, scene loading."""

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


def test_counters_count_state_and_edge_queries():
    w = world()
    w.is_state_valid(np.array([1.0, 1.0]))
    w.is_motion_valid(np.array([0.0, 0.0]), np.array([3.0, 4.0]))
    assert (w.state_checks, w.motion_checks) == (1, 1)
    w.reset_counters()
    assert (w.state_checks, w.motion_checks) == (0, 0)


def test_thin_wall_is_never_crossed_whatever_the_resolution():
    # a 0.3 mm wall across a 100 mm square (issue 12): sampled at 0.5 mm it was crossed
    kw = dict(box_mins=[[50.0, 0.0]], box_maxs=[[50.3, 100.0]])
    coarse = PointWorld([0, 0], [100, 100], resolution=0.5, **kw)
    assert not coarse.is_motion_valid(np.array([10.2, 37.0]), np.array([90.0, 61.0]))


def test_edge_grazing_a_disc_by_a_hair_is_free_and_touching_it_collides():
    # disc at (5, 5), r = 2: the horizontal line y = 7 touches it at (5, 7) (closed: collides)
    w = world()
    assert not w.is_motion_valid(np.array([1.0, 7.0]), np.array([7.0, 7.0]))
    assert w.is_motion_valid(np.array([1.0, 7.0 + 1e-9]), np.array([7.0, 7.0 + 1e-9]))


def test_edge_touching_a_box_corner_collides():
    # the box [8, 9] x [0, 3]: the diagonal through its corner (8, 3) touches it
    w = world()
    assert not w.is_motion_valid(np.array([7.0, 4.0]), np.array([9.0, 2.0]))
    assert not w.is_motion_valid(np.array([7.0, 4.0]), np.array([8.5, 2.5]))
    assert w.is_motion_valid(np.array([7.0, 4.0]), np.array([7.9, 3.05]))


def test_edge_along_a_box_face_collides():
    w = world()
    assert not w.is_motion_valid(np.array([8.0, 5.0]), np.array([8.0, 2.5]))


def test_tiny_disc_on_a_long_edge_at_wide_bounds():
    # bounds +-1e6, a 1 mm-radius disc in the middle of a 2e6-long edge (issue 12: flown through)
    w = PointWorld([-1e6, -1e6], [1e6, 1e6], disc_centers=[[0.0, 0.0]], disc_radii=[1e-3])
    assert not w.is_motion_valid(np.array([-1e6, 5e-4]), np.array([912345.678, -5e-4]))
    assert w.is_motion_valid(np.array([-1e6, 2e-3]), np.array([1e6, 2e-3]))


def test_ten_thousand_discs_one_in_the_way():
    # 10 000 tiny discs off the line y = 50, one of them on it: only that one blocks
    rng = np.random.default_rng(3)
    centers = np.column_stack([rng.uniform(0, 100, 10_000), rng.uniform(60, 100, 10_000)])
    centers[7777] = (42.0, 50.0)
    w = PointWorld([0, 0], [100, 100], disc_centers=centers, disc_radii=np.full(10_000, 0.01))
    assert not w.is_motion_valid(np.array([0.1, 50.0]), np.array([100.0, 50.0]))
    assert w.is_motion_valid(np.array([0.0, 50.02]), np.array([100.0, 50.02]))
    free = np.delete(centers, 7777, axis=0)
    w2 = PointWorld([0, 0], [100, 100], disc_centers=free, disc_radii=np.full(9_999, 0.01))
    assert w2.is_motion_valid(np.array([0.0, 50.0]), np.array([100.0, 50.0]))


def test_batched_segments_agree_with_single_edges():
    rng = np.random.default_rng(5)
    w = world()
    a = rng.uniform(-1, 11, (300, 2))
    b = rng.uniform(-1, 11, (300, 2))
    batch = w.segments_valid(a, b)
    single = [w.is_motion_valid(p, q) for p, q in zip(a, b, strict=True)]
    assert batch.tolist() == single
    assert 0 < batch.sum() < 300  # both kinds occur


def test_point_edge_is_the_state():
    w = world()
    x = np.array([5.0, 6.0])
    assert w.is_motion_valid(x, x) is w.is_state_valid(x) is False
    y = np.array([1.0, 1.0])
    assert w.is_motion_valid(y, y) is w.is_state_valid(y) is True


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


def test_the_sweep_over_many_discs_agrees_with_the_exact_reference():
    # 500 discs (> SWEEP_MIN_DISCS: only those within a segment's x range are tested), some
    # segments long, some short, some grazing: the answers equal the independent reference's
    from exact_geometry import segment_meets_ball

    rng = np.random.default_rng(11)
    centers = rng.uniform(0, 100, (500, 2))
    radii = 10.0 ** rng.uniform(-3, 0, 500)
    w = PointWorld([0, 0], [100, 100], disc_centers=centers, disc_radii=radii)
    a = rng.uniform(0, 100, (200, 2))
    b = np.clip(a + rng.normal(0, 1, (200, 2)) * rng.choice([1.0, 30.0], (200, 1)), 0, 100)
    expected = [
        not any(segment_meets_ball(p, q, c, r) for c, r in zip(centers, radii, strict=True))
        for p, q in zip(a, b, strict=True)
    ]
    assert w.segments_valid(a, b).tolist() == expected
    assert [w.is_motion_valid(p, q) for p, q in zip(a, b, strict=True)] == expected
    assert 0 < sum(expected) < 200
