"""cpgmotion against Fourier playback and naive playback on one clip.

    python examples/baselines.py [CLIP.bvh] [--out DIR]

All three are fitted to the same mean cycle (the model's) and played through the same
sudden change, speed 1 to 1.5 at 8 s, at 60 fps. Prints, for the hip and knee flexion
channels, each method's RMS error against the mean cycle (deg) and its jerk ratio (peak
angular jerk in the two cycles after the change against the steady state's; 1 is as
smooth as steady walking). Writes DIR/baselines.csv with the same figures.
"""

from __future__ import annotations

import csv

import numpy as np
from _common import arguments, load_clip, output_folder, run

from cpgmotion import Player, fit
from cpgmotion.baselines import FourierPlayback, NaivePlayback, Timeline
from cpgmotion.metrics import sudden_change

FPS = 60.0
CHANGE, SPEED, DURATION = 8.0, 1.5, 16.0
ROLES = ("hip_l", "hip_r", "knee_l", "knee_r")


def play_cpgmotion(model, channels):
    """One character played DURATION s, the speed step at CHANGE s: (frames, channels)."""
    player = Player(model)
    frames = round(DURATION * FPS)
    out = np.empty((frames, len(channels)))
    for k in range(frames):
        if k:
            player.advance(1.0 / FPS)
        if k == round(CHANGE * FPS):
            player.set_speed(0, SPEED)
        out[k] = player.outputs()[0, channels]
    return out


def main() -> None:
    args = arguments(__doc__.splitlines()[0])
    out = output_folder(args.out)
    model = fit(load_clip(args.clip))
    channels = [c for c in (model.role_channel(r) for r in ROLES) if c is not None]
    cycle, period = model.mean_cycles, model.period  # (P, channels) rad, s
    fourier = FourierPlayback.fit(cycle, period, harmonics=8)
    naive = NaivePlayback.from_cycle(cycle, period)
    timeline = Timeline(speed=[(CHANGE, SPEED)])

    reproduced = {  # one cycle at phases s / P, (P, channels)
        "cpgmotion": model.cycle_outputs(),
        "Fourier H=8": fourier.reproduce(cycle.shape[0]),
        "naive playback": naive.at(np.arange(cycle.shape[0]) / cycle.shape[0] * period),
    }
    played = {
        "cpgmotion": play_cpgmotion(model, channels),
        "Fourier H=8": fourier.play(timeline, DURATION, FPS)[:, channels],
        "naive playback": naive.play(timeline, DURATION, FPS)[:, channels],
    }
    rows = []
    for method in played:
        error = np.degrees(np.sqrt(np.mean((reproduced[method][:, channels] - cycle[:, channels]) ** 2, axis=0)))
        jerk = sudden_change(played[method], FPS, CHANGE, period, period / SPEED)
        rows.append((method, float(error.max()), jerk.ratio))
        print(f"{method:15s} worst hip/knee rms error {error.max():6.3f} deg, jerk ratio {jerk.ratio:5.2f}")
    with open(out / "baselines.csv", "w", newline="", encoding="utf-8") as fh:
        writer = csv.writer(fh)
        writer.writerow(["method", "worst_hip_knee_rms_deg", "jerk_ratio"])
        writer.writerows(rows)
    print(f"wrote {out / 'baselines.csv'}")


if __name__ == "__main__":
    run(main)
