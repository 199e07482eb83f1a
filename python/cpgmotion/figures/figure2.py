"""The paper's figure 2: a controller's angle as stiffness or tonic change mid-run.

(a) Stiffness and damping doubled at 10 s and again at 20 s: the frequency rises by
sqrt(2) each time. (b) Tonic inputs changed from 1.0/1.0 to 1.2/0.8 at 15 s: the waveform
changes, the frequency stays. Like the paper's figure (its section 3.1, on one PD
controller), both panels show one default controller; frequency and amplitude of each
steady segment are measured by the core's ``measure_oscillation``. (In the coupled
humanoid the couplings pull the frequency below sqrt(k)/2pi as k grows: the second
doubling there gives x1.37, not x1.41.)
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

from matplotlib.figure import Figure

from .._native import CpgmotionError, NetworkSpec, measure_oscillation
from ..engine import Change, Trace, simulate
from ..files import write_files

#: Seconds skipped after the start and after each change before measuring a segment.
TRANSIENT = 4.0
#: The one controller of the figure.
MEASURED = "joint"


@dataclass(frozen=True)
class Segment:
    """A stretch of constant parameters, measured on ``MEASURED``'s angle.

    Attributes
    ----------
    start, end : float
        Bounds of the segment, s; the measurement covers ``start + TRANSIENT`` to ``end``.
    frequency : float
        Hz.
    amplitude : float
        Half the peak-to-peak angle, rad.
    mean : float
        Mean angle, rad.
    """

    start: float
    end: float
    frequency: float
    amplitude: float
    mean: float


@dataclass(frozen=True)
class Panel:
    """One panel of figure 2: its run and its measured segments.

    Attributes
    ----------
    key : str
        ``'a'`` or ``'b'``.
    title : str
        What changes, and when.
    trace : Trace
        The whole run.
    segments : tuple of Segment
        One per stretch between changes, in time order.
    """

    key: str
    title: str
    trace: Trace = field(repr=False)
    segments: tuple[Segment, ...]

    @property
    def change_times(self) -> tuple[float, ...]:
        """Times of the changes, s."""
        return tuple(segment.start for segment in self.segments[1:])

    def describe(self) -> str:
        """One line: frequency and amplitude of each segment."""
        parts = [
            f"{s.start:g}-{s.end:g} s: {s.frequency:.3f} Hz, amplitude {s.amplitude:.3f} rad, mean {s.mean:+.3f} rad"
            for s in self.segments
        ]
        return f"figure 2{self.key} ({self.title}): " + "; ".join(parts)


@dataclass(frozen=True)
class Figure2:
    """Both panels and the PNG files written."""

    panels: tuple[Panel, Panel]
    paths: tuple[Path, Path]


def _measure(trace: Trace, start: float, end: float) -> Segment:
    first, last = round((start + TRANSIENT) / trace.dt), round(end / trace.dt)
    measured = measure_oscillation(trace.column(MEASURED)[first : last + 1], trace.dt)
    if measured is None:
        raise CpgmotionError(f"{MEASURED} does not oscillate between {start + TRANSIENT} and {end} s")
    frequency, amplitude, mean, _cycles = measured
    return Segment(start, end, frequency, amplitude, mean)


#: Seconds run before a panel so it starts on the limit cycle, as the paper's does.
WARM_UP = 30.0


def _panel(key: str, title: str, spec: NetworkSpec, duration: float, schedule: list[Change]) -> Panel:
    settled = simulate(spec, WARM_UP).final_state()
    trace = simulate(spec, duration, schedule, initial=settled)
    bounds = [0.0, *sorted({change.time for change in schedule}), duration]
    segments = tuple(_measure(trace, a, b) for a, b in zip(bounds, bounds[1:]))
    return Panel(key, title, trace, segments)


def stiffness_panel() -> Panel:
    """Panel (a): stiffness and damping doubled at 10 s and again at 20 s (30 s)."""
    spec = NetworkSpec.single(MEASURED)
    (controller,) = spec.controllers()
    schedule = [
        Change(time, MEASURED, parameter, factor * float(controller[parameter]))
        for time, factor in ((10.0, 2.0), (20.0, 4.0))
        for parameter in ("stiffness", "damping")
    ]
    return _panel("a", "stiffness and damping doubled at 10 s and 20 s", spec, 30.0, schedule)


def tonic_panel() -> Panel:
    """Panel (b): tonic changed from 1.0/1.0 to 1.2/0.8 at 15 s (30 s)."""
    schedule = [Change(15.0, MEASURED, "tonic1", 1.2), Change(15.0, MEASURED, "tonic2", 0.8)]
    return _panel("b", "tonic 1.0/1.0 to 1.2/0.8 at 15 s", NetworkSpec.single(MEASURED), 30.0, schedule)


def _plot(panel: Panel) -> Figure:
    trace = panel.trace
    fig = Figure(figsize=(9.0, 3.6), layout="constrained")
    ax = fig.add_subplot()
    ax.plot(trace.time, trace.column(MEASURED), color="tab:blue", lw=1.2)
    for time in panel.change_times:
        ax.axvline(time, color="0.3", ls="--", lw=0.8)
    for s in panel.segments:
        ax.axvspan(s.start + TRANSIENT, s.end, color="0.93", zorder=0)
        label = f"{s.frequency:.3f} Hz\namplitude {s.amplitude:.3f} rad\nmean {s.mean:+.3f} rad"
        ax.text(
            0.5 * (s.start + s.end), 0.97, label, transform=ax.get_xaxis_transform(), ha="center", va="top", fontsize=8
        )
    peak = float(abs(trace.column(MEASURED)).max())
    ax.set_ylim(-1.15 * peak, 2.1 * peak)
    ax.set_xlim(0.0, trace.time[-1])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("theta (rad)")
    ax.set_title(f"Figure 2{panel.key}: one default controller, {panel.title} (shaded: measured)", fontsize=10)
    return fig


def figure2(out_dir: Path) -> Figure2:
    """Simulates, measures and plots figure 2 into ``out_dir`` (created if missing).

    Returns
    -------
    Figure2
        The two panels with their measured segments, and the paths of
        ``figure2a.png`` and ``figure2b.png``.
    """
    out_dir = Path(out_dir)
    panels = (stiffness_panel(), tonic_panel())
    paths = (out_dir / "figure2a.png", out_dir / "figure2b.png")
    write_files(
        out_dir,
        [
            (path, "wb", lambda fh, fig=_plot(panel): fig.savefig(fh, format="png", dpi=120))
            for panel, path in zip(panels, paths)
        ],
    )
    return Figure2(panels, paths)
