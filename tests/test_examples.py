"""The scripts of examples/ and the README's Python blocks run, and give what they say.

Each example runs as a user would start it (a subprocess, the embedded walk, an output
folder in tmp_path); the README's blocks run in a fresh interpreter in tmp_path, so the
files they write land there.
"""

from __future__ import annotations

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import load_model, read_bvh

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"
MOCAP = ROOT.parent / "shared" / "mocap"
# The embedded walk's strides (cpgmotion._native.synthetic_walk's default period).
WALK_PERIOD = 1.1


def run(*args: str | Path, cwd: Path | None = None, timeout: float = 60) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, *map(str, args)], cwd=cwd, capture_output=True, text=True, timeout=timeout, check=False
    )


def numbers(key: str, text: str) -> list[float]:
    """The numbers after ``key`` on the one printed line that starts with it."""
    lines = [line for line in text.splitlines() if line.startswith(key)]
    assert len(lines) == 1, f"expected one line starting {key!r} in:\n{text}"
    return [float(x) for x in re.findall(r"-?\d+(?:\.\d+)?(?:e[-+]?\d+)?", lines[0][len(key) :])]


def test_fit_and_plot_writes_a_model_that_loads_and_a_plot(tmp_path: Path) -> None:
    result = run(EXAMPLES / "fit_and_plot.py", "--out", tmp_path)
    assert result.returncode == 0, result.stderr
    model = load_model(tmp_path / "model.json")
    assert abs(model.period - WALK_PERIOD) < 0.02 * WALK_PERIOD
    png = (tmp_path / "hip_knee.png").read_bytes()
    assert png.startswith(b"\x89PNG\r\n\x1a\n") and len(png) > 10_000
    for role in ("hip_l", "knee_l", "hip_r", "knee_r"):
        rms = numbers(f"{role} rms error", result.stdout)[0]
        assert 0 < rms < 2.0, f"{role}: {rms} deg"


def test_steer_take_writes_a_bvh_whose_gait_follows_the_controls(tmp_path: Path) -> None:
    result = run(EXAMPLES / "steer_take.py", "--out", tmp_path)
    assert result.returncode == 0, result.stderr
    take = read_bvh(str(tmp_path / "take.bvh"))
    assert take.frames == 16 * 60 and abs(take.fps - 60) < 1e-9
    assert np.all(np.isfinite(take.values))
    before, amplitude_before = numbers("speed 1: period", result.stdout)[:2]
    faster, amplitude_faster = numbers("speed 1.5: period", result.stdout)[:2]
    wider = numbers("speed 1.5, hips' tonic 1.3: period", result.stdout)[:2]
    assert abs(before - WALK_PERIOD) < 0.03 * WALK_PERIOD
    assert abs(before / faster - 1.5) < 0.05 * 1.5
    assert abs(amplitude_faster / amplitude_before - 1) < 0.15  # the speed control keeps the amplitude
    assert wider[1] > 1.1 * amplitude_faster  # a higher tonic widens the swing


def test_crowd_plays_every_character_and_prints_its_frame_time(tmp_path: Path) -> None:
    result = run(EXAMPLES / "crowd.py", "--out", tmp_path, "--characters", "200", "--seconds", "2")
    assert result.returncode == 0, result.stderr
    roots = np.load(tmp_path / "crowd_roots.npy")
    assert roots.shape == (120, 200, 3) and np.all(np.isfinite(roots))
    frame_ms, per_character_us = numbers("median frame time", result.stdout)[:2]
    assert 0 < frame_ms < 50 and abs(per_character_us - frame_ms * 1e3 / 200) < 0.01 * per_character_us + 1e-3
    slowest, fastest = numbers("ground travelled: slowest", result.stdout)[:2]
    assert fastest > 1.3 * slowest > 0  # speeds spread from 0.8 to 1.25


def test_baselines_compare_three_methods_on_one_clip(tmp_path: Path) -> None:
    result = run(EXAMPLES / "baselines.py", "--out", tmp_path)
    assert result.returncode == 0, result.stderr
    with open(tmp_path / "baselines.csv", encoding="utf-8") as fh:
        rows = {row["method"]: row for row in csv.DictReader(fh)}
    assert set(rows) == {"cpgmotion", "Fourier H=8", "naive playback"}
    error = {m: float(r["worst_hip_knee_rms_deg"]) for m, r in rows.items()}
    ratio = {m: float(r["jerk_ratio"]) for m, r in rows.items()}
    assert error["naive playback"] < 1e-9  # it plays the mean cycle's own samples
    assert 0 < error["cpgmotion"] < 2.0 and 0 < error["Fourier H=8"] < 2.0
    # The player's bar: within 2x of the steady state's jerk; playback switches its rate at
    # once, so its jerk jumps at the change while the network's does not.
    assert 0 < ratio["cpgmotion"] < 2.0, ratio
    assert ratio["cpgmotion"] < min(ratio["Fourier H=8"], ratio["naive playback"]), ratio
    for method in rows:
        assert method in result.stdout


def test_an_example_refuses_a_bad_option_in_one_line(tmp_path: Path) -> None:
    result = run(EXAMPLES / "crowd.py", "--seconds", "nan", "--out", tmp_path)
    assert result.returncode == 2
    assert result.stderr == "error: --seconds nan: expected 1/60 to 3600 s\n"
    assert not (tmp_path / "crowd_roots.npy").exists()


def test_an_example_refuses_a_bad_clip_in_one_line(tmp_path: Path) -> None:
    clip = tmp_path / "broken.bvh"
    clip.write_text("HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n", encoding="utf-8")
    result = run(EXAMPLES / "fit_and_plot.py", clip, "--out", tmp_path / "out")
    assert result.returncode == 2
    assert result.stderr.count("\n") == 1 and str(clip) in result.stderr and "Traceback" not in result.stderr
    assert not (tmp_path / "out" / "model.json").exists()


def readme_blocks() -> list[str]:
    text = (ROOT / "README.md").read_text(encoding="utf-8")
    return re.findall(r"^```python\n(.*?)^```", text, flags=re.S | re.M)


def test_the_readme_has_python_blocks() -> None:
    assert len(readme_blocks()) >= 3


@pytest.mark.parametrize("index", range(len(readme_blocks())))
def test_readme_python_block_runs(index: int, tmp_path: Path) -> None:
    block = readme_blocks()[index]
    clips = sorted(set(re.findall(r"\.\./shared/mocap/[\w/.-]+", block)))
    missing = [c for c in clips if not (ROOT / c).is_file()]
    if missing:
        pytest.skip(f"README block {index + 1} reads {', '.join(missing)}, absent beside the repository")
    # The blocks name clips relative to the repository; they run in tmp_path.
    code = block.replace("../shared/mocap", str(MOCAP))
    result = run("-c", code, cwd=tmp_path)
    assert result.returncode == 0, f"README block {index + 1}:\n{code}\n{result.stderr}"
    for name in re.findall(r'"([\w.-]+\.(?:json|bvh))"\)', block):
        written = tmp_path / name
        if name.endswith(".json") and written.exists():
            assert json.loads(written.read_text(encoding="utf-8"))["format"] == "cpgmotion-model"
        if name.endswith(".bvh") and written.exists():
            assert read_bvh(str(written)).frames > 0
