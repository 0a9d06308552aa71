"""The compiled time parameterisation (workbench.kernel.timing) against its numpy reference:
the same trajectory, every field bit for bit."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from workbench.smoothing.timing import (
    TimingOptions,
    time_parameterise,
    time_parameterise_reference,
)

FIELDS = ("times", "positions", "v_entry", "v_peak", "v_exit", "accel")


# paths of 1-40 points in 2-7 dimensions, joints in [-3, 3] rad
PATHS = st.integers(2, 7).flatmap(
    lambda d: arrays(
        np.float64, st.tuples(st.integers(1, 40), st.just(d)), elements=st.floats(-3, 3)
    )
)


def _limits(d: int) -> tuple[float, ...] | None:
    """The UR3's velocity limits for 6 joints, else d limits from 0.5 to 6 rad/s."""
    return None if d == 6 else tuple(np.linspace(0.5, 6.0, d))


def _curve_with_repeats(rng: np.random.Generator, n_min: int, n_max: int, wave) -> np.ndarray:
    """A smooth 6-D curve of n_min .. n_max - 1 samples, joint k = wave(rate t + k), with up to
    three of its points repeating the one before (zero-length segments)."""
    n = int(rng.integers(n_min, n_max))
    t = np.linspace(0.0, 1.0, n)[:, None]
    path = np.hstack([wave(t * rng.uniform(0.1, 3.0) + k) for k in range(6)])
    for _ in range(int(rng.integers(0, 4))):
        k = int(rng.integers(1, n))
        path[k] = path[k - 1]
    return path


def _assert_same(path: np.ndarray, options: TimingOptions) -> None:
    a, b = time_parameterise(path, options), time_parameterise_reference(path, options)
    for name in FIELDS:
        x, y = np.asarray(getattr(a, name)), np.asarray(getattr(b, name))
        assert x.shape == y.shape, name
        assert np.array_equal(x.view(np.int64), y.view(np.int64)), name
    assert (a.duration, a.cost, a.max_joint_speed) == (b.duration, b.cost, b.max_joint_speed)


@settings(max_examples=300, deadline=None)
@given(
    PATHS,
    st.sampled_from([1.0, 0.5, 0.37]),
    st.sampled_from([10.0, 0.0, 3.0, 90.0]),
)
def test_random_paths_are_timed_as_the_reference_times_them(path, speed_factor, corner):
    limits = _limits(path.shape[1])
    _assert_same(path, TimingOptions(velocity_limits=limits, speed_factor=speed_factor,
                                     corner_angle_deg=corner))  # fmt: skip


def test_smooth_curves_and_repeated_points_are_timed_as_the_reference_times_them():
    # dense curves put many junctions within rounding of the corner threshold, where the
    # pair's own dot product decides; repeated points give zero-length segments
    rng = np.random.default_rng(4)
    for _ in range(300):
        path = _curve_with_repeats(rng, 3, 150, np.sin)
        _assert_same(path, TimingOptions(corner_angle_deg=float(rng.choice([10.0, 1.0]))))


def test_a_strided_path_is_timed_as_its_copy():
    rng = np.random.default_rng(5)
    rows = np.cumsum(rng.normal(0.0, 0.05, (30, 7)), axis=0)
    strided = rows[:, 1:]  # a column slice, as trajectories hand their q columns on
    assert not strided.flags.c_contiguous
    _assert_same(strided, TimingOptions())
    assert time_parameterise(strided).duration == time_parameterise(strided.copy()).duration


def _assert_same_velocities(path: np.ndarray, options: TimingOptions) -> None:
    timed = time_parameterise(path, options)
    a, b = timed.waypoint_velocities(), timed.waypoint_velocities_reference()
    assert a.shape == b.shape == timed.positions.shape
    assert np.array_equal(a.view(np.int64), b.view(np.int64))


@settings(max_examples=200, deadline=None)
@given(
    PATHS,
    st.sampled_from([1.0, 0.37]),
)
def test_random_paths_get_the_reference_waypoint_velocities(path, speed_factor):
    limits = _limits(path.shape[1])
    _assert_same_velocities(path, TimingOptions(velocity_limits=limits, speed_factor=speed_factor))


def test_curves_with_repeated_points_get_the_reference_waypoint_velocities():
    # zero-length segments have no direction (0), and the ends take their one segment's
    rng = np.random.default_rng(6)
    for _ in range(100):
        _assert_same_velocities(_curve_with_repeats(rng, 2, 120, np.cos), TimingOptions())


def test_a_straight_line_at_a_zero_degree_corner_has_every_junction_near_the_threshold():
    # cos 0 = 1 and consecutive directions of a straight line dot to 1 within rounding: every
    # junction is one the pair's own dot product settles (`segments` counts them)
    from workbench.kernel import timing as compiled

    path = np.linspace([0.0] * 6, [0.3, -0.2, 0.1, 0.5, -0.4, 0.25], 9)
    n, d = path.shape
    m = n - 1
    length, v_cap, a_cap = np.empty(m), np.empty(m), np.empty(m)
    unit, absu, dots = np.empty((m, d)), np.empty((m, d)), np.empty(m - 1)
    vmax = np.full(d, np.pi)
    near = compiled.segments(path, vmax, 3.0, 1.0, 1.0, length, unit, absu, v_cap, a_cap, dots)
    assert near == m - 1
    assert compiled.segments(path, vmax, 3.0, 1.0, 0.5, length, unit, absu, v_cap, a_cap, dots) == 0
    _assert_same(path, TimingOptions(corner_angle_deg=0.0))
