"""`workbench plan SCENE --planner NAME`: plan, shorten, smooth; print a summary; write JSON."""

from __future__ import annotations

import argparse
import sys

PLANNER_NAMES = ("rrt", "rrt-connect", "rrt-star", "rrt-star-connect", "informed-rrt-star", "irrt")


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "plan",
        help="plan from the scene's start to X_end, shorten and smooth",
        description="Plan in an arm scene (vsirrt-scene/1) or a point scene (vsirrt-points/1).",
    )
    p.add_argument("scene", help="scene file (JSON)")
    p.add_argument("--planner", default="irrt", choices=PLANNER_NAMES)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--world", default="true", choices=("true", "perceived"))
    p.add_argument("--json", metavar="FILE|-", help="write the result JSON to FILE or stdout")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="set an option (gamma, lambda, p_goal, p_min, p_max, step, max_iterations, "
        "density_reduction, ellipsoid, adaptive, shortcut, bspline, ...); repeatable",
    )
    p.set_defaults(run=run)


def parse_params(planner: str, pairs: list[str]) -> dict:
    """--param key=value strings -> typed options (`workbench.api.typed_plan_params`)."""
    from workbench.api import typed_plan_params
    from workbench.cli import InvalidInput

    raw: dict[str, str] = {}
    for pair in pairs:
        key, sep, value = pair.partition("=")
        if not sep or not key:
            raise InvalidInput(f"--param {pair!r}: expected KEY=VALUE")
        raw[key.strip()] = value
    return typed_plan_params(planner, raw)


def run(args: argparse.Namespace) -> int:
    from workbench.scene import PointScene, load_any

    scene = load_any(args.scene)
    params = parse_params(args.planner, args.param)
    if isinstance(scene, PointScene):
        from workbench.points_api import plan_points

        result = plan_points(scene, planner=args.planner, seed=args.seed, **params)
    else:
        from workbench.api import plan

        result = plan(scene, planner=args.planner, seed=args.seed, world=args.world, **params)
    if args.json == "-":
        sys.stdout.write(result.to_json_text())
    else:
        print(summary(scene.name, result))
        if args.json:
            from workbench.scene.io import write_text_atomic

            write_text_atomic(args.json, result.to_json_text())
            print(f"result written to {args.json}")
    return 0 if result.success else 1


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
    tries = s.get("endpoint_tries", 1)
    if result.success and tries > 1:
        lines.append(f"  X_end: candidate {tries} (the earlier ones exhausted their budget share)")
    elif not result.success and "iterations" in s:
        lines.append(f"  {s['iterations']} iterations spent on {tries} X_end candidate(s)")
    return "\n".join(lines)
