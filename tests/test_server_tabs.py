"""One tab cannot hold up the others (issue 12, item 10): a scene too big for a tab is refused
by count, a file too big is refused before it is parsed, and a tab's long run does not queue
another tab's plan behind it."""

from __future__ import annotations

import threading
from dataclasses import replace

import numpy as np
import pytest
from test_server_session import WAIT_S, StubClient, _free_port, wait_until

from workbench.scene import dumps_scene, random_scene, validate_scene
from workbench.scene.model import Sphere
from workbench.server import Workbench
from workbench.server.jobs import JobState
from workbench.server.limits import MAX_ARM_OBJECTS, MAX_UPLOAD_BYTES


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    wb = Workbench(host="127.0.0.1", port=_free_port(), out_dir=tmp_path_factory.mktemp("out"))
    yield wb
    wb.stop()


def _open(app):
    before = set(app.sessions)
    client = StubClient(app.server.get_port())
    assert wait_until(lambda: set(app.sessions) - before)
    (cid,) = set(app.sessions) - before
    return client, app.sessions[cid]


def _crowded(n_fruits: int):
    """A valid scene with n_fruits extra small fruits far from the target and the arm."""
    scene = random_scene(1)
    rng = np.random.default_rng(0)
    target = np.asarray(scene.target.center)
    fruits = []
    while len(fruits) < n_fruits:
        c = rng.uniform([-1.5, -1.5, 0.05], [1.5, 1.5, 1.5])
        if np.linalg.norm(c - target) > 0.3 and np.linalg.norm(c[:2]) > 0.6:
            fruits.append(Sphere(center=tuple(c), radius=0.02))
    return validate_scene(replace(scene, fruits=tuple(fruits), name="crowded"))


def test_a_scene_too_big_for_a_tab_is_refused_by_count_and_keeps_the_old_one(app):
    client, session = _open(app)
    before = session.scene
    big = _crowded(4000)
    n = len(big.fruits) + len(big.branches) + len(big.leaves) + len(big.boxes)
    assert session.load_upload("big.json", dumps_scene(big).encode()) is None
    text = session.controls.message.content
    assert "could not load big.json" in text
    assert f"{n} objects" in text and f"at most {MAX_ARM_OBJECTS}" in text
    assert session.scene is before
    client.close()


def test_a_scene_at_the_limit_loads(app):
    client, session = _open(app)
    base = _crowded(0)
    k = MAX_ARM_OBJECTS - (len(base.branches) + len(base.leaves) + len(base.boxes))
    scene = _crowded(k)
    job = session.load_upload("full.json", dumps_scene(scene).encode())
    assert job is not None and job.wait(WAIT_S) and job.state is JobState.DONE
    assert session.scene == scene
    client.close()


def test_a_file_larger_than_the_page_reads_is_refused_before_parsing(app):
    client, session = _open(app)
    before = session.scene
    blob = b"[" + b" " * MAX_UPLOAD_BYTES + b"]"
    assert session.load_upload("huge.json", blob) is None
    assert "MB is more than the page reads" in session.controls.message.content
    assert session.scene is before
    client.close()


def test_a_tabs_long_run_does_not_queue_another_tabs_plan(app, monkeypatch):
    """Tab A's real servo is held at its first progress report (its job is running) while a
    new tab B opens and plans: B's plan runs on B's own queue and ends first."""
    client_a, a = _open(app)
    job = a.request_plan("test")
    assert job.wait(WAIT_S) and a.outcome.success
    held, release = threading.Event(), threading.Event()
    show = a.run_panel.show

    def hold_once(*args, **kwargs):
        if not held.is_set():
            held.set()
            release.wait(WAIT_S)
        return show(*args, **kwargs)

    monkeypatch.setattr(a.run_panel, "show", hold_once)
    servo_job = a.run_servo()
    try:
        assert held.wait(WAIT_S)
        client_b, b = _open(app)  # a fresh tab opens while A is mid-run
        plan_b = b.request_plan("test")
        assert plan_b.wait(WAIT_S) and b.outcome.success
        assert servo_job.state is JobState.RUNNING  # A's run is still going
        a.run_panel.cancel()  # A's run need not finish: it stops at its next frame
    finally:
        release.set()
    assert servo_job.wait(WAIT_S) and servo_job.state is JobState.CANCELLED
    client_a.close()
    client_b.close()
