"""Closed-form inverse kinematics of the UR family (Hawkins 2013, "Analytic inverse kinematics
for the Universal Robots UR-5/UR-10 arms"), in Denavit-Hartenberg parameters.

Our URDF (ROS ur_description conventions) and the DH chain use the same joint angles; the only
difference is the base: ``base_link`` is the DH base frame turned by pi about z, and ``tool0``
coincides with DH frame 6. `workbench.robot.ur3` checks this against pinocchio in the tests.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class DHParameters:
    """Standard DH parameters (metres, radians) of a six-joint UR arm."""

    d: tuple[float, ...]
    a: tuple[float, ...]
    alpha: tuple[float, ...]


UR3_DH = DHParameters(
    d=(0.1519, 0.0, 0.0, 0.11235, 0.08535, 0.0819),
    a=(0.0, -0.24365, -0.21325, 0.0, 0.0, 0.0),
    alpha=(np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0),
)

# base_link = DH base turned by pi about z (ur_description's "base" vs "base_link").
BASE_LINK_M_DH_BASE = np.diag([-1.0, -1.0, 1.0, 1.0])

_SINGULAR = 1e-9


def dh_link(dh: DHParameters, i: int, theta: float) -> np.ndarray:
    """(4,4) transform of DH link i at joint angle theta."""
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(dh.alpha[i]), np.sin(dh.alpha[i])
    return np.array(
        [
            [ct, -st * ca, st * sa, dh.a[i] * ct],
            [st, ct * ca, -ct * sa, dh.a[i] * st],
            [0.0, sa, ca, dh.d[i]],
            [0.0, 0.0, 0.0, 1.0],
        ]
    )


def dh_forward(dh: DHParameters, q: np.ndarray) -> np.ndarray:
    """(4,4) pose of DH frame 6 in the DH base frame at q (6,)."""
    T = np.eye(4)
    for i in range(6):
        T = T @ dh_link(dh, i, q[i])
    return T


def rigid_inverse(T: np.ndarray) -> np.ndarray:
    """Inverse of a (4,4) rigid transform: (R^T, -R^T p)."""
    inv = np.eye(4)
    R = T[:3, :3]
    inv[:3, :3] = R.T
    inv[:3, 3] = -R.T @ T[:3, 3]
    return inv


def wrap_to_pi(q: np.ndarray) -> np.ndarray:
    """Angles wrapped to (-pi, pi]."""
    w = np.mod(np.asarray(q, dtype=float) + np.pi, 2.0 * np.pi) - np.pi
    return np.where(w == -np.pi, np.pi, w)


def _clamped_acos(c: float, tol: float = 1e-9) -> float | None:
    if abs(c) > 1.0 + tol:
        return None
    return float(np.arccos(np.clip(c, -1.0, 1.0)))


def solve_ik(
    base_M_tool0: np.ndarray, dh: DHParameters = UR3_DH, q6_if_singular: float = 0.0
) -> np.ndarray:
    """All closed-form solutions (k, 6), k <= 8, for a tool0 pose in base_link, in (-pi, pi].

    At a wrist singularity (sin q5 = 0) q6 is not determined; `q6_if_singular` is used then.
    """
    T06 = BASE_LINK_M_DH_BASE @ np.asarray(base_M_tool0, dtype=float)
    d1, _, _, d4, _, d6 = dh.d
    a2, a3 = dh.a[1], dh.a[2]
    p06 = T06[:3, 3]
    p05 = p06 - d6 * T06[:3, 2]
    r05 = np.hypot(p05[0], p05[1])
    if r05 < abs(d4):
        return np.zeros((0, 6))
    psi = np.arctan2(p05[1], p05[0])
    phi = np.arccos(np.clip(d4 / r05, -1.0, 1.0))
    T60 = rigid_inverse(T06)
    solutions = []
    for q1 in (psi + phi + np.pi / 2, psi - phi + np.pi / 2):
        s1, c1 = np.sin(q1), np.cos(q1)
        acos5 = _clamped_acos((p06[0] * s1 - p06[1] * c1 - d4) / d6)
        if acos5 is None:
            continue
        for q5 in (acos5, -acos5):
            s5 = np.sin(q5)
            if abs(s5) < _SINGULAR:
                q6 = q6_if_singular
            else:
                # Hawkins eq. for theta6, written with the rows of T60 = T06^-1.
                q6 = np.arctan2(
                    (-T60[1, 0] * s1 + T60[1, 1] * c1) / s5,
                    (T60[0, 0] * s1 - T60[0, 1] * c1) / s5,
                )
            T14 = (
                rigid_inverse(dh_link(dh, 0, q1))
                @ T06
                @ rigid_inverse(dh_link(dh, 4, q5) @ dh_link(dh, 5, q6))
            )
            # Joints 2-4 are parallel: in frame 1 the wrist centre moves in the x-y plane
            # like a planar two-link arm with links a2 and a3.
            px, py = T14[0, 3], T14[1, 3]
            l14 = np.hypot(px, py)
            acos3 = _clamped_acos((l14**2 - a2**2 - a3**2) / (2.0 * a2 * a3))
            if acos3 is None or l14 < _SINGULAR:
                continue
            for q3 in (acos3, -acos3):
                q2 = np.arctan2(py, px) - np.arctan2(a3 * np.sin(q3), a2 + a3 * np.cos(q3))
                T34 = rigid_inverse(dh_link(dh, 1, q2) @ dh_link(dh, 2, q3)) @ T14
                q4 = np.arctan2(T34[1, 0], T34[0, 0])
                solutions.append((q1, q2, q3, q4, q5, q6))
    if not solutions:
        return np.zeros((0, 6))
    return _unique(wrap_to_pi(np.array(solutions)))


def _unique(solutions: np.ndarray, tol: float = 1e-9) -> np.ndarray:
    keep: list[np.ndarray] = []
    for q in solutions:
        if all(np.abs(wrap_to_pi(q - k)).max() > tol for k in keep):
            keep.append(q)
    return np.array(keep)


def nearest_within_limits(
    q: np.ndarray, q_ref: np.ndarray, lower: np.ndarray, upper: np.ndarray
) -> np.ndarray | None:
    """The 2*pi-equivalent of q (6,) within [lower, upper] nearest q_ref, joint by joint; None if
    some joint has no equivalent within its limits."""
    shifted = q_ref + wrap_to_pi(q - q_ref)
    for k in range(len(q)):
        for candidate in (shifted[k], shifted[k] - 2 * np.pi, shifted[k] + 2 * np.pi):
            if lower[k] <= candidate <= upper[k]:
                shifted[k] = candidate
                break
        else:
            return None
    return shifted
