"""Our BVH writer's output, read by Blender's own BVH importer: the same bones,
hierarchy, frame rate and frame count, and Blender's pose puts every joint where our
forward kinematics does (Blender's Z-up after its Y-up import: (x, y, z) -> (x, -z, y)).
A take from the player is read the same way."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest

from captures import MOCAP, SOURCES, capture
from cpgmotion import fit, synth_take

TESTS = Path(__file__).resolve().parent
BLENDER = shutil.which("blender")

pytestmark = [
    pytest.mark.skipif(BLENDER is None, reason="Blender is needed (make test installs Debian's)"),
    pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}"),
]


def blender_reads(path: Path, frame: int) -> dict:
    out = subprocess.run(
        [BLENDER, "-b", "--factory-startup", "--python", TESTS / "blender_reads.py", "--", path, str(frame)],
        capture_output=True,
        text=True,
        timeout=120,
    )
    lines = [line for line in out.stdout.splitlines() if line.startswith("BLENDER ")]
    assert lines, out.stdout[-2000:] + out.stderr[-2000:]
    return json.loads(lines[0][len("BLENDER ") :])


def check(motion, path: Path, frame: int) -> None:
    blender = blender_reads(path, frame)
    assert blender["names"] == motion.joint_names
    assert blender["parents"] == [None if p < 0 else motion.joint_names[p] for p in motion.parents]
    assert blender["keys"] == motion.frames
    # Blender keeps the frame rate and the pose in float32.
    assert blender["fps"] == pytest.approx(1.0 / motion.frame_time, rel=1e-6)
    ours = motion.world_positions()[frame]
    z_up = np.stack([ours[:, 0], -ours[:, 2], ours[:, 1]], axis=1)
    scale = np.abs(ours).max()
    assert np.abs(np.array(blender["heads"]) - z_up).max() < 1e-5 * scale


@pytest.mark.parametrize("source", SOURCES)
def test_blender_reads_our_bvh_and_agrees_on_every_joint(source, tmp_path):
    motion = capture(source)
    path = tmp_path / "clip.bvh"
    path.write_text(motion.to_bvh())
    check(motion, path, 200)


def test_blender_reads_a_take(tmp_path):
    model = fit(capture("walk"))
    script = '[[event]]\ntime = 1\nspeed = 1.4\nramp = 0.5\n\n[[event]]\ntime = 2\npush = { controller = "hip_l", theta = 0.5 }\n'
    take = synth_take(model, duration=3.0, fps=30.0, script=script, seed=2)
    path = tmp_path / "take.bvh"
    path.write_text(take.to_bvh())
    assert take.frames == 90
    check(take, path, 75)
