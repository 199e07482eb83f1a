"""Fit a clip, save the model, and plot hip and knee flexion against the clip's mean cycle.

    python examples/fit_and_plot.py [CLIP.bvh] [--out DIR]

Writes DIR/model.json (the model file, docs/model.md) and DIR/hip_knee.png, and prints
each plotted channel's RMS error against the mean cycle in degrees.
"""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt
import numpy as np
from _common import arguments, load_clip, output_folder, run

from cpgmotion import fit, save_model

ROLES = ("hip_l", "knee_l", "hip_r", "knee_r")


def main() -> None:
    args = arguments(__doc__.splitlines()[0])
    out = output_folder(args.out)
    model = fit(load_clip(args.clip))  # auto harmonics, variable projection
    save_model(model, out / "model.json")

    clip = np.degrees(model.mean_cycles)  # (P, channels): the clip's mean cycle, rad -> deg
    played = np.degrees(model.cycle_outputs())  # (P, channels): the model's own cycle
    phase = np.arange(clip.shape[0]) / clip.shape[0]
    figure, axes = plt.subplots(2, 2, figsize=(8, 5), sharex=True)
    for role, ax in zip(ROLES, axes.T.flat):
        c = model.role_channel(role)  # the joint's channel that moves most: its flexion
        if c is None:
            continue
        rms = float(np.sqrt(np.mean((played[:, c] - clip[:, c]) ** 2)))
        print(f"{role} rms error {rms:.3f} deg ({model.channel_names[c]})")
        ax.plot(phase, clip[:, c], "k", lw=2, label="mean cycle of the clip")
        ax.plot(phase, played[:, c], "C1--", label="fitted model")
        ax.set_title(f"{role} ({model.channel_names[c]}), rms {rms:.2f} deg", fontsize=9)
        ax.set_ylabel("deg")
    for ax in axes[1]:
        ax.set_xlabel("phase (cycles)")
    axes[0, 0].legend(fontsize=8)
    figure.suptitle(f"period {model.period:.3f} s, stiffness {model.stiffness:.2f} 1/s^2")
    figure.tight_layout()
    figure.savefig(out / "hip_knee.png", dpi=80)
    print(f"wrote {out / 'model.json'} and {out / 'hip_knee.png'}")


if __name__ == "__main__":
    run(main)
