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
