"""Planning in the 2-D/3-D point spaces of the paper's Table 1 (`vsirrt-points/1` scenes).

The same planners and path optimisation as for the arm; paths are lists of points and costs
are Euclidean lengths in the file's units.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench import planners
from workbench.planners.options import check_seed
from workbench.scene.model import PointScene
from workbench.smoothing import SmoothingOptions, euclidean_length, smooth_path
from workbench.world.points import PointWorld

RESULT_FORMAT = "vsirrt-result/1"
# Point-space defaults, as fractions of the environment's smallest side so that they hold in
# any units: the step is 5 % (5 mm in the paper's 100 mm square) and edges are checked every
# 0.5 % (0.5 mm there).
STEP_FRACTION = 0.05
RESOLUTION_FRACTION = 0.005
# [decision, issue 12] Edge checks are exact; `resolution` is the spacing at which the
# smoothing samples its B-spline. Below MIN_RESOLUTION_FRACTION of the smallest side it would
# ask for millions of samples per path (a hang), so it is refused.
MIN_RESOLUTION_FRACTION = 1e-4


def point_defaults(scene: PointScene) -> dict[str, float]:
    side = min(hi - lo for lo, hi in scene.bounds)
    return {"step": STEP_FRACTION * side, "resolution": RESOLUTION_FRACTION * side}


@dataclass(frozen=True, kw_only=True)
class PointPlanResult:
    status: str
    planner: str
    seed: int
    params: dict[str, Any]
    start: np.ndarray
    goal: np.ndarray
    path: np.ndarray
    shortcut_path: np.ndarray
    smoothed_path: np.ndarray
    stats: dict[str, Any]
    raw: planners.PlanResult
    world: PointWorld

    @property
    def success(self) -> bool:
        return self.status == "success"

    def to_json(self) -> dict[str, Any]:
        return {
            "format": RESULT_FORMAT,
            "status": self.status,
            "planner": self.planner,
            "seed": self.seed,
            "params": self.params,
            "start": self.start.tolist(),
            "goal": self.goal.tolist(),
            "path": self.path.tolist(),
            "shortcut_path": self.shortcut_path.tolist(),
            "smoothed_path": self.smoothed_path.tolist(),
            "stats": self.stats,
        }

    def to_json_text(self) -> str:
        return json.dumps(self.to_json(), indent=1) + "\n"


def plan_points(
    scene: PointScene,
    planner: str = "irrt",
    seed: int = 1,
    *,
    callback=None,
    callback_every: int = 50,
    **params: Any,
) -> PointPlanResult:
    """Plan from the scene's start to its goal, then shorten and smooth.

    params: planner options (`step` defaults to 5 % of the smallest side), smoothing switches
    (`shortcut`, `bspline`, `max_repairs`) and `resolution` (edge check spacing, file units).
    """
    check_seed(seed)
    params = {**point_defaults(scene), **params}
    resolution = params.pop("resolution")
    side = min(hi - lo for lo, hi in scene.bounds)
    smallest = MIN_RESOLUTION_FRACTION * side
    if not (isinstance(resolution, int | float) and smallest <= resolution < float("inf")):
        raise ValueError(
            f"option resolution={resolution!r} is out of range: allowed [{smallest:g}, inf) "
            f"({MIN_RESOLUTION_FRACTION:g} of the smallest side, {side:g} {scene.units})"
        )
    resolution = float(resolution)
    smoothing_kw = {
        k: params.pop(k)
        for k in ("shortcut", "shortcut_direct", "bspline", "max_repairs")
        if k in params
    }
    options = planners.make_options(planner, **params)
    smoothing = SmoothingOptions(**smoothing_kw)
    world = PointWorld.from_scene(scene, resolution=resolution)
    start = np.asarray(scene.start, dtype=float)
    goal = np.asarray(scene.goal, dtype=float)
    rng = np.random.default_rng(seed)
    raw = planners.PLANNERS[planner](options).plan(
        world.space, world, start, goal, rng, callback=callback, callback_every=callback_every
    )
    stats: dict[str, Any] = {
        "planning_time_s": raw.stats.planning_time_s,
        "iterations": raw.stats.iterations,
        "samples": raw.stats.samples,
        "tree_nodes": raw.stats.tree_nodes,
        "collision_checks": world.state_checks + world.motion_checks,
        "collided_samples": raw.stats.colliding_samples,
        "density_rejected": raw.stats.density_rejected,
        "units": scene.units,
    }
    empty = np.zeros((0, scene.dim))
    shortcut = smoothed = empty
    if raw.success:
        out = smooth_path(raw.path, world, resolution=resolution, options=smoothing)
        shortcut, smoothed = out.shortcut_path, out.smoothed_path
        stats.update(
            smoothing_time_s=out.time_s,
            raw_path_cost=euclidean_length(raw.path),
            shortcut_path_cost=euclidean_length(shortcut),
            path_cost=euclidean_length(smoothed),
            smoothing_fell_back=out.fell_back,
        )
    echo = {k: v for k, v in params.items()}
    echo["resolution"] = resolution
    return PointPlanResult(
        status=raw.status.value,
        planner=planner,
        seed=seed,
        params=echo,
        start=start,
        goal=goal,
        path=raw.path if raw.success else empty,
        shortcut_path=shortcut,
        smoothed_path=smoothed,
        stats=stats,
        raw=raw,
        world=world,
    )
