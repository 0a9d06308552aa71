"""End-to-end: the workbench in a real Chromium. Each test opens its own tab (its own session)
and asserts on the page's text and on the session's server-side scene state."""

from __future__ import annotations

import io

import numpy as np
import pytest
from _helpers import WAIT_MS, open_page, start_workbench, wait_until

pytestmark = pytest.mark.browser


def _plan_and_wait(page, session) -> None:
    n = len(session.timings)
    page.get_by_role("button", name="Plan").click()
    page.get_by_text("status: success").wait_for(timeout=WAIT_MS)
    assert wait_until(lambda: len(session.timings) > n and session.timings[-1].drawn)


def test_page_renders_a_non_blank_canvas(browser, workbench):
    page, _session = open_page(browser, workbench)
    page.wait_for_timeout(4000)  # the canvas fills 2.5-5 s after load under SwiftShader
    png = page.locator("canvas").first.screenshot()
    from PIL import Image

    pixels = np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=float)
    assert pixels.std(axis=(0, 1)).max() > 5.0  # not one uniform colour
    page.close()


def test_plan_button_draws_tree_and_paths(browser, workbench):
    page, session = open_page(browser, workbench)
    _plan_and_wait(page, session)
    tree = session.view.tree
    assert tree.edge_count > 0
    assert sum(len(h.points) for h in tree.handles if hasattr(h, "points")) > 0
    for key in ("raw", "shortcut", "smoothed"):
        assert len(session.view.handles[key].points) > 0
    assert session.outcome.status == "success"
    page.close()


def test_changing_gamma_changes_the_next_plan(browser, workbench):
    page, session = open_page(browser, workbench)
    row = page.get_by_text("gamma", exact=True).locator(
        "xpath=ancestor::div[.//*[@role='slider']][1]"
    )
    slider = row.get_by_role("slider").first
    slider.focus()
    for _ in range(4):  # 0.5 -> 0.3 in steps of 0.05; key presses fire the slider's update
        slider.press("ArrowLeft")
    assert wait_until(lambda: abs(session.controls.sliders["gamma"].value - 0.3) < 1e-9)
    _plan_and_wait(page, session)
    assert session.plan_params["gamma"] == pytest.approx(0.3)
    assert session.outcome.params["gamma"] == pytest.approx(0.3)
    page.close()


def test_moving_the_fruit_replans(browser, workbench):
    from workbench.scene import validate_scene

    page, session = open_page(browser, workbench)
    _plan_and_wait(page, session)
    old = np.asarray(session.scene.target.center)
    moves = [old + d for d in np.array([[0, 0, 0.03], [0, 0.03, 0], [0.03, 0, 0], [0, 0, -0.03]])]
    new = next(m for m in moves if _valid(validate_scene, session.scene.with_target(m)))
    job = session.move_target(tuple(new), final=True)
    assert job is not None and job.wait(WAIT_MS / 1000)
    assert session.timings[-1].reason == "drag-end" and session.timings[-1].drawn is not None
    assert np.allclose(session.scene.target.center, new)
    page.get_by_text("status: success").wait_for(timeout=WAIT_MS)
    page.close()


def _valid(validate, scene) -> bool:
    try:
        validate(scene)
    except ValueError:
        return False
    return True


def test_bad_upload_shows_an_error_and_keeps_the_scene(browser, workbench):
    page, session = open_page(browser, workbench)
    before = session.scene
    page.locator("input[type=file]").first.set_input_files(
        files=[
            {
                "name": "broken.json",
                "mimeType": "application/json",
                "buffer": b'{"format": "vsirrt-scene/1", "name": 3}',
            }
        ]
    )
    page.get_by_text("could not load broken.json").wait_for(timeout=WAIT_MS)
    assert session.scene is before
    page.close()


def test_two_tabs_plan_independently(browser, workbench):
    page_a, a = open_page(browser, workbench)
    page_b, b = open_page(browser, workbench)
    assert a is not b
    _plan_and_wait(page_a, a)
    _plan_and_wait(page_b, b)
    assert a.view.tree.edge_count > 0 and b.view.tree.edge_count > 0
    page_a.close()
    page_b.close()


def test_point_scene_plans_with_its_ellipsoid(browser):
    from workbench.scene import Disc, PointScene

    scene = PointScene(
        name="two discs",
        units="mm",
        bounds=((0.0, 100.0), (0.0, 100.0)),
        start=(10.0, 50.0),
        goal=(90.0, 50.0),
        obstacles=(Disc(center=(50.0, 40.0), radius=15.0), Disc(center=(50.0, 75.0), radius=10.0)),
    )
    app = start_workbench(scene)
    try:
        page, session = open_page(browser, app)
        _plan_and_wait(page, session)
        assert len(session.view.handles["ellipsoid"].points) > 0
        assert len(session.view.handles["foci"].points) == 2
        assert session.view.tree.edge_count > 0
        page.close()
    finally:
        app.stop()


# -- actions that servo: a low-resolution camera (160 x 120, same field of view) keeps the
# ray-cast images cheap; what is tested is the page, not the image quality.


@pytest.fixture(scope="module")
def small_camera_workbench():
    from dataclasses import replace

    from workbench.scene.model import Camera
    from workbench.server.app import default_scene

    scene = default_scene()
    c = scene.intrinsics
    k = 160 / c.width
    small = Camera(
        width=160,
        height=120,
        fx=c.fx * k,
        fy=c.fy * k,
        cx=c.cx * k,
        cy=c.cy * k,
        d_min=c.d_min,
        d_max=c.d_max,
    )
    app = start_workbench(replace(scene, camera=small))
    yield app
    app.stop()


def test_servo_button_converges_and_shows_the_camera_image(browser, small_camera_workbench):
    page, session = open_page(browser, small_camera_workbench)
    _plan_and_wait(page, session)
    page.get_by_role("button", name="Servo").click()
    page.get_by_text("status: converged").wait_for(timeout=WAIT_MS)
    assert session.last_servo.status.value == "converged"
    assert session.servo.image_frames > 0
    assert len(session.playback.timeline) > len(session.outcome.trajectory)
    assert len(session.view.handles["camera_trail"].points) > 0
    page.close()


def test_pick_button_reports_the_pick_status_in_the_page(browser, small_camera_workbench):
    page, session = open_page(browser, small_camera_workbench)
    page.get_by_role("button", name="Pick").click()
    assert wait_until(lambda: session.last_pick is not None, timeout=WAIT_MS / 1000)
    res = session.last_pick
    page.get_by_text(f"status: {res.status}").wait_for(timeout=WAIT_MS)
    assert session.servo.image_frames > 0  # the start image, at least
    if res.servo is not None:
        assert len(session.servo.plot_px.data[0]) == len(res.servo.history.t)
    page.close()


def test_demo_tour_runs_every_caption_to_the_servo_view(browser, small_camera_workbench):
    page, session = open_page(browser, small_camera_workbench)
    session.tour_pause_s = 0.5
    page.get_by_role("button", name="Demo").click()
    page.get_by_text("Tour 6/6").wait_for(timeout=WAIT_MS)
    page.get_by_text("status: converged").wait_for(timeout=WAIT_MS)
    assert session.tour_steps == [0, 1, 2, 3, 4, 5]
    planners = [r["planner"] for r in session.runs]
    assert planners[:4] == ["rrt", "irrt", "irrt", "irrt"]
    page.close()


def test_save_scene_button_downloads_the_scene_file(browser, workbench):
    from workbench.scene import scene_from_dict

    page, session = open_page(browser, workbench)
    with page.expect_download(timeout=WAIT_MS) as info:
        page.get_by_role("button", name="Save scene").click()
    download = info.value
    assert download.suggested_filename == session.exported[0].name
    import json

    with open(download.path()) as f:
        assert scene_from_dict(json.load(f)) == session.scene
    page.get_by_text(f"scene saved to {session.exported[0]}").wait_for(timeout=WAIT_MS)
    page.close()
