"""``cpgmotion view``'s server: only the viewer's files and the named ones, no traversal,
no listing, bodies over the size limit refused; the printed URL; bad arguments. Hostile
clients: other hosts and origins refused, slow clients dropped, connections bounded,
large files streamed, the files named at start served whatever their paths name later."""

import contextlib
import http.client
import json
import os
import re
import resource
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from cpgmotion import view
from cpgmotion.view import SIZE_LIMIT, ViewError, make_server

REPO = Path(__file__).resolve().parents[1]
SECRET = (REPO / "pyproject.toml").read_text()


@pytest.fixture
def dist(tmp_path):
    """A stand-in build of the viewer: index, a bundle, a .wasm and a subfolder."""
    root = tmp_path / "dist"
    (root / "assets").mkdir(parents=True)
    (root / "index.html").write_text("<!doctype html><title>viewer</title>")
    (root / "main.js").write_text("console.log('viewer');")
    (root / "core_bg.wasm").write_bytes(b"\0asm\1\0\0\0")
    (root / "assets" / "style.css").write_text("body{}")
    return root


@pytest.fixture
def named(tmp_path):
    """A named clip and, beside it, a file that was not named."""
    folder = tmp_path / "clips"
    folder.mkdir()
    (folder / "walk one.bvh").write_text("HIERARCHY\nROOT Hips\n")
    (folder / "secret.bvh").write_text("not named")
    return folder


@pytest.fixture
def server(dist, named):
    srv = make_server([named / "walk one.bvh"], 0, dist)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    yield srv
    srv.shutdown()
    srv.server_close()


def request(srv, method, path, headers=None, body=None):
    """Sends `path` exactly as given (no client-side normalisation); (status, headers, body text)."""
    host, port = srv.server_address[:2]
    conn = http.client.HTTPConnection(host, port, timeout=10)
    conn.putrequest(method, path, skip_host="Host" in (headers or {}), skip_accept_encoding=True)
    for key, value in (headers or {}).items():
        conn.putheader(key, value)
    conn.endheaders()
    if body is not None:
        conn.send(body)
    response = conn.getresponse()
    data = response.read()
    conn.close()
    return response.status, dict(response.getheaders()), data.decode("utf-8", "replace")


def test_serves_the_viewer_with_its_content_types(server, dist):
    status, headers, body = request(server, "GET", "/")
    assert (status, body) == (200, (dist / "index.html").read_text())
    assert headers["Content-Type"].startswith("text/html")
    status, headers, body = request(server, "GET", "/main.js?v=1")
    assert (status, body) == (200, "console.log('viewer');")
    assert headers["Content-Type"].startswith("text/javascript")
    status, headers, _ = request(server, "GET", "/core_bg.wasm")
    assert (status, headers["Content-Type"]) == (200, "application/wasm")
    status, _, body = request(server, "GET", "/assets/style.css")
    assert (status, body) == (200, "body{}")


@pytest.mark.parametrize(
    "path",
    [
        "/../pyproject.toml",
        "/../../pyproject.toml",
        "/%2e%2e/pyproject.toml",
        "/%2E%2E/%2e%2e/pyproject.toml",
        "/%2e%2e%2fpyproject.toml",
        "/..%2f..%2fpyproject.toml",
        "/%252e%252e/pyproject.toml",
        "/assets/../../pyproject.toml",
        "/files/0/../../../pyproject.toml",
        "/files/0/%2e%2e%2fsecret.bvh",
        "/files/0/secret.bvh",
        "/files/1/secret.bvh",
        "//etc/passwd",
        "/%00",
        "/%ff%fe",
        str(REPO / "pyproject.toml"),
        "http://127.0.0.1:{port}/../pyproject.toml",
    ],
)
def test_refuses_paths_outside_the_viewer_and_the_named_files(server, path):
    status, _, body = request(server, "GET", path.format(port=server.server_address[1]))
    assert status == 404
    assert body.startswith("not found")
    assert "[project]" not in body and "not named" not in body


def test_serves_the_named_file_and_lists_it(server, named):
    status, _, listing = request(server, "GET", "/files.json")
    assert status == 200
    listing = json.loads(listing)
    assert listing["size_limit"] == SIZE_LIMIT
    assert listing["files"] == [
        {"name": "walk one.bvh", "url": "/files/0/walk%20one.bvh", "size": (named / "walk one.bvh").stat().st_size}
    ]
    status, _, body = request(server, "GET", listing["files"][0]["url"])
    assert (status, body) == (200, (named / "walk one.bvh").read_text())


@pytest.mark.parametrize("path", ["/assets/", "/assets", "/files/", "/files/0/", "/files", "/.."])
def test_lists_no_directory(server, path):
    status, _, body = request(server, "GET", path)
    assert status == 404
    assert len(body.splitlines()) == 1 and "style.css" not in body and "walk" not in body


def test_refuses_bodies_over_the_limit_with_413_before_reading_them(server):
    # The body is announced but never sent: the server must answer from the header alone.
    status, headers, body = request(server, "POST", "/", {"Content-Length": str(SIZE_LIMIT + 1)})
    assert status == 413
    assert body.strip() == f"request body of {SIZE_LIMIT + 1} bytes refused: over the limit of 64 MiB"
    assert headers["Connection"] == "close"
    status, _, body = request(server, "PUT", "/files/0/walk%20one.bvh", {"Content-Length": str(10 * SIZE_LIMIT)})
    assert status == 413 and "over the limit of 64 MiB" in body


def test_refuses_uploads_within_the_limit_as_not_allowed(server, named):
    status, _, body = request(server, "POST", "/files/0/walk%20one.bvh", {"Content-Length": "5"}, b"hello")
    assert status == 405 and body.strip() == "POST not allowed (read-only viewer)"
    assert (named / "walk one.bvh").read_text() == "HIERARCHY\nROOT Hips\n"
    status, _, body = request(server, "POST", "/", {"Transfer-Encoding": "chunked"})
    assert status == 411 and "Content-Length" in body


def test_is_bound_to_loopback_only(server):
    assert server.server_address[0] == "127.0.0.1"
    assert re.fullmatch(r"http://127\.0\.0\.1:\d+/", server.url)


def test_a_missing_build_says_to_run_make_web(tmp_path):
    with pytest.raises(ViewError, match=r"^the viewer is not built \(.*index.html is missing\): run `make web`$"):
        make_server([], 0, tmp_path / "nothing")


#: `cpgmotion view ARGV[2:]` run as the CLI runs it, with the viewer's build folder ARGV[1].
VIEW = (
    "import sys; from pathlib import Path; import cpgmotion.view as v; v.DIST = Path(sys.argv[1]); "
    "from cpgmotion.cli import main; sys.argv = ['cpgmotion', 'view', *sys.argv[2:]]; main()"
)


def run_view(dist: Path, *args: str, timeout: float = 30) -> subprocess.CompletedProcess:
    """`cpgmotion view ARGS` with the viewer's build folder pointed at `dist`."""
    return subprocess.run(
        [sys.executable, "-c", VIEW, str(dist), *args], capture_output=True, text=True, timeout=timeout
    )


def test_cli_prints_the_url_and_serves_the_named_file(dist, named):
    proc = subprocess.Popen(
        [sys.executable, "-c", VIEW, str(dist), str(named / "walk one.bvh"), "--no-open", "--port", "0"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        match = re.fullmatch(r"cpgmotion viewer: http://127\.0\.0\.1:(\d+)/\n", line)
        assert match, line + proc.stderr.read() if proc.poll() is not None else line
        conn = http.client.HTTPConnection("127.0.0.1", int(match[1]), timeout=10)
        conn.request("GET", "/files/0/walk%20one.bvh")
        response = conn.getresponse()
        assert (response.status, response.read().decode()) == (200, "HIERARCHY\nROOT Hips\n")
        conn.close()
    finally:
        proc.terminate()
        proc.wait(timeout=10)
    assert proc.stderr.read() == ""  # requests are not logged


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda d: d / "missing.bvh", r"error: .*missing\.bvh: no such file"),
        (lambda d: d, r"error: .*clips: not a file"),
        (
            lambda d: (d / "notes.txt").write_text("x") and d / "notes.txt",
            r"error: .*notes\.txt: not a clip or a model \(expected a \.bvh or \.json file\)",
        ),
    ],
)
def test_cli_refuses_bad_file_arguments_in_one_line(dist, named, make, message):
    result = run_view(dist, str(make(named)), "--no-open")
    assert result.returncode == 2
    assert re.fullmatch(message + "\n", result.stderr), result.stderr
    assert result.stdout == ""


def test_cli_refuses_a_file_over_the_size_limit(dist, tmp_path):
    big = tmp_path / "big.bvh"
    with big.open("wb") as fh:
        fh.truncate(SIZE_LIMIT + 1)  # sparse: no 64 MiB written
    result = run_view(dist, str(big), "--no-open")
    assert result.returncode == 2
    assert result.stderr == f"error: {big}: {SIZE_LIMIT + 1} bytes, over the viewer's limit of 64 MiB\n"


# Root reads any file whatever its mode (and these machines run as root), so the refusal
# is injected there: the open of that one path fails as it does for a file without read
# permission.
DENY_OPEN = (
    "import errno, os, sys; denied = os.path.abspath(sys.argv.pop(1)); real_open = os.open\n"
    "def deny(path, *args, **kwargs):\n"
    "    if os.path.abspath(os.fsdecode(path)) == denied: raise PermissionError(errno.EACCES, os.strerror(errno.EACCES), path)\n"
    "    return real_open(path, *args, **kwargs)\n"
    "os.open = deny\n"
)


def test_cli_refuses_an_unreadable_file(dist, named):
    path = named / "walk one.bvh"
    path.chmod(0)
    script, args = (DENY_OPEN + VIEW, [str(path)]) if os.geteuid() == 0 else (VIEW, [])
    result = subprocess.run(
        [sys.executable, "-c", script, *args, str(dist), str(path), "--no-open"],
        capture_output=True,
        text=True,
        timeout=30,
    )
    assert result.returncode == 2
    assert re.fullmatch(r"error: .*walk one\.bvh: cannot be read \(.*\)\n", result.stderr), result.stderr


def test_cli_refuses_three_files_a_bad_port_and_a_missing_build(dist, named, tmp_path):
    clip = str(named / "walk one.bvh")
    result = run_view(dist, clip, clip, clip, "--no-open")
    assert (result.returncode, result.stderr) == (
        2,
        "error: view takes at most two files (a clip or model, and one to blend with), got 3\n",
    )
    result = run_view(dist, "--port", "70000", "--no-open")
    assert (result.returncode, result.stderr) == (
        2,
        "error: invalid --port 70000 (expected 0 to 65535; 0 picks a free one)\n",
    )
    result = run_view(dist, "--port", str(10**300), "--no-open")
    assert (result.returncode, result.stderr) == (
        2,
        "error: invalid --port 1e+300 (expected 0 to 65535; 0 picks a free one)\n",
    )
    result = run_view(tmp_path / "no-build", "--no-open")
    assert result.returncode == 2
    assert re.fullmatch(r"error: the viewer is not built \(.*\): run `make web`\n", result.stderr)


# Hostile clients: pages on other origins, slow and non-reading clients, files swapped after start.


def raw_exchange(srv, data: bytes, timeout: float = 10) -> bytes:
    """Sends `data` as is and returns everything the server answers until it closes."""
    with socket.create_connection(srv.server_address[:2], timeout=timeout) as sock:
        sock.sendall(data)
        chunks = []
        while chunk := sock.recv(65536):
            chunks.append(chunk)
    return b"".join(chunks)


def status_of(answer: bytes) -> int:
    return int(answer.split(b" ", 2)[1])


@pytest.mark.parametrize(
    "host",
    [
        "attacker.example:{port}",
        "attacker.example",
        "127.0.0.1:{other}",
        "localhost:{other}",
        "127.0.0.1",
        "127.0.0.1:{port}.attacker.example",
        "127.0.0.2:{port}",
        "0.0.0.0:{port}",
        "localhost.:{port}",
    ],
)
def test_refuses_a_host_other_than_this_server(server, host):
    port = server.server_address[1]
    host = host.format(port=port, other=port + 1 if port < 65535 else port - 1)
    for path in ["/files.json", "/files/0/walk%20one.bvh", "/"]:
        status, _, body = request(server, "GET", path, {"Host": host})
        assert (status, body) == (
            403,
            f"request for {host!r} refused: this server answers only as 127.0.0.1:{port} or localhost\n",
        )


@pytest.mark.parametrize("path", ["/files.json", "/files/0/walk%20one.bvh"])
def test_refuses_a_request_without_a_host_or_with_two(server, path):
    port = server.server_address[1]
    answer = raw_exchange(server, f"GET {path} HTTP/1.0\r\n\r\n".encode())
    assert status_of(answer) == 403
    assert answer.endswith(
        b"\r\n\r\nrequest for 0 Host headers refused: this server answers only as 127.0.0.1:%d or localhost\n" % port
    )
    answer = raw_exchange(server, f"GET {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nHost: x:{port}\r\n\r\n".encode())
    assert status_of(answer) == 403 and b"2 Host headers" in answer and b"HIERARCHY" not in answer


@pytest.mark.parametrize("host", ["127.0.0.1:{port}", "localhost:{port}", "LocalHost:{port}", "[::1]:{port}"])
def test_answers_as_loopback_and_localhost(server, host, named):
    host = host.format(port=server.server_address[1])
    status, _, body = request(server, "GET", "/files/0/walk%20one.bvh", {"Host": host})
    assert (status, body) == (200, (named / "walk one.bvh").read_text())


def test_refuses_cross_origin_requests(server, named):
    port = server.server_address[1]
    for origin in [
        "http://attacker.example",
        f"http://attacker.example:{port}",
        "null",
        f"http://127.0.0.1:{port + 1}",
        f"https://127.0.0.1:{port}",
    ]:
        status, _, body = request(
            server, "POST", "/files/0/walk%20one.bvh", {"Origin": origin, "Content-Length": "5"}, b"hello"
        )
        assert (status, body) == (403, f"cross-origin request from {origin!r} refused\n")
        status, _, _ = request(
            server, "OPTIONS", "/files.json", {"Origin": origin, "Access-Control-Request-Method": "PUT"}
        )
        assert status == 403
        status, _, body = request(server, "GET", "/files.json", {"Origin": origin})
        assert status == 403 and "walk" not in body
    assert (named / "walk one.bvh").read_text() == "HIERARCHY\nROOT Hips\n"
    # The page's own origin passes the check; its method is then refused as before.
    for origin in [f"http://127.0.0.1:{port}", f"http://localhost:{port}"]:
        status, _, body = request(server, "POST", "/", {"Origin": origin, "Content-Length": "5"}, b"hello")
        assert (status, body) == (405, "POST not allowed (read-only viewer)\n")
        status, _, _ = request(server, "GET", "/files.json", {"Origin": origin})
        assert status == 200


def test_refuses_malformed_and_oversized_request_heads(server):
    assert status_of(raw_exchange(server, b"GET /\r\n\r\n")) == 400
    assert status_of(raw_exchange(server, b"GET / HTTP/2.0\r\nHost: x\r\n\r\n")) == 400
    assert status_of(raw_exchange(server, b"\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03\r\n\r\n")) == 400
    port = server.server_address[1]
    long = f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nX-Long: {'a' * 70000}\r\n\r\n".encode()
    assert status_of(raw_exchange(server, long)) == 431
    many = f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n".encode() + b"X-A: 1\r\n" * 200 + b"\r\n"
    assert status_of(raw_exchange(server, many)) == 431
    head = raw_exchange(server, f"HEAD /files.json HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
    assert head.startswith(b"HTTP/1.0 200 OK\r\n") and head.endswith(b"\r\n\r\n")  # headers only


def test_drops_a_client_that_sends_its_request_too_slowly(server, monkeypatch):
    monkeypatch.setattr(view, "REQUEST_TIMEOUT", 0.5)
    port = server.server_address[1]
    with (
        socket.create_connection(server.server_address[:2], timeout=5) as idle,
        socket.create_connection(server.server_address[:2], timeout=5) as slow,
    ):
        start = time.monotonic()
        slow.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n".encode())
        for _ in range(3):  # a header byte now and then, never the end of the head
            time.sleep(0.2)
            try:
                slow.sendall(b"X")
            except OSError:
                break
        assert recv_or_reset(idle) == b""  # closed without an answer
        assert recv_or_reset(slow) == b""
        assert time.monotonic() - start < 3
    assert request(server, "GET", "/files.json")[0] == 200


def test_a_new_client_takes_the_place_of_the_oldest_waiting_one_when_all_slots_are_taken(server, monkeypatch):
    monkeypatch.setattr(view, "MAX_CONNECTIONS", 8)
    port = server.server_address[1]
    slow = []
    try:
        for _ in range(20):
            sock = socket.create_connection(server.server_address[:2], timeout=5)
            sock.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n".encode())
            slow.append(sock)
        time.sleep(0.2)
        assert len(server.connections) <= 8
        assert request(server, "GET", "/files.json")[0] == 200
        # The first ones were closed to make room; the last ones still wait for their heads.
        assert all(recv_or_reset(sock) == b"" for sock in slow[:12])
        slow[-1].sendall(b"\r\n")
        assert recv_or_reset(slow[-1]).startswith(b"HTTP/1.0 200 OK\r\n")
    finally:
        for sock in slow:
            sock.close()


def test_a_new_client_takes_the_place_of_the_oldest_when_all_are_being_answered(dist, tmp_path, monkeypatch):
    monkeypatch.setattr(view, "MAX_CONNECTIONS", 4)
    big = tmp_path / "big.bvh"
    with big.open("wb") as fh:
        fh.truncate(20 * 2**20)
    srv = make_server([big], 0, dist)
    threading.Thread(target=srv.serve_forever, daemon=True).start()
    port = srv.server_address[1]
    clients = []
    try:
        for _ in range(4):  # each is sent the file and never reads: none waits on its request
            sock = socket.socket()
            sock.settimeout(10)
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
            sock.connect(srv.server_address[:2])
            sock.sendall(f"GET /files/0/big.bvh HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
            clients.append(sock)
            time.sleep(0.1)
        assert len(srv.connections) == 4 and not srv.waiting
        status, _, body = request(srv, "GET", "/files.json")
        assert status == 200 and json.loads(body)["files"][0]["name"] == "big.bvh"
        oldest = recv_or_reset(clients[0])  # closed: what it had been sent, then the end
        assert len(oldest) < 20 * 2**20
        deadline = time.monotonic() + 5
        while len(srv.connections) > 3 and time.monotonic() < deadline:  # the one answered closing
            time.sleep(0.01)
        assert len(srv.connections) == 3
    finally:
        for sock in clients:
            sock.close()
        srv.shutdown()
        srv.server_close()


def recv_or_reset(sock: socket.socket) -> bytes:
    """What the server sends on `sock` until it closes; b"" for a reset."""
    chunks = []
    try:
        while chunk := sock.recv(65536):
            chunks.append(chunk)
    except ConnectionResetError:
        return b""
    return b"".join(chunks)


def test_serves_the_file_named_at_start_after_its_path_is_swapped(server, named, tmp_path):
    path = named / "walk one.bvh"
    original = path.read_text()
    secret = tmp_path / "secret.txt"
    secret.write_text("the secret\n")
    for target in [Path("/etc/passwd"), secret]:
        path.unlink()
        path.symlink_to(target)
        status, _, body = request(server, "GET", "/files/0/walk%20one.bvh")
        assert (status, body) == (200, original)
    path.unlink()
    path.write_text("another file at the same path\n")
    assert request(server, "GET", "/files/0/walk%20one.bvh")[2] == original


def test_serves_edits_in_place_within_the_size_limit_only(server, named):
    path = named / "walk one.bvh"
    with path.open("r+") as fh:  # the same file, rewritten: what it holds now is served
        fh.write("HIERARCHY\nROOT Hip2\n")
    assert request(server, "GET", "/files/0/walk%20one.bvh")[::2] == (200, "HIERARCHY\nROOT Hip2\n")
    with path.open("r+b") as fh:
        fh.truncate(SIZE_LIMIT + 1)  # sparse
    status, _, body = request(server, "GET", "/files/0/walk%20one.bvh")
    assert (status, body) == (410, f"walk one.bvh: now {SIZE_LIMIT + 1} bytes, over the viewer's limit of 64 MiB\n")


def test_streams_a_large_file_whole_also_to_a_client_that_half_closes(dist, tmp_path):
    big = tmp_path / "big.bvh"
    data = os.urandom(5 * 2**20 + 12345)  # not a whole number of pieces
    big.write_bytes(data)
    srv = make_server([big], 0, dist)
    thread = threading.Thread(target=srv.serve_forever, daemon=True)
    thread.start()
    try:
        status, headers, _ = request(srv, "HEAD", "/files/0/big.bvh")
        assert (status, headers["Content-Length"]) == (200, str(len(data)))
        port = srv.server_address[1]
        for half_close in (False, True):
            with socket.create_connection(srv.server_address[:2], timeout=10) as sock:
                sock.sendall(
                    f"GET /files/0/big.bvh HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n"
                    f"GET /files.json HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode()
                )
                if half_close:
                    sock.shutdown(socket.SHUT_WR)
                answer = recv_or_reset(sock)
            head, _, body = answer.partition(b"\r\n\r\n")
            assert head.startswith(b"HTTP/1.0 200 OK\r\n") and b"\r\nConnection: close" in head
            assert body == data  # the second request is dropped, not answered
    finally:
        srv.shutdown()
        srv.server_close()


def test_cli_refuses_a_port_in_use_in_one_line(dist):
    with socket.create_server(("127.0.0.1", 0)) as taken:
        port = taken.getsockname()[1]
        result = run_view(dist, "--port", str(port), "--no-open")
    assert (result.returncode, result.stderr) == (
        2,
        f"error: cannot listen on 127.0.0.1:{port} (Address already in use)\n",
    )


def test_cli_refuses_a_fifo_without_waiting_for_a_writer(dist, tmp_path):
    fifo = tmp_path / "pipe.bvh"
    os.mkfifo(fifo)
    result = run_view(dist, str(fifo), "--no-open", timeout=20)
    assert (result.returncode, result.stderr) == (2, f"error: {fifo}: not a file\n")


@contextlib.contextmanager
def view_process(dist: Path, files: list[Path], **settings):
    """`cpgmotion view --no-open FILES` in a subprocess, its module constants overridden by
    `settings`; yields (pid, port) once it prints its URL."""
    code = (
        "import json, sys; from pathlib import Path; import cpgmotion.view as v; v.DIST = Path(sys.argv[1]); "
        "[setattr(v, k, x) for k, x in json.loads(sys.argv[2]).items()]; "
        "from cpgmotion.cli import main; sys.argv = ['cpgmotion', 'view', *sys.argv[3:]]; main()"
    )
    proc = subprocess.Popen(
        [sys.executable, "-c", code, str(dist), json.dumps(settings), "--no-open", *map(str, files)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        line = proc.stdout.readline()
        match = re.fullmatch(r"cpgmotion viewer: http://127\.0\.0\.1:(\d+)/\n", line)
        assert match, line + (proc.stderr.read() if proc.poll() is not None else "")
        yield proc.pid, int(match[1])
    finally:
        proc.terminate()
        proc.wait(timeout=10)


def proc_status(pid: int) -> dict[str, int]:
    """VmRSS and VmHWM (peak) in MB, Threads, and Sockets (open socket descriptors: the
    listener and the event loop's own two, then one per connection) of `pid`."""
    fields = dict(line.split(":", 1) for line in Path(f"/proc/{pid}/status").read_text().splitlines())
    sockets = 0
    for fd in os.listdir(f"/proc/{pid}/fd"):
        with contextlib.suppress(FileNotFoundError):  # closed since the listing
            sockets += os.readlink(f"/proc/{pid}/fd/{fd}").startswith("socket:")
    return {
        "VmRSS": int(fields["VmRSS"].split()[0]) / 1024,
        "VmHWM": int(fields["VmHWM"].split()[0]) / 1024,
        "Threads": int(fields["Threads"]),
        "Sockets": sockets,
    }


def settled_status(pid: int) -> dict[str, int]:
    """proc_status once its socket count holds still for 0.1 s (a closed connection gone)."""
    status = proc_status(pid)
    for _ in range(50):
        time.sleep(0.1)
        status, previous = proc_status(pid), status
        if status["Sockets"] == previous["Sockets"]:
            break
    return status


def timed_get(port: int, path: str) -> tuple[int, bytes, float]:
    """(status, body, seconds from connecting to the end of the body)."""
    start = time.monotonic()
    conn = http.client.HTTPConnection("127.0.0.1", port, timeout=10)
    conn.request("GET", path)
    response = conn.getresponse()
    body = response.read()
    conn.close()
    return response.status, body, time.monotonic() - start


def test_after_1000_slow_connections_a_request_is_answered_within_a_second(dist, named):
    soft, hard = resource.getrlimit(resource.RLIMIT_NOFILE)
    if soft < 1200:
        resource.setrlimit(resource.RLIMIT_NOFILE, (min(hard, 4096), hard))
    clip = (named / "walk one.bvh").read_bytes()
    with view_process(dist, [named / "walk one.bvh"]) as (pid, port):
        assert timed_get(port, "/files.json")[0] == 200  # serving: the event loop is up
        before = settled_status(pid)
        slow = []
        try:
            for _ in range(1000):  # slowloris: heads that never end, kept open
                sock = socket.create_connection(("127.0.0.1", port), timeout=5)
                sock.sendall(f"GET / HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\nX-Slow: ".encode())
                slow.append(sock)
            for sock in slow:  # and trickling
                with contextlib.suppress(OSError):
                    sock.send(b"z")
            status, body, seconds = timed_get(port, "/files/0/walk%20one.bvh")
            during = proc_status(pid)
        finally:
            for sock in slow:
                sock.close()
        assert (status, body) == (200, clip)
        assert seconds < 1.0
        assert during["Threads"] == before["Threads"]  # no thread per connection
        assert during["Sockets"] - before["Sockets"] <= view.MAX_CONNECTIONS
        deadline = time.monotonic() + 5
        while proc_status(pid)["Sockets"] > before["Sockets"] and time.monotonic() < deadline:
            time.sleep(0.05)
        after = proc_status(pid)
        status, body, seconds_after = timed_get(port, "/files/0/walk%20one.bvh")
        assert (status, body) == (200, clip) and seconds_after < 1.0
        assert after["Sockets"] == before["Sockets"] and after["VmRSS"] < 200 and after["VmHWM"] < 200
    print(
        f"slowloris: answered in {seconds * 1000:.1f} ms (after closing: {seconds_after * 1000:.1f} ms); "
        f"RSS {before['VmRSS']:.1f} MB before, {during['VmRSS']:.1f} during, {after['VmRSS']:.1f} after, "
        f"peak {after['VmHWM']:.1f}; threads {during['Threads']}; sockets during {during['Sockets']}"
    )


def test_50_clients_that_never_read_a_large_file_keep_the_server_small(dist, tmp_path):
    big = tmp_path / "big.bvh"
    with big.open("wb") as fh:
        fh.truncate(60_000_000)  # sparse: 60 MB served, none written
    with view_process(dist, [big], STALL_TIMEOUT=3.0) as (pid, port):
        assert timed_get(port, "/files.json")[0] == 200  # serving: the event loop is up
        before = settled_status(pid)
        clients = []
        try:
            for _ in range(50):
                sock = socket.socket()
                sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, 4096)
                sock.connect(("127.0.0.1", port))
                sock.sendall(f"GET /files/0/big.bvh HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n\r\n".encode())
                clients.append(sock)
            time.sleep(1.0)  # the server writes until every client's socket is full
            status, _, seconds = timed_get(port, "/files.json")
            during = proc_status(pid)
            assert status == 200 and seconds < 1.0
            assert during["Sockets"] - before["Sockets"] in (50, 51)  # held open (and the one answered)
            assert during["VmHWM"] < 300
            # Stalled for STALL_TIMEOUT, they are dropped.
            deadline = time.monotonic() + 10
            while proc_status(pid)["Sockets"] > before["Sockets"] and time.monotonic() < deadline:
                time.sleep(0.1)
            after = proc_status(pid)
            assert after["Sockets"] == before["Sockets"]
        finally:
            for sock in clients:
                sock.close()
    print(
        f"50 non-reading clients of 60 MB: RSS {before['VmRSS']:.1f} MB before, {during['VmRSS']:.1f} during, "
        f"peak {during['VmHWM']:.1f}; files.json answered in {seconds * 1000:.1f} ms; "
        f"sockets {before['Sockets']} before, {during['Sockets']} during, {after['Sockets']} after the stall timeout"
    )
