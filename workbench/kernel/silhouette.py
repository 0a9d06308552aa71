"""The detector's per-pixel passes over a fruit's blob (numba): its silhouette's edge points and
the pixels that have a depth.

The numpy references are `workbench.perception.detect._edges_reference` and
`np.nonzero(blob & (z > 0))`: the same points in the same (row-major) order, the same
floating-point operations, so the detections are the same to the last bit.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True)
def silhouette_edges(blob, z, margin):
    """Sub-pixel silhouette points (n, 2) (u, v) of `blob` (H, W) bool at the midpoints between
    inside and outside neighbours (horizontal pairs first, then vertical, each row-major), and
    a flag (n,) for those on an occlusion boundary: both depths known (`z` (H, W) float64, 0 =
    none) and the outside one nearer than the inside one by more than `margin`."""
    H, W = blob.shape
    n = 0
    for r in range(H):
        for c in range(W - 1):
            n += blob[r, c] != blob[r, c + 1]
    for r in range(H - 1):
        for c in range(W):
            n += blob[r, c] != blob[r + 1, c]
    pts = np.empty((n, 2))
    occ = np.empty(n, dtype=np.bool_)
    k = 0
    for r in range(H):
        for c in range(W - 1):
            if blob[r, c] != blob[r, c + 1]:
                z_in, z_out = (z[r, c], z[r, c + 1]) if blob[r, c] else (z[r, c + 1], z[r, c])
                occ[k] = (z_out > 0) & (z_in > 0) & (z_out < z_in - margin)
                pts[k, 0], pts[k, 1] = c + 0.5, float(r)
                k += 1
    for r in range(H - 1):
        for c in range(W):
            if blob[r, c] != blob[r + 1, c]:
                z_in, z_out = (z[r, c], z[r + 1, c]) if blob[r, c] else (z[r + 1, c], z[r, c])
                occ[k] = (z_out > 0) & (z_in > 0) & (z_out < z_in - margin)
                pts[k, 0], pts[k, 1] = float(c), r + 0.5
                k += 1
    return pts, occ


@numba.njit(cache=True)
def pixels_with_depth(blob, z):
    """(rows, cols) of the blob's pixels whose depth `z` is known (> 0), row-major, as
    `np.nonzero(blob & (z > 0))` gives them."""
    H, W = blob.shape
    n = 0
    for r in range(H):
        for c in range(W):
            n += blob[r, c] & (z[r, c] > 0)
    rows = np.empty(n, dtype=np.int64)
    cols = np.empty(n, dtype=np.int64)
    k = 0
    for r in range(H):
        for c in range(W):
            if blob[r, c] & (z[r, c] > 0):
                rows[k], cols[k] = r, c
                k += 1
    return rows, cols
