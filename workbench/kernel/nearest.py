"""The nearest tree node to a query: one compiled scan (numba), behind `nearest`.

Its reference is the planners' numpy scan (`workbench.planners._core.Nodes._nearest_exact`):
the same index and the same distance, bit for bit. The squared distances are summed as
numpy's `einsum("ij,ij->i")` sums them on x86-64 for rows of up to 7 coordinates (two
accumulators, the even and the odd coordinates, added at the end; measured against numpy,
tests/test_nearest.py), so the first minimum is the one its `argmin` picks; the winner's
squared distance is summed in order, as numpy's dot of two (d,) vectors.
"""

from __future__ import annotations

import numba
import numpy as np


@numba.njit(cache=True, error_model="numpy")
def nearest(x: np.ndarray, n: int, q: np.ndarray) -> tuple[int, float]:
    """(index, squared distance) of the row of x[:n] (capacity, d) nearest q (d,), the first
    of equally near ones (n >= 1)."""
    d = x.shape[1]
    best, best_i = np.inf, 0
    for i in range(n):
        even, odd = 0.0, 0.0
        for k in range(0, d - 1, 2):
            a = x[i, k] - q[k]
            b = x[i, k + 1] - q[k + 1]
            even += a * a
            odd += b * b
        if d % 2 == 1:
            a = x[i, d - 1] - q[d - 1]
            even += a * a
        s = even + odd
        if s < best:
            best, best_i = s, i
    d2 = 0.0
    for k in range(d):
        a = x[best_i, k] - q[k]
        d2 += a * a
    return best_i, d2
