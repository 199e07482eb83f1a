"""The PNG figures of docs/benchmarks.md (matplotlib, Agg)."""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from . import experiments as ex  # noqa: E402
from .run import ClipAnswer, ClipHeadline  # noqa: E402


def _save(fig: plt.Figure, path: Path) -> None:
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def fit_error(headline: list[ClipHeadline], path: Path) -> None:
    """Median hip and knee flexion error against parameters per channel, per method."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for family, marker in (("cpgmotion", "o"), ("Fourier", "s"), ("DMP", "^")):
        counts = sorted(headline[0].fit_error[family])
        errors = [np.median([h.fit_error[family][p][0] for h in headline]) for p in counts]
        ax.plot(counts, errors, marker=marker, label=family)
    ax.set_xlabel("parameters per channel")
    ax.set_ylabel("hip and knee flexion RMS error (deg)")
    ax.set_yscale("log")
    ax.set_title(f"Fit error, median over {len(headline)} walks")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    _save(fig, path)


def jerk(h: ClipHeadline, path: Path) -> None:
    """Largest flexion jerk per frame around the sudden speed change, per method."""
    fig, axes = plt.subplots(len(h.speed), 1, figsize=(7, 1.6 * len(h.speed) + 0.6), sharex=True)
    for ax, (method, s) in zip(np.atleast_1d(axes), h.speed.items()):
        t = (np.arange(len(s.trace)) + 2) / ex.FPS - ex.CHANGE
        window = (t > -3) & (t < 5)
        ax.plot(t[window], s.trace[window], lw=0.8)
        ax.axvline(0, color="k", lw=0.6, ls="--")
        ax.set_ylabel("rad/s^3")
        ax.set_title(f"{method}: ratio {s.flexion.ratio:.2f}", fontsize=9)
    np.atleast_1d(axes)[-1].set_xlabel(f"time from the speed change 1 -> {ex.SPEED_UP:g} (s)")
    fig.suptitle(f"Peak hip/knee flexion jerk, {h.clip}", fontsize=10)
    _save(fig, path)


def recovery(h: ClipHeadline, path: Path) -> None:
    """Worst flexion channel's distance to its orbit per cycle after the push."""
    fig, ax = plt.subplots(figsize=(6, 4))
    for method, r in h.push.items():
        if r is None:
            continue
        cycles = np.arange(1, len(r.per_cycle) + 1)
        ax.plot(cycles, np.maximum(r.per_cycle, 1e-4) * 100, marker=".", label=method)
    ax.axhline(5, color="k", lw=0.6, ls="--")
    ax.set_yscale("log")
    ax.set_xlabel("cycles after the push")
    ax.set_ylabel("distance to the limit cycle (% of amplitude)")
    ax.set_title(f"Push of {ex.PUSH_SIZE:g} x amplitude on the left hip, {h.clip}", fontsize=10)
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    _save(fig, path)


def open_question(answers: list[ClipAnswer], path: Path) -> None:
    """Fit error of every fitted clip (all joints and hips/knees)."""
    fitted = [a for a in answers if a.verdict == "fitted"]
    fig, ax = plt.subplots(figsize=(8, 4))
    x = np.arange(len(fitted))
    ax.bar(x - 0.2, [a.error[1] for a in fitted], 0.4, label="all joint channels")
    ax.bar(x + 0.2, [a.error[0] for a in fitted], 0.4, label="hip and knee flexion")
    ax.set_xticks(x, [f"{a.clip.kind}\n{a.clip.name[:14]}" for a in fitted], fontsize=7, rotation=30, ha="right")
    ax.set_ylabel("RMS error against the mean cycle (deg)")
    ax.set_title("cpgmotion (auto harmonics) on every cyclic clip")
    ax.legend()
    _save(fig, path)
