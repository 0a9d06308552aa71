"""Path optimisation (algorithm.md section 3): greedy shortcut, clamped cubic B-spline with
dense validation and bounded repair, and time parameterisation.

    out = smooth_path(result.path, world, resolution=world.resolution)
    out.smoothed_path  # (m, d), every row and segment checked against `world`
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from workbench.planners.space import ValidityChecker, first_invalid_motion
from workbench.smoothing.bspline import (
    NORMS,
    BSplineResult,
    bspline_curve,
    clamped_knots,
    densify_polyline,
    smooth_bspline,
)
from workbench.smoothing.cost import euclidean_length, joint_path_cost
from workbench.smoothing.shortcut import greedy_shortcut
from workbench.smoothing.timing import (
    UR3_VELOCITY_LIMITS,
    TimingOptions,
    Trajectory,
    time_parameterise,
)


@dataclass(frozen=True, kw_only=True)
class SmoothingOptions:
    """shortcut / bspline: switch the two stages (interfaces spec `--param shortcut=false`);
    shortcut_direct: before the greedy shortcut, try the straight start -> goal motion; when it
    is free the shortened path is that one segment (and the smoothed path the segment sampled
    at the resolution, no curve to check). A round-2 feature: the greedy alone may stop short
    of the goal although the straight motion is free (false: the paper's greedy only);
    max_repairs: B-spline repair rounds before the fall-back to the shortcut polyline;
    resolution: sample spacing of the curve (None = the checker's `resolution`);
    norm: the norm of that spacing, `max` (largest joint change, as the arm's edge check
    discretises) or `euclidean`; None = the checker's `resolution_norm`, else `euclidean`."""

    shortcut: bool = True
    shortcut_direct: bool = True
    bspline: bool = True
    max_repairs: int = 8
    resolution: float | None = None
    norm: str | None = None

    def __post_init__(self) -> None:
        for name in ("shortcut", "shortcut_direct", "bspline"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"option {name}={getattr(self, name)!r}: allowed true/false")
        if not (isinstance(self.max_repairs, int) and self.max_repairs >= 0):
            raise ValueError(
                f"option max_repairs={self.max_repairs!r} is out of range: allowed integers >= 0"
            )
        if self.resolution is not None and not (
            math.isfinite(self.resolution) and self.resolution > 0
        ):
            raise ValueError(
                f"option resolution={self.resolution!r} is out of range: allowed (0, inf)"
            )
        if self.norm is not None and self.norm not in NORMS:
            raise ValueError(f"option norm={self.norm!r}: allowed {', '.join(NORMS)} or None")


@dataclass(frozen=True, kw_only=True)
class SmoothingResult:
    """raw_path (n, d), shortcut_path (m, d), smoothed_path (k, d) (dense; equals the
    densified shortcut polyline when fell_back or when the B-spline stage is off).
    motion_checks: checker queries, the shortcut's edges plus the curve's sample states;
    path_checked: the B-spline's curve was accepted whole by the checker's `is_path_valid`."""

    raw_path: np.ndarray
    shortcut_path: np.ndarray
    smoothed_path: np.ndarray
    fell_back: bool
    repairs: int
    motion_checks: int
    time_s: float
    path_checked: bool = False

    def costs(self, metric: str = "joint") -> tuple[float, float, float]:
        """(raw, shortcut, smoothed) cost: `joint` = summed |dq| (rad), `euclidean` = length."""
        fn = joint_path_cost if metric == "joint" else euclidean_length
        return fn(self.raw_path), fn(self.shortcut_path), fn(self.smoothed_path)


def smooth_path(
    path: np.ndarray,
    checker: ValidityChecker,
    *,
    resolution: float | None = None,
    options: SmoothingOptions | None = None,
) -> SmoothingResult:
    """Shortcut then smooth a collision-free path (n, d) from a planner."""
    o = SmoothingOptions() if options is None else options
    res = resolution if resolution is not None else o.resolution
    if res is None:
        res = getattr(checker, "resolution", None)
    if res is None:
        raise ValueError("resolution: give one, or use a checker with a `resolution` attribute")
    norm = o.norm or getattr(checker, "resolution_norm", None) or "euclidean"
    t0 = time.perf_counter()
    raw = np.asarray(path, dtype=np.float64)
    counter = [0]

    def first_invalid(origin: np.ndarray, targets: np.ndarray) -> int:
        k = first_invalid_motion(checker, origin, targets)
        counter[0] += min(k + 1, targets.shape[0])  # motions checked, as one by one
        return k

    if not o.shortcut:
        short = raw.copy()
    elif o.shortcut_direct and raw.shape[0] > 2 and first_invalid(raw[0], raw[-1:]) == 1:
        short = raw[[0, -1]].copy()  # the straight motion is free: one segment
    else:
        short = greedy_shortcut(raw, first_invalid=first_invalid)
    if o.bspline:
        bs = smooth_bspline(short, checker, resolution=res, max_repairs=o.max_repairs, norm=norm)
        smoothed, fell_back, repairs = bs.path, bs.fell_back, bs.repairs
        counter[0] += bs.state_checks
        path_checked = bs.path_checked
    else:
        smoothed, fell_back, repairs = densify_polyline(short, res, norm), False, 0
        path_checked = False
    return SmoothingResult(
        raw_path=raw.copy(),
        shortcut_path=short,
        smoothed_path=smoothed,
        fell_back=fell_back,
        repairs=repairs,
        motion_checks=counter[0],
        time_s=time.perf_counter() - t0,
        path_checked=path_checked,
    )


__all__ = [
    "BSplineResult",
    "SmoothingOptions",
    "SmoothingResult",
    "TimingOptions",
    "Trajectory",
    "UR3_VELOCITY_LIMITS",
    "bspline_curve",
    "clamped_knots",
    "densify_polyline",
    "euclidean_length",
    "greedy_shortcut",
    "joint_path_cost",
    "smooth_bspline",
    "smooth_path",
    "time_parameterise",
]
