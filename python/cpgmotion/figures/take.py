"""The plot of a controlled take (``make demo`` writes ``demo_take.png``): what the script
did to the motion.

Three rows over the take's time: the left and right hips' main (flexion) channel, the
knees', and the root's forward speed, each event of the script marked. The take is cut
into stretches at its events; each stretch's gait is measured on its settled end (the
last half, or the last 3 periods if that is longer; the whole stretch if it is shorter
than that): the hip_l period, each hip's and
knee's amplitude (half the peak-to-peak range) and the mean forward speed. The channels
are the take's own signals (``Motion.analyse``: rotation vectors relative to each joint's
mean rotation over the take), so the plot shows the file that was written.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional

import numpy as np
from matplotlib.figure import Figure

from .._native import FLEXION_ROLES, CpgmotionError, Model, measure_oscillation
from ..files import atomic_write
from ..synth import Take

#: The channels shown, by role (each joint's main channel): the core's hips and knees.
ROLES = FLEXION_ROLES
#: Shortest measured window, in periods of the stretch: it holds two whole cycles
#: (measure_oscillation's minimum) wherever they start.
MEASURED_PERIODS = 3.0


@dataclass(frozen=True)
class Stretch:
    """The take between two events (or its ends) and its gait, measured.

    Attributes
    ----------
    start, end : float
        The stretch, s.
    cause : str
        What started it: the event's description, or ``"start"``.
    window : (float, float) or None
        The measured part, s; None when the stretch holds fewer than two cycles.
    period : float or None
        Of hip_l over the window, s.
    amplitudes : tuple of float
        Of each channel of ``ROLES`` over the window, deg (empty without a window).
    forward_speed : float or None
        Mean over the window, file units/s.
    """

    start: float
    end: float
    cause: str
    window: Optional[tuple[float, float]]
    period: Optional[float]
    amplitudes: tuple[float, ...]
    forward_speed: Optional[float]

    def describe(self) -> str:
        """One line: the stretch, its cause and its gait."""
        head = f"  {self.start:.1f}-{self.end:.1f} s ({self.cause}): "
        if self.window is None:
            return head + "too short to measure (two whole cycles needed)"
        parts = ", ".join(f"{role} {a:.1f}" for role, a in zip(ROLES, self.amplitudes))
        return (
            head + f"period {self.period:.3f} s, amplitudes {parts} deg, forward speed "
            f"{self.forward_speed:.2f} units/s (measured {self.window[0]:.1f}-{self.window[1]:.1f} s)"
        )


@dataclass(frozen=True)
class TakePlot:
    """The PNG written and the stretches measured.

    Attributes
    ----------
    path : Path
    time : array, shape (frames,)
        s.
    degrees : array, shape (frames, len(ROLES))
        Each channel of ``ROLES``, deg.
    forward_speed : array, shape (frames,)
        File units/s.
    stretches : tuple of Stretch
    """

    path: Path
    time: np.ndarray = field(repr=False)
    degrees: np.ndarray = field(repr=False)
    forward_speed: np.ndarray = field(repr=False)
    stretches: tuple[Stretch, ...]

    def describe(self) -> str:
        """A line per stretch, under a heading naming the file."""
        return "\n".join(
            [
                f"wrote {self.path}: the take's hips, knees and forward speed; per stretch:",
                *(s.describe() for s in self.stretches),
            ]
        )


def _signals(take: Take, model: Model) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(time (frames,), main channels of ROLES in deg (frames, 4), forward speed (frames,))."""
    analysed = take.motion.analyse()
    names = list(analysed["channel_names"])
    values = np.asarray(analysed["values"])
    wanted = []
    for role in ROLES:
        c = model.role_channel(role)
        if c is None or model.channel_names[c] not in names:
            raise CpgmotionError(f"the take plot needs a model with {role} (the skeleton has no such joint)")
        wanted.append(names.index(model.channel_names[c]))
    first = analysed["frames"][0]
    time = (first + np.arange(values.shape[0])) / take.fps
    return time, np.degrees(values[:, wanted]), values[:, names.index("root.forward_speed")]


def _measure(
    time: np.ndarray, degrees: np.ndarray, speed: np.ndarray, start: float, end: float, cause: str, dt: float
) -> Stretch:
    def measured(window: tuple[float, float]) -> Optional[Stretch]:
        inside = (time >= window[0] - 1e-9) & (time <= window[1] + 1e-9)
        found = [measure_oscillation(np.ascontiguousarray(degrees[inside, k]), dt) for k in range(len(ROLES))]
        channels = [m for m in found if m is not None]
        if len(channels) < len(found):
            return None
        return Stretch(
            start, end, cause, window, 1.0 / channels[0][0], tuple(m[1] for m in channels), float(speed[inside].mean())
        )

    whole = measured((start, end))
    if whole is None or whole.period is None:  # (measured() gives each stretch it returns a period)
        return Stretch(start, end, cause, None, None, (), None)
    length = max(0.5 * (end - start), MEASURED_PERIODS * whole.period)
    # The settled end when it holds two whole cycles, else the whole stretch.
    return (measured((end - length, end)) if length < end - start else None) or whole


def _plot(plot: TakePlot, take: Take, events: list[tuple[float, str]], path: Path) -> None:
    fig = Figure(figsize=(11.0, 7.5), layout="constrained")
    axes = fig.subplots(3, 1, sharex=True)
    colours = ("tab:blue", "tab:orange")
    for ax, joint, columns in ((axes[0], "hip", (0, 1)), (axes[1], "knee", (2, 3))):
        for k, colour in zip(columns, colours):
            ax.plot(plot.time, plot.degrees[:, k], color=colour, lw=1.0, label=ROLES[k])
        ax.set_ylabel(f"{joint} flexion (deg)\nfrom the take's mean")
        ax.legend(fontsize=7.5, loc="lower left")
    axes[2].plot(plot.time, plot.forward_speed, color="0.2", lw=1.0)
    axes[2].set_ylabel("forward speed\n(file units/s)")
    for ax in axes:
        for s in plot.stretches:
            if s.window is not None:
                ax.axvspan(*s.window, color="0.93", zorder=0)
        for t, _ in events:
            ax.axvline(t, color="0.3", ls="--", lw=0.8)
    for t, description in events:
        axes[0].text(
            t,
            1.01,
            description,
            transform=axes[0].get_xaxis_transform(),
            rotation=20,
            ha="left",
            va="bottom",
            fontsize=7,
        )
    for s in plot.stretches:
        if s.window is not None:
            axes[2].text(
                0.5 * sum(s.window),
                0.97,
                f"period {s.period:.3f} s",
                transform=axes[2].get_xaxis_transform(),
                ha="center",
                va="top",
                fontsize=7,
            )
    axes[-1].set_xlim(0.0, plot.time[-1])
    axes[-1].set_xlabel("time (s)")
    fig.suptitle(
        f"{take.path.name}: {take.duration:g} s at {take.fps:g} fps (dashed: events; shaded: measured)", fontsize=10
    )
    with atomic_write(path, "wb") as fh:
        fig.savefig(fh, format="png", dpi=110)


def take_plot(take: Take, model: Model, path: Path) -> TakePlot:
    """Measures ``take`` (played from ``model``) stretch by stretch and plots it to ``path``.

    Raises CpgmotionError when the model has no hip or knee of both sides.
    """
    time, degrees, speed = _signals(take, model)
    events = [(e.time, e.description) for e in take.applied]
    bounds = [0.0, *(t for t, _ in events), float(time[-1])]
    causes = ["start", *(d for _, d in events)]
    dt = 1.0 / take.fps
    stretches = tuple(
        _measure(time, degrees, speed, a, b, cause, dt) for a, b, cause in zip(bounds[:-1], bounds[1:], causes) if b > a
    )
    plot = TakePlot(Path(path), time, degrees, speed, stretches)
    _plot(plot, take, events, Path(path))
    return plot
