"""Wall time of `workbench pick SCENE --method vs-irrt` from the shell (start-up included) on
seeded random scenes, and, against another checkout (e.g. the commit before the compiled
renderer), whether the picks came out the same: success, final error, trajectory.

    .venv/bin/python scripts/pick_wall.py --scenes 10 --seed 0
    git archive 4991fad | tar -x -C /tmp/old      # the round-1 renderer
    .venv/bin/python scripts/pick_wall.py --scenes 10 --seed 0 --against /tmp/old

The other checkout runs with this one's virtual environment (PYTHONPATH points at it).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from workbench.scene import random_scene
from workbench.scene.io import save_scene

ROOT = Path(__file__).resolve().parents[1]


def timed_pick(scene_path: Path, out: Path, code: Path, method: str) -> float:
    env = dict(os.environ, PYTHONPATH=str(code))
    cmd = [sys.executable, "-m", "workbench", "pick", str(scene_path), "--method", method]
    cmd += ["--json", str(out)]
    t0 = time.perf_counter()
    subprocess.run(cmd, env=env, cwd=code, capture_output=True, check=False)
    return time.perf_counter() - t0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10)
    parser.add_argument("--seed", type=int, default=0, help="first scene seed")
    parser.add_argument("--method", default="vs-irrt")
    parser.add_argument("--against", type=Path, default=None, help="another checkout")
    args = parser.parse_args()

    walls, other_walls, rows = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        for seed in range(args.seed, args.seed + args.scenes):
            scene_path = Path(tmp) / f"orchard-{seed}.json"
            save_scene(random_scene(seed), scene_path)
            mine = Path(tmp) / f"new-{seed}.json"
            walls.append(timed_pick(scene_path, mine, ROOT, args.method))
            doc = json.loads(mine.read_text())["pick"]
            line = (
                f"scene {seed}: {walls[-1]:.2f} s, "
                f"{'success' if doc['success'] else doc['failure']}, "
                f"final error {1e3 * (doc['final_error_m'] or float('nan')):.3f} mm"
            )
            if args.against is not None:
                theirs = Path(tmp) / f"old-{seed}.json"
                other_walls.append(timed_pick(scene_path, theirs, args.against, args.method))
                old = json.loads(theirs.read_text())["pick"]
                a, b = np.array(doc["trajectory"]), np.array(old["trajectory"])
                same_shape = a.shape == b.shape
                traj = float(np.abs(a - b).max()) if same_shape and a.size else float("nan")
                err = (
                    abs(doc["final_error_m"] - old["final_error_m"])
                    if doc["final_error_m"] is not None and old["final_error_m"] is not None
                    else None
                )
                rows.append((doc["success"] == old["success"], same_shape, traj, err))
                line += (
                    f" | other {other_walls[-1]:.2f} s, same outcome "
                    f"{doc['success'] == old['success']}, trajectory rows {a.shape[0]} vs "
                    f"{b.shape[0]}, max |dq| {traj:.3g}, final error diff "
                    f"{'-' if err is None else f'{err:.3g} m'}"
                )
            print(line, flush=True)
    print(f"median wall time: {np.median(walls):.2f} s (max {max(walls):.2f} s)")
    if other_walls:
        print(f"other checkout:   {np.median(other_walls):.2f} s (max {max(other_walls):.2f} s)")
        print(
            f"same outcome in {sum(r[0] for r in rows)}/{len(rows)}, same trajectory length in "
            f"{sum(r[1] for r in rows)}/{len(rows)}, worst max |dq| "
            f"{max((r[2] for r in rows), default=float('nan')):.3g} rad"
        )


if __name__ == "__main__":
    main()
