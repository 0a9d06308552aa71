"""`workbench replay FILE.viser`: serve a recorded run and print the URL that plays it."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    p = subparsers.add_parser(
        "replay", help="serve a .viser replay (from `record` or the page) and print its URL"
    )
    p.add_argument("file", metavar="FILE.viser", help="a replay written by `workbench record`")
    p.add_argument("--host", default="127.0.0.1", help="interface (default 127.0.0.1)")
    p.add_argument("--port", type=int, default=8081, help="port (default 8081; 0: any free)")
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import time
    from pathlib import Path

    from workbench.cli import InvalidInput
    from workbench.server.replay import make_server

    path = Path(args.file)
    if path.suffix != ".viser":
        raise InvalidInput(f"FILE: {args.file!r} must end in .viser")
    if not path.is_file():
        raise InvalidInput(f"FILE: {args.file} does not exist")
    if not 0 <= args.port < 65536:
        raise InvalidInput(f"--port: {args.port} is not in 0..65535")
    try:
        server = make_server(path, args.host, args.port)
    except OSError as exc:
        raise InvalidInput(f"--port: cannot listen on {args.host}:{args.port}: {exc}") from None
    server.serve_in_background()
    print(f"replay of {path} at {server.url}  (Ctrl-C stops it)", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        server.stop()
    return 0
