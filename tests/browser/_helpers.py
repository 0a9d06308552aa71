"""Helpers for the real-browser tests: an in-process workbench on a free loopback port and
Debian's Chromium driven by Playwright (SwiftShader WebGL: slow, so waits are generous and no
assertion is ever made on time)."""

from __future__ import annotations

import socket
import time
from pathlib import Path

CHROMIUM = Path("/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
WAIT_MS = 120_000  # page waits: the software renderer draws 3-5 frames a second


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_until(predicate, timeout: float = 120.0, interval: float = 0.1) -> bool:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if predicate():
            return True
        time.sleep(interval)
    return bool(predicate())


def start_workbench(scene=None):
    """The workbench on a free loopback port, writing its files into a fresh temp directory."""
    import tempfile

    from workbench.server import Workbench

    out_dir = tempfile.mkdtemp(prefix="workbench-browser-")
    return Workbench(host="127.0.0.1", port=free_port(), scene=scene, out_dir=out_dir)


def open_page(browser, app):
    """A new tab on the workbench, once its canvas is there; returns (page, session)."""
    before = set(app.sessions)
    page = browser.new_page(viewport={"width": 1280, "height": 800})
    page.set_default_timeout(WAIT_MS)
    page.goto(app.url)
    page.wait_for_selector("canvas", timeout=WAIT_MS)
    assert wait_until(lambda: set(app.sessions) - before), "no session for the new tab"
    (client_id,) = set(app.sessions) - before
    return page, app.sessions[client_id]
