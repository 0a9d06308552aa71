"""Serving a `.viser` replay: viser's single-file client (`viser/client/build/index.html`) and
the recording on one loopback HTTP server, so `workbench replay FILE.viser` plays it with one
command and one URL (`http://HOST:PORT/?playbackPath=/FILE.viser`)."""

from __future__ import annotations

import http.server
import threading
import urllib.parse
from dataclasses import dataclass
from pathlib import Path


def client_html() -> Path:
    """viser's built single-file client (it plays a file given as `?playbackPath=URL`)."""
    import viser

    path = Path(viser.__file__).resolve().parent / "client" / "build" / "index.html"
    if not path.exists():
        raise FileNotFoundError(f"viser's client is missing at {path}")
    return path


@dataclass
class ReplayServer:
    """An HTTP server of the client page and one recording; `url` plays it."""

    httpd: http.server.ThreadingHTTPServer
    file_name: str
    thread: threading.Thread | None = None

    @property
    def url(self) -> str:
        host, port = self.httpd.server_address[:2]
        path = urllib.parse.quote(f"/{self.file_name}")
        return f"http://{host}:{port}/?playbackPath={path}"

    def serve_in_background(self) -> ReplayServer:
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()
        return self

    def stop(self) -> None:
        self.httpd.shutdown()
        self.httpd.server_close()


def make_server(recording: str | Path, host: str = "127.0.0.1", port: int = 0) -> ReplayServer:
    """A server (not yet serving) of `recording` (a .viser file) and viser's client; port 0
    picks a free port. OSError when the port is taken or the file cannot be read."""
    recording = Path(recording)
    data = recording.read_bytes()
    page = client_html().read_bytes()
    name = recording.name
    routes = {"/": (page, "text/html; charset=utf-8"), "/index.html": (page, "text/html")}
    routes[f"/{name}"] = (data, "application/octet-stream")

    class Handler(http.server.BaseHTTPRequestHandler):
        def do_GET(self) -> None:  # noqa: N802 (http.server's name)
            body, kind = routes.get(urllib.parse.unquote(self.path.split("?", 1)[0]), (b"", ""))
            if not kind:
                self.send_error(404, "only the replay page and its recording are served")
                return
            self.send_response(200)
            self.send_header("Content-Type", kind)
            self.send_header("Content-Length", str(len(body)))
            self.end_headers()
            self.wfile.write(body)

        def log_message(self, format: str, *args) -> None:  # quiet: no access log
            pass

    return ReplayServer(http.server.ThreadingHTTPServer((host, port), Handler), name)
