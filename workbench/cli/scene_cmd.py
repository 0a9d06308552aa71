"""`workbench scene {random, validate, show}`: make, check and summarise scene files."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("scene", help="make, check and summarise scene files")
    sub = p.add_subparsers(dest="scene_command", required=True, metavar="{random,validate,show}")

    r = sub.add_parser("random", help="a seeded random orchard scene (JSON on stdout or --out)")
    r.add_argument("--seed", type=int, required=True, help="the seed: same seed, same scene")
    r.add_argument("--out", metavar="FILE", help="write the scene here instead of stdout")
    r.add_argument(
        "--family",
        choices=("orchard", "dense"),
        default="orchard",
        help="orchard (default) or dense: a crowded cluster round the target",
    )

    v = sub.add_parser("validate", help="check a scene or point-scene file; exit 2 if invalid")
    v.add_argument("file", metavar="FILE")

    s = sub.add_parser("show", help="a one-screen summary of a scene or point-scene file")
    s.add_argument("file", metavar="FILE")

    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    commands = {"random": _run_random, "validate": _run_validate, "show": _run_show}
    return commands[args.scene_command](args)


def _run_random(args: argparse.Namespace) -> int:
    import sys

    from workbench.scene import dumps_scene, random_scene
    from workbench.scene.io import write_text_atomic

    if args.seed < 0:
        raise ValueError(f"--seed: must be >= 0, got {args.seed}")
    if args.out:
        from workbench.fileio import check_writable

        check_writable(args.out, "--out")
    scene = random_scene(args.seed, family=args.family)
    text = dumps_scene(scene)
    if args.out:
        write_text_atomic(args.out, text, "--out")
        print(
            f"wrote {args.out}: scene {scene.name!r} (seed {args.seed}), {len(scene.fruits)} "
            f"fruits, {len(scene.branches)} branches, {len(scene.leaves)} leaves"
        )
    else:
        sys.stdout.write(text)
    return 0


def _run_validate(args: argparse.Namespace) -> int:
    from workbench.scene import load_any

    scene = load_any(args.file)
    print(f"ok: {scene.name}")
    return 0


def _vec(v, digits: int = 3) -> str:
    return "(" + ", ".join(f"{float(x):.{digits}f}" for x in v) + ")"


def _run_show(args: argparse.Namespace) -> int:
    from workbench.scene import PointScene, load_any

    scene = load_any(args.file)
    if isinstance(scene, PointScene):
        lines = _point_summary(scene)
    else:
        lines = _arm_summary(scene)
    print("\n".join(lines))
    return 0


def _point_summary(ps) -> list[str]:
    bounds = " x ".join(f"[{lo:g}, {hi:g}]" for lo, hi in ps.bounds)
    return [
        f"point scene {ps.name!r} (vsirrt-points/1), {ps.dim}-D, units {ps.units}",
        f"  bounds    {bounds}",
        f"  start     {_vec(ps.start, 2)}",
        f"  goal      {_vec(ps.goal, 2)}",
        f"  obstacles {len(ps.obstacles)} discs/balls, {len(ps.boxes)} boxes",
    ]


def _arm_summary(scene) -> list[str]:
    import numpy as np

    from workbench.scene.generate import target_visibility
    from workbench.scene.validate import shoulder_point

    t = scene.target
    reach = float(np.linalg.norm(np.asarray(t.center) - shoulder_point(scene)))
    cam = scene.intrinsics
    lines = [
        f"scene {scene.name!r} (vsirrt-scene/1)",
        f"  robot     {scene.robot.model} at {_vec(scene.robot.base_position)} "
        f"rpy {_vec(scene.robot.base_rpy)}",
        f"  start     {_vec(scene.robot.start)} rad",
        f"  target    centre {_vec(t.center)} m, r {t.radius * 1000:.1f} mm, "
        f"{reach:.3f} m from the shoulder",
        f"  fruits    {len(scene.fruits)}"
        + (f", r {_range(f.radius for f in scene.fruits)} mm" if scene.fruits else ""),
        f"  branches  {len(scene.branches)}"
        + (f", r {_range(b.radius for b in scene.branches)} mm" if scene.branches else ""),
        f"  boxes     {len(scene.boxes)}",
        f"  leaves    {len(scene.leaves)}",
        f"  camera    {cam.width}x{cam.height}, fx {cam.fx:g} fy {cam.fy:g}, "
        f"c ({cam.cx:g}, {cam.cy:g}), depth [{cam.d_min:g}, {cam.d_max:g}] m"
        + (" (default)" if scene.camera is None else ""),
    ]
    from workbench.robot import UR3, pose_from_xyz_rpy
    from workbench.world import ArmWorld

    robot = UR3(pose_from_xyz_rpy(scene.robot.base_position, scene.robot.base_rpy))
    world = ArmWorld.from_scene(scene, robot)
    q = np.asarray(scene.robot.start, dtype=float)
    hits = world.colliding_links(q)
    lines.append(
        "  at start  collision-free"
        if not hits
        else "  at start  IN COLLISION: " + ", ".join(f"{a}-{b}" for a, b in hits[:4])
    )
    vis = target_visibility(scene, robot.frame_pose(q, "camera_optical_frame"))
    lines.append(f"  view      {vis.describe()}")
    return lines


def _range(values) -> str:
    mm = [1000.0 * float(v) for v in values]
    lo, hi = min(mm), max(mm)
    return f"{lo:.1f}" if lo == hi else f"{lo:.1f}-{hi:.1f}"
