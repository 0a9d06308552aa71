"""Greedy shortcut (paper section 2.4, Fig. 6a; algorithm.md 3.1)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def greedy_shortcut(
    path: np.ndarray, is_motion_valid: Callable[[np.ndarray, np.ndarray], bool]
) -> np.ndarray:
    """path (n, d) -> (m, d), m <= n, a subsequence of the path with the same ends.

    From X_i, try edges to X_{i+2}, X_{i+3}, ... in order; when the edge to X_n collides keep
    the edge to X_{n-1}, drop the nodes between and restart from X_{n-1} [decision]
    (algorithm.md 3.1: the paper's "X_n becomes the new start" cannot be meant, X_n is not
    connected). By the triangle inequality the result is never longer, in any metric, and every
    kept edge was checked (or is an edge of the input path, assumed free).
    """
    path = np.asarray(path, dtype=np.float64)
    n = path.shape[0]
    if n <= 2:
        return path.copy()
    keep = [0]
    i = 0
    while i < n - 1:
        j = i + 1  # the input edge X_i -> X_{i+1} is free
        while j + 1 <= n - 1 and is_motion_valid(path[i], path[j + 1]):
            j += 1
        keep.append(j)
        i = j
    return path[keep].copy()
