"""Servo in a real Chromium, streamed (issue 13, page part): the first camera frame appears in
the page while the servo still runs, and Cancel stops it and leaves the page usable. Order
and state are asserted, never time: the page's own mutation log says what came first."""

from __future__ import annotations

from dataclasses import replace

import pytest
from _helpers import WAIT_MS, open_page, start_workbench

pytestmark = pytest.mark.browser

# Records, in the page, every text node change mentioning a streamed frame or the status.
WATCH = """() => {
  window.__seen = [];
  const keep = (text) => {
    if (text && text.length < 400 && /live frame|status: /.test(text)) window.__seen.push(text);
  };
  new MutationObserver((records) => {
    for (const r of records) {
      keep(r.type === "characterData" ? r.target.data : r.target.textContent);
    }
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
}"""


@pytest.fixture(scope="module")
def small_camera_app():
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


def _planned(page, session) -> None:
    page.get_by_role("button", name="Plan").click()
    page.get_by_text("status: success").wait_for(timeout=WAIT_MS)


def test_the_first_servo_frame_appears_while_the_servo_still_runs(browser, small_camera_app):
    page, session = open_page(browser, small_camera_app)
    _planned(page, session)
    page.evaluate(WATCH)
    page.get_by_role("button", name="Servo").click()
    page.get_by_text("status: converged").wait_for(timeout=WAIT_MS)
    seen = page.evaluate("window.__seen")
    live = [i for i, s in enumerate(seen) if "live frame" in s]
    done = [i for i, s in enumerate(seen) if "status: converged" in s]
    assert live and done, seen[-10:]
    assert live[0] < done[0]  # a streamed frame reached the page before the servo ended
    assert session.last_stream.first_image_frame == 1
    page.close()


def test_cancel_stops_the_servo_and_the_page_plans_again(browser, small_camera_app, monkeypatch):
    """The servo is held at its first progress report (so it is surely running when Cancel
    is pressed: the page is slower than a small-camera servo); pressing Cancel in the page
    lets it go on, and it stops at that report."""
    import threading

    page, session = open_page(browser, small_camera_app)
    _planned(page, session)
    session.last_servo = None
    show, held = session.run_panel.show, threading.Event()

    def hold_until_cancelled(*args, **kwargs):
        job = session.jobs.running
        if not held.is_set() and job is not None:
            held.set()
            for _ in range(int(WAIT_MS / 50)):
                if job.token.cancelled:
                    break
                threading.Event().wait(0.05)
        return show(*args, **kwargs)

    monkeypatch.setattr(session.run_panel, "show", hold_until_cancelled)
    page.get_by_role("button", name="Servo").click()
    page.get_by_text("live frame").first.wait_for(timeout=WAIT_MS)
    assert held.is_set()
    page.get_by_role("button", name="Cancel").click()
    page.get_by_text("status: cancelled").wait_for(timeout=WAIT_MS)
    assert session.last_servo is None and session.jobs.history[-1].state.value == "cancelled"
    _planned(page, session)
    assert session.outcome.success
    page.close()
