"""The planners' own cost per iteration, with a checker that costs next to nothing: a 6-D joint
box (the UR3's limits) with a ball of configurations in collision between start and goal, and
edges judged by their end state alone. What is left is the loop: sampling, nearest neighbour,
steering, bookkeeping. CPU time (less disturbed by other load than wall time).

    .venv/bin/python scripts/loop_cost.py --runs 20
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from workbench import planners

LOWER = np.array([-2 * math.pi] * 6)
UPPER = np.array([2 * math.pi] * 6)
START = np.zeros(6)
GOAL = np.array([2.0, -1.5, 1.0, 0.5, -1.0, 1.5])
CENTRE_LIST = ((START + GOAL) / 2).tolist()
RADIUS = 1.0


class BallWorld:
    """In collision inside one ball; an edge is free when its end state is (nearly free)."""

    resolution = 0.05

    def is_state_valid(self, x: np.ndarray) -> bool:
        return math.dist(x.tolist(), CENTRE_LIST) > RADIUS

    def is_motion_valid(self, a: np.ndarray, b: np.ndarray) -> bool:
        return math.dist(b.tolist(), CENTRE_LIST) > RADIUS


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--planners", nargs="*", default=["irrt", "rrt", "rrt-connect"])
    parser.add_argument("--max-iterations", type=int, default=3000)
    args = parser.parse_args()
    space = planners.Space(LOWER, UPPER)
    world = BallWorld()
    for name in args.planners:
        iterations, seconds = 0, 0.0
        for seed in range(args.runs):
            planner = planners.make_planner(name, max_iterations=args.max_iterations)
            c0 = time.process_time()
            result = planner.plan(space, world, START, GOAL, np.random.default_rng(seed))
            seconds += time.process_time() - c0
            iterations += result.stats.iterations
        print(
            f"{name:12s} {1e6 * seconds / iterations:6.1f} us CPU per iteration "
            f"({iterations} iterations over {args.runs} runs)"
        )


if __name__ == "__main__":
    main()
