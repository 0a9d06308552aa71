"""The time parameterisation's array work, compiled (numba), in two calls around a numpy step.

Its reference is `workbench.smoothing.timing.time_parameterise_reference` (numpy): the same
floating-point operations in the same order, so the same trajectory bit for bit. Segment
lengths sum the squared joint changes in order (numpy's `norm(axis=1)` here), the junction dot
products in einsum's two-accumulator order (as `kernel/nearest.py`), and `x ** 2` of the
velocity passes is libm's pow, as Python squares floats (`two` = 2.0 passed in, see
`kernel/ik.py`).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def segments(q, vmax, acceleration, f, cos_corner, length, unit, absu, v_cap, a_cap, dots) -> int:
    """Per segment of the path q (n, d): its length (m,), unit direction and its absolute
    values (m, d), the path speed and acceleration caps (m,) under the joint limits scaled by
    the speed factor f (f and f^2), and the dot products (m - 1,) of consecutive directions.
    Returns how many junctions between two moving segments have a dot product within 1e-12 of
    cos_corner (the ones numpy's own dot product settles: `timing._settle_near_corner`)."""
    n, d = q.shape
    for k in range(n - 1):
        s = 0.0
        for j in range(d):
            step = q[k + 1, j] - q[k, j]
            unit[k, j] = step
            s += step * step
        length[k] = math.sqrt(s)
        v_least, a_least = np.inf, np.inf
        for j in range(d):
            u = unit[k, j] / length[k] if length[k] > 0 else 0.0
            unit[k, j] = u
            absu[k, j] = abs(u)
            if absu[k, j] > 0:
                v_least = min(v_least, vmax[j] / absu[k, j])
                a_least = min(a_least, acceleration / absu[k, j])
        v_cap[k] = f * v_least if length[k] != 0 else 0.0
        a_cap[k] = (f * f) * a_least if length[k] != 0 else 1.0
    for k in range(n - 2):
        even, odd = 0.0, 0.0
        for j in range(0, d - 1, 2):
            even += unit[k, j] * unit[k + 1, j]
            odd += unit[k, j + 1] * unit[k + 1, j + 1]
        if d % 2 == 1:
            even += unit[k, d - 1] * unit[k + 1, d - 1]
        dots[k] = even + odd
    near = 0
    for k in range(n - 2):
        if length[k] > 0 and length[k + 1] > 0 and abs(dots[k] - cos_corner) <= 1e-12:
            near += 1
    return near


@numba.njit(cache=True)
def waypoint_velocities(q, v_entry, out) -> None:
    """`Trajectory.waypoint_velocities` (its reference: `waypoint_velocities_reference`) into
    out (n, d): waypoint k's junction speed (v_entry[k], 0 at the end) times the mean of the
    unit directions of the segments before and after it (the first and last segment's own at
    the ends). Lengths and directions as `segments` computes them."""
    n, d = q.shape
    if n < 2:
        out[:] = 0.0
        return
    unit = np.empty((n - 1, d))
    for k in range(n - 1):
        _unit(q, k, unit[k])
    for k in range(n):
        a = k - 1 if k > 0 else 0
        b = k if k < n - 1 else n - 2
        speed = v_entry[k] if k < n - 1 else 0.0
        for j in range(d):
            out[k, j] = speed * (0.5 * (unit[a, j] + unit[b, j])) + 0.0  # + 0.0: no -0.0


@numba.njit(cache=True, inline="always")
def _unit(q, k, u) -> None:
    # segment k's unit direction (0 when it has no length), as `segments` divides it
    s = 0.0
    for j in range(q.shape[1]):
        step = q[k + 1, j] - q[k, j]
        u[j] = step
        s += step * step
    length = math.sqrt(s)
    for j in range(q.shape[1]):
        u[j] = u[j] / length if length > 0 else 0.0


@numba.njit(cache=True)
def profile(length, absu, v_cap, a_cap, dots, cos_corner, two, vj, v_peak, times) -> float:
    """Junction speeds vj (n,) (forward and backward passes), each segment's peak speed (m,)
    and the waypoint times (n,); returns the largest joint speed."""
    m = length.shape[0]
    n = m + 1
    vj[0], vj[n - 1] = 0.0, 0.0
    for k in range(1, n - 1):
        both = (length[k - 1] > 0) & (length[k] > 0)
        vj[k] = min(v_cap[k - 1], v_cap[k]) if both and dots[k - 1] >= cos_corner else 0.0
    for k in range(m):  # forward: reachable from the entry speed
        reach = math.sqrt(math.pow(vj[k], two) + 2 * a_cap[k] * length[k])
        if reach < vj[k + 1]:
            vj[k + 1] = reach
    for k in range(m - 1, -1, -1):  # backward: able to slow down in time
        reach = math.sqrt(math.pow(vj[k + 1], two) + 2 * a_cap[k] * length[k])
        if reach < vj[k]:
            vj[k] = reach
    times[0] = 0.0
    fastest = -np.inf
    for k in range(m):
        va, vb, acc = vj[k], vj[k + 1], a_cap[k]
        vp = math.sqrt(acc * length[k] + 0.5 * (va * va + vb * vb))
        vp = v_cap[k] if v_cap[k] <= vp else vp  # np.minimum(v_cap, .)
        vp = vp if vp >= va else va  # np.maximum(., va)
        vp = vp if vp >= vb else vb
        d1 = (vp * vp - va * va) / (2 * acc)
        d3 = (vp * vp - vb * vb) / (2 * acc)
        cruise = length[k] - d1 - d3
        cruise = cruise if cruise >= 0.0 else 0.0
        cruise_time = cruise / vp if vp > 0 else 0.0
        dt = (vp - va) / acc + (vp - vb) / acc + cruise_time
        moving = length[k] != 0.0
        v_peak[k] = vp if moving else 0.0
        dt = dt if moving else 0.0
        times[k + 1] = dt if k == 0 else times[k] + dt  # np.cumsum's order
        for j in range(absu.shape[1]):
            fastest = max(fastest, v_peak[k] * absu[k, j])
    return fastest
