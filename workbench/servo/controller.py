"""The translation controller of the paper's image-based visual servoing (section 2.5, eqs. 15-19).

Features: the fruit centre in pixels (u, v) and its depth d (metres, camera z). Targets: the
principal point (c_x, c_y) and the picking depth d_bar. Errors (eqs. 17, 18):

    e_v1 = (u_bar, v_bar) - (u, v)        e_v2 = d_bar - d

For a static point seen by a translating camera (Chaumette & Hutchinson 2006), with
F = diag(f_x, f_y) and m = (u - c_x, v - c_y):

    d/dt e_v1 = (F v_p - m v_z) / d        d/dt e_v2 = v_z

Control law (algorithm.md section 5, [decision] J'_v = F and J''_v = m):

    v_z = -k_pv2 / (1 + k_dv2) * e_v2 * g                                      (eq. 15)
    v_p = K (I_2 + (k_dv1 / d) F)^-1 (-k_pv1 e_v1 + (k_dv1 / d) m v_z w)        (eqs. 16/19)

with g = 1 (paper) or exp(-||e_v1|| / sigma_px) (optional gate, ours), w = 1 and K = 1 for
eq. 16, w = exp(-d) and K = 0.01 for the literal eq. 19.

Why this drives the image error to zero: with F = f I the closed loop is
d/dt e_v1 = -lambda_1 e_v1 with the scalar rate
lambda_1 = K f (k_pv1 + k_dv1 v_z w / d) / (d + k_dv1 f)
           - (1 - K k_dv1 f w / (d + k_dv1 f)) v_z / d,
so the fruit moves along a straight image line to the principal point without overshoot while
lambda_1 > 0, and the depth error decays as exp(-k_pv2 / (1 + k_dv2) t) (no overshoot).

Default gains ([decision]; the paper's list "k_v1 = 0.1, k_p1 = 10, k_d1 = 0.4, k_p2 = 1" names
four numbers for five symbols): k_pv1 = 10, k_dv1 = 0.1, k_pv2 = 1, k_dv2 = 1 with eq. 19
(K = 0.01). Then K f k_pv1 / (d + k_dv1 f) is about 1 /s at the paper's depths (k_dv1 f = 61 px
dominates d), which centres the paper's 390 px initial error to 1 px in about 7 s, and
k_pv2 / (1 + k_dv2) = 0.5 /s brings a 0.3 m depth error to 2 mm in about 10 s: the paper's
"centred by about 6 s, at depth by about 10 s", centring first. With eq. 16 (K = 1) the same
time scale needs k_pv1 = 0.1.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal

import numpy as np

Law = Literal["eq19", "eq16"]

# K per law: the paper's "K = 0.01" for eq. 19; eq. 16 has no K.
DEFAULT_SCALE: dict[str, float] = {"eq19": 0.01, "eq16": 1.0}


@dataclass(frozen=True, kw_only=True)
class ControllerOptions:
    """Gains and limits of the translation controller (see the module docstring for defaults).

    `scale` is K of eq. 19; None takes the law's default (0.01 for eq. 19, 1 for eq. 16).
    `gate_sigma_px` None switches the gate off (the paper); a value > 0 multiplies v_z by
    exp(-||e_v1|| / gate_sigma_px). `max_speed` caps the camera's translational speed (m/s,
    the whole vector is scaled so its direction, and so the image-line trajectory, is kept).
    """

    kp1: float = 10.0
    kd1: float = 0.1
    kp2: float = 1.0
    kd2: float = 1.0
    law: Law = "eq19"
    scale: float | None = None
    gate_sigma_px: float | None = None
    max_speed: float = 0.5
    fx: float = 609.0
    fy: float = 609.0
    cx: float = 320.0
    cy: float = 240.0
    d_bar: float = 0.2

    def __post_init__(self) -> None:
        for name in ("kp1", "kd1", "kp2", "kd2", "max_speed", "fx", "fy", "d_bar"):
            value = getattr(self, name)
            if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
        if self.law not in DEFAULT_SCALE:
            raise ValueError(f"law = {self.law!r}: must be one of {sorted(DEFAULT_SCALE)}")
        if self.scale is not None and not (math.isfinite(self.scale) and self.scale > 0):
            raise ValueError(f"scale = {self.scale!r}: must be a finite number > 0 or None")
        if self.gate_sigma_px is not None and not (
            math.isfinite(self.gate_sigma_px) and self.gate_sigma_px > 0
        ):
            raise ValueError(
                f"gate_sigma_px = {self.gate_sigma_px!r}: must be a finite number > 0 or None"
            )

    @property
    def K(self) -> float:  # noqa: N802 - the paper's symbol
        return DEFAULT_SCALE[self.law] if self.scale is None else float(self.scale)


@dataclass(frozen=True)
class Errors:
    """e_v1 (2,) px (eq. 17) and e_v2 m (eq. 18)."""

    e_v1: np.ndarray
    e_v2: float

    @property
    def e_px(self) -> float:
        return float(np.linalg.norm(self.e_v1))


def feature_errors(uv: np.ndarray, depth: float, opts: ControllerOptions) -> Errors:
    """eqs. 17-18 for the feature `uv` (2,) px and `depth` (m)."""
    uv = np.asarray(uv, dtype=np.float64)
    return Errors(np.array([opts.cx, opts.cy]) - uv, float(opts.d_bar - depth))


def feature_rate(
    uv: np.ndarray, depth: float, v: np.ndarray, fx: float, fy: float, cx: float, cy: float
) -> tuple[np.ndarray, float]:
    """The image-feature model: (d/dt e_v1 (2,), d/dt e_v2) for camera velocity `v` (3,).

    d/dt e_v1 = (F v_p - m v_z) / d, d/dt e_v2 = v_z (static point, translating camera).
    """
    v = np.asarray(v, dtype=np.float64)
    m = np.asarray(uv, dtype=np.float64) - np.array([cx, cy])
    F = np.array([fx, fy])
    return (F * v[:2] - m * v[2]) / depth, float(v[2])


def camera_velocity(uv: np.ndarray, depth: float, opts: ControllerOptions) -> np.ndarray:
    """The camera's translational velocity (3,) m/s in the camera frame (eqs. 15, 16/19).

    `uv` (2,) is the fruit centre in pixels, `depth` > 0 its depth in metres.
    """
    err = feature_errors(uv, depth, opts)
    m = -err.e_v1  # m = (u - c_x, v - c_y)
    F = np.array([opts.fx, opts.fy])
    gate = 1.0 if opts.gate_sigma_px is None else math.exp(-err.e_px / opts.gate_sigma_px)
    v_z = -opts.kp2 / (1.0 + opts.kd2) * err.e_v2 * gate  # eq. 15
    w = 1.0 if opts.law == "eq16" else math.exp(-depth)  # eq. 19's e^{-d}, d in metres
    # eq. 16/19 with J'_v = F (diagonal, so the 2x2 inverse is elementwise) and J''_v = m.
    v_p = (
        opts.K
        * (-opts.kp1 * err.e_v1 + (opts.kd1 / depth) * m * v_z * w)
        / (1.0 + (opts.kd1 / depth) * F)
    )
    v = np.array([v_p[0], v_p[1], v_z])
    speed = float(np.linalg.norm(v))
    if speed > opts.max_speed:
        v *= opts.max_speed / speed
    return v
