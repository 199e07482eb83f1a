"""The command line against a careless or hostile user: outputs that are devices, FIFOs,
symlinks or folders, several outputs of which one is bad, signals mid-write, inputs that
are FIFOs, devices, huge or not UTF-8, option values out of range. Every refusal is one
line on stderr, exit code 2, no traceback, and no file changed.

Devices and FIFOs are made in the test's own temporary folder (never the real /dev).
"""

import os
import signal
import socket
import stat
import subprocess
import sys
import threading
import time
from pathlib import Path

import pytest

from cpgmotion import fit, save_model
from cpgmotion._native import synthetic_walk
from cpgmotion.files import INPUT_SIZE_LIMIT, atomic_writes
from special_files import char_device, fifo

ROLES = '[roles]\nknee_l = "LeftLeg"\n'


def cli(*args: str, timeout: float = 120) -> subprocess.CompletedProcess:
    return subprocess.run(
        [sys.executable, "-m", "cpgmotion.cli", *map(str, args)], capture_output=True, text=True, timeout=timeout
    )


def start(*args: str) -> subprocess.Popen:
    return subprocess.Popen(
        [sys.executable, "-m", "cpgmotion.cli", *map(str, args)],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def assert_refused(result: subprocess.CompletedProcess, *named: str) -> str:
    """Exit 2, nothing on stdout, one line on stderr naming every string of ``named``."""
    assert "Traceback" not in result.stderr, result.stderr
    lines = result.stderr.splitlines()
    assert result.returncode == 2, result.stderr
    assert len(lines) == 1 and lines[0].startswith("error: "), result.stderr
    for text in named:
        assert text in lines[0], (text, lines[0])
    return lines[0]


def snapshot(path: Path) -> tuple[bytes, int]:
    return path.read_bytes(), path.stat().st_mtime_ns


def existing(path: Path, text: str = "precious\n") -> tuple[bytes, int]:
    """Writes ``text`` to ``path`` with an old mtime; returns its snapshot."""
    path.write_text(text)
    os.utime(path, ns=(1_000_000_000, 1_000_000_000))
    return snapshot(path)


def temporaries(folder: Path) -> list[Path]:
    return sorted(folder.glob(".*.tmp"))


@pytest.fixture(scope="module")
def walk(tmp_path_factory) -> tuple[Path, Path]:
    """The embedded walk as a BVH clip and its fitted model file."""
    folder = tmp_path_factory.mktemp("walk")
    motion = synthetic_walk(seed=1)
    clip, model = folder / "walk.bvh", folder / "walk.json"
    clip.write_text(motion.to_bvh())
    save_model(fit(motion), model)
    return clip, model


SIMULATE = ("simulate", "--stiffness", "40", "--duration", "1")


# --- outputs that are not regular files --------------------------------------------------


@pytest.mark.parametrize("command", ["simulate", "synth"])
def test_a_character_device_output_is_written_into_not_replaced(tmp_path, walk, command):
    device = char_device(tmp_path / "null", 3)
    args = [*SIMULATE, "--out"] if command == "simulate" else ["synth", walk[1], "--duration", "1", "-o"]
    result = cli(*args, device)
    assert result.returncode == 0, result.stderr
    assert stat.S_ISCHR(device.lstat().st_mode) and device.lstat().st_rdev == os.makedev(1, 3)
    assert temporaries(tmp_path) == []


def test_a_full_device_is_one_line_naming_the_output(tmp_path):
    full = char_device(tmp_path / "full", 7)
    assert_refused(cli(*SIMULATE, "--out", full), str(full), "No space left on device")
    assert stat.S_ISCHR(full.lstat().st_mode)


def test_a_fifo_output_is_streamed_into_and_stays_a_fifo(tmp_path, walk):
    _, model = walk
    pipe = fifo(tmp_path / "take.bvh")
    received = []
    reader = threading.Thread(target=lambda: received.append(pipe.read_bytes()))
    reader.start()
    result = cli("synth", model, "-o", pipe, "--duration", "2")
    reader.join(timeout=60)
    assert result.returncode == 0, result.stderr
    assert received and received[0].startswith(b"HIERARCHY") and b"Frames: 120\n" in received[0]
    assert stat.S_ISFIFO(pipe.lstat().st_mode)
    assert temporaries(tmp_path) == []


def test_a_link_to_the_standard_output_pipe_streams_into_the_pipe(tmp_path):
    link = tmp_path / "stdout"
    link.symlink_to("/proc/self/fd/1")  # as /dev/stdout is; resolving it names no file
    result = cli(*SIMULATE, "--out", link)
    assert result.returncode == 0, result.stderr
    assert result.stdout.startswith("t,theta_hip_l,") and len(result.stdout.splitlines()) == 482
    assert link.is_symlink() and sorted(tmp_path.iterdir()) == [link]


def test_a_symlink_output_writes_its_target_and_stays_a_link(tmp_path):
    target = tmp_path / "real" / "run.csv"
    target.parent.mkdir()
    existing(target)
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    result = cli(*SIMULATE, "--out", link)
    assert result.returncode == 0, result.stderr
    assert link.is_symlink() and os.readlink(link) == str(target)
    assert target.read_text().startswith("t,theta_hip_l")
    assert temporaries(tmp_path) == [] and temporaries(target.parent) == []


@pytest.mark.parametrize("kind", ["folder", "socket"])
def test_an_output_that_is_a_folder_or_socket_is_refused(tmp_path, kind):
    out = tmp_path / "out"
    if kind == "folder":
        out.mkdir()
    else:
        server = socket.socket(socket.AF_UNIX)
        server.bind(str(out))
    line = assert_refused(cli(*SIMULATE, "--out", out), str(out), f"a {kind}")
    assert "not a regular file" in line
    assert out.is_dir() if kind == "folder" else stat.S_ISSOCK(out.lstat().st_mode)
    assert temporaries(tmp_path) == []


def test_an_output_in_a_missing_folder_is_refused_naming_the_folder(tmp_path):
    out = tmp_path / "missing" / "run.csv"
    assert_refused(cli(*SIMULATE, "--out", out), str(out), f"the folder {out.parent} does not exist")
    assert list(tmp_path.iterdir()) == []


# --- several outputs: checked before any is written, all or none --------------------------


def test_fit_with_a_folder_as_report_leaves_the_model_file_untouched(tmp_path, walk):
    clip, _ = walk
    out, report = tmp_path / "existing.json", tmp_path / "report"
    report.mkdir()
    before = existing(out)
    assert_refused(cli("fit", clip, "-o", out, "--report", report), str(report), "a folder")
    assert snapshot(out) == before
    assert temporaries(tmp_path) == []


def test_fit_names_one_file_as_model_and_report_refused(tmp_path, walk):
    clip, _ = walk
    out = tmp_path / "m.json"
    before = existing(out)
    assert_refused(cli("fit", clip, "-o", out, "--report", tmp_path / "." / "m.json"), "m.json")
    assert snapshot(out) == before


def test_outputs_are_written_all_or_none(tmp_path):
    first, second = tmp_path / "a.json", tmp_path / "b.json"
    before = existing(first)
    with pytest.raises(RuntimeError, match="half way"):
        with atomic_writes([(first, "w"), (second, "w")]) as (a, b):
            a.write("new")
            b.write("new")
            raise RuntimeError("half way")
    assert snapshot(first) == before and not second.exists()
    assert temporaries(tmp_path) == []
    with atomic_writes([(first, "w"), (second, "w")]) as (a, b):
        a.write("one")
        b.write("two")
    assert first.read_text() == "one" and second.read_text() == "two" and temporaries(tmp_path) == []


# --- signals -----------------------------------------------------------------------------


@pytest.mark.parametrize("signum", [signal.SIGTERM, signal.SIGHUP])
def test_a_signal_mid_write_removes_the_temporary_file(tmp_path, signum):
    out = tmp_path / "run.csv"
    before = existing(out)
    process = start("simulate", "--stiffness", "40", "--duration", "400", "--out", out)
    deadline = time.monotonic() + 60
    while not temporaries(tmp_path) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert temporaries(tmp_path), "the command never started writing"
    process.send_signal(signum)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 128 + signum, stderr
    assert "Traceback" not in stderr
    assert stderr.splitlines() == [f"error: stopped by {signal.Signals(signum).name} (temporary files removed)"]
    assert temporaries(tmp_path) == [] and snapshot(out) == before


RACE = """
import os, signal, sys, tempfile
from cpgmotion import files

made = tempfile.mkstemp
def make_then_signal(*args, **kwargs):  # the signal lands before the file is noted
    result = made(*args, **kwargs)
    os.kill(os.getpid(), signal.SIGTERM)
    return result
tempfile.mkstemp = make_then_signal
files.stop_on_signals()
try:
    with files.atomic_write(sys.argv[1]) as fh:
        fh.write("never")
except files.Stopped:
    sys.exit(3)
"""


def test_a_signal_as_the_temporary_file_is_made_waits_until_it_is_noted(tmp_path):
    out = tmp_path / "run.csv"
    before = existing(out)
    result = subprocess.run([sys.executable, "-c", RACE, str(out)], capture_output=True, text=True, timeout=60)
    assert result.returncode == 3, result.stderr
    assert temporaries(tmp_path) == [] and snapshot(out) == before


def test_a_signal_during_the_demo_leaves_no_folder(tmp_path):
    out = tmp_path / "out"
    process = start("demo", "--out", out)
    deadline = time.monotonic() + 60
    while not temporaries(tmp_path) and process.poll() is None and time.monotonic() < deadline:
        time.sleep(0.005)
    assert temporaries(tmp_path), "the demo never started writing"
    time.sleep(0.5)  # well into the run: files are being written into the staging folder
    process.send_signal(signal.SIGTERM)
    _, stderr = process.communicate(timeout=60)
    assert process.returncode == 128 + signal.SIGTERM and len(stderr.splitlines()) == 1, stderr
    assert list(tmp_path.iterdir()) == []


# --- inputs that are not regular files, too large or not UTF-8 ----------------------------


#: The native readers' size limit (models, clips: docs/mocap.md), bytes.
NATIVE_SIZE_LIMIT = 512 * 2**20


def hostile_inputs(tmp_path: Path, native: bool = False) -> dict[str, tuple[Path, str]]:
    """Each hostile input and the words its refusal must hold: from the Python layer's
    reader (roles files, scripts) or, with ``native``, the core's (model files)."""
    limit = NATIVE_SIZE_LIMIT if native else INPUT_SIZE_LIMIT
    big = tmp_path / "big.toml"
    with big.open("wb") as fh:
        fh.truncate(limit + 1)  # sparse: no disk used
    latin = tmp_path / "latin.toml"
    latin.write_bytes(b"# r\xf4les\n[roles]\n")
    folder = tmp_path / "folder.toml"
    folder.mkdir()
    not_regular = "not a regular file (a device, FIFO or socket)"
    inputs = {
        "fifo": (fifo(tmp_path / "fifo.toml"), not_regular if native else "a FIFO, not a regular file"),
        "big": (
            big,
            f"{limit + 1} bytes is larger than the limit of {limit}"
            if native
            else f"{limit + 1} bytes, more than the limit of {limit}",
        ),
        "latin": (latin, "not UTF-8 text" if native else "not UTF-8 text (byte 3"),
        "folder": (folder, "is a directory" if native else "a folder, not a regular file"),
        "missing": (tmp_path / "missing.toml", "No such file or directory"),
    }
    try:
        inputs["zero"] = (
            char_device(tmp_path / "zero.toml", 5),
            not_regular if native else "a character device, not a regular file",
        )
    except pytest.skip.Exception:
        pass
    return inputs


KINDS = ["fifo", "big", "latin", "folder", "missing", "zero"]


def pick(tmp_path: Path, kind: str, native: bool = False) -> tuple[Path, str]:
    inputs = hostile_inputs(tmp_path, native)
    if kind not in inputs:
        pytest.skip("making a character device needs root (CAP_MKNOD)")
    return inputs[kind]


@pytest.mark.parametrize("kind", KINDS)
def test_inspect_refuses_a_hostile_roles_file(tmp_path, walk, kind):
    clip, _ = walk
    path, words = pick(tmp_path, kind)
    assert_refused(cli("inspect", clip, "--roles", path, timeout=30), str(path), words)


@pytest.mark.parametrize("kind", KINDS)
def test_fit_refuses_a_hostile_roles_file_and_writes_nothing(tmp_path, walk, kind):
    clip, _ = walk
    path, words = pick(tmp_path, kind)
    out = tmp_path / "m.json"
    before = existing(out)
    assert_refused(cli("fit", clip, "-o", out, "--roles", path, timeout=30), str(path), words)
    assert snapshot(out) == before and temporaries(tmp_path) == []


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("role", ["--script", "--blend-with", "model"])
def test_synth_refuses_a_hostile_script_or_model(tmp_path, walk, kind, role):
    _, model = walk
    path, words = pick(tmp_path, kind, native=role != "--script")  # model files: the core reads them
    out = tmp_path / "take.bvh"
    before = existing(out)
    args = [path, "-o", out] if role == "model" else [model, "-o", out, role, path]
    assert_refused(cli("synth", *args, timeout=30), str(path), words)
    assert snapshot(out) == before and temporaries(tmp_path) == []


def test_a_roles_file_within_the_limit_is_read(tmp_path, walk):
    clip, _ = walk
    roles = tmp_path / "roles.toml"
    roles.write_text(ROLES)
    result = cli("inspect", clip, "--roles", roles, "--json")
    assert result.returncode == 0, result.stderr
    assert '"knee_l": "LeftLeg"' in result.stdout


# --- option values that would reach numpy or the core unchecked --------------------------


@pytest.mark.parametrize("method", ["ga", "simplex", "anneal"])
@pytest.mark.parametrize("seed", ["-1", str(2**32)])
def test_fit_refuses_a_seed_out_of_range(tmp_path, walk, method, seed):
    clip, _ = walk
    out = tmp_path / "m.json"
    before = existing(out)
    assert_refused(
        cli("fit", clip, "-o", out, "--method", method, "--seed", seed), f"invalid seed {seed}", "0 to 2^32 - 1"
    )
    assert snapshot(out) == before


@pytest.mark.parametrize(
    ("args", "named"),
    [
        (["synth", "MODEL", "--seed", "-1"], "seed"),
        (["synth", "MODEL", "--seed", str(2**64)], "seed"),
        (["synth", "MODEL", "--fps", "0"], "frames per second"),
        (["synth", "MODEL", "--duration", "nan"], "duration"),
        (["synth", "MODEL", "--speed", "inf"], "speed"),
        (["fit", "CLIP", "--harmonics", "9"], "harmonics"),
        (["fit", "CLIP", "--harmonics", "lots"], "harmonics"),
        (["simulate", "--stiffness", "40", "--duration", "inf"], "duration"),
        (["simulate", "--stiffness", "40", "--dt", "-1e308"], "dt"),
        (["view", "--port", "-1", "--no-open"], "--port -1"),
        (["view", "--port", "65536", "--no-open"], "--port 65536"),
        (["compare-optimisers", "CLIP", "--seeds", "0"], "--seeds 0"),
    ],
)
def test_option_values_out_of_range_are_one_line(tmp_path, walk, args, named):
    clip, model = walk
    out = tmp_path / "out.file"
    before = existing(out)
    args = [{"MODEL": str(model), "CLIP": str(clip)}.get(a, a) for a in args]
    outputs = {
        "synth": ["-o", out],
        "fit": ["-o", out],
        "simulate": ["--out", out],
        "compare-optimisers": ["--out", out],
    }.get(args[0], [])
    assert_refused(cli(*args, *outputs, timeout=60), named)
    assert snapshot(out) == before and temporaries(tmp_path) == []


# --- numbers in messages -----------------------------------------------------------------


@pytest.mark.parametrize(
    ("args", "shown"),
    [
        (["fit", "CLIP", "-o", "OUT", "--method", "ga", "--seed", str(10**300)], "invalid seed 1e+300"),
        (["compare-optimisers", "CLIP", "--seeds", str(10**300)], "--seeds 1e+300"),
        (["compare-optimisers", "CLIP", "--harmonics", str(-(10**300))], "--harmonics -1e+300"),
        (["figure", str(10**300)], "no figure 1e+300"),
    ],
)
def test_numbers_in_messages_are_short(tmp_path, walk, args, shown):
    clip, _ = walk
    args = [{"CLIP": str(clip), "OUT": str(tmp_path / "m.json")}.get(a, a) for a in args]
    line = assert_refused(cli(*args), shown)
    assert len(line) < 200, line


# --- folders of outputs ------------------------------------------------------------------


def test_figure_3_with_a_bad_clip_leaves_no_folder(tmp_path, walk):
    clip, _ = walk
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT\n")
    out = tmp_path / "out" / "figures"
    assert_refused(cli("figure", "3", clip, bad, "--out", out), str(bad))
    assert sorted(tmp_path.iterdir()) == [bad]


def test_figure_5_with_a_bad_model_leaves_no_folder(tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "cpgmotion-model", "version": 1}')
    out = tmp_path / "out"
    assert_refused(cli("figure", "5", bad, "--out", out), str(bad))
    assert sorted(tmp_path.iterdir()) == [bad]


@pytest.mark.parametrize("number", ["2", "3"])
def test_a_figure_folder_that_is_a_file_is_refused_before_the_work(tmp_path, walk, number):
    clip, _ = walk
    out = tmp_path / "out"
    before = existing(out)
    args = ["figure", number, *([clip] if number == "3" else []), "--out", out]
    assert_refused(cli(*args), str(out), "is not a folder")
    assert snapshot(out) == before
