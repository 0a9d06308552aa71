"""Hostile input through the page's own protocol (issue 12, acceptance): values the panel
never offers, names too long for a file, an output directory that cannot be written, a
camera too big to render per step. Each is refused with a message naming it; the previous
state stays; the tab still plans."""

from __future__ import annotations

import json
import time
from dataclasses import replace

import pytest
from test_server_session import WAIT_S, StubClient, _free_port, wait_until

from workbench.scene import dumps_scene, random_scene
from workbench.server import Workbench


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    wb = Workbench(host="127.0.0.1", port=_free_port(), out_dir=tmp_path_factory.mktemp("out"))
    yield wb
    wb.stop()


@pytest.fixture
def tab(app):
    before = set(app.sessions)
    client = StubClient(app.server.get_port())
    assert wait_until(lambda: set(app.sessions) - before)
    (cid,) = set(app.sessions) - before
    yield client, app.sessions[cid]
    client.close()


@pytest.mark.parametrize(
    ("control", "value", "named"),
    [
        ("seed", -5, "seed: -5 is outside"),
        ("seed", 1e300, "seed: 1e+300 is outside"),
        ("gamma", float("nan"), "gamma: nan is not a finite number"),
        ("gamma", 7.0, "gamma: 7 is outside 0.05..1"),
        ("joint", float("inf"), "joint 1: inf is not a finite number"),
    ],
)
def test_a_value_the_panel_never_offers_is_refused_by_name(tab, control, value, named):
    client, session = tab
    c = session.controls
    handle = {"seed": c.seed, "gamma": c.sliders["gamma"], "joint": c.joints[0]}[control]
    before = handle.value
    client.set(handle, value)
    assert wait_until(lambda: named in c.message.content)
    assert handle.value == before


def test_a_value_viser_cannot_cast_leaves_the_control_and_the_server_as_they_were(tab, capfd):
    client, session = tab
    client.set(session.controls.seed, float("nan"))  # NaN for a whole-number field
    time.sleep(1.0)
    assert session.controls.seed.value == 1
    job = session.request_plan("after")
    assert job.wait(WAIT_S) and session.outcome.success
    assert "Traceback" not in capfd.readouterr().err


def test_save_scene_with_a_300_character_name_writes_a_short_file_name(tab):
    _client, session = tab
    session.set_scene(replace(session.scene, name="x" * 300), announce=False)
    (path,) = session.save_scene()
    assert path.exists() and len(path.name) <= 105  # fileio.safe_file_name: 100 + ".json"
    assert f"scene saved to {path}" in session.controls.message.content


def test_an_unwritable_output_directory_is_named_in_the_page(tab, app, tmp_path):
    _client, session = tab
    blocker = tmp_path / "not-a-dir"
    blocker.write_text("a file where the output directory should be")
    old, app.out_dir = app.out_dir, blocker / "out"
    try:
        assert session.save_scene() == []
    finally:
        app.out_dir = old
    assert f"could not write {blocker / 'out'}" in session.controls.message.content


CAMERA_KEYS = ("width", "height", "fx", "fy", "cx", "cy", "d_min", "d_max")


def test_a_camera_too_big_to_render_per_step_is_refused(tab):
    from workbench.scene.model import Camera

    _client, session = tab
    before = session.scene
    scene = random_scene(1)
    huge = Camera(width=100000, height=100000, fx=5e4, fy=5e4, cx=5e4, cy=5e4)
    doc = json.loads(dumps_scene(scene))  # written by hand: dumps_scene validates the camera
    doc["camera"] = {k: getattr(huge, k) for k in doc.get("camera") or CAMERA_KEYS}
    text = json.dumps(doc).encode()
    assert session.load_upload("huge-camera.json", text) is None
    message = session.controls.message.content
    assert "camera" in message and "100000" in message
    assert session.scene is before
