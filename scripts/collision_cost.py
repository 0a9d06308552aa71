"""Cost of a state check and of an edge check (0.2 rad, the IRRT step) on random orchard scenes,
against the true primitives and against the octree the start camera perceives, for both
checkers: the sphere kernel (certified edges) and coal (discretised at 0.05 rad).

    .venv/bin/python scripts/collision_cost.py --scenes 10
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from workbench.api import make_robot
from workbench.perceive import perceive_points
from workbench.scene import random_scene
from workbench.world import ArmWorld, KernelWorld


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
    names = [f"{c} {w}" for c in ("kernel", "coal") for w in ("true", "octree")]
    rows = {name: ([], []) for name in names}
    warm = KernelWorld(make_robot(random_scene(0)), [])  # load the compiled code once
    warm.is_state_valid(np.zeros(6)), warm.is_motion_valid(np.zeros(6), np.full(6, 0.1))
    for i in range(args.scenes):
        scene = random_scene(i)
        robot = make_robot(scene)
        points = perceive_points(scene, robot, np.array(scene.robot.start), None)
        worlds = {}
        for checker, cls in (("kernel", KernelWorld), ("coal", ArmWorld)):
            true_world = cls.from_scene(scene, robot)
            worlds[f"{checker} true"] = true_world
            worlds[f"{checker} octree"] = true_world.with_octree(points, voxel=0.02)
        qs = rng.uniform(robot.lower, robot.upper, size=(args.states, 6))
        directions = rng.normal(size=(500, 6))
        for name, world in worlds.items():
            # The same states for both checkers: those coal calls free.
            exact = worlds["coal " + name.split()[1]]
            valid = [q for q in qs if exact.is_state_valid(q)][:500]
            fresh = world.copy()  # no remembered states
            rows[name][0].append(median_us(fresh.is_state_valid, valid))
            edges = [
                (q, q + 0.2 * d / np.linalg.norm(d))
                for q, d in zip(valid, directions, strict=False)
            ]
            fresh = world.copy()
            rows[name][1].append(median_us(fresh.is_motion_valid, edges))
    for name, (state, edge) in rows.items():
        print(
            f"{name:13s}: state check {np.median(state):6.1f} us, "
            f"edge check (0.2 rad) {np.median(edge):6.1f} us  (median over {args.scenes} scenes)"
        )


if __name__ == "__main__":
    main()
