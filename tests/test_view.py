"""``cpgmotion view``'s server: only the viewer's files and the named ones, no traversal,
no listing, bodies over the size limit refused; the printed URL; bad arguments."""

import http.client
import json
import os
import re
import subprocess
import sys
import threading
from pathlib import Path

import pytest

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
    conn.putrequest(method, path, skip_accept_encoding=True)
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
        "http://127.0.0.1/../pyproject.toml",
    ],
)
def test_refuses_paths_outside_the_viewer_and_the_named_files(server, path):
    status, _, body = request(server, "GET", path)
    assert status == 404
    assert body.startswith("not found")
    assert "[project]" not in body and "not named" not in body


def test_serves_the_named_file_and_lists_it(server, named):
    status, _, listing = request(server, "GET", "/files.json")
    assert status == 200
    listing = json.loads(listing)
    assert listing["size_limit"] == SIZE_LIMIT
    assert listing["files"] == [{"name": "walk one.bvh", "url": "/files/0/walk%20one.bvh",
                                  "size": (named / "walk one.bvh").stat().st_size}]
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
    return subprocess.run([sys.executable, "-c", VIEW, str(dist), *args], capture_output=True, text=True,
                          timeout=timeout)


def test_cli_prints_the_url_and_serves_the_named_file(dist, named):
    proc = subprocess.Popen([sys.executable, "-c", VIEW, str(dist), str(named / "walk one.bvh"), "--no-open",
                             "--port", "0"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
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
        (lambda d: (d / "notes.txt").write_text("x") and d / "notes.txt",
         r"error: .*notes\.txt: not a clip or a model \(expected a \.bvh or \.json file\)"),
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


@pytest.mark.skipif(os.geteuid() == 0, reason="root reads any file: an unreadable file cannot be made")
def test_cli_refuses_an_unreadable_file(dist, named):
    path = named / "walk one.bvh"
    path.chmod(0)
    result = run_view(dist, str(path), "--no-open")
    assert result.returncode == 2
    assert re.fullmatch(r"error: .*walk one\.bvh: cannot be read \(.*\)\n", result.stderr)


def test_cli_refuses_three_files_a_bad_port_and_a_missing_build(dist, named, tmp_path):
    clip = str(named / "walk one.bvh")
    result = run_view(dist, clip, clip, clip, "--no-open")
    assert (result.returncode, result.stderr) == (
        2, "error: view takes at most two files (a clip or model, and one to blend with), got 3\n")
    result = run_view(dist, "--port", "70000", "--no-open")
    assert (result.returncode, result.stderr) == (2, "error: invalid --port 70000 (expected 0 to 65535; 0 picks a free one)\n")
    result = run_view(tmp_path / "no-build", "--no-open")
    assert result.returncode == 2
    assert re.fullmatch(r"error: the viewer is not built \(.*\): run `make web`\n", result.stderr)
