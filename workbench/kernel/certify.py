"""The exact fallback, compiled: states and edges the spheres cannot decide, decided on the arm's
true shapes (cylinders and boxes) with GJK distances (workbench.kernel.gjk).

The reference is `workbench.world.exact.ExactFallback` (Python, coal's distances): this module
is the same algorithm step for step, so that the tests can hold one against the other.
- A state: an entry (part or self pair) whose sphere clearance is <= 0 collides when an inner
  sphere touches (the true shape does too), else when its exact clearance is <= 0.
- An edge: the touched state first (where the kernel's spheres touched), then q1, q0, then
  midpoints breadth first, at most EXACT_MAX_NODES states. A segment is certified when every
  entry's two end clearances last longer than it (`_failing`): an exact clearance with the
  motion bound widened by the part's largest sphere (its true shape lies inside its spheres).

Part shapes: `parts` (L, RECORD) are CYLINDER or BOX rows in their joint's frame (centre and
orientation there); `place_parts` poses them in the world at a state. extra (L + P, 6): the
widening of the motion bounds per joint. padding (L + P,): how much farther the true shapes
may be than the spheres (a part's obstacles are searched that far beyond its clearance).
ex_counts (2,): fallback states evaluated, exact distances computed (incremented).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from workbench.kernel.arm import (
    BIG,
    _cell_box,
    _is_exempt,
    _within_limits,
    entry_clearance,
    forward,
    on_edge,
    segment_failing,
    state_clearance,
)
from workbench.kernel.geometry import point_distance
from workbench.kernel.gjk import shape_distance, shape_distance_until

ROUNDING_SLACK = 1e-9  # m: off every GJK distance (its lower bound may exceed by rounding)
EXACT_MAX_NODES = 64  # bisection states per edge (ends included); an edge needing more is refused
_UNKNOWN, _FREE, _COLLIDES = -1, 0, 1


@numba.njit(cache=True)
def place_parts(T, link_i, parts, out) -> None:
    """out (L, RECORD): the parts' shapes posed in the world, their joint's frame T[J] (3, 4)
    times their pose in it."""
    for k in range(link_i.shape[0]):
        J = link_i[k, 2]
        for c in range(out.shape[1]):
            out[k, c] = parts[k, c]
        for r in range(3):
            out[k, 1 + r] = (
                T[J, r, 0] * parts[k, 1] + T[J, r, 1] * parts[k, 2] + T[J, r, 2] * parts[k, 3]
            ) + T[J, r, 3]
            for c in range(3):
                out[k, 8 + 3 * r + c] = (
                    T[J, r, 0] * parts[k, 8 + c]
                    + T[J, r, 1] * parts[k, 11 + c]
                    + T[J, r, 2] * parts[k, 14 + c]
                )


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _visit_exact(obs, o, placed, k, sph, centres, s0, s1, cx, cy, cz, radius, value, ex_counts):
    """value lowered by obstacle o's exact distance to part k, when it can be lower: the
    part's bound and then its spheres give lower bounds first (its shape lies inside them)."""
    if point_distance(obs, o, cx, cy, cz) - radius >= value:
        return value
    near = BIG
    for s in range(s0, s1):
        d = point_distance(obs, o, centres[s, 0], centres[s, 1], centres[s, 2]) - sph[s, 3]
        if d < near:
            near = d
    if near >= value:
        return value
    ex_counts[1] += 1
    # GJK may stop once its bound clears value: min(value, .) is the same either way
    d = shape_distance_until(placed, k, obs, o, value + ROUNDING_SLACK)
    return min(value, d - ROUNDING_SLACK)


@numba.njit(cache=True)
def part_distance(
    k, placed, sph, link_i, link_bound, centres, bounds, obs, grid_f, grid_i, cell_start,
    cell_items, global_items, stamp, reach, ex_counts,
) -> float:  # fmt: skip
    """The exact distance from part k's true shape (placed (L, RECORD)) to the nearest
    obstacle, or `reach` if none is nearer (obstacles beyond reach of its spheres are not
    looked at: they are no nearer to the shape)."""
    s0, s1 = link_i[k, 0], link_i[k, 1]
    cx, cy, cz, radius = bounds[k, 0], bounds[k, 1], bounds[k, 2], link_bound[k, 3]
    value = reach
    stamp[-1] += 1
    mark = stamp[-1]
    for g in range(global_items.shape[0]):
        o = global_items[g]
        value = _visit_exact(
            obs, o, placed, k, sph, centres, s0, s1, cx, cy, cz, radius, value, ex_counts
        )
    if cell_items.shape[0] == 0:
        return value
    nx, ny = grid_i[0], grid_i[1]
    x0, x1, y0, y1, z0, z1 = _cell_box(cx, cy, cz, radius + reach, grid_f, grid_i)
    for z in range(z0, z1 + 1):
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                c = x + nx * (y + ny * z)
                for e in range(cell_start[c], cell_start[c + 1]):
                    o = cell_items[e]
                    if stamp[o] == mark:
                        continue
                    stamp[o] = mark
                    value = _visit_exact(
                        obs, o, placed, k, sph, centres, s0, s1, cx, cy, cz, radius, value,
                        ex_counts,
                    )  # fmt: skip
    return value


@numba.njit(cache=True)
def _entry_exact(
    i, exempt, clear_i, placed, sph, link_i, link_bound, self_pairs, centres, bounds, obs,
    grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, padding, ex_counts,
) -> float:  # fmt: skip
    """Entry i's clearance on the true shapes at a placed state (margins subtracted)."""
    L = link_i.shape[0]
    mw = 0.0 if exempt else params[0]
    ms = 0.0 if exempt else params[1]
    if i < L:
        reach = clear_i + mw + padding[i]
        value = part_distance(
            i, placed, sph, link_i, link_bound, centres, bounds, obs, grid_f, grid_i,
            cell_start, cell_items, global_items, stamp, reach, ex_counts,
        )  # fmt: skip
        return value - mw
    a, b = self_pairs[i - L, 0], self_pairs[i - L, 1]
    ex_counts[1] += 1
    return shape_distance(placed, a, placed, b) - ROUNDING_SLACK - ms


@numba.njit(cache=True)
def _state_collides(
    exempt, clear, exact, placed, sph, sph_inner, link_i, link_bound, self_pairs, centres,
    bounds, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, padding,
    ex_counts,
) -> bool:  # fmt: skip
    """A placed state (its clearances `clear`, exact ones so far in `exact`, NaN unknown)
    collides on the true shapes."""
    # An inner sphere touches (the true shape does too) only in an entry whose spheres do:
    # same centres, smaller radii, the same bound spheres.
    for i in range(clear.shape[0]):
        if clear[i] > 0.0:
            continue
        inner = entry_clearance(
            i, sph_inner, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start,
            cell_items, global_items, stamp, params, exempt, centres, bounds,
        )  # fmt: skip
        if inner <= 0.0:
            return True
    for i in range(clear.shape[0]):
        if clear[i] <= 0.0:
            if math.isnan(exact[i]):
                exact[i] = _entry_exact(
                    i, exempt, clear[i], placed, sph, link_i, link_bound, self_pairs, centres,
                    bounds, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp,
                    params, padding, ex_counts,
                )  # fmt: skip
            if exact[i] <= 0.0:
                return True
    return False


# -- the fallback's states and edges ---------------------------------------------------------
# Arguments travel as tuples: robot = (frames0, axes, sph, link_i, link_bound, self_pairs,
# sph_inner, parts, padding), world = (obs, grid_f, grid_i, cell_start, cell_items,
# global_items, stamp). An edge's states live in `nodes` = (t_of (N,), clear (N, L + P),
# exact (N, L + P), exempt (N,), verdict (N,), at (3,): states so far, the state whose spheres
# are placed in `placed`, the state whose parts are); `placed` = (T, centres, bounds, parts
# posed, q).


@numba.njit(cache=True)
def _new_nodes(n, nc):
    return (
        np.empty(n),
        np.empty((n, nc)),
        np.full((n, nc), np.nan),
        np.zeros(n, dtype=np.bool_),
        np.full(n, _UNKNOWN, dtype=np.int64),
        np.array([0, -1, -1], dtype=np.int64),
    )


@numba.njit(cache=True)
def _new_placed(m, L, columns):
    return (
        np.empty((7, 3, 4)),
        np.empty((m, 3)),
        np.empty((L, 3)),
        np.empty((L, columns)),
        np.empty(6),
    )


@numba.njit(cache=True)
def _place(n, q0, q1, dq, robot, nodes, placed, with_parts) -> None:
    """Make state n the placed one (its spheres, and its parts' shapes if with_parts)."""
    frames0, axes, sph, link_i, link_bound, _, _, parts, _ = robot
    t_of, at = nodes[0], nodes[5]
    T, centres, bounds, posed, q = placed[0], placed[1], placed[2], placed[3], placed[4]
    if at[1] != n:
        on_edge(q0, q1, dq, t_of[n], q)
        forward(q, frames0, axes, sph, link_i, link_bound, T, centres, bounds)
        at[1], at[2] = n, -1
    if with_parts and at[2] != n:
        place_parts(T, link_i, parts, posed)
        at[2] = n


@numba.njit(cache=True)
def _state(t, q0, q1, dq, robot, world, params, nodes, placed, ex_counts) -> int:
    """The index of the edge's state at t, evaluated (its sphere clearances) on first need."""
    frames0, axes, sph, link_i, link_bound, self_pairs, _, _, _ = robot
    obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp = world
    t_of, clear, _, exempt, _, at = nodes
    for n in range(at[0]):
        if t_of[n] == t:
            return n
    n = at[0]
    at[0] += 1
    t_of[n] = t
    q = placed[4]
    on_edge(q0, q1, dq, t, q)
    exempt[n] = _is_exempt(q, params)
    state_clearance(
        q, frames0, axes, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i,
        cell_start, cell_items, global_items, stamp, params, exempt[n], False, clear[n],
        placed[0], placed[1], placed[2],
    )  # fmt: skip
    at[1], at[2] = n, -1
    ex_counts[0] += 1
    return n


@numba.njit(cache=True)
def _collides(n, q0, q1, dq, robot, world, params, nodes, placed, ex_counts) -> bool:
    """State n collides on the true shapes (decided once)."""
    _, _, sph, link_i, link_bound, self_pairs, sph_inner, _, padding = robot
    obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp = world
    _, clear, exact, exempt, verdict, _ = nodes
    if verdict[n] == _UNKNOWN:
        _place(n, q0, q1, dq, robot, nodes, placed, True)
        hit = _state_collides(
            exempt[n], clear[n], exact[n], placed[3], sph, sph_inner, link_i, link_bound,
            self_pairs, placed[1], placed[2], obs, grid_f, grid_i, cell_start, cell_items,
            global_items, stamp, params, padding, ex_counts,
        )  # fmt: skip
        verdict[n] = _COLLIDES if hit else _FREE
    return verdict[n] == _COLLIDES


@numba.njit(cache=True)
def _exact_at(n, i, q0, q1, dq, robot, world, params, nodes, placed, ex_counts) -> None:
    """Entry i's exact clearance at state n, measured on first need."""
    _, _, sph, link_i, link_bound, self_pairs, _, _, padding = robot
    obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp = world
    _, clear, exact, exempt, _, _ = nodes
    if math.isnan(exact[n, i]):
        _place(n, q0, q1, dq, robot, nodes, placed, True)
        exact[n, i] = _entry_exact(
            i, exempt[n], clear[n, i], placed[3], sph, link_i, link_bound, self_pairs,
            placed[1], placed[2], obs, grid_f, grid_i, cell_start, cell_items, global_items,
            stamp, params, padding, ex_counts,
        )  # fmt: skip


@numba.njit(cache=True)
def _failing(a, b, length, unit_spheres, unit_exact, margins, no_shift, nodes, out) -> int:
    """The entries (into out, their count returned) that do not certify the segment a -> b of
    `length` in t (`segment_failing`); an exempt end facing a non-exempt one counts its
    clearances less the margins they were measured without."""
    _, clear, exact, exempt, _, _ = nodes
    mixed = exempt[a] != exempt[b]
    return segment_failing(
        clear[a], exact[a], clear[b], exact[b], unit_spheres, unit_exact,
        margins if mixed and exempt[a] else no_shift,
        margins if mixed and exempt[b] else no_shift, length, out,
    )  # fmt: skip


@numba.njit(cache=True)
def exact_edge(q0, q1, touched, robot, rho, world, params, ex_counts) -> bool:
    """True when every configuration on q0 -> q1 is certified free on the true shapes where
    the spheres do not suffice. touched: the t where the kernel's spheres touched (< 0: none),
    looked at first. rho = (rho_world, rho_self, extra): the motion bounds and their widening
    for the true shapes (L + P, 6)."""
    if not _within_limits(q1, params) or not _within_limits(q0, params):
        return False
    link_i, self_pairs, sph = robot[3], robot[5], robot[2]
    rho_world, rho_self, extra = rho
    L, P = link_i.shape[0], self_pairs.shape[0]
    nc = L + P
    nodes = _new_nodes(EXACT_MAX_NODES + 1, nc)  # + 1: the touched state, if off the grid
    placed = _new_placed(sph.shape[0], L, robot[7].shape[1])
    dq = q1 - q0
    span = 0.0
    for j in range(6):
        span = max(span, abs(dq[j]))
    unit_spheres, unit_exact, margins = np.zeros(nc), np.zeros(nc), np.empty(nc)
    no_shift = np.zeros(nc)
    for i in range(nc):
        for j in range(6):
            u = (rho_world[i, j] if i < L else rho_self[i - L, j]) * abs(dq[j])
            unit_spheres[i] += u
            unit_exact[i] += u + extra[i, j] * abs(dq[j])
        margins[i] = params[0] if i < L else params[1]
    if touched >= 0.0:
        if _collides(
            _state(touched, q0, q1, dq, robot, world, params, nodes, placed, ex_counts),
            q0, q1, dq, robot, world, params, nodes, placed, ex_counts,
        ):  # fmt: skip
            return False
    ends = np.empty(2, dtype=np.int64)
    for e in range(2):
        ends[e] = _state(1.0 - e, q0, q1, dq, robot, world, params, nodes, placed, ex_counts)
        if _collides(ends[e], q0, q1, dq, robot, world, params, nodes, placed, ex_counts):
            return False
    queue = np.empty((2 * EXACT_MAX_NODES, 2), dtype=np.int64)
    queue[0, 0], queue[0, 1] = ends[1], ends[0]
    head, tail = 0, 1
    budget = EXACT_MAX_NODES - 2
    failing = np.empty(nc, dtype=np.int64)
    t_of = nodes[0]
    while head < tail:
        a, b = queue[head, 0], queue[head, 1]
        head += 1
        length = t_of[b] - t_of[a]
        k = _failing(a, b, length, unit_spheres, unit_exact, margins, no_shift, nodes, failing)
        if k > 0:  # the true shapes may be farther than the spheres
            for f in range(k):
                i = failing[f]
                _exact_at(a, i, q0, q1, dq, robot, world, params, nodes, placed, ex_counts)
                _exact_at(b, i, q0, q1, dq, robot, world, params, nodes, placed, ex_counts)
            k = _failing(a, b, length, unit_spheres, unit_exact, margins, no_shift, nodes, failing)
        if k == 0:
            continue
        if length * span < params[5] or budget == 0:
            return False
        budget -= 1
        mid = _state(0.5 * (t_of[a] + t_of[b]), q0, q1, dq, robot, world, params, nodes, placed,
                     ex_counts)  # fmt: skip
        if _collides(mid, q0, q1, dq, robot, world, params, nodes, placed, ex_counts):
            return False
        queue[tail, 0], queue[tail, 1] = a, mid
        queue[tail + 1, 0], queue[tail + 1, 1] = mid, b
        tail += 2
    return True


@numba.njit(cache=True)
def exact_state_valid(q, robot, world, params, ex_counts) -> bool:
    """True when q is within the limits and free on the true shapes where the spheres touch."""
    if not _within_limits(q, params):
        return False
    L, P = robot[3].shape[0], robot[5].shape[0]
    nodes = _new_nodes(1, L + P)
    placed = _new_placed(robot[2].shape[0], L, robot[7].shape[1])
    zero = np.zeros(6)
    n = _state(0.0, q, q, zero, robot, world, params, nodes, placed, ex_counts)
    return not _collides(n, q, q, zero, robot, world, params, nodes, placed, ex_counts)
