"""The paper's figure 5: a tonic change reshapes the played motion.

A fitted model plays steadily for ``STEADY_CYCLES`` cycles, then the tonic inputs of one
group change at once (the player smooths the step): (a) the hips from 1.0/1.0 to
2.4/1.2, (b) the knees from 1.0/1.0 to 0.9/1.5. Each panel plots the main (flexion)
channel of the left and right hip and knee over ``CYCLES`` cycles, in degrees relative
to the joint's mean rotation in the clip, and annotates each channel's amplitude (half
the peak-to-peak range) and mean over the last ``STEADY_CYCLES`` whole cycles before the
change and over the last ``STEADY_CYCLES`` of the run (``SETTLE_CYCLES`` after it).

The paper's figure is of a two-mode model (``fit(motion, paper=True)``); with auto
harmonics the high modes magnify a large tonic change (a hip's amplitude grows six-fold
on the walk ``cmu_05_01`` instead of two-fold).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

import numpy as np
from matplotlib.figure import Figure

from .._native import FLEXION_ROLES, CpgmotionError, Model, Player
from ..files import write_files
from ..fitting import load_model

#: The channels shown, by role (each joint's main channel): the core's hips and knees.
ROLES = FLEXION_ROLES
#: Cycles played before the change (and measured "before").
STEADY_CYCLES = 3
#: Cycles left after the change for the motion to settle before it is measured.
SETTLE_CYCLES = 2
#: Cycles plotted.
CYCLES = STEADY_CYCLES + SETTLE_CYCLES + STEADY_CYCLES
#: Frames per second of the played run.
FPS = 120.0
#: (key, group, (c1, c2)) of each panel; the model's tonic before is the humanoid's 1.0/1.0.
PANELS = (("a", "hips", (2.4, 1.2)), ("b", "knees", (0.9, 1.5)))


@dataclass(frozen=True)
class Channel:
    """One channel before and after the change, degrees.

    Attributes
    ----------
    role, name : str
        Role (``hip_l``) and channel name (``LeftUpLeg.rx``).
    before_amplitude, after_amplitude : float
        Half the peak-to-peak range over the measured cycles, deg.
    before_mean, after_mean : float
        Mean over the measured cycles, deg, relative to the joint's mean rotation in the clip.
    """

    role: str
    name: str
    before_amplitude: float
    before_mean: float
    after_amplitude: float
    after_mean: float


@dataclass(frozen=True)
class Panel:
    """One panel: the run and its channels measured.

    Attributes
    ----------
    key, group : str
        ``'a'`` or ``'b'``; the group whose tonic changes.
    tonic : (float, float)
        (c1, c2) after the change.
    change_time, period : float
        When the tonic changes, and the model's period, s.
    time : array, shape (frames,)
        s.
    degrees : array, shape (frames, len(ROLES))
        Each channel of ``ROLES``, deg.
    channels : tuple of Channel
        In the order of ``ROLES``.
    """

    key: str
    group: str
    tonic: tuple[float, float]
    change_time: float
    period: float
    time: np.ndarray = field(repr=False)
    degrees: np.ndarray = field(repr=False)
    channels: tuple[Channel, ...]

    @property
    def before(self) -> tuple[float, float]:
        """Measured window before the change, (start, end) s."""
        return (self.change_time - STEADY_CYCLES * self.period, self.change_time)

    @property
    def after(self) -> tuple[float, float]:
        """Measured window after the change, (start, end) s."""
        return (self.change_time + SETTLE_CYCLES * self.period, float(self.time[-1]))

    def describe(self) -> str:
        """One line: each channel's amplitude and mean before -> after."""
        parts = [
            f"{c.role} {c.name} amplitude {c.before_amplitude:.1f} -> {c.after_amplitude:.1f} deg, "
            f"mean {c.before_mean:+.1f} -> {c.after_mean:+.1f} deg"
            for c in self.channels
        ]
        c1, c2 = self.tonic
        return (
            f"figure 5{self.key} (tonic at the {self.group} 1.0/1.0 -> {c1:g}/{c2:g} at "
            f"{self.change_time:.2f} s): " + "; ".join(parts)
        )


@dataclass(frozen=True)
class Figure5:
    """Both panels, the PNG files written (figure5a.png, figure5b.png), and a note when
    the model is not the paper's two-mode kind (None otherwise)."""

    panels: tuple[Panel, ...]
    paths: tuple[Path, ...]
    note: Optional[str] = None


def mode_note(model: Model) -> Optional[str]:
    """A warning when a hip or knee channel of ``model`` has more than two modes."""
    channels = {role: model.role_channel(role) for role in ROLES}
    modes = {role: model.harmonics[c] for role, c in channels.items() if c is not None}
    if not modes or max(modes.values()) <= 2:
        return None
    listed = ", ".join(f"{role} {n}" for role, n in modes.items())
    return (
        f"note: this model's hip and knee channels have {listed} modes; the paper's figure is of a two-mode "
        "model (cpgmotion fit --paper), and large tonic changes distort the higher modes"
    )


def _window(time: np.ndarray, values: np.ndarray, start: float, end: float) -> tuple[float, float]:
    inside = (time >= start - 1e-9) & (time <= end + 1e-9)
    v = values[inside]
    return float(0.5 * (v.max() - v.min())), float(v.mean())


def play_panel(model: Model, key: str, group: str, tonic: tuple[float, float]) -> Panel:
    """Plays ``model`` for ``CYCLES`` cycles at ``FPS``, changing the tonic of ``group``
    to ``tonic`` after ``STEADY_CYCLES`` cycles, and measures the channels of ``ROLES``."""
    found = [model.role_channel(role) for role in ROLES]
    missing = [role for role, c in zip(ROLES, found) if c is None]
    if missing:
        raise CpgmotionError(f"figure 5 needs a model with {', '.join(missing)} (the skeleton has no such joint)")
    channels = [c for c in found if c is not None]
    period = model.period
    frames = round(CYCLES * period * FPS) + 1
    change = round(STEADY_CYCLES * period * FPS)
    player = Player(model)
    time = np.arange(frames) / FPS
    outputs = np.empty((frames, len(ROLES)))
    for f in range(frames):
        if f == change:
            player.set_tonic(0, group, *tonic)
        if f > 0:
            player.advance(1.0 / FPS)
        outputs[f] = player.outputs()[0, channels]
    degrees = np.degrees(outputs)
    change_time = change / FPS
    before = (change_time - STEADY_CYCLES * period, change_time)
    after = (change_time + SETTLE_CYCLES * period, float(time[-1]))
    measured = tuple(
        Channel(
            role, model.channel_names[c], *_window(time, degrees[:, k], *before), *_window(time, degrees[:, k], *after)
        )
        for k, (role, c) in enumerate(zip(ROLES, channels))
    )
    return Panel(key, group, tonic, change_time, period, time, degrees, measured)


COLOURS = {"hip_l": "tab:blue", "hip_r": "tab:orange", "knee_l": "tab:blue", "knee_r": "tab:orange"}


def _plot(panel: Panel, title: str) -> Figure:
    fig = Figure(figsize=(10.0, 6.0), layout="constrained")
    axes = fig.subplots(2, 1, sharex=True)
    for ax, joint in zip(axes, ("hip", "knee")):
        rows = [k for k, c in enumerate(panel.channels) if c.role.startswith(joint)]
        for k in rows:
            c = panel.channels[k]
            ax.plot(panel.time, panel.degrees[:, k], color=COLOURS[c.role], lw=1.3, label=f"{c.role} ({c.name})")
        ax.axvline(panel.change_time, color="0.3", ls="--", lw=0.8)
        for (start, end), when in ((panel.before, "before"), (panel.after, "after")):
            ax.axvspan(start, end, color="0.93", zorder=0)
            text = "\n".join(
                f"{panel.channels[k].role}: amplitude {getattr(panel.channels[k], when + '_amplitude'):.1f} deg, "
                f"mean {getattr(panel.channels[k], when + '_mean'):+.1f} deg"
                for k in rows
            )
            ax.text(
                0.5 * (start + end),
                0.98,
                f"{when}\n{text}",
                transform=ax.get_xaxis_transform(),
                ha="center",
                va="top",
                fontsize=7.5,
            )
        low, high = panel.degrees[:, rows].min(), panel.degrees[:, rows].max()
        ax.set_ylim(low - 0.05 * (high - low), high + 0.55 * (high - low))
        ax.set_ylabel(f"{joint} flexion (deg)\nfrom the clip's mean")
        ax.legend(fontsize=7.5, loc="lower left")
    axes[-1].set_xlim(0.0, panel.time[-1])
    axes[-1].set_xlabel("time (s)")
    c1, c2 = panel.tonic
    fig.suptitle(
        f"Figure 5{panel.key}: {title}: tonic at the {panel.group} 1.0/1.0 -> {c1:g}/{c2:g} at "
        f"{panel.change_time:.2f} s (after {STEADY_CYCLES} cycles; shaded: measured)",
        fontsize=10,
    )
    return fig


def figure5(model: Union[Model, Path, str], out_dir: Path, name: Optional[str] = None) -> Figure5:
    """Plays, measures and plots figure 5 of ``model`` (a Model or a model file) into
    ``out_dir`` (created if missing); ``name`` titles the plots (default: the model's
    source clip).

    Returns
    -------
    Figure5
        The two panels with their measured channels, and the paths of ``figure5a.png``
        and ``figure5b.png``.
    """
    if not isinstance(model, Model):
        model = load_model(Path(model))
    out_dir = Path(out_dir)
    title = name or model.source_file or "model"
    panels = [play_panel(model, key, group, tonic) for key, group, tonic in PANELS]
    paths = [out_dir / f"figure5{key}.png" for key, _, _ in PANELS]
    write_files(
        out_dir,
        [
            (path, "wb", lambda fh, fig=_plot(panel, title): fig.savefig(fh, format="png", dpi=110))
            for panel, path in zip(panels, paths)
        ],
    )
    return Figure5(tuple(panels), tuple(paths), mode_note(model))
