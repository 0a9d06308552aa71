"""The UR arm's closed-form inverse kinematics, compiled (numba), behind `solve_within_limits`.

Its reference is `workbench.robot.ik` (`solve_ik`, `nearest_within_limits`): the same
solutions, bit for bit, in the same order. The reference's arithmetic is repeated operation by
operation, with two functions it gets from CPython rather than from the C library written out:
- `math.hypot` is CPython's own correctly rounded `vector_norm` (3.10+), not libm's hypot
  (which differs from it in the last bit about once in 200 calls): `_py_hypot`, with Dekker's
  exact product in place of fma (the same bits for these magnitudes);
- `x ** 2` on floats is libm's pow, not x * x (they differ about once in 1200 squares):
  `math.pow` with an exponent numba cannot see as a constant (LLVM would fold pow(x, 2.0)
  into x * x), passed in as `two`.
numpy's `np.mod` is `fmod` plus a sign fix (`_py_mod`); the reference's acos is `math.acos`,
libm's, as here (numpy's arccos is not libm's on a CPU with AVX-512, where numpy has its own
loop). The tests compare this with the reference on random and singular poses.
"""

from __future__ import annotations

import math

import numba
import numpy as np

_SPLIT = 134217729.0  # 2**27 + 1: Veltkamp's split of a double into two 26-bit halves


@numba.njit(cache=True, inline="always")
def _two_product_error(x: float, y: float) -> float:
    """The exact rounding error of x * y (Dekker), what fma(x, y, -x * y) returns."""
    z = x * y
    tx = _SPLIT * x
    xh = tx - (tx - x)
    xl = x - xh
    ty = _SPLIT * y
    yh = ty - (ty - y)
    yl = y - yh
    return ((xh * yh - z) + xh * yl + xl * yh) + xl * yl


@numba.njit(cache=True)
def _py_hypot(x: float, y: float) -> float:
    """CPython's math.hypot(x, y) for finite x, y (Modules/mathmodule.c, vector_norm)."""
    ax, ay = abs(x), abs(y)
    big = ax if ax > ay else ay
    if big == 0.0:
        return big
    scale_power = math.frexp(big)[1]
    if scale_power < -1023:  # subnormal maximum: make the coordinates normal first
        tiny = 2.2250738585072014e-308  # DBL_MIN
        return tiny * _py_hypot(ax / tiny, ay / tiny)
    scale = math.ldexp(1.0, -scale_power)
    csum, frac1, frac2 = 1.0, 0.0, 0.0
    for v in (ax, ay):
        v *= scale
        hi = v * v
        lo = _two_product_error(v, v)
        s = csum + hi
        frac2 += (csum - s) + hi
        csum = s
        frac1 += lo
    h = math.sqrt(csum - 1.0 + (frac1 + frac2))
    hi = -h * h
    lo = _two_product_error(-h, h)
    s = csum + hi
    frac2 += (csum - s) + hi
    csum = s
    frac1 += lo
    h += (csum - 1.0 + (frac1 + frac2)) / (2.0 * h)
    return h / scale


@numba.njit(cache=True, inline="always")
def _py_mod(a: float, b: float) -> float:
    """numpy's np.mod(a, b) on floats (npy_divmod's remainder)."""
    r = np.fmod(a, b)
    if r != 0.0:
        if (b < 0.0) != (r < 0.0):
            r += b
    else:
        r = math.copysign(0.0, b)
    return r


@numba.njit(cache=True, inline="always")
def _wrap(x: float) -> float:
    """`workbench.robot.ik.wrap_to_pi` of one angle: (-pi, pi]."""
    w = _py_mod(x + np.pi, 2.0 * np.pi) - np.pi
    return np.pi if w == -np.pi else w


@numba.njit(cache=True, inline="always")
def _clamped_acos(c: float, tol: float) -> float:
    """acos(c) clipped to [-1, 1]; -1 when |c| > 1 + tol (no solution; acos is never < 0)."""
    if abs(c) > 1.0 + tol:
        return -1.0
    return math.acos(min(max(c, -1.0), 1.0))


@numba.njit(cache=True, inline="always")
def _dh(ca: float, sa: float, a: float, d: float, theta: float):
    """DH link at joint angle theta as (r (9,) row-major, p (3,)), as `_Rigid.dh`."""
    ct, st = math.cos(theta), math.sin(theta)
    return (ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca), (a * ct, a * st, d)


@numba.njit(cache=True, inline="always")
def _mul(ar, ap, br, bp):
    """The product of two rigid transforms (r, p), summed in `_Rigid.__mul__`'s order."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = ar
    b0, b1, b2, b3, b4, b5, b6, b7, b8 = br
    p0, p1, p2 = ap
    q0, q1, q2 = bp
    r = (
        a0 * b0 + a1 * b3 + a2 * b6,
        a0 * b1 + a1 * b4 + a2 * b7,
        a0 * b2 + a1 * b5 + a2 * b8,
        a3 * b0 + a4 * b3 + a5 * b6,
        a3 * b1 + a4 * b4 + a5 * b7,
        a3 * b2 + a4 * b5 + a5 * b8,
        a6 * b0 + a7 * b3 + a8 * b6,
        a6 * b1 + a7 * b4 + a8 * b7,
        a6 * b2 + a7 * b5 + a8 * b8,
    )
    p = (
        a0 * q0 + a1 * q1 + a2 * q2 + p0,
        a3 * q0 + a4 * q1 + a5 * q2 + p1,
        a6 * q0 + a7 * q1 + a8 * q2 + p2,
    )
    return r, p


@numba.njit(cache=True, inline="always")
def _inverse(ar, ap):
    """(R^T, -R^T p), as `_Rigid.inverse`."""
    a0, a1, a2, a3, a4, a5, a6, a7, a8 = ar
    p0, p1, p2 = ap
    r = (a0, a3, a6, a1, a4, a7, a2, a5, a8)
    p = (
        -(a0 * p0 + a3 * p1 + a6 * p2),
        -(a1 * p0 + a4 * p1 + a7 * p2),
        -(a2 * p0 + a5 * p1 + a8 * p2),
    )
    return r, p


@numba.njit(cache=True)
def solve(
    T06: np.ndarray,
    d: np.ndarray,
    a: np.ndarray,
    ca: np.ndarray,
    sa: np.ndarray,
    a2_sq: float,
    a3_sq: float,
    q6_if_singular: float,
    singular: float,
    acos_tol: float,
    two: float,
    out: np.ndarray,
) -> int:
    """The closed-form solutions for the DH tool pose T06 (4, 4) into out (8, 6), wrapped to
    (-pi, pi], repeats left in; returns how many. `d`, `a` (6,) the DH lengths, `ca`, `sa` (6,)
    cos and sin of the DH twists, a2_sq, a3_sq the squares of a[1], a[2] as Python squares them;
    `two` = 2.0 (see the module docstring)."""
    d4, d6 = d[3], d[5]
    a2, a3 = a[1], a[2]
    p06 = (T06[0, 3], T06[1, 3], T06[2, 3])
    p05x = p06[0] - d6 * T06[0, 2]
    p05y = p06[1] - d6 * T06[1, 2]
    r05 = _py_hypot(p05x, p05y)
    if r05 < abs(d4):
        return 0
    psi = math.atan2(p05y, p05x)
    phi = math.acos(min(max(d4 / r05, -1.0), 1.0))
    m06r = (
        T06[0, 0], T06[0, 1], T06[0, 2],
        T06[1, 0], T06[1, 1], T06[1, 2],
        T06[2, 0], T06[2, 1], T06[2, 2],
    )  # fmt: skip
    m06p = p06
    m60r, _ = _inverse(m06r, m06p)
    count = 0
    for branch in range(2):
        q1 = psi + phi + math.pi / 2 if branch == 0 else psi - phi + math.pi / 2
        s1, c1 = math.sin(q1), math.cos(q1)
        acos5 = _clamped_acos((p06[0] * s1 - p06[1] * c1 - d4) / d6, acos_tol)
        if acos5 < 0.0:
            continue
        l1r, l1p = _dh(ca[0], sa[0], a[0], d[0], q1)
        i1r, i1p = _inverse(l1r, l1p)
        m10_06r, m10_06p = _mul(i1r, i1p, m06r, m06p)
        for wrist in range(2):
            q5 = acos5 if wrist == 0 else -acos5
            s5 = math.sin(q5)
            if abs(s5) < singular:
                q6 = q6_if_singular
            else:
                r = m60r
                q6 = math.atan2((-r[3] * s1 + r[4] * c1) / s5, (r[0] * s1 - r[1] * c1) / s5)
            l5r, l5p = _dh(ca[4], sa[4], a[4], d[4], q5)
            l6r, l6p = _dh(ca[5], sa[5], a[5], d[5], q6)
            l56r, l56p = _mul(l5r, l5p, l6r, l6p)
            i56r, i56p = _inverse(l56r, l56p)
            m14r, m14p = _mul(m10_06r, m10_06p, i56r, i56p)
            px, py = m14p[0], m14p[1]
            l14 = _py_hypot(px, py)
            acos3 = _clamped_acos((math.pow(l14, two) - a2_sq - a3_sq) / (2.0 * a2 * a3), acos_tol)
            if acos3 < 0.0 or l14 < singular:
                continue
            for elbow in range(2):
                q3 = acos3 if elbow == 0 else -acos3
                q2 = math.atan2(py, px) - math.atan2(a3 * math.sin(q3), a2 + a3 * math.cos(q3))
                l2r, l2p = _dh(ca[1], sa[1], a[1], d[1], q2)
                l3r, l3p = _dh(ca[2], sa[2], a[2], d[2], q3)
                l23r, l23p = _mul(l2r, l2p, l3r, l3p)
                i23r, i23p = _inverse(l23r, l23p)
                m34r, _ = _mul(i23r, i23p, m14r, m14p)
                q4 = math.atan2(m34r[3], m34r[0])
                for j, qj in enumerate((q1, q2, q3, q4, q5, q6)):
                    out[count, j] = _wrap(qj)
                count += 1
    return count


@numba.njit(cache=True)
def unique_within_limits(
    solutions: np.ndarray,
    count: int,
    q_ref: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    tol: float,
    out: np.ndarray,
) -> int:
    """`_unique` then `nearest_within_limits` of the first `count` rows of solutions (8, 6):
    the distinct ones (the first of each group within tol, mod 2 pi) shifted by multiples of
    2 pi into [lower, upper] nearest q_ref, joint by joint, into out; those with a joint that
    has no equivalent there are left out. Returns how many."""
    n = solutions.shape[1]
    kept = np.empty(count, dtype=np.int64)
    n_kept = 0
    for i in range(count):
        repeat = False
        for m in range(n_kept):
            k = kept[m]
            worst = 0.0
            for j in range(n):
                worst = max(worst, abs(_wrap(solutions[i, j] - solutions[k, j])))
            if worst <= tol:
                repeat = True
                break
        if not repeat:
            kept[n_kept] = i
            n_kept += 1
    found = 0
    for m in range(n_kept):
        i = kept[m]
        ok = True
        for j in range(n):
            shifted = q_ref[j] + _wrap(solutions[i, j] - q_ref[j])
            if lower[j] <= shifted <= upper[j]:
                out[found, j] = shifted
            elif lower[j] <= shifted - 2 * np.pi <= upper[j]:
                out[found, j] = shifted - 2 * np.pi
            elif lower[j] <= shifted + 2 * np.pi <= upper[j]:
                out[found, j] = shifted + 2 * np.pi
            else:
                ok = False
                break
        if ok:
            found += 1
    return found
