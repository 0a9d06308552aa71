"""`workbench bench harvest`: the paper's Table 2 protocol (benchmarks.md).

`runs` picking trials per method on seeded orchard scenes: trial i is `random_scene(seed + i)`
with `pick(..., seed=seed + i)`, so every method meets the same scenes and the same sampled
vision and joint errors. Trials run on the shared executor (`--workers`/`--jobs` processes of
a Dask LocalCluster, or `--scheduler`); each trial is deterministic.
"""

from __future__ import annotations

import argparse
from collections import Counter
from typing import Any

from workbench.bench.common import BenchmarkOutput, progress, summarise
from workbench.sweep.executor import Executor

METHODS = ("rrt", "rrt-star-connect", "informed-rrt-star", "vs-irrt")
# The paper's Table 2: path cost (rad), time per pick (s), success (%).
PAPER = {
    "rrt": (7.88, 20.93, 90.6),
    "rrt-star-connect": (4.23, 34.45, 96.5),
    "informed-rrt-star": (4.40, 23.11, 95.1),
    "vs-irrt": (6.53, 17.79, 98.6),
}
COLUMNS = [
    ("method", "method", "{}"),
    ("runs", "runs", "{}"),
    ("success_rate", "success", "{:.0%}"),
    ("failures", "failures", "{}"),
    ("time_per_pick_mean_s", "time per pick (s)", "{:.2f}"),
    ("cost_mean_rad", "path cost (rad)", "{:.2f}"),
    ("final_error_median_mm", "final error median (mm)", "{:.1f}"),
    ("paper_cost_rad", "paper cost (rad)", "{}"),
    ("paper_time_s", "paper time (s)", "{}"),
    ("paper_success_pct", "paper success (%)", "{}"),
]


def trial(method: str, seed: int, family: str = "orchard") -> dict[str, Any]:
    from workbench.picking import pick
    from workbench.scene import random_scene

    r = pick(random_scene(seed, family=family), method=method, seed=seed)
    cost = None if r.plan is None or not r.plan.success else r.plan.stats["path_cost_rad"]
    return {
        "method": method,
        "seed": seed,
        "success": r.success,
        "failure": r.failure,
        "time_per_pick_s": r.time_per_pick_s,
        "cost_rad": cost,
        "final_error_m": r.final_error_m,
        "estimate_error_m": r.estimate_error_m,
    }


def _trial(args: tuple[str, int, str]) -> dict[str, Any]:
    return trial(*args)


def summarise_method(method: str, records: list[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in records if r["success"]]
    errors = summarise(r["final_error_m"] for r in records if r["final_error_m"] is not None)
    paper = PAPER.get(method, (None, None, None))
    return {
        "method": method,
        "runs": len(records),
        "success_rate": len(ok) / len(records),
        "failures": dict(Counter(r["failure"] for r in records if not r["success"])),
        "time_per_pick_mean_s": summarise(r["time_per_pick_s"] for r in records)["mean"],
        "cost_mean_rad": summarise(r["cost_rad"] for r in records)["mean"],
        "final_error_median_m": errors["median"],
        "final_error_median_mm": None if errors["median"] is None else 1e3 * errors["median"],
        "final_error_p90_m": errors["p90"],
        "estimate_error_median_m": summarise(
            r["estimate_error_m"] for r in records if r["estimate_error_m"] is not None
        )["median"],
        "paper_cost_rad": paper[0],
        "paper_time_s": paper[1],
        "paper_success_pct": paper[2],
    }


def benchmark(
    runs: int,
    seed: int,
    methods,
    jobs: int = 2,
    scheduler: str | None = None,
    *,
    quiet: bool = False,
    family: str = "orchard",
) -> tuple[list, dict]:
    """jobs: worker processes of the executor (`workbench.sweep.executor`; 1: this process),
    or scheduler: an existing Dask cluster's address."""
    tasks = [(m, seed + i, family) for i in range(runs) for m in methods]
    records: dict[str, list] = {m: [] for m in methods}
    with Executor(workers=None if scheduler else jobs, scheduler=scheduler) as executor:
        trials = executor.map(_trial, tasks)
        results = list(progress(trials, "harvest", total=len(tasks), quiet=quiet))
    for r in results:
        records[r["method"]].append(r)
    return [summarise_method(m, records[m]) for m in methods], records


def run(args: argparse.Namespace) -> int:
    if getattr(args, "param", None):
        raise ValueError("--param is not supported by bench harvest (the methods use defaults)")
    runs = args.runs if args.runs is not None else 100
    workers = getattr(args, "workers", None)
    jobs = workers if workers is not None else getattr(args, "jobs", None) or 2
    methods = tuple(getattr(args, "methods", None) or METHODS)
    family = getattr(args, "family", None) or "orchard"
    quiet = getattr(args, "quiet", False)
    scheduler = getattr(args, "scheduler", None)
    rows, records = benchmark(runs, args.seed, methods, jobs, scheduler, quiet=quiet, family=family)
    params = {"runs": runs, "seed": args.seed}
    if family != "orchard":
        params["family"] = family
    out = BenchmarkOutput("harvest", args.out or "out/bench-harvest", params)

    def plot_errors(fig) -> None:
        ax = fig.add_subplot(111)
        data = [
            [1e3 * r["final_error_m"] for r in records[m] if r["final_error_m"] is not None]
            for m in methods
        ]
        ax.boxplot(data, tick_labels=list(methods), showfliers=False)
        ax.axhline(10.0, color="k", lw=0.8, ls="--")
        ax.set_ylabel("final TCP error (mm)")

    paths = out.write(
        rows,
        columns=COLUMNS,
        plots={"final_error": plot_errors},
        title=f"bench harvest: {runs} picking trials per method (paper Table 2 protocol)"
        + ("" if family == "orchard" else f", {family} scenes"),
        extra={"trials": [r for m in methods for r in records[m]]},
    )
    return 0, paths["md"].read_text(encoding="utf-8")
