"""``cpgmotion view``: serves the browser viewer (``web/dist``) on 127.0.0.1.

The server answers only from two allowlists built at start, never by joining a request
path onto a folder: the viewer's built files (``web/dist``, walked once) and the files
named on the command line (``/files/<index>/<name>``). Anything else, a directory
included, is a 404 with a short message, so neither ``..`` nor its ``%2e%2e`` spellings
can reach another file. ``/files.json`` tells the page which files to open:
``{"files": [{"name", "url", "size"}], "size_limit"}`` (bytes). Requests with a body
(the page sends none) are refused: over :data:`SIZE_LIMIT` with 413 before reading it,
others with 405.
"""

from __future__ import annotations

import json
import mimetypes
import os
import threading
import urllib.parse
import webbrowser
from dataclasses import dataclass
from http import HTTPStatus
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

#: Largest file (named or uploaded) the viewer accepts, bytes; the page checks the same.
SIZE_LIMIT = 64 * 1024 * 1024
#: The viewer's build folder: ``web/dist`` of the repository this package lives in.
DIST = Path(__file__).resolve().parents[2] / "web" / "dist"
#: Content types by suffix; the .wasm one lets the browser compile while downloading.
CONTENT_TYPES = {
    ".html": "text/html; charset=utf-8",
    ".js": "text/javascript; charset=utf-8",
    ".mjs": "text/javascript; charset=utf-8",
    ".css": "text/css; charset=utf-8",
    ".wasm": "application/wasm",
    ".json": "application/json; charset=utf-8",
    ".bvh": "text/plain; charset=utf-8",
    ".map": "application/json; charset=utf-8",
}


class ViewError(OSError):
    """A viewer that cannot start (no build, a bad file argument); the CLI prints it and exits 2."""


@dataclass(frozen=True)
class Served:
    """One file the server may send: where it is on disk and its content type."""

    path: Path
    content_type: str


def content_type(path: Path) -> str:
    return CONTENT_TYPES.get(path.suffix.lower()) or mimetypes.guess_type(path.name)[0] or "application/octet-stream"


def dist_files(dist: Path) -> dict[str, Served]:
    """URL path (``/index.html``, ``/main.js``...) of every regular file under ``dist``;
    ``/`` is the index. Raises ViewError when there is no build."""
    index = dist / "index.html"
    if not index.is_file():
        raise ViewError(f"the viewer is not built ({index} is missing): run `make web`")
    routes = {}
    for root, _, names in os.walk(dist):
        for name in names:
            path = Path(root) / name
            if path.is_file():
                routes["/" + path.relative_to(dist).as_posix()] = Served(path, content_type(path))
    routes["/"] = routes["/index.html"]
    return routes


def named_files(paths: list[Path]) -> tuple[dict[str, Served], list[dict]]:
    """Routes and descriptions of the files named on the command line, each checked
    readable and within the size limit (ViewError otherwise: one line naming the file)."""
    routes, listing = {}, []
    for i, path in enumerate(paths):
        if not path.is_file():
            raise ViewError(f"{path}: no such file" if not path.exists() else f"{path}: not a file")
        size = path.stat().st_size
        if size > SIZE_LIMIT:
            raise ViewError(f"{path}: {size} bytes, over the viewer's limit of {SIZE_LIMIT // 2**20} MiB")
        try:
            with path.open("rb") as fh:
                fh.read(1)
        except OSError as exc:
            raise ViewError(f"{path}: cannot be read ({exc.strerror or exc})") from None
        if path.suffix.lower() not in (".bvh", ".json"):
            raise ViewError(f"{path}: not a clip or a model (expected a .bvh or .json file)")
        route = f"/files/{i}/{path.name}"
        routes[route] = Served(path.resolve(), content_type(path))
        listing.append({"name": path.name, "url": urllib.parse.quote(route), "size": size})
    return routes, listing


class ViewerHandler(BaseHTTPRequestHandler):
    """Answers GET and HEAD from the server's routes; refuses bodies and everything else."""

    server: ViewerServer
    server_version = "cpgmotion-view"
    sys_version = ""
    timeout = 30  # s: a client that stalls mid-request loses its connection, not a thread forever

    def log_message(self, format: str, *args) -> None:  # noqa: A002 (the base class's name)
        """Quiet: the terminal shows the URL line only."""

    def send_text(self, status: HTTPStatus, text: str) -> None:
        body = (text + "\n").encode()
        self.send_response(status)
        self.send_header("Content-Type", "text/plain; charset=utf-8")
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        if self.close_connection:
            self.send_header("Connection", "close")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def send_bytes(self, body: bytes, content_type: str) -> None:
        self.send_response(HTTPStatus.OK)
        self.send_header("Content-Type", content_type)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("Cache-Control", "no-store")
        self.send_header("X-Content-Type-Options", "nosniff")
        # Cross-origin isolation: the page's timers get their fine resolution (?bench).
        self.send_header("Cross-Origin-Opener-Policy", "same-origin")
        self.send_header("Cross-Origin-Embedder-Policy", "require-corp")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def refuse_body(self) -> bool:
        """Sends 413/411 for a body over the limit (or of unknown size) and returns True;
        a body within the limit is read and dropped (the caller still refuses the method)."""
        length = self.headers.get("Content-Length")
        if self.headers.get("Transfer-Encoding"):
            self.close_connection = True
            self.send_text(HTTPStatus.LENGTH_REQUIRED, "request bodies need a Content-Length")
            return True
        if length is None:
            return False
        try:
            size = int(length)
        except ValueError:
            size = -1
        if size < 0:
            self.close_connection = True
            self.send_text(HTTPStatus.BAD_REQUEST, f"invalid Content-Length {length[:40]!r}")
            return True
        if size > SIZE_LIMIT:
            self.close_connection = True  # the unread body must not be taken for a request
            self.send_text(HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
                           f"request body of {size} bytes refused: over the limit of {SIZE_LIMIT // 2**20} MiB")
            return True
        while size > 0:  # dropped in pieces: a refused upload is never held whole
            chunk = self.rfile.read(min(size, 1 << 16))
            if not chunk:
                break
            size -= len(chunk)
        return False

    def do_GET(self) -> None:
        if self.refuse_body():
            return
        # Decoded once, then looked up whole: "/%2e%2e/x" becomes "/../x", which no route is.
        path = urllib.parse.unquote(urllib.parse.urlsplit(self.path).path, errors="replace")
        if path == "/files.json":
            listing = {"files": self.server.listing, "size_limit": SIZE_LIMIT}
            self.send_bytes(json.dumps(listing).encode(), CONTENT_TYPES[".json"])
            return
        served = self.server.routes.get(path)
        if served is None:
            self.send_text(HTTPStatus.NOT_FOUND, "not found (this server serves the viewer and the files named "
                                                 "on its command line only)")
            return
        try:
            body = served.path.read_bytes()
        except OSError as exc:
            self.send_text(HTTPStatus.INTERNAL_SERVER_ERROR, f"{served.path.name}: cannot be read ({exc.strerror})")
            return
        self.send_bytes(body, served.content_type)

    do_HEAD = do_GET

    def refuse_method(self) -> None:
        if not self.refuse_body():
            self.send_text(HTTPStatus.METHOD_NOT_ALLOWED, f"{self.command} not allowed (read-only viewer)")

    do_POST = do_PUT = do_DELETE = do_PATCH = do_OPTIONS = refuse_method


class ViewerServer(ThreadingHTTPServer):
    """The HTTP server with its routes: the viewer's files and the named ones."""

    daemon_threads = True

    def __init__(self, port: int, routes: dict[str, Served], listing: list[dict]) -> None:
        self.routes = routes
        self.listing = listing
        super().__init__(("127.0.0.1", port), ViewerHandler)

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}/"


def make_server(files: list[Path], port: int = 0, dist: Path | None = None) -> ViewerServer:
    """A server (bound, not yet serving) for the viewer in ``dist`` (default :data:`DIST`)
    and ``files``; port 0 picks a free one. Raises ViewError for a bad file or a missing build."""
    if not 0 <= port <= 65535:
        raise ViewError(f"invalid --port {port} (expected 0 to 65535; 0 picks a free one)")
    named, listing = named_files(files)
    routes = dist_files(DIST if dist is None else dist)
    try:
        return ViewerServer(port, {**routes, **named}, listing)
    except OSError as exc:
        raise ViewError(f"cannot listen on 127.0.0.1:{port} ({exc.strerror or exc})") from None


def serve(files: list[Path], port: int = 0, open_browser: bool = True) -> None:
    """Serves until interrupted, printing the URL (one line) and opening the browser."""
    server = make_server(files, port)
    print(f"cpgmotion viewer: {server.url}", flush=True)
    if open_browser:
        threading.Thread(target=webbrowser.open, args=(server.url,), daemon=True).start()
    try:
        server.serve_forever()
    except KeyboardInterrupt:
        pass
    finally:
        server.server_close()
