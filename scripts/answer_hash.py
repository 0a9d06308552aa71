"""One hash of the planners' answers on `bench planning`'s problems: for each planner and
problem the status, the tree, the raw, shortcut and smoothed paths (their bytes) and the statistics
that are not timings. Two checkouts with the same hash gave the same answers, bit for bit:
the check that a speed-up did not change what the planners return.

    .venv/bin/python scripts/answer_hash.py --runs 50 [--planners irrt rrt-connect]
    PYTHONPATH=/tmp/old .venv/bin/python scripts/answer_hash.py --runs 50   # another checkout
"""

from __future__ import annotations

import argparse
import hashlib

import numpy as np

from workbench.bench.planning import orchard_problems, solve_case


def answer_bytes(result) -> bytes:
    parts = [str(result.status).encode()]
    for path in (result.path, result.shortcut_path, result.smoothed_path):
        parts.append(np.ascontiguousarray(path, dtype=np.float64).tobytes())
    if result.raw is not None:  # the tree, node by node
        parts.append(np.ascontiguousarray(result.raw.tree.nodes, dtype=np.float64).tobytes())
    stats = {k: v for k, v in result.stats.items() if not k.endswith("_s")}
    parts.append(repr(sorted(stats.items())).encode())
    return b"|".join(parts)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planners", nargs="+", default=["irrt", "rrt-connect"])
    args = parser.parse_args()
    digest = hashlib.sha256()
    for case in orchard_problems(args.runs, args.seed):
        for planner in args.planners:
            digest.update(answer_bytes(solve_case(case, planner, {})))
    print(f"{args.runs} problems x {len(args.planners)} planners: {digest.hexdigest()[:8]}")


if __name__ == "__main__":
    main()
