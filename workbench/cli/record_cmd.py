"""`workbench record SCENE --out FILE.viser`: a replayable recording of a planning and servo run."""

from __future__ import annotations

import argparse

from workbench.cli import seed_type
from workbench.cli.bars import add_quiet, run_bar, wanted


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("record", help="record a planning and servo run to a .viser replay")
    p.add_argument("scene", help="a vsirrt-scene/1 or vsirrt-points/1 file")
    p.add_argument("--out", required=True, help="the .viser file to write")
    p.add_argument("--planner", default="irrt")
    p.add_argument("--seed", type=seed_type, default=1)
    p.add_argument("--world", choices=("true", "perceived"), default="true")
    p.add_argument("--no-servo", action="store_true", help="record the planning only")
    p.add_argument(
        "--param",
        action="append",
        default=[],
        metavar="KEY=VALUE",
        help="a planner option (repeatable)",
    )
    add_quiet(p)
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    from workbench.cli import EXIT_FAILED, EXIT_OK, InvalidInput
    from workbench.planners import parse_param_strings
    from workbench.scene import load_any
    from workbench.server.recording import record_file

    if not args.out.endswith(".viser"):
        raise InvalidInput(f"--out: {args.out!r} must end in .viser")
    from workbench.fileio import check_writable

    check_writable(args.out, "--out")  # before the recording, not after it
    try:
        scene = load_any(args.scene)
    except OSError as exc:
        raise InvalidInput(f"scene: cannot read {args.scene}: {exc.strerror}") from None
    params = {k: _typed(v) for k, v in parse_param_strings(args.param).items()}
    with run_bar("record", wanted(args.quiet)) as bar:
        rec = record_file(
            scene,
            args.out,
            planner=args.planner,
            seed=args.seed,
            world=args.world,
            params=params,
            servo=not args.no_servo,
            progress=bar,
        )
    servo = f", servo {rec.servo_status}" if rec.servo_status else ""
    print(f"{args.out}: {rec.nbytes / 1e6:.2f} MB, plan {rec.status}{servo}")
    return EXIT_OK if rec.status == "success" else EXIT_FAILED


def _typed(text: str):
    low = text.strip().lower()
    if low in ("true", "false"):
        return low == "true"
    for cast in (int, float):
        try:
            return cast(text)
        except ValueError:
            pass
    return text
