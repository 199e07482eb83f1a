"""``cpgmotion fit DIR -o OUTDIR``: every clip of a folder fitted on all cores, a summary of
each (model or reason), the same models as fitting the clips one by one, a broken clip
reported and skipped, up-to-date models kept unless --force."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from cpgmotion import CpgmotionError, read_bvh
from cpgmotion._native import read_asf_amc
from cpgmotion.fitting import fit

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
needs_mocap = pytest.mark.skipif(not MOCAP.is_dir(), reason="needs the motion capture at ../shared/mocap")


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=900)


def without_times(text: str) -> dict:
    def strip(o):
        if isinstance(o, dict):
            return {k: strip(v) for k, v in o.items() if not k.endswith("time")}
        if isinstance(o, list):
            return [strip(v) for v in o]
        return o

    return strip(json.loads(text))


@pytest.fixture(scope="module")
def folder_fit(tmp_path_factory):
    """../shared/mocap linked into a temporary folder with a truncated clip added, fitted as
    a folder with a summary."""
    root = tmp_path_factory.mktemp("fit-folder")
    clips = root / "clips"
    for path in sorted(MOCAP.rglob("*")):
        if path.is_file() and path.suffix.lower() in (".bvh", ".amc", ".asf"):
            link = clips / path.relative_to(MOCAP)
            link.parent.mkdir(parents=True, exist_ok=True)
            link.symlink_to(path)
    text = (MOCAP / "walk" / "cmu_02_01_walk.bvh").read_text()
    (clips / "broken").mkdir()
    (clips / "broken" / "truncated.bvh").write_text(text[: len(text) // 2].rsplit("\n", 1)[0] + "\n")
    run = cli("fit", str(clips), "-o", str(root / "models"), "--report", str(root / "summary.json"))
    return root, clips, run


@needs_mocap
def test_every_clip_gets_a_model_or_a_reason_and_the_same_model_as_alone(folder_fit):
    root, clips, run = folder_fit
    assert run.returncode == 0, run.stderr
    summary = json.loads((root / "summary.json").read_text())
    rows = {row["clip"]: row for row in summary["clips"]}
    expected = sorted(p.relative_to(clips).as_posix() for p in clips.rglob("*") if p.suffix in (".bvh", ".amc"))
    assert sorted(rows) == expected
    assert rows["broken/truncated.bvh"]["verdict"] == "refused"
    assert "truncated.bvh" in rows["broken/truncated.bvh"]["reason"], rows["broken/truncated.bvh"]
    for name, row in rows.items():
        clip = clips / name
        asf = clip.parent / "cmu_01.asf" if clip.suffix == ".amc" else None
        model_path = root / "models" / Path(name).with_suffix(".json")
        try:
            motion = read_bvh(str(clip)) if asf is None else read_asf_amc(str(asf), str(clip))
            alone = fit(motion).with_source_file(clip.name)
        except CpgmotionError as exc:
            assert row["verdict"] == "refused" and not model_path.exists(), name
            assert str(exc).split(":")[-1].strip() in row["reason"], (name, row["reason"], str(exc))
            continue
        assert row["verdict"] == "fitted", (name, row["reason"])
        assert without_times(model_path.read_text()) == without_times(alone.to_json()), name
        report = json.loads(alone.report_json())
        assert row["period"] == report["period"] and row["speed"] == alone.view()["clip_speed"], name
        assert row["hip_error"] is not None and row["knee_error"] is not None, name
        line = next(line for line in run.stdout.splitlines() if name in line)
        assert "fitted" in line and f"{row['period']:.3f}" in line, line
    fitted = sum(r["verdict"] == "fitted" for r in rows.values())
    assert fitted >= 14, "the walks, runs, marches and the rhythmic clips of ../shared/mocap fit"
    assert f"{fitted} fitted, 0 skipped, {len(rows) - fitted} refused" in run.stdout


@needs_mocap
def test_a_second_run_keeps_up_to_date_models_and_force_fits_again(folder_fit):
    root, clips, _ = folder_fit
    models = root / "models"
    before = {p: p.stat().st_mtime_ns for p in models.rglob("*.json")}
    again = cli("fit", str(clips), "-o", str(models))
    assert again.returncode == 0, again.stderr
    assert {p: p.stat().st_mtime_ns for p in models.rglob("*.json")} == before, "no model rewritten"
    assert f"0 fitted, {len(before)} skipped" in again.stdout
    # A clip newer than its model is fitted again, alone.
    walk = clips / "walk" / "cmu_05_01_walk.bvh"
    model = models / "walk" / "cmu_05_01_walk.json"
    walk.unlink()
    walk.write_bytes((MOCAP / "walk" / "cmu_05_01_walk.bvh").read_bytes())
    os.utime(walk, (model.stat().st_mtime + 10,) * 2)
    touched = cli("fit", str(clips), "-o", str(models))
    assert f"1 fitted, {len(before) - 1} skipped" in touched.stdout, touched.stdout
    forced = cli("fit", str(clips / "run"), "-o", str(models / "run"), "--force")
    assert "3 fitted, 0 skipped, 0 refused" in forced.stdout, forced.stdout


def test_folder_errors_are_one_line(tmp_path):
    empty = tmp_path / "empty"
    empty.mkdir()
    run = cli("fit", str(empty), "-o", str(tmp_path / "models"))
    assert (
        run.returncode == 2
        and run.stderr.strip() == f"error: {empty}: no clips (.bvh, or .amc with its .asf) in this folder"
    )
    run = cli("fit", str(empty), "-o", str(tmp_path / "m"), "--asf", str(tmp_path / "x.asf"))
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "--asf is for one AMC clip" in run.stderr
    (tmp_path / "file").write_text("x")
    run = cli("fit", str(empty), "-o", str(tmp_path / "file" / "models"))
    assert run.returncode == 2 and run.stderr.count("\n") == 1 and "is not a folder" in run.stderr
    assert not (tmp_path / "models").exists()
