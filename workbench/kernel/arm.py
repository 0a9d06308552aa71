"""The arm's sphere model against the world, compiled: forward kinematics of the sphere centres,
clearances (world and self), and certified edges.

The robot is a revolute chain of 6 joints. Arrays (float64 / int64 only, one specialisation):
    frames0 (7, 4, 4)  [0] the base's world pose; [j] joint j's placement in joint j-1's frame
    axes (7, 3)        joint j's unit axis in its own frame ([0] unused)
    sph (m, 4)         sphere centre in its joint's frame, radius; grouped by part
    link_i (L, 4)      per part ("link" below: the spheres of one collision shape of a link):
                       first sphere, end sphere, joint (0 = base), 1 if checked against the world
    link_bound (L, 4)  a sphere holding all of the part's spheres (centre in the joint frame, r)
    self_pairs (P, 2)  part pairs checked against each other (the lower joint first)
    rho_world (L, 6)   rho[k, j]: a bound on the distance from joint j's axis to the centre of any
                       sphere of part k (0 for joints not below k)
    rho_self (P, 6)    the same for the upper link of a pair, joints strictly between the two
    sph_inner (m, 4)   the inner spheres: the same centres, radii that keep each one inside its
                       part's true shape (edges only; = sph when the spheres are the truth)
The world is the obstacle records (kernel.geometry) with a uniform grid over them. A state's
clearances are (L + P,): per link, its smallest sphere-to-obstacle distance minus the world
margin (capped at `cap`: farther obstacles are not searched); per self pair, the smallest
sphere-to-sphere distance minus the self margin.

params (25,): margin_world, margin_self, exempt_radius (< 0: none), cap, coarse, min_step,
exempt q (6), lower (6), upper (6), coarse_self. A part (or part pair) whose bounding spheres
are farther apart than coarse (coarse_self) takes that distance as its clearance, a lower
bound, without measuring sphere by sphere. counts (2,): states checked, edges checked (incremented).

Certified edges: along q(t) = q0 + t (q1 - q0) a point at distance rho_j from joint j's axis
moves at most sum_j |dq_j| rho_j per unit t (each joint's rotation moves it at most
|dq_j| rho_j), so a sphere of link k with clearance c at t_a stays free while
|t - t_a| * sum_j |dq_j| rho[k, j] < c. A segment [t_a, t_b] is free when for every link and
pair the clearances at its two ends add up to more than that bound over its length; otherwise
it is halved (breadth first: the bisection order) until certified, a state collides, or the
segment is shorter than min_step in every joint (then invalid, conservatively). The state at
t = 1 is q1 itself (`on_edge`), so that consecutive edges share their common state exactly and
its clearances can be reused (`check_edge_kept`, and the batch calls below).

Where a checked state's spheres touch, its inner spheres tell the two kinds of contact apart:
an inner sphere lies inside the true shape, so when it touches, the true shape does too
(COLLISION); otherwise only the padding touches (TOUCH) and the caller may decide on the true
shapes (workbench.world.exact).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from workbench.kernel.geometry import point_distance

# An edge's status. COLLISION: the inner spheres (so the true shapes) collide at a checked
# state; TOUCH: only the spheres do there.
FREE, COLLISION, UNCERTIFIED, TOUCH = 0, 1, 2, 3
BIG = 1e9
MAX_NODES = 1024  # states per edge; beyond it the edge is UNCERTIFIED (invalid)


@numba.njit(cache=True)
def forward(q, frames0, axes, sph, link_i, link_bound, T, centres, bounds) -> None:
    """World frames of the joints T (7, 3, 4), sphere centres (m, 3), link bound centres (L, 3)."""
    joint_frames(q, frames0, axes, T)
    for k in range(link_i.shape[0]):
        J = link_i[k, 2]
        for r in range(3):
            bounds[k, r] = (
                T[J, r, 0] * link_bound[k, 0]
                + T[J, r, 1] * link_bound[k, 1]
                + T[J, r, 2] * link_bound[k, 2]
                + T[J, r, 3]
            )
        for s in range(link_i[k, 0], link_i[k, 1]):
            for r in range(3):
                centres[s, r] = (
                    T[J, r, 0] * sph[s, 0] + T[J, r, 1] * sph[s, 1] + T[J, r, 2] * sph[s, 2]
                ) + T[J, r, 3]


@numba.njit(cache=True)
def frame_positions(qs, frames0, axes, joint, offset, out) -> None:
    """out (n, 3): the world position at each configuration of qs (n, 6) of a point fixed to
    joint `joint` (1-6) at `offset` (3,) in that joint's frame (e.g. the camera's origin)."""
    T = np.empty((7, 3, 4))
    for i in range(qs.shape[0]):
        joint_frames(qs[i], frames0, axes, T)
        for r in range(3):
            out[i, r] = (
                T[joint, r, 0] * offset[0] + T[joint, r, 1] * offset[1] + T[joint, r, 2] * offset[2]
            ) + T[joint, r, 3]


@numba.njit(cache=True, inline="always")  # no reference counting per call
def joint_frames(q, frames0, axes, T) -> None:
    """The joints' world frames T (7, 3, 4) at q (6,): T[0] the base, T[j] joint j's frame."""
    for r in range(3):
        for c in range(4):
            T[0, r, c] = frames0[0, r, c]
    P = np.empty((3, 4))
    R = np.empty((3, 3))
    for j in range(1, 7):
        # P = T[j-1] @ frames0[j]; then T[j] = P with its rotation times Rot(axis_j, q_j).
        for r in range(3):
            for c in range(4):
                s = 0.0
                for k in range(3):
                    s += T[j - 1, r, k] * frames0[j, k, c]
                if c == 3:
                    s += T[j - 1, r, 3]
                P[r, c] = s
        x, y, z = axes[j, 0], axes[j, 1], axes[j, 2]
        ca, sa = math.cos(q[j - 1]), math.sin(q[j - 1])
        v = 1.0 - ca
        # Rodrigues
        R[0, 0], R[0, 1], R[0, 2] = ca + x * x * v, x * y * v - z * sa, x * z * v + y * sa
        R[1, 0], R[1, 1], R[1, 2] = y * x * v + z * sa, ca + y * y * v, y * z * v - x * sa
        R[2, 0], R[2, 1], R[2, 2] = z * x * v - y * sa, z * y * v + x * sa, ca + z * z * v
        for r in range(3):
            for c in range(3):
                T[j, r, c] = P[r, 0] * R[0, c] + P[r, 1] * R[1, c] + P[r, 2] * R[2, c]
            T[j, r, 3] = P[r, 3]


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _visit(obs, o, cx, cy, cz, radius, sph, centres, s0, s1, margin, coarse, w) -> float:
    """The link's clearance w lowered by obstacle o (a link bound far enough is used as is)."""
    db = point_distance(obs, o, cx, cy, cz) - radius - margin
    if db >= w:
        return w
    if db > coarse:
        return db
    for s in range(s0, s1):
        d = point_distance(obs, o, centres[s, 0], centres[s, 1], centres[s, 2])
        d -= sph[s, 3] + margin
        if d < w:
            w = d
    return w


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _cell_range(c, reach, lo, cell, n) -> tuple[int, int]:
    a = int(math.floor((c - reach - lo) / cell))
    b = int(math.floor((c + reach - lo) / cell))
    return max(a, 0), min(b, n - 1)


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _cell_box(cx, cy, cz, reach, grid_f, grid_i) -> tuple[int, int, int, int, int, int]:
    """(x0, x1, y0, y1, z0, z1): the grid cells, inclusive, that the box of half side `reach`
    about (cx, cy, cz) overlaps; cell (x, y, z) is x + nx (y + ny z) in cell_start."""
    x0, x1 = _cell_range(cx, reach, grid_f[0], grid_f[3], grid_i[0])
    y0, y1 = _cell_range(cy, reach, grid_f[1], grid_f[3], grid_i[1])
    z0, z1 = _cell_range(cz, reach, grid_f[2], grid_f[3], grid_i[2])
    return x0, x1, y0, y1, z0, z1


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _link_clearance(
    k, sph, link_i, link_bound, centres, bounds, obs, grid_f, grid_i, cell_start, cell_items,
    global_items, stamp, margin, cap, coarse,
) -> float:  # fmt: skip
    s0, s1 = link_i[k, 0], link_i[k, 1]
    cx, cy, cz, radius = bounds[k, 0], bounds[k, 1], bounds[k, 2], link_bound[k, 3]
    w = cap
    stamp[-1] += 1
    mark = stamp[-1]
    for g in range(global_items.shape[0]):
        o = global_items[g]
        w = _visit(obs, o, cx, cy, cz, radius, sph, centres, s0, s1, margin, coarse, w)
    if cell_items.shape[0] == 0:
        return w
    nx, ny = grid_i[0], grid_i[1]
    x0, x1, y0, y1, z0, z1 = _cell_box(cx, cy, cz, radius + cap + margin, grid_f, grid_i)
    for z in range(z0, z1 + 1):
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                c = x + nx * (y + ny * z)
                for e in range(cell_start[c], cell_start[c + 1]):
                    o = cell_items[e]
                    if stamp[o] == mark:
                        continue
                    stamp[o] = mark
                    w = _visit(obs, o, cx, cy, cz, radius, sph, centres, s0, s1, margin, coarse, w)
                    if w <= 0.0:
                        return w
    return w


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _is_exempt(q, params) -> bool:
    if params[2] < 0.0:
        return False
    for j in range(6):
        if abs(q[j] - params[6 + j]) > params[2]:
            return False
    return True


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _within_limits(q, params) -> bool:
    for j in range(6):
        if q[j] < params[12 + j] or q[j] > params[18 + j]:
            return False
    return True


@numba.njit(cache=True)
def state_clearance(
    q, frames0, axes, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start,
    cell_items, global_items, stamp, params, exempt, early, clear, T, centres, bounds,
) -> bool:  # fmt: skip
    """Fill clear (L + P,) at q; True when some clearance is <= 0 (a collision). exempt: check
    without margins. early: return at the first collision (clear is then partial)."""
    forward(q, frames0, axes, sph, link_i, link_bound, T, centres, bounds)
    return placed_clearance(
        sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start, cell_items,
        global_items, stamp, params, exempt, early, clear, centres, bounds,
    )  # fmt: skip


@numba.njit(cache=True)
def placed_clearance(
    sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start, cell_items,
    global_items, stamp, params, exempt, early, clear, centres, bounds,
) -> bool:  # fmt: skip
    """`state_clearance` of spheres already placed by `forward` (centres, bounds). The radii
    are sph[:, 3]: smaller radii about the same centres (the inner spheres) keep the bounds
    valid."""
    mw = 0.0 if exempt else params[0]
    ms = 0.0 if exempt else params[1]
    cap, coarse = params[3], params[4]
    L = link_i.shape[0]
    hit = False
    for k in range(L):
        if link_i[k, 3] == 0:
            clear[k] = BIG
            continue
        w = _link_clearance(
            k, sph, link_i, link_bound, centres, bounds, obs, grid_f, grid_i, cell_start,
            cell_items, global_items, stamp, mw, cap, coarse,
        )  # fmt: skip
        clear[k] = w
        if w <= 0.0:
            hit = True
            if early:
                return True
    for p in range(self_pairs.shape[0]):
        d = pair_clearance(p, sph, link_i, link_bound, self_pairs, centres, bounds, ms, params)
        clear[L + p] = d
        if d <= 0.0:
            hit = True
            if early:
                return True
    return hit


@numba.njit(cache=True, inline="always")  # no reference counting per call
def pair_clearance(p, sph, link_i, link_bound, self_pairs, centres, bounds, ms, params) -> float:
    """Self pair p's clearance (margin ms subtracted) from placed spheres: its bound spheres'
    distance when that exceeds coarse_self, else sphere by sphere."""
    a, b = self_pairs[p, 0], self_pairs[p, 1]
    dx = bounds[a, 0] - bounds[b, 0]
    dy = bounds[a, 1] - bounds[b, 1]
    dz = bounds[a, 2] - bounds[b, 2]
    d = math.sqrt(dx * dx + dy * dy + dz * dz) - link_bound[a, 3] - link_bound[b, 3] - ms
    if d <= params[24]:
        d = BIG
        for s in range(link_i[a, 0], link_i[a, 1]):
            for t in range(link_i[b, 0], link_i[b, 1]):
                ex = centres[s, 0] - centres[t, 0]
                ey = centres[s, 1] - centres[t, 1]
                ez = centres[s, 2] - centres[t, 2]
                e = math.sqrt(ex * ex + ey * ey + ez * ez) - sph[s, 3] - sph[t, 3] - ms
                if e < d:
                    d = e
    return d


@numba.njit(cache=True)
def entry_clearance(
    i, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start, cell_items,
    global_items, stamp, params, exempt, centres, bounds,
) -> float:  # fmt: skip
    """One entry of `placed_clearance` (part i < L against the world, else self pair i - L)."""
    mw = 0.0 if exempt else params[0]
    ms = 0.0 if exempt else params[1]
    L = link_i.shape[0]
    if i >= L:
        p = i - L
        return pair_clearance(p, sph, link_i, link_bound, self_pairs, centres, bounds, ms, params)
    if link_i[i, 3] == 0:
        return BIG
    return _link_clearance(
        i, sph, link_i, link_bound, centres, bounds, obs, grid_f, grid_i, cell_start, cell_items,
        global_items, stamp, mw, params[3], params[4],
    )  # fmt: skip


@numba.njit(cache=True)
def check_state(
    q, frames0, axes, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start,
    cell_items, global_items, stamp, params, counts,
) -> bool:  # fmt: skip
    """True when q is within the limits and no sphere is nearer than its margin to anything."""
    counts[0] += 1
    if not _within_limits(q, params):
        return False
    L, m = link_i.shape[0], sph.shape[0]
    clear = np.empty(L + self_pairs.shape[0])
    T, centres, bounds = np.empty((7, 3, 4)), np.empty((m, 3)), np.empty((L, 3))
    return not state_clearance(
        q, frames0, axes, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start,
        cell_items, global_items, stamp, params, _is_exempt(q, params), True, clear, T,
        centres, bounds,
    )  # fmt: skip


@numba.njit(cache=True)
def _contact(
    sph_inner, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start, cell_items,
    global_items, stamp, params, exempt, clear, centres, bounds,
) -> int:  # fmt: skip
    """The status of a placed state whose spheres touch something: COLLISION when one of the
    inner spheres does too (they lie inside the true shapes, so those collide), else TOUCH.
    With sph_inner = sph (no true shapes known) every contact is a COLLISION."""
    if placed_clearance(
        sph_inner, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start, cell_items,
        global_items, stamp, params, exempt, True, clear, centres, bounds,
    ):  # fmt: skip
        return COLLISION
    return TOUCH


@numba.njit(cache=True, inline="always")  # no reference counting per call
def on_edge(q0, q1, dq, t, q) -> None:
    """q = the configuration at t on the edge q0 -> q1 (dq = q1 - q0): q0 + t dq, and q1
    itself at t = 1 (q0 + dq can differ from q1 in the last bit), so that an edge's end state
    is the very configuration the next edge starts from and its clearances can be reused."""
    if t == 1.0:
        for j in range(6):
            q[j] = q1[j]
    else:
        for j in range(6):
            q[j] = q0[j] + t * dq[j]


@numba.njit(cache=True)
def check_edge(
    q0, q1, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self, sph_inner,
    obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, counts, work,
) -> int:  # fmt: skip
    """FREE when every configuration on q0 -> q1 is certified free, COLLISION (or TOUCH) when
    a checked state collides (q1 first, then q0, then midpoints breadth first), else
    UNCERTIFIED.
    work (MAX_NODES + 1, L + P): room for the checked states' clearances (allocated once);
    work[MAX_NODES, 0] is set to the t of the state whose spheres touched (COLLISION, TOUCH).
    After FREE, work[0] holds q1's clearances and work[1] q0's (see check_edge_kept)."""
    return _edge(
        q0, q1, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self,
        sph_inner, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params,
        counts, work, False,
    )  # fmt: skip


@numba.njit(cache=True)
def check_edge_kept(
    q0, q1, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self, sph_inner,
    obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, counts, work,
    kept, start_row, end_row,
) -> int:  # fmt: skip
    """`check_edge` with a store of free states' clearances, kept (n, L + P): when start_row
    >= 0, kept[start_row] holds q0's (a state found free before by this world), and q0 is not
    evaluated again; when the edge is FREE and end_row >= 0, q1's go to kept[end_row]. The
    same answer as `check_edge`, one state fewer."""
    known = start_row >= 0
    if known:
        work[1, :] = kept[start_row, :]
    status = _edge(
        q0, q1, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self,
        sph_inner, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params,
        counts, work, known,
    )  # fmt: skip
    if status == FREE and end_row >= 0:
        kept[end_row, :] = work[0, :]
    return status


@numba.njit(cache=True)
def _edge(
    q0, q1, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self, sph_inner,
    obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, counts, work,
    start_known,
) -> int:  # fmt: skip
    counts[1] += 1
    if not _within_limits(q1, params) or not _within_limits(q0, params):
        counts[0] += 1
        return COLLISION  # the joint box is convex: both ends inside keep the edge inside
    L, P, m = link_i.shape[0], self_pairs.shape[0], sph.shape[0]
    nc = L + P
    T, centres, bounds = np.empty((7, 3, 4)), np.empty((m, 3)), np.empty((L, 3))
    t_of = np.empty(MAX_NODES)
    clear = work
    exempt = np.zeros(MAX_NODES, dtype=np.bool_)
    seg = np.empty((2 * MAX_NODES, 2), dtype=np.int64)
    dq = q1 - q0
    span = 0.0
    for j in range(6):
        span = max(span, abs(dq[j]))
    unit = np.zeros(nc)  # bound on the motion per unit t, per link and per pair
    for k in range(L):
        for j in range(6):
            unit[k] += rho_world[k, j] * abs(dq[j])
    for p in range(P):
        for j in range(6):
            unit[L + p] += rho_self[p, j] * abs(dq[j])
    q = np.empty(6)
    for node in range(2):
        t_of[node] = 1.0 - node
        on_edge(q0, q1, dq, t_of[node], q)
        exempt[node] = _is_exempt(q, params)
        if node == 1 and start_known:
            continue  # clear[1]: q0's clearances, measured before (a free state: no contact)
        counts[0] += 1
        if state_clearance(
            q, frames0, axes, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i,
            cell_start, cell_items, global_items, stamp, params, exempt[node], True,
            clear[node], T, centres, bounds,
        ):  # fmt: skip
            work[MAX_NODES, 0] = t_of[node]
            return _contact(
                sph_inner, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start,
                cell_items, global_items, stamp, params, exempt[node], clear[node], centres,
                bounds,
            )  # fmt: skip
    n_nodes = 2
    seg[0, 0], seg[0, 1] = 1, 0
    head, tail = 0, 1
    mw, ms = params[0], params[1]
    while head < tail:
        a, b = seg[head, 0], seg[head, 1]
        head += 1
        length = t_of[b] - t_of[a]
        mixed = exempt[a] != exempt[b]  # an exempt end's clearances lack the margins
        ok = True
        for i in range(nc):
            margin = mw if i < L else ms
            ca = clear[a, i] - (margin if mixed and exempt[a] else 0.0)
            cb = clear[b, i] - (margin if mixed and exempt[b] else 0.0)
            if unit[i] * length >= ca + cb:
                ok = False
                break
        if ok:
            continue
        if length * span < params[5] or n_nodes == MAX_NODES:
            return UNCERTIFIED
        mid = n_nodes
        n_nodes += 1
        t_of[mid] = 0.5 * (t_of[a] + t_of[b])
        on_edge(q0, q1, dq, t_of[mid], q)
        exempt[mid] = _is_exempt(q, params)
        counts[0] += 1
        if state_clearance(
            q, frames0, axes, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i,
            cell_start, cell_items, global_items, stamp, params, exempt[mid], True,
            clear[mid], T, centres, bounds,
        ):  # fmt: skip
            work[MAX_NODES, 0] = t_of[mid]
            return _contact(
                sph_inner, link_i, link_bound, self_pairs, obs, grid_f, grid_i, cell_start,
                cell_items, global_items, stamp, params, exempt[mid], clear[mid], centres,
                bounds,
            )  # fmt: skip
        seg[tail, 0], seg[tail, 1] = a, mid
        seg[tail + 1, 0], seg[tail + 1, 1] = mid, b
        tail += 2
    return FREE


@numba.njit(cache=True)
def first_invalid_edge(
    origin, targets, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self,
    sph_inner, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, counts,
    work,
) -> int:  # fmt: skip
    """Index of the first target whose edge from origin is not FREE; len(targets) if none.
    That edge's status goes in work[MAX_NODES, 1] (and, as check_edge leaves it, the t of a
    touching state in work[MAX_NODES, 0]). The origin is evaluated once: after a FREE edge
    work[1] holds its clearances."""
    for i in range(targets.shape[0]):
        status = _edge(
            origin, targets[i], frames0, axes, sph, link_i, link_bound, self_pairs, rho_world,
            rho_self, sph_inner, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp,
            params, counts, work, i > 0,
        )  # fmt: skip
        if status != FREE:
            work[MAX_NODES, 1] = status
            return i
    return targets.shape[0]


@numba.njit(cache=True)
def first_refused_segment(
    path, start, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self,
    sph_inner, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, counts,
    work,
) -> int:  # fmt: skip
    """Index of the first segment path[i] -> path[i + 1], i >= start, that is not FREE, its
    status in work[MAX_NODES, 1] (as first_invalid_edge); n - 1 if none (path (n, 6), n >= 2).
    Each vertex is evaluated once: a FREE segment's end state starts the next one."""
    for i in range(start, path.shape[0] - 1):
        if i > start:
            work[1, :] = work[0, :]  # path[i]'s clearances, the end of the FREE segment before
        status = _edge(
            path[i], path[i + 1], frames0, axes, sph, link_i, link_bound, self_pairs, rho_world,
            rho_self, sph_inner, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp,
            params, counts, work, i > start,
        )  # fmt: skip
        if status != FREE:
            work[MAX_NODES, 1] = status
            return i
    return path.shape[0] - 1


@numba.njit(cache=True)
def path_is_free(
    path, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self, sph_inner,
    obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params, counts, work,
) -> bool:  # fmt: skip
    """Every vertex and every segment of path (n, 6) FREE."""
    if path.shape[0] == 1:
        return check_state(
            path[0], frames0, axes, sph, link_i, link_bound, self_pairs, obs, grid_f, grid_i,
            cell_start, cell_items, global_items, stamp, params, counts,
        )  # fmt: skip
    refused = first_refused_segment(
        path, 0, frames0, axes, sph, link_i, link_bound, self_pairs, rho_world, rho_self,
        sph_inner, obs, grid_f, grid_i, cell_start, cell_items, global_items, stamp, params,
        counts, work,
    )  # fmt: skip
    return refused == path.shape[0] - 1


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _mark_near(obs, o, cx, cy, cz, radius, sph, centres, s0, s1, delta, near) -> None:
    if near[o] or point_distance(obs, o, cx, cy, cz) - radius > delta:
        return
    for s in range(s0, s1):
        d = point_distance(obs, o, centres[s, 0], centres[s, 1], centres[s, 2])
        if d - sph[s, 3] <= delta:
            near[o] = True
            return


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _mark_part_near(
    k, centres, bounds, sph, link_i, link_bound, obs, grid_f, grid_i, cell_start, cell_items,
    global_items, delta, near,
) -> None:  # fmt: skip
    """Set near[o] for every obstacle o within `delta` of some sphere of part k (placed)."""
    s0, s1 = link_i[k, 0], link_i[k, 1]
    cx, cy, cz, radius = bounds[k, 0], bounds[k, 1], bounds[k, 2], link_bound[k, 3]
    for g in range(global_items.shape[0]):
        _mark_near(obs, global_items[g], cx, cy, cz, radius, sph, centres, s0, s1, delta, near)
    if cell_items.shape[0] == 0:
        return
    nx, ny = grid_i[0], grid_i[1]
    x0, x1, y0, y1, z0, z1 = _cell_box(cx, cy, cz, radius + delta, grid_f, grid_i)
    for z in range(z0, z1 + 1):
        for y in range(y0, y1 + 1):
            for x in range(x0, x1 + 1):
                c = x + nx * (y + ny * z)
                for e in range(cell_start[c], cell_start[c + 1]):
                    _mark_near(
                        obs, cell_items[e], cx, cy, cz, radius, sph, centres, s0, s1, delta,
                        near,
                    )  # fmt: skip


@numba.njit(cache=True)
def obstacles_near(
    states, frames0, axes, sph, link_i, link_bound, obs, grid_f, grid_i, cell_start,
    cell_items, global_items, stamp, delta,
) -> np.ndarray:  # fmt: skip
    """(n,) bool: obstacles within `delta` of some sphere at some of the states (s, 6). As the
    arm's true shapes lie inside the spheres, no other obstacle can touch them there."""
    L, m = link_i.shape[0], sph.shape[0]
    T, centres, bounds = np.empty((7, 3, 4)), np.empty((m, 3)), np.empty((L, 3))
    near = np.zeros(obs.shape[0], dtype=np.bool_)
    for i in range(states.shape[0]):
        forward(states[i], frames0, axes, sph, link_i, link_bound, T, centres, bounds)
        for k in range(L):
            _mark_part_near(
                k, centres, bounds, sph, link_i, link_bound, obs, grid_f, grid_i, cell_start,
                cell_items, global_items, delta, near,
            )  # fmt: skip
    return near


@numba.njit(cache=True)
def part_obstacles(
    k, centres, bounds, sph, link_i, link_bound, obs, grid_f, grid_i, cell_start, cell_items,
    global_items, delta,
) -> np.ndarray:  # fmt: skip
    """Indices of the obstacles within `delta` of some sphere of part k, its centres and bound
    placed at one state (by `forward`): the only obstacles whose true distance to the part can
    be below delta, as its true shape lies inside the spheres (the exact fallback's query)."""
    near = np.zeros(obs.shape[0], dtype=np.bool_)
    _mark_part_near(
        k, centres, bounds, sph, link_i, link_bound, obs, grid_f, grid_i, cell_start,
        cell_items, global_items, delta, near,
    )  # fmt: skip
    return np.nonzero(near)[0]


@numba.njit(cache=True)
def segment_failing(a_clear, a_exact, b_clear, b_exact, unit_spheres, unit_exact, a_shift,
                    b_shift, length, out) -> int:  # fmt: skip
    """The clearances (indices into out, their count returned) that do not certify a segment of
    `length` (in t), the exact fallback's test. At each end an entry's clearance is its exact
    (true-shape) value where known (not NaN, with the unit_exact motion bound), else the
    spheres' (unit_spheres), less the end's shift (an exempt end's missing margin). A clearance
    c with bound u per unit t lasts c / u; the entry certifies the segment when both ends are
    clear and together last longer than it."""
    n = 0
    for i in range(a_clear.shape[0]):
        known_a, known_b = not math.isnan(a_exact[i]), not math.isnan(b_exact[i])
        ca = (a_exact[i] if known_a else a_clear[i]) - a_shift[i]
        cb = (b_exact[i] if known_b else b_clear[i]) - b_shift[i]
        ua = unit_exact[i] if known_a else unit_spheres[i]
        ub = unit_exact[i] if known_b else unit_spheres[i]
        if ca <= 0.0 or cb <= 0.0:
            out[n] = i
            n += 1
            continue
        lasts = (ca / ua if ua > 0.0 else BIG) + (cb / ub if ub > 0.0 else BIG)
        if not lasts > length:
            out[n] = i
            n += 1
    return n


@numba.njit(cache=True)
def part_poses(T, link_i, placements, out) -> None:
    """out[k] (3, 4): part k's shape pose in the world, its joint's frame T[J] times its
    placement in that frame (4, 4)."""
    for k in range(link_i.shape[0]):
        J = link_i[k, 2]
        for r in range(3):
            for c in range(4):
                v = 0.0
                for e in range(3):
                    v += T[J, r, e] * placements[k, e, c]
                if c == 3:
                    v += T[J, r, 3]
                out[k, r, c] = v
