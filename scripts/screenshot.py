"""Screenshot of the workbench for the README: starts the server on a free loopback port, opens
it in /usr/bin/chromium with Playwright, presses Plan (and Servo), closes viser's software-WebGL
notice and saves docs/workbench.png.

    .venv/bin/python scripts/screenshot.py [--out docs/workbench.png] [--no-servo]
"""

from __future__ import annotations

import argparse
import socket
import sys
import time
from pathlib import Path

CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
WAIT_MS = 180_000


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def dismiss_software_webgl_toast(page) -> bool:
    """Close viser's "Software WebGL rendering detected" notification (it never closes by
    itself) with its own close button, as a user would. True if it was there."""
    toast = page.locator(".mantine-Notification-root", has_text="Software WebGL rendering")
    if toast.count() == 0:
        return False
    toast.first.locator("button").first.click()
    toast.first.wait_for(state="detached", timeout=10_000)
    return True


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument(
        "--out", default=str(Path(__file__).resolve().parents[1] / "docs" / "workbench.png")
    )
    ap.add_argument("--no-servo", action="store_true")
    args = ap.parse_args()

    from playwright.sync_api import sync_playwright

    from workbench.server import Workbench

    app = Workbench(host="127.0.0.1", port=free_port())
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1600, "height": 1000})
            page.set_default_timeout(WAIT_MS)
            page.goto(app.url)
            page.wait_for_selector("canvas")
            (session,) = app.wait_for_sessions(1)
            page.get_by_role("button", name="Plan").click()
            page.get_by_text("status: success").wait_for()
            if not args.no_servo:
                page.get_by_role("button", name="Servo").click()
                page.get_by_text("status: converged").wait_for()
            session.jobs.wait_idle(60)
            dismiss_software_webgl_toast(page)
            time.sleep(6)  # let the software renderer draw the last updates
            Path(args.out).parent.mkdir(parents=True, exist_ok=True)
            page.screenshot(path=args.out)
            print(f"wrote {args.out}")
            browser.close()
    finally:
        app.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
