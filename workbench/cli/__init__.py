"""The `workbench` command line.

Each command lives in its own module under `workbench.cli` with two functions:
`add_parser(subparsers)` (argparse only: cheap to import) and `run(args) -> int`, which imports
what the command needs. So `workbench plan` never imports the server stack.

Exit codes (interfaces spec): 0 success, 1 the run ended without success, 2 invalid input.
"""

from __future__ import annotations

import argparse
import importlib
import logging
import sys

# (command name, module) in the order `workbench --help` lists them.
COMMANDS = (
    ("serve", "workbench.cli.serve_cmd"),
    ("plan", "workbench.cli.plan_cmd"),
    ("pick", "workbench.cli.pick_cmd"),
    ("servo-sim", "workbench.cli.servo_cmd"),
    ("bench", "workbench.cli.bench_cmd"),
    ("sweep", "workbench.cli.sweep_cmd"),
    ("scene", "workbench.cli.scene_cmd"),
    ("record", "workbench.cli.record_cmd"),
    ("replay", "workbench.cli.replay_cmd"),
)

EXIT_OK, EXIT_FAILED, EXIT_INVALID = 0, 1, 2


def seed_type(text: str) -> int:
    """argparse type of `--seed`: an integer >= 0 (numpy's generators refuse negative seeds)."""
    try:
        value = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {text[:40]!r}") from None
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an integer >= 0, got {value}")
    return value


class InvalidInput(Exception):
    """Raised by a command for bad user input; main() prints it on one line and exits 2."""


class _Parser(argparse.ArgumentParser):
    def error(self, message: str) -> None:  # argparse's own usage errors are exit 2 too
        self.print_usage(sys.stderr)
        self.exit(EXIT_INVALID, f"{self.prog}: error: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    from workbench import __version__

    parser = _Parser(prog="workbench", description=__doc__.splitlines()[0])
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    parser.add_argument(
        "--version", action="version", version=f"%(prog)s {__version__} (vsirrt-workbench)"
    )
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    for _name, module_name in COMMANDS:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:
                raise
            continue  # a command whose module is not written yet
        module.add_parser(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(
        level=logging.DEBUG if args.verbose else logging.WARNING,
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        return int(args.run(args))
    except InvalidInput as exc:
        print(f"workbench {args.command}: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except ValueError as exc:  # validated options and scene files raise ValueError subclasses
        print(f"workbench {args.command}: {exc}", file=sys.stderr)
        return EXIT_INVALID
    except KeyboardInterrupt:
        return 130
    except BrokenPipeError:  # e.g. `workbench scene show FILE | head`: the reader left
        import os

        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())
        return 0
    except OSError as exc:  # a file the command reads or writes: one line, not a traceback
        where = f"{exc.filename}: " if exc.filename else ""
        print(f"workbench {args.command}: {where}{exc.strerror or exc}", file=sys.stderr)
        return EXIT_INVALID
