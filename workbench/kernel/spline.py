"""B-spline curve evaluation (numba): scipy's `BSpline.__call__` without scipy.interpolate.

The reference is `scipy.interpolate.BSpline(t, c, k, extrapolate=False)(x)`, whose C++ core
(scipy/interpolate/src/__fitpack.cc: `_find_interval`, `_deBoor_D` with m = 0, and the
linear combination of `_evaluate_spline`) this code follows operation for operation, so
every value is the same double, bit for bit (tests/test_spline.py).
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, error_model="numpy")
def evaluate(t: np.ndarray, c: np.ndarray, k: int, x: np.ndarray, out: np.ndarray) -> None:
    """out (s, d) = the spline with knots t, coefficients c (n, d) and degree k at x (s,);
    NaN outside [t_k, t_n] and at NaN."""
    n = t.shape[0] - k - 1
    h = np.empty(k + 1)
    interval = k
    for ip in range(x.shape[0]):
        xval = x[ip]
        if not (xval >= t[k] and xval <= t[n]):  # outside, or NaN
            out[ip, :] = np.nan
            continue
        # _find_interval: a linear search from the previous point's interval
        ell = interval if (k < interval and interval < n) else k
        while xval < t[ell] and ell != k:
            ell -= 1
        ell += 1
        while xval >= t[ell] and ell != n:
            ell += 1
        interval = ell - 1
        # _deBoor_D (m = 0): h = B_{interval-k}, ..., B_interval at xval, in place
        h[0] = 1.0
        for j in range(1, k + 1):
            saved = 0.0
            for m in range(1, j + 1):
                xb = t[interval + m]
                xa = t[interval + m - j]
                if xb == xa:
                    h[m - 1] = saved
                    saved = 0.0
                    continue
                w = h[m - 1] / (xb - xa)
                h[m - 1] = saved + w * (xb - xval)
                saved = w * (xval - xa)
            h[j] = saved
        for jp in range(c.shape[1]):
            acc = 0.0
            for a in range(k + 1):
                acc += c[interval + a - k, jp] * h[a]
            out[ip, jp] = acc
