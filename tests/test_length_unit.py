"""The length unit: guessed from the legs by the core, reported by inspect, given with
--units, used by the foot metrics when none is passed."""

import json
import subprocess
import sys
from pathlib import Path

import pytest

from cpgmotion import InvalidInputError, read_bvh
from cpgmotion._native import parse_length_unit, synthetic_walk
from cpgmotion.metrics import bvh_foot_metrics

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
needs_mocap = pytest.mark.skipif(not MOCAP.is_dir(), reason="needs the motion capture at ../shared/mocap")
WALK = MOCAP / "walk" / "cmu_02_01_walk.bvh"
DAZ = MOCAP / "conventions" / "cmu_05_01_walk_dazfriendly.bvh"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=120)


@needs_mocap
def test_inspect_reports_the_guessed_unit_in_text_and_json():
    text = cli("inspect", str(DAZ))
    assert text.returncode == 0, text.stderr
    assert "length unit: cm (0.01 m per unit), guessed from legs of 82.23 units (0.82 m)" in text.stdout
    report = json.loads(cli("inspect", str(WALK), "--json").stdout)
    assert report["length_unit"]["name"] == "cmu" and report["length_unit"]["metres"] == 0.056444
    assert report["length_unit"]["leg"] * 0.056444 == pytest.approx(0.84, abs=0.01)
    assert read_bvh(str(WALK)).length_unit() == report["length_unit"]


@needs_mocap
def test_a_given_unit_replaces_the_guess_and_a_bad_one_is_refused_in_one_line():
    given = json.loads(cli("inspect", str(WALK), "--json", "--units", "0.0254").stdout)
    assert given["length_unit"]["metres"] == 0.0254 and given["length_unit"]["name"] == "0.0254"
    assert "length unit: in (0.0254 m per unit), as given" in cli("inspect", str(WALK), "--units", "in").stdout
    for bad in ("furlong", "0", "-2", "nan"):
        r = cli("inspect", str(WALK), "--units", bad)
        assert r.returncode == 2
        assert r.stderr.startswith("error: invalid length unit") and r.stderr.count("\n") == 1, r.stderr
    with pytest.raises(InvalidInputError, match="invalid length unit `inf`"):
        parse_length_unit("inf")


@needs_mocap
def test_the_foot_metrics_take_the_guessed_unit_when_none_is_given():
    assert bvh_foot_metrics(WALK) == bvh_foot_metrics(WALK, 0.056444)
    assert bvh_foot_metrics(WALK) != bvh_foot_metrics(WALK, 0.01)


def test_legs_no_unit_makes_an_adults_need_a_given_unit(tmp_path):
    # The demo skeleton (metres) shrunk to legs of 0.3 units: a metre would make a child,
    # every other unit less.
    walk = synthetic_walk()
    scale = 0.3 / 0.82
    text = walk.to_bvh()
    lines = [
        " ".join([*line.split()[:1], *(f"{float(v) * scale:.6f}" for v in line.split()[1:])])
        if line.strip().startswith("OFFSET")
        else line
        for line in text.splitlines()
    ]
    small = tmp_path / "small.bvh"
    small.write_text("\n".join(lines) + "\n")
    assert read_bvh(str(small)).inspect()["length_unit"] is None
    r = cli("inspect", str(small))
    assert "length unit: unknown (no known unit makes the legs an adult's): give it with --units" in r.stdout
