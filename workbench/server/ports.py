"""A busy port is an error, not a hint (issue 12, item 8).

viser tries the next port when the one asked for is taken (up to 1000 of them), so
`serve --port 8080` used to come up on 8081 while the user opened 8080 (maybe another
workbench). The workbench refuses instead: `PortInUse` names the port and what to do, and
`workbench serve` exits 2 with it. `--port 0` asks the system for any free port; the real URL
is then printed.
"""

from __future__ import annotations

import errno
import socket


class PortInUse(OSError):
    """The requested port cannot be bound on the requested host."""


def check_free(host: str, port: int) -> None:
    """Raise PortInUse if (host, port) cannot be bound right now (port 0: always free).

    Binds and releases a socket with SO_REUSEADDR, as asyncio's server does, so a port in
    TIME_WAIT counts as free exactly when viser could bind it. The workbench also compares
    the port viser did bind afterwards (`Workbench.__init__`), which closes the race.
    """
    if port == 0:
        return
    try:
        infos = socket.getaddrinfo(
            host or None, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE
        )
    except socket.gaierror as exc:
        raise PortInUse(
            errno.EADDRNOTAVAIL, f"--host: cannot resolve {host!r} ({exc.strerror})"
        ) from None
    for family, kind, proto, _name, address in infos:
        with socket.socket(family, kind, proto) as s:
            s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
            try:
                s.bind(address)
            except OSError as exc:
                raise in_use(host, port, exc.strerror or str(exc)) from None


def in_use(host: str, port: int, reason: str = "already in use") -> PortInUse:
    return PortInUse(
        errno.EADDRINUSE,
        f"--port: {port} on {host} is not available ({reason}): another program (or "
        "workbench) is using it; choose another --port, or --port 0 for any free port",
    )
