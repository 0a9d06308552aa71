"""Is the sphere kernel conservative? Random configurations over random orchard scenes: every
state the kernel calls free must be free under coal (exact); the false-alarm rate is the share
of coal-free states the kernel calls colliding. `--checker spheres`: the padded spheres alone
(false alarms within the padding); `kernel` (default): with the exact fallback, which should
have none.

    .venv/bin/python scripts/conservativeness.py --scenes 20 --states 5000 [--checker spheres]
"""

from __future__ import annotations

import argparse

import numpy as np

from workbench.api import make_robot
from workbench.scene import random_scene
from workbench.world import ArmWorld, checker_class


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=20)
    parser.add_argument("--states", type=int, default=5000, help="per scene")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--checker", default="kernel", choices=("kernel", "spheres"))
    args = parser.parse_args()
    world_type = checker_class(args.checker)
    rng = np.random.default_rng(args.seed)
    missed = false_alarms = coal_free = total = 0
    for i in range(args.scenes):
        scene = random_scene(args.seed + i)
        robot = make_robot(scene)
        kernel, exact = world_type.from_scene(scene, robot), ArmWorld.from_scene(scene, robot)
        qs = rng.uniform(robot.lower, robot.upper, size=(args.states, 6))
        k = np.array([kernel.is_state_valid(q) for q in qs])
        c = np.array([exact.is_state_valid(q) for q in qs])
        missed += int(np.sum(k & ~c))
        false_alarms += int(np.sum(~k & c))
        coal_free += int(c.sum())
        total += len(qs)
        print(f"scene {args.seed + i}: coal free {c.sum()}, kernel free {k.sum()}, "
              f"kernel free but coal colliding {np.sum(k & ~c)}")  # fmt: skip
    print(
        f"checker {args.checker}: {total} states over {args.scenes} scenes: "
        f"{coal_free} free under coal; "
        f"kernel free but coal colliding: {missed} (must be 0); false alarms (kernel colliding, "
        f"coal free): {false_alarms} = {false_alarms / max(coal_free, 1):.1%} of coal-free "
        f"states, {false_alarms / total:.1%} of all"
    )


if __name__ == "__main__":
    main()
