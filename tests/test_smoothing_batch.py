"""Smoothing through batch checks (optional `first_invalid_motion` / `is_path_valid` of a
checker, with identical results through the plain protocol), and the straight-motion-first
shortcut (`shortcut_direct`)."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from workbench.planners.space import first_invalid_motion, is_path_valid
from workbench.smoothing import SmoothingOptions, densify_polyline, greedy_shortcut, smooth_path
from workbench.world.points import PointWorld

SETTINGS = settings(max_examples=40, derandomize=True, deadline=None)


def box_world() -> PointWorld:
    """A 12 x 12 square with one box obstacle x in [4, 6], y in [3, 5]."""
    return PointWorld([0, 0], [12, 12], box_mins=[[4, 3]], box_maxs=[[6, 5]], resolution=0.05)


# Around the box and back: X0 -> X2 = (0,4) -> (10,4) crosses the box at y = 4 and
# X1 -> X3 = (5,8) -> (5,0) crosses it at x = 5, so the greedy keeps every node; the straight
# X0 -> X3 = (0,4) -> (5,0), y = 4 - 0.8 x, is at y = 0.8 at x = 4: below the box, free.
AROUND = np.array([[0, 4], [5, 8], [10, 4], [5, 0]], float)


class BatchWorld:
    """A PointWorld with the optional batch methods, counting their calls."""

    def __init__(self, world: PointWorld) -> None:
        self.world = world
        self.resolution = world.resolution
        self.batch_calls = 0
        self.path_calls = 0

    def is_state_valid(self, x):
        return self.world.is_state_valid(x)

    def is_motion_valid(self, a, b):
        return self.world.is_motion_valid(a, b)

    def first_invalid_motion(self, origin, targets):
        self.batch_calls += 1
        ok = [self.world.is_motion_valid(origin, t) for t in targets]
        return ok.index(False) if False in ok else len(targets)

    def is_path_valid(self, path):
        self.path_calls += 1
        return all(self.world.is_state_valid(x) for x in path) and all(
            self.world.is_motion_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True)
        )


def test_the_greedy_keeps_every_node_around_the_box():
    w = box_world()
    np.testing.assert_array_equal(greedy_shortcut(AROUND, w.is_motion_valid), AROUND)


def test_the_straight_motion_first_gives_one_segment():
    out = smooth_path(AROUND, box_world())
    np.testing.assert_array_equal(out.shortcut_path, AROUND[[0, -1]])
    assert out.motion_checks == 1  # the straight motion; no curve to check


def test_one_segment_is_smoothed_into_the_segment_sampled_at_the_resolution():
    w = box_world()
    out = smooth_path(AROUND, w)
    np.testing.assert_array_equal(out.smoothed_path, densify_polyline(AROUND[[0, -1]], 0.05))
    # |X3 - X0| = sqrt(25 + 16) = 6.403 -> ceil(6.403 / 0.05) = 129 intervals, 130 rows
    assert out.smoothed_path.shape == (130, 2)
    assert not out.fell_back


def test_without_the_straight_motion_first_the_papers_greedy_is_kept():
    out = smooth_path(AROUND, box_world(), options=SmoothingOptions(shortcut_direct=False))
    np.testing.assert_array_equal(out.shortcut_path, AROUND)


def test_the_straight_motion_first_is_no_extra_check_when_it_collides():
    # X0 -> X2 of the hand-made path of test_smoothing: the same greedy result either way
    w = PointWorld([0, 0], [12, 12], box_mins=[[4, 0]], box_maxs=[[6, 9]], resolution=0.05)
    path = np.array([[0, 0], [0, 5], [2, 10], [5, 10], [8, 10], [10, 5], [10, 0]], float)
    on = smooth_path(path, w, options=SmoothingOptions(bspline=False))
    off = smooth_path(path, w, options=SmoothingOptions(bspline=False, shortcut_direct=False))
    np.testing.assert_array_equal(on.shortcut_path, off.shortcut_path)
    assert on.motion_checks == off.motion_checks + 1


paths = st.integers(2, 9).flatmap(
    lambda n: arrays(np.float64, (n, 2), elements=st.floats(0.5, 11.5, allow_nan=False))
)


@SETTINGS
@given(paths, st.integers(0, 2**31))
def test_batched_shortcut_equals_the_one_by_one_shortcut(path, seed):
    rng = np.random.default_rng(seed)
    blocked = {(i, j) for i in range(len(path)) for j in range(len(path)) if rng.random() < 0.5}
    index = {p.tobytes(): i for i, p in enumerate(path)}

    def valid(a, b):
        return (index[a.tobytes()], index[b.tobytes()]) not in blocked

    def batch(origin, targets):
        ok = [valid(origin, t) for t in targets]
        return ok.index(False) if False in ok else len(targets)

    np.testing.assert_array_equal(
        greedy_shortcut(path, first_invalid=batch), greedy_shortcut(path, valid)
    )


def test_smoothing_uses_the_checkers_batch_methods_with_the_same_result():
    w = PointWorld([0, 0], [12, 12], box_mins=[[4, 0]], box_maxs=[[6, 9]], resolution=0.05)
    path = np.array([[0, 0], [0, 5], [2, 10], [5, 10], [8, 10], [10, 5], [10, 0]], float)
    batch = BatchWorld(w)
    fast = smooth_path(path, batch)
    plain = smooth_path(path, w)
    assert batch.batch_calls > 0 and batch.path_calls > 0
    np.testing.assert_array_equal(fast.shortcut_path, plain.shortcut_path)
    np.testing.assert_array_equal(fast.smoothed_path, plain.smoothed_path)
    assert fast.repairs == plain.repairs and fast.fell_back == plain.fell_back


def test_first_invalid_motion_without_the_batch_method():
    w = box_world()
    targets = np.array([[0, 8], [2, 0], [10, 4], [0, 0]], float)  # the third crosses the box
    assert first_invalid_motion(w, np.array([0.0, 4.0]), targets) == 2
    assert first_invalid_motion(w, np.array([0.0, 4.0]), targets[:2]) == 2
    assert first_invalid_motion(BatchWorld(w), np.array([0.0, 4.0]), targets) == 2


def test_is_path_valid_without_the_batch_method():
    w = box_world()
    assert is_path_valid(w, AROUND)
    assert not is_path_valid(w, AROUND[[0, 2]])  # through the box
    assert not is_path_valid(w, np.array([[5.0, 4.0]]))  # a single vertex inside it
    assert is_path_valid(BatchWorld(w), AROUND)


class ThinWall:
    """A wall of no thickness, x = 5.013 for y in [0, 7]: no state sample lands on it, so only
    segments can collide; `is_path_valid` sees them (as a certified kernel's edges would)."""

    resolution = 0.05
    X = 5.013

    def is_state_valid(self, x):
        return True

    def is_motion_valid(self, a, b):
        if (a[0] - self.X) * (b[0] - self.X) > 0 or a[0] == b[0]:
            return True
        y = a[1] + (self.X - a[0]) / (b[0] - a[0]) * (b[1] - a[1])
        return not 0.0 <= y <= 7.0

    def is_path_valid(self, path):
        return all(self.is_motion_valid(a, b) for a, b in zip(path[:-1], path[1:], strict=True))


def test_a_curve_rejected_for_a_segment_alone_is_repaired():
    # over the wall: the polyline runs at y = 8, the unrepaired cubic (a Bezier curve of these
    # four points) crosses x = 5.013 at y ~ 6.5 < 7, between samples that are all free
    w = ThinWall()
    path = np.array([[2, 2], [2, 8], [8, 8], [8, 2]], float)
    out = smooth_path(path, w)
    np.testing.assert_array_equal(out.shortcut_path, path)
    assert out.repairs > 0 and not out.fell_back
    assert w.is_path_valid(out.smoothed_path)


def planar_timing():
    from workbench.api import TimingOptions

    return TimingOptions(velocity_limits=(1.0, 1.0))


class CertifyingWorld(BatchWorld):
    """A BatchWorld whose edges count as certified (as the kernel's), for `api.optimise`."""

    certified = True
    resolution_norm = "max"


def test_a_path_on_certified_edges_is_not_checked_again_after_smoothing():
    from workbench.api import optimise

    world = CertifyingWorld(box_world())
    out = optimise(AROUND, world, SmoothingOptions(shortcut_direct=True), planar_timing())
    assert len(out.shortcut_path) == 2  # one segment, so no B-spline: densified only
    assert world.path_calls == 0


def test_a_b_spline_curve_is_certified_as_a_whole_path_once():
    from workbench.api import optimise

    world = CertifyingWorld(box_world())
    out = optimise(AROUND, world, SmoothingOptions(shortcut_direct=False), planar_timing())
    # The greedy keeps all four nodes: a curve, which the B-spline stage hands to
    # is_path_valid whole (samples and the motions between them); optimise does not ask again.
    assert len(out.shortcut_path) == 4 and not out.fell_back
    assert world.path_calls == 1
    assert world.is_path_valid(out.smoothed_path)
