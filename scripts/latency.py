"""Latency from a fruit move to the new smoothed path drawn, in the real workbench.

Starts the server on a free loopback port, opens it in headless Chromium (one tab = one
session), and for each of N seeded random orchard scenes moves the target fruit by a few
centimetres through the session's `move_target` (what the gizmo's release calls). Timestamps
are server-side: from the request (before the job is queued) to the moment the smoothed path,
tree and status have been handed to viser. Prints the median and p90 and writes a JSON record.

    .venv/bin/python scripts/latency.py [--scenes 20] [--out docs/latency.json]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import socket
import sys
from pathlib import Path

import numpy as np

CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
OFFSETS = np.array([[0, 0, 0.03], [0, 0.03, 0], [0.03, 0, 0], [0, -0.03, 0], [0, 0, -0.03]])


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@contextlib.contextmanager
def page_session():
    """The workbench served on a free loopback port and opened in headless Chromium (one tab):
    yields that tab's session; the browser and the server are stopped afterwards."""
    from playwright.sync_api import sync_playwright

    from workbench.server import Workbench

    app = Workbench(host="127.0.0.1", port=free_port())
    try:
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path="/usr/bin/chromium", args=CHROMIUM_ARGS)
            try:
                page = browser.new_page(viewport={"width": 1280, "height": 800})
                page.goto(app.url)
                page.wait_for_selector("canvas", timeout=120_000)
                (session,) = app.wait_for_sessions(1)
                yield session
            finally:
                browser.close()
    finally:
        app.stop()


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=20)
    ap.add_argument("--first-seed", type=int, default=0)
    ap.add_argument("--out", default=None, help="write the measurements as JSON here")
    args = ap.parse_args()

    from workbench.scene import random_scene, validate_scene

    rows = []
    with page_session() as session:
        for seed in range(args.first_seed, args.first_seed + args.scenes):
            scene = random_scene(seed)
            session.jobs.wait_idle(60)
            session.set_scene(scene, announce=False)
            center = np.asarray(scene.target.center)
            for off in OFFSETS:
                moved = scene.with_target(tuple(center + off))
                try:
                    validate_scene(moved)
                except ValueError:
                    continue
                job = session.move_target(tuple(center + off), final=True)
                job.wait(300)
                t = session.timings[-1]
                out = session.outcome
                rows.append(
                    {
                        "seed": seed,
                        "status": t.status,
                        "latency_s": None if t.drawn is None else t.drawn - t.requested,
                        "planning_s": out.stats.get("planning_time_s") if out else None,
                        "smoothing_s": out.stats.get("smoothing_time_s") if out else None,
                        "endpoint_s": out.stats.get("endpoint_time_s") if out else None,
                        "tree_nodes": out.stats.get("tree_nodes") if out else None,
                    }
                )
                lat = rows[-1]["latency_s"]
                shown = "not drawn (the plan was lost)" if lat is None else f"{lat:.3f} s"
                print(f"seed {seed:3d}: {t.status or 'no result':18s} {shown}", flush=True)
                break
    ok = [r["latency_s"] for r in rows if r["status"] == "success"]
    lat = np.array([r["latency_s"] for r in rows if r["latency_s"] is not None])
    summary = {
        "runs": len(rows),
        "success": len(ok),
        "latency_median_s": float(np.median(lat)) if len(lat) else None,
        "latency_p90_s": float(np.percentile(lat, 90)) if len(lat) else None,
        "success_latency_median_s": float(np.median(ok)) if ok else None,
        "success_latency_p90_s": float(np.percentile(ok, 90)) if ok else None,
    }
    print(json.dumps(summary, indent=1))
    if args.out:
        Path(args.out).write_text(json.dumps({"summary": summary, "rows": rows}, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
