"""What ``make demo`` runs for now: the humanoid network, measured, and figure 2."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from ._native import NetworkSpec, measure_oscillation, phase_lag
from .engine import Trace, simulate
from .figures import figure2
from .files import atomic_write, write_theta_csv

#: Simulated time, s.
DURATION = 30.0
#: Seconds skipped before measuring the steady state.
SETTLE = 10.0
#: Phases are given relative to this controller.
PHASE_REFERENCE = "hip_l"


@dataclass(frozen=True)
class Demo:
    """The files written and the summary text (also in ``summary.txt``)."""

    paths: tuple[Path, ...]
    summary: str


def steady_state_table(trace: Trace, settle: float = SETTLE) -> list[str]:
    """Frequency (Hz), amplitude (rad) and phase behind ``PHASE_REFERENCE`` (degrees) of
    every controller, measured from ``settle`` s to the end, as aligned text lines."""
    start = round(settle / trace.dt)
    reference = trace.column(PHASE_REFERENCE)[start:]
    lines = [f"{'controller':<12} {'freq (Hz)':>9} {'amplitude (rad)':>15} {'phase (deg)':>11}"]
    for name in trace.controller_names:
        signal = trace.column(name)[start:]
        measured = measure_oscillation(signal, trace.dt)
        lag = phase_lag(reference, signal, trace.dt)
        if measured is None or lag is None:
            lines.append(f"{name:<12} {'no oscillation':>37}")
            continue
        frequency, amplitude, _mean, _cycles = measured
        lines.append(f"{name:<12} {frequency:>9.4f} {amplitude:>15.4f} {math.degrees(lag):>11.1f}")
    return lines


def run_demo(out_dir: Path) -> Demo:
    """Writes ``humanoid.csv`` (see ``cpgmotion simulate``), the figure-2 PNGs and
    ``summary.txt`` into ``out_dir`` (created if missing)."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    spec = NetworkSpec.humanoid()
    trace = simulate(spec, DURATION)
    csv_path = out_dir / "humanoid.csv"
    with atomic_write(csv_path) as fh:
        write_theta_csv(trace, fh)
    figure = figure2(out_dir)
    stiffness = spec.controllers()[0]["stiffness"]
    lines = [
        f"humanoid network, {DURATION:g} s at dt = {trace.dt:.6g} s, stiffness {stiffness:.4g} 1/s^2",
        f"steady state from {SETTLE:g} s (phase: behind {PHASE_REFERENCE}):",
        *steady_state_table(trace),
        "",
        *(panel.describe() for panel in figure.panels),
    ]
    summary = "\n".join(lines) + "\n"
    summary_path = out_dir / "summary.txt"
    with atomic_write(summary_path) as fh:
        fh.write(summary)
    return Demo((csv_path, *figure.paths, summary_path), summary)
