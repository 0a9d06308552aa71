"""Where a plan's time goes: the planning benchmark's orchard problems, one planner, with the
time inside the checker separated from the planner's own loop.

    .venv/bin/python scripts/plan_profile.py --runs 20 --planner irrt
    .venv/bin/python scripts/plan_profile.py --runs 20 --cprofile 25   # plus the top functions

Reports per-plan medians (planning, smoothing, their sum), the time inside the checker's
`is_state_valid` / `is_motion_valid` calls, and the loop's own overhead per iteration:
(planning time - time in checker calls) / iterations. The timing proxy adds well under a
microsecond per check. The machine is shared: use the numbers for direction.
"""

from __future__ import annotations

import argparse
import cProfile
import dataclasses
import io
import pstats
import time

import numpy as np

from workbench import planners
from workbench.api import solve
from workbench.bench.planning import orchard_problems, warm_up
from workbench.planners import make_options, parse_param_strings
from workbench.planners.registry import typed_params
from workbench.smoothing import SmoothingOptions


class TimedChecker:
    """Delegates to a world; accumulates the time spent inside its validity queries (`clock`:
    wall time, or the process's CPU time, less disturbed by other load on a shared machine)."""

    def __init__(self, world, clock=time.perf_counter) -> None:
        self._world = world
        self._clock = clock
        self.seconds = 0.0
        for name in ("first_invalid_motion", "is_path_valid"):
            if hasattr(world, name):
                setattr(self, name, self._timed(getattr(world, name)))

    def _timed(self, fn):
        def call(*args):
            t0 = self._clock()
            try:
                return fn(*args)
            finally:
                self.seconds += self._clock() - t0

        return call

    def is_state_valid(self, q):
        t0 = self._clock()
        try:
            return self._world.is_state_valid(q)
        finally:
            self.seconds += self._clock() - t0

    def is_motion_valid(self, a, b):
        t0 = self._clock()
        try:
            return self._world.is_motion_valid(a, b)
        finally:
            self.seconds += self._clock() - t0

    def __getattr__(self, name):
        return getattr(self._world, name)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planner", default="irrt")
    parser.add_argument("--param", action="append", default=[], help="planner option key=value")
    parser.add_argument("--cprofile", type=int, default=0, help="show the top N functions")
    args = parser.parse_args()
    params = typed_params(args.planner, parse_param_strings(args.param))
    options = make_options(args.planner, **params)
    cases = orchard_problems(args.runs, args.seed)
    warm_up()  # numba's cache loads and the first plan's one-off costs stay out of the numbers
    rows = []
    profiler = cProfile.Profile() if args.cprofile else None
    for case in cases:
        timed = TimedChecker(case.problem.world)
        problem = dataclasses.replace(case.problem, world=timed)
        if profiler:
            profiler.enable()
        t0, c0 = time.perf_counter(), time.process_time()
        result = solve(
            problem,
            args.planner,
            options,
            SmoothingOptions(),
            np.random.default_rng(case.seed),
            seed=case.seed,
        )
        wall, cpu = time.perf_counter() - t0, time.process_time() - c0
        if profiler:
            profiler.disable()
        if not result.success:
            continue
        # the planner alone on the first X_end, to separate its loop from the checker
        # (CPU time: the machine is shared)
        raw_timed = TimedChecker(case.problem.world.copy(), time.process_time)
        t0 = time.process_time()
        raw = planners.PLANNERS[args.planner](options).plan(
            problem.space, raw_timed, problem.start, problem.goal, np.random.default_rng(case.seed)
        )
        raw_wall = time.process_time() - t0
        s = result.stats
        rows.append(
            (
                s["planning_time_s"],
                s["smoothing_time_s"],
                wall,
                timed.seconds,
                s["iterations"],
                s["collision_checks"],
                s["smoothing_collision_checks"],
                raw_wall - raw_timed.seconds,
                raw.stats.iterations,
                cpu,
            )
        )
    a = np.array(rows)
    plan, smooth, wall, in_checker = a[:, 0], a[:, 1], a[:, 2], a[:, 3]
    total = plan + smooth
    print(f"{args.planner} {params or ''}: {len(rows)}/{len(cases)} solved")
    for name, v in (("plan", plan), ("smoothing", smooth), ("plan+smoothing", total)):
        print(
            f"  {name:15s} median {1e3 * np.median(v):7.2f} ms  "
            f"p90 {1e3 * np.quantile(v, 0.9):7.2f} ms"
        )
    print(f"  solve() wall    median {1e3 * np.median(wall):7.2f} ms (incl. result building)")
    print(
        f"  solve() CPU     median {1e3 * np.median(a[:, 9]):7.2f} ms  "
        f"p90 {1e3 * np.quantile(a[:, 9], 0.9):7.2f} ms"
    )
    print(f"  in checker      {100 * in_checker.sum() / wall.sum():5.1f} % of solve() wall time")
    raw_iters = a[:, 8]
    many = raw_iters >= 20
    outside = a[many, 7] / raw_iters[many]
    print(
        f"  loop overhead   median {1e6 * np.median(outside):6.1f} us / iteration, "
        f"mean {1e6 * a[many, 7].sum() / raw_iters[many].sum():6.1f} us "
        f"(CPU time; planner alone, first X_end, outside checker calls; {many.sum()} plans "
        "with >= 20 iterations)"
    )
    print(
        f"  checks          planning median {np.median(a[:, 5]):.0f}, "
        f"smoothing median {np.median(a[:, 6]):.0f}"
    )
    if profiler:
        out = io.StringIO()
        pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(args.cprofile)
        print(out.getvalue())


if __name__ == "__main__":
    main()
