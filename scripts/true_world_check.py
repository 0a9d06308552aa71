"""Plan in the perceived world on N random scenes and count how many returned paths are valid
in the true scene (issue 12, item 6): `stats.true_world_valid` of every result.

    .venv/bin/python scripts/true_world_check.py --scenes 20 --first-seed 1
"""

from __future__ import annotations

import argparse
import collections
import json

import workbench
from workbench.scene import random_scene


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=1)
    parser.add_argument("--planner", default="irrt")
    args = parser.parse_args()
    counts: collections.Counter[str] = collections.Counter()
    for seed in range(args.first_seed, args.first_seed + args.scenes):
        result = workbench.plan(random_scene(seed), planner=args.planner, seed=1, world="perceived")
        valid = result.stats.get("true_world_valid", "missing")
        contact = result.stats.get("true_world_contact")
        counts[f"{result.status}/true_world_valid={valid}"] += 1
        where = (
            ""
            if not contact
            else f" {contact['link']} - {contact['obstacle']} t={contact['t']:.3f}"
        )
        print(f"scene {seed}: {result.status}, true_world_valid={valid}{where}", flush=True)
    print(json.dumps(dict(counts), indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
