"""Path costs: the paper's Table 2 joint-path cost and the Euclidean length of point spaces."""

from __future__ import annotations

import numpy as np


def joint_path_cost(path: np.ndarray) -> float:
    """path (n, d) -> sum over segments of the summed absolute joint changes (rad), the
    interfaces spec's (and the paper's Table 2) definition."""
    path = np.asarray(path, dtype=np.float64)
    if path.shape[0] < 2:
        return 0.0
    return float(np.abs(np.diff(path, axis=0)).sum())


def euclidean_length(path: np.ndarray) -> float:
    """path (n, d) -> sum of segment lengths (point spaces: the file's units)."""
    path = np.asarray(path, dtype=np.float64)
    if path.shape[0] < 2:
        return 0.0
    return float(np.linalg.norm(np.diff(path, axis=0), axis=1).sum())
