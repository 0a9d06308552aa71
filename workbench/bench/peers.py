"""`workbench bench peers`: the planning benchmark's problems through OMPL (benchmarks.md).

The answer to "why not just use OMPL?", measured in one run on one machine: OMPL's RRT,
RRTConnect, RRTstar, InformedRRTstar and BITstar (via `workbench.peers.ompl_adapter`, with our
own state and motion validity at our resolution) and our planners solve the same problems as
`bench planning` (scene i = random_scene(seed + i), X_end chosen once, every run seeded with
seed + i). OMPL's planners are given one goal, so ours are too: here no planner moves on to
another X_end candidate when its budget runs out (`endpoint_tries=1`). Our total time is
planning + greedy shortcut + B-spline smoothing; OMPL's is planning + its PathSimplifier
(`simplify-max` by default). Every successful final path is checked again by the planning
benchmark's independent all-pairs recheck, and must start at the start and end at X_end.
`ratio_to_best_ompl` = our total-time median / the smallest OMPL total-time median (< 1: we
are faster).
"""

from __future__ import annotations

import argparse
import logging
from collections.abc import Sequence
from typing import Any

import numpy as np

from workbench.fileio import write_text
from workbench.peers import INSTALL_HINT, ompl_available

log = logging.getLogger(__name__)

OURS = (
    "irrt",
    "irrt+direct",
    "irrt+tuned",
    "rrt-connect",
    "rrt",
    "rrt-star",
    "informed-rrt-star",
)
OURS_ASYMPTOTICALLY_OPTIMAL = ("rrt-star", "informed-rrt-star")
# Rows that are a planner with options: "irrt+direct" first tries the straight motion, as
# BIT* does (`try_direct`, off in the paper's IRRT). "irrt+tuned" is our fastest IRRT
# configuration: also a 0.4 rad step (the spec's default is 0.2) and a round ellipsoid
# (gamma = 1; default 0.5), chosen on other problems (seeds 100-149, README "Against OMPL").
TUNED = {"try_direct": True, "step": 0.4, "gamma": 1.0}
VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "irrt+direct": ("irrt", {"try_direct": True}),
    "irrt+tuned": ("irrt", TUNED),
}
# OMPL rows with options, so that a step we tune is tuned for OMPL too: its RRTConnect with
# the tuned row's step as its range (BIT* has no range).
OMPL_VARIANTS: dict[str, tuple[str, dict[str, Any]]] = {
    "RRTConnect+range0.4": ("RRTConnect", {"step": TUNED["step"]}),
}
DEFAULT_RUNS = 50
DEFAULT_BUDGET_S = 1.0
DEFAULT_TIME_LIMIT_S = 10.0

COLUMNS = [
    ("planner", "planner", "{}"),
    ("checker", "checker", "{}"),
    ("mode", "mode", "{}"),
    ("runs", "runs", "{}"),
    ("success_rate", "success", "{:.0%}"),
    ("plan_time_median_s", "plan median (ms)", "{:.1f}"),
    ("plan_time_p90_s", "plan p90 (ms)", "{:.1f}"),
    ("total_time_median_s", "total median (ms)", "{:.1f}"),
    ("total_time_p90_s", "total p90 (ms)", "{:.1f}"),
    ("collision_checks_median", "checks", "{:.0f}"),
    ("samples_median", "samples", "{:.0f}"),
    ("raw_cost_median_rad", "raw cost (rad)", "{:.2f}"),
    ("cost_median_rad", "final cost (rad)", "{:.2f}"),
    ("recheck_failures", "recheck failures", "{}"),
    ("ratio_to_best_ompl", "total / best OMPL", "{:.2f}"),
]
_MS_KEYS = ("plan_time_median_s", "plan_time_p90_s", "total_time_median_s", "total_time_p90_s")


def ompl_name(planner: str) -> str:
    return f"ompl:{planner}"


def run_ompl(case, planner: str, options) -> dict[str, Any]:
    """One OMPL run on the case's problem, as a planning-benchmark record."""
    from workbench.bench.planning import ends_at_start_and_goal, independent_recheck
    from workbench.peers.ompl_adapter import solve_ompl

    problem = case.problem
    if not problem.endpoint.success:
        return {"success": False, "status": problem.endpoint.status.value}
    problem.world.reset_counters()
    r = solve_ompl(
        planner,
        problem.world,
        problem.space.lower,
        problem.space.upper,
        problem.start,
        problem.goal,
        options=options,
        seed=case.seed,
    )
    record: dict[str, Any] = {
        "success": r.success,
        "status": r.status.value,
        "checker": getattr(problem.world, "checker", "coal"),
    }
    if r.success:
        record.update(
            plan_time_s=r.planning_time_s,
            total_time_s=r.planning_time_s + r.simplification_time_s,
            collision_checks=r.collision_checks,
            samples=r.samples,
            tree_nodes=r.tree_nodes,
            raw_cost=r.raw_cost_rad,
            cost=r.cost_rad,
            recheck_ok=ends_at_start_and_goal(problem.start, problem.goal, r.path)
            and independent_recheck(problem, r.path),
        )
    return record


def summarise(
    name: str, mode: str | None, records: Sequence[dict[str, Any]], direct: Sequence[bool]
) -> dict[str, Any]:
    """The planning row, plus medians over the problems whose straight start -> X_end motion
    collides (`direct` False): those where a planner has to search."""
    from workbench.bench.common import summarise as stats
    from workbench.bench.planning import summarise_runs

    row = summarise_runs(name, records)
    ok = [r for r in records if r["success"]]
    searched = [r for r, d in zip(records, direct, strict=True) if not d]
    searched_ok = [r for r in searched if r["success"]]
    row["mode"] = mode
    row["tree_nodes_median"] = stats(r["tree_nodes"] for r in ok)["median"]
    row["searched_runs"] = len(searched)
    row["searched_success_rate"] = len(searched_ok) / len(searched) if searched else None
    row["searched_plan_time_median_s"] = stats(r["plan_time_s"] for r in searched_ok)["median"]
    row["searched_total_time_median_s"] = stats(r["total_time_s"] for r in searched_ok)["median"]
    row["ratio_to_best_ompl"] = None
    return {"planner": row.pop("planner"), "mode": row.pop("mode"), **row}


def add_ratios(rows: list[dict[str, Any]]) -> dict[str, Any] | None:
    """Set `ratio_to_best_ompl` on our rows; returns the best OMPL row (None if none solved)."""
    ompl_rows = [
        r for r in rows if r["planner"].startswith("ompl:") and r["total_time_median_s"] is not None
    ]
    if not ompl_rows:
        return None
    best = min(ompl_rows, key=lambda r: r["total_time_median_s"])
    for r in rows:
        if not r["planner"].startswith("ompl:") and r["total_time_median_s"] is not None:
            r["ratio_to_best_ompl"] = r["total_time_median_s"] / best["total_time_median_s"]
            r["plan_ratio_to_best_ompl"] = (
                r["plan_time_median_s"] / best["plan_time_median_s"]
                if best["plan_time_median_s"]
                else None
            )
    return best


def benchmark(
    runs: int,
    seed: int,
    options,
    ours: Sequence[str] = OURS,
    ompl_planners: Sequence[str] | None = None,
    checker: str = "kernel",
) -> tuple[list[dict[str, Any]], dict[str, list[dict[str, Any]]]]:
    """Rows (ours first, then OMPL's) and the per-run records, keyed by row name. checker:
    the validity checker every planner gets (`kernel`, `spheres` or `coal`)."""
    from workbench.bench.common import progress
    from workbench.bench.planning import WARM_UP_SEED, orchard_problems, run_planner, warm_up
    from workbench.peers.ompl_adapter import ASYMPTOTICALLY_OPTIMAL, PLANNERS

    warm_up(checker)  # ours, then OMPL's bindings: neither's first timed run pays loading
    ompl_planners = tuple(ompl_planners or (*PLANNERS, *OMPL_VARIANTS))
    warm = orchard_problems(1, WARM_UP_SEED, endpoint_tries=1, checker=checker)[0]
    run_ompl(warm, *_ompl_planner(ompl_planners[0], options))
    names = [*ours, *(ompl_name(p) for p in ompl_planners)]
    records: dict[str, list[dict[str, Any]]] = {n: [] for n in names}
    cases = orchard_problems(runs, seed, endpoint_tries=1, checker=checker)
    direct = [direct_motion_valid(c.problem) for c in cases]
    for case in progress(cases, "peers"):
        for row in ours:
            planner, params = VARIANTS.get(row, (row, {}))
            records[row].append(run_planner(case, planner, params))
        for planner in ompl_planners:
            records[ompl_name(planner)].append(run_ompl(case, *_ompl_planner(planner, options)))
    rows = []
    for planner in ours:
        mode = "first" if planner in OURS_ASYMPTOTICALLY_OPTIMAL else None
        rows.append(summarise(planner, mode, records[planner], direct))
    for planner in ompl_planners:
        base, _ = _ompl_planner(planner, options)
        mode = options.mode if base in ASYMPTOTICALLY_OPTIMAL else None
        rows.append(summarise(ompl_name(planner), mode, records[ompl_name(planner)], direct))
    add_ratios(rows)
    return rows, records, direct


def _ompl_planner(row: str, options):
    """(OMPL planner, its options) of an OMPL row: a planner, or one of OMPL_VARIANTS."""
    from dataclasses import replace

    planner, changes = OMPL_VARIANTS.get(row, (row, {}))
    return planner, replace(options, **changes)


def direct_motion_valid(problem) -> bool:
    """Is the straight start -> X_end motion valid? (Outside any timing; counters reset.)"""
    if not problem.endpoint.success:
        return False
    ok = bool(problem.world.is_motion_valid(problem.start, problem.goal))
    problem.world.reset_counters()
    return ok


def _for_display(row: dict[str, Any]) -> dict[str, Any]:
    shown = dict(row)
    for key in _MS_KEYS:
        if shown.get(key) is not None:
            shown[key] = 1e3 * shown[key]
    return shown


def _notes(rows: list[dict[str, Any]], best: dict[str, Any] | None, params: dict) -> str:
    lines = [
        "Same problems, same validity checker and edge resolution "
        f"({params['resolution_rad']} rad) for every row; OMPL `range` = our step "
        f"({params['step_rad']} rad, BIT* has none); goal bias 0.05 for RRT-type planners.",
        f"OMPL mode `{params['mode']}` for RRTstar/InformedRRTstar/BITstar"
        + (
            f" (refine for {params['budget_s']} s)"
            if params["mode"] == "budget"
            else " (stop at the first solution)"
        )
        + f"; every OMPL search is capped at {params['time_limit_s']} s; ours stop after "
        "their iteration budget (20000). OMPL paths are simplified with "
        f"`PathSimplifier` `{params['simplifier']}`; ours get the greedy shortcut and B-spline.",
        "Times are medians over the successful runs; samples are not exposed by OMPL's RRT and "
        "RRTConnect (-). BIT*'s samples are batches x samples per batch.",
        "Rows with options: "
        + "; ".join(
            f"{name} = {planner} with "
            + ", ".join(f"{k}={v}" for k, v in changes.items())
            + (" (range)" if name in OMPL_VARIANTS else "")
            for name, (planner, changes) in (*VARIANTS.items(), *OMPL_VARIANTS.items())
        )
        + ".",
    ]
    n_direct, n_runs = params["direct_motion_valid"], params["runs"]
    lines.append(
        f"The straight start -> X_end motion is collision-free in {n_direct} of {n_runs} "
        f"problems; on the other {n_runs - n_direct}"
        " (where a planner has to search) the total-time medians are: "
        + "; ".join(
            f"{r['planner']} {1e3 * r['searched_total_time_median_s']:.1f} ms "
            f"({r['searched_success_rate']:.0%})"
            for r in rows
            if r.get("searched_total_time_median_s") is not None
        )
        + "."
    )
    if best is not None:
        lines.append("")
        lines.append(
            f"Best OMPL planner by total-time median: {best['planner']} "
            f"({1e3 * best['total_time_median_s']:.1f} ms, success {best['success_rate']:.0%})."
        )
        for r in rows:
            if r.get("ratio_to_best_ompl") is not None:
                lines.append(
                    f"- {r['planner']}: total {1e3 * r['total_time_median_s']:.1f} ms = "
                    f"{r['ratio_to_best_ompl']:.2f} x best OMPL; success {r['success_rate']:.0%} "
                    f"vs {best['success_rate']:.0%}"
                )
    return "\n".join(lines)


def run(args: argparse.Namespace) -> int:
    if not ompl_available():
        raise ValueError(INSTALL_HINT)
    from workbench.bench import ompl_log
    from workbench.bench.common import BenchmarkOutput, markdown_table
    from workbench.bench.planning import bench_checker
    from workbench.peers.ompl_adapter import OmplOptions
    from workbench.world.arm import DEFAULT_RESOLUTION

    pairs = getattr(args, "param", None) or []
    extra = [p for p in pairs if p.partition("=")[0].strip() != "checker"]
    if extra:
        raise ValueError(
            f"--param {extra[0]!r}: bench peers takes only checker=kernel|spheres|coal"
        )
    checker = bench_checker(pairs)
    runs = args.runs if args.runs is not None else DEFAULT_RUNS
    seed = args.seed if args.seed is not None else 0
    out_dir = args.out or "out/bench-peers"
    options = OmplOptions(
        mode=getattr(args, "mode", None) or "first",
        budget_s=getattr(args, "budget", None) or DEFAULT_BUDGET_S,
        time_limit_s=getattr(args, "time_limit", None) or DEFAULT_TIME_LIMIT_S,
        simplifier=getattr(args, "simplifier", None) or "simplify-max",
    )
    params = {
        "runs": runs,
        "seed": seed,
        "mode": options.mode,
        "budget_s": options.budget_s,
        "time_limit_s": options.time_limit_s,
        "simplifier": options.simplifier,
        "step_rad": options.step,
        "goal_bias": options.goal_bias,
        "goal_threshold_rad": options.goal_threshold,
        "resolution_rad": DEFAULT_RESOLUTION,
        "checker": checker,
        "ours": list(OURS),
    }
    started = ompl_log.now()
    rows, records, direct = benchmark(runs, seed, options, checker=checker)
    params["direct_motion_valid"] = int(sum(direct))
    best = add_ratios(rows)
    output = BenchmarkOutput("peers", out_dir, params)
    names = [r["planner"] for r in rows]

    def plot_times(fig) -> None:
        ax = fig.add_subplot(111)
        data = [
            [1e3 * r["total_time_s"] for r in records[n] if r["success"]] or [np.nan] for n in names
        ]
        ax.boxplot(data, tick_labels=names, showfliers=False)
        ax.set_ylabel("planning + smoothing / simplification (ms)")
        ax.set_yscale("log")
        ax.tick_params(axis="x", labelrotation=30)
        ax.set_title(f"UR3 orchard scenes, {runs} runs, OMPL mode {options.mode}")

    def plot_costs(fig) -> None:
        ax = fig.add_subplot(111)
        data = [[r["cost"] for r in records[n] if r["success"]] or [np.nan] for n in names]
        ax.boxplot(data, tick_labels=names, showfliers=False)
        ax.set_ylabel("final joint path cost (rad)")
        ax.tick_params(axis="x", labelrotation=30)

    title = f"bench peers: UR3, {runs} random orchard scenes, ours vs OMPL"
    notes = _notes(rows, best, params)
    paths = output.write(
        rows,
        columns=COLUMNS,
        plots={"total_time": plot_times, "path_cost": plot_costs},
        notes=notes,
        title=title,
        extra={"records": records},
    )
    # results.json and .csv keep seconds (interfaces spec); the Markdown table shows ms.
    md = paths["md"].read_text(encoding="utf-8").splitlines()[:3]
    table = markdown_table([_for_display(r) for r in rows], COLUMNS)
    write_text(paths["md"], "\n".join([*md, "", table, "", notes, ""]), "--out")
    ompl_log.write(
        out_dir,
        "bench-peers",
        records,
        seed=seed,
        started=started,
        params=params,
        machine=output.machine,
        time_limit_s=options.time_limit_s,
        settings={
            **{name: VARIANTS[name][1] for name in records if name in VARIANTS},
            **{ompl_name(v): changes for v, (_, changes) in OMPL_VARIANTS.items()},
        },
    )
    return 0, paths["md"].read_text(encoding="utf-8")
