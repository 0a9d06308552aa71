"""How deep the planning benchmark's "recheck failures" go: for every smoothed path that is
valid at the planners' 0.05 rad edge resolution but touches something at a finer one, the
deepest penetration along it (signed distances from coal, every pair, 0.01 rad apart).

    .venv/bin/python scripts/graze_depth.py --planner irrt --runs 100
"""

from __future__ import annotations

import argparse

import numpy as np
import pinocchio as pin

from workbench.api import solve
from workbench.bench.planning import independent_recheck, orchard_problems
from workbench.planners import make_options
from workbench.smoothing import SmoothingOptions
from workbench.world.arm import ArmWorld

FINE_RESOLUTION = 0.01  # rad between the states examined


def deepest_penetration(world: ArmWorld, path: np.ndarray) -> tuple[float, tuple[str, str]]:
    """The most negative signed distance (m) over the states of `path` that collide, with the
    pair of geometry names it belongs to."""
    gm, gd = world.geometry_model, world.geometry_data
    for request in gd.distanceRequests:
        request.enable_signed_distance = True
    worst, pair = np.inf, ("", "")
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = world.motion_steps(a, b)
        for k in range(n + 1):
            q = a + (k / n) * (b - a)
            if world.is_state_valid_all_pairs(q):
                continue
            pin.computeDistances(world.robot.model, world.robot.data, gm, gd, q)
            distances = [result.min_distance for result in gd.distanceResults]
            i = int(np.argmin(distances))
            if distances[i] < worst:
                cp = gm.collisionPairs[i]
                worst = distances[i]
                pair = (gm.geometryObjects[cp.first].name, gm.geometryObjects[cp.second].name)
    return worst, pair


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="irrt")
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    depths = []
    for case in orchard_problems(args.runs, args.seed):
        result = solve(
            case.problem,
            args.planner,
            make_options(args.planner),
            SmoothingOptions(),
            np.random.default_rng(case.seed),
        )
        if not result.success or independent_recheck(case.problem, result.smoothed_path):
            continue
        fine = ArmWorld.from_scene(case.problem.scene, resolution=FINE_RESOLUTION)
        worst, pair = deepest_penetration(fine, result.smoothed_path)
        depths.append(-worst)
        print(f"scene {case.seed}: {1e3 * -worst:.2f} mm deep, {pair[0]} / {pair[1]}")
    deepest = f", deepest {1e3 * max(depths):.2f} mm" if depths else ""
    print(f"{args.planner}: {len(depths)} of {args.runs} smoothed paths graze{deepest}")


if __name__ == "__main__":
    main()
