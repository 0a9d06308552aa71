"""The exact fallback's edge calls on `bench peers`' search problems, recorded once and
replayed: the same calls for two builds of the compiled fallback (workbench.kernel.certify),
their verdicts compared and their time measured.

    .venv/bin/python scripts/exact_replay.py record /tmp/exact_calls.npy
    .venv/bin/python scripts/exact_replay.py replay /tmp/exact_calls.npy [repeats]
    PYTHONPATH=/tmp/other .venv/bin/python scripts/exact_replay.py replay /tmp/exact_calls.npy

`record` plans IRRT (plan + shortcut + B-spline) on the problems of scenes 0-49 whose
straight motion collides and keeps every call of the fallback's edge check (problem, q0, q1,
the touched t, the verdict). `replay` rebuilds the same problems (deterministic) and calls the
fallback again: JSON with the number of calls, how many verdicts agree with the recording,
and the best time over the repeats.
"""

from __future__ import annotations

import json
import sys
import time

import numpy as np

import workbench.world.exact as exact
from workbench.bench.peers import direct_motion_valid
from workbench.bench.planning import orchard_problems, warm_up


def search_cases(runs: int = 50, first_seed: int = 0):
    """`bench peers`' problems of scenes first_seed .. first_seed + runs - 1 (one X_end each)
    whose straight start -> X_end motion collides: those where a planner must search."""
    cases = orchard_problems(runs, first_seed, endpoint_tries=1)
    return [c for c in cases if not direct_motion_valid(c.problem)]


def record(path: str) -> None:
    from workbench.api import solve
    from workbench.planners import make_options
    from workbench.smoothing import SmoothingOptions

    cases = search_cases()  # before the calls are kept: its straight-motion checks are not
    rows: list[tuple] = []
    current = [0]
    original = exact.CompiledFallback.is_motion_valid

    def kept(self, q0, q1, touched=None):
        verdict = original(self, q0, q1, touched)
        t = -1.0 if touched is None else touched
        rows.append((current[0], *q0, *q1, t, verdict))
        return verdict

    exact.CompiledFallback.is_motion_valid = kept
    for i, case in enumerate(cases):
        current[0] = i
        rng = np.random.default_rng(case.seed)
        solve(case.problem, "irrt", make_options("irrt"), SmoothingOptions(), rng, seed=case.seed)
    np.save(path, np.array(rows))
    print(f"recorded {len(rows)} calls")


def replay(path: str, repeats: int) -> None:
    recorded = np.load(path)
    fallbacks = [c.problem.world._exact for c in search_cases()]
    calls = [
        (fallbacks[int(r[0])], r[1:7].copy(), r[7:13].copy(), None if r[13] < 0 else float(r[13]))
        for r in recorded
    ]
    for f in fallbacks:  # each pass as the plans made it: from fresh worlds
        f.reset_counters()
    verdicts = [f.is_motion_valid(a, b, t) for f, a, b, t in calls]
    agree = sum(v == bool(r[14]) for v, r in zip(verdicts, recorded, strict=True))
    best = np.inf
    for _ in range(repeats):
        for f in fallbacks:
            f.reset_counters()
        t0 = time.perf_counter()
        for f, a, b, t in calls:
            f.is_motion_valid(a, b, t)
        best = min(best, time.perf_counter() - t0)
    print(
        json.dumps(
            {
                "calls": len(calls),
                "agree": int(agree),
                "free": int(sum(verdicts)),
                "best_s": round(best, 4),
            }
        )
    )


def main() -> int:
    mode, path = sys.argv[1], sys.argv[2]
    warm_up("kernel")
    if mode == "record":
        record(path)
    else:
        replay(path, int(sys.argv[3]) if len(sys.argv) > 3 else 3)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
