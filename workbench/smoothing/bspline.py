"""Clamped cubic B-spline smoothing with dense validation and bounded repair (eq. 5;
algorithm.md 3.2)."""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from workbench.planners.space import ValidityChecker, has_path_check
from workbench.smoothing.spline import BSplineCurve

NORMS = ("euclidean", "max")


def _gap(diff: np.ndarray, norm: str) -> np.ndarray:
    """(n, d) differences -> (n,) their norms: `max` = largest joint change, else Euclidean."""
    if norm == "max":
        return np.max(np.abs(diff), axis=1)
    return np.linalg.norm(diff, axis=1)


def chord_parameters(control: np.ndarray) -> np.ndarray:
    """(p,) chord-length parameters of the control points (p, d) in [0, 1]."""
    p = control.shape[0]
    seg = np.linalg.norm(np.diff(control, axis=0), axis=1)
    total = float(seg.sum())
    return np.concatenate([[0.0], np.cumsum(seg) / total]) if total > 0 else np.linspace(0, 1, p)


def _knots_from(u: np.ndarray, k: int) -> np.ndarray:
    interior = [float(np.mean(u[j : j + k])) for j in range(1, u.size - k)]
    return np.concatenate([np.zeros(k + 1), interior, np.ones(k + 1)])


def clamped_knots(control: np.ndarray, k: int) -> np.ndarray:
    """Clamped knot vector for control points (p, d) and degree k: k+1 zeros and ones at the
    ends (so the curve starts at P_0 and ends at P_{p-1}), interior knots by de Boor's
    averaging of the chord-length parameters, which spaces them like the control polygon."""
    return _knots_from(chord_parameters(control), k)


def bspline_curve(control: np.ndarray, degree: int = 3) -> BSplineCurve:
    """The clamped B-spline (eq. 5, P(t) = sum_i P_i F_{i,k}(t), order k = degree + 1) with
    the given control points (p, d), t in [0, 1]. The degree drops to p - 1 for p <= 3."""
    control = np.asarray(control, dtype=np.float64)
    return _curve(control, chord_parameters(control), degree)


def _curve(control: np.ndarray, u: np.ndarray, degree: int) -> BSplineCurve:
    k = min(degree, control.shape[0] - 1)
    return BSplineCurve(_knots_from(u, k), np.ascontiguousarray(control), k)


def dense_samples(
    curve: BSplineCurve, resolution: float, norm: str = "euclidean"
) -> tuple[np.ndarray, np.ndarray]:
    """Parameters (m,) and points (m, d) of the curve with consecutive points at most
    `resolution` apart in `norm` (`max`: no joint changes more; `euclidean`: hence also in
    every joint); both ends included.

    Each knot span [t_s, t_s+1) gets its own uniform grid, as fine as a bound on the curve's
    speed there needs: P' is a B-spline whose coefficients d_i = k (P_i+1 - P_i) /
    (t_i+k+1 - t_i+1) bound it (convex hull), so h max ||d_i|| <= resolution suffices; any
    interval still too long is halved (rounding). The grid of a span depends on that span's
    knots and control points alone, so a repair that changes other spans leaves its samples
    bit for bit the same, and their checks can be reused."""
    t, c, k = curve.t, curve.c, curve.k
    n = c.shape[0]
    width = (t[k + 1 : n + k] - t[1:n])[:, None]
    # a zero width (repeated control points) belongs to no non-empty span: d_i = 0 there
    d = np.divide(k * np.diff(c, axis=0), width, out=np.zeros((n - 1, c.shape[1])), where=width > 0)
    speed = _gap(d, norm)  # (n - 1,)
    grids = []
    for s in range(k, n):
        u0, u1 = float(t[s]), float(t[s + 1])
        if u1 <= u0:
            continue
        bound = float(speed[s - k : s].max())
        # a hair under the resolution, so that rounding does not push a gap over it
        m = max(1, math.ceil((u1 - u0) * bound / (resolution * (1.0 - 1e-9))))
        grids.append(u0 + (u1 - u0) * (np.arange(m) / m))
    grids.append(np.array([1.0]))
    u = np.concatenate(grids)
    for _ in range(30):
        pts = curve(u)
        pts[0], pts[-1] = c[0], c[-1]  # exact ends (clamped)
        long = np.flatnonzero(_gap(np.diff(pts, axis=0), norm) > resolution)
        if long.size == 0:
            break
        u = np.sort(np.concatenate([u, 0.5 * (u[long] + u[long + 1])]))
    return u, pts


def densify_polyline(path: np.ndarray, resolution: float, norm: str = "euclidean") -> np.ndarray:
    """(n, d) -> (m, d): the same polyline with points inserted so that no segment is longer
    than `resolution` (in `norm`); every input vertex is kept.

    Segment a -> b gets n = max(1, ceil(|b - a| / resolution)) points a + (k / n)(b - a),
    k = 1..n, the last one exactly b (a + (b - a) can round away from b), written into one
    array allocated up front (tests/test_smoothing.py holds it to the segment-by-segment
    stacking it replaced, bit for bit)."""
    path = np.asarray(path, dtype=np.float64)
    if path.shape[0] < 2:
        return path[:1].copy()
    diff = path[1:] - path[:-1]
    counts = [max(1, math.ceil(gap / resolution)) for gap in _gap(diff, norm).tolist()]
    out = np.empty((1 + sum(counts), path.shape[1]))
    out[0] = path[0]
    row = 1
    for s, n in enumerate(counts):
        out[row : row + n] = path[s] + (np.arange(1, n + 1) / n)[:, None] * diff[s]
        row += n
        out[row - 1] = path[s + 1]
    return out


@dataclass(frozen=True, kw_only=True)
class BSplineResult:
    """path (m, d): dense curve samples (or the densified polyline when fell_back);
    control (p, d): the final control points; repairs: repair rounds used;
    state_checks: curve samples checked (each sample once, over all rounds);
    path_checked: the returned curve was accepted whole by the checker's `is_path_valid`
    (every sample and every segment between them), so a caller need not check it again."""

    path: np.ndarray
    control: np.ndarray
    fell_back: bool
    repairs: int
    state_checks: int
    path_checked: bool = False


def _offending_spans(curve: BSplineCurve, t: np.ndarray, bad_segments: np.ndarray) -> set[int]:
    """Knot spans s (t_s <= u < t_{s+1}) containing a colliding sample segment."""
    knots, k = curve.t, curve.k
    spans: set[int] = set()
    n_ctrl = curve.c.shape[0]
    for i in bad_segments:
        for u in (t[i], t[i + 1]):
            s = int(np.searchsorted(knots, u, side="right")) - 1
            spans.add(min(max(s, k), n_ctrl - 1))
    return spans


def _bad_segments_sampled(
    pts: np.ndarray, checker: ValidityChecker, known: dict[bytes, bool], *, stop_at_first: bool
) -> list[int]:
    """Segments (i, i+1) touching a colliding sample; samples checked as states, each once."""
    bad_points = []
    for i in range(pts.shape[0]):
        key = pts[i].tobytes()
        ok = known.get(key)
        if ok is None:
            ok = known[key] = bool(checker.is_state_valid(pts[i]))
        if not ok:
            bad_points.append(i)
            if stop_at_first:
                break  # falling back: one collision is enough
    last = pts.shape[0] - 2
    return sorted({j for i in bad_points for j in (i - 1, i) if 0 <= j <= last})


def _bad_segments_exact(
    pts: np.ndarray, segments_valid: Callable[[np.ndarray, np.ndarray], np.ndarray], known
) -> list[int]:
    """Segments (i, i+1) that collide, each decided by the checker's exact batched test once."""
    keys = [pts[i].tobytes() + pts[i + 1].tobytes() for i in range(pts.shape[0] - 1)]
    todo = [i for i, key in enumerate(keys) if key not in known]
    if todo:
        idx = np.asarray(todo)
        for i, ok in zip(todo, segments_valid(pts[idx], pts[idx + 1]), strict=True):
            known[keys[i]] = bool(ok)
    return [i for i, key in enumerate(keys) if not known[key]]


def smooth_bspline(
    control: np.ndarray,
    checker: ValidityChecker,
    *,
    resolution: float,
    max_repairs: int = 8,
    norm: str = "euclidean",
) -> BSplineResult:
    """Smooth the (shortcut) polyline `control` (p, d) with a clamped cubic B-spline.

    [decision] (algorithm.md 3.2): the curve is sampled at `resolution` and every sample
    segment is checked. Consecutive samples are at most `resolution` apart in `norm`, the norm
    of the checker's own edge discretisation (`max` for the arm: no joint moves more than
    `resolution` between checks), so the motion between two samples is exactly its two end
    states and the samples are checked as states, each once: that is the motion check of
    every segment without its per-edge overhead. Where it collides, control points are
    inserted on the polyline (the midpoints of the polygon segments whose control points
    influence the offending knot span), which pulls the curve towards the polyline, known to
    be free; after `max_repairs` rounds the densified polyline is returned with
    fell_back=True. Every inserted point lies on the polyline, so the control polygon keeps
    its length and per-joint variation, and the curve's are never larger (variation
    diminishing property of B-splines). A midpoint's chord parameter is the mean of its
    neighbours' (exactly so in exact arithmetic), so the other knots and spans stay bit for
    bit the same and only the changed spans' samples are checked again.

    A checker with `is_path_valid` (one call for every sample and segment, e.g. a compiled
    kernel whose edges are certified) decides each round in one call; only a rejected round
    is then searched sample by sample (and, if every sample is free, segment by segment) for
    where to repair.
    """
    if norm not in NORMS:
        raise ValueError(f"norm={norm!r}: allowed {', '.join(NORMS)}")
    control = np.asarray(control, dtype=np.float64)
    if control.shape[0] <= 2:
        return BSplineResult(
            path=densify_polyline(control, resolution, norm),
            control=control.copy(),
            fell_back=False,
            repairs=0,
            state_checks=0,
        )
    ctrl = control.copy()
    u_ctrl = chord_parameters(ctrl)
    known: dict[bytes, bool] = {}  # validity of every sample (or segment) checked so far
    # A checker that decides segments exactly (the point worlds) checks every sample
    # segment itself: samples `resolution` apart could step over an obstacle thinner than that.
    exact_segments = getattr(checker, "segments_valid", None)
    batch = exact_segments is None and has_path_check(checker)
    batched = 0  # samples handed to is_path_valid
    for repair in range(max_repairs + 1):
        curve = _curve(ctrl, u_ctrl, 3)
        t, pts = dense_samples(curve, resolution, norm)
        if batch:
            batched += pts.shape[0]
            if checker.is_path_valid(pts):
                return BSplineResult(
                    path=pts,
                    control=ctrl,
                    fell_back=False,
                    repairs=repair,
                    state_checks=batched + len(known),
                    path_checked=True,
                )
        if exact_segments is not None:
            bad = _bad_segments_exact(pts, exact_segments, known)
        else:
            bad = _bad_segments_sampled(pts, checker, known, stop_at_first=repair == max_repairs)
            if not bad and batch:  # every sample free, yet the path was rejected: a segment is not
                last = pts.shape[0] - 2
                bad = [
                    i for i in range(last + 1) if not checker.is_motion_valid(pts[i], pts[i + 1])
                ]
                if not bad:  # the checker contradicts itself: keep the polyline, known to be free
                    break
        if not bad:
            return BSplineResult(
                path=pts,
                control=ctrl,
                fell_back=False,
                repairs=repair,
                state_checks=batched + len(known),
            )
        if repair == max_repairs:
            break
        k = curve.k
        refine: set[int] = set()  # polygon segments (j, j+1) to split
        for s in _offending_spans(curve, t, np.asarray(bad)):
            refine.update(range(max(s - k, 0), min(s, ctrl.shape[0] - 2) + 1))
        rows, us = [], []
        for j in range(ctrl.shape[0] - 1):
            rows.append(ctrl[j])
            us.append(u_ctrl[j])
            if j in refine:
                rows.append(0.5 * (ctrl[j] + ctrl[j + 1]))
                us.append(0.5 * (u_ctrl[j] + u_ctrl[j + 1]))
        rows.append(ctrl[-1])
        us.append(u_ctrl[-1])
        ctrl, u_ctrl = np.array(rows), np.array(us)
    return BSplineResult(
        path=densify_polyline(control, resolution, norm),
        control=ctrl,
        fell_back=True,
        repairs=max_repairs,
        state_checks=batched + len(known),
    )
