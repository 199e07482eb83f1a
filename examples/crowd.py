"""A crowd: many characters in one Player, each with its own speed and natural variation.

    python examples/crowd.py [CLIP.bvh] [--out DIR] [--characters N] [--seconds S]

Fits the clip, starts N characters at speeds spread from 0.8 to 1.25, advances them
together at 60 fps for S seconds, reads every pose each frame (joint rotations and root
positions, what a renderer would draw), and prints the time per frame and per character-
frame. Writes DIR/crowd_roots.npy: every character's root path, shape (frames, N, 3).
"""

from __future__ import annotations

import time

import numpy as np
from _common import arguments, load_clip, output_folder, run

from cpgmotion import CpgmotionError, Player, fit

FPS = 60.0


def main() -> None:
    def add(p):
        p.add_argument("--characters", type=int, default=1000, help="characters in the crowd")
        p.add_argument("--seconds", type=float, default=5.0, help="time played, s")

    args = arguments(__doc__.splitlines()[0], add)
    if not 1 / FPS <= args.seconds <= 3600:
        raise CpgmotionError(f"--seconds {args.seconds}: expected 1/60 to 3600 s")
    frames = round(args.seconds * FPS)
    out = output_folder(args.out)
    model = fit(load_clip(args.clip))
    n = args.characters
    player = Player(model, n_characters=n, seed=7)  # seeded: the same crowd every run
    for ch, speed in enumerate(np.geomspace(0.8, 1.25, n)):
        player.set_speed(ch, float(speed))
        player.set_noise(ch, 0.5)  # relative size of the stiffness and tonic fluctuations

    roots = np.empty((frames, n, 3))
    seconds = []
    for k in range(frames):
        start = time.perf_counter()
        player.advance(1.0 / FPS)
        player.rotations()  # (N, joints, 4) unit quaternions x y z w, what a renderer draws
        roots[k] = player.root_positions()  # (N, 3), file units, y up
        seconds.append(time.perf_counter() - start)
    np.save(out / "crowd_roots.npy", roots)

    frame = float(np.median(seconds))
    travelled = np.linalg.norm((roots[-1] - roots[0])[:, [0, 2]], axis=1)
    print(f"{n} characters, {frames} frames of {1000 / FPS:.1f} ms played {player.time:.3f} s")
    print(f"median frame time {frame * 1e3:.3f} ms, {frame / n * 1e6:.3f} us per character-frame")
    print(f"ground travelled: slowest {travelled[0]:.3g}, fastest {travelled[-1]:.3g} file units")
    print(f"wrote {out / 'crowd_roots.npy'}")


if __name__ == "__main__":
    run(main)
