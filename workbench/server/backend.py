"""The server's one door to the planning stack: a run on an arm scene (through
`workbench.api.plan`) or on a point scene (planner + `PointWorld` + greedy shortcut), with the
same outcome record either way, so the view draws both alike.
"""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from workbench import api, planners
from workbench.endpoint import EndpointOptions
from workbench.scene.model import PointScene, Scene
from workbench.smoothing import SmoothingOptions, TimingOptions


@dataclass(kw_only=True)
class Outcome:
    """One finished run. Paths are (n, d) (empty unless success); tree is the planner's tree
    (None when the run never reached the planner, e.g. an unreachable fruit)."""

    status: str
    planner: str
    seed: int
    params: dict[str, Any]
    start: np.ndarray
    goal: np.ndarray | None
    path: np.ndarray
    shortcut_path: np.ndarray
    smoothed_path: np.ndarray
    stats: dict[str, Any]
    tree: planners.Tree | None
    oMcam_end: np.ndarray | None = None
    shell: tuple[np.ndarray, float, float] | None = None  # (centre (3,), R_min, R_max)
    result: Any = None  # workbench.api.PlanResult for arm scenes
    colliding_links: list[tuple[str, str]] = field(default_factory=list)
    world: str = "true"
    trajectory: np.ndarray | None = None  # (k, 7): t, q after time parameterisation (arm)
    cost_unit: str = "rad"  # path costs: rad for the arm, the scene's units for point scenes

    @property
    def success(self) -> bool:
        return self.status == "success"

    def to_json(self) -> dict[str, Any]:
        """The result document, with the planner's `tree` (null when the planner never ran)."""
        doc = self._result_json()
        doc["tree"] = None if self.tree is None else self.tree.to_json()
        return doc

    def trajectory_files(self, stem: str) -> list[tuple[str, bytes]]:
        """The timed trajectory as `<stem>-trajectory.csv` and `.json` (arm runs that succeeded;
        none otherwise), in `workbench.trajectory_export`'s formats."""
        res = self.result
        if not self.success or res is None or res.trajectory is None or res.velocities is None:
            return []
        from workbench import trajectory_export

        points = trajectory_export.TimedPoints.from_rows(res.trajectory, res.velocities)
        names = (f"{stem}-trajectory.csv", f"{stem}-trajectory.json")
        return [(n, trajectory_export.file_text(n, points).encode()) for n in names]

    def _result_json(self) -> dict[str, Any]:
        if self.result is not None:
            return self.result.to_json()

        def rows(a):
            return [] if a is None else np.asarray(a, float).tolist()

        return {
            "format": "vsirrt-result/1",
            "status": self.status,
            "planner": self.planner,
            "seed": self.seed,
            "params": self.params,
            "start": rows(self.start),
            "goal": rows(self.goal),
            "path": rows(self.path),
            "shortcut_path": rows(self.shortcut_path),
            "smoothed_path": rows(self.smoothed_path),
            "stats": self.stats,
        }

    def to_csv(self) -> str:
        """The three paths as rows `stage, index, x_0 .. x_{d-1}`."""
        out = io.StringIO()
        w = csv.writer(out)
        d = len(self.start)
        w.writerow(["stage", "index", *[f"x{i}" for i in range(d)]])
        for stage, p in (
            ("raw", self.path),
            ("shortcut", self.shortcut_path),
            ("smoothed", self.smoothed_path),
        ):
            for i, row in enumerate(np.asarray(p, float).reshape(-1, d)):
                w.writerow([stage, i, *(f"{v:.6f}" for v in row)])
        return out.getvalue()

    def stats_groups(self) -> list[tuple[str, dict[str, Any]]]:
        """The run's statistics for the page, grouped (run, time, search, path, checks), every
        time and cost with its unit in the label; keys a run lacks are left out."""
        s, u = self.stats, self.cost_unit

        def pick(pairs, scale: dict[str, float] | None = None) -> dict[str, Any]:
            out = {}
            for key, label in pairs:
                if key in s:
                    v = s[key]
                    if scale and key in scale and isinstance(v, int | float):
                        v = float(v) * scale[key]
                    out[label] = v
            return out

        ms = {"planning_time_s": 1e3, "smoothing_time_s": 1e3}
        groups = [
            ("run", {"status": self.status, "planner": self.planner, "seed": self.seed}),
            (
                "time",
                pick(
                    (("planning_time_s", "planning (ms)"), ("smoothing_time_s", "smoothing (ms)")),
                    ms,
                ),
            ),
            (
                "search",
                pick(
                    (
                        ("iterations", "iterations"),
                        ("samples", "samples"),
                        ("tree_nodes", "tree nodes"),
                        ("collision_checks", "collision checks"),
                        ("collided_samples", "colliding samples"),
                        ("density_rejected", "density rejected"),
                        ("endpoint_tries", "X_end candidates tried"),
                    )
                ),
            ),
            (
                "path",
                {
                    **({"raw nodes": len(self.path)} if len(self.path) else {}),
                    **pick((("raw_path_cost_rad", f"raw cost ({u})"),)),
                    **({"shortcut nodes": len(self.shortcut_path)} if len(self.path) else {}),
                    **pick(
                        (
                            ("shortcut_path_cost_rad", f"shortcut cost ({u})"),
                            ("path_cost_rad", f"smoothed cost ({u})"),
                            ("smoothing_fell_back", "B-spline fell back"),
                        )
                    ),
                },
            ),
            (
                "checks",
                pick(
                    (
                        ("checker", "collision checker"),
                        ("true_world_valid", "valid in the true scene"),
                    )
                ),
            ),
        ]
        contact = s.get("true_world_contact")
        if isinstance(contact, dict):
            groups[-1][1]["first true contact"] = (
                f"{contact.get('link')} / {contact.get('obstacle')} at t = "
                f"{float(contact.get('t', float('nan'))):.2f}"
            )
        return [(name, rows) for name, rows in groups if rows]

    def stats_rows(self) -> dict[str, Any]:
        """`stats_groups` flattened (the A/B table's rows)."""
        return {k: v for _name, rows in self.stats_groups() for k, v in rows.items()}


def validate_params(planner: str, params: dict[str, Any]) -> None:
    """Raise ValueError (naming the option, its value and the allowed range) for bad options
    of any group (`workbench.api.split_params`), before any work starts."""
    planner_kw, endpoint_kw, smoothing_kw, timing_kw, _ = api.split_params(params)
    planners.make_options(planner, **planner_kw)
    EndpointOptions(**endpoint_kw)
    SmoothingOptions(**smoothing_kw)
    TimingOptions(**timing_kw)


def point_step(ps: PointScene) -> float:
    """A steering range suited to the point scene's size (1/40 of the largest extent)."""
    return float(max(b[1] - b[0] for b in ps.bounds)) / 40.0


def run_plan(
    scene: Scene | PointScene,
    *,
    planner: str,
    seed: int,
    world: str,
    params: dict[str, Any],
    callback: Callable[[planners.Progress], Any] | None = None,
    callback_every: int = 50,
) -> Outcome:
    if isinstance(scene, PointScene):
        return _run_points(scene, planner, seed, params, callback, callback_every)
    res = api.plan(
        scene,
        planner=planner,
        seed=seed,
        world=world,
        callback=callback,
        callback_every=callback_every,
        **params,
    )
    ep = res.endpoint
    colliding: list[tuple[str, str]] = []
    if res.status == "start_in_collision" and res.world is not None:
        colliding = res.world.colliding_links(res.start)
    elif res.status == "goal_in_collision" and res.world is not None and res.goal is not None:
        colliding = res.world.colliding_links(res.goal)
    colliding = list(dict.fromkeys(colliding))  # one entry per (link, obstacle)
    return Outcome(
        status=res.status,
        planner=planner,
        seed=seed,
        params=dict(params),
        start=np.asarray(res.start, float),
        goal=None if res.goal is None else np.asarray(res.goal, float),
        path=res.path,
        shortcut_path=res.shortcut_path,
        smoothed_path=res.smoothed_path,
        stats=dict(res.stats),
        tree=None if res.raw is None else res.raw.tree,
        oMcam_end=None if ep is None else ep.oMcam,
        shell=None if ep is None else (np.asarray(ep.center, float), ep.r_min, ep.r_max),
        result=res,
        colliding_links=colliding,
        world=world,
        trajectory=res.trajectory,
    )


def _run_points(ps, planner, seed, params, callback, callback_every) -> Outcome:
    from workbench.points_api import plan_points

    planner_opts, _endpoint, smoothing, _timing, _pipeline = api.split_params(params)
    extent = float(max(b[1] - b[0] for b in ps.bounds))
    # Point scenes are compared on raw and shortcut lengths (paper Table 1): the page skips
    # the B-spline stage there, and checks edges at most every 0.5 units.
    res = plan_points(
        ps,
        planner,
        seed,
        callback=callback,
        callback_every=callback_every,
        resolution=min(0.5, extent / 400),
        shortcut=smoothing.get("shortcut", True),
        bspline=False,
        **planner_opts,
    )
    stats = {k: v for k, v in res.stats.items() if k not in ("units", "smoothing_time_s")}
    if res.success:  # the page's stats panel reads the arm's key names
        stats.update(
            raw_path_cost_rad=stats.pop("raw_path_cost"),
            shortcut_path_cost_rad=stats.pop("shortcut_path_cost"),
            path_cost_rad=stats.pop("path_cost"),
        )
    return Outcome(
        status=res.status,
        planner=planner,
        seed=seed,
        params=dict(params),
        start=res.start,
        goal=res.goal,
        path=res.path,
        shortcut_path=res.shortcut_path,
        smoothed_path=res.shortcut_path,
        stats=stats,
        tree=res.raw.tree,
        cost_unit=ps.units,
    )


def perceived_points(scene: Scene, seed: int) -> np.ndarray:
    """(n, 3) the world point cloud the camera sees at the start configuration, exactly as
    `api.plan(..., world="perceived", seed=seed)` builds its octree from it: the plan's
    generator is fresh from the seed and perception is the first thing that draws from it."""
    from workbench.api import make_robot
    from workbench.perceive import perceive_points

    return perceive_points(
        scene,
        make_robot(scene),
        np.asarray(scene.robot.start, float),
        np.random.default_rng(seed),
    )


def octree_voxels(points: np.ndarray, voxel: float = 0.02) -> np.ndarray:
    """(m, 4) occupied leaves of the coal OcTree the perceived world is built from (the same
    `coal.makeOctree` call as `workbench.world.shapes.octree_obstacle`): centre x, y, z, edge."""
    import coal

    pts = np.ascontiguousarray(np.asarray(points, float).reshape(-1, 3))
    if len(pts) == 0:
        return np.zeros((0, 4))
    boxes = np.asarray(coal.makeOctree(pts, float(voxel)).toBoxes(), float).reshape(-1, 6)
    return boxes[:, :4]


def finite(x: float) -> float:
    return x if isinstance(x, int | float) and math.isfinite(x) else float("nan")
