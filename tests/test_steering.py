"""Steering through Python, scripts and the CLI: Player.set_heading, set_turn_rate,
set_path and the heading and yaw-rate read-outs, the path file reader, and
`cpgmotion synth --heading/--turn-rate/--path`, its refusals of bad path files (one line
naming the file and line, exit 2, no output written). On a model fitted to a real walk
of ../shared/mocap (skipped when it is absent)."""

import math
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError, FileFormatError, InvalidInputError, Player, fit, read_bvh, save_model, synth_take
from cpgmotion._native import read_path_csv

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
WALK = MOCAP / "walk" / "cmu_05_01_walk.bvh"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def walk():
    if not WALK.is_file():
        pytest.skip(f"no motion capture at {MOCAP} (needs {WALK.name})")
    return fit(read_bvh(str(WALK)))


@pytest.fixture(scope="module")
def model_file(tmp_path_factory, walk):
    path = tmp_path_factory.mktemp("model") / "walk.json"
    save_model(walk, path)
    return path


def test_player_steers_by_heading_turn_rate_and_path(walk):
    p = Player(walk, n_characters=3)
    for _ in range(60):
        p.advance(1 / 60)
    start = p.heading()
    assert start.shape == (3,) and p.yaw_rate().shape == (3,)
    target = start[0] + 90.0
    p.set_heading(0, target)
    p.set_turn_rate(1, 30)
    at = p.root_positions()[2]
    # A square of 2 m (the clip's units are 0.056444 m), as a list of lists.
    side = 2.0 / 0.056444
    p.set_path(2, [[at[0], at[2]], [at[0], at[2] + side], [at[0] + side, at[2] + side], [at[0] + side, at[2]]], True)
    for _ in range(240):
        p.advance(1 / 60)
    heading, rate = p.heading(), p.yaw_rate()
    assert abs((heading[0] - target + 180) % 360 - 180) < 0.5, heading
    assert abs(rate[0]) < 0.5 and abs(rate[1] - 30) < 1e-6, rate
    # Four seconds on a square of 8 m around: turning at its corners.
    assert abs((heading[2] - start[2] + 180) % 360 - 180) > 45, heading


def test_steering_refuses_bad_values_in_the_cores_words(walk):
    p = Player(walk)
    cases = [
        (lambda: p.set_heading(0, math.nan), "invalid heading: NaN"),
        (lambda: p.set_turn_rate(0, 500), "invalid turn_rate: 500"),
        (lambda: p.set_path(0, [[0, 0]]), "a path needs at least 2 distinct points (x, z), got 1 distinct"),
        (lambda: p.set_path(0, np.zeros((0, 2))), "a path needs at least 2 distinct points (x, z), got none"),
        (lambda: p.set_path(0, [[0, 0], [1, math.nan]]), "path point 2 has coordinate NaN"),
        (lambda: p.set_path(0, np.zeros((3, 3))), "points must be an array of shape (n, 2)"),
        (lambda: p.set_path(0, [[0, 0], [1]]), "points must be an array of shape (n, 2)"),
        (lambda: p.set_path(0, "route.csv"), "points must be an array of shape (n, 2)"),
        (lambda: p.set_heading(3, 0), "character 3 out of range"),
    ]
    for call, message in cases:
        with pytest.raises(InvalidInputError) as e:
            call()
        assert message in str(e.value) and "\n" not in str(e.value)


def test_path_files_are_read_by_the_core_with_lines():
    points = read_path_csv("x,z\n0,0\n0,0\n1.5,-2\n", "route.csv")
    assert points.shape == (2, 2) and points.tolist() == [[0, 0], [1.5, -2]]
    assert read_path_csv(b"0,0\r\n3,4\r\n").tolist() == [[0, 0], [3, 4]]
    with pytest.raises(FileFormatError, match=r"^route\.csv:2: z `abc` is not a number$"):
        read_path_csv("0,0\n1,abc\n", "route.csv")


def test_a_take_steered_from_the_start_is_the_cli_take(walk, model_file, tmp_path):
    out = tmp_path / "take.bvh"
    r = cli("synth", str(model_file), "-o", str(out), "--duration", "6", "--heading", "90")
    assert r.returncode == 0, r.stderr
    assert "heading 90 deg from t = 0" in r.stdout
    assert out.read_text() == synth_take(walk, 6.0, 60.0, steer=("heading", 90.0)).to_bvh()
    # The root heads to +X once turned: its last second's displacement.
    positions = read_bvh(str(out)).world_positions()[:, 0]
    d = positions[-1] - positions[-61]
    assert abs(math.degrees(math.atan2(d[0], d[2])) - 90) < 10
    plain = synth_take(walk, 6.0, 60.0).to_bvh()
    assert plain != out.read_text()


def test_synth_follows_a_path_file_and_turns_at_a_rate(walk, model_file, tmp_path):
    route = tmp_path / "route.csv"
    side = 2.0 / 0.056444
    start = read_bvh(str(WALK)).world_positions()[0, 0]
    corners = [(0, 0), (0, side), (side, side), (side, 0)]
    route.write_text("x,z\n" + "".join(f"{start[0] + x},{start[2] + z}\n" for x, z in corners))
    out = tmp_path / "path.bvh"
    r = cli("synth", str(model_file), "-o", str(out), "--duration", "4", "--path", str(route), "--loop-path")
    assert r.returncode == 0, r.stderr
    assert f"looped path of 4 points from {route} from t = 0" in r.stdout
    points = read_path_csv(route.read_text())
    assert out.read_text() == synth_take(walk, 4.0, 60.0, steer=("path", points, True)).to_bvh()
    out = tmp_path / "circle.bvh"
    r = cli("synth", str(model_file), "-o", str(out), "--duration", "4", "--turn-rate", "-20")
    assert r.returncode == 0, r.stderr
    assert out.read_text() == synth_take(walk, 4.0, 60.0, steer=("turn_rate", -20.0)).to_bvh()


def test_bad_path_files_are_refused_in_one_line_and_write_nothing(model_file, tmp_path):
    cases = {
        "empty.csv": (b"", "empty.csv:1: no points"),
        "header.csv": (b"x,z\n", "header.csv:1: no points"),
        "nan.csv": (b"0,0\nnan,1\n", "nan.csv:2: path point 2 has coordinate NaN"),
        "one.csv": (b"x,z\n3,4\n", "one.csv:2: a path needs at least 2 distinct points (x, z), got 1 distinct"),
        "walk.bvh": (WALK.read_bytes()[:2000] if WALK.is_file() else b"HIERARCHY\n", "walk.bvh:1: expected two values"),
        "words.csv": (b"0,0\n1,2,3\n", "words.csv:2: expected two values x,z separated by a comma, found 3"),
        "nul.csv": (b"0,0\n1,1\n\x00\x01\x02", "nul.csv:3: not a text file (a NUL byte)"),
        "image.png": (b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR", "image.png: not a path file: not UTF-8 text"),
        "huge.csv": (b"0,0\n" * (4 * 2**20 + 1), "huge.csv:1: path file is 16777220 bytes, more than the limit"),
    }
    for name, (content, message) in cases.items():
        path = tmp_path / name
        path.write_bytes(content)
        out = tmp_path / f"{name}.bvh"
        r = cli("synth", str(model_file), "-o", str(out), "--duration", "1", "--path", str(path))
        assert r.returncode == 2, (name, r.stderr)
        assert r.stderr.startswith(f"error: {path.parent}/{message}") or r.stderr.startswith(f"error: {message}"), (
            name,
            r.stderr,
        )
        assert r.stderr.count("\n") == 1 and "Traceback" not in r.stderr, r.stderr
        assert not out.exists(), name
    missing = tmp_path / "missing.csv"
    r = cli("synth", str(model_file), "-o", str(tmp_path / "m.bvh"), "--path", str(missing))
    assert r.returncode == 2 and "missing.csv" in r.stderr and r.stderr.count("\n") == 1


def test_steering_options_are_one_at_a_time(model_file, tmp_path):
    out = tmp_path / "take.bvh"
    out.write_text("kept")
    for args, message in [
        (
            ["--heading", "10", "--turn-rate", "5"],
            "give one of --heading, --turn-rate and --path, not --heading and --turn-rate",
        ),
        (["--loop-path"], "--loop-path needs --path"),
        (["--heading", "nan"], "invalid heading: NaN"),
        (["--turn-rate", "121"], "invalid turn_rate: 121"),
    ]:
        r = cli("synth", str(model_file), "-o", str(out), "--duration", "1", *args)
        assert r.returncode == 2 and message in r.stderr and r.stderr.count("\n") == 1, r.stderr
        assert out.read_text() == "kept"


def test_a_script_steers_a_take(walk, model_file, tmp_path):
    script = tmp_path / "steer.toml"
    script.write_text(
        "[[event]]\ntime = 1\nturn_rate = 30\n\n[[event]]\ntime = 2\npath = [\n  [0, 0],\n  [1, nan],\n]\n"
    )
    r = cli("synth", str(model_file), "-o", str(tmp_path / "s.bvh"), "--duration", "3", "--script", str(script))
    assert r.returncode == 2 and f"{script}:9: path point 2 has coordinate NaN" in r.stderr, r.stderr
    script.write_text("[[event]]\ntime = 1\nturn_rate = 30\n\n[[event]]\ntime = 2\nheading = -45\n")
    r = cli("synth", str(model_file), "-o", str(tmp_path / "s.bvh"), "--duration", "3", "--script", str(script))
    assert r.returncode == 0, r.stderr
    assert "1 s: turn rate 30 deg/s (line 1)" in r.stdout and "2 s: heading -45 deg (line 5)" in r.stdout
    with pytest.raises(CpgmotionError):
        synth_take(walk, 1.0, 60.0, steer=("sideways", 1.0))
