"""The RGB-D renderer's inner loops: per-pixel ray casting of packed primitives (numba).

The numpy reference is `workbench.perception.camera.RGBDCamera.render_reference`: every
per-pixel hit formula here is that code's, written out as scalars in the same order of
operations (no fastmath, IEEE division by zero as numpy's), so depth and labels come out the
same to the last bit. The Lambert factor is the reference's formula rearranged to avoid
divisions and square roots (see `_lam_sphere`), so it and numpy's BLAS reductions may round
a shade differently: colour within the tolerance tests/test_raster.py states. Primitives are
cast in the order given, each only over its row spans inside its pixel crop (`_spans`: a
superset of the pixels its test can hit, so the same pixels as casting the whole crop), and
the nearest hit wins with a strict z-test (an earlier primitive keeps a tie), as in the
reference.

Every per-pixel loop runs over unsigned indices (`range(np.uint64(c0), np.uint64(c1))`):
with signed ones numba wraps negative indices round, a select per access that stops the
compiler from vectorising the loop (four times slower). Loops whose writes are conditional
keep a signed range, so stay scalar: vectorised, their writes become masked stores, slower
than the scalar loop with AVX2's. Two of them, the z-test of every span and the capsules'
end spheres, have both forms, chosen by the CPU numba compiles for: with AVX-512 (whose
masked stores cost as plain ones) the vectorised (`_ztest`, `_capsule_ends`).

Packed primitive rows (float64, `PRIM_COLUMNS` wide), by kind:
- SPHERE: C (3), r, c = C.C - r^2;
- CAPSULE: p0 (3), p1 (3), ba = p1 - p0 (3), ba.ba, ba.oa, c (the body's constant), r, r^2,
  then the visible part of its axis a (3), b (3) and 1 when it lies in front of the camera
  (0: cast over the crop);
- BOX: o (3, the camera centre in the box frame), R (9, row-major, float32 values), the slab
  bounds -half - o (3) and half - o (3) as float32 values;
- DISC: centre (3), unit normal n (3), n.centre, r^2.
Every row also carries its kind, label and shade colour (BGR, float32 values).
"""

from __future__ import annotations

import os
from typing import NamedTuple

import numba
import numpy as np

from workbench.kernel import normal
from workbench.kernel.pool import THREAD_POOL

SPHERE, CAPSULE, BOX, DISC = 0, 1, 2, 3
# columns 0-4: kind, label, b, g, r; parameters from column 5 on
KIND, LABEL, BGR = 0, 1, 2
P = 5
PRIM_COLUMNS = P + 21
_EPS = 1e-9
_THREAD_POOL = THREAD_POOL  # held while a frame is cast or its noise drawn by numba's threads
# The threads a frame is cast with when `cast` is not told: a process sets it for its own
# renders (the Dask workers get their share of the cores). Not NUMBA_NUM_THREADS: numba reads
# that again at every compilation and refuses a value other than the one it launched with.
RENDER_THREADS_ENV = "WORKBENCH_RENDER_THREADS"


def _masked_stores_are_cheap() -> bool:
    """Whether numba compiles for a CPU with AVX-512 (its masked stores cost as plain ones):
    the features numba's code generator targets ($NUMBA_CPU_FEATURES, else the host's)."""
    from numba.core import codegen, config

    features = config.CPU_FEATURES
    if features is None:
        features = codegen.get_host_cpu_features()  # as numba's code generator reads them
    return "+avx512f" in features.split(",")


# numba freezes a global when it compiles a caller, and keys its cache by the target CPU, so
# each machine casts with the loops its CPU runs fastest (the same values either way)
_MASKED = _masked_stores_are_cheap()


@numba.njit(cache=True, error_model="numpy")
def _nan_min(a: np.float32, b: np.float32) -> np.float32:
    # np.minimum: NaN if either is NaN
    if a != a or b != b:
        return np.float32(np.nan)
    return a if a <= b else b


@numba.njit(cache=True, error_model="numpy")
def _nan_max(a: np.float32, b: np.float32) -> np.float32:
    if a != a or b != b:
        return np.float32(np.nan)
    return a if a >= b else b


@numba.njit(cache=True, error_model="numpy")
def _box(prim, dx, dy):
    """(t, lam) of one ray against a box: the slab test in the box frame, in float32 as the
    reference does it, NaN propagating as numpy's minimum, maximum and argmax do (the row
    pass sends the rare rays that meet a NaN here)."""
    dx32, dy32 = np.float32(dx), np.float32(dy)
    t_near = np.float32(0.0)
    t_far = np.float32(0.0)
    d_ax = np.float32(0.0)
    for k in range(3):
        d = (
            np.float32(prim[P + 3 + k]) * dx32
            + np.float32(prim[P + 6 + k]) * dy32
            + np.float32(prim[P + 9 + k])
        )
        inv = np.float32(1.0) / d
        t1 = np.float32(prim[P + 12 + k]) * inv
        t2 = np.float32(prim[P + 15 + k]) * inv
        lo = _nan_min(t1, t2)
        hi = _nan_max(t1, t2)
        if k == 0:
            t_near, t_far, d_ax = lo, hi, d
        else:
            # argmax keeps the first maximum (and the first NaN)
            if t_near == t_near and (lo != lo or lo > t_near):
                d_ax = d
            t_near = _nan_max(t_near, lo)
            t_far = _nan_min(t_far, hi)
    if not (t_near <= t_far and t_near > np.float32(_EPS)):  # compared in float32, as numpy does
        return np.inf, 0.0
    return np.float64(t_near), abs(np.float64(d_ax)) / np.sqrt(dx * dx + dy * dy + 1.0)


@numba.njit(cache=True, error_model="numpy")
def _row_sphere(prim, xs, dy, inv_len, c0, c1, trow, lrow):
    C0, C1, C2, c = prim[P], prim[P + 1], prim[P + 2], prim[P + 4]
    inv_r = 1.0 / prim[P + 3]
    for col in range(np.uint64(c0), np.uint64(c1)):
        dx = xs[col]
        a = dx * dx + dy * dy + 1.0
        b = dx * C0 + dy * C1 + C2
        disc = b * b - a * c
        t = (b - np.sqrt(disc)) / a
        t = t if (disc >= 0.0) & (t > _EPS) else np.inf
        trow[col] = t
        lrow[col] = _lam_sphere(prim, inv_r, dx, dy, t, inv_len[col])


@numba.njit(cache=True, error_model="numpy")
def _row_capsule(prim, xs, dy, inv_len, c0, c1, trow, lrow, cap):
    # two passes: the cylinder body over the span (straight-line code the compiler
    # vectorises), then the end spheres only at the pixels whose ray meets the infinite
    # cylinder outside the body (near the ends: a few per row), with the same expressions
    p00, p01, p02 = prim[P], prim[P + 1], prim[P + 2]
    ba0, ba1, ba2 = prim[P + 6], prim[P + 7], prim[P + 8]
    baba, baoa, c = prim[P + 9], prim[P + 10], prim[P + 11]
    oa0, oa1, oa2 = -p00, -p01, -p02
    inv_r, inv_baba = 1.0 / prim[P + 12], 1.0 / baba
    for col in range(np.uint64(c0), np.uint64(c1)):
        dx = xs[col]
        bard = dx * ba0 + dy * ba1 + ba2
        rdoa = dx * oa0 + dy * oa1 + oa2
        rdrd = dx * dx + dy * dy + 1.0
        a = baba * rdrd - bard * bard
        b = baba * rdoa - baoa * bard
        h = b * b - a * c
        t_body = (-b - np.sqrt(h)) / a
        y = baoa + t_body * bard
        body = (h >= 0.0) & (y > 0.0) & (y < baba) & (t_body > _EPS)
        cap[col] = (h >= 0.0) & ~body
        first = y <= 0.0
        trow[col] = t_body if body else np.inf
        lrow[col] = first  # which end sphere, read by the second pass
    _capsule_ends(prim, xs, dy, c0, c1, trow, lrow, cap)
    for col in range(np.uint64(c0), np.uint64(c1)):
        lrow[col] = _lam_capsule(prim, inv_r, inv_baba, xs[col], dy, trow[col], inv_len[col])


@numba.njit(cache=True, error_model="numpy", inline="always")
def _capsule_end(dx, dy, first, p0, p1, rr):
    # t of the ray (dx, dy, 1) on a capsule's end sphere (radius^2 rr) round p0 if `first`,
    # else p1 (inf: a miss)
    pcx = p0[0] if first else p1[0]
    pcy = p0[1] if first else p1[1]
    pcz = p0[2] if first else p1[2]
    rdrd = dx * dx + dy * dy + 1.0
    bb = -(dx * pcx + dy * pcy + pcz)
    cc = pcx * pcx + pcy * pcy + pcz * pcz - rr
    hh = bb * bb - rdrd * cc
    t_cap = (-bb - np.sqrt(hh)) / rdrd
    return t_cap if (hh >= 0.0) & (t_cap > _EPS) else np.inf


@numba.njit(cache=True, inline="always")
def _ends(prim):
    # a packed capsule's end-sphere centres p0, p1 (camera frame) and radius^2
    return (
        (prim[P], prim[P + 1], prim[P + 2]),
        (prim[P + 3], prim[P + 4], prim[P + 5]),
        prim[P + 13],
    )


@numba.njit(cache=True, error_model="numpy")
def _capsule_ends_scalar(prim, xs, dy, c0, c1, trow, lrow, cap):
    # the end spheres at the span's pixels flagged in `cap` (a few per row): a signed range,
    # so scalar (see the module docstring)
    p0, p1, rr = _ends(prim)
    for col in range(c0, c1):
        if cap[col]:
            trow[col] = _capsule_end(xs[col], dy, lrow[col] != 0.0, p0, p1, rr)


@numba.njit(cache=True, error_model="numpy")
def _capsule_ends_masked(prim, xs, dy, c0, c1, trow, lrow, cap):
    # `_capsule_ends_scalar` vectorised with masked stores (AVX-512): with the masked z-test
    # a frame 0.875x the scalar pair (scripts/render_ab.py, Zen 5)
    p0, p1, rr = _ends(prim)
    for col in range(np.uint64(c0), np.uint64(c1)):
        if cap[col]:
            trow[col] = _capsule_end(xs[col], dy, lrow[col] != 0.0, p0, p1, rr)


_capsule_ends = _capsule_ends_masked if _MASKED else _capsule_ends_scalar


@numba.njit(cache=True, error_model="numpy")
def _row_box(prim, xs32, dy, inv_len, c0, c1, trow, lrow, odd):
    R00, R01, R02 = np.float32(prim[P + 3]), np.float32(prim[P + 4]), np.float32(prim[P + 5])
    R10, R11, R12 = np.float32(prim[P + 6]), np.float32(prim[P + 7]), np.float32(prim[P + 8])
    R20, R21, R22 = np.float32(prim[P + 9]), np.float32(prim[P + 10]), np.float32(prim[P + 11])
    L0, L1, L2 = np.float32(prim[P + 12]), np.float32(prim[P + 13]), np.float32(prim[P + 14])
    U0, U1, U2 = np.float32(prim[P + 15]), np.float32(prim[P + 16]), np.float32(prim[P + 17])
    one = np.float32(1.0)
    eps = np.float32(_EPS)
    dy32 = np.float32(dy)
    for col in range(np.uint64(c0), np.uint64(c1)):
        dx = xs32[col]
        d0 = R00 * dx + R10 * dy32 + R20
        d1 = R01 * dx + R11 * dy32 + R21
        d2 = R02 * dx + R12 * dy32 + R22
        i0, i1, i2 = one / d0, one / d1, one / d2
        a0, b0 = L0 * i0, U0 * i0
        a1, b1 = L1 * i1, U1 * i1
        a2, b2 = L2 * i2, U2 * i2
        # NaN (a ray in a face's plane through the camera) takes the exact scalar path
        odd[col] = (a0 != a0) | (b0 != b0) | (a1 != a1) | (b1 != b1) | (a2 != a2) | (b2 != b2)
        lo0, hi0 = (a0, b0) if a0 <= b0 else (b0, a0)
        lo1, hi1 = (a1, b1) if a1 <= b1 else (b1, a1)
        lo2, hi2 = (a2, b2) if a2 <= b2 else (b2, a2)
        tn, dax = (lo1, d1) if lo1 > lo0 else (lo0, d0)  # argmax: the first maximum
        tn, dax = (lo2, d2) if lo2 > tn else (tn, dax)
        tf = min(hi0, min(hi1, hi2))
        trow[col] = np.float64(tn) if (tn <= tf) & (tn > eps) else np.inf
        # the face hit is the slab entered last; its normal is a box axis, so |n . d| / |d|
        # is that axis' direction component over the ray's length
        lrow[col] = abs(np.float64(dax)) * inv_len[col]


@numba.njit(cache=True, error_model="numpy")
def _row_disc(prim, xs, dy, inv_len, c0, c1, trow, lrow):
    c0_, c1_, c2_ = prim[P], prim[P + 1], prim[P + 2]
    n0, n1, n2 = prim[P + 3], prim[P + 4], prim[P + 5]
    nc, rr = prim[P + 6], prim[P + 7]
    for col in range(np.uint64(c0), np.uint64(c1)):
        dx = xs[col]
        nd = dx * n0 + dy * n1 + n2
        t = nc / nd
        px = dx * t - c0_
        py = dy * t - c1_
        pz = t - c2_
        inside = px * px + py * py + pz * pz <= rr
        trow[col] = t if inside & (t > _EPS) & np.isfinite(t) else np.inf
        lrow[col] = abs(dx * n0 + dy * n1 + n2) * inv_len[col]


# The head light's Lambert factor |cos| = |n . p| / |p| at the hit p = t d on the ray
# d = (dx, dy, 1), computed as |n . d| / |d| (t cancels), with 1/|d| read from a per-camera
# table and divisions by r or |ba|^2 as products with their reciprocals: the square roots and
# divisions were most of a pixel's cost. Mathematically the reference's formula; its last bit
# may differ, which can move a colour by one level at a rare pixel (never depth or labels).


@numba.njit(cache=True, error_model="numpy")
def _lam_sphere(prim, inv_r, dx, dy, t, inv_len):
    C0, C1, C2 = prim[P], prim[P + 1], prim[P + 2]
    nd = (dx * t - C0) * dx + (dy * t - C1) * dy + (t - C2)
    return abs(nd) * inv_r * inv_len


@numba.njit(cache=True, error_model="numpy")
def _lam_capsule(prim, inv_r, inv_baba, dx, dy, t, inv_len):
    p00, p01, p02 = prim[P], prim[P + 1], prim[P + 2]
    ba0, ba1, ba2 = prim[P + 6], prim[P + 7], prim[P + 8]
    px, py, pz = dx * t, dy * t, t
    s = ((px - p00) * ba0 + (py - p01) * ba1 + (pz - p02) * ba2) * inv_baba
    s = min(max(s, 0.0), 1.0)  # the nearest axis point: the hit's normal points away from it
    qx, qy, qz = p00 + s * ba0, p01 + s * ba1, p02 + s * ba2
    nd = (px - qx) * dx + (py - qy) * dy + (pz - qz)
    return abs(nd) * inv_r * inv_len


@numba.njit(cache=True, error_model="numpy")
def _cast_rows(prims, spans, xs, ys, xs32, inv_len, ambient, diffuse, bgr, zbuf, color, labels,
               dz, shades, names, first, stride, row_valid):  # fmt: skip
    # Rows first, first + stride, ... : each kind's row pass computes the hit and its
    # Lambert factor over the span in straight-line code that the compiler vectorises (the
    # divisions and square roots are most of a pixel's cost), then the z-test keeps the
    # nearest t, its Lambert factor and its primitive (a strict test: per pixel the order,
    # hence the winner of a tie, is the reference's). Colour and label are written once per
    # pixel at the end of the row, from the winner. Returns the number of these rows' pixels
    # whose z lies in `dz` = (d_min, d_max) (the depth noise draws one normal per such pixel),
    # and writes each row's count in row_valid.
    # [decision] no occlusion culling: casting the nearest primitives first and skipping
    # the runs they hide cost more in the scans than it saved (measured on servo frames).
    H, W = zbuf.shape
    trow = np.empty(W)
    lrow = np.empty(W)
    lam = np.empty(W)
    win = np.empty(W, dtype=np.int32)
    odd = np.zeros(W, dtype=np.bool_)
    n = prims.shape[0]
    d_min, d_max = dz
    valid = 0
    for row in range(first, H, stride):
        before = valid
        zrow, crow, labrow = zbuf[row], color[row], labels[row]
        zrow[:] = np.inf
        win[:] = 0
        dy = ys[row]
        row_len = inv_len[row]
        fresh = True  # nothing drawn in this row yet: the z-buffer row is all inf
        for i in range(n):
            c0, c1 = spans[i, row, 0], spans[i, row, 1]
            if c1 <= c0:
                continue
            prim = prims[i]
            kind = int(prim[KIND])
            if kind == SPHERE:
                _row_sphere(prim, xs, dy, row_len, c0, c1, trow, lrow)
            elif kind == CAPSULE:
                _row_capsule(prim, xs, dy, row_len, c0, c1, trow, lrow, odd)
            elif kind == BOX:
                _row_box(prim, xs32, dy, row_len, c0, c1, trow, lrow, odd)
                for col in range(c0, c1):
                    if odd[col]:  # a NaN in the slab test: the exact scalar path
                        trow[col], lrow[col] = _box(prim, xs[col], dy)
            else:
                _row_disc(prim, xs, dy, row_len, c0, c1, trow, lrow)
            if fresh:
                _zfirst(i + 1, c0, c1, trow, lrow, zrow, lam, win)
                fresh = False
            else:
                _ztest(i + 1, c0, c1, trow, lrow, zrow, lam, win)
        for col in range(W):
            k = win[col]
            labrow[col] = names[k]
            if k == 0:
                crow[col, 0], crow[col, 1], crow[col, 2] = bgr[0], bgr[1], bgr[2]
                continue
            z = zrow[col]
            if z >= d_min and z <= d_max:  # finite: a hit
                valid += 1
            shade = np.float32(ambient + diffuse * lam[col])
            crow[col, 0] = np.uint8(shade * shades[k, 0] + np.float32(0.5))
            crow[col, 1] = np.uint8(shade * shades[k, 1] + np.float32(0.5))
            crow[col, 2] = np.uint8(shade * shades[k, 2] + np.float32(0.5))
        row_valid[row] = valid - before
    return valid


@numba.njit(cache=True, error_model="numpy")
def _shades(prims):
    # the shade colour and label of each primitive, index 0 the background
    n = prims.shape[0]
    shades = np.empty((n + 1, 3), dtype=np.float32)
    names = np.zeros(n + 1, dtype=np.int32)
    for i in range(n):
        for ch in range(3):
            shades[i + 1, ch] = np.float32(prims[i, BGR + ch])
        names[i + 1] = np.int32(prims[i, LABEL])
    return shades, names


@numba.njit(cache=True, error_model="numpy")
def _cast(prims, crops, intr, xs, ys, xs32, inv_len, ambient, diffuse, bgr, zbuf, color, labels,
          dz, row_valid):  # fmt: skip
    # every row in one thread: the two trials a benchmark runs at once on two cores would
    # only wait for each other's threads
    shades, names = _shades(prims)
    fx, fy, cx, cy = intr
    spans = _spans(prims, crops, fx, fy, cx, cy, zbuf.shape[0])
    return _cast_rows(
        prims, spans, xs, ys, xs32, inv_len, ambient, diffuse, bgr, zbuf, color, labels, dz,
        shades, names, 0, 1, row_valid,
    )  # fmt: skip


@numba.njit(cache=True, error_model="numpy", parallel=True)
def _cast_threads(prims, crops, intr, xs, ys, xs32, inv_len, ambient, diffuse, bgr, zbuf, color,
                  labels, dz, row_valid, threads):  # fmt: skip
    # the rows dealt out in turn to `threads` threads (interleaved, so that a fruit filling
    # half the image is shared too), each computing its rows' spans in an array of its own;
    # each pixel is computed by the same code as in `_cast`
    shades, names = _shades(prims)
    fx, fy, cx, cy = intr
    valid = 0
    for t in numba.prange(threads):
        spans = _spans(prims, crops, fx, fy, cx, cy, zbuf.shape[0], t, threads)
        valid += _cast_rows(
            prims, spans, xs, ys, xs32, inv_len, ambient, diffuse, bgr, zbuf, color, labels,
            dz, shades, names, t, threads, row_valid,
        )  # fmt: skip
    return valid


@numba.njit(cache=True, error_model="numpy")
def _ztest_scalar(k, c0, c1, trow, lrow, zrow, lam, win):
    # the nearest hit so far over a span (strict: a tie stays with the earlier primitive).
    # Scalar on purpose (a signed range): vectorised, the three conditional writes become
    # masked stores, which AVX2 (vmaskmov) makes slower than this loop.
    for col in range(c0, c1):
        t = trow[col]
        if t < zrow[col]:
            zrow[col] = t
            lam[col] = lrow[col]
            win[col] = k


@numba.njit(cache=True, error_model="numpy")
def _ztest_masked(k, c0, c1, trow, lrow, zrow, lam, win):
    # `_ztest_scalar` over unsigned indices, which the compiler vectorises with masked
    # stores: with AVX-512's (a mask register per store) a frame took 0.92x the scalar
    # loop's time (scripts/render_ab.py, Zen 5)
    for col in range(np.uint64(c0), np.uint64(c1)):
        t = trow[col]
        if t < zrow[col]:
            zrow[col] = t
            lam[col] = lrow[col]
            win[col] = k


_ztest = _ztest_masked if _MASKED else _ztest_scalar


@numba.njit(cache=True, error_model="numpy")
def _zfirst(k, c0, c1, trow, lrow, zrow, lam, win):
    # `_ztest` for the first span of a row, where every z so far is inf: t < inf decides
    # alone, so the writes become selects over the whole span (vectorised; the same values:
    # a pixel that misses keeps inf and win 0, and lam is read only where win is set)
    for col in range(np.uint64(c0), np.uint64(c1)):
        t = trow[col]
        hit = t < np.inf
        zrow[col] = t if hit else np.inf
        lam[col] = lrow[col]
        win[col] = k if hit else 0


@numba.njit(cache=True, error_model="numpy")
def _depth(zbuf, d_min, d_max, noise, k, depth):
    # depth[valid] = z + noise * (k z^2) in float64, stored as float32 (the reference's
    # order); the noise is drawn in the valid pixels' row-major order. By runs of valid
    # pixels (`_depth_row`): a branch per run, not per pixel, so a rendered image's long runs
    # cost little; a scattered pattern (a run every pixel or two) would mispredict often.
    n = noise.shape[0]
    if n == 0:
        for row in range(zbuf.shape[0]):
            for col in range(zbuf.shape[1]):
                z = zbuf[row, col]
                valid = np.isfinite(z) and z >= d_min and z <= d_max
                depth[row, col] = np.float32(z) if valid else np.float32(0.0)
        return
    j = 0
    flags = np.empty(zbuf.shape[1] + 1, dtype=np.bool_)
    for row in range(zbuf.shape[0]):
        j = _depth_row(zbuf, row, d_min, d_max, noise, k, depth, j, flags)


@numba.njit(cache=True, error_model="numpy", inline="always")
def _depth_row(zbuf, row, d_min, d_max, noise, k, depth, j, flags):
    # one row of the noisy pass, its first valid pixel taking noise[j]; returns the j after it.
    # By runs: a run of valid pixels takes consecutive normals, so its loop carries no index
    # and vectorises; the runs are found on flags computed first (vectorised; `flags`: room
    # for W + 1, the last a sentinel). Per pixel with a carried index the pass took twice as
    # long (alone 0.27 -> 0.12 ms on two threads; a frame 0.92x, scripts/render_ab.py).
    zrow, drow = zbuf[row], depth[row]
    W = zrow.shape[0]
    for col in range(np.uint64(W)):
        z = zrow[col]
        flags[col] = (z >= d_min) & (z <= d_max) & np.isfinite(z)
    flags[W] = False
    col = 0
    while col < W:
        c0 = col
        while not flags[col] and col < W:
            col += 1
        for c in range(np.uint64(c0), np.uint64(col)):
            drow[c] = np.float32(0.0)
        c0 = col
        while flags[col]:
            col += 1
        base = np.uint64(j) - np.uint64(c0)
        for c in range(np.uint64(c0), np.uint64(col)):
            z = zrow[c]
            drow[c] = np.float32(z + np.float64(noise[base + c]) * (k * z * z))
        j += col - c0
    return j


@numba.njit(cache=True, error_model="numpy")
def _depth_rows(zbuf, d_min, d_max, noise, k, depth, starts, first, stride):
    # `_depth` over rows first, first + stride, ...: row r's first valid pixel takes
    # noise[starts[r]] (the valid pixels before it, row-major), the same normal as in `_depth`
    flags = np.empty(zbuf.shape[1] + 1, dtype=np.bool_)
    for row in range(first, zbuf.shape[0], stride):
        _depth_row(zbuf, row, d_min, d_max, noise, k, depth, starts[row], flags)


@numba.njit(cache=True, error_model="numpy", parallel=True)
def _depth_threads(zbuf, d_min, d_max, noise, k, depth, starts, threads):
    for t in numba.prange(threads):
        _depth_rows(zbuf, d_min, d_max, noise, k, depth, starts, t, threads)


@numba.njit(cache=True, error_model="numpy")
def _depth_drawn(zbuf, d_min, d_max, k, words, depth):
    # `_depth` with the noise drawn here, pixel by pixel in the same row-major order, by
    # numpy's own float32 normal (workbench.kernel.normal) from the PCG64 state `words`
    st = (words[0], words[1], words[2], words[3], words[4], words[5])
    for row in range(zbuf.shape[0]):
        for col in range(zbuf.shape[1]):
            z = zbuf[row, col]
            if np.isfinite(z) and z >= d_min and z <= d_max:
                x, st = normal.standard_normal_f(st)
                depth[row, col] = np.float32(z + np.float64(x) * (k * z * z))
            else:
                depth[row, col] = np.float32(0.0)
    for i in range(6):
        words[i] = st[i]


@numba.njit(cache=True, error_model="numpy")
def _interval(a, z, r, f, c):
    # the image range of a sphere along one axis (camera.RGBDCamera._interval)
    rho = np.hypot(a, z)
    phi = np.arctan2(a, z)
    half = np.arcsin(min(1.0, r / rho))
    lo, hi = phi - half, phi + half
    p_lo = -np.inf if lo <= -np.pi / 2 else c + f * np.tan(lo)
    p_hi = np.inf if hi >= np.pi / 2 else c + f * np.tan(hi)
    return p_lo, p_hi


@numba.njit(cache=True, error_model="numpy")
def _sphere_row(C0, C1, C2, R, dy, fx, cx, q0, q1):
    """Columns [c0, c1) of the image row at dy that can see the sphere (C, R) (wholly in front
    of the camera), within [q0, q1): the row's rays (dx, dy, 1) meet it where the quadratic
    (C0^2 - c) dx^2 + 2 C0 e dx + e^2 - c (dy^2 + 1) >= 0, e = C1 dy + C2, c = |C|^2 - R^2.
    R is inflated by a part in 10^6 and a pixel of margin kept, so rounding never drops a
    pixel the per-pixel test would hit."""
    R = R * (1.0 + 1e-6) + 1e-9
    c = C0 * C0 + C1 * C1 + C2 * C2 - R * R
    e = C1 * dy + C2
    A = C0 * C0 - c
    if not (c > 0.0 and A < 0.0):
        return q0, q1
    B = 2.0 * C0 * e
    Cq = e * e - c * (dy * dy + 1.0)
    D = B * B - 4.0 * A * Cq
    if D < 0.0:
        return q0, q0
    sq = np.sqrt(D)
    lo = (-B + sq) / (2.0 * A)  # A < 0: this is the smaller root
    hi = (-B - sq) / (2.0 * A)
    return _columns(lo, hi, fx, cx, q0, q1)


@numba.njit(cache=True, inline="always")
def _columns(lo, hi, fx, cx, q0, q1):
    # the columns [c0, c1) within [q0, q1) whose rays' dx lie in [lo, hi], with a pixel of
    # margin each side (clamped before the conversion to integers: lo and hi may be huge)
    c0 = min(max(np.floor(cx + fx * lo) - 1.0, float(q0)), float(q1))
    c1 = min(max(np.ceil(cx + fx * hi) + 2.0, float(q0)), float(q1))
    return int(c0), int(c1)


@numba.njit(cache=True, error_model="numpy")
def _spans(prims, crops, fx, fy, cx, cy, height, first=0, stride=1):
    """(n, H, 2) column spans [c0, c1) of each primitive per image row, inside its crop. A
    sphere (a leaf: its bounding sphere) wholly in front of the camera: the exact columns of
    its image on each row (`_sphere_row`). A capsule whose visible axis a-b (columns
    P+14..P+19, flag P+20) lies in front: the per-row union of the spans of spheres of radius
    r + L/2 round pieces of the axis no longer than L = r, which cover it (a thin oblique
    branch fills a small share of its bounding rectangle). A box: on each row, the columns of
    its section by that row's plane of rays (`_box_row`). Anything else: its crop. Every
    capsule's spans are then cut to the rays that meet the infinite cylinder round its axis
    (`_cylinder_row`): the pieces' spheres are up to half as wide again as the capsule.
    Only rows first, first + stride, ... are computed (a thread's rows of `_cast_threads`),
    the others left empty."""
    n = prims.shape[0]
    spans = np.zeros((n, height, 2), dtype=np.int64)
    for i in range(n):
        r0, r1, c0, c1 = crops[i, 0], crops[i, 1], crops[i, 2], crops[i, 3]
        prim = prims[i]
        kind = int(prim[KIND])
        done = False
        if kind == SPHERE or kind == DISC:
            C0, C1, C2 = prim[P], prim[P + 1], prim[P + 2]
            R = prim[P + 3] if kind == SPHERE else np.sqrt(prim[P + 7])
            if C2 - R > 1e-6:
                for row in range(_first_row(r0, first, stride), r1, stride):
                    w0, w1 = _sphere_row(C0, C1, C2, R, (row - cy) / fy, fx, cx, c0, c1)
                    spans[i, row, 0], spans[i, row, 1] = w0, w1
                done = True
        elif kind == BOX:
            corners = _box_corners(prim)
            scratch = np.empty((3, 20))  # _box_row's working rows, made once per box
            for row in range(_first_row(r0, first, stride), r1, stride):
                w0, w1 = _box_row(corners, (row - cy) / fy, fx, cx, c0, c1, scratch)
                spans[i, row, 0], spans[i, row, 1] = w0, w1
            done = True
        elif kind == CAPSULE and prim[P + 20] > 0.0:
            r = prim[P + 12]
            a0, a1, a2 = prim[P + 14], prim[P + 15], prim[P + 16]
            d0, d1, d2 = prim[P + 17] - a0, prim[P + 18] - a1, prim[P + 19] - a2
            length = np.sqrt(d0 * d0 + d1 * d1 + d2 * d2)
            k = max(1, int(np.ceil(length / r)))
            big = r + 0.5 * length / k
            done = True
            for j in range(k):
                if a2 + (j + 0.5) / k * d2 - big <= 1e-6:
                    done = False
            if done:
                for row in range(_first_row(r0, first, stride), r1, stride):
                    spans[i, row, 0] = c1
                    spans[i, row, 1] = c0
                for j in range(k):
                    s = (j + 0.5) / k
                    mx, my, mz = a0 + s * d0, a1 + s * d1, a2 + s * d2
                    v0, v1 = _interval(my, mz, big, fy, cy)
                    w0 = r0 if v0 == -np.inf else max(r0, int(np.floor(v0)) - 1)
                    w1 = r1 if v1 == np.inf else min(r1, int(np.ceil(v1)) + 2)
                    for row in range(_first_row(w0, first, stride), w1, stride):
                        q0, q1 = _sphere_row(mx, my, mz, big, (row - cy) / fy, fx, cx, c0, c1)
                        if q1 > q0:
                            spans[i, row, 0] = min(spans[i, row, 0], q0)
                            spans[i, row, 1] = max(spans[i, row, 1], q1)
        if not done:
            for row in range(_first_row(r0, first, stride), r1, stride):
                spans[i, row, 0] = c0
                spans[i, row, 1] = c1
        if kind == CAPSULE:
            for row in range(_first_row(r0, first, stride), r1, stride):
                w0, w1 = _cylinder_row(prim, (row - cy) / fy, fx, cx)
                spans[i, row, 0] = max(spans[i, row, 0], w0)
                spans[i, row, 1] = min(spans[i, row, 1], w1)
    return spans


@numba.njit(cache=True, inline="always")
def _first_row(r0, first, stride):
    # the first row >= r0 of the rows first, first + stride, ...
    return r0 + (first - r0) % stride


@numba.njit(cache=True, error_model="numpy")
def _cylinder_row(prim, dy, fx, cx):
    """Columns [c0, c1) of the image row at dy whose ray lines meet the infinite cylinder
    round a packed capsule's axis (radius r a part in 10^4 and 0.1 um larger, and a pixel of
    margin each side), which holds the whole capsule, end spheres too: on a row the body's
    discriminant h = b^2 - a c (`_row_capsule`) is a quadratic in dx, H2 dx^2 + H1 dx + H0,
    and when H2 < 0 it is >= 0 only between its roots. Otherwise (a row plane along the
    axis, or the camera inside the cylinder) no bound: (-2^62, 2^62)."""
    p00, p01, p02 = prim[P], prim[P + 1], prim[P + 2]
    ba0, ba1, ba2 = prim[P + 6], prim[P + 7], prim[P + 8]
    baba, baoa = prim[P + 9], prim[P + 10]
    r = prim[P + 12] * (1.0 + 1e-4) + 1e-7
    c = baba * (p00 * p00 + p01 * p01 + p02 * p02) - baoa * baoa - r * r * baba
    wide = (-(1 << 62), 1 << 62)  # no bound
    if not c > 0.0:
        return wide
    g = ba1 * dy + ba2  # ba . d = ba0 dx + g on this row; oa . d = -(p00 dx + q)
    q = p01 * dy + p02
    a2, a1, a0 = baba - ba0 * ba0, -2.0 * ba0 * g, baba * (dy * dy + 1.0) - g * g
    b1, b0 = -baba * p00 - baoa * ba0, -baba * q - baoa * g
    h2, h1, h0 = b1 * b1 - c * a2, 2.0 * b1 * b0 - c * a1, b0 * b0 - c * a0
    if not h2 < 0.0:
        return wide
    disc = h1 * h1 - 4.0 * h2 * h0
    if disc < 0.0:
        return 0, 0
    root = np.sqrt(disc)
    lo, hi = (-h1 + root) / (2.0 * h2), (-h1 - root) / (2.0 * h2)  # h2 < 0: lo <= hi
    return _columns(lo, hi, fx, cx, wide[0], wide[1])


@numba.njit(cache=True, error_model="numpy")
def _box_corners(prim):
    """(8, 3) camera-frame corners of a packed box, a little larger than the box the slab test
    sees: in the box frame a corner less the camera centre is (L or U) per axis, the slab
    bounds, moved out by 1e-5 of their size and a micrometre, far more than the float32
    test's rounding, so no ray the test accepts misses the spans' box."""
    corners = np.empty((8, 3))
    for m in range(8):
        v0 = v1 = v2 = 0.0
        for k in range(3):
            lo, hi = prim[P + 12 + k], prim[P + 15 + k]
            grow = 1e-5 * (abs(lo) + abs(hi)) + 1e-6
            v = hi + grow if (m >> k) & 1 else lo - grow
            if k == 0:
                v0 = v
            elif k == 1:
                v1 = v
            else:
                v2 = v
        for j in range(3):  # the box-to-camera rotation's row j (P+3.., row-major)
            corners[m, j] = (
                prim[P + 3 + 3 * j] * v0 + prim[P + 4 + 3 * j] * v1 + prim[P + 5 + 3 * j] * v2
            )
    return corners


@numba.njit(cache=True, error_model="numpy")
def _box_row(corners, dy, fx, cx, q0, q1, scratch):
    """Columns [c0, c1) of the image row at dy that can see the box of `corners` (8, 3; corner
    m has bit k set at the upper bound of axis k), within [q0, q1), a pixel of margin each side.

    The row's rays (dx, dy, 1) span the plane y = dy z, and a ray hits at z = t > _EPS. The box
    meets the plane in a convex polygon whose corners are where the box's 12 edges cross it;
    the hits' dx = x / z run between the extremes of x / z over that polygon cut to z >= _EPS,
    whose corners are the polygon's own in front and the two ends of its chord at z = _EPS. The
    chord's ends lie on the polygon's sides, and every segment joining two of its corners lies
    inside it, so they are the extreme crossings of z = _EPS by those segments. `scratch`
    (3, >= 20): room for the corners' plane values and the polygon's corners (x, z)."""
    f, xs, zs = scratch[0], scratch[1], scratch[2]
    for m in range(8):
        f[m] = corners[m, 1] - dy * corners[m, 2]
    n = 0
    for a in range(8):
        for k in range(4):  # k < 3: the edge to the corner with bit k also set; 3: a itself
            if k == 3:
                if f[a] != 0.0:
                    continue
                b, s = a, 0.0
            else:
                b = a | (1 << k)
                if b == a or (f[a] < 0.0) == (f[b] < 0.0) or f[a] == 0.0 or f[b] == 0.0:
                    continue  # no edge, or no strict crossing (a corner on the plane: k == 3)
                s = f[a] / (f[a] - f[b])
            xs[n] = corners[a, 0] + s * (corners[b, 0] - corners[a, 0])
            zs[n] = corners[a, 2] + s * (corners[b, 2] - corners[a, 2])
            n += 1
    lo, hi = np.inf, -np.inf
    for i in range(n):
        if zs[i] >= _EPS:
            u = xs[i] / zs[i]
            lo, hi = min(lo, u), max(hi, u)
            continue
        for j in range(n):  # the chord at z = _EPS, from the corners behind it to those before
            if zs[j] > _EPS:
                x = xs[i] + (_EPS - zs[i]) / (zs[j] - zs[i]) * (xs[j] - xs[i])
                lo, hi = min(lo, x / _EPS), max(hi, x / _EPS)
    if not lo <= hi:
        return q0, q0
    return _columns(lo, hi, fx, cx, q0, q1)


def inverse_ray_lengths(xs: np.ndarray, ys: np.ndarray) -> np.ndarray:
    """(H, W) 1 / |(x, y, 1)| of every pixel's ray, for `xs` (W,) and `ys` (H,): fixed by the
    intrinsics, so a camera computes it once and hands it to every `cast`."""
    x2 = (xs * xs)[None, :]
    y2 = (ys * ys)[:, None]
    return 1.0 / np.sqrt(x2 + y2 + 1.0)


class Cast(NamedTuple):
    """What `cast` returns: `zbuf` (H, W) float64 (inf = nothing hit), `color` (H, W, 3)
    uint8 BGR, `labels` (H, W) int32, and `n_valid` the number of pixels whose z lies in the
    depth range (those `depth_image` gives a depth and a noise draw)."""

    zbuf: np.ndarray
    color: np.ndarray
    labels: np.ndarray
    n_valid: int
    row_valid: np.ndarray | None = None  # (H,) each row's share of n_valid


def cast(
    prims: np.ndarray,
    crops: np.ndarray,
    xs: np.ndarray,
    ys: np.ndarray,
    intrinsics: tuple[float, float, float, float],
    ambient: float,
    background_bgr: tuple[int, int, int],
    inv_len: np.ndarray | None = None,
    *,
    depth_range: tuple[float, float] = (0.0, np.inf),
    threads: int | None = None,
) -> Cast:
    """Cast packed primitives `prims` (n, PRIM_COLUMNS) over their pixel `crops` (n, 4)
    (row0, row1, col0, col1). `xs` (W,), `ys` (H,): the normalised ray coordinates of the
    pixel columns and rows; `intrinsics` (fx, fy, cx, cy); `ambient`: the unlit share of a
    colour; `inv_len` (H, W): `inverse_ray_lengths(xs, ys)`, computed here when not given;
    `depth_range` (d_min, d_max) m: the z range `Cast.n_valid` counts. `threads`: the rows are
    dealt out to that many of numba's threads (None: `render_threads()`; 1: this thread
    alone); the pixels are the same either way."""
    if inv_len is None:
        inv_len = inverse_ray_lengths(xs, ys)
    prims = np.ascontiguousarray(prims, dtype=np.float64).reshape(-1, PRIM_COLUMNS)
    crops = np.ascontiguousarray(crops, dtype=np.int64).reshape(-1, 4)
    fx, fy, cx, cy = (float(v) for v in intrinsics)
    H, W = len(ys), len(xs)
    zbuf = np.empty((H, W))
    color = np.empty((H, W, 3), dtype=np.uint8)
    labels = np.empty((H, W), dtype=np.int32)
    bgr = np.array(background_bgr, dtype=np.uint8)
    xs32 = xs.astype(np.float32)
    inv_len = np.ascontiguousarray(inv_len, dtype=np.float64)
    diffuse = float(1.0 - ambient)
    dz = (float(depth_range[0]), float(depth_range[1]))
    row_valid = np.empty(H, dtype=np.int64)
    args = (prims, crops, (fx, fy, cx, cy), xs, ys, xs32, inv_len, float(ambient), diffuse, bgr,
            zbuf, color, labels)  # fmt: skip
    threads = render_threads() if threads is None else int(threads)
    # numba's default thread pool (workqueue) takes one parallel call at a time: a frame that
    # finds it busy (another thread of this process rendering) is cast serially instead
    if threads > 1 and _THREAD_POOL.acquire(blocking=False):
        try:
            n_valid = _cast_threads(*args, dz, row_valid, threads)
        finally:
            _THREAD_POOL.release()
    else:
        n_valid = _cast(*args, dz, row_valid)
    return Cast(zbuf, color, labels, int(n_valid), row_valid)


def render_threads() -> int:
    """The threads a frame is cast with by default: $WORKBENCH_RENDER_THREADS if set (an
    integer >= 1), else numba's thread count (`numba.get_num_threads()`)."""
    value = os.environ.get(RENDER_THREADS_ENV)
    if not value:
        return numba.get_num_threads()
    try:
        threads = int(value)
    except ValueError:
        threads = 0
    if threads < 1:
        raise ValueError(f"{RENDER_THREADS_ENV}={value!r}: must be an integer >= 1")
    return threads


def depth_image(
    zbuf: np.ndarray,
    d_min: float,
    d_max: float,
    noise_k: float,
    rng: np.random.Generator | None,
    n_valid: int | None = None,
    *,
    threads: int | None = None,
    row_valid: np.ndarray | None = None,
) -> np.ndarray:
    """(H, W) float32 depth of a z-buffer: 0 outside [d_min, d_max] or where nothing was hit,
    plus noise sigma = noise_k z^2 drawn from `rng` (standard normals in float32, one per valid
    pixel in row-major order, as the reference draws them: from numpy's default bit generator
    they are drawn by compiled code, workbench.kernel.normal, which leaves `rng` where
    `rng.standard_normal(n, dtype=np.float32)` would); no noise when `rng` is None.
    `n_valid`: the number of valid pixels when known (`Cast.n_valid`), else counted here.
    `threads`: as `cast`'s; several draw the normals together (`normal.fill_threads`, the
    same normals) and, given `row_valid` (`Cast.row_valid`), share the rows of the pixel
    pass; else the normals are drawn inside the serial pixel loop."""
    depth = np.empty(zbuf.shape, dtype=np.float32)
    noise = np.zeros(0, dtype=np.float32)
    noisy = rng is not None and noise_k > 0
    if noisy and n_valid is None:
        z = zbuf[np.isfinite(zbuf)]
        n_valid = int(np.count_nonzero((z >= d_min) & (z <= d_max)))
    if noisy and normal.supports(rng):
        threads = render_threads() if threads is None else int(threads)
        if threads > 1 and n_valid >= 2 * normal.MIN_PER_THREAD:
            noise = np.empty(n_valid, dtype=np.float32)
            normal.fill_threads(rng, noise, threads)
            args = (zbuf, float(d_min), float(d_max), noise, float(noise_k), depth)
            if row_valid is not None and THREAD_POOL.acquire(blocking=False):
                try:  # row r's first normal: the valid pixels of the rows above it
                    starts = np.concatenate([[0], np.cumsum(row_valid)[:-1]])
                    _depth_threads(*args, starts, threads)
                finally:
                    THREAD_POOL.release()
            else:
                _depth(*args)
            return depth
        state = normal.PCG64State(rng)
        _depth_drawn(zbuf, float(d_min), float(d_max), float(noise_k), state.words, depth)
        state.store(rng)
        return depth
    if noisy:
        noise = rng.standard_normal(n_valid, dtype=np.float32)
    _depth(zbuf, float(d_min), float(d_max), noise, float(noise_k), depth)
    return depth
