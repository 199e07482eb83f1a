"""Play a fitted model under speed and tonic changes and record the take as BVH.

    python examples/steer_take.py [CLIP.bvh] [--out DIR]

Fits the clip, then plays one character for 16 s at 60 fps: speed 1.5 from 4 s
(ramped over 0.5 s), then a higher tonic on the hips from 10 s (a wider swing). Writes
DIR/take.bvh on the clip's skeleton (Blender and three.js read it), reads it back and
prints the left hip's period and amplitude before the speed-up, after it, and after
the tonic change.
"""

from __future__ import annotations

import numpy as np
from _common import arguments, load_clip, output_folder, run

from cpgmotion import fit, measure_oscillation, read_bvh, synth_take

FPS, DURATION = 60.0, 16.0
# The control script format: docs/control-script.md.
SCRIPT = """
[[event]]
time = 4.0
speed = 1.5
ramp = 0.5

[[event]]
time = 10.0
tonic = { group = "hips", c1 = 1.3, c2 = 1.3 }
"""
# Windows of the take, s: steady before the speed-up, at 1.5x, with the new tonic.
WINDOWS = {"speed 1": (0.5, 4.0), "speed 1.5": (6.0, 10.0), "speed 1.5, hips' tonic 1.3": (13.0, 16.0)}


def main() -> None:
    args = arguments(__doc__.splitlines()[0])
    out = output_folder(args.out)
    model = fit(load_clip(args.clip))
    take = synth_take(model, duration=DURATION, fps=FPS, script=SCRIPT, script_path="SCRIPT")
    path = out / "take.bvh"
    path.write_text(take.to_bvh(), encoding="utf-8")

    back = read_bvh(str(path))  # what a user's tools will read
    print(f"wrote {path}: {back.frames} frames at {back.fps:g} fps, {len(back.joint_names)} joints")
    # The left hip's Euler channel that swings most (its flexion), degrees.
    hip = dict(model.roles)["hip_l"]
    j = back.joint_names.index(hip)
    first = sum(len(c) for c in back.channels[:j])
    angles = back.values[:, first : first + len(back.channels[j])]
    flexion = angles[:, np.argmax(np.ptp(angles, axis=0))]
    for label, (start, stop) in WINDOWS.items():
        measured = measure_oscillation(flexion[int(start * FPS) : int(stop * FPS)], 1.0 / FPS)
        if measured is None:
            print(f"{label}: no oscillation measured in {start:g} to {stop:g} s (fewer than two whole cycles)")
            continue
        frequency, amplitude, _, _ = measured
        print(f"{label}: period {1.0 / frequency:.3f} s, amplitude {amplitude:.1f} deg")


if __name__ == "__main__":
    run(main)
