"""An independent exact reference for point-space paths (issue 12), written apart from
`workbench.world.points` and by other methods:

- segment vs disc/ball: the roots of the quadratic |a + t d - c|^2 = r^2 (closed form), the
  segment meeting the closed disc when an end is inside or a root lies in [0, 1];
- segment vs axis-aligned box: the separating axis theorem (the box's face normals and, for
  the segment, the cross products of its direction with the box axes in 3-D, its normal in
  2-D), closed sets: touching is meeting.

Plain Python floats, one obstacle at a time: slow and simple on purpose.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

Vec = Sequence[float]


def _sub(a: Vec, b: Vec) -> list[float]:
    return [x - y for x, y in zip(a, b, strict=True)]


def _dot(a: Vec, b: Vec) -> float:
    return math.fsum(x * y for x, y in zip(a, b, strict=True))


def segment_meets_ball(a: Vec, b: Vec, center: Vec, radius: float) -> bool:
    """Closed segment a-b and closed ball (disc in 2-D) of `radius` about `center`."""
    ac = _sub(a, center)
    r2 = radius * radius
    if _dot(ac, ac) <= r2 or _dot(_sub(b, center), _sub(b, center)) <= r2:
        return True
    d = _sub(b, a)
    qa, qb, qc = _dot(d, d), 2.0 * _dot(ac, d), _dot(ac, ac) - r2
    if qa == 0.0:
        return False  # a point outside
    disc = qb * qb - 4.0 * qa * qc
    if disc < 0.0:
        return False
    root = math.sqrt(disc)
    # both ends are outside, so the segment meets the ball iff the chord lies within [0, 1]
    t1 = (-qb - root) / (2.0 * qa)
    t2 = (-qb + root) / (2.0 * qa)
    return t1 <= 1.0 and t2 >= 0.0


def _cross3(u: Vec, v: Vec) -> list[float]:
    return [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]]


def segment_meets_box(a: Vec, b: Vec, lo: Vec, hi: Vec) -> bool:
    """Closed segment a-b and closed axis-aligned box [lo, hi] (2-D or 3-D), by separating
    axes: they are disjoint iff some axis separates their projections strictly."""
    dim = len(a)
    center = [(x + y) / 2.0 for x, y in zip(lo, hi, strict=True)]
    half = [(y - x) / 2.0 for x, y in zip(lo, hi, strict=True)]
    d = _sub(b, a)
    axes: list[list[float]] = [[1.0 if i == k else 0.0 for i in range(dim)] for k in range(dim)]
    if dim == 2:
        axes.append([-d[1], d[0]])
    else:
        for k in range(3):
            axes.append(_cross3(d, axes[k]))
    for axis in axes:
        if all(x == 0.0 for x in axis):
            continue
        pa, pb = _dot(a, axis), _dot(b, axis)
        pc = _dot(center, axis)
        extent = math.fsum(h * abs(x) for h, x in zip(half, axis, strict=True))
        if max(pa, pb) < pc - extent or min(pa, pb) > pc + extent:
            return False
    return True


def point_in_bounds(x: Vec, bounds: Sequence[Sequence[float]]) -> bool:
    return all(lo <= v <= hi for v, (lo, hi) in zip(x, bounds, strict=True))


def first_hit(path, bounds, discs, boxes) -> str | None:
    """The first reason the polyline `path` is not free (out of bounds, or the obstacle a
    segment meets), None when it is. discs: [(center, radius)], boxes: [(lo, hi)]."""
    pts = [list(map(float, p)) for p in path]
    for i, p in enumerate(pts):
        if not point_in_bounds(p, bounds):
            return f"vertex {i} {p} out of the bounds"
    segments = list(zip(pts[:-1], pts[1:], strict=True)) or [(pts[0], pts[0])]
    for i, (a, b) in enumerate(segments):
        for j, (c, r) in enumerate(discs):
            if segment_meets_ball(a, b, c, r):
                return f"segment {i} meets disc {j}"
        for j, (lo, hi) in enumerate(boxes):
            if segment_meets_box(a, b, lo, hi):
                return f"segment {i} meets box {j}"
    return None
