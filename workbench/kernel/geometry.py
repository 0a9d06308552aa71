"""Signed distances from a point to the world's primitives, and a uniform grid over them.

An obstacle is one row of a float64 record array (`RECORD` columns):
    0      kind: SPHERE, CAPSULE or BOX
    1:4    a: sphere centre, capsule end p0, or box centre (world frame, m)
    4:7    b: capsule end p1, or box half extents (m); unused for spheres
    7      radius (sphere, capsule); unused for boxes
    8:17   box orientation R (3x3, row-major): world = R @ box-local
A sphere of the arm at centre c, radius r is then at clearance `point_distance(c) - r`.
"""

from __future__ import annotations

import math

import numba
import numpy as np

SPHERE, CAPSULE, BOX = 0, 1, 2
RECORD = 17


@numba.njit(cache=True, inline="always")  # no reference counting per call
def point_distance(obs: np.ndarray, i: int, px: float, py: float, pz: float) -> float:
    """Signed distance (m) from the point p to the surface of obstacle i (negative inside)."""
    kind = obs[i, 0]
    ax, ay, az = obs[i, 1], obs[i, 2], obs[i, 3]
    if kind == SPHERE:
        return math.sqrt((px - ax) ** 2 + (py - ay) ** 2 + (pz - az) ** 2) - obs[i, 7]
    if kind == CAPSULE:
        ux, uy, uz = obs[i, 4] - ax, obs[i, 5] - ay, obs[i, 6] - az
        wx, wy, wz = px - ax, py - ay, pz - az
        uu = ux * ux + uy * uy + uz * uz
        t = 0.0
        if uu > 0.0:
            t = min(1.0, max(0.0, (wx * ux + wy * uy + wz * uz) / uu))
        dx, dy, dz = wx - t * ux, wy - t * uy, wz - t * uz
        return math.sqrt(dx * dx + dy * dy + dz * dz) - obs[i, 7]
    # Box: p in the box frame is R^T (p - centre); then the classic signed box distance.
    dx, dy, dz = px - ax, py - ay, pz - az
    lx = obs[i, 8] * dx + obs[i, 11] * dy + obs[i, 14] * dz
    ly = obs[i, 9] * dx + obs[i, 12] * dy + obs[i, 15] * dz
    lz = obs[i, 10] * dx + obs[i, 13] * dy + obs[i, 16] * dz
    qx, qy, qz = abs(lx) - obs[i, 4], abs(ly) - obs[i, 5], abs(lz) - obs[i, 6]
    ox, oy, oz = max(qx, 0.0), max(qy, 0.0), max(qz, 0.0)
    outside = math.sqrt(ox * ox + oy * oy + oz * oz)
    inside = min(max(qx, max(qy, qz)), 0.0)
    return outside + inside


@numba.njit(cache=True)
def point_distances(obs: np.ndarray, points: np.ndarray) -> np.ndarray:
    """(k, n) signed distances of points (k, 3) to every obstacle (n rows): a test seam."""
    out = np.empty((points.shape[0], obs.shape[0]))
    for k in range(points.shape[0]):
        for i in range(obs.shape[0]):
            out[k, i] = point_distance(obs, i, points[k, 0], points[k, 1], points[k, 2])
    return out


def bounding_boxes(obs: np.ndarray) -> np.ndarray:
    """(n, 6) axis-aligned bounds (min xyz, max xyz) of the obstacle records (numpy)."""
    kind = obs[:, 0]
    a, b, r = obs[:, 1:4], obs[:, 4:7], obs[:, 7:8]
    lo = np.where((kind == SPHERE)[:, None], a - r, 0.0)
    hi = np.where((kind == SPHERE)[:, None], a + r, 0.0)
    cap = kind == CAPSULE
    lo[cap] = np.minimum(a[cap], b[cap]) - r[cap]
    hi[cap] = np.maximum(a[cap], b[cap]) + r[cap]
    box = kind == BOX
    rot = obs[box, 8:17].reshape(-1, 3, 3)
    extent = np.einsum("nij,nj->ni", np.abs(rot), b[box])
    lo[box] = a[box] - extent
    hi[box] = a[box] + extent
    return np.hstack([lo, hi])


@numba.njit(cache=True)
def build_grid(
    aabb: np.ndarray, lo: np.ndarray, cell: float, dims: np.ndarray, max_cells: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bin obstacles into a uniform grid (origin `lo`, edge `cell`, `dims` cells per axis):
    (cell_start (ncells+1,), cell_items, global_items). An obstacle goes into every cell its
    bounds overlap; one that would span more than `max_cells` cells goes to `global_items`,
    which every query visits. Two passes (count, fill), linear in the number of entries."""
    nx, ny, nz = dims[0], dims[1], dims[2]
    n = aabb.shape[0]
    ranges = np.empty((n, 6), dtype=np.int64)
    counts = np.zeros(nx * ny * nz + 1, dtype=np.int64)
    is_global = np.zeros(n, dtype=np.bool_)
    n_global = 0
    for i in range(n):
        for k in range(3):
            d = dims[k]
            c0 = int(math.floor((aabb[i, k] - lo[k]) / cell))
            c1 = int(math.floor((aabb[i, 3 + k] - lo[k]) / cell))
            ranges[i, k] = min(max(c0, 0), d - 1)
            ranges[i, 3 + k] = min(max(c1, 0), d - 1)
        span = (
            (ranges[i, 3] - ranges[i, 0] + 1)
            * (ranges[i, 4] - ranges[i, 1] + 1)
            * (ranges[i, 5] - ranges[i, 2] + 1)
        )
        if span > max_cells:
            is_global[i] = True
            n_global += 1
            continue
        for z in range(ranges[i, 2], ranges[i, 5] + 1):
            for y in range(ranges[i, 1], ranges[i, 4] + 1):
                for x in range(ranges[i, 0], ranges[i, 3] + 1):
                    counts[x + nx * (y + ny * z) + 1] += 1
    cell_start = np.cumsum(counts)
    cell_items = np.empty(cell_start[-1], dtype=np.int64)
    fill = cell_start[:-1].copy()
    global_items = np.empty(n_global, dtype=np.int64)
    g = 0
    for i in range(n):
        if is_global[i]:
            global_items[g] = i
            g += 1
            continue
        for z in range(ranges[i, 2], ranges[i, 5] + 1):
            for y in range(ranges[i, 1], ranges[i, 4] + 1):
                for x in range(ranges[i, 0], ranges[i, 3] + 1):
                    c = x + nx * (y + ny * z)
                    cell_items[fill[c]] = i
                    fill[c] += 1
    return cell_start, cell_items, global_items
