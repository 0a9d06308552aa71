"""Closed-form inverse kinematics of the UR family (Hawkins 2013, "Analytic inverse kinematics
for the Universal Robots UR-5/UR-10 arms"), in Denavit-Hartenberg parameters.

Our URDF (ROS ur_description conventions) and the DH chain use the same joint angles; the only
difference is the base: ``base_link`` is the DH base frame turned by pi about z, and ``tool0``
coincides with DH frame 6. `workbench.robot.ur3` checks this against pinocchio in the tests.
"""

from __future__ import annotations

import functools
import math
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
_ACOS_TOLERANCE = 1e-9  # |cos| up to 1 + this still has a solution (rounding)
_REPEAT_TOLERANCE = 1e-9  # solutions this close (rad, every joint, mod 2 pi) are one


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


def _clamped_acos(c: float, tol: float = _ACOS_TOLERANCE) -> float | None:
    if abs(c) > 1.0 + tol:
        return None
    # math.acos is the C library's; numpy's arccos is not where numpy has an AVX-512 loop of
    # its own (it differs in the last bit on 1 value in 10 there), and the compiled IK
    # (workbench.kernel.ik) is this function with libm's acos
    return math.acos(min(max(c, -1.0), 1.0))


def solve_ik(
    base_M_tool0: np.ndarray, dh: DHParameters = UR3_DH, q6_if_singular: float = 0.0
) -> np.ndarray:
    """All closed-form solutions (k, 6), k <= 8, for a tool0 pose in base_link, in (-pi, pi].

    At a wrist singularity (sin q5 = 0) q6 is not determined; `q6_if_singular` is used then.
    The up to eight candidates are composed with plain-float rigid transforms (`_Rigid`), not
    4x4 numpy arrays: numpy's per-call overhead on 4x4 matrices was nearly all of the cost.
    """
    T06 = BASE_LINK_M_DH_BASE @ np.asarray(base_M_tool0, dtype=float)
    d1, _, _, d4, _, d6 = dh.d
    a2, a3 = dh.a[1], dh.a[2]
    p06 = T06[:3, 3]
    p05 = p06 - d6 * T06[:3, 2]
    r05 = math.hypot(p05[0], p05[1])
    if r05 < abs(d4):
        return np.zeros((0, 6))
    psi = math.atan2(p05[1], p05[0])
    phi = math.acos(min(max(d4 / r05, -1.0), 1.0))
    m06 = _Rigid.from_matrix(T06)
    m60 = m06.inverse()
    solutions = []
    for q1 in (psi + phi + math.pi / 2, psi - phi + math.pi / 2):
        s1, c1 = math.sin(q1), math.cos(q1)
        acos5 = _clamped_acos((float(p06[0]) * s1 - float(p06[1]) * c1 - d4) / d6)
        if acos5 is None:
            continue
        m10_06 = _Rigid.dh(dh, 0, q1).inverse() * m06
        for q5 in (acos5, -acos5):
            s5 = math.sin(q5)
            if abs(s5) < _SINGULAR:
                q6 = q6_if_singular
            else:
                # Hawkins eq. for theta6, written with the rows of T60 = T06^-1.
                r = m60.r
                q6 = math.atan2((-r[3] * s1 + r[4] * c1) / s5, (r[0] * s1 - r[1] * c1) / s5)
            m14 = m10_06 * (_Rigid.dh(dh, 4, q5) * _Rigid.dh(dh, 5, q6)).inverse()
            # Joints 2-4 are parallel: in frame 1 the wrist centre moves in the x-y plane
            # like a planar two-link arm with links a2 and a3.
            px, py = m14.p[0], m14.p[1]
            l14 = math.hypot(px, py)
            acos3 = _clamped_acos((l14**2 - a2**2 - a3**2) / (2.0 * a2 * a3))
            if acos3 is None or l14 < _SINGULAR:
                continue
            for q3 in (acos3, -acos3):
                q2 = math.atan2(py, px) - math.atan2(a3 * math.sin(q3), a2 + a3 * math.cos(q3))
                m34 = (_Rigid.dh(dh, 1, q2) * _Rigid.dh(dh, 2, q3)).inverse() * m14
                q4 = math.atan2(m34.r[3], m34.r[0])
                solutions.append((q1, q2, q3, q4, q5, q6))
    if not solutions:
        return np.zeros((0, 6))
    return _unique(wrap_to_pi(np.array(solutions)))


class _Rigid:
    """A rigid transform as plain floats: r, the rotation row-major (9,), and p (3,)."""

    __slots__ = ("r", "p")

    def __init__(self, r: tuple[float, ...], p: tuple[float, ...]) -> None:
        self.r = r
        self.p = p

    @classmethod
    def from_matrix(cls, T: np.ndarray) -> _Rigid:
        return cls(tuple(T[:3, :3].ravel().tolist()), tuple(T[:3, 3].tolist()))

    @classmethod
    def dh(cls, dh: DHParameters, i: int, theta: float) -> _Rigid:
        """DH link i at joint angle theta (as `dh_link`)."""
        ct, st = math.cos(theta), math.sin(theta)
        ca, sa = math.cos(dh.alpha[i]), math.sin(dh.alpha[i])
        a = dh.a[i]
        return cls(
            (ct, -st * ca, st * sa, st, ct * ca, -ct * sa, 0.0, sa, ca), (a * ct, a * st, dh.d[i])
        )

    def __mul__(self, other: _Rigid) -> _Rigid:
        (a0, a1, a2, a3, a4, a5, a6, a7, a8), (p0, p1, p2) = self.r, self.p
        (b0, b1, b2, b3, b4, b5, b6, b7, b8), (q0, q1, q2) = other.r, other.p
        return _Rigid(
            (
                a0 * b0 + a1 * b3 + a2 * b6,
                a0 * b1 + a1 * b4 + a2 * b7,
                a0 * b2 + a1 * b5 + a2 * b8,
                a3 * b0 + a4 * b3 + a5 * b6,
                a3 * b1 + a4 * b4 + a5 * b7,
                a3 * b2 + a4 * b5 + a5 * b8,
                a6 * b0 + a7 * b3 + a8 * b6,
                a6 * b1 + a7 * b4 + a8 * b7,
                a6 * b2 + a7 * b5 + a8 * b8,
            ),
            (
                a0 * q0 + a1 * q1 + a2 * q2 + p0,
                a3 * q0 + a4 * q1 + a5 * q2 + p1,
                a6 * q0 + a7 * q1 + a8 * q2 + p2,
            ),
        )

    def inverse(self) -> _Rigid:
        """(R^T, -R^T p)."""
        (a0, a1, a2, a3, a4, a5, a6, a7, a8), (p0, p1, p2) = self.r, self.p
        return _Rigid(
            (a0, a3, a6, a1, a4, a7, a2, a5, a8),
            (
                -(a0 * p0 + a3 * p1 + a6 * p2),
                -(a1 * p0 + a4 * p1 + a7 * p2),
                -(a2 * p0 + a5 * p1 + a8 * p2),
            ),
        )


def _unique(solutions: np.ndarray, tol: float = _REPEAT_TOLERANCE) -> np.ndarray:
    """The solutions (k, 6) without repeats (the first of each group within tol, mod 2 pi)."""
    # all pairwise differences in one pass, then the same greedy first-kept order as a loop
    close = np.abs(wrap_to_pi(solutions[:, None, :] - solutions[None, :, :])).max(axis=2) <= tol
    keep: list[int] = []
    for i in range(solutions.shape[0]):
        if not any(close[i, k] for k in keep):
            keep.append(i)
    return solutions[keep]


def solve_ik_within_limits(
    base_M_tool0: np.ndarray,
    q_ref: np.ndarray,
    lower: np.ndarray,
    upper: np.ndarray,
    dh: DHParameters = UR3_DH,
    q6_if_singular: float = 0.0,
) -> np.ndarray:
    """`solve_ik` and then `nearest_within_limits` of each solution, the ones with a joint
    that has no equivalent within its limits left out: (k, 6), in `solve_ik`'s order. Compiled
    (workbench.kernel.ik), the same rows bit for bit as those two functions, its reference."""
    from workbench.kernel import ik as compiled

    T06 = BASE_LINK_M_DH_BASE @ np.asarray(base_M_tool0, dtype=float)
    solutions = np.empty((8, 6))
    count = compiled.solve(
        T06, *_compiled_constants(dh), q6_if_singular, _SINGULAR, _ACOS_TOLERANCE, 2.0, solutions
    )
    out = np.empty((count, 6))
    kept = compiled.unique_within_limits(
        solutions,
        count,
        np.asarray(q_ref, dtype=np.float64),
        np.asarray(lower, dtype=np.float64),
        np.asarray(upper, dtype=np.float64),
        _REPEAT_TOLERANCE,
        out,
    )
    return out[:kept]


@functools.cache
def _compiled_constants(dh: DHParameters) -> tuple:
    """The DH arrays the compiled solver reads: d, a, cos and sin of the twists, and a2**2,
    a3**2 squared as Python squares floats (libm's pow)."""
    return (
        np.array(dh.d, dtype=np.float64),
        np.array(dh.a, dtype=np.float64),
        np.array([math.cos(x) for x in dh.alpha]),
        np.array([math.sin(x) for x in dh.alpha]),
        dh.a[1] ** 2,
        dh.a[2] ** 2,
    )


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
