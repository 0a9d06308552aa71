"""Plan time in large worlds, world building included: an orchard scene with extra fruits and
branches up to N obstacles in all, placed at random in a 4 x 4 x 2 m box around the robot but
outside the arm's reach (>= 0.75 m from the shoulder), so the planning problem is the scene's
own and only the world grows.

    .venv/bin/python scripts/large_world.py --obstacles 1000 10000 --seed 3
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np

import workbench
from workbench.scene import random_scene
from workbench.scene.model import Capsule, Scene, Sphere

SHOULDER = np.array([0.0, 0.0, 0.1519])
REACH_CLEARANCE = 0.75  # m from the shoulder: farther than the UR3 + gripper can reach


def crowded(scene: Scene, total: int, rng: np.random.Generator) -> Scene:
    """`scene` with fruits and branches (half each) added up to `total` obstacles."""
    extra = total - (1 + len(scene.fruits) + len(scene.branches) + len(scene.boxes))
    fruits, branches = list(scene.fruits), list(scene.branches)
    while extra > 0:
        p = rng.uniform([-2.0, -2.0, 0.0], [2.0, 2.0, 2.0])
        if np.linalg.norm(p - SHOULDER) < REACH_CLEARANCE + 0.25:
            continue
        if extra % 2:
            fruits.append(Sphere(center=tuple(p), radius=float(rng.uniform(0.03, 0.05))))
        else:
            d = rng.normal(size=3)
            q = p + rng.uniform(0.1, 0.2) * d / np.linalg.norm(d)
            branches.append(Capsule(p0=tuple(p), p1=tuple(q), radius=0.015))
        extra -= 1
    return dataclasses.replace(scene, fruits=tuple(fruits), branches=tuple(branches))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--obstacles", type=int, nargs="+", default=[1000, 10000])
    parser.add_argument("--seed", type=int, default=3)
    parser.add_argument("--planner", default="irrt")
    parser.add_argument("--checker", default="kernel")
    args = parser.parse_args()
    workbench.plan(random_scene(args.seed), planner=args.planner, seed=args.seed)  # warm-up
    for n in args.obstacles:
        scene = crowded(random_scene(args.seed), n, np.random.default_rng(n))
        t0 = time.perf_counter()
        result = workbench.plan(scene, planner=args.planner, seed=args.seed, checker=args.checker)
        total = time.perf_counter() - t0
        s = result.stats
        print(
            f"{n} obstacles ({args.checker}): {result.status}, {total:.3f} s in all "
            f"(planning {s.get('planning_time_s', 0):.3f} s, smoothing "
            f"{s.get('smoothing_time_s', 0):.3f} s), coal recheck valid: "
            f"{s.get('coal_recheck_valid')}"
        )


if __name__ == "__main__":
    main()
