"""Hostile files given to the native readers and to the commands built on them, through
the real CLI: each is refused with exit code 2 and one line on stderr (no traceback, no
panic), quickly and without growing memory, and leaves no file behind."""

import hashlib
import json
import re
import subprocess
from pathlib import Path

import pytest

from cpgmotion import fit, read_bvh
from cpgmotion._native import synth_take, synthetic_walk
from cpgmotion.fitting import load_model, save_model

import special_files

CLI = Path(__file__).resolve().parents[1] / ".venv" / "bin" / "cpgmotion"
#: The readers' size limit (crates/core/src/mocap/limits.rs, docs/mocap.md).
MAX_FILE_BYTES = 512 << 20

TWO_JOINTS = """HIERARCHY
ROOT Hips
{{
\tOFFSET 0 0 0
\tCHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation
\tJOINT {name}
\t{{
\t\tOFFSET 0 -1 0
\t\tCHANNELS 3 Zrotation Xrotation Yrotation
\t\tEnd Site
\t\t{{
\t\t\tOFFSET 0 -1 0
\t\t}}
\t}}
}}
MOTION
Frames: {frames}
Frame Time: {frame_time}
"""


def cli(*args: str, timeout: float = 60) -> subprocess.CompletedProcess:
    return subprocess.run([str(CLI), *args], capture_output=True, text=True, timeout=timeout)


def refused(result: subprocess.CompletedProcess, *needles: str) -> str:
    """The one-line error of a refused command, checked: exit 2, no traceback or panic."""
    assert result.returncode == 2, (result.returncode, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1, result.stderr
    assert "Traceback" not in result.stderr and "panicked" not in result.stderr
    for needle in needles:
        assert needle in lines[0], lines[0]
    return lines[0]


def clip(path: Path, frames: int = 0, name: str = "Leg", frame_time: str = "0.008333", rows: str = "") -> Path:
    path.write_bytes((TWO_JOINTS.format(name=name, frames=frames, frame_time=frame_time) + rows).encode())
    return path


@pytest.fixture(scope="module")
def model_file(tmp_path_factory):
    """The synthetic walk's model, as a file."""
    path = tmp_path_factory.mktemp("model") / "walk.json"
    save_model(fit(synthetic_walk()), path)
    return path


def edited(model_file: Path, out: Path, edit) -> Path:
    doc = json.loads(model_file.read_text())
    edit(doc)
    out.write_text(json.dumps(doc))
    return out


# Files that are not regular files, or too large


@pytest.fixture
def fifo(tmp_path):
    return special_files.fifo(tmp_path / "pipe.bvh")


@pytest.fixture
def device(tmp_path):
    """A character device like /dev/zero (1, 5), made in the test's folder (root only)."""
    return special_files.char_device(tmp_path / "zero", 5)


def commands(special: Path, model_file: Path, tmp_path: Path) -> list[tuple[str, ...]]:
    """Every way a native reader opens a file, with `special` as that file."""
    good = clip(tmp_path / "good.bvh", 0)
    out = str(tmp_path / "take.bvh")
    return [
        ("inspect", str(special)),
        ("fit", str(special), "-o", str(tmp_path / "m.json")),
        ("inspect", str(special), "--asf", str(good)),
        ("synth", str(special), "-o", out),
        ("synth", str(model_file), "-o", out, "--blend-with", str(special)),
    ]


@pytest.mark.parametrize("kind", ["fifo", "device"])
def test_a_fifo_or_device_is_refused_at_once_by_every_reader(kind, request, model_file, tmp_path):
    special = request.getfixturevalue(kind)
    for args in commands(special, model_file, tmp_path):
        # A reader that opened the FIFO would block (no writer) and hit the timeout; one
        # that read the device would grow without bound.
        line = refused(cli(*args, timeout=30), str(special), "not a regular file")
        assert "only regular files are read" in line
    assert not (tmp_path / "take.bvh").exists() and not (tmp_path / "m.json").exists()


def test_a_directory_is_refused(tmp_path):
    refused(cli("inspect", str(tmp_path)), str(tmp_path), "is a directory: only regular files are read")


def test_a_file_beyond_the_size_limit_is_refused_before_it_is_read(model_file, tmp_path):
    big = tmp_path / "big.bvh"
    with open(big, "wb") as fh:  # sparse: no disk used
        fh.truncate(MAX_FILE_BYTES + 1)
    for args in commands(big, model_file, tmp_path):
        refused(cli(*args, timeout=30), str(big), f"{MAX_FILE_BYTES + 1} bytes", f"limit of {MAX_FILE_BYTES} bytes")


# Clips too short to analyse


@pytest.mark.parametrize("frames", [0, 1])
def test_a_clip_without_enough_frames_is_read_but_refused_by_every_analysis(frames, tmp_path):
    path = clip(tmp_path / "short.bvh", frames, rows="0 0 0 0 0 0 0 0 0\n" * frames)
    assert read_bvh(str(path)).frames == frames  # reading accepts it
    expected = "the clip has no frames" if frames == 0 else "clip too short: 1 frame"
    refused(cli("inspect", str(path)), str(path), expected)
    refused(cli("fit", str(path), "-o", str(tmp_path / "m.json")), str(path), expected)
    out = tmp_path / "figures"
    refused(cli("figure", "3", str(path), "--out", str(out)), str(path), expected)
    assert not out.exists()  # no empty output folder
    assert sorted(p.name for p in tmp_path.iterdir()) == ["short.bvh"]


def test_a_clip_of_zero_channels_is_refused_by_the_analysis(tmp_path):
    path = tmp_path / "none.bvh"
    path.write_text("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 0\n}\nMOTION\nFrames: 0\nFrame Time: 0.01\n")
    refused(cli("inspect", str(path)), str(path), "no frames")


# Joint names a BVH file cannot carry


@pytest.mark.parametrize("name", ["Le\0g", "Le{g", "Le}g", "Le\x7fg", "Le\x0bg"])
def test_a_joint_name_a_take_could_not_carry_is_refused_naming_the_line(name, tmp_path):
    path = clip(tmp_path / "name.bvh", 0, name=name)
    refused(cli("inspect", str(path)), f"{path}:6:", "joint name")


@pytest.mark.parametrize("name", ["Left\nLeg", " Leg", "Leg ", "Left  Leg", "Left\tLeg", "Le{g", "Le\0g", ""])
def test_a_model_whose_joint_name_a_take_could_not_carry_is_refused_on_load(name, model_file, tmp_path):
    def rename(doc):
        old = doc["skeleton"][1]["name"]
        doc["skeleton"][1]["name"] = name
        for j in doc["skeleton"]:
            if j["parent"] == old:
                j["parent"] = name

    path = edited(model_file, tmp_path / "named.json", rename)
    line = refused(cli("synth", str(path), "-o", str(tmp_path / "take.bvh")), str(path), "skeleton[1]")
    assert "joint name" in line
    assert not (tmp_path / "take.bvh").exists()


def test_every_name_the_readers_accept_reads_back_from_a_take(model_file, tmp_path):
    def rename(doc):
        doc["skeleton"][1]["name"] = "Left Up Leg"
        for j in doc["skeleton"]:
            if j["parent"] == "LeftUpLeg":
                j["parent"] = "Left Up Leg"
        doc["channels"] = [dict(c, name=c["name"].replace("LeftUpLeg.", "Left Up Leg.")) for c in doc["channels"]]
        doc["roles"] = {r: ("Left Up Leg" if j == "LeftUpLeg" else j) for r, j in doc["roles"].items()}

    doc = json.loads(model_file.read_text())
    assert doc["skeleton"][1]["name"] == "LeftUpLeg"
    path = edited(model_file, tmp_path / "spaced.json", rename)
    out = tmp_path / "take.bvh"
    assert cli("synth", str(path), "-o", str(out), "--duration", "1").returncode == 0
    assert read_bvh(str(out)).joint_names[1] == "Left Up Leg"


# Hierarchy limits


def many_joints(path: Path, n: int, frames: int = 0) -> Path:
    """A root with `n - 1` children, each with an End Site; `frames` rows of zeros."""
    child = (
        "JOINT J{i}\n{{\nOFFSET 0 1 0\nCHANNELS 3 Zrotation Xrotation Yrotation\nEnd Site\n{{\nOFFSET 0 1 0\n}}\n}}\n"
    )
    joints = "".join(child.format(i=i) for i in range(1, n))
    rows = (" ".join(["0"] * (3 * n)) + "\n") * frames
    path.write_text(
        f"HIERARCHY\nROOT J0\n{{\nOFFSET 0 0 0\nCHANNELS 3 Xposition Yposition Zposition\n{joints}}}\n"
        f"MOTION\nFrames: {frames}\nFrame Time: 0.01\n{rows}"
    )
    return path


def test_7700_joints_with_end_sites_are_read_and_10001_refused_naming_the_limit(tmp_path):
    result = cli("inspect", str(many_joints(tmp_path / "a.bvh", 7700, frames=3)), "--json")
    assert result.returncode == 0, result.stderr
    assert len(json.loads(result.stdout)["joints"]) == 7700
    big = many_joints(tmp_path / "b.bvh", 10_001)
    refused(cli("inspect", str(big)), str(big), "more than 10000 joints (the limit)")


# Numbers in errors


def test_huge_and_tiny_numbers_in_errors_are_short(model_file, tmp_path):
    for value, shown in [("1e308", "1e308"), ("1e-300", "1e-300")]:
        path = clip(tmp_path / "t.bvh", 0, frame_time=value)
        refused(cli("inspect", str(path)), f"{path}:18:", f"got {shown}")
    line = refused(cli("synth", str(model_file), "-o", str(tmp_path / "t.bvh"), "--speed", "1e308"), "1e308")
    assert not re.search(r"\d{20}", line), line
    path = edited(model_file, tmp_path / "fps.json", lambda d: d["source"].update(fps=1e308))
    line = refused(cli("synth", str(path), "-o", str(tmp_path / "t.bvh")), "source.fps", "1e308")
    assert not re.search(r"\d{20}", line), line


# Timing fields and the work of a command


@pytest.mark.parametrize(
    ("field", "edit"),
    [
        ("network.dt", lambda d: d["network"].update(dt=1e-6)),
        ("network.dt", lambda d: d["network"].update(dt=0.05)),
        ("cycle.network_period", lambda d: d["cycle"].update(network_period=1e6)),
        ("cycle.period", lambda d: d["cycle"].update(period=1e-3)),
        ("tau_a", lambda d: d["network"]["controllers"][0].update(tau_a=1e5)),
        ("omega", lambda d: d["channels"][0].update(omega=1e5)),
        ("report.period", lambda d: d["report"].update(period=1e4)),
    ],
)
def test_a_model_with_an_absurd_timing_field_is_refused_on_load_with_the_range(field, edit, model_file, tmp_path):
    path = edited(model_file, tmp_path / "timing.json", edit)
    refused(cli("synth", str(path), "-o", str(tmp_path / "t.bvh"), timeout=20), str(path), field, "outside the range")
    assert not (tmp_path / "t.bvh").exists()


def test_the_work_of_a_take_is_bounded_before_it_starts(model_file, tmp_path):
    # The smallest step a model may have, and the longest take: 7.2 million steps.
    path = edited(model_file, tmp_path / "fine.json", lambda d: d["network"].update(dt=5e-4))
    out = tmp_path / "t.bvh"
    refused(
        cli("synth", str(path), "-o", str(out), "--duration", "3600", "--fps", "1", timeout=20),
        "7198000 engine steps",
        "more than the limit of 5000000",
    )
    assert not out.exists()


# The take streams to its file


def test_a_streamed_take_is_the_bytes_of_the_whole_take(model_file, tmp_path):
    out = tmp_path / "take.bvh"
    result = cli("synth", str(model_file), "-o", str(out), "--duration", "40", "--fps", "100", "--seed", "4")
    assert result.returncode == 0, result.stderr
    whole = synth_take(load_model(model_file), 40.0, 100.0, None, "script.toml", None, 4).to_bvh()
    assert hashlib.sha256(out.read_bytes()).hexdigest() == hashlib.sha256(whole.encode()).hexdigest()
    assert "4000 frames" in result.stdout
