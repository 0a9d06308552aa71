"""A whole sweep: its runs (grid or Optuna) into `out/runs.csv`, then the summary outputs.

    config = SweepConfig(planner="irrt", scenes=random_scenes(50), seeds=(1, 2, 3),
                         axes=parse_axes("irrt", ["gamma=0.2:1.0:5", "p_goal=0.8,0.9,0.95"]),
                         out=Path("out/sweep"))
    with Executor(workers=2) as ex:
        outcome = sweep(config, ex)

`out/sweep.json` records what the sweep is (planner, world, fixed options, scene contents);
a rerun into the same directory must be the same sweep (more scenes, seeds or grid values
are fine: their runs are new keys), so a resumed table never mixes two experiments.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from workbench.scene.model import PointScene
from workbench.sweep.engine import Counts, RowCallback, overhead_per_run_s, run_specs
from workbench.sweep.executor import Executor
from workbench.sweep.grid import Axis, settings, validate_setting
from workbench.sweep.runs import RunSpec, SceneRef
from workbench.sweep.summary import MIN_SUCCESS, OBJECTIVES, write_outputs
from workbench.sweep.table import RunTable

TABLE = "runs.csv"
MANIFEST = "sweep.json"
SEARCHES = ("grid", "optuna")


@dataclass(frozen=True, kw_only=True)
class SweepConfig:
    planner: str
    scenes: Sequence[SceneRef]
    seeds: Sequence[int]
    axes: Sequence[Axis]
    out: Path
    fixed: Mapping[str, Any] = field(default_factory=dict)
    world: str = "true"
    search: str = "grid"
    trials: int | None = None
    study: Path | None = None  # default out/study.journal
    objective: str = "time"
    min_success: float = MIN_SUCCESS
    batch: int | None = None
    sampler_seed: int = 0

    def __post_init__(self) -> None:
        if self.search not in SEARCHES:
            raise ValueError(f"--search: {self.search!r} is not one of {', '.join(SEARCHES)}")
        if self.objective not in OBJECTIVES:
            raise ValueError(f"--objective: {self.objective!r} is not one of {list(OBJECTIVES)}")
        if not self.axes:
            raise ValueError("--grid: give at least one KEY=VALUES to sweep (or search)")
        if not self.seeds or min(self.seeds) < 1:
            raise ValueError("--seeds: must be >= 1")
        if not 0.0 <= self.min_success <= 1.0:
            raise ValueError(f"--min-success: {self.min_success} must be in [0, 1]")
        if self.search == "optuna" and (self.trials is None or self.trials < 1):
            raise ValueError("--trials: --search optuna needs --trials N >= 1")
        if self.search == "grid" and any(a.continuous for a in self.axes):
            raise ValueError("--grid: a range without a count is only for --search optuna")
        if self.batch is not None and self.batch < 1:
            raise ValueError(f"--batch: {self.batch} must be >= 1")

    @property
    def points(self) -> bool:
        kinds = {isinstance(s.scene, PointScene) for s in self.scenes}
        if len(kinds) > 1:
            raise ValueError("--scenes: mixes arm and point scenes: sweep them separately")
        return kinds == {True}

    @property
    def study_path(self) -> Path:
        return self.study if self.study is not None else self.out / "study.journal"


@dataclass
class SweepOutcome:
    counts: Counts
    paths: dict[str, Path]
    trials_run: int = 0


def _scene_digest(ref: SceneRef) -> str:
    if ref.scene is None:
        return f"random_scene({ref.random_seed})"
    from workbench.scene import dumps_point_scene, dumps_scene

    scene = ref.scene
    text = dumps_point_scene(scene) if isinstance(scene, PointScene) else dumps_scene(scene)
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def manifest(config: SweepConfig) -> dict[str, Any]:
    return {
        "planner": config.planner,
        "world": config.world,
        "fixed": dict(sorted(config.fixed.items())),
        "scenes": {ref.name: _scene_digest(ref) for ref in config.scenes},
    }


def _check_manifest(config: SweepConfig) -> dict[str, Any]:
    """Write out/sweep.json, or check that the directory's sweep is this one."""
    path = config.out / MANIFEST
    mine = manifest(config)
    if path.exists():
        theirs = json.loads(path.read_text(encoding="utf-8"))
        for key in ("planner", "world", "fixed"):
            if theirs.get(key) != mine[key]:
                raise ValueError(
                    f"--out {config.out}: holds a sweep with another {key} "
                    f"({theirs.get(key)!r}, not {mine[key]!r}): use another --out"
                )
        changed = sorted(n for n, d in mine["scenes"].items() if theirs["scenes"].get(n, d) != d)
        if changed:
            raise ValueError(
                f"--out {config.out}: scene(s) {', '.join(changed)} differ from the ones "
                "this sweep ran on: use another --out"
            )
        mine["scenes"] = {**theirs["scenes"], **mine["scenes"]}
    config.out.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(mine, indent=2) + "\n", encoding="utf-8")
    return mine


def grid_specs(config: SweepConfig) -> list[RunSpec]:
    """Every (setting, scene, seed) of the grid, each setting validated first."""
    swept = [a.name for a in config.axes]
    grid = settings(config.axes, config.fixed)
    points = config.points
    for setting in grid:
        try:
            validate_setting(config.planner, setting, points=points)
        except ValueError as exc:
            shown = {k: setting[k] for k in swept}
            raise ValueError(f"--grid setting {shown}: {exc}") from None
    return [
        RunSpec(config.planner, setting, scene, seed, world=config.world, swept=swept)
        for setting in grid
        for scene in config.scenes
        for seed in config.seeds
    ]


def sweep(
    config: SweepConfig,
    executor: Executor,
    *,
    progress: bool | None = None,
    on_row: RowCallback | None = None,
    on_trial=None,
) -> SweepOutcome:
    """Run the sweep (skipping runs already in the table) and write its outputs."""
    swept = [a.name for a in config.axes]
    specs = grid_specs(config) if config.search == "grid" else []  # validate before writing
    for axis in config.axes:  # a range's ends must be valid options (gamma=0.5:2 is not)
        for end in (axis.low, axis.high) if axis.continuous else ():
            try:
                validate_setting(config.planner, {**config.fixed, axis.name: end})
            except ValueError as exc:
                raise ValueError(f"--grid {axis.name}: {exc}") from None
    _check_manifest(config)
    table = RunTable(config.out / TABLE, swept)
    counts = Counts()
    trials_run = 0
    records = None
    if config.search == "grid":
        counts = run_specs(
            specs, table, executor, batch=config.batch, progress=progress, on_row=on_row
        )
    else:
        from workbench.sweep import search

        identity = {
            "planner": config.planner,
            "axes": [[a.name, list(a.values), a.low, a.high] for a in config.axes],
            "fixed": dict(sorted(config.fixed.items())),
            "objective": config.objective,
            "min_success": config.min_success,
        }
        study = search.open_study(config.study_path, identity, seed=config.sampler_seed)
        trials_run, counts = search.search(
            study,
            config.axes,
            config.fixed,
            planner=config.planner,
            world=config.world,
            scenes=config.scenes,
            seeds=config.seeds,
            table=table,
            executor=executor,
            trials=config.trials,
            objective=config.objective,
            min_success=config.min_success,
            points=config.points,
            batch=config.batch,
            progress=progress,
            on_row=on_row,
            on_trial=on_trial,
        )
        records = search.trial_records(study)
    params = {
        "planner": config.planner,
        "world": config.world,
        "scenes": len(config.scenes),
        "seeds": len(config.seeds),
        "search": config.search,
        "grid": {a.name: list(a.values) or [a.low, a.high] for a in config.axes},
        "fixed": dict(config.fixed),
        "trials": config.trials,
        "study": str(config.study_path) if config.search == "optuna" else None,
        "objective": config.objective,
        "min_success": config.min_success,
        "executor": executor.describe(),
        "table": TABLE,
    }
    workers = executor.worker_count()
    overhead = overhead_per_run_s(counts, workers)
    execution = {
        "workers": workers,
        "runs_written": counts.written,
        "runs_skipped": counts.skipped,
        "elapsed_s": counts.elapsed_s,
        "run_time_s": counts.run_time_s,
        "overhead_per_run_ms": None if overhead is None else 1e3 * overhead,
    }
    rows = table.rows()
    if config.search == "grid":  # this grid's settings (the directory may hold more)
        wanted = {spec.key.setting for spec in specs}
        rows = [r for r in rows if r["setting"] in wanted]
    paths = write_outputs(
        config.out,
        rows,
        params=params,
        swept=swept,
        plot=config.search == "grid",
        objective=config.objective,
        min_success=config.min_success,
        trials=records,
        execution=execution,
    )
    paths["table"] = table.path
    return SweepOutcome(counts=counts, paths=paths, trials_run=trials_run)
