"""How much of each planner's time is the validity checker they share: `bench peers`' problems,
our planners and OMPL's through the same checker, with the time inside the checker's calls
separated from the planner's own work (plan + smoothing for ours, plan + simplification for
OMPL's: the benchmark's total).

    .venv/bin/python scripts/checker_share.py --runs 50 [--seed 0]

Per planner, over its solved problems, medians of the total, of the time inside the checker
and of the rest, over all problems and over the two kinds `bench peers` separates: those
whose straight start -> X_end motion is free ("straight", the planner need only check it) and
the others ("search"). What it shows: where the checker's share of a planner's time is large,
no planner can be much faster than another through that checker; the floor for a ratio of
totals is (our time in the checker) / (their total). The timing proxy adds a fraction of a
microsecond per call, to every planner alike.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import numpy as np
from plan_profile import TimedChecker

from workbench import planners
from workbench.api import TimingOptions, optimise
from workbench.bench.peers import VARIANTS, _ompl_planner, direct_motion_valid
from workbench.bench.planning import WARM_UP_SEED, orchard_problems, warm_up
from workbench.peers.ompl_adapter import OmplOptions, solve_ompl
from workbench.smoothing import SmoothingOptions

OURS = ("irrt+tuned", "irrt+direct", "rrt-connect")
THEIRS = ("BITstar", "RRTConnect")


def ours(case, row: str) -> tuple[float, float, float, float] | None:
    """(total s, in-checker s, smoothing s, its in-checker s) of our planner `row`: the
    benchmark's timed plan and smoothing. Not `api.solve` (the benchmark's call): after the
    timed part it re-checks the path through the same checker, which the proxy would count."""
    name, params = VARIANTS.get(row, (row, {}))
    problem = case.problem
    problem.world.reset_counters()
    timed = TimedChecker(problem.world)
    raw = planners.PLANNERS[name](planners.make_options(name, **params)).plan(
        problem.space, timed, problem.start, problem.goal, np.random.default_rng(case.seed)
    )
    if not raw.success:
        return None
    planning_checker = timed.seconds
    t0 = time.perf_counter()
    optimise(raw.path, timed, SmoothingOptions(), TimingOptions())
    smoothing = time.perf_counter() - t0
    total = raw.stats.planning_time_s + smoothing
    return total, timed.seconds, smoothing, timed.seconds - planning_checker


def theirs(case, planner: str) -> tuple[float, float, float, float] | None:
    """(total s, in-checker s, simplification s, its in-checker s) of OMPL's `planner`, as
    `bench peers` runs it."""
    problem = case.problem
    problem.world.reset_counters()
    timed = TimedChecker(problem.world)
    base, options = _ompl_planner(planner, OmplOptions())
    r = solve_ompl(
        base, timed, problem.space.lower, problem.space.upper, problem.start, problem.goal,
        options=options, seed=case.seed,
    )  # fmt: skip
    if not r.success:
        return None
    # the simplifier's share of the checker: the same seeded run again without it (OMPL's
    # planners are deterministic under its seed: the same checks up to the simplifier)
    problem.world.reset_counters()
    plan_only = TimedChecker(problem.world)
    solve_ompl(
        base, plan_only, problem.space.lower, problem.space.upper, problem.start, problem.goal,
        options=dataclasses.replace(options, simplifier="none"), seed=case.seed,
    )  # fmt: skip
    total = r.planning_time_s + r.simplification_time_s
    return total, timed.seconds, r.simplification_time_s, timed.seconds - plan_only.seconds


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=50)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    warm_up()
    warm = orchard_problems(1, WARM_UP_SEED, endpoint_tries=1)[0]
    theirs(warm, THEIRS[0])
    cases = orchard_problems(args.runs, args.seed, endpoint_tries=1)
    cases = [c for c in cases if c.problem.endpoint.success]
    straight = [direct_motion_valid(c.problem) for c in cases]
    rows = {row: [] for row in (*OURS, *(f"ompl:{p}" for p in THEIRS))}
    for case in cases:  # every planner on a case before the next case, as `bench peers`
        for row in OURS:
            rows[row].append(ours(case, row))
        for planner in THEIRS:
            rows[f"ompl:{planner}"].append(theirs(case, planner))
    print(
        f"{len(cases)} problems ({sum(straight)} straight, {len(cases) - sum(straight)} search);"
        " medians over the solved ones, ms: total / in the checker / outside (checker share);"
        " smoothing (OMPL: simplification) / its time in the checker"
    )
    for row, records in rows.items():
        cells = []
        for kind, keep in (("all", None), ("straight", True), ("search", False)):
            got = [
                r
                for r, s in zip(records, straight, strict=True)
                if r is not None and (keep is None or s == keep)
            ]
            if not got:
                cells.append(f"{kind} -")
                continue
            a = np.array(got) * 1e3
            total, inside = np.median(a[:, 0]), np.median(a[:, 1])
            outside = np.median(a[:, 0] - a[:, 1])
            share = np.median(a[:, 1] / a[:, 0])
            cells.append(
                f"{kind} {total:.2f} / {inside:.2f} / {outside:.2f} ({share:.0%}); "
                f"smoothing {np.median(a[:, 2]):.2f} / {np.median(a[:, 3]):.2f}"
            )
        print(f"  {row}\n    " + "\n    ".join(cells))


if __name__ == "__main__":
    main()
