"""``cpgmotion view``: serves the browser viewer (``web/dist``) on 127.0.0.1.

The server answers only from two allowlists built at start, never by joining a request
path onto a folder: the viewer's built files (``web/dist``, walked once) and the files
named on the command line (``/files/<index>/<name>``). Each is opened once at start and
served from that descriptor, so what is served is the file that was there at start,
whatever its path names later (a symlink swapped in afterwards is never followed).
Anything else, a directory included, is a 404 with a short message, so neither ``..`` nor
its ``%2e%2e`` spellings can reach another file. ``/files.json`` tells the page which
files to open: ``{"files": [{"name", "url", "size"}], "size_limit"}`` (bytes).

Only requests addressed to this server are answered: a ``Host`` other than
``127.0.0.1:PORT``, ``localhost:PORT`` or ``[::1]:PORT`` (a page on another origin whose
name was rebound to 127.0.0.1) and an ``Origin`` other than those are refused with 403.
Requests with a body (the page sends none) are refused: over :data:`SIZE_LIMIT` with 413
before reading it, others with 405.

One thread serves every connection (asyncio), one request each: at most
:data:`MAX_CONNECTIONS` at once, each request read within :data:`REQUEST_TIMEOUT`,
responses streamed in :data:`CHUNK` pieces to a client that must take each within
:data:`STALL_TIMEOUT`. When every slot is taken, a new connection takes the place of the
oldest one waiting on its client (for its request, or to close after its answer), or
else of the oldest one.
"""

from __future__ import annotations

import asyncio
import email.utils
import http.client
import io
import json
import mimetypes
import os
import re
import socket
import stat
import threading
import urllib.parse
import webbrowser
from dataclasses import dataclass
from http import HTTPStatus
from pathlib import Path

from .files import number_text

#: Largest file (named or uploaded) the viewer accepts, bytes; the page checks the same.
SIZE_LIMIT = 64 * 1024 * 1024
#: Connections served at once; one more takes the place of an old one.
MAX_CONNECTIONS = 256
#: Seconds from connecting to the end of the request (its line, headers and any body).
REQUEST_TIMEOUT = 10.0
#: Seconds a client may take to accept the next piece of a response, or to close after it,
#: before it is dropped.
STALL_TIMEOUT = 30.0
#: Bytes of a response read from its file and handed to the socket at a time.
CHUNK = 64 * 1024
#: Bytes of kernel send buffer asked for each connection (the kernel doubles it).
SEND_BUFFER = 256 * 1024
#: Bytes of request line and headers accepted (a longer one gets 431), and their count.
HEAD_LIMIT = 64 * 1024
HEADER_COUNT_LIMIT = 100
#: Connections the kernel queues before they are accepted.
BACKLOG = 128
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
#: ``METHOD TARGET HTTP/1.x``: the method a token (RFC 9110), the target without spaces.
REQUEST_LINE = re.compile(rb"([!#$%&'*+.^_`|~0-9A-Za-z-]{1,32}) ([^\s]+) HTTP/1\.[01]\r?\n")
#: Headers a file response carries besides its type and length.
FILE_HEADERS = [
    ("Cache-Control", "no-store"),
    ("X-Content-Type-Options", "nosniff"),
    # Cross-origin isolation: the page's timers get their fine resolution (?bench).
    ("Cross-Origin-Opener-Policy", "same-origin"),
    ("Cross-Origin-Embedder-Policy", "require-corp"),
]


class ViewError(OSError):
    """A viewer that cannot start (no build, a bad file argument); the CLI prints it and exits 2."""


@dataclass(frozen=True)
class Served:
    """One file the server may send: its descriptor (opened at start, owned by the server),
    its name for messages and its content type."""

    fd: int
    name: str
    content_type: str


class Refusal(Exception):
    """A request answered with a one-line text instead of what it asked for."""

    def __init__(self, status: HTTPStatus, text: str) -> None:
        super().__init__(text)
        self.status = status
        self.text = text


def content_type(path: Path) -> str:
    return CONTENT_TYPES.get(path.suffix.lower()) or mimetypes.guess_type(path.name)[0] or "application/octet-stream"


def open_regular(path: Path) -> tuple[int, int]:
    """(descriptor, size in bytes) of the regular file at ``path``, opened for reading
    without blocking on a FIFO; ViewError naming the file otherwise."""
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | os.O_CLOEXEC | os.O_NOCTTY)
    except (FileNotFoundError, NotADirectoryError):
        raise ViewError(f"{path}: no such file") from None
    except OSError as exc:
        raise ViewError(f"{path}: cannot be read ({exc.strerror or exc})") from None
    info = os.fstat(fd)
    if not stat.S_ISREG(info.st_mode):
        os.close(fd)
        raise ViewError(f"{path}: not a file")
    return fd, info.st_size


def close_all(routes: dict[str, Served]) -> None:
    for fd in {served.fd for served in routes.values()}:
        os.close(fd)


def dist_files(dist: Path) -> dict[str, Served]:
    """URL path (``/index.html``, ``/main.js``...) of every regular file under ``dist``,
    each opened; ``/`` is the index. Raises ViewError when there is no build."""
    index = dist / "index.html"
    if not index.is_file():
        raise ViewError(f"the viewer is not built ({index} is missing): run `make web`")
    routes: dict[str, Served] = {}
    try:
        for root, _, names in os.walk(dist):
            for name in names:
                path = Path(root) / name
                if path.is_file():
                    fd, _ = open_regular(path)
                    routes["/" + path.relative_to(dist).as_posix()] = Served(fd, name, content_type(path))
    except ViewError:
        close_all(routes)
        raise
    routes["/"] = routes["/index.html"]
    return routes


def named_files(paths: list[Path]) -> tuple[dict[str, Served], list[dict]]:
    """Routes and descriptions of the files named on the command line, each opened and
    checked a regular file within the size limit (ViewError otherwise: one line naming the file)."""
    routes: dict[str, Served] = {}
    listing = []
    try:
        for i, path in enumerate(paths):
            fd, size = open_regular(path)
            route = f"/files/{i}/{path.name}"
            routes[route] = Served(fd, path.name, content_type(path))
            if size > SIZE_LIMIT:
                raise ViewError(f"{path}: {size} bytes, over the viewer's limit of {SIZE_LIMIT // 2**20} MiB")
            if path.suffix.lower() not in (".bvh", ".json"):
                raise ViewError(f"{path}: not a clip or a model (expected a .bvh or .json file)")
            listing.append({"name": path.name, "url": urllib.parse.quote(route), "size": size})
    except ViewError:
        close_all(routes)
        raise
    return routes, listing


def response_head(status: HTTPStatus, headers: list[tuple[str, str]]) -> bytes:
    """Status line and headers of a response that ends its connection."""
    lines = [
        f"HTTP/1.0 {status.value} {status.phrase}",
        "Server: cpgmotion-view",
        f"Date: {email.utils.formatdate(usegmt=True)}",
        *(f"{k}: {v}" for k, v in headers),
        "Connection: close",
        "",
        "",
    ]
    return "\r\n".join(lines).encode("latin-1")


def text_response(status: HTTPStatus, text: str, head_only: bool = False) -> bytes:
    body = (text + "\n").encode()
    head = response_head(
        status,
        [
            ("Content-Type", "text/plain; charset=utf-8"),
            ("Content-Length", str(len(body))),
            ("Cache-Control", "no-store"),
        ],
    )
    return head if head_only else head + body


async def read_head(reader: asyncio.StreamReader) -> tuple[str, str, http.client.HTTPMessage]:
    """(method, target, headers) of the next request; Refusal for a malformed or oversized
    one, EOFError for a connection closed before its request ended."""
    line = await read_line(reader)
    match = REQUEST_LINE.fullmatch(line)
    if match is None:
        raise Refusal(HTTPStatus.BAD_REQUEST, "bad request line (expected METHOD TARGET HTTP/1.x)")
    lines, size = [], len(line)
    while (line := await read_line(reader)) not in (b"\r\n", b"\n"):
        size += len(line)
        lines.append(line)
        if size > HEAD_LIMIT or len(lines) > HEADER_COUNT_LIMIT:
            raise Refusal(
                HTTPStatus.REQUEST_HEADER_FIELDS_TOO_LARGE,
                f"request headers refused: over {HEADER_COUNT_LIMIT} lines or {HEAD_LIMIT // 1024} KiB",
            )
    lines.append(b"\r\n")
    try:
        headers = http.client.parse_headers(io.BytesIO(b"".join(lines)))
    except http.client.HTTPException:
        raise Refusal(HTTPStatus.BAD_REQUEST, "malformed request headers") from None
    return match[1].decode("ascii"), match[2].decode("latin-1"), headers


async def read_line(reader: asyncio.StreamReader) -> bytes:
    try:
        line = await reader.readline()
    except ValueError:  # the reader's limit: a line longer than HEAD_LIMIT
        raise Refusal(
            HTTPStatus.REQUEST_HEADER_FIELDS_TOO_LARGE, f"request line or header over {HEAD_LIMIT // 1024} KiB refused"
        ) from None
    if not line.endswith(b"\n"):
        raise EOFError
    return line


def listening_socket(port: int) -> socket.socket:
    """A TCP socket listening on 127.0.0.1:``port`` (0: a free one); OSError as bind() says."""
    sock = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)  # a restart within TIME_WAIT
        sock.bind(("127.0.0.1", port))
        sock.listen(BACKLOG)
    except OSError:
        sock.close()
        raise
    return sock


class ViewerServer:
    """The HTTP server with its routes (the viewer's files and the named ones), bound to
    127.0.0.1 at construction; ``serve_forever`` runs it (in any thread), ``shutdown``
    stops it from another, ``server_close`` releases the socket and the files."""

    def __init__(self, port: int, routes: dict[str, Served], listing: list[dict]) -> None:
        self.routes = routes
        self.listing = listing
        self.socket = listening_socket(port)
        self.server_address = self.socket.getsockname()
        port = self.server_address[1]
        #: Host values naming this server; a port of 80 may be left out.
        self.hosts = {f"{host}:{port}" for host in ("127.0.0.1", "localhost", "[::1]")}
        if port == 80:
            self.hosts |= {"127.0.0.1", "localhost", "[::1]"}
        self.origins = {f"http://{host}" for host in self.hosts}
        #: Open connections and their tasks.
        self.connections: dict[asyncio.StreamWriter, asyncio.Task] = {}
        #: Connections waiting on their client (for its request, or for it to close after
        #: its answer), oldest first (a dict keeps the order, as in ``connections``).
        self.waiting: dict[asyncio.StreamWriter, None] = {}
        self.loop: asyncio.AbstractEventLoop | None = None
        self.stop: asyncio.Event | None = None
        self.started = threading.Event()
        self.stopped = threading.Event()

    @property
    def url(self) -> str:
        host, port = self.server_address[:2]
        return f"http://{host}:{port}/"

    def serve_forever(self) -> None:
        try:
            asyncio.run(self.main())
        finally:
            self.stopped.set()

    def shutdown(self) -> None:
        """Stops ``serve_forever`` (called in another thread) and waits for it to return."""
        while not self.stopped.is_set():  # set too when it ended, or failed before serving
            if self.started.wait(0.05):
                assert self.loop is not None and self.stop is not None  # main() sets both before started
                self.loop.call_soon_threadsafe(self.stop.set)
                self.stopped.wait()

    def server_close(self) -> None:
        self.socket.close()
        close_all(self.routes)
        self.routes = {}

    async def main(self) -> None:
        self.loop = asyncio.get_running_loop()
        self.stop = asyncio.Event()
        server = await asyncio.start_server(self.connection, sock=self.socket, limit=HEAD_LIMIT, backlog=BACKLOG)
        self.started.set()
        try:
            await self.stop.wait()
        finally:
            server.close()
            tasks = list(self.connections.values())
            for writer in list(self.connections):
                writer.transport.abort()
            await asyncio.gather(*tasks, return_exceptions=True)

    def make_room(self) -> None:
        """Drops the oldest connection waiting on its client, or else the oldest one: a
        new client is always heard, however many old ones hold on."""
        oldest = next(iter(self.waiting or self.connections))
        self.waiting.pop(oldest, None)
        self.connections.pop(oldest)  # counted out now, though its task leaves a turn later
        oldest.transport.abort()  # the task sees the stream end and leaves

    async def connection(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        """One connection: one request read within REQUEST_TIMEOUT, then its answer."""
        if len(self.connections) >= MAX_CONNECTIONS:
            self.make_room()
        # The kernel's own buffer for a client that does not read stays small too.
        writer.get_extra_info("socket").setsockopt(socket.SOL_SOCKET, socket.SO_SNDBUF, SEND_BUFFER)
        task = asyncio.current_task()
        assert task is not None  # a coroutine always runs in a task
        self.connections[writer] = task
        self.waiting[writer] = None
        try:
            await self.exchange(reader, writer)
        except (EOFError, TimeoutError, OSError):
            pass  # closed, too slow or gone: dropped without (the rest of) an answer
        except asyncio.CancelledError:
            pass  # the server stops (Python 3.11's asyncio would report a handler ended so as an error)
        finally:
            self.waiting.pop(writer, None)
            self.connections.pop(writer, None)
            writer.transport.abort()

    async def exchange(self, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
        """Reads the request and answers it; EOFError, TimeoutError or OSError when the
        client leaves, stalls or is dropped."""
        method = None
        try:
            try:
                async with asyncio.timeout(REQUEST_TIMEOUT):
                    method, target, headers = await read_head(reader)
                    self.check_addressed(headers)
                    await drop_body(reader, headers)
            finally:
                self.waiting.pop(writer, None)
            await self.answer(method, target, writer)
        except Refusal as refusal:
            writer.write(text_response(refusal.status, refusal.text, head_only=method == "HEAD"))
        writer.write_eof()
        if writer in self.connections:  # not dropped meanwhile
            self.waiting[writer] = None
        async with asyncio.timeout(STALL_TIMEOUT):
            # Until the client closes, what it still sends (a body not read, a second
            # request) is dropped: closing on unread bytes would reset the connection,
            # which can lose the end of the answer.
            while await reader.read(CHUNK):
                pass
            writer.close()
            await writer.wait_closed()

    def check_addressed(self, headers: http.client.HTTPMessage) -> None:
        """Refusal (403) unless the request names this server as its Host and comes from
        no other origin: a page elsewhere that rebinds its name to 127.0.0.1 sends its own."""
        hosts = headers.get_all("Host") or []
        if len(hosts) != 1 or hosts[0].strip().lower() not in self.hosts:
            shown = repr(hosts[0][:80]) if len(hosts) == 1 else f"{len(hosts)} Host headers"
            raise Refusal(
                HTTPStatus.FORBIDDEN,
                f"request for {shown} refused: this server answers only as "
                f"{self.server_address[0]}:{self.server_address[1]} or localhost",
            )
        origins = headers.get_all("Origin") or []
        if origins and (len(origins) > 1 or origins[0].strip().lower() not in self.origins):
            raise Refusal(HTTPStatus.FORBIDDEN, f"cross-origin request from {origins[0][:80]!r} refused")

    async def answer(self, method: str, target: str, writer: asyncio.StreamWriter) -> None:
        """Sends what a checked request asks for, or raises Refusal."""
        if method not in ("GET", "HEAD"):
            raise Refusal(HTTPStatus.METHOD_NOT_ALLOWED, f"{method} not allowed (read-only viewer)")
        head_only = method == "HEAD"
        # Decoded once, then looked up whole: "/%2e%2e/x" becomes "/../x", which no route is.
        path = urllib.parse.unquote(urllib.parse.urlsplit(target).path, errors="replace")
        if path == "/files.json":
            body = json.dumps({"files": self.listing, "size_limit": SIZE_LIMIT}).encode()
            head = response_head(
                HTTPStatus.OK,
                [("Content-Type", CONTENT_TYPES[".json"]), ("Content-Length", str(len(body))), *FILE_HEADERS],
            )
            writer.write(head if head_only else head + body)
            return
        served = self.routes.get(path)
        if served is None:
            raise Refusal(
                HTTPStatus.NOT_FOUND,
                "not found (this server serves the viewer and the files named on its command line only)",
            )
        try:
            size = os.fstat(served.fd).st_size
        except OSError as exc:
            raise Refusal(HTTPStatus.INTERNAL_SERVER_ERROR, f"{served.name}: cannot be read ({exc.strerror})") from None
        if size > SIZE_LIMIT:  # grown in place since start
            raise Refusal(
                HTTPStatus.GONE,
                f"{served.name}: now {size} bytes, over the viewer's limit of {SIZE_LIMIT // 2**20} MiB",
            )
        writer.write(
            response_head(
                HTTPStatus.OK, [("Content-Type", served.content_type), ("Content-Length", str(size)), *FILE_HEADERS]
            )
        )
        if head_only:
            return
        # Streamed: the transport holds at most about two pieces per client, whatever the file.
        for offset in range(0, size, CHUNK):
            piece = os.pread(served.fd, min(CHUNK, size - offset), offset)
            if not piece:
                raise EOFError  # truncated since its size was read: the client sees a short body
            writer.write(piece)
            async with asyncio.timeout(STALL_TIMEOUT):
                await writer.drain()
            # drain() returns at once while the socket takes everything: yielding here lets
            # the other clients (a new request among them) have their turn between pieces.
            await asyncio.sleep(0)


async def drop_body(reader: asyncio.StreamReader, headers: http.client.HTTPMessage) -> None:
    """Reads and drops a request body within the limit (the caller still refuses the
    method); Refusal for one over the limit (413, before reading it) or of unknown size."""
    if headers.get("Transfer-Encoding"):
        raise Refusal(HTTPStatus.LENGTH_REQUIRED, "request bodies need a Content-Length")
    lengths = headers.get_all("Content-Length") or []
    if not lengths:
        return
    if len(lengths) > 1 or not re.fullmatch(r"[0-9]{1,20}", lengths[0].strip()):
        raise Refusal(HTTPStatus.BAD_REQUEST, f"invalid Content-Length {lengths[0][:40]!r}")
    size = int(lengths[0])
    if size > SIZE_LIMIT:
        raise Refusal(
            HTTPStatus.REQUEST_ENTITY_TOO_LARGE,
            f"request body of {size} bytes refused: over the limit of {SIZE_LIMIT // 2**20} MiB",
        )
    while size > 0:  # dropped in pieces: a refused upload is never held whole
        piece = await reader.read(min(size, CHUNK))
        if not piece:
            raise EOFError
        size -= len(piece)


def make_server(files: list[Path], port: int = 0, dist: Path | None = None) -> ViewerServer:
    """A server (bound, not yet serving) for the viewer in ``dist`` (default :data:`DIST`)
    and ``files``; port 0 picks a free one. Raises ViewError for a bad file or a missing build."""
    if not 0 <= port <= 65535:
        raise ViewError(f"invalid --port {number_text(port)} (expected 0 to 65535; 0 picks a free one)")
    named, listing = named_files(files)
    try:
        routes = {**dist_files(DIST if dist is None else dist), **named}
    except ViewError:
        close_all(named)
        raise
    try:
        return ViewerServer(port, routes, listing)
    except OSError as exc:
        close_all(routes)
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
