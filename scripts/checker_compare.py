"""The same IRRT problems with each validity checker, one after another in one process: success
and plan + smoothing time (median, p90, worst over the successful runs), for same-run ratios.

    .venv/bin/python scripts/checker_compare.py --runs 50 [--checkers kernel spheres coal]
"""

from __future__ import annotations

import argparse

import numpy as np

from workbench.bench.planning import orchard_problems, run_planner, warm_up


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planner", default="irrt")
    parser.add_argument("--checkers", nargs="+", default=["kernel", "spheres", "coal"])
    args = parser.parse_args()
    for checker in args.checkers:
        warm_up(checker)
        cases = orchard_problems(args.runs, args.seed, checker=checker)
        records = [run_planner(case, args.planner, {}) for case in cases]
        times = np.array([r["total_time_s"] for r in records if r["success"]]) * 1e3
        solved = sum(r["success"] for r in records)
        print(
            f"{checker}: {args.planner} solved {solved} / {len(records)}; plan + smoothing "
            f"median {np.median(times):.1f} ms, p90 {np.percentile(times, 90):.1f} ms, "
            f"worst {times.max():.1f} ms",
            flush=True,
        )


if __name__ == "__main__":
    main()
