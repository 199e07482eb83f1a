"""The evaluation (docs/benchmarks.md): cpgmotion behind the methods' common face plays
the control timeline it is given, and the report on a real walk and two other clips
holds what the page must carry (provenance, every method, the refused clip's reason, the
figures)."""

import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError, fit, measure_oscillation, read_bvh
from cpgmotion._native import Player, synthetic_walk
from cpgmotion.baselines import Push, Timeline
from cpgmotion.evaluation import evaluate, experiments, report
from cpgmotion.evaluation.clips import CYCLIC, MOCAP, NON_CYCLIC, WALKS
from cpgmotion.evaluation.methods import fit_cpgmotion
from reference_cpg import converted_cycle

FPS = 60.0


@pytest.fixture(scope="module")
def walk():
    """cpgmotion fitted to the embedded walk (no shared clips needed)."""
    return fit_cpgmotion(synthetic_walk())


def period(signal: np.ndarray) -> float:
    frequency, _, _, _ = measure_oscillation(np.ascontiguousarray(signal), 1 / FPS)
    return 1 / frequency


def test_a_speed_change_in_the_timeline_takes_effect_at_its_time(walk):
    hip = walk.played.model.role_channel("hip_l")
    out = walk.played.play(Timeline(speed=[(6.0, 1.5)]), 16.0, FPS)
    assert out.shape == (960, len(walk.played.model.channel_names))
    calm = walk.played.play(Timeline(), 16.0, FPS)
    changed = np.flatnonzero(np.any(out != calm, axis=1))
    # The change reaches the network at the first control tick after it (the end of
    # frame 361 at 60 fps) and the outputs, which move from one tick's controls to the
    # next over a tick, from the next frame on.
    assert changed[0] == round(6.0 * FPS) + 2
    before, after = period(out[: round(6 * FPS), hip]), period(out[round(10 * FPS) :, hip])
    assert before / after == pytest.approx(1.5, rel=0.01)


def test_an_amplitude_change_scales_every_tonic(walk):
    model = walk.played.model
    saved = json.loads(model.to_json())
    out = walk.played.play(Timeline(amplitude=[(4.0, 1.2)]), 16.0, FPS)
    for role in ("hip_l", "hip_r", "knee_l", "knee_r"):
        c = model.role_channel(role)
        channel = saved["channels"][c]
        i = model.controller_names.index(channel["controller"])
        theta, dtheta = (np.asarray(saved["cycle"][k][i]) for k in ("theta", "dtheta"))
        # Every tonic x1.2 scales every controller's state x1.2 (the network is positively
        # homogeneous); the conversion, computed independently, reshapes that.
        expected = np.ptp(converted_cycle(channel, theta, dtheta, 1.2)) / np.ptp(
            converted_cycle(channel, theta, dtheta)
        )
        measured = np.ptp(out[round(10 * FPS) :, c]) / np.ptp(out[: round(4 * FPS), c])
        assert measured == pytest.approx(expected, rel=0.005), (role, measured, expected)


def test_a_push_on_a_channel_pushes_its_driving_controller(walk):
    model = walk.played.model
    knee = model.role_channel("knee_l")
    pushed = walk.played.play(Timeline(pushes=[Push(3.0, knee, 0.5)]), 6.0, FPS)
    calm = walk.played.play(Timeline(), 6.0, FPS)
    moved = np.flatnonzero(np.abs(pushed - calm).max(axis=0) > 0)
    drivers = set(np.asarray(model.drivers)[moved])
    assert drivers <= {"knee_l"} and knee in moved  # only what the left knee drives, at once
    assert np.all(pushed[: round(3 * FPS) + 1] == calm[: round(3 * FPS) + 1])


def test_the_core_plays_a_timeline_as_a_player_stepped_by_hand_would(walk):
    # The core's take loop against the player driven frame by frame from Python: the
    # same bits, each change at the first frame at or after its time.
    model = walk.played.model
    hip, knee = model.role_channel("hip_l"), model.role_channel("knee_r")
    timeline = Timeline(
        speed=[(1.0, 1.2), (2.0, 0.8)],
        amplitude=[(1.0, 1.1)],
        pushes=[Push(1.0, hip, 0.3, -0.2), Push(2.51, knee, 0.0, 0.4)],
    )
    out = walk.played.play(timeline, 3.0, FPS)
    player = Player(model)
    by_hand = np.empty_like(out)
    for k in range(out.shape[0]):
        if k:
            player.advance(1 / FPS)
        if k == 60:
            player.set_speed(0, 1.2)
            for name, (c1, c2) in zip(model.controller_names, model.tonics):
                player.set_tonic(0, name, 1.1 * c1, 1.1 * c2)
            player.push(0, model.drivers[hip], 0.3, -0.2)
        if k == 120:
            player.set_speed(0, 0.8)
        if k == 151:  # 2.51 s: the first frame after it
            player.push(0, model.drivers[knee], 0.0, 0.4)
        by_hand[k] = player.outputs()[0]
    assert np.array_equal(out, by_hand)
    with pytest.raises(CpgmotionError, match=r"^timeline:\d+: event at 2\.995 s comes after the take's last frame"):
        walk.played.play(Timeline(speed=[(2.995, 1.2)]), 3.0, FPS)


@pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")
def test_the_skate_of_naive_playback_scales_with_its_rate():
    # A real capture resampled at 1.5x by the naive player and posed again: every pose
    # is the capture's, reached 1.5x as fast, so a planted foot slides 1.5x as fast.
    motion = read_bvh(str(MOCAP / "walk" / "cmu_05_01_walk.bvh"))
    skate = experiments.foot_speeds(motion, fit(motion))
    assert skate["naive playback 1.5x"] / skate["capture"] == pytest.approx(1.5, rel=0.05), skate


def test_the_embedded_walk_plants_its_feet(walk):
    # By construction: slides are small against its forward speed (about 1.3 m/s).
    skate = experiments.foot_speeds(synthetic_walk(), walk.played.model)
    assert skate["capture"] < 0.1, skate


@pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")
def test_the_report_holds_every_method_the_refusal_and_the_figures(tmp_path):
    evaluation = evaluate(MOCAP, walks=WALKS[:1], clips=(CYCLIC[5], NON_CYCLIC[0]))
    out = tmp_path / "benchmarks.md"
    report.write(evaluation, out)
    text = out.read_text()
    commit = subprocess.run(
        ["git", "rev-parse", "--short", "HEAD"], capture_output=True, text=True, cwd=Path(__file__).parent
    ).stdout.strip()
    assert re.search(rf"Measured \d{{4}}-\d\d-\d\d \d\d:\d\d UTC on .+ commit {commit}", text)
    headline = text.split("## Headline")[1].split("## ")[0]
    for method in ("cpgmotion", "DMP N=16", "Fourier H=8", "naive playback", "the paper"):
        assert f"| {method}" in headline
    assert "refused: the clip is not cyclic" in text
    for png in ("fit_error", "jerk", "recovery", "open_question"):
        assert (tmp_path / "benchmarks" / f"{png}.png").stat().st_size > 10_000
    h = evaluation.headline[0]
    # At equal parameters the conversion fits the walk as well as the best Fourier series
    # (within 10% or 0.05 degree), and far better than the DMP.
    cpg, fourier, dmp = (h.fit_error[f][17][0] for f in ("cpgmotion", "Fourier", "DMP"))
    assert cpg <= max(1.1 * fourier, fourier + 0.05) and cpg < dmp
    assert h.speed["cpgmotion"].flexion.ratio <= 2.0
    readme = tmp_path / "README.md"
    readme.write_text(f"# x\n\nbefore\n{report.README_START}\nold table\n{report.README_END}\nafter\n")
    report.update_readme(evaluation, readme, "docs/benchmarks.md")
    updated = readme.read_text()
    assert "old table" not in updated and updated.startswith("# x\n\nbefore\n") and updated.endswith("after\n")
    assert headline.strip().splitlines()[-1] in updated  # the paper's row, as in the report
    readme.write_text("no markers")
    with pytest.raises(ValueError, match="no <!-- benchmarks:headline:start -->"):
        report.update_readme(evaluation, readme, "docs/benchmarks.md")
    march = evaluation.answers[0]
    assert march.verdict == "fitted" and all(c.stable and c.smooth for c in march.controls.values())


def test_evaluate_refuses_a_missing_mocap_folder(tmp_path):
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "cpgmotion.cli",
            "evaluate",
            "--mocap",
            str(tmp_path / "none"),
            "--out",
            str(tmp_path / "b.md"),
        ],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert result.returncode == 2
    assert result.stderr.strip().splitlines() == [
        f"error: {tmp_path / 'none'}: the shared motion-capture folder is missing (expected ../shared/mocap)"
    ]


@pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")
def test_the_jumping_jacks_window_of_the_exercise_clip_is_cyclic():
    jacks = next(c for c in CYCLIC if c.kind == "jumping jacks")
    motion = jacks.load(MOCAP)
    assert motion.frames == round(3.8 * motion.fps)
    summary = motion.inspect()
    # SOURCES.md: about 3.5 cycles of jumping jacks, an arm period of about 1.1 s.
    assert summary["cyclic"] and summary["period"] == pytest.approx(1.1, abs=0.05)
    with pytest.raises(CpgmotionError, match=r"invalid frames 5 to 3 of a 456-frame motion"):
        motion.slice(5, 3)
