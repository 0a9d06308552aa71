"""The per-client job runner: one job at a time, a newer job cancels the running one and
replaces the waiting one, failures are contained."""

from __future__ import annotations

import threading

from workbench.server.jobs import JobRunner, JobState


def _blocking_job(started: threading.Event, seen_cancel: list[bool]):
    def fn(token):
        started.set()
        while not token.cancelled:  # a planner polls its token from the progress callback
            threading.Event().wait(0.005)
        seen_cancel.append(True)
        return "stopped"

    return fn


def test_a_newer_job_cancels_the_running_one():
    runner = JobRunner()
    started, seen = threading.Event(), []
    first = runner.submit(_blocking_job(started, seen), label="first")
    assert started.wait(5)
    second = runner.submit(lambda token: 42, label="second")
    assert second.wait(5) and first.wait(5)
    assert first.state is JobState.CANCELLED and seen == [True]
    assert second.state is JobState.DONE and second.value == 42
    runner.close()


def test_a_waiting_job_is_superseded_so_only_the_latest_runs():
    runner = JobRunner()
    started, seen = threading.Event(), []
    runner.submit(_blocking_job(started, seen), label="running")
    assert started.wait(5)
    ran: list[str] = []
    gate = threading.Lock()
    with gate:  # submit three quickly: the first two never start
        jobs = [runner.submit(lambda t, k=k: ran.append(k), label=str(k)) for k in range(3)]
    assert runner.wait_idle(5)
    assert [j.state for j in jobs] == [JobState.SUPERSEDED, JobState.SUPERSEDED, JobState.DONE]
    assert ran == [2]
    runner.close()


def test_one_job_at_a_time():
    runner = JobRunner()
    active, peak, lock = [0], [0], threading.Lock()

    def fn(token):
        with lock:
            active[0] += 1
            peak[0] = max(peak[0], active[0])
        threading.Event().wait(0.01)
        with lock:
            active[0] -= 1

    for _ in range(5):
        runner.submit(fn)
        threading.Event().wait(0.003)
    assert runner.wait_idle(5)
    assert peak[0] == 1
    runner.close()


def test_a_failing_job_is_reported_and_the_worker_survives():
    errors = []
    runner = JobRunner(on_error=lambda job, exc: errors.append((job.label, str(exc))))

    def boom(token):
        raise RuntimeError("bad")

    failed = runner.submit(boom, label="boom")
    assert failed.wait(5) and failed.state is JobState.FAILED
    ok = runner.submit(lambda token: "fine")
    assert ok.wait(5) and ok.value == "fine"
    assert errors == [("boom", "bad")]
    runner.close()


def test_busy_is_reported_at_start_and_when_the_queue_empties():
    events: list[bool] = []
    runner = JobRunner(on_busy=events.append)
    job = runner.submit(lambda token: None)
    assert job.wait(5) and runner.wait_idle(5)
    threading.Event().wait(0.05)
    assert events == [True, False]
    runner.close()
