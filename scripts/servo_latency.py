"""Servo, Cancel, Pick and Record in the real workbench, timed in headless Chromium (issue 13).

Starts the workbench on the demo scene (the full 640 x 480 camera) on a free loopback port,
opens it in Chromium, plans, then measures with the page's own clock (performance.now(), the
button pressed from the page's script, text changes seen by a MutationObserver):

- servo: from pressing Servo to the first streamed camera frame in the page (target <= 1 s),
  and whether the computed approach stays ahead of real time (server side: for every frame,
  the wall time since the first frame minus the simulated time since it; ahead: all <= 0);
- cancel: from pressing Cancel during a servo to "status: cancelled" in the page (<= 0.5 s);
- pick: from pressing Pick to its first streamed frame, and to its final status;
- record: from pressing Record to the "recorded" message (target < 15 s).

Timings depend on the machine's load: run it alone for figures to quote.

    .venv/bin/python scripts/servo_latency.py [--out servo-latency.json] [--skip-record]
"""

from __future__ import annotations

import argparse
import json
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
WAIT_MS = 600_000

# In the page: press a button by its label, noting the time; log every status/frame text change.
SETUP = """() => {
  window.__log = [];
  const keep = (text) => {
    if (text && text.length < 400 && /live frame|status: |recorded /.test(text))
      window.__log.push([performance.now(), text]);
  };
  new MutationObserver((records) => {
    for (const r of records)
      keep(r.type === "characterData" ? r.target.data : r.target.textContent);
  }).observe(document.body, {subtree: true, childList: true, characterData: true});
  window.__press = (label) => {
    const b = Array.from(document.querySelectorAll("button")).find(
      (x) => x.textContent.trim() === label);
    const t = performance.now();
    b.click();
    return t;
  };
}"""


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def first_after(log: list, t0: float, needle: str) -> float | None:
    """Seconds from t0 to the first logged text containing needle (None if none)."""
    times = [t for t, text in log if t >= t0 and needle in text]
    return (min(times) - t0) / 1000 if times else None


def wait_text(page, text: str) -> None:
    page.get_by_text(text).first.wait_for(timeout=WAIT_MS)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=None, help="write the measurements as JSON here")
    ap.add_argument("--skip-record", action="store_true", help="do not time Record")
    args = ap.parse_args()

    import tempfile

    from playwright.sync_api import sync_playwright

    from workbench.server import Workbench

    app = Workbench(host="127.0.0.1", port=free_port(), out_dir=tempfile.mkdtemp())
    out: dict = {}
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
            page = browser.new_page(viewport={"width": 1280, "height": 800})
            page.set_default_timeout(WAIT_MS)
            page.goto(app.url)
            page.wait_for_selector("canvas", timeout=WAIT_MS)
            (session,) = app.wait_for_sessions(1)
            page.evaluate(SETUP)
            page.get_by_role("button", name="Plan").click()
            wait_text(page, "status: success")

            # Servo, timed from the press to the first streamed frame and to the end.
            t0 = page.evaluate("window.__press('Servo')")
            page.wait_for_function(
                "() => window.__log.some(([t, s]) => /status: (converged|timeout|fruit_lost|"
                "collision)/.test(s))",
                timeout=WAIT_MS,
            )
            log = page.evaluate("window.__log")
            res, stream = session.last_servo, session.last_stream
            lag, behind = stream.ahead_of_real_time()
            out["servo"] = {
                "status": res.status.value,
                "frames": res.frames,
                "approach_s": res.time_s,
                "press_to_first_frame_s": first_after(log, t0, "live frame"),
                "press_to_end_s": first_after(log, t0, f"status: {res.status.value}"),
                "server_first_frame_s": stream.first_frame_wall,
                "server_wall_s": stream.log[-1][0] if stream.log else None,
                "max_lag_behind_real_time_s": lag,
                "frames_behind_real_time": behind,
                "ahead_of_real_time_throughout": behind == 0,
            }
            print("servo", json.dumps(out["servo"]), flush=True)

            # Cancel during a servo: press Cancel once the first frame is in the page.
            t_servo = page.evaluate("window.__press('Servo')")
            page.wait_for_function(
                f"() => window.__log.some(([t, s]) => t > {t_servo} && s.includes('live frame'))",
                timeout=WAIT_MS,
            )
            t_cancel = page.evaluate("window.__press('Cancel')")
            page.wait_for_function(
                f"() => window.__log.some(([t, s]) => t > {t_cancel} && "
                "s.includes('status: cancelled'))",
                timeout=WAIT_MS,
            )
            log = page.evaluate("window.__log")
            out["cancel"] = {
                "press_to_cancelled_in_page_s": first_after(log, t_cancel, "cancelled")
            }
            print("cancel", json.dumps(out["cancel"]), flush=True)

            # Pick.
            session.last_pick = None
            t_pick = page.evaluate("window.__press('Pick')")
            deadline = time.monotonic() + WAIT_MS / 1000
            while session.last_pick is None and time.monotonic() < deadline:
                time.sleep(0.2)
            pick = session.last_pick
            wait_text(page, f"status: {pick.status}")
            log = page.evaluate("window.__log")
            out["pick"] = {
                "status": pick.status,
                "press_to_first_frame_s": first_after(log, t_pick, "live frame"),
                "press_to_end_s": first_after(log, t_pick, f"status: {pick.status}"),
                "phases": session.last_stream.phases,
            }
            print("pick", json.dumps(out["pick"]), flush=True)

            if not args.skip_record:
                from playwright.sync_api import TimeoutError as PageTimeout

                t_rec = page.evaluate("window.__press('Record')")
                try:
                    page.wait_for_function(
                        f"() => window.__log.some(([t, s]) => t > {t_rec} && "
                        "s.includes('recorded '))",
                        timeout=WAIT_MS,
                    )
                except PageTimeout:  # keep what was measured; say how long it was given
                    out["record"] = {"press_to_recorded_s": None, "gave_up_after_s": WAIT_MS / 1e3}
                else:
                    log = page.evaluate("window.__log")
                    out["record"] = {"press_to_recorded_s": first_after(log, t_rec, "recorded ")}
                print("record", json.dumps(out["record"]), flush=True)
            browser.close()
    finally:
        app.stop()
    print(json.dumps(out, indent=1))
    if args.out:
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
