"""The one executor sweeps and benchmarks hand their runs to: Dask distributed, or this process.

    with Executor(workers=2) as ex:                   # an embedded LocalCluster, 2 processes
        for index, outcome in ex.as_completed(run_one, specs, batch=4):
            ...                                       # outcome: the result, or TaskFailed
    with Executor(scheduler="tcp://10.0.0.5:8786"):    # an existing cluster
    with Executor(workers=1):                          # no cluster: runs inline, in order

`fn` must be a module-level function of the installed package (workers import it by name),
and its result a function of its argument only: the caller's output then does not depend on
where a run went. Runs are grouped into tasks of `batch` runs to spread the scheduler's cost
(about a millisecond per task, by Dask's documentation) over several runs.

A worker that dies takes its tasks with it; the scheduler gives them to another worker (Dask
retries a task up to `distributed.scheduler.allowed-failures` times, then reports
`KilledWorker`): such a task's runs come back as `TaskFailed`, never silently lost.
This module knows nothing of planning: it moves callables and their results.
"""

from __future__ import annotations

import logging
import os
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import Any, TypeVar

log = logging.getLogger(__name__)
T = TypeVar("T")
R = TypeVar("R")

LOOPBACK = "127.0.0.1"


@dataclass(frozen=True)
class TaskFailed:
    """A run whose task raised or whose workers kept dying: the error, as one line."""

    error: str


def default_workers() -> int:
    """One worker process per core."""
    return max(1, os.cpu_count() or 1)


def worker_threads(workers: int) -> int:
    """Render threads for each of `workers` worker processes: the cores shared among them."""
    return max(1, (os.cpu_count() or 1) // workers)


def _run_batch(fn: Callable[[T], R], items: Sequence[T]) -> list[R]:
    return [fn(item) for item in items]


class Executor:
    """Dask distributed (an embedded LocalCluster, or the cluster at `scheduler`), or inline.

    workers: LocalCluster worker processes (default: one per core); `workers=1` without a
    scheduler runs everything in this process, in order, without starting Dask.
    scheduler: `tcp://HOST:PORT` of a running `dask scheduler`; its workers need the package.
    The embedded cluster listens on loopback only, with its dashboard off.
    """

    def __init__(self, *, workers: int | None = None, scheduler: str | None = None) -> None:
        if workers is not None and workers < 1:
            raise ValueError(f"workers: {workers} must be >= 1")
        if workers is not None and scheduler is not None:
            raise ValueError("workers: give --workers or --scheduler, not both")
        self.workers = workers
        self.scheduler = scheduler
        self.client: Any = None
        self._cluster: Any = None

    @property
    def inline(self) -> bool:
        return self.scheduler is None and (self.workers or default_workers()) == 1

    def __enter__(self) -> Executor:
        if self.inline:
            return self
        import dask
        from dask.distributed import Client, LocalCluster

        if not logging.getLogger().isEnabledFor(logging.DEBUG):
            # Dask's config sets its loggers to INFO; its per-worker chatter is noise on a
            # command line (`workbench -v` keeps it).
            logging.getLogger("distributed").setLevel(logging.WARNING)
        if self.scheduler is not None:
            self.client = Client(self.scheduler)
            return self
        # Dask sets MALLOC_TRIM_THRESHOLD_ in its workers, which turns off glibc's adaptive
        # mmap threshold: every camera frame's arrays are then mapped and faulted in anew
        # (a quarter of a harvest's CPU time went to the kernel). Unset, the workers keep
        # the allocator every other process here has. Each worker's renderer gets its share
        # of the cores (WORKBENCH_RENDER_THREADS), so that the workers do not wait for each
        # other. (Dask applies these in this process's environment while it spawns.)
        n_workers = self.workers or default_workers()
        environ = "distributed.nanny.pre-spawn-environ"
        with dask.config.set(
            {
                f"{environ}.MALLOC_TRIM_THRESHOLD_": None,
                f"{environ}.WORKBENCH_RENDER_THREADS": str(worker_threads(n_workers)),
            }
        ):
            self._cluster = LocalCluster(
                n_workers=n_workers,
                threads_per_worker=1,  # planning holds the GIL: one run per process
                processes=True,
                host=LOOPBACK,
                # No dashboard; the scheduler's small HTTP server (health, metrics) on a free
                # loopback port rather than 8787, which another cluster may hold.
                dashboard_address=None,
                scheduler_kwargs={"dashboard": False, "dashboard_address": f"{LOOPBACK}:0"},
                worker_dashboard_address=None,
                silence_logs=logging.ERROR,
            )
        self.client = Client(self._cluster)
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        if self.client is not None:
            self.client.close()
            self.client = None
        if self._cluster is not None:
            self._cluster.close()
            self._cluster = None

    def describe(self) -> str:
        if self.inline:
            return "this process"
        if self.scheduler is not None:
            return f"Dask cluster at {self.scheduler}"
        return f"Dask LocalCluster, {self.workers or default_workers()} worker processes"

    def worker_count(self) -> int:
        """Worker processes (threads, strictly: one per process here) serving this executor."""
        if self.client is None:
            return 1
        return max(1, sum(self.client.nthreads().values()))

    def worker_pids(self) -> dict[str, int]:
        """Process id of every worker (address -> pid); empty when inline."""
        if self.client is None:
            return {}
        return dict(self.client.run(os.getpid))

    def as_completed(
        self, fn: Callable[[T], R], items: Sequence[T], *, batch: int = 1
    ) -> Iterator[tuple[int, R | TaskFailed]]:
        """(index into `items`, fn(item) or TaskFailed) for every item, as tasks finish.

        Inline, an exception from `fn` propagates; on Dask, a task's exception comes back as
        TaskFailed for each of its items (the caller decides whether that aborts). Leaving
        the loop early (break, an exception) cancels the tasks not yet finished.
        """
        if batch < 1:
            raise ValueError(f"batch: {batch} must be >= 1")
        if self.inline:
            for index, item in enumerate(items):
                yield index, fn(item)
            return
        from dask.distributed import as_completed

        starts = range(0, len(items), batch)
        futures = {
            self.client.submit(_run_batch, fn, list(items[s : s + batch]), pure=False): s
            for s in starts
        }
        pending = set(futures)
        try:
            for future in as_completed(list(futures)):
                pending.discard(future)
                start = futures[future]
                size = min(batch, len(items) - start)
                try:
                    results: list[Any] = future.result()
                except Exception as exc:  # noqa: BLE001 - reported per run, see TaskFailed
                    text = " ".join(f"{type(exc).__name__}: {exc}".split())
                    results = [TaskFailed(text)] * size
                future.release()
                for offset, result in enumerate(results):
                    yield start + offset, result
        finally:
            if pending:
                self.client.cancel(list(pending))

    def map(self, fn: Callable[[T], R], items: Sequence[T], *, batch: int = 1) -> Iterator[R]:
        """fn(item) for every item, in the order of `items` (as `concurrent.futures` map
        does); a task that failed raises RuntimeError naming the item's index."""
        done: dict[int, Any] = {}
        next_index = 0
        for index, result in self.as_completed(fn, items, batch=batch):
            if isinstance(result, TaskFailed):
                raise RuntimeError(f"run {index} failed on the cluster: {result.error}")
            done[index] = result
            while next_index in done:
                yield done.pop(next_index)
                next_index += 1


def auto_batch(runs: int, workers: int) -> int:
    """Runs per task: about twenty tasks per worker (so the load stays balanced to the end
    and a lost worker costs little), at most 8 runs per task."""
    return max(1, min(8, runs // max(1, 20 * workers)))
