"""Travel carried below the root, through the command line: `inspect` names the joint that
carries it and warns about a clip without travel; `fit` and `synth` write a take whose
hips travel as the capture's did while the static root above them stays at zero.

The per-clip bars (every walk and run, both rewrites) are checked in the core's
crates/core/tests/root_travel.rs; here the fronts are."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import read_bvh

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
WALK = MOCAP / "walk" / "cmu_05_01_walk.bvh"
needs_mocap = pytest.mark.skipif(not WALK.exists(), reason="needs ../shared/mocap")


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=120)


def below_a_static_root(text: str) -> str:
    """The BVH `text` under a new root `Reference` whose six channels are zero in every
    frame: its root (the hips) becomes a joint that keeps its position channels."""
    hierarchy, motion = text.split("MOTION", 1)
    body = re.sub(r"^ROOT\s+", "JOINT ", hierarchy.split("HIERARCHY", 1)[1].lstrip(), count=1)
    head, frames = motion.split("Frame Time:", 1)
    frame_time, rows = frames.split("\n", 1)
    rows = "".join(f"0 0 0 0 0 0 {row}\n" for row in rows.splitlines() if row.strip())
    reference = (
        "ROOT Reference\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
    )
    return f"HIERARCHY\n{reference}{body.rstrip()}\n}}\nMOTION{head}Frame Time:{frame_time.strip()}\n{rows}"


def treadmill(text: str) -> str:
    """The BVH `text` with its root's X and Z positions (the first two channels of the
    CMU root) held at the first frame's: a capture without travel."""
    head, frames = text.split("Frame Time:", 1)
    frame_time, rows = frames.split("\n", 1)
    lines = [row.split() for row in rows.splitlines() if row.strip()]
    x, z = lines[0][0], lines[0][2]
    rows = "".join(" ".join([x, row[1], z, *row[3:]]) + "\n" for row in lines)
    return f"{head}Frame Time:{frame_time.strip()}\n{rows}"


@pytest.fixture(scope="module")
def clips(tmp_path_factory):
    text = WALK.read_text()
    assert "CHANNELS 6 Xposition Yposition Zposition" in text  # what treadmill() assumes
    folder = tmp_path_factory.mktemp("root_travel")
    paths = {"static_root": folder / "static_root.bvh", "treadmill": folder / "treadmill.bvh"}
    paths["static_root"].write_text(below_a_static_root(text))
    paths["treadmill"].write_text(treadmill(text))
    return paths


@needs_mocap
def test_inspect_names_the_joint_that_carries_the_travel(clips):
    motion = read_bvh(str(clips["static_root"]))
    assert motion.joint_names[:2] == ["Reference", "Hips"]
    result = cli("inspect", str(clips["static_root"]))
    assert result.returncode == 0, result.stderr
    assert "travel carried by Hips" in result.stdout.splitlines()
    assert "warning" not in result.stdout
    report = json.loads(cli("inspect", str(clips["static_root"]), "--json").stdout)
    assert report["travel_joint"] == "Hips" and report["in_place"] is False
    original = json.loads(cli("inspect", str(WALK), "--json").stdout)
    assert original["travel_joint"] == "Hips" and original["in_place"] is False
    assert report["period"] == pytest.approx(original["period"], rel=1e-9)


@needs_mocap
def test_inspect_warns_that_a_clip_without_travel_plays_in_place(clips):
    result = cli("inspect", str(clips["treadmill"]))
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    assert lines[-1] == (
        "warning: the clip has no travel (an in-place or treadmill capture): a take of it plays in place"
    )
    report = read_bvh(str(clips["treadmill"])).inspect()
    assert report["in_place"] is True and report["cyclic"] is True


@needs_mocap
def test_fit_and_synth_move_the_hips_as_the_capture_did(clips, tmp_path):
    model, take = tmp_path / "model.json", tmp_path / "take.bvh"
    assert cli("fit", str(clips["static_root"]), "-o", str(model)).returncode == 0
    assert json.loads(model.read_text())["root"]["joint"] == "Hips"
    result = cli("synth", str(model), "-o", str(take), "--duration", "6", "--fps", "60")
    assert result.returncode == 0, result.stderr
    played = read_bvh(str(take))
    assert played.joint_names == read_bvh(str(clips["static_root"])).joint_names
    values = played.values
    assert not values[:, :6].any(), "the static root stays at zero"
    # The hips' travel (their position channels, the first three after the root's six)
    # against the capture's mean forward speed, from the core's analysis.
    analysis = read_bvh(str(WALK)).analyse()
    speed = analysis["mean_cycle"][:, analysis["channel_names"].index("root.forward_speed")].mean()
    hips = values[:, 6:9]
    travelled = np.hypot(*(hips[-1] - hips[0])[[0, 2]]) / ((played.frames - 1) * played.frame_time)
    assert travelled == pytest.approx(speed, rel=0.02)
    height = values[:, 7]
    assert np.ptp(height) > 0.2, "the hips bob"
