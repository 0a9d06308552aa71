"""How deep the planning benchmark's "recheck failures" go: for every returned smoothed path
that touches something under coal at 0.01 rad (5x the old 0.05 rad resolution), the deepest
penetration along it (signed distances from coal, every pair, 0.01 rad apart). With the
kernel's certified edges (the default checker) there should be none.

    .venv/bin/python scripts/graze_depth.py --planner irrt --runs 100 [--checker coal]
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


def _endpoint_report(problem) -> str:
    """Which of start and goal this checker calls free, coal's verdict, and (kernel) the
    clearances in mm to the world and between links: where a padded kernel loses a scene."""
    coal = ArmWorld.from_scene(problem.scene)
    parts = []
    for name, q in (("start", problem.start), ("goal", problem.goal)):
        if q is None:
            parts.append(f"{name} none")
            continue
        text = f"{name} {problem.world.is_state_valid(q)}/coal {coal.is_state_valid(q)}"
        if hasattr(problem.world, "clearances"):
            world_mm, self_mm = (1e3 * c for c in problem.world.clearances(q))
            text += f" (kernel world {world_mm:.1f} mm, self {self_mm:.1f} mm)"
        parts.append(text)
    return ", ".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--planner", default="irrt")
    parser.add_argument("--runs", type=int, default=100)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--checker", default="kernel", choices=("kernel", "coal"))
    args = parser.parse_args()
    depths = []
    solved = 0
    for case in orchard_problems(args.runs, args.seed, checker=args.checker):
        result = solve(
            case.problem,
            args.planner,
            make_options(args.planner),
            SmoothingOptions(),
            np.random.default_rng(case.seed),
        )
        solved += result.success
        if not result.success:
            print(f"scene {case.seed}: not solved; {_endpoint_report(case.problem)}")
            continue
        if independent_recheck(case.problem, result.smoothed_path):
            continue
        fine = ArmWorld.from_scene(case.problem.scene, resolution=FINE_RESOLUTION)
        worst, pair = deepest_penetration(fine, result.smoothed_path)
        depths.append(-worst)
        print(f"scene {case.seed}: {1e3 * -worst:.2f} mm deep, {pair[0]} / {pair[1]}")
    deepest = f", deepest {1e3 * max(depths):.2f} mm" if depths else ""
    print(
        f"{args.planner} ({args.checker}): {len(depths)} of {solved} returned smoothed paths "
        f"({args.runs} scenes) touch an obstacle at 0.01 rad{deepest}"
    )


if __name__ == "__main__":
    main()
