"""Screenshots of the workbench for the README: starts the server on a free loopback port, opens
it in /usr/bin/chromium with Playwright and saves, in --out-dir (default docs/):

- `workbench.png`: after Plan (the tree, the three paths, the ellipsoid, the X_end shell);
- `workbench-servo.png`: after Servo (the Camera panel with its image and plots);
- `workbench-ab.png`: after Compare A/B (rrt against irrt, both paths, statistics side by side).

Each is written as an 8-bit palette PNG (small enough for the README).

    .venv/bin/python scripts/screenshot.py [--out-dir docs] [--only plan,servo,ab]
"""

from __future__ import annotations

import argparse
import io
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
WAIT_MS = 900_000  # generous: a loaded 2-core machine servos slowly
SHOTS = ("plan", "servo", "ab")
FILES = {"plan": "workbench.png", "servo": "workbench-servo.png", "ab": "workbench-ab.png"}


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def dismiss_software_webgl_toast(page) -> bool:
    """Close viser's "Software WebGL rendering detected" notification with its own close
    button, as a user would, if it is still there. True if it was."""
    toast = page.locator(".mantine-Notification-root", has_text="Software WebGL rendering")
    if toast.count() == 0:
        return False
    toast.first.locator("button").first.click()
    toast.first.wait_for(state="detached", timeout=10_000)
    return True


def save_small_png(png: bytes, path: Path) -> int:
    """Write a screenshot as a 256-colour PNG; returns its size in bytes."""
    from PIL import Image

    img = Image.open(io.BytesIO(png)).convert("RGB")
    img.quantize(colors=256, method=Image.Quantize.FASTOCTREE).save(path, optimize=True)
    return path.stat().st_size


def settle(page, session) -> None:
    session.jobs.wait_idle(600)
    dismiss_software_webgl_toast(page)
    time.sleep(8)  # let the software renderer draw the last updates


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out-dir", default=str(Path(__file__).resolve().parents[1] / "docs"))
    ap.add_argument("--only", default=",".join(SHOTS), help="comma-separated: plan,servo,ab")
    args = ap.parse_args()
    only = [s for s in args.only.split(",") if s]
    bad = [s for s in only if s not in SHOTS]
    if bad:
        ap.error(f"--only: unknown shot(s) {bad}; choose from {SHOTS}")
    out_dir = Path(args.out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)

    from playwright.sync_api import sync_playwright

    from workbench.server import Workbench

    app = Workbench(host="127.0.0.1", port=free_port(), out_dir="/tmp/workbench-screenshots")
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1600, "height": 1000})
            page.set_default_timeout(WAIT_MS)
            page.goto(app.url)
            page.wait_for_selector("canvas")
            (session,) = app.wait_for_sessions(1)

            def shot(name: str) -> None:
                settle(page, session)
                path = out_dir / FILES[name]
                size = save_small_png(page.screenshot(), path)
                print(f"wrote {path} ({size / 1e3:.0f} kB)")

            page.get_by_role("button", name="Plan").click()
            page.get_by_text("status: success").wait_for()
            if "plan" in only:
                shot("plan")
            if "servo" in only:
                page.get_by_role("button", name="Servo").click()
                page.get_by_text("status: converged").wait_for()
                shot("servo")
            if "ab" in only:
                page.get_by_text("A/B comparison").click()  # open the folder
                page.get_by_role("button", name="Compare A/B").click()
                page.get_by_text("status: compared").wait_for()
                shot("ab")
            browser.close()
    finally:
        app.stop()
    return 0


if __name__ == "__main__":
    sys.exit(main())
