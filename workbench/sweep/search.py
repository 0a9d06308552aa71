"""`--search optuna`: Optuna proposes settings, each evaluated on every scene x seed.

The study lives on disk (`--study FILE`: a journal file, or SQLite for `*.db` / `*.sqlite`),
so a stopped search resumes where it stopped and a second process (or machine, on a shared
file system) pointing at the same file joins it. `trials` is the study's total: the search
runs until that many trials are finished, counting those of earlier or other processes.

The objective is constrained, not penalised (`workbench.sweep.summary`): the trial's value is
the objective (median planning + smoothing time by default), and the constraint
`min_success - success rate <= 0` is the trial's Optuna constraint (`Trial.set_constraint`),
with which the TPE sampler ranks a feasible trial above any infeasible one. A trial
interrupted by the user is told FAIL and its setting queued again, so the next process
evaluates it first (its finished runs are in the run table and are not run twice).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from workbench.sweep.engine import Counts, RowCallback, run_specs
from workbench.sweep.executor import Executor
from workbench.sweep.grid import Axis, validate_setting
from workbench.sweep.runs import RunSpec, SceneRef
from workbench.sweep.summary import MIN_SUCCESS, objective_value, summarise_setting
from workbench.sweep.table import RunTable, setting_key

log = logging.getLogger(__name__)

STUDY_NAME = "workbench-sweep"
SQLITE_SUFFIXES = (".db", ".sqlite", ".sqlite3")
CONSTRAINT = "success"  # the trial's constraint: min_success - success rate <= 0
COUNTED = ("COMPLETE", "PRUNED")  # states that count towards `trials`

TrialCallback = Callable[[Mapping[str, Any]], None]


def storage(path: str | Path) -> Any:
    """The study's storage: SQLite for *.db/*.sqlite, else an Optuna journal file."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    if p.suffix in SQLITE_SUFFIXES:
        return f"sqlite:///{p.resolve()}"
    from optuna.storages.journal import JournalFileBackend, JournalStorage

    return JournalStorage(JournalFileBackend(str(p)))


def open_study(path: str | Path, identity: Mapping[str, Any], seed: int = 0) -> Any:
    """Create or load the study; refuse one made for another sweep (planner, axes, scenes).

    The sampler's seed mixes `seed` with the trials already in the study: a resumed search
    must not replay the random start-up proposals of the run it resumes."""
    import numpy as np
    import optuna

    study = optuna.create_study(
        study_name=STUDY_NAME, storage=storage(path), direction="minimize", load_if_exists=True
    )
    n = len(study.get_trials(deepcopy=False))
    mixed = int(np.random.SeedSequence([seed, n]).generate_state(1)[0])
    study.sampler = optuna.samplers.TPESampler(seed=mixed)
    stored = study.user_attrs.get("sweep")
    if stored is None:
        study.set_user_attr("sweep", dict(identity))
    elif stored != dict(identity):
        differ = sorted(k for k in {*stored, *identity} if stored.get(k) != identity.get(k))
        raise ValueError(
            f"--study {path}: this study belongs to another sweep ({', '.join(differ)} "
            "differ): use another --study file"
        )
    return study


def _suggest(trial: Any, axis: Axis) -> Any:
    if not axis.continuous:
        return trial.suggest_categorical(axis.name, list(axis.values))
    if isinstance(axis.low, int) and isinstance(axis.high, int):
        return trial.suggest_int(axis.name, axis.low, axis.high)
    return trial.suggest_float(axis.name, float(axis.low), float(axis.high))


def finished_trials(study: Any) -> int:
    return sum(1 for t in study.get_trials(deepcopy=False) if t.state.name in COUNTED)


def search(
    study: Any,
    axes: Sequence[Axis],
    fixed: Mapping[str, Any],
    *,
    planner: str,
    world: str,
    scenes: Sequence[SceneRef],
    seeds: Sequence[int],
    table: RunTable,
    executor: Executor,
    trials: int,
    objective: str = "time",
    min_success: float = MIN_SUCCESS,
    points: bool = False,
    batch: int | None = None,
    progress: bool | None = None,
    on_row: RowCallback | None = None,
    on_trial: TrialCallback | None = None,
) -> tuple[int, Counts]:
    """Ask, evaluate and tell trials until the study has `trials` finished (complete or
    pruned); returns the number this call finished and what its runs did. A setting the
    options refuse (e.g. P_min > P_max) is told PRUNED, the reason in its `invalid` attribute."""
    import optuna

    swept = [a.name for a in axes]
    done_here = 0
    total = Counts()
    while finished_trials(study) < trials:
        trial = study.ask()
        params = {**fixed, **{a.name: _suggest(trial, a) for a in axes}}
        try:
            validate_setting(planner, params, points=points)
        except ValueError as exc:
            trial.set_user_attr("invalid", str(exc))
            study.tell(trial, state=optuna.trial.TrialState.PRUNED)
            done_here += 1
            continue
        specs = [
            RunSpec(planner, params, scene, seed, world=world, swept=swept)
            for scene in scenes
            for seed in seeds
        ]
        try:
            counts = run_specs(
                specs,
                table,
                executor,
                batch=batch,
                label=f"trial {trial.number}",
                progress=progress,
                on_row=on_row,
            )
        except (Exception, KeyboardInterrupt):
            # Interrupted (Ctrl-C, a stop): requeue the setting, so the next process
            # evaluates it first; its finished runs are kept in the table.
            study.enqueue_trial(trial.params, skip_if_exists=False)
            study.tell(trial, state=optuna.trial.TrialState.FAIL)
            raise
        for name in vars(total):
            setattr(total, name, getattr(total, name) + getattr(counts, name))
        key = setting_key(params)
        rows = [r for r in table.rows() if r["setting"] == key]
        summary = summarise_setting(rows)
        value = objective_value(summary, objective)
        trial.set_constraint(CONSTRAINT, min_success - summary["success_rate"])
        trial.set_user_attr("success_rate", summary["success_rate"])
        trial.set_user_attr("setting", key)
        study.tell(trial, value)
        done_here += 1
        if on_trial is not None:
            on_trial(
                {"number": trial.number, "params": dict(trial.params), "value": value, **summary}
            )
    return done_here, total


def trial_records(study: Any) -> list[dict[str, Any]]:
    """Every trial of the study: number, state, params, value, success rate, feasibility."""
    out = []
    for t in study.get_trials(deepcopy=False):
        value = t.value if t.value is not None and math.isfinite(t.value) else None
        constraint = t.constraints.get(CONSTRAINT)
        out.append(
            {
                "number": t.number,
                "state": t.state.name,
                "params": dict(t.params),
                "value": value,
                "success_rate": t.user_attrs.get("success_rate"),
                "feasible": None if constraint is None else constraint <= 0,
                "invalid": t.user_attrs.get("invalid"),
            }
        )
    return out
