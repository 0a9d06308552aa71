"""Clamped cubic B-spline smoothing with dense validation and bounded repair (eq. 5;
algorithm.md 3.2)."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.interpolate import BSpline

from workbench.planners.space import ValidityChecker


def clamped_knots(control: np.ndarray, k: int) -> np.ndarray:
    """Clamped knot vector for control points (p, d) and degree k: k+1 zeros and ones at the
    ends (so the curve starts at P_0 and ends at P_{p-1}), interior knots by de Boor's
    averaging of the chord-length parameters, which spaces them like the control polygon."""
    p = control.shape[0]
    seg = np.linalg.norm(np.diff(control, axis=0), axis=1)
    total = float(seg.sum())
    u = np.concatenate([[0.0], np.cumsum(seg) / total]) if total > 0 else np.linspace(0, 1, p)
    interior = [float(np.mean(u[j : j + k])) for j in range(1, p - k)]
    return np.concatenate([np.zeros(k + 1), interior, np.ones(k + 1)])


def bspline_curve(control: np.ndarray, degree: int = 3) -> BSpline:
    """The clamped B-spline (eq. 5, P(t) = sum_i P_i F_{i,k}(t), order k = degree + 1) with
    the given control points (p, d), t in [0, 1]. The degree drops to p - 1 for p <= 3."""
    control = np.asarray(control, dtype=np.float64)
    k = min(degree, control.shape[0] - 1)
    return BSpline(clamped_knots(control, k), control, k, extrapolate=False)


def dense_samples(
    curve: BSpline, resolution: float, length_bound: float
) -> tuple[np.ndarray, np.ndarray]:
    """Parameters (m,) and points (m, d) of the curve with consecutive points at most
    `resolution` apart (Euclidean, hence also in every joint); both ends included.

    Starts from a uniform parameter grid as fine as the curve's length bound needs on average
    and halves only the intervals that are still too long (the parameter speed varies)."""
    t = np.linspace(0.0, 1.0, max(2, math.ceil(length_bound / resolution) + 1))
    for _ in range(30):
        pts = curve(t)
        pts[0], pts[-1] = curve.c[0], curve.c[-1]  # exact ends (clamped)
        long = np.flatnonzero(np.linalg.norm(np.diff(pts, axis=0), axis=1) > resolution)
        if long.size == 0:
            break
        t = np.sort(np.concatenate([t, 0.5 * (t[long] + t[long + 1])]))
    return t, pts


def densify_polyline(path: np.ndarray, resolution: float) -> np.ndarray:
    """(n, d) -> (m, d): the same polyline with points inserted so that no segment is longer
    than `resolution`; every input vertex is kept."""
    path = np.asarray(path, dtype=np.float64)
    rows = [path[:1]]
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = max(1, math.ceil(float(np.linalg.norm(b - a)) / resolution))
        t = (np.arange(1, n + 1) / n)[:, None]
        seg = a + t * (b - a)
        seg[-1] = b  # exact vertex (a + (b - a) can round away from b)
        rows.append(seg)
    return np.vstack(rows)


@dataclass(frozen=True, kw_only=True)
class BSplineResult:
    """path (m, d): dense curve samples (or the densified polyline when fell_back);
    control (p, d): the final control points; repairs: repair rounds used."""

    path: np.ndarray
    control: np.ndarray
    fell_back: bool
    repairs: int
    motion_checks: int


def _offending_spans(curve: BSpline, t: np.ndarray, bad_segments: np.ndarray) -> set[int]:
    """Knot spans s (t_s <= u < t_{s+1}) containing a colliding sample segment."""
    knots, k = curve.t, curve.k
    spans: set[int] = set()
    n_ctrl = curve.c.shape[0]
    for i in bad_segments:
        for u in (t[i], t[i + 1]):
            s = int(np.searchsorted(knots, u, side="right")) - 1
            spans.add(min(max(s, k), n_ctrl - 1))
    return spans


def smooth_bspline(
    control: np.ndarray,
    checker: ValidityChecker,
    *,
    resolution: float,
    max_repairs: int = 8,
) -> BSplineResult:
    """Smooth the (shortcut) polyline `control` (p, d) with a clamped cubic B-spline.

    [decision] (algorithm.md 3.2): the curve is sampled at `resolution` and every sample
    segment is checked. Where it collides, control points are inserted on the polyline (the
    midpoints of the polygon segments whose control points influence the offending knot
    span), which pulls the curve towards the polyline, known to be free; after `max_repairs`
    rounds the densified polyline is returned with fell_back=True. Every inserted point lies
    on the polyline, so the control polygon keeps its length and per-joint variation, and the
    curve's are never larger (variation diminishing property of B-splines).
    """
    control = np.asarray(control, dtype=np.float64)
    checks = 0
    if control.shape[0] <= 2:
        return BSplineResult(
            path=densify_polyline(control, resolution),
            control=control.copy(),
            fell_back=False,
            repairs=0,
            motion_checks=0,
        )
    length = float(np.linalg.norm(np.diff(control, axis=0), axis=1).sum())
    ctrl = control.copy()
    for repair in range(max_repairs + 1):
        curve = bspline_curve(ctrl)
        t, pts = dense_samples(curve, resolution, length)
        bad = []
        for i in range(pts.shape[0] - 1):
            checks += 1
            if not checker.is_motion_valid(pts[i], pts[i + 1]):
                bad.append(i)
        if not bad:
            return BSplineResult(
                path=pts, control=ctrl, fell_back=False, repairs=repair, motion_checks=checks
            )
        if repair == max_repairs:
            break
        k = curve.k
        refine: set[int] = set()  # polygon segments (j, j+1) to split
        for s in _offending_spans(curve, t, np.asarray(bad)):
            refine.update(range(max(s - k, 0), min(s, ctrl.shape[0] - 2) + 1))
        rows = []
        for j in range(ctrl.shape[0] - 1):
            rows.append(ctrl[j])
            if j in refine:
                rows.append(0.5 * (ctrl[j] + ctrl[j + 1]))
        rows.append(ctrl[-1])
        ctrl = np.array(rows)
    return BSplineResult(
        path=densify_polyline(control, resolution),
        control=ctrl,
        fell_back=True,
        repairs=max_repairs,
        motion_checks=checks,
    )
