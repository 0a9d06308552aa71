"""Greedy shortcut, B-spline smoothing (validation, repair, fall-back) and timing."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from planning_checks import assert_path_valid

from workbench.smoothing import (
    SmoothingOptions,
    TimingOptions,
    bspline_curve,
    densify_polyline,
    euclidean_length,
    greedy_shortcut,
    joint_path_cost,
    smooth_bspline,
    smooth_path,
    time_parameterise,
)
from workbench.smoothing.timing import UR3_VELOCITY_LIMITS
from workbench.world.points import PointWorld

SETTINGS = settings(max_examples=40, derandomize=True, deadline=None)


class FreeSpace:
    resolution = 0.05

    def is_state_valid(self, x):
        return True

    def is_motion_valid(self, a, b):
        return True


def test_shortcut_on_a_hand_made_path():
    # a wall x in [4, 6], y in [0, 9]
    w = PointWorld([0, 0], [12, 12], box_mins=[[4, 0]], box_maxs=[[6, 9]], resolution=0.05)
    path = np.array([[0, 0], [0, 5], [2, 10], [5, 10], [8, 10], [10, 5], [10, 0]], float)
    out = greedy_shortcut(path, w.is_motion_valid)
    # from X0: edges to (0,5) and (2,10) are free; to (5,10) (y = 2x) crosses x in [4, 4.5] at
    # y in [8, 9]: collides, keep (2,10). From (2,10): (8,10) free at y = 10; (10,5) crosses
    # x = 4 at y = 8.75: collides, keep (8,10). From (8,10): (10,0) stays at x >= 8: free.
    np.testing.assert_array_equal(out, [[0, 0], [2, 10], [8, 10], [10, 0]])


def test_shortcut_keeps_two_point_paths():
    path = np.array([[0.0, 0.0], [1.0, 1.0]])
    np.testing.assert_array_equal(greedy_shortcut(path, lambda a, b: True), path)


def test_shortcut_in_free_space_is_the_straight_line():
    path = np.array([[0, 0], [1, 2], [3, 1], [4, 4]], float)
    np.testing.assert_array_equal(greedy_shortcut(path, lambda a, b: True), path[[0, 3]])


paths = st.integers(2, 9).flatmap(
    lambda n: arrays(np.float64, (n, 3), elements=st.floats(-3, 3, allow_nan=False))
)


@SETTINGS
@given(paths, st.integers(0, 2**31))
def test_shortcut_never_raises_cost(path, seed):
    rng = np.random.default_rng(seed)
    blocked = {(i, j) for i in range(len(path)) for j in range(len(path)) if rng.random() < 0.5}
    index = {p.tobytes(): i for i, p in enumerate(path)}

    def valid(a, b):  # an arbitrary (seeded) set of colliding shortcuts
        return (index[a.tobytes()], index[b.tobytes()]) not in blocked

    out = greedy_shortcut(path, valid)
    assert joint_path_cost(out) <= joint_path_cost(path) + 1e-9
    assert euclidean_length(out) <= euclidean_length(path) + 1e-9
    np.testing.assert_array_equal(out[[0, -1]], path[[0, -1]])


@SETTINGS
@given(paths)
def test_bspline_cost_is_at_most_the_control_polygon(control):
    # per joint the total variation of a B-spline is at most its control polygon's (variation
    # diminishing), so the joint-path cost cannot rise; neither can the Euclidean length
    res = smooth_bspline(control, FreeSpace(), resolution=0.05)
    assert joint_path_cost(res.path) <= joint_path_cost(control) + 1e-9
    assert euclidean_length(res.path) <= euclidean_length(control) + 1e-9


@SETTINGS
@given(paths)
def test_bspline_passes_through_both_ends(control):
    res = smooth_bspline(control, FreeSpace(), resolution=0.05)
    np.testing.assert_array_equal(res.path[0], control[0])
    np.testing.assert_array_equal(res.path[-1], control[-1])
    gaps = np.linalg.norm(np.diff(res.path, axis=0), axis=1)
    assert gaps.max() <= 0.05 + 1e-12


def test_bspline_curve_endpoints_exact():
    ctrl = np.array([[0, 0], [1, 3], [4, 3], [5, 0], [7, 1]], float)
    c = bspline_curve(ctrl)
    np.testing.assert_allclose(c(0.0), ctrl[0], atol=1e-14)
    np.testing.assert_allclose(c(1.0), ctrl[-1], atol=1e-14)
    assert c.k == 3


def test_bspline_repair_pulls_the_curve_back_to_a_free_corner():
    # polyline around the corner of a box [0, 9.8] x [0.2, 10]: the polyline is free, the
    # plain curve cuts the corner into the box; inserted control points must fix it
    w = PointWorld([-1, -1], [11, 11], box_mins=[[0, 0.2]], box_maxs=[[9.8, 10]], resolution=0.02)
    poly = np.array([[0, 0], [10, 0], [10, 10]], float)
    plain = smooth_bspline(poly, w, resolution=0.02, max_repairs=0)
    assert plain.fell_back
    res = smooth_bspline(poly, w, resolution=0.02, max_repairs=10)
    assert not res.fell_back and res.repairs > 0
    assert_path_valid(res.path, w)
    assert euclidean_length(res.path) <= euclidean_length(poly) + 1e-9


def test_bspline_fall_back_returns_the_polyline():
    w = PointWorld([-1, -1], [11, 11], box_mins=[[0, 0.2]], box_maxs=[[9.8, 10]], resolution=0.02)
    poly = np.array([[0, 0], [10, 0], [10, 10]], float)
    res = smooth_bspline(poly, w, resolution=0.5, max_repairs=0)
    assert res.fell_back
    # the densified polyline: every point on one of the two legs
    on_leg = (np.abs(res.path[:, 1]) < 1e-12) | (np.abs(res.path[:, 0] - 10) < 1e-12)
    assert np.all(on_leg)
    np.testing.assert_array_equal(res.path[[0, -1]], poly[[0, -1]])


def test_smooth_path_on_a_planned_path_is_valid_and_shorter():
    from workbench.planners import make_planner

    w = PointWorld(
        [0, 0], [100, 100], disc_centers=[[50, 50], [30, 65]], disc_radii=[18, 9], resolution=0.5
    )
    s, g = np.array([5.0, 5.0]), np.array([95.0, 95.0])
    res = make_planner("rrt", step=5.0).plan(w.space, w, s, g, np.random.default_rng(0))
    out = smooth_path(res.path, w)
    raw, short, smooth = out.costs("euclidean")
    assert smooth <= short <= raw
    assert_path_valid(out.smoothed_path, w)
    assert out.motion_checks > 0


def test_smoothing_options_validate():
    with pytest.raises(ValueError, match="option max_repairs=-1"):
        SmoothingOptions(max_repairs=-1)


def test_resolution_is_required():
    class NoRes(FreeSpace):
        resolution = None

    with pytest.raises(ValueError, match="resolution"):
        smooth_path(np.zeros((2, 2)), NoRes())


# -- timing ---------------------------------------------------------------------------------


def test_triangular_profile_hand_computed():
    # 1 rad on joint 0, vmax = pi, a = 3: sqrt(a L) = 1.73 < pi, so triangular, T = 2 sqrt(L/a)
    tr = time_parameterise(
        np.array([[0.0, 0.0], [1.0, 0.0]]), TimingOptions(velocity_limits=(math.pi, math.pi))
    )
    assert tr.duration == pytest.approx(2 * math.sqrt(1 / 3))
    assert tr.max_joint_speed == pytest.approx(math.sqrt(3.0))


def test_trapezoidal_profile_hand_computed():
    # 4 rad: accelerate to pi in pi/3 s over pi^2/6 rad, cruise, decelerate alike
    tr = time_parameterise(np.array([[0.0], [4.0]]), TimingOptions(velocity_limits=(math.pi,)))
    d_acc = math.pi**2 / 6
    expected = 2 * math.pi / 3 + (4 - 2 * d_acc) / math.pi
    assert tr.duration == pytest.approx(expected)
    assert tr.max_joint_speed == pytest.approx(math.pi)
    np.testing.assert_allclose(tr.position_at(tr.duration / 2), [2.0])


def test_speed_factor_scales_time_exactly():
    path = np.array([[0, 0, 0, 0, 0, 0], [1, 0.5, -0.3, 2, 0, 1], [1.5, 1, 0, 2, 1, 1]], float)
    t1 = time_parameterise(path)
    t2 = time_parameterise(path, TimingOptions(speed_factor=0.5))
    assert t2.duration == pytest.approx(2 * t1.duration)
    assert t2.max_joint_speed == pytest.approx(0.5 * t1.max_joint_speed)


@SETTINGS
@given(arrays(np.float64, (6, 6), elements=st.floats(-3, 3, allow_nan=False)), st.floats(0.1, 1.0))
def test_joint_speeds_stay_within_limits(path, f):
    limits = np.array([math.pi] * 3 + [2 * math.pi] * 3)
    tr = time_parameterise(path, TimingOptions(speed_factor=f))
    assert tr.max_joint_speed <= f * limits.max() + 1e-9
    delta = np.abs(np.diff(path, axis=0))
    length = np.linalg.norm(np.diff(path, axis=0), axis=1)
    moving = length > 0
    per_joint = tr.v_peak[moving, None] * delta[moving] / length[moving, None]
    assert np.all(per_joint <= f * limits + 1e-9)
    assert tr.cost == pytest.approx(joint_path_cost(path))


def test_timing_options_validate():
    with pytest.raises(ValueError, match="option speed_factor=1.5"):
        TimingOptions(speed_factor=1.5)


# -- dense validation: samples as states, spacing in the checker's norm, reuse on repair --------


class CountingFreeSpace(FreeSpace):
    def __init__(self):
        self.states = []

    def is_state_valid(self, x):
        self.states.append(np.array(x))
        return True


def densify_one_segment_at_a_time(path, resolution, norm):
    """densify_polyline as it was written before it was vectorised (round 13): the reference."""
    rows = [path[:1]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        diff = (b - a)[None]
        gap = np.max(np.abs(diff), axis=1) if norm == "max" else np.linalg.norm(diff, axis=1)
        n = max(1, math.ceil(float(gap[0]) / resolution))
        seg = a + (np.arange(1, n + 1) / n)[:, None] * (b - a)
        seg[-1] = b
        rows.append(seg)
    return np.vstack(rows)


def test_densify_polyline_hand_computed():
    # (0,0) -> (1,0): ceil(1 / 0.3) = 4 steps of 0.25; (1,0) -> (1,0.2): one step; the
    # repeated vertex (1,0.2) -> (1,0.2): one point, itself
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.2], [1.0, 0.2]])
    out = densify_polyline(path, 0.3)
    want = [[0, 0], [0.25, 0], [0.5, 0], [0.75, 0], [1, 0], [1, 0.2], [1, 0.2]]
    np.testing.assert_array_equal(out, want)
    np.testing.assert_array_equal(densify_polyline(path[:1], 0.3), path[:1])


@SETTINGS
@given(paths, st.sampled_from(["euclidean", "max"]), st.floats(0.01, 2.0))
def test_densify_polyline_is_the_segment_loop_bit_for_bit(path, norm, resolution):
    out = densify_polyline(path, resolution, norm)
    want = densify_one_segment_at_a_time(path, resolution, norm)
    assert out.shape == want.shape
    assert out.tobytes() == want.tobytes()


@SETTINGS
@given(paths)
def test_max_norm_samples_are_within_resolution_in_every_joint(control):
    res = smooth_bspline(control, FreeSpace(), resolution=0.05, norm="max")
    gaps = np.max(np.abs(np.diff(res.path, axis=0)), axis=1)
    assert gaps.max() <= 0.05
    np.testing.assert_array_equal(res.path[[0, -1]], control[[0, -1]])


def test_every_curve_sample_is_checked_once_as_a_state():
    # motion validity between samples <= resolution apart is their two end states, so the
    # checker sees each sample once and no motion query
    ctrl = np.array([[0, 0, 0], [1, 2, 0], [3, 1, 1], [4, 4, 2]], float)
    chk = CountingFreeSpace()
    res = smooth_bspline(ctrl, chk, resolution=0.05, norm="max")
    assert res.state_checks == len(chk.states) == res.path.shape[0]
    np.testing.assert_array_equal(np.array(chk.states), res.path)


def test_max_norm_needs_fewer_samples_than_euclidean_in_6d():
    # a diagonal move of 1 rad in every joint: Euclidean length sqrt(6), max-norm length 1
    ctrl = np.array([[0.0] * 6, [0.5] * 6, [1.0] * 6])
    euc = smooth_bspline(ctrl, FreeSpace(), resolution=0.05, norm="euclidean")
    mx = smooth_bspline(ctrl, FreeSpace(), resolution=0.05, norm="max")
    # the straight curve at unit speed: 1 / 0.05 = 20 intervals (+1 for the rounding margin)
    assert mx.path.shape[0] <= 22
    assert euc.path.shape[0] >= math.ceil(math.sqrt(6) / 0.05) + 1


def test_repair_checks_unchanged_samples_only_once():
    # a long polyline whose last corner cuts into a box: repairs change the spans near that
    # corner only; samples elsewhere are bit for bit the same and are not checked again
    w = PointWorld([-1, -1], [61, 11], box_mins=[[50, 0.2]], box_maxs=[[59.8, 10]], resolution=0.02)
    poly = np.array([[x, 0] for x in range(0, 61, 5)] + [[60, 5], [60, 10]], float)
    seen = []

    class Recording:
        resolution = 0.02

        def is_state_valid(self, x):
            seen.append(np.array(x).tobytes())
            return w.is_state_valid(x)

        def is_motion_valid(self, a, b):
            return w.is_motion_valid(a, b)

    res = smooth_bspline(poly, Recording(), resolution=0.02, max_repairs=10)
    assert not res.fell_back and res.repairs > 0
    assert len(seen) == len(set(seen)) == res.state_checks
    first_round = smooth_bspline(poly, FreeSpace(), resolution=0.02).path.shape[0]
    # checking every round in full would cost about first_round per round
    assert res.state_checks < 0.75 * first_round * (res.repairs + 1)
    assert_path_valid(res.path, w)


def test_smooth_path_takes_the_norm_from_the_checker():
    class MaxNormFree(FreeSpace):
        resolution_norm = "max"

    path = np.array([[0.0] * 6, [1.0] * 6, [2.0, 1.0, 1.0, 1.0, 1.0, 1.0]])
    out = smooth_path(path, MaxNormFree(), options=SmoothingOptions(shortcut=False))
    gaps = np.diff(out.smoothed_path, axis=0)
    assert np.max(np.abs(gaps)) <= 0.05 < np.linalg.norm(gaps, axis=1).max()


def test_smoothing_norm_option_validates():
    with pytest.raises(ValueError, match="option norm='l1'"):
        SmoothingOptions(norm="l1")


def test_bspline_does_not_cut_through_a_wall_thinner_than_its_samples():
    # a 0.001-thick wall up to y = 60; the control polygon climbs over its top at y = 60.5.
    # The curve cuts below the apex, through the wall, between samples 0.5 apart: the exact
    # segment check of the point world sees it and the repair pulls the curve back (issue 12).
    from exact_geometry import first_hit

    w = PointWorld([0, 0], [100, 100], box_mins=[[50.0, 0.0]], box_maxs=[[50.001, 60.0]])
    ctrl = np.array([[10, 10], [30, 35], [50.02, 60.5], [70, 35], [90, 10]], float)
    res = smooth_bspline(ctrl, w, resolution=0.5, max_repairs=8)
    bounds = [(0.0, 100.0), (0.0, 100.0)]
    assert first_hit(res.path, bounds, [], [((50.0, 0.0), (50.001, 60.0))]) is None


def _segment_profile_by_loop(tr):
    # each segment's peak speed and time from its entry / exit speeds and acceleration, one
    # segment at a time (the trapezoid of algorithm.md 3.3 written out)
    delta = np.diff(tr.positions, axis=0)
    lengths = np.linalg.norm(delta, axis=1)  # as time_parameterise measures them
    peaks, times = [], [0.0]
    for k, length in enumerate(lengths.tolist()):
        va, vb, acc = float(tr.v_entry[k]), float(tr.v_exit[k]), float(tr.accel[k])
        if length == 0.0:
            peaks.append(0.0)
            times.append(times[-1])
            continue
        unit = delta[k] / length
        cap = min(v / abs(u) for v, u in zip(UR3_VELOCITY_LIMITS, unit, strict=True) if u != 0)
        vp = max(min(cap, math.sqrt(acc * length + 0.5 * (va * va + vb * vb))), va, vb)
        d1, d3 = (vp * vp - va * va) / (2 * acc), (vp * vp - vb * vb) / (2 * acc)
        cruise = max(length - d1 - d3, 0.0)
        dt = (vp - va) / acc + (vp - vb) / acc + (cruise / vp if vp > 0 else 0.0)
        times.append(times[-1] + dt)
        peaks.append(vp)
    return np.array(peaks), np.array(times)


@settings(max_examples=60, deadline=None)
@given(
    steps=arrays(
        np.float64, st.tuples(st.integers(1, 60), st.just(6)), elements=st.floats(-0.1, 0.1)
    ),
    repeat=st.booleans(),
)
def test_segment_times_are_the_trapezoids_of_their_speeds(steps, repeat):
    # the elementwise segment pass against the trapezoid computed segment by segment, on paths
    # with and without repeated waypoints (zero-length segments)
    path = np.vstack([np.zeros((1, 6)), np.cumsum(steps, axis=0)])
    if repeat:
        path = np.repeat(path, 2, axis=0)
    tr = time_parameterise(path)
    peaks, times = _segment_profile_by_loop(tr)
    assert np.array_equal(tr.v_peak, peaks)
    assert np.array_equal(tr.times, times)
