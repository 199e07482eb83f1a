"""What ``make demo`` runs: the engine (the humanoid network, measured, and figure 2)
and the main job on the embedded clip: the project's own synthetic walk, inspected,
fitted, with its report and figure 3; then played under a control script (a BVH take)
and figure 5 (tonic changes while a paper-mode fit plays)."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, replace
from pathlib import Path

from ._native import NetworkSpec, measure_oscillation, phase_lag, synthetic_walk
from .engine import Trace, simulate
from .figures import figure2, figure3, figure5, take_plot
from .files import atomic_write, staged_folder, write_theta_csv
from .fitting import fit, load_model, save_model
from .synth import synth

#: Simulated time, s.
DURATION = 30.0
#: Seconds skipped before measuring the steady state.
SETTLE = 10.0
#: Phases are given relative to this controller.
PHASE_REFERENCE = "hip_l"
#: Seed of the embedded clip.
CLIP_SEED = 1
#: The demo's control script: steady for 3 s, faster, a wider hip swing and back, a push.
DEMO_SCRIPT = """\
# cpgmotion control script of `make demo` (format: docs/control-script.md)
version = 1

[[event]]
time = 3.0
speed = 1.5
ramp = 1.0

[[event]]
time = 7.0
tonic = { group = "hips", c1 = 1.2, c2 = 0.8 }

[[event]]
time = 10.0
tonic = { group = "hips", c1 = 1.0, c2 = 1.0 }

[[event]]
time = 12.0
push = { controller = "hip_l", theta = 0.5 }
"""
#: Length (s) and frame rate of the demo's take.
TAKE_DURATION, TAKE_FPS = 16.0, 60.0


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


def fit_embedded_clip(out_dir: Path) -> tuple[list[Path], list[str]]:
    """Generates the embedded walk, inspects and fits it; writes ``demo_walk.bvh``,
    ``demo_walk.model.json``, ``demo_walk.report.json`` and figure 3. Returns the paths
    and the summary lines."""
    motion = synthetic_walk(seed=CLIP_SEED)
    clip = out_dir / "demo_walk.bvh"
    with atomic_write(clip) as fh:
        fh.write(motion.to_bvh())
    summary = motion.inspect()
    model = fit(motion).with_source_file(clip.name)
    model_path, report_path = out_dir / "demo_walk.model.json", out_dir / "demo_walk.report.json"
    save_model(model, model_path, report_path)
    figure = figure3([clip], out_dir)
    report = json.loads(model.report_json())
    lines = [
        f"embedded clip (synthetic walk, seed {CLIP_SEED}): {len(summary['joints'])} joints, {summary['frames']} frames "
        f"at {summary['fps']:g} fps; {'cyclic' if summary['cyclic'] else 'not cyclic'}: {summary['reason']}",
        f"fit (auto harmonics): period {report['period']:.4f} s, network {report['network_period']:.4f} s at stiffness "
        f"{report['stiffness']:.3f} 1/s^2, {len(report['channels'])} channels in {1e3 * report['fit_time']:.1f} ms",
    ]
    view = model.view()
    for role in view["flexion_roles"]:
        c = report["channels"][view["main_channels"][role]]
        lines.append(
            f"  {c['name']:14s} ({role}) {c['rms_error']:.3f} deg (Fourier {c['fourier_rms_error']:.3f}, "
            f"variability {c['variability']:.3f}, {c['harmonics']} harmonics)"
        )
    lines += [panel.describe() for panel in figure.panels]
    return [clip, model_path, report_path, *figure.paths], lines


def controlled_take(out_dir: Path, model_path: Path, shown: Path | None = None) -> tuple[list[Path], list[str]]:
    """Writes ``demo_script.toml`` (:data:`DEMO_SCRIPT`), the take of the model of
    ``model_path`` played under it, ``demo_take.bvh`` (``cpgmotion synth``), and its plot
    ``demo_take.png`` (the gait measured between events); then figure 5 of a paper-mode
    fit of the embedded clip (the paper's figure is of a two-mode model). Returns the
    paths and the summary lines, which name the files in ``shown`` (default ``out_dir``:
    where they end up when ``out_dir`` is a staging folder)."""
    script = out_dir / "demo_script.toml"
    with atomic_write(script) as fh:
        fh.write(DEMO_SCRIPT)
    take = synth(model_path, out_dir / "demo_take.bvh", TAKE_DURATION, TAKE_FPS, script=script)
    plot = take_plot(take, load_model(model_path), out_dir / "demo_take.png")
    if shown is not None:
        take, plot = replace(take, path=shown / take.path.name), replace(plot, path=shown / plot.path.name)
    paper = fit(synthetic_walk(seed=CLIP_SEED), paper=True)
    figure = figure5(paper, out_dir, "demo_walk.bvh, paper mode")
    lines = [
        f"controlled take of {model_path.name} under {script.name}:",
        take.describe(),
        plot.describe(),
        "figure 5 of a paper-mode fit of the embedded clip (7 hinge joints, 2 modes):",
        *(panel.describe() for panel in figure.panels),
    ]
    return [script, take.path, plot.path, *figure.paths], lines


def run_demo(out_dir: Path) -> Demo:
    """Writes ``humanoid.csv`` (see ``cpgmotion simulate``), the figure-2 PNGs, the
    embedded clip's fit (see :func:`fit_embedded_clip`), a controlled take and figure 5
    (see :func:`controlled_take`) and ``summary.txt`` into ``out_dir`` (created if
    missing): all of them or none (``cpgmotion.files.staged_folder``)."""
    out_dir = Path(out_dir)
    with staged_folder(out_dir) as work:
        demo = _run_demo(work, out_dir)
    return Demo(tuple(out_dir / path.name for path in demo.paths), demo.summary)


def _run_demo(work: Path, out_dir: Path) -> Demo:
    """:func:`run_demo` into the folder ``work``, naming the files in ``out_dir``."""
    spec = NetworkSpec.humanoid()
    trace = simulate(spec, DURATION)
    csv_path = work / "humanoid.csv"
    with atomic_write(csv_path) as fh:
        write_theta_csv(trace, fh)
    figure = figure2(work)
    fit_paths, fit_lines = fit_embedded_clip(work)
    take_paths, take_lines = controlled_take(work, work / "demo_walk.model.json", out_dir)
    stiffness = spec.controllers()[0]["stiffness"]
    lines = [
        f"humanoid network, {DURATION:g} s at dt = {trace.dt:.6g} s, stiffness {stiffness:.4g} 1/s^2",
        f"steady state from {SETTLE:g} s (phase: behind {PHASE_REFERENCE}):",
        *steady_state_table(trace),
        "",
        *(panel.describe() for panel in figure.panels),
        "",
        *fit_lines,
        "",
        *take_lines,
    ]
    summary = "\n".join(lines) + "\n"
    summary_path = work / "summary.txt"
    with atomic_write(summary_path) as fh:
        fh.write(summary)
    return Demo((csv_path, *figure.paths, *fit_paths, *take_paths, summary_path), summary)
