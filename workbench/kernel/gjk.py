"""Distances between convex shapes (GJK, compiled): the exact fallback's replacement for coal's.

Shapes are the obstacle records of `workbench.kernel.geometry` (SPHERE, CAPSULE, BOX) plus
CYLINDER, the arm's joint housings:
    CYLINDER  a: centre; b[0]: radius, b[1]: half length; R: orientation (axis = R's z column)
A sphere is a point and a capsule a segment, each grown by its radius: GJK runs on those cores
and the radii are subtracted afterwards.

The answer is a certified lower bound, not an estimate. For any direction v the support point
w of the cores' Minkowski difference D = A - B that minimises w . v gives
dist(A, B) >= w . v / |v| (the plane through w normal to v separates D from the origin as far
as that). GJK's iterates v converge to the closest point of D, so the best of these bounds
converges to the distance; we stop when it is within TOLERANCE of |v| (an upper bound), or
after MAX_ITERATIONS with the bound reached so far. Only the support functions need to be
exact; a closest-point step that went wrong would only slow the convergence.
"""

from __future__ import annotations

import math

import numba
import numpy as np

from workbench.kernel.geometry import BOX, CAPSULE, RECORD, SPHERE

CYLINDER = 3
TOLERANCE = 1e-9  # m: the gap between GJK's upper and lower bounds at which it stops
MAX_ITERATIONS = 64


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _support(shape, i, dx, dy, dz, out) -> None:
    """out (3,): the point of shape i's core farthest along d."""
    kind = shape[i, 0]
    if kind == SPHERE:
        out[0], out[1], out[2] = shape[i, 1], shape[i, 2], shape[i, 3]
        return
    if kind == CAPSULE:
        ux, uy, uz = shape[i, 4] - shape[i, 1], shape[i, 5] - shape[i, 2], shape[i, 6] - shape[i, 3]
        end = 4 if ux * dx + uy * dy + uz * dz > 0.0 else 1
        out[0], out[1], out[2] = shape[i, end], shape[i, end + 1], shape[i, end + 2]
        return
    # R row-major at 8:17: column c of R is shape[i, 8 + c], shape[i, 11 + c], shape[i, 14 + c].
    lx = shape[i, 8] * dx + shape[i, 11] * dy + shape[i, 14] * dz  # d in the shape's frame
    ly = shape[i, 9] * dx + shape[i, 12] * dy + shape[i, 15] * dz
    lz = shape[i, 10] * dx + shape[i, 13] * dy + shape[i, 16] * dz
    if kind == BOX:
        px = shape[i, 4] if lx > 0.0 else -shape[i, 4]
        py = shape[i, 5] if ly > 0.0 else -shape[i, 5]
        pz = shape[i, 6] if lz > 0.0 else -shape[i, 6]
    else:  # CYLINDER: the rim point of the end face towards d
        radius, half = shape[i, 4], shape[i, 5]
        pz = half if lz > 0.0 else -half
        norm = math.sqrt(lx * lx + ly * ly)
        px, py = (radius * lx / norm, radius * ly / norm) if norm > 0.0 else (0.0, 0.0)
    for r in range(3):
        out[r] = (
            shape[i, 1 + r]
            + shape[i, 8 + 3 * r] * px
            + shape[i, 9 + 3 * r] * py
            + shape[i, 10 + 3 * r] * pz
        )


@numba.njit(cache=True)
def core_radius(shape, i) -> float:
    """How much shape i is grown around its core (spheres and capsules; 0 otherwise)."""
    kind = shape[i, 0]
    return shape[i, 7] if kind == SPHERE or kind == CAPSULE else 0.0


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _closest_on_simplex(W, n, v, keep, G, rhs, mu) -> int:
    """The point of the simplex W[:n] (n <= 4 points of R^3) nearest the origin, into v; the
    points of the face it lies in are moved to W's front and their count returned. Every face
    holding the newest point W[n - 1] is tried: its affine hull's nearest point counts when it
    lies inside the face (positive barycentric weights); the nearest such point is the
    simplex's. Only those faces: W[:n - 1] is the face the last v lay in (v its nearest point)
    and the newest point w passed the stopping test, w . v < |v|^2 - TOLERANCE |v|, so the
    segment from v towards w comes nearer the origin than v: the nearest point of the new
    simplex is not in the old face, and a face without w holds no point nearer than v (van den
    Bergen, "Collision Detection in Interactive 3D Environments", 4.3.3). 8 of the 15 faces of
    a tetrahedron, 4 of 7, 2 of 3 (the exact fallback's replayed edge calls: 0.89x the time,
    scripts/exact_replay.py). Any v still gives a certified bound (the support points decide
    it, not this step), so a rounding that this choice could change would change the iterates
    only, never the bound's validity.
    keep (4,), G (3, 3), rhs (3,), mu (3,): scratch."""
    best = math.inf
    top = 1 << (n - 1)
    best_mask = top
    bx, by, bz = W[n - 1, 0], W[n - 1, 1], W[n - 1, 2]
    for low in range(top):  # every face with the newest point W[n - 1]
        mask = low | top
        k = 0
        for j in range(n):
            if mask & (1 << j):
                keep[k] = j
                k += 1
        o = keep[0]
        x, y, z = W[o, 0], W[o, 1], W[o, 2]
        if k > 1:
            # Minimise |W_o + sum_r mu_r E_r|, E_r = W_keep[r+1] - W_o: G mu = -E^T W_o.
            m = k - 1
            for r in range(m):
                a = keep[r + 1]
                ex, ey, ez = W[a, 0] - x, W[a, 1] - y, W[a, 2] - z
                rhs[r] = -(ex * x + ey * y + ez * z)
                for c in range(m):
                    b = keep[c + 1]
                    G[r, c] = ex * (W[b, 0] - x) + ey * (W[b, 1] - y) + ez * (W[b, 2] - z)
            if not _solve_gram(G, rhs, m, mu):
                continue  # a degenerate face: its points are found through its sub-faces
            lam0 = 1.0
            inside = True
            for r in range(m):
                lam0 -= mu[r]
                if mu[r] <= 0.0:
                    inside = False
            if not inside or lam0 <= 0.0:
                continue
            px, py, pz = x, y, z
            for r in range(m):
                a = keep[r + 1]
                x += mu[r] * (W[a, 0] - px)
                y += mu[r] * (W[a, 1] - py)
                z += mu[r] * (W[a, 2] - pz)
        d = x * x + y * y + z * z
        if d < best:
            best, best_mask = d, mask
            bx, by, bz = x, y, z
    v[0], v[1], v[2] = bx, by, bz
    k = 0
    for j in range(n):
        if best_mask & (1 << j):
            for c in range(3):
                W[k, c] = W[j, c]  # j >= k: a forward copy keeps the points not yet moved
            k += 1
    return k


@numba.njit(cache=True, inline="always")  # no reference counting per call
def _solve_gram(G, rhs, m, out) -> bool:
    """Solve G[:m, :m] x = rhs[:m] (m <= 3) for a Gram matrix by Cholesky (in place, lower
    triangle); False when it is nearly singular (the face is degenerate)."""
    for r in range(m):
        s = G[r, r]
        for c in range(r):
            s -= G[r, c] * G[r, c]
        if not s > 1e-12 * G[r, r]:
            return False
        G[r, r] = math.sqrt(s)
        for q in range(r + 1, m):
            t = G[q, r]
            for c in range(r):
                t -= G[q, c] * G[r, c]
            G[q, r] = t / G[r, r]
    for r in range(m):  # L y = rhs
        t = rhs[r]
        for c in range(r):
            t -= G[r, c] * out[c]
        out[r] = t / G[r, r]
    for r in range(m - 1, -1, -1):  # L^T x = y
        t = out[r]
        for c in range(r + 1, m):
            t -= G[c, r] * out[c]
        out[r] = t / G[r, r]
    return True


@numba.njit(cache=True)
def core_distance(A, i, B, j) -> float:
    """A lower bound (within TOLERANCE when converged) on the distance between the cores of
    shapes A[i] and B[j]; 0 when they intersect."""
    return core_distance_until(A, i, B, j, math.inf)


@numba.njit(cache=True)
def core_distance_until(A, i, B, j, stop) -> float:
    """`core_distance`, or an earlier lower bound once one reaches `stop`. The bound only rises
    over the iterations, so a caller that keeps min(value, distance) with stop = value gets
    the same answer either way (the exact fallback's nearest-obstacle search)."""
    W = np.empty((4, 3))
    keep = np.empty(4, dtype=np.int64)
    G, rhs, mu = np.empty((3, 3)), np.empty(3), np.empty(3)
    v = np.empty(3)
    sa, sb = np.empty(3), np.empty(3)
    _support(A, i, 1.0, 0.0, 0.0, sa)  # any point of D to start from
    _support(B, j, -1.0, 0.0, 0.0, sb)
    v[0], v[1], v[2] = sa[0] - sb[0], sa[1] - sb[1], sa[2] - sb[2]
    n = 0
    lower = 0.0
    for _ in range(MAX_ITERATIONS):
        vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2]
        if vv == 0.0:
            return 0.0  # the origin is a point of D: the cores meet
        _support(A, i, -v[0], -v[1], -v[2], sa)
        _support(B, j, v[0], v[1], v[2], sb)
        wx, wy, wz = sa[0] - sb[0], sa[1] - sb[1], sa[2] - sb[2]
        norm = math.sqrt(vv)
        bound = (v[0] * wx + v[1] * wy + v[2] * wz) / norm
        if bound > lower:
            lower = bound
        if norm - lower <= TOLERANCE or lower >= stop:
            return lower
        W[n, 0], W[n, 1], W[n, 2] = wx, wy, wz
        n = _closest_on_simplex(W, n + 1, v, keep, G, rhs, mu)
        if n == 4:
            return lower  # the origin inside the tetrahedron (to rounding): the cores meet
    return lower


@numba.njit(cache=True)
def shape_distance(A, i, B, j) -> float:
    """A lower bound on the distance between shapes A[i] and B[j] (negative: they overlap by
    at least that much of their radii; 0 or less means they touch or overlap)."""
    return core_distance(A, i, B, j) - core_radius(A, i) - core_radius(B, j)


@numba.njit(cache=True)
def shape_distance_until(A, i, B, j, stop) -> float:
    """`shape_distance`, or an earlier lower bound once one reaches `stop` (see
    `core_distance_until`)."""
    ra, rb = core_radius(A, i), core_radius(B, j)
    # 1e-12 m above stop: far more than the rounding of "+ ra + rb", so a bound that stopped
    # early still lies above stop once the radii are taken off (as shape_distance rounds)
    return core_distance_until(A, i, B, j, stop + ra + rb + 1e-12) - ra - rb


def cylinder_record(centre: np.ndarray, R: np.ndarray, radius: float, half: float) -> np.ndarray:
    """A CYLINDER row (RECORD columns) for the shape functions (numpy; tests and tools)."""
    row = np.zeros(RECORD)
    row[0], row[1:4], row[4], row[5] = CYLINDER, centre, radius, half
    row[8:17] = np.asarray(R, dtype=float).reshape(9)
    return row


def box_record(centre: np.ndarray, R: np.ndarray, half: np.ndarray) -> np.ndarray:
    row = np.zeros(RECORD)
    row[0], row[1:4], row[4:7] = BOX, centre, half
    row[8:17] = np.asarray(R, dtype=float).reshape(9)
    return row
