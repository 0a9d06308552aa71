"""`workbench sweep`: settings x scenes x seeds on Dask, a grid or an Optuna search."""

from __future__ import annotations

import argparse

OBJECTIVE_HELP = (
    "what the search minimises and the best setting is chosen by: time (default: median "
    "planning + smoothing time of the successful runs), checks (median collision checks: "
    "machine-independent) or cost (median smoothed path cost); always subject to "
    "success rate >= --min-success, as a constraint (Optuna's constraints_func: a feasible "
    "setting always ranks above an infeasible one), not a penalty"
)


def add_parser(subparsers) -> None:
    from workbench.cli.plan_cmd import PLANNER_NAMES

    p = subparsers.add_parser(
        "sweep",
        help="parameter study: settings x scenes x seeds on Dask (grid or Optuna search)",
        description="Run every setting on every scene with seeds 1..K, on an embedded Dask "
        "LocalCluster (one worker process per core) or an existing cluster; one row per run "
        "in OUT/runs.csv, keyed by (setting, scene, seed): a rerun skips finished runs. "
        "Writes results.json, summary.csv, results.md, a heatmap (two swept parameters) or "
        "lines (one), and best-params.json for `workbench plan --params`.",
    )
    where = p.add_mutually_exclusive_group(required=True)
    where.add_argument("--scenes", metavar="DIR", help="a directory of scene files (or one file)")
    where.add_argument("--random", type=int, metavar="N", help="N seeded random orchard scenes")
    p.add_argument(
        "--scene-seed",
        type=int,
        default=0,
        metavar="S",
        help="--random scenes are random_scene(S .. S+N-1) (0)",
    )
    p.add_argument("--seeds", type=int, required=True, metavar="K", help="seeds 1..K per scene")
    p.add_argument(
        "--grid",
        action="append",
        default=[],
        metavar="KEY=VALUES",
        help="a swept option: START:STOP:COUNT (both ends included) or V1,V2,...; with "
        "--search optuna also START:STOP (a continuous range); any planner, endpoint or "
        "smoothing option; repeatable",
    )
    p.add_argument("--search", choices=("grid", "optuna"), default="grid")
    p.add_argument("--trials", type=int, metavar="N", help="Optuna: trials in the study in all")
    p.add_argument(
        "--study",
        metavar="FILE",
        help="Optuna study storage: a journal file, or SQLite for *.db (default OUT/study.journal)"
        "; another process given the same file joins the search",
    )
    p.add_argument("--objective", choices=("time", "checks", "cost"), default="time",
                   help=OBJECTIVE_HELP)  # fmt: skip
    p.add_argument(
        "--min-success",
        type=float,
        default=0.99,
        metavar="RATE",
        help="the success-rate constraint of the objective (0.99)",
    )
    p.add_argument("--planner", default="irrt", choices=PLANNER_NAMES)
    p.add_argument("--world", default="true", choices=("true", "perceived"))
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="an option held fixed over the sweep (as `workbench plan --param`); repeatable",
    )
    cluster = p.add_mutually_exclusive_group()
    cluster.add_argument(
        "--workers",
        type=int,
        metavar="N",
        help="LocalCluster worker processes (default: one per core; 1 runs in this process)",
    )
    cluster.add_argument(
        "--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, tcp://HOST:PORT"
    )
    p.add_argument("--batch", type=int, metavar="B", help="runs per Dask task (default: auto)")
    p.add_argument("--out", required=True, metavar="DIR", help="output directory")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from pathlib import Path

    from workbench.cli import InvalidInput
    from workbench.sweep.executor import Executor
    from workbench.sweep.grid import parse_axes, parse_fixed
    from workbench.sweep.run import SweepConfig, sweep
    from workbench.sweep.runs import random_scenes, scenes_from

    if args.seeds < 1:
        raise InvalidInput(f"--seeds: {args.seeds} must be >= 1")
    if args.workers is not None and args.workers < 1:
        raise InvalidInput(f"--workers: {args.workers} must be >= 1")
    if args.search == "grid" and (args.trials is not None or args.study is not None):
        raise InvalidInput("--trials/--study: only with --search optuna")
    scenes = (
        scenes_from(args.scenes) if args.scenes else random_scenes(args.random, args.scene_seed)
    )
    config = SweepConfig(
        planner=args.planner,
        scenes=scenes,
        seeds=tuple(range(1, args.seeds + 1)),
        axes=parse_axes(args.planner, args.grid, allow_continuous=args.search == "optuna"),
        fixed=parse_fixed(args.planner, args.param),
        world=args.world,
        search=args.search,
        trials=args.trials,
        study=Path(args.study) if args.study else None,
        objective=args.objective,
        min_success=args.min_success,
        batch=args.batch,
        out=Path(args.out),
    )
    if args.search == "optuna":
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
    with Executor(workers=args.workers, scheduler=args.scheduler) as executor:
        outcome = sweep(config, executor)
    c = outcome.counts
    md = outcome.paths["md"]
    print(md.read_text(encoding="utf-8"))
    print(
        f"{c.written} runs done now, {c.skipped} already in {outcome.paths['table']}"
        + (f", {c.errors} raised (see the table's error column)" if c.errors else "")
        + (f"; {outcome.trials_run} trials finished now" if args.search == "optuna" else "")
    )
    if "best" in outcome.paths:
        print(f"best setting written to {outcome.paths['best']}")
    return 1 if c.errors else 0
