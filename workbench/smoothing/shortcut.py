"""Greedy shortcut (paper section 2.4, Fig. 6a; algorithm.md 3.1)."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from workbench.planners.space import first_invalid_by_loop

# first_invalid(origin (d,), targets (k, d)) -> index of the first target whose straight
# motion from origin is invalid, k if none (`workbench.planners.space.first_invalid_motion`)
FirstInvalid = Callable[[np.ndarray, np.ndarray], int]


def greedy_shortcut(
    path: np.ndarray,
    is_motion_valid: Callable[[np.ndarray, np.ndarray], bool] | None = None,
    *,
    first_invalid: FirstInvalid | None = None,
) -> np.ndarray:
    """path (n, d) -> (m, d), m <= n, a subsequence of the path with the same ends.

    From X_i, try edges to X_{i+2}, X_{i+3}, ... in order; when the edge to X_n collides keep
    the edge to X_{n-1}, drop the nodes between and restart from X_{n-1} [decision]
    (algorithm.md 3.1: the paper's "X_n becomes the new start" cannot be meant, X_n is not
    connected). By the triangle inequality the result is never longer, in any metric, and every
    kept edge was checked (or is an edge of the input path, assumed free).

    The edges from X_i go to the checker as one batch (`first_invalid`, e.g. a checker's
    `first_invalid_motion`), or one by one through `is_motion_valid`: the same edges in the
    same order, the same result.
    """
    if first_invalid is None:
        if is_motion_valid is None:
            raise TypeError("greedy_shortcut: give is_motion_valid or first_invalid")

        def first_invalid(origin: np.ndarray, targets: np.ndarray) -> int:
            return first_invalid_by_loop(is_motion_valid, origin, targets)

    path = np.asarray(path, dtype=np.float64)
    n = path.shape[0]
    if n <= 2:
        return path.copy()
    keep = [0]
    i = 0
    while i < n - 1:
        # the input edge X_i -> X_{i+1} is free; X_i+2, X_i+3, ... as far as they are reachable
        j = i + 1 + first_invalid(path[i], path[i + 2 :])
        keep.append(j)
        i = j
    return path[keep].copy()
