"""Only the workbench's own page may open its websocket (issue 12, item 7).

A browser lets any web page the user visits open a websocket to 127.0.0.1, and the websocket
is the whole control surface of the workbench (plan, servo, write files). Browsers always send
the page's `Origin` with the handshake, so the server refuses (HTTP 403) a handshake whose
Origin is not the server's own scheme, host and port, or one the user allowed
(`serve --allow-origin`, for remote use behind another name or a proxy). A handshake without
an Origin header comes from a program, not a web page (a page cannot leave it out): allowed.

The own origins of a connection are `http://ADDRESS:PORT` for the address and port the
client connected to, plus the loopback names (`localhost`, `127.0.0.1`, `[::1]`) when that
address is a loopback one, plus `http://HOST:PORT` for the `--host` name given. They follow
the bound port, so `--port 0` (any free port) works as well. A DNS-rebinding page is refused
too: its Origin names the attacker's host, not one of these.

The hook: viser 1.1.1 calls `websockets.asyncio.server.serve(..., process_request=<its file
server>)` inside its own server thread and exposes no handshake hook (no `origins=`, no
subclass point: `ViserServer.__init__` builds and starts the websocket server in one go). So
`checking(policy)` replaces `websockets.asyncio.server.serve`, only while a `ViserServer` is
being constructed inside it, with a subclass that wraps viser's `process_request` in the
policy's check (websockets' documented way to refuse a handshake: return
`connection.respond(403, ...)`). Outside the block websockets is untouched; a server started
elsewhere meanwhile (e.g. a recording's private loopback server) would at worst get the same
own-origin check, which it does not need but does not mind. tests/test_server_origin.py
checks the patch against a real handshake, so a viser that stops calling `serve` this way
fails there, not silently.
"""

from __future__ import annotations

import http
import inspect
import ipaddress
import threading
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any
from urllib.parse import urlsplit

import websockets.asyncio.server as ws_server

LOOPBACK_NAMES = ("localhost", "127.0.0.1", "[::1]")
ANY_ORIGIN = "*"

_lock = threading.Lock()  # one `checking` block at a time (the patch is module-wide)


def normalize_origin(text: str) -> str:
    """`scheme://host[:port]`, lower-cased, as browsers send it; ValueError naming the
    problem for anything else (a path, no scheme, a port out of range). `*` is kept."""
    text = text.strip()
    if text == ANY_ORIGIN:
        return text
    parts = urlsplit(text)
    if parts.scheme not in ("http", "https") or not parts.hostname:
        raise ValueError(f"{text!r} is not an origin like http://HOST:PORT")
    if parts.path not in ("", "/") or parts.query or parts.fragment or parts.username:
        raise ValueError(f"{text!r} is not an origin: it has more than scheme, host and port")
    try:
        port = parts.port
    except ValueError:
        raise ValueError(f"{text!r}: the port is not a number in 0..65535") from None
    host = parts.hostname.lower()
    if ":" in host:
        host = f"[{host}]"
    default = {"http": 80, "https": 443}[parts.scheme]
    return f"{parts.scheme}://{host}" + ("" if port in (None, default) else f":{port}")


def _is_loopback(address: str) -> bool:
    try:
        return ipaddress.ip_address(address.strip("[]")).is_loopback
    except ValueError:
        return address.lower() == "localhost"


def _host_part(address: str) -> str:
    return f"[{address}]" if ":" in address and not address.startswith("[") else address


@dataclass(frozen=True)
class OriginPolicy:
    """Which browser pages may connect: the server's own origins, and `allowed` (normalized
    origins, or `*` for any)."""

    host: str = "127.0.0.1"
    allowed: tuple[str, ...] = ()

    @classmethod
    def of(cls, host: str, allow: Sequence[str] = ()) -> OriginPolicy:
        return cls(host=host, allowed=tuple(normalize_origin(a) for a in allow))

    def own_origins(self, local_address: str, port: int) -> set[str]:
        """The origins of pages this server itself serves to a client that connected to
        local_address:port."""
        hosts = {_host_part(local_address)}
        if self.host and not _is_unspecified(self.host):  # a wildcard bind names no host
            hosts.add(_host_part(self.host))
        if any(_is_loopback(h) for h in hosts):
            hosts.update(LOOPBACK_NAMES)
        return {f"http://{h.lower()}:{port}" for h in hosts}

    def allows(self, origin: str | None, local_address: str, port: int) -> bool:
        if origin is None:  # not a browser page (see the module docstring)
            return True
        if ANY_ORIGIN in self.allowed:
            return True
        try:
            origin = normalize_origin(origin)
        except ValueError:  # "null" (sandboxed frames, file://) and other junk
            return False
        return origin in self.allowed or origin in self.own_origins(local_address, port)


def _checked(policy: OriginPolicy, inner: Any) -> Any:
    """viser's process_request with the origin check in front of websocket handshakes."""

    async def process_request(connection: ws_server.ServerConnection, request: Any) -> Any:
        if request.headers.get("Upgrade", "").lower() == "websocket":
            origin = request.headers.get("Origin")
            address, port = connection.local_address[:2]
            if not policy.allows(origin, address, port):
                return connection.respond(
                    http.HTTPStatus.FORBIDDEN,
                    f"websocket from origin {origin} refused: not this workbench's page "
                    "(workbench serve --allow-origin ORIGIN allows one)\n",
                )
        if inner is None:
            return None
        response = inner(connection, request)
        return await response if inspect.isawaitable(response) else response

    return process_request


@contextmanager
def checking(policy: OriginPolicy) -> Iterator[None]:
    """Websocket servers started by viser inside this block check Origins with `policy`."""
    with _lock:
        original = ws_server.serve

        class serve(original):  # type: ignore[valid-type, misc]
            def __init__(self, *args: Any, process_request: Any = None, **kwargs: Any) -> None:
                super().__init__(*args, process_request=_checked(policy, process_request), **kwargs)

        ws_server.serve = serve  # type: ignore[misc]
        try:
            yield
        finally:
            ws_server.serve = original  # type: ignore[misc]


def _is_unspecified(host: str) -> bool:
    """True for the wildcard addresses a server binds to on every interface (IPv4 or IPv6)."""
    try:
        return ipaddress.ip_address(host.strip("[]")).is_unspecified
    except ValueError:  # a name, not an address
        return False
