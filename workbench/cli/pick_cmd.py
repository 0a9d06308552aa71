"""`workbench pick SCENE --method NAME`: the whole picking run, judged against the true scene."""

from __future__ import annotations

import argparse
import sys

from workbench.cli import seed_type
from workbench.cli.bars import add_quiet, run_bar, wanted

METHOD_NAMES = (
    "vs-irrt",
    "irrt",
    "rrt",
    "rrt-connect",
    "rrt-star",
    "rrt-star-connect",
    "informed-rrt-star",
)


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "pick",
        help="perceive, choose X_end, plan, smooth, execute, servo (vs-irrt) or approach open "
        "loop (the planners), judged against the true scene",
    )
    p.add_argument("scene", help="scene file (vsirrt-scene/1)")
    p.add_argument("--method", default="vs-irrt", choices=METHOD_NAMES)
    p.add_argument("--seed", type=seed_type, default=1)
    p.add_argument("--world", default="true", choices=("true", "perceived"))
    p.add_argument("--no-errors", action="store_true", help="no joint, hand-eye or depth error")
    p.add_argument("--json", metavar="FILE|-", help="write the result JSON to FILE or stdout")
    p.add_argument("--param", action="append", default=[], metavar="KEY=VALUE")
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from workbench.cli.plan_cmd import parse_params
    from workbench.picking import NO_ERRORS, PickOptions, pick
    from workbench.scene import load_scene
    from workbench.scene.io import write_text_atomic

    scene = load_scene(args.scene)
    planner = "irrt" if args.method == "vs-irrt" else args.method
    params = parse_params(planner, args.param)
    if args.json and args.json != "-":
        from workbench.fileio import check_writable

        check_writable(args.json, "--json")  # before the work, not after it
    options = PickOptions(world=args.world)
    if args.no_errors:
        options = PickOptions(world=args.world, errors=NO_ERRORS)
    with run_bar("pick", wanted(args.quiet)) as bar:
        result = pick(
            scene, method=args.method, seed=args.seed, options=options, progress=bar, **params
        )
    if args.json == "-":
        sys.stdout.write(result.to_json_text())
        return 0 if result.success else 1
    print(summary(scene.name, result))
    if args.json:
        write_text_atomic(args.json, result.to_json_text(), "--json")
        print(f"result written to {args.json}")
    return 0 if result.success else 1


def summary(name: str, r) -> str:
    head = f"scene {name}: {r.method}, seed {r.seed} -> status: {r.status}"
    lines = [head]
    if r.estimate_error_m is not None:
        lines.append(f"  fruit estimate off by {1e3 * r.estimate_error_m:.1f} mm")
    if r.plan is not None:
        lines.append(
            f"  plan: {r.plan.status}, cost {r.plan.stats.get('path_cost_rad', float('nan')):.2f} "
            f"rad, planning + smoothing {1e3 * r.planning_time_s:.0f} ms"
        )
    if r.servo is not None:
        lines.append(f"  servo: {r.servo.status.value} after {r.servo.time_s:.1f} s")
    if r.final_error_m is not None:
        lines.append(f"  final TCP error {1e3 * r.final_error_m:.1f} mm")
    lines.append(
        f"  time per pick {r.time_per_pick_s:.1f} s (execution {r.execution_time_s:.1f} s, "
        f"approach {r.servo_time_s:.1f} s)"
    )
    return "\n".join(lines)
