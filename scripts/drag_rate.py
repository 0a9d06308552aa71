"""How often the plan follows a dragged fruit: replans finished during 3 s of dragging.

Starts the server on a free loopback port, opens it in headless Chromium (one tab = one
session), turns on live replanning, and for each of N seeded random orchard scenes moves the
target fruit round a 3 cm circle at 30 Hz for 3 s through the session's `move_target` (what
the gizmo's drag calls, `final=False`: a replan starts whenever none runs). Prints the number
of replans that finished per scene and their median.

    .venv/bin/python scripts/drag_rate.py [--scenes 8] [--seconds 3]
"""

from __future__ import annotations

import argparse
import collections
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from latency import page_session  # noqa: E402  (the sibling script's page)

RATE_HZ = 30.0
RADIUS_M = 0.03


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=8)
    ap.add_argument("--seconds", type=float, default=3.0)
    args = ap.parse_args()

    from workbench.scene import random_scene

    finished = []
    with page_session() as session:
        session.controls.live_replan.value = True
        for seed in range(args.scenes):
            scene = random_scene(seed)
            session.jobs.wait_idle(60)
            session.set_scene(scene, announce=False)
            session.jobs.wait_idle(60)
            centre = np.asarray(scene.target.center)
            first = len(session.jobs.history)
            t0, k = time.perf_counter(), 0
            while time.perf_counter() - t0 < args.seconds:
                a = 2.0 * np.pi * k / (3.0 * RATE_HZ)  # once round in 3 s
                offset = RADIUS_M * np.array([np.cos(a), np.sin(a), 0.0])
                session.move_target(tuple(centre + offset), final=False)
                k += 1
                time.sleep(1.0 / RATE_HZ)
            session.jobs.wait_idle(60)
            states = collections.Counter(j.state.value for j in session.jobs.history[first:])
            finished.append(states["done"])
            print(f"seed {seed}: {k} moves, jobs {dict(states)}", flush=True)
    print(
        f"replans finished in {args.seconds:g} s of dragging: {finished}, "
        f"median {np.median(finished):g}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
