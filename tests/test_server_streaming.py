"""Servo and Pick in the page as they run (issue 13, page part): frames and plots streamed
while the run computes, the progress line with phase and time left, and Cancel. Driven
through viser's protocol with the stub client of test_server_session (no browser)."""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest
from test_server_session import WAIT_S, StubClient, _free_port, _small_camera, wait_until

from workbench.progress import Cancelled
from workbench.server import Workbench
from workbench.server.jobs import JobState
from workbench.server.streaming import servo_time_left


@pytest.fixture(scope="module")
def small_app(tmp_path_factory):
    from workbench.server.app import default_scene

    wb = Workbench(
        host="127.0.0.1",
        port=_free_port(),
        scene=_small_camera(default_scene()),
        out_dir=tmp_path_factory.mktemp("out"),
    )
    yield wb
    wb.stop()


@pytest.fixture
def tab(small_app):
    before = set(small_app.sessions)
    client = StubClient(small_app.server.get_port())
    assert wait_until(lambda: set(small_app.sessions) - before)
    (cid,) = set(small_app.sessions) - before
    yield client, small_app.sessions[cid]
    client.close()


def _plan(session):
    job = session.request_plan("test")
    assert job is not None and job.wait(WAIT_S) and session.outcome.success


def _job(session, label: str, n: int):
    assert wait_until(lambda: any(j.label == label for j in session.jobs.history[n:]))
    return next(j for j in session.jobs.history[n:] if j.label == label)


def test_a_plan_shorter_than_the_busy_delay_toggles_no_control(tab, monkeypatch):
    client, session = tab
    session.busy_view.delay_s = 3600.0  # no plan lasts that long: the page must stay as it is
    toggles: list[bool] = []
    monkeypatch.setattr(session.controls, "set_busy", toggles.append)
    _plan(session)
    assert toggles == [] and not session.controls.buttons["Servo"].disabled


def test_a_servo_that_lasts_disables_the_controls_and_enables_them_at_its_end(tab, monkeypatch):
    client, session = tab
    _plan(session)
    session.busy_view.delay_s = 0.0
    servo_button = session.controls.buttons["Servo"]
    seen_disabled: list[bool] = []
    show = session.run_panel.show

    def held_until_busy_shows(*args, **kwargs):  # the servo waits at its first report
        if not seen_disabled:
            seen_disabled.append(wait_until(lambda: servo_button.disabled))
        return show(*args, **kwargs)

    monkeypatch.setattr(session.run_panel, "show", held_until_busy_shows)
    n = len(session.jobs.history)
    client.click(servo_button)
    job = _job(session, "servo", n)
    assert job.wait(WAIT_S) and session.jobs.wait_idle(WAIT_S)
    assert seen_disabled == [True]
    assert wait_until(lambda: not servo_button.disabled) and not session.busy_view.shown


def test_servo_shows_its_first_frame_before_the_second_is_computed(tab):
    client, session = tab
    _plan(session)
    n = len(session.jobs.history)
    client.click(session.controls.buttons["Servo"])
    job = _job(session, "servo", n)
    assert job.wait(WAIT_S) and job.state is JobState.DONE
    stream, res = session.last_stream, session.last_servo
    assert res.frames > 1
    assert stream.first_image_frame == 1  # shown as soon as the first frame existed
    assert stream.images >= 1 and len(stream.log) == res.frames
    assert [t for _w, t in stream.log] == pytest.approx(list(res.history.t))


def test_streamed_plots_end_with_the_whole_servo_history(tab):
    client, session = tab
    _plan(session)
    n = len(session.jobs.history)
    client.click(session.controls.buttons["Servo"])
    assert _job(session, "servo", n).wait(WAIT_S)
    h = session.last_servo.history
    t, e = session.servo.plot_px.data
    assert np.allclose(t, h.t) and np.allclose(e, np.nan_to_num(h.e_px))


def test_cancel_stops_the_servo_and_the_page_plans_again(tab, monkeypatch):
    # the servo is held at its first progress report until cancelled, so that it surely still
    # runs when Cancel shows and is pressed (a small-camera servo can end sooner)
    client, session = tab
    _plan(session)
    session.last_servo = None
    show, held = session.run_panel.show, threading.Event()

    def hold_until_cancelled(*args, **kwargs):
        job = session.jobs.running
        if not held.is_set() and job is not None:
            held.set()
            deadline = time.monotonic() + WAIT_S
            while not job.token.cancelled and time.monotonic() < deadline:
                time.sleep(0.02)
        return show(*args, **kwargs)

    monkeypatch.setattr(session.run_panel, "show", hold_until_cancelled)
    n = len(session.jobs.history)
    client.click(session.controls.buttons["Servo"])
    job = _job(session, "servo", n)
    assert wait_until(lambda: session.last_stream is not None and session.last_stream.log)
    assert wait_until(lambda: session.run_panel.cancel_button.visible)  # shown once it lasts
    client.click(session.run_panel.cancel_button)
    assert job.wait(WAIT_S)
    assert job.state is JobState.CANCELLED
    assert session.last_servo is None  # no half-made result kept
    assert wait_until(lambda: session.controls.status.content.startswith("status: cancelled"))
    assert not session.run_panel.cancel_button.visible
    _plan(session)  # the page is usable again
    assert session.controls.status.content.startswith("status: success")


def test_pick_reports_its_phases_in_order(tab):
    client, session = tab
    n = len(session.jobs.history)
    client.click(session.controls.buttons["Pick"])
    assert _job(session, "pick", n).wait(WAIT_S)
    res = session.last_pick
    phases = session.last_stream.phases
    assert phases[:3] == ["perceive", "plan", "execute"]
    if res.servo is not None:
        assert phases[3] == "servo" and len(session.last_stream.log) == len(res.servo.history.t)
    if res.status == "success":
        assert phases[-2:] == ["approach", "done"]


def test_the_progress_line_names_the_phase_and_the_time_left(tab):
    client, session = tab
    _plan(session)
    seen: list[str] = []
    line = session.run_panel.line
    n = len(session.jobs.history)
    client.click(session.controls.buttons["Servo"])
    job = _job(session, "servo", n)
    while not job.wait(0.02):
        seen.append(line.content)
    texts = [s for s in seen if s.startswith("progress: **servo**")]
    assert texts, seen[:5]
    assert any("s left" in s or "estimating the time left" in s for s in texts)


def test_servo_time_left_follows_an_exponential_decay():
    # e(t) = 100 exp(-2 t) sampled at 30 Hz up to t = 1: tol 1 px is reached at
    # t = ln(100) / 2, so ln(100)/2 - 1 = 1.3026 s are left.
    t = np.arange(31) / 30
    e = 100 * np.exp(-2 * t)
    assert servo_time_left(t, e, 1.0) == pytest.approx(math.log(100) / 2 - 1, rel=1e-9)


def test_servo_time_left_is_unknown_while_the_error_grows():
    t = np.arange(10) / 30
    assert servo_time_left(t, 1 + t, 1.0) is None


def test_a_servo_whose_watcher_says_stop_raises_cancelled():
    from workbench.robot import UR3, pose_from_xyz_rpy
    from workbench.server.app import default_scene
    from workbench.servo.loop import servo

    scene = _small_camera(default_scene())
    robot = UR3(pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy))
    frames = []

    def watch(event):
        frames.append(event.frame)
        return len(frames) < 3

    with pytest.raises(Cancelled):
        servo(robot, scene, np.asarray(scene.robot.start, float), progress=watch)
    assert len(frames) == 3
    img = frames[0]["image"]
    assert img.shape == (120, 160, 3) and img.dtype == np.uint8
    assert set(frames[0]) >= {"t", "image", "uv", "e_px", "e_depth", "v"}
    assert [f["t"] for f in frames] == pytest.approx([0, 1 / 30, 2 / 30])
