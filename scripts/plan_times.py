"""Per-problem plan + smoothing times of one planner on the planning benchmark's orchard
problems, as JSON on stdout: one [wall ms or null if unsolved, CPU ms] pair per problem. The
building block of `scripts/ab_planning.sh` (two checkouts, alternating runs).

    .venv/bin/python scripts/plan_times.py [planner] [runs]

`planner` may also be one of `bench peers`' variants (`irrt+direct`: IRRT trying the straight
motion first); those run on the peers' problems (one X_end candidate each).
"""

from __future__ import annotations

import json
import sys
import time

from workbench.bench.peers import VARIANTS
from workbench.bench.planning import orchard_problems, run_planner, warm_up


def main() -> None:
    planner = sys.argv[1] if len(sys.argv) > 1 else "irrt"
    runs = int(sys.argv[2]) if len(sys.argv) > 2 else 50
    name, params = VARIANTS.get(planner, (planner, {}))
    warm_up("kernel")
    out = []
    for case in orchard_problems(runs, 0, endpoint_tries=1 if planner in VARIANTS else None):
        t0 = time.process_time()
        record = run_planner(case, name, params)
        cpu = time.process_time() - t0
        out.append([record["total_time_s"] * 1e3 if record["success"] else None, cpu * 1e3])
    print(json.dumps(out))


if __name__ == "__main__":
    main()
