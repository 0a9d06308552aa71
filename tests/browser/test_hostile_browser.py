"""Hostile input in a real Chromium (issue 12, acceptance): bad uploads, a scene too big for a
tab, bad option values. Each shows a message in the page, no traceback reaches the page or
the server's terminal, the server stays up, and a fresh tab gets a plan afterwards."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from _helpers import WAIT_MS, open_page, wait_until

pytestmark = pytest.mark.browser


def _big_scene_bytes(n_fruits: int) -> bytes:
    from workbench.scene import dumps_scene, random_scene
    from workbench.scene.model import Sphere

    scene = random_scene(1)
    rng = np.random.default_rng(0)
    target = np.asarray(scene.target.center)
    fruits = []
    while len(fruits) < n_fruits:
        c = rng.uniform([-1.5, -1.5, 0.05], [1.5, 1.5, 1.5])
        if np.linalg.norm(c - target) > 0.3 and np.linalg.norm(c[:2]) > 0.6:
            fruits.append(Sphere(center=tuple(c), radius=0.02))
    return dumps_scene(replace(scene, fruits=tuple(fruits))).encode()


def _upload(page, name: str, data: bytes) -> None:
    page.locator("input[type=file]").first.set_input_files(
        files=[{"name": name, "mimeType": "application/json", "buffer": data}]
    )


def test_hostile_input_leaves_the_server_up_and_a_fresh_tab_plans(browser, workbench, capfd):
    from workbench.scene import dumps_scene
    from workbench.server.limits import MAX_UPLOAD_BYTES

    page, session = open_page(browser, workbench)
    before = session.scene
    uploads = [
        ("junk.json", bytes(range(256)) * 40, "could not load junk.json: not a UTF-8"),
        ("deep.json", b"[" * 100_000 + b"]" * 100_000, "could not load deep.json"),
        ("nan.json", b'{"format": "vsirrt-scene/1", "name": NaN}', "could not load nan.json"),
        ("big.json", _big_scene_bytes(4000), "4004 objects, more than a browser tab takes"),
        ("huge.json", b" " * (MAX_UPLOAD_BYTES + 1), "MB is more than the page reads"),
    ]
    for name, data, shown in uploads:
        _upload(page, name, data)
        page.get_by_text(shown).wait_for(timeout=WAIT_MS)
        assert session.scene is before
    # A name too long for a file: Save scene still writes (a shortened name) and says where.
    long_name = dumps_scene(replace(before, name="n" * 300)).encode()
    _upload(page, "long.json", long_name)
    page.get_by_text("loaded scene").wait_for(timeout=WAIT_MS)
    page.get_by_role("button", name="Save scene").click()
    page.get_by_text("scene saved to").wait_for(timeout=WAIT_MS)
    # Bad option values: P_min above P_max and P_goal (each slider alone is in range).
    row = page.get_by_text("P_min", exact=True).locator(
        "xpath=ancestor::div[.//*[@role='slider']][1]"
    )
    slider = row.get_by_role("slider").first
    slider.focus()
    slider.press("End")
    assert wait_until(lambda: session.controls.sliders["p_min"].value == 1.0)
    page.get_by_role("button", name="Plan").click()
    page.get_by_text("not planned").wait_for(timeout=WAIT_MS)
    # Out-of-range numbers typed into the seed and the iteration count.
    for handle, text in ((session.controls.seed, "-5"), (session.controls.iterations, "1e999")):
        box = page.locator(f"[id='{handle._impl.uuid}']")
        box.fill(text)
        box.press("Enter")
    page.wait_for_timeout(1000)
    assert 0 <= session.controls.seed.value <= 2**31 - 1
    assert 100 <= session.controls.iterations.value <= 500_000
    assert "Traceback" not in page.locator("body").inner_text()
    page.close()

    fresh, fresh_session = open_page(browser, workbench)  # the server is up: a new tab plans
    fresh.get_by_role("button", name="Plan").click()
    fresh.get_by_text("status: success").wait_for(timeout=WAIT_MS)
    assert fresh_session.outcome.success
    assert "Traceback" not in capfd.readouterr().err
    fresh.close()
