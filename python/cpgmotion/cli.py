"""The ``cpgmotion`` command line.

Every error of the core (``CpgmotionError``, whatever its kind), bad option value, file
error (``OSError``) and missing optional package (:mod:`cpgmotion.extras`) prints one line
``error: <message>`` to stderr and exits with code 2; typer's own usage errors keep their
message and also exit with 2. Every output of a command is checked before the work starts
and written by the rules of :mod:`cpgmotion.files` (atomic, all or none). SIGTERM and
SIGHUP stop a command as Ctrl-C does: temporary files are removed, one line is printed and
the exit code is 128 + the signal's number.
"""

from __future__ import annotations

import json
import math
import os
import signal
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Optional

import typer
from rich.console import Console
from rich.table import Table

from ._native import DEFAULT_DT, CpgmotionError, Model, NetworkSpec
from .engine import simulate
from .extras import MissingExtra, needs
from .files import (
    Stopped,
    atomic_write,
    check_output_folder,
    check_outputs,
    number_text,
    read_text_input,
    stop_on_signals,
    write_theta_csv,
)

if TYPE_CHECKING:
    from .batch import FitSettings

app = typer.Typer(
    add_completion=False,
    no_args_is_help=True,
    pretty_exceptions_show_locals=False,
    help="Matsuoka oscillators driving PD controllers (the humanoid network of the paper).",
)

#: Figures this CLI can draw, by number: the name of their function in ``figures``.
FIGURES = {2: "figure2", 3: "figure3", 5: "figure5"}
#: Figures drawn from clips named on the command line.
CLIP_FIGURES = {3}
#: Figures drawn from one model file named on the command line.
MODEL_FIGURES = {5}


class OptionError(ValueError):
    """A command-line option with a value the CLI cannot use."""


def parse_tonic(text: str) -> tuple[float, float]:
    """Parses ``C1,C2`` into two finite floats."""
    try:
        values = [float(part) for part in text.split(",")]
    except ValueError:
        values = []
    if len(values) != 2 or not all(math.isfinite(v) for v in values):
        raise OptionError(f"invalid --tonic '{text}' (expected two finite numbers C1,C2, e.g. 1.2,0.8)")
    return values[0], values[1]


@app.command("simulate")
def simulate_command(
    stiffness: Annotated[float, typer.Option(help="Stiffness of every controller, 1/s^2.")],
    duration: Annotated[float, typer.Option(help="Simulated time, s.")] = 30.0,
    dt: Annotated[Optional[float], typer.Option(help=f"Fixed step, s (default 1/{1 / DEFAULT_DT:.0f}).")] = None,
    tonic: Annotated[Optional[str], typer.Option(help="Tonic inputs C1,C2 of every controller.")] = None,
    out: Annotated[Optional[Path], typer.Option(help="CSV file to write (default: stdout).")] = None,
) -> None:
    """Simulate the humanoid network; write t and every controller's theta (rad) as CSV."""
    check_outputs([out])
    spec = NetworkSpec.humanoid(stiffness, DEFAULT_DT if dt is None else dt)
    if tonic is not None:
        c1, c2 = parse_tonic(tonic)
        spec = spec.with_parameter("*", "tonic1", c1).with_parameter("*", "tonic2", c2)
    trace = simulate(spec, duration)
    if out is None:
        write_theta_csv(trace, sys.stdout)
    else:
        with atomic_write(out) as fh:
            write_theta_csv(trace, fh)


@app.command("figure")
def figure_command(
    number: Annotated[int, typer.Argument(help="Figure number of the paper (2, 3 or 5).")],
    inputs: Annotated[
        Optional[list[Path]],
        typer.Argument(
            metavar="CLIPS|MODEL.json",
            help="Figure 3: clips to fit (e.g. a walk and a march); figure 5: one fitted model (MODEL.json).",
        ),
    ] = None,
    out: Annotated[Path, typer.Option(help="Folder for the PNG files.")] = Path("out"),
) -> None:
    """Draw one of the paper's figures as PNG files, and print what was measured."""
    if number not in FIGURES:
        raise OptionError(f"no figure {number_text(number)} (available: {', '.join(map(str, FIGURES))})")
    if number in CLIP_FIGURES and not inputs:
        raise OptionError(f"figure {number} needs one or more clips (e.g. a walk and a march)")
    if number in MODEL_FIGURES and len(inputs or []) != 1:
        raise OptionError(
            f"figure {number} needs one model file (MODEL.json from cpgmotion fit), got {len(inputs or [])} arguments"
        )
    if number not in CLIP_FIGURES | MODEL_FIGURES and inputs:
        raise OptionError(f"figure {number} takes no clips")
    check_output_folder(out)
    from . import figures  # matplotlib loads only for the commands that draw

    if number in MODEL_FIGURES:
        (model,) = inputs or []
        refuse_overwrite([out / f"figure{number}{key}.png" for key in "ab"], [model])
        result = getattr(figures, FIGURES[number])(model, out, model.name)
    else:
        result = getattr(figures, FIGURES[number])(*([inputs] if inputs else []), out)
    for panel in result.panels:
        print(panel.describe())
    if getattr(result, "note", None):
        print(result.note)
    for path in result.paths:
        print(f"wrote {path}")


@app.command("bench")
def bench_command(
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    clips: Annotated[
        Optional[Path], typer.Option(help="Also time fitting this folder of clips on one core and on all.")
    ] = None,
) -> None:
    """Measure the engine's speed in ns per controller-step (single character and batch),
    the fit time of the embedded clip in ms, and with --clips a folder's fit on one core
    against all cores."""
    from .bench import engine_benchmark, fit_benchmark, fit_folder_benchmark

    if clips is not None and not clips.is_dir():
        raise OptionError(f"--clips {clips}: not a folder")
    result = {**engine_benchmark(), **fit_benchmark(), **(fit_folder_benchmark(clips) if clips else {})}
    if as_json:
        print(json.dumps(result, indent=2))
        return
    table = Table(title="cpgmotion engine (default humanoid network)")
    table.add_column("measure")
    table.add_column("value", justify="right")
    for key, value in result.items():
        table.add_row(key, f"{value:.4g}" if isinstance(value, float) else str(value))
    Console().print(table)


@app.command("evaluate")
def evaluate_command(
    out: Annotated[
        Path, typer.Option(help="The report (markdown); its PNG figures go to benchmarks/ beside it.")
    ] = Path("docs/benchmarks.md"),
    mocap: Annotated[Optional[Path], typer.Option(help="The shared motion-capture folder.")] = None,
    readme: Annotated[
        Optional[Path],
        typer.Option(help="A README whose headline section (between benchmarks:headline markers) gets the new table."),
    ] = None,
    criterion: Annotated[Optional[Path], typer.Option(help="criterion's output folder (CRITERION_HOME).")] = None,
    web_bench: Annotated[Optional[Path], typer.Option(help="The JSON `npm run bench` printed.")] = None,
    engine_bench: Annotated[Optional[Path], typer.Option(help="The JSON `cpgmotion bench --json` printed.")] = None,
) -> None:
    """Compare cpgmotion with the paper and the baselines (rhythmic DMP, Fourier and naive
    playback) on the shared clips, and answer the paper's open question on every clip;
    writes OUT and its figures (a few minutes; run with OPENBLAS_NUM_THREADS=1 for stable
    baseline fit times)."""
    with needs("eval", "the evaluation"):
        from .evaluation import evaluate
        from .evaluation.clips import MOCAP
        from .evaluation.measured import criterion_results, read_json
        from .evaluation.report import update_readme, write

    check_outputs([out, readme])
    evaluation = evaluate(mocap or MOCAP, log=lambda line: print(line, file=sys.stderr))
    write(
        evaluation,
        out,
        criterion_results(criterion) if criterion else [],
        read_json(web_bench) if web_bench else None,
        read_json(engine_bench) if engine_bench else None,
    )
    print(f"wrote {out}")
    if readme is not None:
        try:
            update_readme(evaluation, readme, os.path.relpath(out, readme.parent))
        except ValueError as e:
            raise OptionError(str(e)) from None
        print(f"updated {readme}")


@app.command("inspect")
def inspect_command(
    clip: Annotated[Path, typer.Argument(help="A BVH file, or an AMC file with --asf.")],
    asf: Annotated[Optional[Path], typer.Option(help="The ASF skeleton of an AMC clip.")] = None,
    roles: Annotated[
        Optional[Path], typer.Option(help='TOML file overriding roles ([roles] knee_l = "LeftLeg").')
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    units: Annotated[
        Optional[str],
        typer.Option(help="The file's length unit (m, ft, cmu, in, cm, mm, or metres per unit) instead of the guess."),
    ] = None,
) -> None:
    """Joints, fps, frames, the steady segment, period, cycles, the cyclic verdict and the
    length unit (guessed from the legs)."""
    from ._native import parse_length_unit, read_asf_amc, read_bvh

    metres = None if units is None else parse_length_unit(units)
    motion = read_bvh(str(clip)) if asf is None else read_asf_amc(str(asf), str(clip))
    report = motion.inspect(None if roles is None else read_text_input(roles, "roles file"), str(roles))
    if units is not None:
        guessed = report["length_unit"]
        report["length_unit"] = {"name": units.strip(), "metres": metres, "leg": guessed and guessed["leg"]}
    if as_json:
        print(json.dumps(report, indent=2))
        return
    start, end = report["segment"]
    print(
        f"{clip}: {len(report['joints'])} joints, {report['frames']} frames at {report['fps']:.4g} fps "
        f"({report['duration']:.2f} s){', T-pose first frame dropped' if report['t_pose'] else ''}"
    )
    print("roles: " + ", ".join(f"{role}={joint}" for role, joint in report["roles"].items()))
    print(
        f"steady segment {start:.2f}-{end:.2f} s, period {report['period']:.3f} s, {report['cycles']} cycles, "
        f"periodicity {report['periodicity']:.2f}"
    )
    print(f"{'cyclic' if report['cyclic'] else 'not cyclic'}: {report['reason']}")
    print(f"travel carried by {report['travel_joint']}")
    unit = report["length_unit"]
    if unit is None:
        print("length unit: unknown (no known unit makes the legs an adult's): give it with --units")
    elif units is not None:
        print(f"length unit: {unit['name']} ({unit['metres']:g} m per unit), as given")
    else:
        print(
            f"length unit: {unit['name']} ({unit['metres']:g} m per unit), guessed from legs of "
            f"{unit['leg']:.4g} units ({unit['leg'] * unit['metres']:.2f} m)"
        )
    conflicts = report["side_conflicts"]
    if conflicts:
        moved = ", ".join(f"{joint} as {role}" for role, joint in conflicts.items())
        print(
            f"warning: the motion puts joints on the other side from their names ({moved}): "
            "the roles follow the motion (a --roles file overrides them)"
        )
    if report["in_place"]:
        print("warning: the clip has no travel (an in-place or treadmill capture): a take of it plays in place")


def refuse_overwrite(outputs: list[Optional[Path]], inputs: list[Optional[Path]]) -> None:
    """Refuses to write any output over an input file (or one output over another)."""
    seen: dict[Path, Path] = {}
    for path in inputs:
        if path is not None and path.exists():
            seen[path.resolve()] = path
    for path in outputs:
        if path is None:
            continue
        resolved = path.resolve()
        if resolved in seen:
            raise OptionError(f"refusing to write {path} over {seen[resolved]}")
        seen[resolved] = path


@app.command("fit")
def fit_command(
    clip: Annotated[
        Path, typer.Argument(help="A BVH file, an AMC file with --asf, or a folder of clips (every one fitted).")
    ],
    out: Annotated[
        Path, typer.Option("-o", "--out", help="Model file to write (JSON); for a folder, the folder of models.")
    ],
    harmonics: Annotated[str, typer.Option(help="Modes per channel: 1..8 or auto.")] = "auto",
    method: Annotated[str, typer.Option(help="Optimiser: vp (variable projection), ga, simplex or anneal.")] = "vp",
    paper: Annotated[bool, typer.Option("--paper", help="The paper's setting: 7 hinge joints, 2 modes.")] = False,
    report: Annotated[
        Optional[Path],
        typer.Option(help="Also write the fit report here (JSON); for a folder, the summary of every clip."),
    ] = None,
    asf: Annotated[Optional[Path], typer.Option(help="The ASF skeleton of an AMC clip.")] = None,
    roles: Annotated[Optional[Path], typer.Option(help="TOML file overriding roles.")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the ga, simplex and anneal optimisers.")] = 0,
    force: Annotated[
        bool, typer.Option("--force", help="For a folder: fit again clips whose model is newer than the clip.")
    ] = False,
    jobs: Annotated[
        Optional[int], typer.Option(help="For a folder: clips fitted at once (default: every core).", min=1)
    ] = None,
) -> None:
    """Fit controllers to a cyclic clip; write the model (and its report). Given a folder,
    fit every clip under it on all cores and print a summary (a clip that fails is
    reported and skipped; up-to-date models are kept unless --force)."""
    from .batch import FitSettings

    options = FitSettings(harmonics=harmonics, method=method, paper=paper, roles=roles, seed=seed)
    if clip.is_dir():
        if asf is not None:
            raise OptionError("--asf is for one AMC clip: in a folder each AMC clip's skeleton is the .asf beside it")
        fit_folder_command(clip, out, report, options, force, jobs)
        return
    from rich.progress import Progress

    from .fitting import fit, read_clip, save_model

    refuse_overwrite([out, report], [clip, asf, roles])
    check_outputs([out, report])
    motion = read_clip(clip, asf)
    console = Console(stderr=True)
    # Not on a terminal the bar would leave an empty line on stderr before an error's line.
    with Progress(transient=True, console=console, disable=not console.is_terminal) as bar:
        task = bar.add_task(f"fitting {clip.name} ({method})", total=None)
        try:
            model = fit(motion, **options, progress=lambda done, total: bar.update(task, completed=done, total=total))
        except CpgmotionError as exc:
            raise type(exc)(f"{clip}: {exc}") from None  # the same class: the kind stays
    model = model.with_source_file(clip.name)
    save_model(model, out, report)
    print(summarise_fit(model))
    print(f"wrote {out}" + (f" and {report}" if report is not None else ""))


def fit_folder_command(
    folder: Path, out: Path, report: Optional[Path], options: "FitSettings", force: bool, jobs: Optional[int]
) -> None:
    """``fit DIR -o OUTDIR``: every clip under DIR, one progress bar, the summary table."""
    import time

    from rich.progress import Progress

    from .batch import REFUSED, find_clips, fit_folder, write_summary
    from .fitting import METHODS

    if options["method"] not in METHODS:
        raise OptionError(f"unknown method '{options['method']}' (expected one of: {', '.join(METHODS)})")
    check_output_folder(out)
    check_outputs([report])
    clips = find_clips(folder, out)
    if not clips:
        raise OptionError(f"{folder}: no clips (.bvh, or .amc with its .asf) in this folder")
    console = Console(stderr=True)
    start = time.perf_counter()
    with Progress(transient=True, console=console, disable=not console.is_terminal) as bar:
        task = bar.add_task(f"fitting {len(clips)} clips of {folder}", total=len(clips))
        rows = fit_folder(clips, options, force, jobs, done=lambda row: bar.advance(task))
    wall = time.perf_counter() - start
    table = Table(title=f"{folder}: {len(clips)} clips in {wall:.1f} s")
    for column in ("clip", "verdict", "period s", "speed units/s", "hip deg", "knee deg", "time s"):
        table.add_column(column, justify="left" if column in ("clip", "verdict") else "right")

    def number(value: Optional[float], digits: int) -> str:
        return "-" if value is None else f"{value:.{digits}f}"

    for row in rows:
        # The clip column names the file already.
        reason = row.reason.split(": ", 1)[1] if row.reason.startswith(str(folder)) else row.reason
        verdict = row.verdict if row.verdict != REFUSED else f"refused: {reason}"
        table.add_row(
            row.clip,
            verdict,
            number(row.period, 3),
            number(row.speed, 2),
            number(row.hip_error, 3),
            number(row.knee_error, 3),
            f"{row.time:.2f}",
        )
    Console(width=200).print(table)
    counts = {v: sum(r.verdict == v for r in rows) for v in ("fitted", "skipped", "refused")}
    print(", ".join(f"{n} {v}" for v, n in counts.items()) + f"; models in {out}")
    if report is not None:
        write_summary(rows, report, wall)
        print(f"wrote {report}")


def summarise_fit(model: Model) -> str:
    """A few lines on a fitted model: period, time, hip and knee errors, the worst channels."""
    r = json.loads(model.report_json())
    lines = [
        f"period {r['period']:.4f} s (network {r['network_period']:.4f} s at stiffness {r['stiffness']:.3f}), "
        f"{len(r['channels'])} channels, harmonics {r['harmonics']}, method {r['method']}, "
        f"fit time {1e3 * (r['fit_time'] or 0):.1f} ms"
    ]
    view = model.view()
    for role in view["flexion_roles"]:
        c = view["main_channels"].get(role)
        if c is not None:
            ch = r["channels"][c]
            lines.append(
                f"  {role:7s} {ch['name']:18s} {ch['rms_error']:.3f} deg (Fourier {ch['fourier_rms_error']:.3f}, "
                f"variability {ch['variability']:.3f}, {ch['harmonics']} harmonics)"
            )
    return "\n".join(lines)


@app.command("synth")
def synth_command(
    model: Annotated[Path, typer.Argument(help="A fitted model (MODEL.json from cpgmotion fit).")],
    out: Annotated[Path, typer.Option("-o", "--out", help="The take: BVH, or glTF for .glb/.gltf.")],
    duration: Annotated[float, typer.Option(help="Length of the take, s.")] = 10.0,
    fps: Annotated[float, typer.Option(help="Frames per second of the take.")] = 60.0,
    speed: Annotated[Optional[float], typer.Option(help="Speed factor from t = 0 (0.5 to 2).")] = None,
    script: Annotated[Optional[Path], typer.Option(help="Control script (TOML, docs/control-script.md).")] = None,
    blend_with: Annotated[Optional[Path], typer.Option(help="Second model (same skeleton) to blend to.")] = None,
    seed: Annotated[int, typer.Option(help="Seed of the natural variation.")] = 0,
    heading: Annotated[
        Optional[float], typer.Option(help="World heading to turn to from t = 0, deg (from +Z toward +X).")
    ] = None,
    turn_rate: Annotated[Optional[float], typer.Option(help="Turn at this yaw rate from t = 0, deg/s.")] = None,
    path: Annotated[
        Optional[Path], typer.Option(help="Follow this path from t = 0 (CSV: x,z per line in the clip's units).")
    ] = None,
    loop_path: Annotated[bool, typer.Option("--loop-path", help="Join the path's last point to its first.")] = False,
    foot_lock: Annotated[
        bool, typer.Option("--foot-lock", help="Plant the feet while in contact (docs/planted-feet.md).")
    ] = False,
) -> None:
    """Play a model under a control script and write the take as BVH or glTF 2.0."""
    from .synth import synth

    given = [
        name for name, v in (("--heading", heading), ("--turn-rate", turn_rate), ("--path", path)) if v is not None
    ]
    if len(given) > 1:
        raise OptionError(f"give one of --heading, --turn-rate and --path, not {' and '.join(given)}")
    if loop_path and path is None:
        raise OptionError("--loop-path needs --path")
    refuse_overwrite([out], [model, script, blend_with, path])
    check_outputs([out])
    take = synth(
        model,
        out,
        duration,
        fps,
        speed,
        script,
        blend_with,
        seed,
        heading,
        turn_rate,
        path,
        loop_path,
        foot_lock,
    )
    print(take.describe())


@app.command("compare-optimisers")
def compare_command(
    clip: Annotated[Path, typer.Argument(help="A walking clip (BVH).")],
    out: Annotated[Optional[Path], typer.Option(help="Markdown file to write the table into.")] = None,
    seeds: Annotated[int, typer.Option(help="Runs per method and channel.")] = 20,
    harmonics: Annotated[int, typer.Option(help="Modes per channel (the paper's 2).")] = 2,
) -> None:
    """The paper's optimiser comparison on the hip and knee channels of a clip."""
    from ._native import FLEXION_ROLES, FitProblem
    from .fitting import read_clip
    from .optimisers import compare, comparison_markdown
    from .bench import provenance

    if not 1 <= seeds <= 1000:
        raise OptionError(f"invalid --seeds {number_text(seeds)} (expected 1 to 1000)")
    if not 1 <= harmonics <= 8:
        raise OptionError(f"invalid --harmonics {number_text(harmonics)} (expected 1 to 8)")
    refuse_overwrite([out], [clip])
    check_outputs([out])
    problem = FitProblem(read_clip(clip))
    channels = [c for c in (problem.role_channel(r) for r in FLEXION_ROLES) if c is not None]
    text = comparison_markdown(compare(problem, channels, harmonics, seeds), clip.name, seeds, harmonics, provenance())
    if out is None:
        print(text, end="")
    else:
        with atomic_write(out) as fh:
            fh.write(text)
        print(f"wrote {out}")


@app.command("view")
def view_command(
    files: Annotated[
        Optional[list[Path]],
        typer.Argument(
            metavar="MODEL.json|CLIP.bvh [BLEND]",
            help="A clip or model to open first (default: the embedded walk); a second one to blend with.",
        ),
    ] = None,
    port: Annotated[int, typer.Option(help="Port on 127.0.0.1 (0 picks a free one).")] = 0,
    no_open: Annotated[bool, typer.Option("--no-open", help="Print the URL only; do not open a browser.")] = False,
) -> None:
    """Serve the browser viewer (web/dist, built by `make web`) and the files named, until Ctrl-C."""
    from .view import serve

    files = files or []
    if len(files) > 2:
        raise OptionError(f"view takes at most two files (a clip or model, and one to blend with), got {len(files)}")
    # The viewer writes no file: SIGTERM and SIGHUP end it as they end any server.
    for signum in (signal.SIGTERM, signal.SIGHUP):
        signal.signal(signum, signal.SIG_DFL)
    serve(files, port, open_browser=not no_open)


@app.command("demo")
def demo_command(
    out: Annotated[Path, typer.Option(help="Folder for the outputs.")] = Path("out"),
) -> None:
    """The main job on the embedded walk: inspect, fit and steer it; writes the model, its
    report, figures 2, 3 and 5, a controlled take and a summary."""
    from .demo import run_demo

    check_output_folder(out)
    demo = run_demo(out)
    print(demo.summary, end="")
    for path in demo.paths:
        print(f"wrote {path}")


def main() -> None:
    """Entry point of the ``cpgmotion`` script."""
    stop_on_signals()
    try:
        app()
    except (CpgmotionError, OptionError, OSError, MissingExtra) as exc:
        print(f"error: {exc}", file=sys.stderr)
        sys.exit(2)
    except Stopped as exc:
        print(f"error: stopped by {exc} (temporary files removed)", file=sys.stderr)
        sys.exit(128 + exc.signum)


if __name__ == "__main__":
    main()
