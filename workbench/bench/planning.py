"""`workbench bench planning`: the UR3 in seeded random orchard scenes (benchmarks.md).

Every planner solves the same problems: scene i is `random_scene(seed + i)`, its X_end
candidates are drawn once (the same goals, in the same order, for every planner; a planner
that exhausts its share of the budget moves on to the next, see `workbench.api.solve`), and
each planner's run is seeded with `seed + i`.
Every successful smoothed path is checked again, independently: a fresh world with no broad
phase (every collision pair tested) at a five times finer edge resolution.
"""

from __future__ import annotations

import argparse
import dataclasses
import functools
import logging
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from workbench.api import Problem, make_problem, solve, split_params, typed_plan_params
from workbench.bench import ompl_log
from workbench.bench.common import BenchmarkOutput, progress, summarise
from workbench.endpoint import EndpointOptions
from workbench.fileio import write_text
from workbench.planners import make_options, parse_param_strings
from workbench.scene import random_scene
from workbench.smoothing import SmoothingOptions
from workbench.sweep.executor import Executor
from workbench.world import DEFAULT_CHECKER, checker_class
from workbench.world.arm import ArmWorld

log = logging.getLogger(__name__)

PLANNERS = ("irrt", "rrt", "rrt-connect", "rrt-star", "rrt-star-connect", "informed-rrt-star")
RECHECK_REFINEMENT = 5  # the independent check's resolution is 5x finer

COLUMNS = [
    ("planner", "planner", "{}"),
    ("checker", "checker", "{}"),
    ("runs", "runs", "{}"),
    ("success_rate", "success", "{:.0%}"),
    ("plan_time_median_s", "plan median (ms)", "{:.1f}"),
    ("plan_time_p90_s", "plan p90 (ms)", "{:.1f}"),
    ("total_time_median_s", "plan+smooth median (ms)", "{:.1f}"),
    ("total_time_p90_s", "plan+smooth p90 (ms)", "{:.1f}"),
    ("collision_checks_median", "checks", "{:.0f}"),
    ("samples_median", "samples", "{:.0f}"),
    ("raw_cost_median_rad", "raw cost (rad)", "{:.2f}"),
    ("cost_median_rad", "smoothed cost (rad)", "{:.2f}"),
    ("recheck_failures", "recheck failures", "{}"),
]
_MS_KEYS = ("plan_time_median_s", "plan_time_p90_s", "total_time_median_s", "total_time_p90_s")


@dataclass(frozen=True)
class Case:
    index: int
    seed: int
    problem: Problem


def orchard_problems(
    runs: int, seed: int, endpoint_tries: int | None = None, checker: str = DEFAULT_CHECKER
) -> list[Case]:
    """The benchmark's problems: scene i = random_scene(seed + i), its X_end candidates drawn
    once (every planner meets the same ones). endpoint_tries: None for the pipeline's default;
    checker: the validity checker (`kernel`, `spheres` or `coal`)."""
    options = (
        EndpointOptions()
        if endpoint_tries is None
        else EndpointOptions(endpoint_tries=endpoint_tries)
    )
    cases = []
    for i in range(runs):
        scene = random_scene(seed + i)
        problem = make_problem(
            scene, np.random.default_rng(seed + i), endpoint_options=options, checker=checker
        )
        cases.append(Case(i, seed + i, problem))
    return cases


WARM_UP_SEED = 2  # an orchard scene whose IRRT path needs a B-spline (warm_up)
ENDPOINT_ATOL = 1e-6  # rad: OMPL's goal threshold (peers); our planners end exactly on X_end


def ends_at_start_and_goal(start: np.ndarray, goal: np.ndarray, path: np.ndarray) -> bool:
    return (
        path.shape[0] >= 2
        and bool(np.allclose(path[0], start, atol=ENDPOINT_ATOL, rtol=0.0))
        and bool(np.allclose(path[-1], goal, atol=ENDPOINT_ATOL, rtol=0.0))
    )


def independent_recheck(problem: Problem, path: np.ndarray) -> bool:
    """Every state along `path` at 1/5 of the planning resolution, every collision pair."""
    world = ArmWorld.from_scene(
        problem.scene, resolution=problem.world.resolution / RECHECK_REFINEMENT
    )
    for a, b in zip(path[:-1], path[1:], strict=True):
        n = world.motion_steps(a, b)
        for k in range(n + 1):
            if not world.is_state_valid_all_pairs(a + (k / n) * (b - a)):
                return False
    return True


def solve_case(
    case: Case, planner: str, params: dict[str, Any], smoothing: SmoothingOptions | None = None
):
    """The benchmark's run of `planner` on one case: its options from `params`, its generator
    seeded by the case (the same answer wherever it runs)."""
    return solve(
        case.problem,
        planner,
        make_options(planner, **params),
        smoothing or SmoothingOptions(),
        np.random.default_rng(case.seed),
        seed=case.seed,
    )


def run_planner(
    case: Case, planner: str, params: dict[str, Any], smoothing: SmoothingOptions | None = None
) -> dict[str, Any]:
    result = solve_case(case, planner, params, smoothing)
    record: dict[str, Any] = {
        "success": result.success,
        "status": result.status,
        "checker": result.stats.get("checker", "coal"),
    }
    if result.success:
        s = result.stats
        record.update(
            plan_time_s=s["planning_time_s"],
            total_time_s=s["planning_time_s"] + s["smoothing_time_s"],
            collision_checks=s["collision_checks"],
            samples=s["samples"],
            tree_nodes=s["tree_nodes"],
            raw_cost=s["raw_path_cost_rad"],
            cost=s["path_cost_rad"],
            endpoint_tries=s["endpoint_tries"],
            recheck_ok=ends_at_start_and_goal(case.problem.start, result.goal, result.smoothed_path)
            and independent_recheck(case.problem, result.smoothed_path),
        )
    return record


def summarise_runs(planner: str, records: Sequence[dict[str, Any]]) -> dict[str, Any]:
    ok = [r for r in records if r["success"]]

    def stat(key: str, which: str):
        return summarise(r[key] for r in ok)[which]

    return {
        "planner": planner,
        "checker": "/".join(sorted({r.get("checker", "coal") for r in records})) or None,
        "runs": len(records),
        "success_rate": len(ok) / len(records) if records else None,
        "plan_time_median_s": stat("plan_time_s", "median"),
        "plan_time_p90_s": stat("plan_time_s", "p90"),
        "total_time_median_s": stat("total_time_s", "median"),
        "total_time_p90_s": stat("total_time_s", "p90"),
        "total_time_mean_s": stat("total_time_s", "mean"),
        "collision_checks_median": stat("collision_checks", "median"),
        "samples_median": stat("samples", "median"),
        "raw_cost_median_rad": stat("raw_cost", "median"),
        "cost_median_rad": stat("cost", "median"),
        "cost_mean_rad": stat("cost", "mean"),
        "recheck_failures": sum(1 for r in ok if not r["recheck_ok"]),
        "failures": _count_statuses(records),
    }


def _count_statuses(records: Sequence[dict[str, Any]]) -> dict[str, int]:
    counts: dict[str, int] = {}
    for r in records:
        if not r["success"]:
            counts[r["status"]] = counts.get(r["status"], 0) + 1
    return counts


def benchmark(
    runs: int,
    seed: int,
    planners: Sequence[str],
    params: dict[str, dict[str, Any]] | None = None,
    *,
    endpoint: dict[str, Any] | None = None,
    smoothing: SmoothingOptions | None = None,
    checker: str = DEFAULT_CHECKER,
    workers: int = 1,
    scheduler: str | None = None,
) -> tuple[list[dict[str, Any]], dict[str, list[dict[str, Any]]]]:
    """Rows (one per planner) and the per-run records. params: planner -> its options;
    endpoint: `EndpointOptions` for every problem; smoothing: for every planner; checker:
    the validity checker of every problem; workers / scheduler: the executor's
    (`workbench.sweep.executor`; 1 worker: this process)."""
    params = params or {}
    tasks = [
        (i, seed, tuple(planners), params, endpoint or {}, smoothing, checker) for i in range(runs)
    ]
    records: dict[str, list[dict[str, Any]]] = {p: [] for p in planners}
    with Executor(workers=None if scheduler else workers, scheduler=scheduler) as executor:
        for case_records in progress(executor.map(_case_records, tasks), "planning", total=runs):
            for planner, record in zip(planners, case_records, strict=True):
                records[planner].append(record)
    return [summarise_runs(p, records[p]) for p in planners], records


@functools.cache
def warm_up(checker: str = DEFAULT_CHECKER) -> None:
    """Once per process, before anything is timed: one untimed plan and smoothing with
    `checker`, so that numba's cached kernels are loaded, instead of inside the first timed
    run."""
    warm = orchard_problems(1, WARM_UP_SEED, checker=checker)[0]
    for planner in ("irrt", "rrt-connect"):
        run_planner(warm, planner, {})


def _case_records(task: tuple) -> list[dict[str, Any]]:
    """Case i's records, one per planner: an executor task, so the case is built where it
    runs (the same problem as `orchard_problems(runs, seed)[i]`: it depends on seed + i only)."""
    index, seed, planners, params, endpoint, smoothing, checker = task
    warm_up(checker)
    (case,) = orchard_problems(1, seed + index, **endpoint, checker=checker)
    case = dataclasses.replace(case, index=index)
    return [run_planner(case, p, params.get(p, {}), smoothing) for p in planners]


def parse_bench_params(pairs: Sequence[str]) -> tuple[dict[str, Any], dict, SmoothingOptions]:
    """`--param key=value`: endpoint options (e.g. `endpoint_tries=1`) apply to every problem,
    smoothing switches to every planner, planner options to IRRT, `checker` to every problem
    (read it with `bench_checker`); anything else is refused."""
    typed = typed_plan_params("irrt", parse_param_strings(list(pairs)))
    planner_kw, endpoint_kw, smoothing_kw, timing_kw, pipeline_kw = split_params(typed)
    refused = sorted({**timing_kw, **{k: v for k, v in pipeline_kw.items() if k != "checker"}})
    if refused:
        raise ValueError(f"--param {', '.join(refused)}: not supported by bench planning")
    make_options("irrt", **planner_kw)  # validate before any work
    EndpointOptions(**endpoint_kw)
    return planner_kw, endpoint_kw, SmoothingOptions(**smoothing_kw)


def bench_checker(pairs: Sequence[str]) -> str:
    """The `checker=...` of `--param` (default: the kernel), validated."""
    name = parse_param_strings(list(pairs)).get("checker", DEFAULT_CHECKER)
    checker_class(name)
    return name


def _for_display(row: dict[str, Any]) -> dict[str, Any]:
    shown = dict(row)
    for key in _MS_KEYS:
        if shown.get(key) is not None:
            shown[key] = 1e3 * shown[key]
    return shown


def run(args: argparse.Namespace) -> int:
    runs = args.runs if args.runs is not None else 50
    seed = args.seed if args.seed is not None else 0
    out_dir = args.out or "out/bench-planning"
    planners = tuple(getattr(args, "planners", None) or PLANNERS)
    irrt_kw, endpoint_kw, smoothing = parse_bench_params(getattr(args, "param", None) or [])
    started = ompl_log.now()
    checker = bench_checker(getattr(args, "param", None) or [])
    rows, records = benchmark(
        runs,
        seed,
        planners,
        {"irrt": irrt_kw},
        endpoint=endpoint_kw,
        smoothing=smoothing,
        checker=checker,
        workers=1 if getattr(args, "workers", None) is None else args.workers,
        scheduler=getattr(args, "scheduler", None),
    )
    output = BenchmarkOutput(
        "planning",
        out_dir,
        {
            "runs": runs,
            "seed": seed,
            "planners": planners,
            "checker": checker,
            "irrt_params": irrt_kw,
            "endpoint_params": endpoint_kw,
            "smoothing_params": dataclasses.asdict(smoothing),
        },
    )
    display = [_for_display(r) for r in rows]

    def plot_times(fig) -> None:
        ax = fig.add_subplot(111)
        data = [[1e3 * r["total_time_s"] for r in records[p] if r["success"]] for p in planners]
        ax.boxplot(data, tick_labels=list(planners), showfliers=False)
        ax.set_ylabel("planning + smoothing (ms)")
        ax.set_yscale("log")
        ax.set_title(f"UR3 orchard scenes, {runs} runs")

    def plot_costs(fig) -> None:
        ax = fig.add_subplot(111)
        data = [[r["cost"] for r in records[p] if r["success"]] for p in planners]
        ax.boxplot(data, tick_labels=list(planners), showfliers=False)
        ax.set_ylabel("smoothed joint path cost (rad)")

    paths = output.write(
        rows,
        columns=COLUMNS,
        plots={"planning_time": plot_times, "path_cost": plot_costs},
        title=f"bench planning: UR3, {runs} random orchard scenes",
        extra={"display_rows": display},
    )
    _rewrite_markdown_in_ms(paths["md"], output, display)
    ompl_log.write(
        out_dir,
        "bench-planning",
        records,
        seed=seed,
        started=started,
        params=output.params,
        machine=output.machine,
        settings={"irrt": irrt_kw},
    )
    return 0, paths["md"].read_text(encoding="utf-8")


def _rewrite_markdown_in_ms(md_path, output: BenchmarkOutput, display_rows) -> None:
    from workbench.bench.common import markdown_table

    text = md_path.read_text(encoding="utf-8").splitlines()
    header = [line for line in text[:3]]
    write_text(
        md_path, "\n".join([*header, "", markdown_table(display_rows, COLUMNS), ""]), "--out"
    )
