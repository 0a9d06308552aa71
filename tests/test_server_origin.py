"""The websocket refuses foreign web pages (issue 12, item 7) and a busy port is an error
(item 8): real handshakes against a running workbench, the real `workbench serve`."""

from __future__ import annotations

import socket
import subprocess
import sys
import urllib.request

import pytest
import viser
import websockets.asyncio.server
from websockets.exceptions import InvalidStatus
from websockets.sync.client import connect

from workbench.server import Workbench
from workbench.server.origin import normalize_origin
from workbench.server.ports import PortInUse


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


@pytest.fixture(scope="module")
def app(tmp_path_factory):
    wb = Workbench(
        host="127.0.0.1",
        port=_free_port(),
        out_dir=tmp_path_factory.mktemp("out"),
        allow_origins=["https://Remote.Example:9443"],
    )
    yield wb
    wb.stop()


def _handshake(port: int, origin: str | None) -> int:
    """The HTTP status of a viser websocket handshake sent with this Origin (101: opened)."""
    try:
        ws = connect(
            f"ws://127.0.0.1:{port}",
            origin=origin,
            subprotocols=[f"viser-v{viser.__version__}"],
            open_timeout=30,
        )
    except InvalidStatus as exc:
        return exc.response.status_code
    ws.close()
    return 101


def test_a_foreign_origin_is_refused(app):
    assert _handshake(app.server.get_port(), "http://evil.example") == 403


def test_the_servers_own_origin_is_accepted(app):
    port = app.server.get_port()
    assert _handshake(port, f"http://127.0.0.1:{port}") == 101
    assert _handshake(port, f"http://localhost:{port}") == 101


def test_the_same_host_on_another_port_is_foreign(app):
    port = app.server.get_port()
    assert _handshake(port, f"http://127.0.0.1:{port + 1}") == 403
    assert _handshake(port, f"https://127.0.0.1:{port}") == 403


def test_an_opaque_null_origin_is_refused(app):
    assert _handshake(app.server.get_port(), "null") == 403


def test_an_allowed_origin_is_accepted_in_any_case(app):
    assert _handshake(app.server.get_port(), "https://remote.example:9443") == 101


def test_a_program_without_an_origin_header_is_accepted(app):
    assert _handshake(app.server.get_port(), None) == 101


def test_the_page_itself_is_still_served(app):
    with urllib.request.urlopen(app.url, timeout=30) as r:
        assert r.status == 200 and b"<html" in r.read().lower()


def test_websockets_serve_is_restored_after_the_server_started(app):
    assert websockets.asyncio.server.serve.__module__ == "websockets.asyncio.server"


def test_another_viser_server_is_not_checked():
    port = _free_port()
    plain = viser.ViserServer(host="127.0.0.1", port=port, verbose=False)
    try:
        assert _handshake(port, "http://evil.example") == 101
    finally:
        plain.stop()


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("http://LocalHost:8080", "http://localhost:8080"),
        ("http://example.org:80/", "http://example.org"),
        ("https://[::1]:8443", "https://[::1]:8443"),
        ("*", "*"),
    ],
)
def test_origins_are_normalized_as_browsers_send_them(text, expected):
    assert normalize_origin(text) == expected


@pytest.mark.parametrize("text", ["example.org", "ftp://example.org", "http://h:8080/page", "null"])
def test_a_malformed_origin_is_refused_by_name(text):
    with pytest.raises(ValueError, match="origin"):
        normalize_origin(text)


def _serve(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "workbench", "serve", *args],
        capture_output=True,
        text=True,
        timeout=120,
    )


def test_serve_refuses_a_malformed_allow_origin_with_exit_2():
    r = _serve("--port", "0", "--allow-origin", "example.org")
    assert r.returncode == 2
    assert "--allow-origin" in r.stderr and "Traceback" not in r.stderr


# -- item 8: a busy port


@pytest.fixture
def busy_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        yield s.getsockname()[1]


def test_a_busy_port_raises_instead_of_moving_on(busy_port, tmp_path):
    with pytest.raises(PortInUse, match=f"--port: {busy_port} "):
        Workbench(host="127.0.0.1", port=busy_port, out_dir=tmp_path)


def test_serve_on_a_busy_port_exits_2_naming_the_port(busy_port):
    r = _serve("--port", str(busy_port))
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and f"--port: {busy_port} " in lines[0]
    assert "VS-IRRT workbench at" not in r.stdout


def test_port_0_serves_on_the_free_port_it_got(tmp_path):
    wb = Workbench(host="127.0.0.1", port=0, out_dir=tmp_path)
    try:
        port = wb.server.get_port()
        assert port > 0 and wb.url == f"http://127.0.0.1:{port}"
        assert _handshake(port, f"http://127.0.0.1:{port}") == 101
    finally:
        wb.stop()
