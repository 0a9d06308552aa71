"""Cost of a state check and of an edge check (0.2 rad, the IRRT step) on random orchard scenes,
against the true primitives and against the octree the start camera perceives.

    .venv/bin/python scripts/collision_cost.py --scenes 10
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from workbench.api import make_robot
from workbench.perceive import perceive_points
from workbench.scene import random_scene
from workbench.world import ArmWorld


def median_us(fn, items) -> float:
    times = []
    for item in items:
        t0 = time.perf_counter()
        fn(*item) if isinstance(item, tuple) else fn(item)
        times.append(time.perf_counter() - t0)
    return 1e6 * float(np.median(times))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=10)
    parser.add_argument("--states", type=int, default=2000)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    rows = {"true": ([], []), "octree": ([], [])}
    for i in range(args.scenes):
        scene = random_scene(i)
        robot = make_robot(scene)
        true_world = ArmWorld.from_scene(scene, robot)
        points = perceive_points(scene, robot, np.array(scene.robot.start), None)
        worlds = {"true": true_world, "octree": true_world.with_octree(points, voxel=0.02)}
        qs = rng.uniform(robot.lower, robot.upper, size=(args.states, 6))
        for name, world in worlds.items():
            valid = [q for q in qs if world.is_state_valid(q)][:500]
            fresh = world.copy()  # no remembered states
            rows[name][0].append(median_us(fresh.is_state_valid, valid))
            edges = []
            for q in valid:
                d = rng.normal(size=6)
                edges.append((q, q + 0.2 * d / np.linalg.norm(d)))
            fresh = world.copy()
            rows[name][1].append(median_us(fresh.is_motion_valid, edges))
    for name, (state, edge) in rows.items():
        print(
            f"{name:6s}: state check {np.median(state):6.1f} us, "
            f"edge check (0.2 rad) {np.median(edge):6.1f} us  (median over {args.scenes} scenes)"
        )


if __name__ == "__main__":
    main()
