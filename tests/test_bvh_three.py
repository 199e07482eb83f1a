"""Our BVH writer's output, read by three.js' BVHLoader (the loader the viewer will use):
same bones, same hierarchy, same frame count, and three.js' own forward kinematics puts
every joint where ours does."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from captures import MOCAP, SOURCES, capture

ROOT = Path(__file__).resolve().parents[1]
WEB = ROOT / "web"

pytestmark = [
    pytest.mark.skipif(shutil.which("node") is None, reason="Node.js is needed to run three.js"),
    pytest.mark.skipif(not (WEB / "node_modules" / "three").is_dir(), reason="run 'make setup' (npm ci in web/)"),
    pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}"),
]


def three_reads(motion, tmp_path: Path, frame: int) -> dict:
    path = tmp_path / "take.bvh"
    path.write_text(motion.to_bvh())
    out = subprocess.run(
        ["node", WEB / "tests" / "bvh_three.mjs", path, str(frame)], cwd=WEB, capture_output=True, text=True, check=True
    ).stdout
    return json.loads(out)


@pytest.mark.parametrize("source", SOURCES)
def test_three_js_reads_our_bvh_and_agrees_on_every_joint(source, tmp_path):
    motion = capture(source)
    frame = 200
    three = three_reads(motion, tmp_path, frame)
    assert three["names"] == motion.joint_names
    parents = [None if p < 0 else motion.joint_names[p] for p in motion.parents]
    assert three["parents"] == parents
    assert three["frames"] == motion.frames
    # three.js keeps times and transforms in float32.
    assert three["duration"] == pytest.approx((motion.frames - 1) * motion.frame_time, rel=1e-6)
    ours = motion.world_positions()[frame]
    theirs = np.array(three["positions"])
    scale = np.abs(ours).max()
    assert np.abs(theirs - ours).max() < 1e-5 * scale, np.abs(theirs - ours).max()
