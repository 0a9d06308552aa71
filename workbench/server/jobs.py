"""One long job per client, on its own worker thread, latest wins.

viser runs GUI callbacks on a thread pool, so a planner started inside a callback would block a
pool thread and two clicks would start two planners (style guide). A `JobRunner` owns one worker
thread per client session instead: `submit` hands it a job and returns at once. A newer job
cancels the running one (its `CancelToken` is set; planners poll it from their progress callback)
and replaces any job still waiting, so nothing piles up while a fruit is dragged, and the last
request always runs.
"""

from __future__ import annotations

import enum
import logging
import threading
from collections.abc import Callable
from typing import Any

from workbench.progress import Cancelled

log = logging.getLogger(__name__)


class JobState(enum.Enum):
    PENDING = "pending"
    RUNNING = "running"
    DONE = "done"
    CANCELLED = "cancelled"  # started, then a newer job asked it to stop
    SUPERSEDED = "superseded"  # replaced by a newer job before it started
    FAILED = "failed"  # raised an exception (logged, shown to the user by on_error)


class CancelToken:
    """Set when a newer job supersedes this one. Long work polls `cancelled`."""

    def __init__(self) -> None:
        self._event = threading.Event()

    def cancel(self) -> None:
        self._event.set()

    @property
    def cancelled(self) -> bool:
        return self._event.is_set()


class Job:
    """A unit of work `fn(token) -> value`, with its outcome once it ends."""

    def __init__(self, job_id: int, label: str, fn: Callable[[CancelToken], Any]) -> None:
        self.id = job_id
        self.label = label
        self.fn = fn
        self.token = CancelToken()
        self.state = JobState.PENDING
        self.value: Any = None
        self.error: BaseException | None = None
        self._done = threading.Event()

    def wait(self, timeout: float | None = None) -> bool:
        """True once the job has ended (done, cancelled, superseded or failed)."""
        return self._done.wait(timeout)

    def _finish(self, state: JobState) -> None:
        self.state = state
        self._done.set()

    def __repr__(self) -> str:
        return f"Job({self.id}, {self.label!r}, {self.state.value})"


class JobRunner:
    """A single worker thread running at most one job at a time, latest-wins.

    on_busy(busy) is called on the worker thread when it starts (True) and stops (False) working
    through its queue, e.g. to disable buttons. on_error(job, exc) is called when a job raises.
    """

    def __init__(
        self,
        *,
        name: str = "jobs",
        on_busy: Callable[[bool], None] | None = None,
        on_error: Callable[[Job, BaseException], None] | None = None,
    ) -> None:
        self._cv = threading.Condition()
        self._pending: Job | None = None
        self._running: Job | None = None
        self._next_id = 1
        self._closed = False
        self._on_busy = on_busy
        self._on_error = on_error
        self.history: list[Job] = []  # every submitted job, oldest first (tests, status)
        self._thread = threading.Thread(target=self._loop, name=name, daemon=True)
        self._thread.start()

    # -- public ---------------------------------------------------------------------------
    def submit(self, fn: Callable[[CancelToken], Any], *, label: str = "job") -> Job:
        """Queue `fn`; cancel the running job and drop the waiting one. Returns the new job."""
        with self._cv:
            if self._closed:
                raise RuntimeError("JobRunner is closed")
            job = Job(self._next_id, label, fn)
            self._next_id += 1
            self.history.append(job)
            if self._pending is not None:
                self._pending._finish(JobState.SUPERSEDED)
            self._pending = job
            if self._running is not None:
                self._running.token.cancel()
            self._cv.notify_all()
        return job

    def cancel(self) -> None:
        """Cancel the running job and drop the waiting one (e.g. the client left)."""
        with self._cv:
            if self._pending is not None:
                self._pending._finish(JobState.SUPERSEDED)
                self._pending = None
            if self._running is not None:
                self._running.token.cancel()

    @property
    def busy(self) -> bool:
        with self._cv:
            return self._running is not None or self._pending is not None

    @property
    def running(self) -> Job | None:
        with self._cv:
            return self._running

    def wait_idle(self, timeout: float | None = None) -> bool:
        """Block until no job runs or waits. False on timeout."""
        with self._cv:
            return self._cv.wait_for(
                lambda: self._running is None and self._pending is None, timeout
            )

    def close(self, timeout: float | None = 5.0) -> None:
        self.cancel()
        with self._cv:
            self._closed = True
            self._cv.notify_all()
        if threading.current_thread() is not self._thread:
            self._thread.join(timeout)

    # -- worker ---------------------------------------------------------------------------
    def _loop(self) -> None:
        while True:
            with self._cv:
                self._cv.wait_for(lambda: self._pending is not None or self._closed)
                if self._closed and self._pending is None:
                    return
                job, self._pending = self._pending, None
                self._running = job
                job.state = JobState.RUNNING
            self._notify_busy(True)
            state = self._run(job)
            with self._cv:
                self._running = None
                job._finish(state)
                idle = self._pending is None
                self._cv.notify_all()
            if idle:
                self._notify_busy(False)

    def _run(self, job: Job) -> JobState:
        try:
            job.value = job.fn(job.token)
        except Cancelled:  # a long run stopped at a progress report (workbench.progress)
            return JobState.CANCELLED
        except Exception as exc:  # a job's failure must not kill the worker thread
            # One line where the server runs (the page shows it through on_error); the
            # traceback only at debug level: it is for developers, not users.
            log.warning("job %r failed: %s: %s", job.label, type(exc).__name__, exc)
            log.debug("job %r failed", job.label, exc_info=True)
            job.error = exc
            if self._on_error is not None:
                try:
                    self._on_error(job, exc)
                except Exception:
                    log.exception("on_error handler failed")
            return JobState.FAILED
        return JobState.CANCELLED if job.token.cancelled else JobState.DONE

    def _notify_busy(self, busy: bool) -> None:
        if self._on_busy is None:
            return
        try:
            self._on_busy(busy)
        except Exception:
            log.exception("on_busy handler failed")
