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
    a flag (n,) for those on an occlusion boundary: both depths known (`z` (H, W) float32 or
    float64, read as float64; 0 = none) and the outside one nearer than the inside one by
    more than `margin`."""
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
                z_in, z_out = np.float64(z_in), np.float64(z_out)
                occ[k] = (z_out > 0) & (z_in > 0) & (z_out < z_in - margin)
                pts[k, 0], pts[k, 1] = c + 0.5, float(r)
                k += 1
    for r in range(H - 1):
        for c in range(W):
            if blob[r, c] != blob[r + 1, c]:
                z_in, z_out = (z[r, c], z[r + 1, c]) if blob[r, c] else (z[r + 1, c], z[r, c])
                z_in, z_out = np.float64(z_in), np.float64(z_out)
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


@numba.njit(cache=True)
def red_in_hsv(hsv, hue_low_max, hue_high_min, s_min, v_min, out):
    """out (H, W) uint8: 255 where the HSV pixel of `hsv` (H, W, 3) uint8, C-contiguous
    (OpenCV's ranges) is target red, hue in [0, hue_low_max] or [hue_high_min, 180] with
    S >= s_min and V >= v_min, else 0: the two `cv2.inRange` bands OR-ed. One flat pass in
    uint8 arithmetic, which the compiler vectorises (15x two inRange calls and the OR)."""
    H, W = out.shape
    flat = hsv.reshape(H * W * 3)
    mask = out.reshape(H * W)
    low, high, top = np.uint8(hue_low_max), np.uint8(hue_high_min), np.uint8(180)
    s_least, v_least = np.uint8(s_min), np.uint8(v_min)
    for i in range(H * W):
        h, s, v = flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]
        red = ((h <= low) | ((h >= high) & (h <= top))) & (s >= s_least) & (v >= v_least)
        mask[i] = np.uint8(0) - np.uint8(red)  # 255 or 0
