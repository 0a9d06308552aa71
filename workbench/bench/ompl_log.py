"""Benchmark runs in OMPL's benchmark log format: `ompl.log` beside `results.json`.

OMPL's `Benchmark::saveResultsToStream` writes this format and OMPL's own
`ompl_benchmark_statistics.py` (it ships in the ompl wheel) reads it into the SQLite database
that Planner Arena plots, so `bench planning` and `bench peers` write it too (interfaces.md,
"Added in round 2"):

    vsirrt-workbench version 0.1.0          library and version (OMPL writes "OMPL version ...")
    Experiment bench-planning               the name: one word (the reader keeps the last one)
    0 experiment properties
    Running on <hostname>
    Starting at <ISO date>
    <<<|  setup (our benchmark's parameters)  |>>>
    <<<|  CPU information                     |>>>
    <seed> is the random seed
    <t> seconds per run                     0: no time limit (ours stop on iteration budgets)
    0 MB per run                            no memory limit
    <n> runs per planner
    <T> seconds spent to collect the data
    1 enum type
    status|Unknown status|Invalid start|...  OMPL's PlannerStatus names, in its order
    <k> planners
    then per planner: its name, "<c> common properties" with "name = value" lines, "<p>
    properties for each run" with "name TYPE" lines, "<r> runs" with one line of
    "value; value; ...; " per run (empty: no value), and a "." line.

Per run (OMPL's names where OMPL has the quantity, in OMPL's sorted order): `time REAL`
(planning time, s), `solved BOOLEAN`, `status ENUM`, `solution length REAL` (the raw path's
joint-path cost, rad: our cost metric, paper Table 2), `simplification time REAL` (our shortcut +
B-spline, or OMPL's simplifier, s), `simplified solution length REAL` (final path cost, rad),
`graph states INTEGER` (tree nodes), `collision checks INTEGER` (state checks, the counter of
every row), `correct solution BOOLEAN` (the independent all-pairs recheck), `samples INTEGER`,
`workbench status STRING` (our own status string) and, when the records carry it,
`checker STRING`. A run that did not succeed has no time, length or counts in our records, so
those fields are empty (NULL in the database).
"""

from __future__ import annotations

import math
import os
import platform
from collections.abc import Callable, Mapping, Sequence
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np

FILE_NAME = "ompl.log"
LIBRARY = "vsirrt-workbench"

# ompl::base::PlannerStatus::StatusType in its order (the enum's values are the indices).
OMPL_STATUSES = (
    "Unknown status",
    "Invalid start",
    "Invalid goal",
    "Unrecognized goal type",
    "Timeout",
    "Approximate solution",
    "Exact solution",
    "Crash",
    "Abort",
    "Infeasible",
)
# Our status strings (interfaces.md) -> OMPL's nearest status. X_end failures (no reachable or
# no collision-free goal) are OMPL's invalid goal; our budget is OMPL's termination condition.
STATUS_TO_OMPL = {
    "success": 6,
    "start_in_collision": 1,
    "goal_in_collision": 2,
    "goal_unreachable": 2,
    "budget_exhausted": 4,
    "timeout": 4,
    "cancelled": 8,
}


def _run_time(r: Mapping[str, Any]) -> Any:
    return r.get("plan_time_s")


def _simplification_time(r: Mapping[str, Any]) -> Any:
    total, plan = r.get("total_time_s"), r.get("plan_time_s")
    return None if total is None or plan is None else total - plan


# (OMPL property "name TYPE", the value from one of our run records), sorted by name as OMPL's
# Benchmark writes them.
RUN_PROPERTIES: tuple[tuple[str, Callable[[Mapping[str, Any]], Any]], ...] = tuple(
    sorted(
        {
            "time REAL": _run_time,
            "solved BOOLEAN": lambda r: bool(r.get("success")),
            "status ENUM": lambda r: STATUS_TO_OMPL.get(str(r.get("status")), 0),
            "solution length REAL": lambda r: r.get("raw_cost"),
            "simplification time REAL": _simplification_time,
            "simplified solution length REAL": lambda r: r.get("cost"),
            "graph states INTEGER": lambda r: r.get("tree_nodes"),
            "collision checks INTEGER": lambda r: r.get("collision_checks"),
            "correct solution BOOLEAN": lambda r: r.get("recheck_ok"),
            "samples INTEGER": lambda r: r.get("samples"),
            "workbench status STRING": lambda r: r.get("status"),
        }.items()
    )
)
OPTIONAL_STRING_KEYS = ("checker",)  # written as "<key> STRING" when some record has it


def now() -> datetime:
    """The experiment's start (UTC): take it before the runs, pass it to `write`."""
    return datetime.now(UTC)


def _value(value: Any) -> str:
    """One field as OMPL writes it: booleans 0/1, full-precision reals, empty for no value."""
    if value is None:
        return ""
    if isinstance(value, bool | np.bool_):
        return str(int(value))
    if isinstance(value, int | np.integer):
        return str(int(value))
    if isinstance(value, float | np.floating):
        return repr(float(value)) if math.isfinite(value) else ""
    text = str(value)
    if "; " in text or "\n" in text:  # the reader splits runs on "; " and lines
        raise ValueError(f"ompl.log: value {text!r} contains '; ' or a newline")
    return text


def _one_word(text: str) -> str:
    return "-".join(str(text).split()) or "NO_NAME"


def _block(text: str) -> str:
    body = "".join(line.rstrip("\n") + "\n" for line in str(text).splitlines())
    if any(line.startswith("|>>>") for line in body.splitlines()):
        raise ValueError("ompl.log: a multi-line block may not contain a '|>>>' line")
    return f"<<<|\n{body}|>>>\n"


def log_text(
    experiment: str,
    records: Mapping[str, Sequence[Mapping[str, Any]]],
    *,
    seed: int,
    started: datetime,
    total_time_s: float,
    params: Mapping[str, Any] | None = None,
    machine: Mapping[str, Any] | None = None,
    settings: Mapping[str, Mapping[str, Any]] | None = None,
    time_limit_s: float | None = None,
    host: str | None = None,
    version: str | None = None,
) -> str:
    """The log of one experiment: `records` maps each planner (row) name to its run records
    (the dicts `bench planning` / `bench peers` collect); `settings` a planner's options (OMPL's
    "common properties"); `params` the benchmark's parameters (the setup block)."""
    if version is None:
        from workbench import __version__ as version
    settings = settings or {}
    runs = {len(rs) for rs in records.values()}
    string_keys = [
        k for k in OPTIONAL_STRING_KEYS if any(k in r for rs in records.values() for r in rs)
    ]
    properties = sorted(
        [*RUN_PROPERTIES, *((f"{k} STRING", lambda r, k=k: r.get(k)) for k in string_keys)],
        key=lambda p: p[0],
    )
    m = dict(machine or {})
    setup = [f"{k} = {v}" for k, v in (params or {}).items()]
    cpu = [f"{k}: {v}" for k, v in m.items()]
    lines = [
        f"{LIBRARY} version {version}",
        f"Experiment {_one_word(experiment)}",
        "0 experiment properties",
        f"Running on {_one_word(host or platform.node() or 'UNKNOWN')}",
        f"Starting at {started.isoformat(timespec='seconds')}",
    ]
    text = "\n".join(lines) + "\n" + _block("\n".join(setup)) + _block("\n".join(cpu))
    lines = [
        f"{int(seed)} is the random seed",
        f"{_value(float(time_limit_s or 0.0))} seconds per run",
        "0 MB per run",
        f"{runs.pop() if len(runs) == 1 else -1} runs per planner",
        f"{_value(float(total_time_s))} seconds spent to collect the data",
        "1 enum type",
        "|".join(["status", *OMPL_STATUSES]),
        f"{len(records)} planners",
    ]
    for name, planner_records in records.items():
        common = sorted((str(k), v) for k, v in settings.get(name, {}).items())
        lines += [str(name), f"{len(common)} common properties"]
        lines += [f"{k} = {_value(v)}" for k, v in common]
        lines.append(f"{len(properties)} properties for each run")
        lines += [p for p, _ in properties]
        lines.append(f"{len(planner_records)} runs")
        lines += ["".join(_value(get(r)) + "; " for _, get in properties) for r in planner_records]
        lines.append(".")
    return text + "\n".join(lines) + "\n"


def write(
    out_dir: str | os.PathLike,
    experiment: str,
    records: Mapping[str, Sequence[Mapping[str, Any]]],
    *,
    seed: int,
    started: datetime,
    **kw: Any,
) -> Path:
    """Write `out_dir/ompl.log` (see `log_text`; the total time runs from `started` to now)."""
    from workbench.scene.io import write_text_atomic

    total = (now() - started).total_seconds()
    path = Path(out_dir) / FILE_NAME
    path.parent.mkdir(parents=True, exist_ok=True)
    write_text_atomic(
        path, log_text(experiment, records, seed=seed, started=started, total_time_s=total, **kw)
    )
    return path
