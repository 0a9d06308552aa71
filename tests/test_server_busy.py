"""The page's busy view appears only for jobs that last (workbench.server.busy): a short replan
toggles no control, a long job shows busy once and takes it down at its end."""

from __future__ import annotations

import threading

import numpy as np
import pytest
from test_server_session import wait_until

from workbench.server.busy import DelayedBusy
from workbench.server.jobs import JobRunner

FOREVER_S = 3600.0  # a delay no spell in these tests reaches


def test_a_spell_shorter_than_the_delay_shows_nothing():
    calls: list[bool] = []
    view = DelayedBusy(calls.append, delay_s=FOREVER_S)
    view(True)
    view(False)
    assert calls == [] and not view.shown


def test_a_spell_that_lasts_shows_busy_then_takes_it_down_at_its_end():
    calls: list[bool] = []
    view = DelayedBusy(calls.append, delay_s=0.0)
    view(True)
    assert wait_until(lambda: view.shown)
    assert calls == [True]
    view(False)
    assert calls == [True, False] and not view.shown


def test_a_repeated_report_of_the_same_state_changes_nothing():
    calls: list[bool] = []
    view = DelayedBusy(calls.append, delay_s=0.0)
    view(False)  # idle to begin with
    view(True)
    assert wait_until(lambda: view.shown)
    view(True)
    view(False)
    view(False)
    assert calls == [True, False]


def test_a_closed_view_stops_its_watcher_and_shows_nothing_more():
    calls: list[bool] = []
    view = DelayedBusy(calls.append, delay_s=0.0)
    view.close()
    assert not view._watcher.is_alive()
    view(True)
    threading.Event().wait(0.05)
    assert calls == [] and not view.shown


def test_under_rapid_spells_the_view_alternates_and_ends_hidden():
    calls: list[bool] = []
    inside = threading.Lock()
    overlapped: list[bool] = []

    def show(busy: bool) -> None:
        if not inside.acquire(blocking=False):
            overlapped.append(True)
            return
        try:
            calls.append(busy)
            threading.Event().wait(0.001)  # long enough for a racing call to arrive
        finally:
            inside.release()

    view = DelayedBusy(show, delay_s=0.0)
    rng = np.random.default_rng(7)
    for _ in range(200):
        view(True)
        threading.Event().wait(float(rng.uniform(0.0, 0.002)))
        view(False)
    threading.Event().wait(0.05)  # any timer still pending finds its spell over
    assert not overlapped
    assert calls[::2] == [True] * len(calls[::2]) and calls[1::2] == [False] * len(calls[1::2])
    assert len(calls) % 2 == 0 and not view.shown


def test_a_long_job_of_the_runner_shows_busy_once_and_takes_it_down():
    calls: list[bool] = []
    view = DelayedBusy(calls.append, delay_s=0.0)
    runner = JobRunner(on_busy=view)
    release = threading.Event()
    job = runner.submit(lambda token: release.wait(30))
    assert wait_until(lambda: view.shown)
    release.set()
    assert job.wait(30) and runner.wait_idle(30)
    assert wait_until(lambda: calls == [True, False])
    runner.close()


def test_a_quick_job_of_the_runner_toggles_nothing():
    quiet: list[bool] = []
    runner = JobRunner(on_busy=DelayedBusy(quiet.append, delay_s=FOREVER_S))
    assert runner.submit(lambda token: 42).wait(30) and runner.wait_idle(30)
    threading.Event().wait(0.05)
    assert quiet == []
    runner.close()


def test_a_negative_delay_is_refused_naming_it():
    with pytest.raises(ValueError, match="delay_s"):
        DelayedBusy(lambda busy: None, delay_s=-1.0)
