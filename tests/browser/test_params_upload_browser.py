"""End-to-end: "Load parameters" in a real Chromium takes a sweep's best-params.json onto the
panel, and a bad file shows a message naming the option and changes nothing."""

from __future__ import annotations

import json

import pytest
from _helpers import WAIT_MS, open_page, wait_until

pytestmark = pytest.mark.browser


def _upload(page, name: str, content: bytes) -> None:
    button = page.get_by_role("button", name="Load parameters")
    button.wait_for(timeout=WAIT_MS)
    # the button's own hidden file input (found from the button, not by position on the page)
    file_input = button.locator("xpath=ancestor::*[.//input[@type='file']][1]//input[@type='file']")
    file_input.set_input_files(
        files=[{"name": name, "mimeType": "application/json", "buffer": content}]
    )


def test_load_parameters_sets_the_panel_and_the_next_plan_uses_them(browser, workbench):
    page, session = open_page(browser, workbench)
    best = {"gamma": 0.35, "p_goal": 0.8, "max_iterations": 6000, "endpoint_tries": 2}
    _upload(page, "best-params.json", json.dumps(best).encode())
    page.get_by_text("loaded parameters from best-params.json").wait_for(timeout=WAIT_MS)
    c = session.controls
    assert wait_until(lambda: abs(c.sliders["gamma"].value - 0.35) < 1e-9)
    assert c.sliders["p_goal"].value == pytest.approx(0.8)
    assert c.iterations.value == 6000
    _planner, _seed, _world, params = session.current_request()
    assert params["gamma"] == pytest.approx(0.35) and params["endpoint_tries"] == 2
    page.close()


def test_a_bad_parameter_file_names_the_option_and_keeps_the_panel(browser, workbench):
    page, session = open_page(browser, workbench)
    before = session.controls.sliders["gamma"].value
    _upload(page, "bad.json", json.dumps({"gamma": 0.3, "p_goal": 7}).encode())
    page.get_by_text("could not load parameters").wait_for(timeout=WAIT_MS)
    page.get_by_text("p_goal", exact=False).first.wait_for(timeout=WAIT_MS)
    assert session.controls.sliders["gamma"].value == before
    page.close()
