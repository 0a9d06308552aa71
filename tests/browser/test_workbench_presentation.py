"""The page as a newcomer meets it (issue 14), in a real Chromium: the legend, the servo plots'
time axis in seconds, Random scene giving a new scene on each press, the tour's Pause holding
and the panel showing what the tour plans with, the start surviving Save scene and reload
exactly, the overlay toggles."""

from __future__ import annotations

import json
import re

import numpy as np
import pytest
from _helpers import WAIT_MS, open_page, start_workbench, wait_until

pytestmark = pytest.mark.browser


def test_the_legend_is_on_the_page(browser, workbench):
    page, _session = open_page(browser, workbench)
    from workbench.server.palette import LEGEND

    legend = page.locator(".vsirrt-legend")
    legend.wait_for(timeout=WAIT_MS)
    for _rgb, text, _shape in LEGEND:
        assert legend.get_by_text(text, exact=True).is_visible()
    page.close()


def test_random_scene_twice_gives_two_different_scenes(browser, workbench):
    page, session = open_page(browser, workbench)
    first = session.controls.scene_seed.value
    scenes = []
    for k in range(2):
        page.get_by_role("button", name="Random scene").click()
        page.get_by_text(f"random scene from scene seed {first + k}").wait_for(timeout=WAIT_MS)
        scenes.append(session.scene)
    assert scenes[0] != scenes[1]
    assert scenes[0].name != scenes[1].name
    seed_box = page.get_by_label("scene seed", exact=True)
    assert wait_until(lambda: seed_box.input_value() == str(first + 2), timeout=30)
    page.close()


def test_the_tours_pause_holds_and_the_panel_shows_the_tours_gamma(browser, workbench):
    page, session = open_page(browser, workbench)
    session.tour_pause_s = 600.0  # long enough to find the first caption on a slow machine
    page.get_by_role("button", name="Demo").click()
    page.get_by_text("Tour 1/6").wait_for(timeout=WAIT_MS)
    page.get_by_role("button", name="Pause tour").click()
    page.get_by_role("button", name="Resume tour").wait_for(timeout=WAIT_MS)
    session.tour_pause_s = 0.5
    page.wait_for_timeout(4000)  # eight times the reading time: a running tour would move on
    assert session.tour_steps == [0]
    assert page.get_by_text("Tour 1/6").is_visible()
    for _ in range(3):  # Next while paused: one step each, still paused
        n = len(session.tour_steps)
        page.get_by_role("button", name="Next").click()
        assert wait_until(lambda n=n: len(session.tour_steps) > n, timeout=WAIT_MS / 1000)
    page.get_by_text("Tour 4/6").wait_for(timeout=WAIT_MS)
    assert wait_until(lambda: len(session.runs) >= 3, timeout=WAIT_MS / 1000)
    assert session.controls.sliders["gamma"].value == pytest.approx(0.2)
    gamma_box = page.get_by_text("gamma", exact=True).locator(
        "xpath=ancestor::div[.//input][1]//input[not(@type='range')]"
    )
    assert wait_until(lambda: gamma_box.first.input_value() == "0.2", timeout=30)
    assert session.runs[-1]["changed"] == "gamma 0.2"  # the run it drew, labelled so
    page.get_by_role("button", name="Back").click()
    page.get_by_text("Tour 3/6").wait_for(timeout=WAIT_MS)
    assert wait_until(lambda: session.controls.sliders["gamma"].value == 0.5, timeout=60)
    page.get_by_role("button", name="Plan").click()  # any action ends the tour
    page.get_by_text("status: success").wait_for(timeout=WAIT_MS)
    page.close()


def test_the_start_survives_save_scene_and_reload_exactly(browser, tmp_path):
    from dataclasses import replace

    from workbench.scene import scene_from_dict
    from workbench.server.app import default_scene

    base = default_scene()
    start = (0.7429, -1.3333333, 1.1111111, -0.4142135, -1.5707963, 0.0123456)
    scene = replace(base, robot=replace(base.robot, start=start))
    app = start_workbench(scene)
    try:
        page, session = open_page(browser, app)
        with page.expect_download(timeout=WAIT_MS) as info:
            page.get_by_role("button", name="Save scene").click()
        with open(info.value.path()) as f:
            saved = json.load(f)
        assert tuple(saved["robot"]["start"]) == start
        page.locator("input[type=file]").first.set_input_files(
            files=[
                {
                    "name": "saved.json",
                    "mimeType": "application/json",
                    "buffer": json.dumps(saved).encode(),
                }
            ]
        )
        page.get_by_text("loaded scene").wait_for(timeout=WAIT_MS)
        assert session.scene == scene_from_dict(saved)
        assert session.scene.robot.start == start
        assert np.array_equal(session.controls.start_configuration(), start)
        page.close()
    finally:
        app.stop()


def test_hiding_the_shell_and_the_ellipsoid(browser, workbench):
    page, session = open_page(browser, workbench)
    page.get_by_role("button", name="Plan").click()
    page.get_by_text("status: success").wait_for(timeout=WAIT_MS)
    h = session.view.handles
    assert h["shell"].visible and h["ellipsoid"].visible
    page.get_by_text("X_end shell", exact=True).click()
    assert wait_until(lambda: not h["shell"].visible and not h["shell_label"].visible)
    assert h["ellipsoid"].visible
    page.get_by_text("ellipsoid", exact=True).click()
    assert wait_until(lambda: not h["ellipsoid"].visible and not h["ellipsoid_label"].visible)
    page.close()


@pytest.fixture(scope="module")
def small_camera_app():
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


def test_servo_plots_read_time_in_seconds(browser, small_camera_app):
    page, session = open_page(browser, small_camera_app)
    page.get_by_role("button", name="Plan").click()
    page.get_by_text("status: success").wait_for(timeout=WAIT_MS)
    page.get_by_role("button", name="Servo").click()
    page.get_by_text("status: converged").wait_for(timeout=WAIT_MS)
    plots = page.locator(".uplot")
    assert wait_until(lambda: plots.count() == 3, timeout=60)
    t_end = float(session.last_servo.history.t[-1])
    for k in range(3):
        plot = plots.nth(k)
        plot.scroll_into_view_if_needed()
        over = plot.locator(".u-over")
        box = over.bounding_box()
        page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
        x_cell = plot.locator(".u-legend .u-series").first.locator(".u-value")
        assert wait_until(lambda c=x_cell: c.inner_text() not in ("", "--"), timeout=30)
        text = x_cell.inner_text()
        # seconds from the servo's start: a plain number in [0, t_end], not a clock time
        assert re.fullmatch(r"\d+(\.\d+)?", text), text
        assert 0.0 <= float(text) <= t_end + 1e-6
        assert plot.get_by_text("t (s)").count() >= 1
    page.close()
