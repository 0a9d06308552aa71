"""`workbench plan SCENE --planner NAME`: plan, shorten, smooth; print a summary; write JSON."""

from __future__ import annotations

import argparse
import sys

from workbench.cli import seed_type

PLANNER_NAMES = ("rrt", "rrt-connect", "rrt-star", "rrt-star-connect", "informed-rrt-star", "irrt")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "plan",
        help="plan from the scene's start to X_end, shorten and smooth",
        description="Plan in an arm scene (vsirrt-scene/1) or a point scene (vsirrt-points/1).",
    )
    p.add_argument("scene", help="scene file (JSON)")
    p.add_argument("--planner", default="irrt", choices=PLANNER_NAMES)
    p.add_argument("--seed", type=seed_type, default=1)
    p.add_argument("--world", default="true", choices=("true", "perceived"))
    p.add_argument("--json", metavar="FILE|-", help="write the result JSON to FILE or stdout")
    p.add_argument(
        "--tree",
        action="store_true",
        help="add the planner's tree (nodes, parent, tree_id, collided) to the result JSON",
    )
    p.add_argument(
        "--trajectory",
        metavar="FILE",
        help="write the timed trajectory: .csv (t, positions, velocities) or .json (shaped like "
        "ROS trajectory_msgs/JointTrajectory)",
    )
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="set an option (gamma, lambda, p_goal, p_min, p_max, step, max_iterations, "
        "density_reduction, ellipsoid, adaptive, shortcut, bspline, ...); repeatable",
    )
    p.add_argument(
        "--params",
        metavar="FILE",
        help="read options from a JSON object (e.g. a sweep's best-params.json); "
        "--param values given as well override the file's",
    )
    p.set_defaults(run=run)


def parse_params(planner: str, pairs: list[str], params_file: str | None = None) -> dict:
    """--params FILE then --param key=value strings -> typed options
    (`workbench.api.typed_plan_params`)."""
    from workbench.api import typed_plan_params
    from workbench.cli import InvalidInput

    raw: dict[str, str] = {}
    if params_file is not None:
        from workbench.params_file import read_params_file

        raw.update(read_params_file(params_file))
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise InvalidInput(f"--param {pair!r}: expected KEY=VALUE")
        raw[key.strip()] = value
    return typed_plan_params(planner, raw)


def run(args: argparse.Namespace) -> int:
    from workbench.cli import InvalidInput
    from workbench.scene import PointScene, load_any

    check_outputs(args)
    scene = load_any(args.scene)
    params = parse_params(args.planner, args.param, getattr(args, "params", None))
    if args.trajectory and isinstance(scene, PointScene):
        raise InvalidInput("--trajectory: point scenes have no timed trajectory (arm scenes do)")
    if args.json and args.json != "-":
        from workbench.fileio import check_writable

        check_writable(args.json, "--json")  # before the work, not after it
    if args.trajectory:
        from workbench.fileio import check_writable

        check_writable(args.trajectory, "--trajectory")
    if isinstance(scene, PointScene):
        from workbench.points_api import plan_points

        result = plan_points(scene, planner=args.planner, seed=args.seed, **params)
    else:
        from workbench.api import plan

        result = plan(scene, planner=args.planner, seed=args.seed, world=args.world, **params)
    if result.stats.get("true_world_valid") is False:
        print(true_world_warning(result.stats["true_world_contact"]), file=sys.stderr)
    if args.json == "-":
        sys.stdout.write(result_text(result, args.tree))
    else:
        print(summary(scene.name, result))
        if args.json:
            from workbench.scene.io import write_text_atomic

            write_text_atomic(args.json, result_text(result, args.tree), "--json")
            print(f"result written to {args.json}")
    if args.trajectory:
        write_trajectory(args.trajectory, result, quiet=args.json == "-")
    return 0 if result.success else 1


def check_outputs(args: argparse.Namespace) -> None:
    """Refuse output options that cannot work before any planning starts (exit 2)."""
    from workbench.cli import InvalidInput

    if args.tree and not args.json:
        raise InvalidInput("--tree: adds the tree to the result JSON; give --json FILE|- too")
    if args.trajectory:
        from workbench.trajectory_export import check_suffix

        try:
            check_suffix(args.trajectory)
        except ValueError as exc:
            raise InvalidInput(str(exc)) from None


def result_text(result, tree: bool) -> str:
    """The result JSON; with `tree`, plus `tree` (null when the planner never ran)."""
    import json

    doc = result.to_json()
    if tree:
        doc["tree"] = None if result.raw is None else result.raw.tree.to_json()
    return json.dumps(doc, indent=1) + "\n"


def write_trajectory(path: str, result, quiet: bool) -> None:
    """The timed trajectory file of a successful run (none is written otherwise)."""
    from workbench import trajectory_export

    if not result.success or result.trajectory is None:
        print(f"no trajectory written to {path}: the run did not succeed", file=sys.stderr)
        return
    trajectory_export.write(
        path, trajectory_export.TimedPoints.from_rows(result.trajectory, result.velocities)
    )
    if not quiet:
        print(f"trajectory written to {path}")


def true_world_warning(contact: dict) -> str:
    """One line: where the path planned in the perceived world touches the true scene."""
    return (
        f"warning: the path planned in the perceived world collides with the true scene: "
        f"{contact['link']} touches {contact['obstacle']} at t = {contact['t']:.3f} "
        "(fraction of the path; the status is the planner's)"
    )


def _cost(stats: dict, key: str, unit: str) -> str:
    """'9.515 rad' of stats[key + '_rad'] (arm) or stats[key] (point scenes), '?' if absent."""
    v = stats.get(f"{key}_rad", stats.get(key))
    return "?" if v is None else f"{float(v):.3f} {unit}"


def summary(name: str, result) -> str:
    s = result.stats
    lines = [
        f"scene {name}: planner {result.planner}, seed {result.seed} -> status: {result.status}"
    ]
    if result.success:
        unit = s.get("units", "rad")
        cost = s.get("path_cost_rad", s.get("path_cost"))
        raw = s.get("raw_path_cost_rad", s.get("raw_path_cost"))
        lines += [
            f"  planning {1e3 * s['planning_time_s']:.1f} ms, smoothing "
            f"{1e3 * s['smoothing_time_s']:.1f} ms",
            f"  {s['iterations']} iterations, {s['samples']} samples, "
            f"{s['tree_nodes']} tree nodes, {s['collision_checks']} collision checks",
            f"  ({s['collided_samples']} colliding samples, "
            f"{s['density_rejected']} density-rejected)",
            f"  path cost: {raw:.3f} {unit} raw ({len(result.path)} nodes) -> "
            f"{_cost(s, 'shortcut_path_cost', unit)} shortcut ({len(result.shortcut_path)} "
            f"nodes) -> {cost:.3f} {unit} smoothed"
            + (" (B-spline fell back to the shortcut)" if s.get("smoothing_fell_back") else ""),
        ]
    if s.get("true_world_valid") is not None:
        lines.append(
            "  true scene: the path is "
            + ("valid" if s["true_world_valid"] else "NOT valid (see the warning)")
        )
    tries = s.get("endpoint_tries", 1)
    if result.success and tries > 1:
        lines.append(f"  X_end: candidate {tries} (the earlier ones exhausted their budget share)")
    elif not result.success and "iterations" in s:
        lines.append(f"  {s['iterations']} iterations spent on {tries} X_end candidate(s)")
    return "\n".join(lines)
