"""The paper's point-feature servo simulation (section 3.2, Figs. 11/12).

A static point O is seen by a camera that only translates (R = R_init throughout); the
controller runs at `rate_hz` with a zero-order hold, so the camera position is integrated
exactly over each control period. No rendering: the fruit starts outside the image
(v = 544.5 > 480 rows), which only a point model can represent.

Initial conditions (algorithm.md section 6): t_init = (50, 100, 1500) mm, R_init = I,
O = (250, 350, 2000) mm, f_x = f_y = 609, c_x = 320, c_y = 240. The picking depth d_bar is
[decision] R_min = d_min + r = 0.16 + 0.04 = 0.20 m (eq. 9 with the D435i's minimum depth and a
40 mm fruit): the closest camera-to-centre distance at which the camera still measures the
fruit's front surface, so the last approach metres remain a depth-measured servo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from workbench.servo.controller import ControllerOptions, camera_velocity, feature_errors

PAPER_T_INIT = (0.050, 0.100, 1.500)
PAPER_FRUIT = (0.250, 0.350, 2.000)
PAPER_D_BAR = 0.20

HISTORY_COLUMNS = ("t", "u", "v", "depth", "e_px", "e_depth", "vx", "vy", "vz")


@dataclass(frozen=True, kw_only=True)
class SimOptions:
    """The simulation set-up. `pixel_noise_px` and `depth_noise_m` are the standard deviations
    of Gaussian measurement noise added to (u, v) and d before the controller sees them
    (0 = the paper's noise-free case); they need `rng` in `simulate`."""

    t_init: tuple[float, float, float] = PAPER_T_INIT
    fruit: tuple[float, float, float] = PAPER_FRUIT
    rate_hz: float = 30.0
    duration_s: float = 15.0
    pixel_noise_px: float = 0.0
    depth_noise_m: float = 0.0
    controller: ControllerOptions = field(
        default_factory=lambda: ControllerOptions(d_bar=PAPER_D_BAR)
    )

    def __post_init__(self) -> None:
        for name in ("rate_hz", "duration_s"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} = {value!r}: must be a finite number > 0")
        for name in ("pixel_noise_px", "depth_noise_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value >= 0):
                raise ValueError(f"{name} = {value!r}: must be a finite number >= 0")
        if self.fruit[2] - self.t_init[2] <= 0:
            raise ValueError(
                f"fruit = {self.fruit!r}: must lie in front of the camera (z > t_init z)"
            )


@dataclass(frozen=True)
class SimResult:
    """`history` (n, 9) with HISTORY_COLUMNS (true features, errors, commanded velocity),
    `camera_path` (n, 3) world positions, and the summary numbers (None: never reached)."""

    history: np.ndarray
    camera_path: np.ndarray
    centred_time_s: float | None
    depth_time_s: float | None
    overshoot_m: float
    peak_speed_m_s: float
    final_error_px: float
    final_depth_error_m: float

    def column(self, name: str) -> np.ndarray:
        return self.history[:, HISTORY_COLUMNS.index(name)]


def settle_time(t: np.ndarray, err: np.ndarray, tol: float) -> float | None:
    """The first time after which |err| stays <= tol to the end (None if it never settles)."""
    outside = np.flatnonzero(np.abs(err) > tol)
    if outside.size == 0:
        return float(t[0])
    if outside[-1] == len(t) - 1:
        return None
    return float(t[outside[-1] + 1])


def project(p_cam: np.ndarray, opts: ControllerOptions) -> np.ndarray:
    """Pinhole projection of a camera-frame point (3,) to pixels (2,)."""
    return np.array(
        [opts.fx * p_cam[0] / p_cam[2] + opts.cx, opts.fy * p_cam[1] / p_cam[2] + opts.cy]
    )


def simulate(opts: SimOptions | None = None, rng: np.random.Generator | None = None) -> SimResult:
    """Run the point-feature servo; R = I so camera and world axes coincide."""
    opts = SimOptions() if opts is None else opts
    ctl = opts.controller
    noisy = opts.pixel_noise_px > 0 or opts.depth_noise_m > 0
    if noisy and rng is None:
        raise ValueError("rng: a numpy.random.Generator is required when noise is set")
    dt = 1.0 / opts.rate_hz
    n = int(round(opts.duration_s * opts.rate_hz)) + 1
    fruit = np.asarray(opts.fruit, dtype=np.float64)
    t_cam = np.asarray(opts.t_init, dtype=np.float64).copy()
    rows = np.zeros((n, len(HISTORY_COLUMNS)))
    path = np.zeros((n, 3))
    for k in range(n):
        p_cam = fruit - t_cam  # R_init = I
        uv = project(p_cam, ctl)
        depth = float(p_cam[2])
        uv_meas, depth_meas = uv, depth
        if noisy:
            uv_meas = uv + rng.normal(0.0, opts.pixel_noise_px, 2)
            depth_meas = depth + float(rng.normal(0.0, opts.depth_noise_m))
        v = camera_velocity(uv_meas, depth_meas, ctl)
        err = feature_errors(uv, depth, ctl)
        rows[k] = (k * dt, uv[0], uv[1], depth, err.e_px, err.e_v2, v[0], v[1], v[2])
        path[k] = t_cam
        t_cam = t_cam + v * dt  # zero-order hold: exact for a constant velocity
    t = rows[:, 0]
    e_depth = rows[:, 5]
    e0 = e_depth[0]
    # Overshoot: how far the depth passes d_bar against the initial error's sign.
    overshoot = float(max(0.0, np.max(-np.sign(e0) * e_depth))) if e0 != 0 else 0.0
    speed = np.linalg.norm(rows[:, 6:9], axis=1)
    return SimResult(
        history=rows,
        camera_path=path,
        centred_time_s=settle_time(t, rows[:, 4], 1.0),
        depth_time_s=settle_time(t, e_depth, 0.002),
        overshoot_m=overshoot,
        peak_speed_m_s=float(speed.max()),
        final_error_px=float(rows[-1, 4]),
        final_depth_error_m=float(abs(e_depth[-1])),
    )
