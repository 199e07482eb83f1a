"""Fitting from Python and the CLI: models and reports, refusals, the optimiser
comparison and figure 3, on real clips."""

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError, FitProblem, fit, load_model, read_bvh, save_model
from cpgmotion.optimisers import compare, comparison_markdown, fit_problem, minimise

MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
WALK = MOCAP / "walk" / "cmu_07_01_walk.bvh"
MARCH = MOCAP / "march" / "cmu_138_01_march.bvh"
STATIC = MOCAP / "noncyclic" / "cmu_62_07_hammering_nearly_static.bvh"
pytestmark = pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")
PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=300)


@pytest.fixture(scope="module")
def walk_model():
    return fit(read_bvh(str(WALK)))


def test_fit_writes_the_model_and_the_report(tmp_path):
    model_path, report_path = tmp_path / "walk.json", tmp_path / "report.json"
    result = cli("fit", str(WALK), "-o", str(model_path), "--report", str(report_path))
    assert result.returncode == 0, result.stderr
    report = json.loads(report_path.read_text())
    model = json.loads(model_path.read_text())
    assert model["format"] == "cpgmotion-model" and model["version"] == 4
    assert model["report"] == report
    assert report["method"] == "vp" and report["harmonics"] == "auto"
    assert model["source"]["file"] == WALK.name
    channels = report["channels"]
    assert len(channels) == len(model["channels"]) == 3 * len(model["skeleton"]) + 4
    for c in channels:
        assert set(c) == {
            "name",
            "unit",
            "controller",
            "harmonics",
            "rms_error",
            "fourier_rms_error",
            "variability",
            "fit_time",
        }
        assert 0 <= c["harmonics"] <= 8 and c["rms_error"] >= 0 and c["fit_time"] >= 0
    assert report["fit_time"] > 0
    assert abs(report["network_period"] / report["period"] - 1) < 0.005
    assert "knee_l" in result.stdout and f"wrote {model_path}" in result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["report.json", "walk.json"]  # no temporary files


def test_fit_of_a_clip_that_is_not_cyclic_exits_2_with_the_reason(tmp_path):
    out = tmp_path / "static.json"
    result = cli("fit", str(STATIC), "-o", str(out))
    assert result.returncode == 2
    (line,) = result.stderr.strip().splitlines()
    assert line.startswith(f"error: {STATIC}: the clip is not cyclic: ")
    assert "Traceback" not in result.stderr and not out.exists()


def test_fit_refuses_to_write_over_its_input_and_keeps_it(tmp_path):
    clip = tmp_path / "walk.bvh"
    clip.write_bytes(WALK.read_bytes())
    result = cli("fit", str(clip), "-o", str(clip))
    assert result.returncode == 2 and f"refusing to write {clip} over {clip}" in result.stderr
    assert clip.read_bytes() == WALK.read_bytes()
    result = cli("fit", str(clip), "-o", str(tmp_path / "m.json"), "--report", str(tmp_path / "m.json"))
    assert result.returncode == 2 and "refusing to write" in result.stderr


def test_bad_fit_options_exit_2_with_one_line(tmp_path):
    for args, message in [
        (["--harmonics", "9"], "invalid harmonics `9`: expected `auto` or a whole number from 1 to 8"),
        (["--method", "magic"], "unknown method 'magic' (expected one of: vp, ga, simplex, anneal)"),
    ]:
        result = cli("fit", str(WALK), "-o", str(tmp_path / "m.json"), *args)
        assert result.returncode == 2, result.stderr
        assert message in result.stderr and len(result.stderr.strip().splitlines()) == 1


def test_a_saved_model_loads_with_identical_output(tmp_path, walk_model):
    path = tmp_path / "m.json"
    save_model(walk_model, path)
    loaded = load_model(path)
    assert loaded.to_json() == walk_model.to_json()
    np.testing.assert_array_equal(loaded.cycle_outputs(), walk_model.cycle_outputs())


@pytest.mark.parametrize(
    "text, message",
    [
        ("", "m.json:1: EOF while parsing"),
        ('{"format": "cpgmotion-model", "version": 7}', "m.json: invalid model: version: unsupported version 7"),
        ("[]", "m.json:1: not a cpgmotion model: expected a JSON object"),
    ],
)
def test_malformed_model_files_raise_one_line_naming_the_file(tmp_path, text, message):
    path = tmp_path / "m.json"
    path.write_text(text)
    with pytest.raises(CpgmotionError) as info:
        load_model(path)
    assert str(info.value).startswith(f"{path.parent}/{message}") and "\n" not in str(info.value)


def test_binary_garbage_as_a_model_is_refused(tmp_path):
    path = tmp_path / "m.json"
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(CpgmotionError, match="not UTF-8"):
        load_model(path)


def test_the_fitted_conversions_imitate_the_mean_cycle(walk_model):
    # The model's output over its cycle against the clip's mean cycle, in degrees,
    # matches what the report says.
    report = json.loads(walk_model.report_json())
    factors = walk_model.unit_factors
    error = (walk_model.cycle_outputs() - walk_model.mean_cycles) * factors
    rms = np.sqrt(np.mean(error**2, axis=0))
    np.testing.assert_allclose(rms, [c["rms_error"] for c in report["channels"]], rtol=1e-9, atol=1e-12)
    knee = walk_model.role_channel("knee_l")
    assert rms[knee] < 1.5 and np.ptp(walk_model.mean_cycles[:, knee] * factors[knee]) > 40


def test_the_paper_optimisers_fit_the_same_objective_and_vp_is_never_worse():
    problem = FitProblem(read_bvh(str(WALK)))
    hip = problem.role_channel("hip_l")
    vp = minimise(problem, hip, 2, "vp", 0)
    for method in ("ga", "simplex", "anneal"):
        run = minimise(problem, hip, 2, method, 1)
        assert np.isfinite(run.cost) and run.params.shape == (5,)
        assert vp.cost <= run.cost * (1 + 1e-9), method
    rows = compare(problem, [hip], harmonics=2, seeds=2)
    assert [r.method for r in rows] == ["ga", "simplex", "anneal", "vp"]
    assert all(0 <= r.success_rate <= 1 for r in rows) and rows[-1].success_rate == 1.0
    text = comparison_markdown(rows, WALK.name, 2, 2, "Measured here.")
    assert "| LeftUpLeg.rx | variable projection (cpgmotion) | 100% |" in text


def test_fit_with_another_method_builds_a_model_on_the_same_objective():
    problem = FitProblem(read_bvh(str(WALK)))
    model = fit_problem(problem, "simplex", "2", paper=True, seed=0)
    report = json.loads(model.report_json())
    assert report["method"] == "simplex" and report["harmonics"] == "paper"
    moving = [c for c in report["channels"] if c["harmonics"] > 0]
    assert len(moving) == 9  # seven hinge joints and two elbows
    # docs/optimisers.md: the simplex's median RMS error is within 5.1% of the best on
    # every channel; variable projection finds the best.
    best = json.loads(fit_problem(problem, "vp", "2", paper=True, seed=0).report_json())["channels"]
    best = {c["name"]: c["rms_error"] for c in best}
    for c in moving:
        assert c["rms_error"] <= 1.05 * best[c["name"]], (c["name"], c["rms_error"], best[c["name"]])


def test_figure_3_draws_a_walk_and_a_march(tmp_path):
    result = cli("figure", "3", str(WALK), str(MARCH), "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    for clip in (WALK, MARCH):
        png = tmp_path / f"figure3_{clip.stem}.png"
        assert png.read_bytes()[:8] == PNG_SIGNATURE
        line = next(out for out in result.stdout.splitlines() if out.startswith(f"figure 3 {clip.name}"))
        assert "hip_l" in line and "knee_l" in line
    result = cli("figure", "3", "--out", str(tmp_path))
    assert result.returncode == 2 and "figure 3 needs one or more clips" in result.stderr
