"""The renderer's per-frame packing of spheres, capsules and discs (numba): each primitive
moved into the camera frame, its scalar constants and its pixel crop, as raster rows; and the
image extent of a box (`hull_extent`).

The reference is `RGBDCamera._pack_reference` (numpy, per primitive): the rows are the same
bit for bit (the same IEEE operations in the same order: numpy's product of a 3x3 matrix and a
3-vector, and its dot of two 3-vectors, sum their terms in order from zero, and nothing here
is contracted into fused multiply-adds), the crops the same up to the last bit of the library
functions (tan, asin, atan2, hypot: raster's `_interval`, the camera's `_interval` compiled)
they are computed with, which can move a crop's edge by one pixel; a crop keeps a pixel of
margin, so the frames are the same (tests/test_raster.py).
"""

from __future__ import annotations

import math

import numba
import numpy as np

from workbench.kernel.raster import BGR, CAPSULE, DISC, KIND, LABEL, SPHERE, P, _interval

# what `sphere_extent` says besides an extent
_UNSEEN, _FULL, _EXTENT = 0, 1, 2


@numba.njit(cache=True, inline="always")
def _rotate(cRo, x, y, z):
    # cRo @ p, each row's terms summed in order from zero (numpy's 3x3 @ 3)
    out = np.empty(3)
    for r in range(3):
        s = 0.0
        s += cRo[r, 0] * x
        s += cRo[r, 1] * y
        s += cRo[r, 2] * z
        out[r] = s
    return out


@numba.njit(cache=True, inline="always")
def _to_camera(cRo, cto, x, y, z):
    # cRo @ p + cto, the sum added after the product as numpy does
    out = _rotate(cRo, x, y, z)
    for r in range(3):
        out[r] += cto[r]
    return out


@numba.njit(cache=True, inline="always")
def _dot(a, b):
    s = 0.0
    for k in range(3):
        s += a[k] * b[k]
    return s


@numba.njit(cache=True)
def _sphere_extent(C, r, intr):
    # RGBDCamera.sphere_extent: (what, u0, u1, v0, v1)
    x, y, z = C[0], C[1], C[2]
    if z + r <= 0.0:
        return _UNSEEN, 0.0, 0.0, 0.0, 0.0
    if z - r <= 1e-6:
        return _FULL, 0.0, 0.0, 0.0, 0.0
    u0, u1 = _interval(x, z, r, intr[0], intr[2])
    v0, v1 = _interval(y, z, r, intr[1], intr[3])
    return _EXTENT, u0, u1, v0, v1


@numba.njit(cache=True)
def _clip(what, u0, u1, v0, v1, width, height, crop):
    # RGBDCamera._clip into crop (4,) int64; False: not seen
    if what == _UNSEEN:
        return False
    if what == _FULL:
        crop[0], crop[1], crop[2], crop[3] = 0, height, 0, width
        return True
    c0 = 0 if u0 == -np.inf else max(0, math.floor(u0) - 1)
    c1 = width if u1 == np.inf else min(width, math.ceil(u1) + 2)
    r0 = 0 if v0 == -np.inf else max(0, math.floor(v0) - 1)
    r1 = height if v1 == np.inf else min(height, math.ceil(v1) + 2)
    if c1 <= c0 or r1 <= r0:
        return False
    crop[0], crop[1], crop[2], crop[3] = r0, r1, c0, c1
    return True


@numba.njit(cache=True)
def _in_roi(crop, roi):
    # the crop cut to the region of interest (roi[0] < 0: none); False if nothing is left
    if roi[0] < 0:
        return True
    crop[0], crop[1] = max(crop[0], roi[0]), min(crop[1], roi[1])
    crop[2], crop[3] = max(crop[2], roi[2]), min(crop[3], roi[3])
    return crop[1] > crop[0] and crop[3] > crop[2]


@numba.njit(cache=True)
def _kept(what, u0, u1, v0, v1, width, height, roi, crop):
    # the crop of an extent, cut to the region of interest; False if nothing is left
    return _clip(what, u0, u1, v0, v1, width, height, crop) and _in_roi(crop, roi)


@numba.njit(cache=True)
def _head(row, kind, label, bgr):
    row[:] = 0.0
    row[KIND], row[LABEL] = kind, label
    for ch in range(3):
        row[BGR + ch] = bgr[ch]


@numba.njit(cache=True, error_model="numpy")
def pack(cRo, cto, caps, spheres, discs, labels, colors, intr, size, planes, roi, rows, crops):
    """Raster rows and crops of the capsules `caps` (k, 7: p0, p1, r), the spheres (k, 4:
    centre, r) and the discs (k, 7: centre, normal, r) of a scene, in that order, each kept
    only when its crop meets the image and `roi` (4,) (row0, row1, col0, col1; -1: none).
    `labels` / `colors` (k,) / (k, 3): every primitive's, in the same order (colours as
    float32 values); `intr` (fx, fy, cx, cy), `size` (width, height); `planes` (5, 4): the view's
    inward plane normals and their lengths (RGBDCamera._view_planes). Writes rows (k, columns)
    and crops (k, 4) from the top; returns how many."""
    width, height = size[0], size[1]
    out = 0
    j = 0  # index into labels / colors
    crop = np.empty(4, dtype=np.int64)
    for i in range(caps.shape[0]):
        p0 = _to_camera(cRo, cto, caps[i, 0], caps[i, 1], caps[i, 2])
        p1 = _to_camera(cRo, cto, caps[i, 3], caps[i, 4], caps[i, 5])
        r = caps[i, 6]
        ba = p1 - p0
        oa = -p0
        baba, baoa, oaoa = _dot(ba, ba), _dot(ba, oa), _dot(oa, oa)
        c_body = baba * oaoa - baoa * baoa - r * r * baba
        # RGBDCamera.capsule_crop: the axis clipped to the view's five half-spaces
        lo, hi, seen = 0.0, 1.0, True
        for k in range(5):
            b = -r * planes[k, 3]
            n = planes[k, :3]
            f0, fd = _dot(n, p0) - b, _dot(n, ba)
            if abs(fd) < 1e-15:
                if f0 < 0.0:
                    seen = False
                    break
                continue
            s = -f0 / fd
            if fd > 0.0:
                lo = max(lo, s)
            else:
                hi = min(hi, s)
            if lo > hi:
                seen = False
                break
        label, color = labels[j], colors[j]
        j += 1
        if not seen:
            continue
        a = p0 + lo * ba
        e = p0 + hi * ba
        wa, ua0, ua1, va0, va1 = _sphere_extent(a, r, intr)
        wb, ub0, ub1, vb0, vb1 = _sphere_extent(e, r, intr)
        # RGBDCamera._union
        if wa == _UNSEEN or wb == _UNSEEN:
            what = _FULL if (wa != _UNSEEN or wb != _UNSEEN) else _UNSEEN
        elif wa == _FULL or wb == _FULL:
            what = _FULL
        else:
            what = _EXTENT
        u0, u1 = min(ua0, ub0), max(ua1, ub1)
        v0, v1 = min(va0, vb0), max(va1, vb1)
        if not _kept(what, u0, u1, v0, v1, width, height, roi, crop):
            continue
        in_front = what == _EXTENT
        row = rows[out]
        _head(row, CAPSULE, label, color)
        row[P : P + 3], row[P + 3 : P + 6], row[P + 6 : P + 9] = p0, p1, ba
        row[P + 9], row[P + 10], row[P + 11], row[P + 12], row[P + 13] = (
            baba, baoa, c_body, r, r * r
        )  # fmt: skip
        if in_front:
            row[P + 14 : P + 17], row[P + 17 : P + 20], row[P + 20] = a, e, 1.0
        crops[out, :] = crop
        out += 1
    for i in range(spheres.shape[0]):
        C = _to_camera(cRo, cto, spheres[i, 0], spheres[i, 1], spheres[i, 2])
        r = spheres[i, 3]
        label, color = labels[j], colors[j]
        j += 1
        what, u0, u1, v0, v1 = _sphere_extent(C, r, intr)
        if not _kept(what, u0, u1, v0, v1, width, height, roi, crop):
            continue
        row = rows[out]
        _head(row, SPHERE, label, color)
        row[P : P + 3] = C
        row[P + 3], row[P + 4] = r, _dot(C, C) - r * r
        crops[out, :] = crop
        out += 1
    for i in range(discs.shape[0]):
        c = _to_camera(cRo, cto, discs[i, 0], discs[i, 1], discs[i, 2])
        n = _rotate(cRo, discs[i, 3], discs[i, 4], discs[i, 5])
        norm = math.sqrt(_dot(n, n))  # np.linalg.norm of a vector: sqrt of its dot
        n = n / norm
        r = discs[i, 6]
        label, color = labels[j], colors[j]
        j += 1
        what, u0, u1, v0, v1 = _sphere_extent(c, r, intr)
        if not _kept(what, u0, u1, v0, v1, width, height, roi, crop):
            continue
        row = rows[out]
        _head(row, DISC, label, color)
        row[P : P + 3], row[P + 3 : P + 6] = c, n
        row[P + 6], row[P + 7] = _dot(n, c), r * r
        crops[out, :] = crop
        out += 1
    return out


@numba.njit(cache=True)
def hull_extent(pts, edges, z_near, fx, fy, cx, cy, out) -> bool:
    """The image extent (u0, u1, v0, v1) into `out` of the convex polytope with camera-frame
    vertices `pts` (n, 3) and `edges` (m, 2) clipped to the plane z = z_near: its vertices in
    front and its edges' crossings of the plane, projected (`RGBDCamera._hull_crop`, the same
    IEEE operations point by point). False if no vertex is in front."""
    u0, u1, v0, v1 = np.inf, -np.inf, np.inf, -np.inf
    seen = False
    for i in range(pts.shape[0]):
        x, y, z = pts[i, 0], pts[i, 1], pts[i, 2]
        if z >= z_near:
            u, v = fx * x / z + cx, fy * y / z + cy
            u0, u1, v0, v1 = min(u0, u), max(u1, u), min(v0, v), max(v1, v)
            seen = True
    if not seen:
        return False
    for e in range(edges.shape[0]):
        a, b = edges[e, 0], edges[e, 1]
        za, zb = pts[a, 2], pts[b, 2]
        if (za - z_near) * (zb - z_near) < 0.0:
            s = (z_near - za) / (zb - za)
            x = pts[a, 0] + s * (pts[b, 0] - pts[a, 0])
            y = pts[a, 1] + s * (pts[b, 1] - pts[a, 1])
            z = za + s * (zb - za)
            u, v = fx * x / z + cx, fy * y / z + cy
            u0, u1, v0, v1 = min(u0, u), max(u1, u), min(v0, v), max(v1, v)
    out[0], out[1], out[2], out[3] = u0, u1, v0, v1
    return True
