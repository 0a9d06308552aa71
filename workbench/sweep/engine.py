"""Run a list of sweep runs through the executor into the run table, skipping done keys.

    counts = run_specs(specs, table, executor)       # resumable: rerun skips what is done

The client is the only writer of the table: rows come back from the workers and are
appended, keyed, as they arrive (`RunTable.append` drops a key it already has). A task lost
with its worker is retried by Dask; a task that cannot be run at all becomes error rows.
"""

from __future__ import annotations

import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

from workbench.sweep.executor import Executor, TaskFailed, auto_batch
from workbench.sweep.runs import ERROR, RunSpec, run_one
from workbench.sweep.table import PARAM_PREFIX, RunTable

RowCallback = Callable[[Mapping[str, Any]], None]


@dataclass
class Counts:
    """What one `run_specs` call did."""

    total: int = 0  # distinct runs asked for
    skipped: int = 0  # already in the table
    ran: int = 0  # rows that came back from the executor
    written: int = 0  # rows appended (ran minus duplicates)
    failed: int = 0  # rows whose run did not succeed (errors included)
    errors: int = 0  # rows of runs that raised
    run_time_s: float = 0.0  # the written runs' own wall time, summed over workers
    elapsed_s: float = 0.0  # wall time of the whole call


def failed_row(spec: RunSpec, error: str) -> dict[str, Any]:
    """The row of a run the cluster could not run (its workers kept dying)."""
    key = spec.key
    row: dict[str, Any] = {
        "setting": key.setting,
        "scene": key.scene,
        "seed": key.seed,
        "planner": spec.planner,
        "status": ERROR,
        "success": False,
        "error": error,
    }
    row.update({PARAM_PREFIX + name: spec.params.get(name) for name in spec.swept})
    return row


class _Bar:
    """tqdm on stderr (runs done, failures, ETA), silent when stderr is not a terminal."""

    def __init__(self, total: int, initial: int, label: str, enabled: bool | None) -> None:
        from tqdm import tqdm

        on = sys.stderr.isatty() if enabled is None else enabled
        self.bar = tqdm(
            total=total,
            initial=initial,
            desc=label,
            unit="run",
            file=sys.stderr,
            disable=not on,
            dynamic_ncols=True,
        )
        self.failures = 0

    def update(self, row: Mapping[str, Any]) -> None:
        if not row.get("success"):
            self.failures += 1
            self.bar.set_postfix(failures=self.failures, refresh=False)
        self.bar.update(1)

    def close(self) -> None:
        self.bar.close()


def run_specs(
    specs: Sequence[RunSpec],
    table: RunTable,
    executor: Executor,
    *,
    batch: int | None = None,
    label: str = "sweep",
    progress: bool | None = None,
    on_row: RowCallback | None = None,
) -> Counts:
    """Run every spec whose key is not in `table` and append its row as it finishes.

    batch: runs per task (default `auto_batch`); progress: draw the bar (default: when stderr
    is a terminal); on_row: called with every row written (tests stop or disturb the sweep
    from it; an exception it raises stops the sweep, the finished rows stay written).
    """
    done = table.keys()
    todo: list[RunSpec] = []
    seen = set(done)
    distinct = set()
    for spec in specs:
        key = spec.key
        distinct.add(key)
        if key not in seen:
            seen.add(key)
            todo.append(spec)
    counts = Counts(total=len(distinct), skipped=len(distinct) - len(todo))
    if batch is None:
        batch = auto_batch(len(todo), executor.worker_count())
    bar = _Bar(counts.total, counts.skipped, label, progress)
    t0 = time.perf_counter()
    try:
        for index, outcome in executor.as_completed(run_one, todo, batch=batch):
            if isinstance(outcome, TaskFailed):
                row = failed_row(todo[index], outcome.error)
            else:
                row = outcome
            counts.ran += 1
            if not table.append(row):
                continue
            counts.written += 1
            counts.failed += not row.get("success")
            counts.errors += row.get("status") == ERROR
            counts.run_time_s += row.get("wall_time_s") or 0.0
            bar.update(row)
            if on_row is not None:
                on_row(row)
    finally:
        bar.close()
        counts.elapsed_s = time.perf_counter() - t0
    return counts


def overhead_per_run_s(counts: Counts, workers: int) -> float | None:
    """Worker time not spent in runs, per run: the scheduler's and the client's cost, task
    transfer, and idle workers at the end (cluster start-up excluded: it precedes the call)."""
    if counts.written == 0:
        return None
    return max(0.0, counts.elapsed_s * workers - counts.run_time_s) / counts.written
