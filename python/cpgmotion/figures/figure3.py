"""The paper's figure 3: hip and knee waveforms before and after the conversion.

For each clip, over one cycle of the left hip's and left knee's main (flexion) channel:
the capture's mean cycle with its cycle-to-cycle variability, the driving controller's
angle before conversion (rescaled to the channel's mean and spread, as its units are the
controller's), and the converted output of the paper's setting (two modes) and of
``--harmonics auto``. The RMS errors against the mean cycle are annotated.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure

from .._native import CpgmotionError, Model
from ..files import write_files
from ..fitting import fit, read_clip

#: The joints shown, by role.
ROLES = ("hip_l", "knee_l")


@dataclass(frozen=True)
class Joint:
    """One panel: a joint's main channel fitted two ways.

    Attributes
    ----------
    role, channel : str
        The role and the channel name (``LeftUpLeg.rx``).
    paper_rms, auto_rms : float
        RMS error of the paper-mode and auto fits against the mean cycle, degrees.
    auto_harmonics : int
        Modes of the auto fit.
    variability : float
        The capture's cycle-to-cycle variability of the channel, degrees.
    """

    role: str
    channel: str
    paper_rms: float
    auto_rms: float
    auto_harmonics: int
    variability: float


@dataclass(frozen=True)
class Clip:
    """One clip's panels."""

    name: str
    period: float  #: s
    joints: tuple[Joint, ...]

    def describe(self) -> str:
        """One line per clip: period and each joint's errors."""
        parts = [
            f"{j.role} {j.channel}: paper {j.paper_rms:.2f} deg, auto {j.auto_rms:.2f} deg "
            f"({j.auto_harmonics} modes), variability {j.variability:.2f} deg"
            for j in self.joints
        ]
        return f"figure 3 {self.name} (period {self.period:.3f} s): " + "; ".join(parts)


@dataclass(frozen=True)
class Figure3:
    """Every clip's panels and the PNG files written (one per clip)."""

    panels: tuple[Clip, ...]
    paths: tuple[Path, ...]


def _rms(model: Model, channel: int) -> float:
    error = model.cycle_outputs()[:, channel] - model.mean_cycles[:, channel]
    return float(np.sqrt(np.mean(error**2)) * model.unit_factors[channel])


def _plot_joint(ax: Axes, role: str, paper: Model, auto: Model) -> Joint:
    c = auto.role_channel(role)
    assert c is not None  # figure3 refuses a clip without the role first
    k = float(auto.unit_factors[c])
    period = auto.period
    p = auto.mean_cycles.shape[0]
    t = np.arange(p + 1) * period / p
    wrap = lambda x: np.append(x, x[0])  # noqa: E731 - close the cycle
    mean = auto.mean_cycles[:, c] * k
    spread = float(auto.variability[c] * k)
    theta = auto.cycle_theta[:, auto.controller_names.index(auto.drivers[c])]
    before = mean.mean() + (theta - theta.mean()) * (mean.std() / max(theta.std(), 1e-12))
    joint = Joint(role, auto.channel_names[c], _rms(paper, c), _rms(auto, c), auto.harmonics[c], spread)
    ax.fill_between(
        t, wrap(mean - spread), wrap(mean + spread), color="0.88", label="capture: mean cycle +/- variability"
    )
    ax.plot(t, wrap(mean), color="black", lw=2.0, label="capture: mean cycle")
    ax.plot(
        t,
        wrap(before),
        color="tab:gray",
        lw=1.0,
        ls=":",
        label=f"before conversion: {auto.drivers[c]} angle (rescaled)",
    )
    ax.plot(
        t,
        wrap(paper.cycle_outputs()[:, c] * k),
        color="tab:orange",
        lw=1.4,
        ls="--",
        label=f"after, paper (2 modes): {joint.paper_rms:.2f} deg RMS",
    )
    ax.plot(
        t,
        wrap(auto.cycle_outputs()[:, c] * k),
        color="tab:blue",
        lw=1.4,
        label=f"after, auto ({joint.auto_harmonics} modes): {joint.auto_rms:.2f} deg RMS",
    )
    ax.set_xlim(0.0, period)
    ax.set_xlabel("time in the cycle (s)")
    ax.set_ylabel(f"{joint.channel} (deg)")
    ax.set_title(f"{role}: {joint.channel}", fontsize=10)
    ax.legend(fontsize=7, loc="best")
    return joint


def figure3(clips: Sequence[Path], out_dir: Path) -> Figure3:
    """Fits each clip twice (paper mode and auto) and plots ``figure3_<clip>.png``.

    Returns
    -------
    Figure3
        Per clip, the errors shown, and the paths written.
    """
    out_dir = Path(out_dir)
    panels, paths, figures = [], [], []
    for clip in clips:
        clip = Path(clip)
        motion = read_clip(clip)
        try:
            paper, auto = fit(motion, paper=True), fit(motion)
        except CpgmotionError as exc:
            raise type(exc)(f"{clip}: {exc}") from None  # the same class: the kind stays
        missing = [role for role in ROLES if auto.role_channel(role) is None]
        if missing:
            raise CpgmotionError(
                f"{clip}: figure 3 needs a clip with {', '.join(missing)} (the skeleton has no such joint)"
            )
        fig = Figure(figsize=(11.0, 4.2), layout="constrained")
        axes = fig.subplots(1, len(ROLES))
        joints = tuple(_plot_joint(ax, role, paper, auto) for ax, role in zip(axes, ROLES))
        fig.suptitle(
            f"Figure 3: {clip.name}, period {auto.period:.3f} s: waveforms before and after conversion", fontsize=11
        )
        panels.append(Clip(clip.name, auto.period, joints))
        paths.append(out_dir / f"figure3_{clip.stem}.png")
        figures.append(fig)
    write_files(
        out_dir,
        [(path, "wb", lambda fh, fig=fig: fig.savefig(fh, format="png", dpi=110)) for path, fig in zip(paths, figures)],
    )
    return Figure3(tuple(panels), tuple(paths))
