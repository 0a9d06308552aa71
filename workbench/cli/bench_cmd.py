"""`workbench bench {table1,planning,harvest,servo,peers}`: the benchmarks (benchmarks.md).

Each subcommand dispatches to `workbench.bench.<name>.run(args)`; a benchmark whose module is
not written yet exits 2 with a message.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from workbench.cli import seed_type
from workbench.cli.bars import add_quiet

BENCHMARKS = {
    "table1": "the paper's Table 1: all planners in 2-D and 3-D point spaces",
    "planning": "the UR3 in seeded orchard scenes: our planners, planning and smoothing",
    "harvest": "the paper's Table 2 protocol: picking trials per method",
    "servo": "the paper's Fig. 11/12 servo simulation and sweeps",
    "peers": "the planning scenes through OMPL's planners",
}


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("bench", help="run a benchmark; writes results.json/csv/md + PNGs")
    sub = p.add_subparsers(dest="benchmark", required=True, metavar="NAME")
    for name, text in BENCHMARKS.items():
        q = sub.add_parser(name, help=text, description=text)
        q.add_argument("--runs", type=int, default=None, help="runs (per case); default per bench")
        q.add_argument("--seed", type=seed_type, default=0, help="first seed (run r uses seed + r)")
        q.add_argument("--out", default=None, help=f"output directory (default out/bench-{name})")
        q.add_argument(
            "--param",
            action="append",
            default=[],
            metavar="KEY=VALUE",
            help="planner option (repeatable)",
        )
        if name == "table1":
            q.add_argument(
                "--env",
                action="append",
                default=None,
                metavar="FILE",
                help="a vsirrt-points/1 environment (repeatable; default: the two shipped ones)",
            )
            q.add_argument("--step", type=float, default=None, help="steering step, mm (8)")
            q.add_argument(
                "--resolution", type=float, default=None, help="edge-check resolution, mm (0.5)"
            )
            q.add_argument(
                "--budget-samples",
                type=int,
                default=None,
                help="sample budget of the `budget` mode (2266, the paper's RRT*-Connect)",
            )
        if name in ("harvest", "servo"):
            add_quiet(q)
        if name in ("planning", "harvest"):  # the shared executor (workbench.sweep.executor)
            cluster = q.add_mutually_exclusive_group()
            cluster.add_argument(
                "--workers",
                type=int,
                default=None,
                metavar="N",
                help="Dask LocalCluster worker processes (default: planning 1, i.e. this "
                "process; harvest 2)",
            )
            cluster.add_argument(
                "--scheduler", metavar="ADDRESS", help="an existing Dask scheduler, tcp://HOST:PORT"
            )
        if name == "harvest":
            q.add_argument(
                "--jobs",
                type=int,
                default=2,
                help="trials run in this many processes (2; --workers)",
            )
            q.add_argument(
                "--methods",
                nargs="+",
                default=None,
                help="methods to run (default: rrt rrt-star-connect informed-rrt-star vs-irrt)",
            )
            q.add_argument(
                "--family",
                choices=("orchard", "dense"),
                default="orchard",
                help="scene family of the trials (workbench scene random --family)",
            )
        if name == "peers":  # the peers engineer's options (workbench.bench.peers)
            q.add_argument(
                "--mode",
                choices=("first", "budget"),
                default="first",
                help="OMPL's asymptotically optimal planners: first solution or budget",
            )
            q.add_argument(
                "--budget",
                type=float,
                default=None,
                metavar="S",
                help="refinement budget of the budget mode, seconds (1.0)",
            )
            q.add_argument(
                "--time-limit",
                type=float,
                default=None,
                metavar="S",
                help="cap on every OMPL search, seconds (10)",
            )
            q.add_argument(
                "--simplifier",
                choices=("simplify-max", "reduce-bspline", "none"),
                default="simplify-max",
                help="OMPL PathSimplifier routine",
            )
        q.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    name = args.benchmark
    if args.runs is not None and args.runs < 1:
        print(f"workbench bench {name}: --runs {args.runs}: must be >= 1", file=sys.stderr)
        return 2
    module_name = f"workbench.bench.{name}"
    try:
        module = importlib.import_module(module_name)
    except ModuleNotFoundError as exc:
        if exc.name != module_name:
            raise
        print(
            f"workbench bench {name}: this benchmark is not available yet "
            f"(no module {module_name})",
            file=sys.stderr,
        )
        return 2
    from workbench.fileio import check_output_dir, check_writable

    out = check_output_dir(args.out or f"out/bench-{name}", "--out", create=False)  # before runs
    for result_file in ("results.json", "results.csv", "results.md"):
        if out.is_dir():
            check_writable(out / result_file, "--out")
    # A benchmark returns its exit code, or (exit code, report) for the CLI to print.
    outcome = module.run(args)
    if isinstance(outcome, tuple):
        outcome, report = outcome
        print(report)
    return int(outcome)
