"""IRRT configurations on the problems where a planner must search: how `bench peers`'
`irrt+tuned` row was chosen.

Builds `bench peers`' problems (one X_end each) for scenes first_seed .. first_seed + runs - 1,
keeps those whose straight start -> X_end motion collides, and runs IRRT (plan + shortcut +
B-spline, the benchmark's `run_planner`) with each configuration given as JSON (a list of
option dicts; {} is the default). Prints success, median / p90 total time and median cost
per configuration. The tuned row was chosen on seeds 100-149 and is reported on 0-49.

    .venv/bin/python scripts/irrt_configs.py --first-seed 100 \\
        '[{}, {"step": 0.4}, {"step": 0.4, "gamma": 1.0}, {"step": 0.4, "ellipsoid": false}]'
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from workbench.bench.planning import run_planner, warm_up

sys.path.insert(0, str(Path(__file__).resolve().parent))
from exact_replay import search_cases  # noqa: E402  (the sibling script's problem set)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("configs", help="JSON list of IRRT option dicts")
    ap.add_argument("--first-seed", type=int, default=100)
    ap.add_argument("--runs", type=int, default=50)
    args = ap.parse_args()
    configs = json.loads(args.configs)

    warm_up("kernel")
    search = search_cases(args.runs, args.first_seed)
    print(f"{len(search)} of {args.runs} problems need a search")
    for params in configs:
        records = [run_planner(c, "irrt", params) for c in search]
        ok = [r for r in records if r["success"]]
        times = 1e3 * np.array([r["total_time_s"] for r in ok]) if ok else np.array([np.nan])
        cost = np.median([r["cost"] for r in ok]) if ok else np.nan
        print(
            f"{json.dumps(params)}: success {len(ok)}/{len(records)}, total median "
            f"{np.median(times):.1f} ms, p90 {np.percentile(times, 90):.1f} ms, "
            f"cost {cost:.2f} rad",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
