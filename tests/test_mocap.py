"""Reading motion capture from Python: real clips, and errors that name file and line."""

from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError, read_bvh

MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
WALK = MOCAP / "walk" / "cmu_05_01_walk.bvh"
needs_mocap = pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")


@needs_mocap
def test_a_real_walk_reads_with_its_shapes_and_skeleton():
    motion = read_bvh(str(WALK))
    n_joints = len(motion.joint_names)
    assert motion.frames == 599 and motion.fps == pytest.approx(120.0, rel=1e-3)
    assert motion.values.shape == (599, sum(len(c) for c in motion.channels))
    assert motion.joint_names[0] == "Hips" and motion.parents[0] == -1
    assert all(0 <= p < i for i, p in enumerate(motion.parents) if i > 0)
    assert motion.offsets.shape == (n_joints, 3)
    positions = motion.world_positions()
    assert positions.shape == (599, n_joints, 3)
    hips, left_foot = positions[:, 0], positions[:, motion.joint_names.index("LeftFoot")]
    assert np.all(left_foot[:, 1] < hips[:, 1])
    # Walking forward: the hips travel.
    assert np.linalg.norm(hips[-1] - hips[0]) > 20.0


@needs_mocap
def test_bvh_text_reads_back_to_the_same_values(tmp_path):
    motion = read_bvh(str(WALK))
    copy = tmp_path / "copy.bvh"
    copy.write_text(motion.to_bvh())
    again = read_bvh(str(copy))
    assert again.joint_names == motion.joint_names and again.channels == motion.channels
    assert np.array_equal(again.values, motion.values)


def test_malformed_and_missing_files_name_the_file_and_line(tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 zero 0\n")
    with pytest.raises(CpgmotionError, match=r"bad\.bvh:4: OFFSET y is not a number: 'zero'"):
        read_bvh(str(bad))
    with pytest.raises(CpgmotionError, match=r"nowhere\.bvh: "):
        read_bvh(str(tmp_path / "nowhere.bvh"))
    with pytest.raises(CpgmotionError, match="is a directory|Is a directory"):
        read_bvh(str(tmp_path))


@needs_mocap
def test_inspect_reports_the_cycles_of_a_walk_and_refuses_nothing_silently():
    import json
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-m", "cpgmotion.cli", "inspect", str(WALK), "--json"],
        capture_output=True,
        text=True,
        check=True,
    ).stdout
    report = json.loads(out)
    assert {
        "fps",
        "frames",
        "joints",
        "roles",
        "segment",
        "period",
        "cycles",
        "periodicity",
        "cyclic",
        "reason",
    } <= set(report)
    assert report["roles"]["knee_l"] == "LeftLeg" and report["roles"]["clavicle_r"] == "RightShoulder"
    assert report["cyclic"] and 1.0 < report["period"] < 1.4 and report["cycles"] >= 2
    start, end = report["segment"]
    assert 0.0 <= start < end <= report["duration"]
    dance = MOCAP / "noncyclic" / "cmu_05_02_dance_expressive_nonperiodic.bvh"
    text = subprocess.run(
        [sys.executable, "-m", "cpgmotion.cli", "inspect", str(dance)], capture_output=True, text=True, check=True
    ).stdout
    assert "not cyclic:" in text


def test_inspect_of_a_malformed_file_is_one_line_and_exit_2(tmp_path):
    import subprocess
    import sys

    bad = tmp_path / "cut.bvh"
    bad.write_text(
        "HIERARCHY\nROOT Hips\n{\n\tOFFSET 0 0 0\n\tCHANNELS 3 Xrotation Yrotation Zrotation\n}\nMOTION\nFrames: 3\nFrame Time: 0.01\n0 0 0\n"
    )
    run = subprocess.run([sys.executable, "-m", "cpgmotion.cli", "inspect", str(bad)], capture_output=True, text=True)
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.strip() == f"error: {bad}:10: file ends after 1 of 3 frames"


@needs_mocap
def test_the_asf_amc_pair_reads_and_inspects_like_its_bvh_conversion():
    from cpgmotion import read_asf_amc

    folder = MOCAP / "other" / "asf_amc"
    amc = read_asf_amc(str(folder / "cmu_01.asf"), str(folder / "cmu_01_01_forward_hops_turn.amc"))
    bvh = read_bvh(str(MOCAP / "other" / "cmu_01_01_forward_hops_turn.bvh"))
    assert amc.frames == 2751 and amc.fps == pytest.approx(120.0)
    assert amc.joint_names[0] == "root" and "lfemur" in amc.joint_names
    a, b = amc.inspect(), bvh.inspect()
    # Same motion, two files: the same period within 2% (the BVH has one T-pose frame more).
    assert a["period"] == pytest.approx(b["period"], rel=0.02)


def test_asf_amc_errors_name_the_file_that_is_wrong(tmp_path):
    from cpgmotion import read_asf_amc

    asf, amc = tmp_path / "s.asf", tmp_path / "m.amc"
    asf.write_text(
        ":version 1.10\n:name x\n:units\n  angle deg\n:root\n  order TX TY TZ RX RY RZ\n  axis XYZ\n  position 0 0 0\n  orientation 0 0 0\n:bonedata\n:hierarchy\nbegin\nend\n"
    )
    amc.write_text(":FULLY-SPECIFIED\n:DEGREES\n1\nroot 0 0 zero 0 0 0\n")
    with pytest.raises(CpgmotionError, match=r"m\.amc:4: "):
        read_asf_amc(str(asf), str(amc))


@needs_mocap
def test_a_roles_file_overrides_one_role_and_a_bad_one_names_file_and_line(tmp_path):
    import subprocess
    import sys

    good = tmp_path / "roles.toml"
    good.write_text('[roles]\nknee_l = "LeftFoot"\n')
    report = read_bvh(str(WALK)).inspect(good.read_text(), str(good))
    assert report["roles"]["knee_l"] == "LeftFoot" and report["roles"]["knee_r"] == "RightLeg"
    bad = tmp_path / "bad.toml"
    bad.write_text('[roles]\n\nelbow_x = "LeftArm"\n')
    run = subprocess.run(
        [sys.executable, "-m", "cpgmotion.cli", "inspect", str(WALK), "--roles", str(bad)],
        capture_output=True,
        text=True,
    )
    assert run.returncode == 2 and "Traceback" not in run.stderr
    assert run.stderr.startswith(f"error: {bad}:3: ") and "elbow_x" in run.stderr


@needs_mocap
def test_analyse_gives_signals_and_the_mean_cycle_with_documented_shapes():
    motion = read_bvh(str(MOCAP / "walk" / "cmu_104_02_walk_neutral.bvh"))
    a = motion.analyse()
    names, values = a["channel_names"], a["values"]
    start, end = a["frames"]
    assert (start, end) == (1, motion.frames)  # T-pose dropped
    assert values.shape == (end - start, 3 * len(motion.joint_names) + 4)
    assert len(names) == values.shape[1] and names[-4:] == [
        "root.height",
        "root.sway",
        "root.forward_speed",
        "root.heading_rate",
    ]
    assert a["mean_cycle"].shape == (100, len(names)) and a["variability"].shape == (len(names),)
    cycles = np.diff(a["starts"]) * motion.frame_time
    assert len(cycles) >= 3 and np.allclose(cycles, a["period"], rtol=0.05)
    # Walking forward at a steady pace: the mean forward speed is well above its variability.
    speed = names.index("root.forward_speed")
    assert a["mean_cycle"][:, speed].mean() > 5 * a["variability"][speed]
    # Rotation vectors are continuous: no frame-to-frame jump near 2 pi.
    hip = names.index("LeftUpLeg.rx")
    assert np.abs(np.diff(values[:, hip])).max() < 0.2
