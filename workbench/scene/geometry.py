"""Small rotation helpers shared by the scene checks and the camera renderer."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np


def rpy_matrix(rpy: Sequence[float]) -> np.ndarray:
    """(3,3) rotation of roll-pitch-yaw angles, URDF convention: R = Rz(yaw) Ry(pitch) Rx(roll)
    (the same as pinocchio's rpyToMatrix)."""
    r, p, y = (float(a) for a in rpy)
    cr, sr, cp, sp, cy, sy = (
        math.cos(r),
        math.sin(r),
        math.cos(p),
        math.sin(p),
        math.cos(y),
        math.sin(y),
    )
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )
