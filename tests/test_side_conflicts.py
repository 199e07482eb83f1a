"""Sides from the motion: a clip whose left and right names are swapped keeps the roles
its motion shows, and inspect warns in one line (and --json lists the joints)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import pytest

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
needs_mocap = pytest.mark.skipif(not MOCAP.is_dir(), reason="needs the motion capture at ../shared/mocap")
WALK = MOCAP / "walk" / "cmu_05_01_walk.bvh"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=120)


def swap_sides(text: str) -> str:
    """The BVH text with Left/Right (and the L/R of LHipJoint, LThumb) swapped in joint names."""
    table = {"Left": "Right", "Right": "Left", "LHipJoint": "RHipJoint", "RHipJoint": "LHipJoint"}
    table |= {"LThumb": "RThumb", "RThumb": "LThumb"}
    return re.sub(r"\b(LHipJoint|RHipJoint|LThumb|RThumb)\b|(?<=JOINT )(Left|Right)", lambda m: table[m.group(0)], text)


@needs_mocap
def test_swapped_names_keep_the_motions_roles_and_warn_once(tmp_path):
    swapped = tmp_path / "swapped.bvh"
    swapped.write_text(swap_sides(WALK.read_text()))
    original = json.loads(cli("inspect", str(WALK), "--json").stdout)
    assert original["side_conflicts"] == {}
    report = json.loads(cli("inspect", str(swapped), "--json").stdout)
    # The same joint in the file, now named for the other side, keeps its role.
    assert original["roles"]["hip_l"] == "LeftUpLeg" and report["roles"]["hip_l"] == "RightUpLeg"
    assert report["roles"]["shoulder_r"] == "LeftArm"
    assert report["side_conflicts"]["hip_l"] == "RightUpLeg"
    assert {"knee_r", "ankle_l", "wrist_r"} <= set(report["side_conflicts"])
    text = cli("inspect", str(swapped))
    assert text.returncode == 0, text.stderr
    warnings = [line for line in text.stdout.splitlines() if "other side from their names" in line]
    assert len(warnings) == 1 and "RightUpLeg as hip_l" in warnings[0], text.stdout
    assert "other side" not in cli("inspect", str(WALK)).stdout
