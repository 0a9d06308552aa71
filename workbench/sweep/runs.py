"""One sweep run: a setting on a scene with a seed -> one table row (through the API only).

`run_one` is what the executor ships to the workers: it plans through `workbench.api.plan`
(arm scenes) or `workbench.points_api.plan_points` (point scenes) and turns the result into a
row. A run that raises becomes a row with status `error` and the error's text, so one bad
setting never aborts a sweep.
"""

from __future__ import annotations

import functools
import os
import time
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from workbench.scene.model import PointScene, Scene
from workbench.sweep.table import PARAM_PREFIX, RunKey, run_seed, setting_key

SCENE_SUFFIXES = (".json", ".yaml", ".yml")
ERROR = "error"  # the status of a run that raised


@dataclass(frozen=True)
class SceneRef:
    """A scene of the sweep: loaded from a file (`scene`), or `random_scene(random_seed)`
    built where the run goes (a seed is cheaper to ship than a scene)."""

    name: str
    scene: Scene | PointScene | None = field(default=None, repr=False)
    random_seed: int | None = None

    def load(self) -> Scene | PointScene:
        if self.scene is not None:
            return self.scene
        return _random_scene(self.random_seed)


@functools.lru_cache(maxsize=64)
def _random_scene(seed: int) -> Scene:
    from workbench.scene import random_scene

    return random_scene(seed)


def random_scenes(n: int, first: int = 0) -> list[SceneRef]:
    """`random_scene(first) .. random_scene(first + n - 1)`, named `random-<seed>`."""
    if n < 1:
        raise ValueError(f"--random: {n} must be >= 1")
    return [SceneRef(f"random-{s}", random_seed=s) for s in range(first, first + n)]


def scenes_from(path: str | os.PathLike) -> list[SceneRef]:
    """Every scene file in a directory (sorted by name), or one file; named by file name.
    A file that does not load raises ValueError naming it (before any run starts)."""
    from workbench.scene import load_any

    root = Path(path)
    if root.is_dir():
        files = sorted(p for p in root.iterdir() if p.suffix in SCENE_SUFFIXES)
        if not files:
            raise ValueError(f"--scenes {path}: no scene files (*.json, *.yaml) in it")
    elif root.is_file():
        files = [root]
    else:
        raise ValueError(f"--scenes {path}: no such file or directory")
    return [SceneRef(p.name, scene=load_any(p)) for p in files]


@dataclass(frozen=True)
class RunSpec:
    """Everything a run needs; `params` are typed planner/endpoint/smoothing options, the
    setting itself (`setting_key(params)` is the key's first part)."""

    planner: str
    params: Mapping[str, Any]
    scene: SceneRef
    seed: int  # 1..K
    world: str = "true"
    swept: Sequence[str] = ()  # the parameters that vary, echoed as their own columns

    @property
    def key(self) -> RunKey:
        return RunKey(setting_key(self.params), self.scene.name, self.seed)


def run_one(spec: RunSpec) -> dict[str, Any]:
    """Plan one run and return its table row (see `workbench.sweep.table.COLUMNS`)."""
    key = spec.key
    seed = run_seed(key.scene, key.seed)
    row: dict[str, Any] = {
        "setting": key.setting,
        "scene": key.scene,
        "seed": key.seed,
        "run_seed": seed,
        "planner": spec.planner,
    }
    row.update({PARAM_PREFIX + name: spec.params.get(name) for name in spec.swept})
    t0 = time.perf_counter()
    try:
        scene = spec.scene.load()
        if isinstance(scene, PointScene):
            from workbench.points_api import plan_points

            result = plan_points(scene, planner=spec.planner, seed=seed, **spec.params)
        else:
            from workbench.api import plan

            result = plan(scene, planner=spec.planner, seed=seed, world=spec.world, **spec.params)
    except Exception as exc:  # noqa: BLE001 - recorded in the row, the sweep goes on
        row.update(status=ERROR, success=False, error=f"{type(exc).__name__}: {exc}")
        row["wall_time_s"] = time.perf_counter() - t0
        return row
    s = result.stats
    plan_time = s.get("planning_time_s")
    smoothing_time = s.get("smoothing_time_s") if result.success else None
    row.update(
        status=result.status,
        success=result.success,
        plan_time_s=plan_time,
        smoothing_time_s=smoothing_time,
        total_time_s=None if smoothing_time is None else plan_time + smoothing_time,
        iterations=s.get("iterations"),
        samples=s.get("samples"),
        tree_nodes=s.get("tree_nodes"),
        collision_checks=s.get("collision_checks"),
        raw_cost=s.get("raw_path_cost_rad", s.get("raw_path_cost")),
        cost=s.get("path_cost_rad", s.get("path_cost")),
        endpoint_tries=s.get("endpoint_tries"),
        wall_time_s=time.perf_counter() - t0,
    )
    return row
