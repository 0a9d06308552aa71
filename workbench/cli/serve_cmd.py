"""`workbench serve`: the browser workbench."""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    p = subparsers.add_parser("serve", help="the browser workbench (viser)")
    p.add_argument(
        "--host",
        default="127.0.0.1",
        help="interface to bind (default 127.0.0.1: this machine only)",
    )
    p.add_argument(
        "--port",
        type=int,
        default=8080,
        help="port (default 8080); a port in use is an error (exit 2); 0: any free port",
    )
    p.add_argument(
        "--allow-origin",
        action="append",
        default=[],
        metavar="ORIGIN",
        help="also accept the page's websocket from this origin, e.g. http://myhost:8080 "
        "(repeatable; * for any: unsafe). By default only the server's own address",
    )
    p.add_argument("--scene", metavar="FILE", help="a vsirrt-scene/1 or vsirrt-points/1 file")
    p.add_argument("--demo", action="store_true", help="start the teaching tour in every tab")
    p.add_argument(
        "--out-dir",
        default="workbench-output",
        help="where Save scene, Export and Record write their files (default ./workbench-output)",
    )
    p.set_defaults(run=run)


def run(args: argparse.Namespace) -> int:
    import time

    from workbench.cli import InvalidInput

    if not 0 <= args.port < 65536:
        raise InvalidInput(f"--port: {args.port} is not in 0..65535")
    from workbench.server.origin import normalize_origin

    for text in args.allow_origin:
        try:
            normalize_origin(text)
        except ValueError as exc:
            raise InvalidInput(f"--allow-origin: {exc}") from None
    scene = None
    if args.scene:
        from workbench.scene import load_any
        from workbench.server.limits import check_page_scene

        try:
            scene = load_any(args.scene)
        except OSError as exc:
            raise InvalidInput(f"--scene: cannot read {args.scene}: {exc.strerror}") from None
        try:
            check_page_scene(scene)
        except ValueError as exc:
            raise InvalidInput(f"--scene: {exc}") from None
    from workbench.server import Workbench
    from workbench.server.ports import PortInUse

    try:
        app = Workbench(
            host=args.host,
            port=args.port,
            scene=scene,
            demo=args.demo,
            out_dir=args.out_dir,
            allow_origins=args.allow_origin,
        )
    except PortInUse as exc:
        raise InvalidInput(exc.strerror) from None
    print(f"VS-IRRT workbench at {app.url}  (Ctrl-C stops it)", flush=True)
    print(f"files are written to {app.out_dir}", flush=True)
    try:
        while True:
            time.sleep(3600)
    except KeyboardInterrupt:
        app.stop()
    return 0
