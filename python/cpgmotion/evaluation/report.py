"""docs/benchmarks.md from an :class:`~.run.Evaluation`: the headline table (medians over
the walks), the detail tables, the open question, and the PNG figures beside it."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Callable, Iterable, Sequence

import numpy as np

from ..bench import provenance
from ..files import atomic_write, read_text_input
from . import experiments as ex
from . import plots
from .measured import CriterionResult
from .run import BATCH, DMP_BASIS, FOURIER_HARMONICS, PARAMETER_COUNTS, ClipHeadline, Evaluation

#: The paper's own figures (its section 3.3): the GA fit and the generation cost.
PAPER_FIT = "200 to 400 s per joint (GA, Pentium III 650 MHz)"
PAPER_FRAME = "several us per joint"


def _median(values: Iterable[float]) -> float:
    v = [x for x in values if not math.isnan(x)]
    return float(np.median(v)) if v else math.nan


def _num(x: float, digits: int = 2) -> str:
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "not within the run"
    return f"{x:,.{digits}f}"


def _time(seconds: float) -> str:
    if seconds >= 1:
        return f"{seconds:.2f} s"
    if seconds >= 1e-3:
        return f"{seconds * 1e3:.1f} ms"
    return f"{seconds * 1e6:.2f} us"


def _table(header: list[str], rows: list[list[str]]) -> list[str]:
    return ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)] + ["| " + " | ".join(r) + " |" for r in rows]


def _over(headline: list[ClipHeadline], pick: Callable[[ClipHeadline], float]) -> float:
    return _median(pick(h) for h in headline)


def headline_table(headline: list[ClipHeadline]) -> list[str]:
    methods = list(headline[0].speed)
    p = PARAMETER_COUNTS[-1]
    rows = []
    for m in methods:
        family = m.split(" ")[0]
        if family in headline[0].fit_error:
            error = _num(_over(headline, lambda h: h.fit_error[family][p][0]))
        else:  # the mean cycle itself
            error = "0 (plays the mean cycle: 100 samples/channel)"
        push = [h.push[m] for h in headline]
        recovery = "n/a (no state)" if push[0] is None else _num(_median(r.cycles for r in push if r), 1)
        rows.append(
            [
                m,
                error,
                _num(_over(headline, lambda h: h.speed[m].flexion.ratio)),
                _num(_over(headline, lambda h: h.speed[m].flexion.transition), 0),
                _num(_over(headline, lambda h: h.amplitude[m].flexion.ratio)),
                recovery,
                _time(_over(headline, lambda h: h.frame_seconds[m])),
                _time(_over(headline, lambda h: h.fit_seconds[m])),
            ]
        )
    rows.append(
        [
            "the paper (Kuriyama et al.)",
            "not reported (figure 3 only)",
            "not measured",
            "not measured",
            "not measured",
            "not measured",
            PAPER_FRAME,
            PAPER_FIT,
        ]
    )
    header = [
        f"method ({len(headline)} walks, medians)",
        f"fit error at {p} parameters/channel, hip+knee (deg)",
        f"jerk ratio, speed 1 -> {ex.SPEED_UP:g}",
        "peak jerk in the transition (rad/s^3)",
        f"jerk ratio, amplitude x{ex.AMPLITUDE_UP:g}",
        "cycles to within 5% after the push",
        "time per character-frame",
        "fit time",
    ]
    return _table(header, rows)


def fit_error_section(headline: list[ClipHeadline]) -> list[str]:
    rows = []
    for p in PARAMETER_COUNTS:
        row = [str(p)]
        for family in ("cpgmotion", "Fourier", "DMP"):
            row.append(
                f"{_num(_over(headline, lambda h: h.fit_error[family][p][0]))} / "
                f"{_num(_over(headline, lambda h: h.fit_error[family][p][1]))}"
            )
        rows.append(row)
    auto = (
        f"cpgmotion's `auto` harmonics use {_num(_over(headline, lambda h: h.auto_parameters), 1)} parameters "
        f"per moving channel (median) for {_num(_over(headline, lambda h: h.auto_error[0]))} / "
        f"{_num(_over(headline, lambda h: h.auto_error[1]))} deg."
    )
    header = [
        "parameters per channel",
        "cpgmotion (N modes: 2N+1)",
        "Fourier (N harmonics: 2N+1)",
        "DMP (N basis functions: N+1)",
    ]
    return (
        [
            "RMS error against the clip's mean cycle, deg: hip and knee flexion / every joint channel "
            f"(medians over {len(headline)} walks).",
            "",
        ]
        + _table(header, rows)
        + ["", auto, "", "![fit error](benchmarks/fit_error.png)"]
    )


def smoothness_section(headline: list[ClipHeadline]) -> list[str]:
    out = []
    for label, pick in (
        (f"Speed 1 -> {ex.SPEED_UP:g} in one frame", lambda h: h.speed),
        (f"Amplitude x{ex.AMPLITUDE_UP:g} in one frame", lambda h: h.amplitude),
    ):
        rows = []
        for m in headline[0].speed:
            f = lambda key: _over(headline, lambda h: getattr(pick(h)[m].flexion, key))  # noqa: E731
            rows.append(
                [
                    m,
                    _num(f("before"), 0),
                    _num(f("transition"), 0),
                    _num(f("settled"), 0),
                    _num(f("ratio")),
                    _num(np.degrees(f("jump"))),
                    _num(np.degrees(f("steady_jump"))),
                    _num(_over(headline, lambda h: pick(h)[m].joints.ratio)),
                ]
            )
        header = [
            "method",
            "before",
            "transition (2 cycles)",
            "settled",
            "ratio",
            "jump at the change (deg)",
            "steady frame-to-frame (deg)",
            "ratio, every joint",
        ]
        out += [f"**{label}** (hip and knee flexion, peak |jerk| rad/s^3, medians):", ""] + _table(header, rows) + [""]
    return out + ["![jerk around the speed change](benchmarks/jerk.png)"]


def recovery_section(headline: list[ClipHeadline]) -> list[str]:
    rows = []
    for m in headline[0].push:
        runs = [h.push[m] for h in headline]
        if runs[0] is None:
            rows.append([m, "refused: no state to push", "", ""])
            continue
        per_cycle = [r.per_cycle for r in runs if r is not None]
        at = lambda k: _num(100 * _median(c[k - 1] for c in per_cycle if len(c) >= k), 1)  # noqa: E731
        rows.append(
            [
                m,
                _num(_median(r.cycles for r in runs if r), 1),
                _num(_median(r.peak for r in runs if r)),
                " / ".join(at(k) for k in (1, 2, 3, 6, 12)),
            ]
        )
    header = ["method", "cycles to within 5%", "peak (x amplitude)", "distance at cycle 1 / 2 / 3 / 6 / 12 (%)"]
    return (
        [
            f"A push of {ex.PUSH_SIZE:g} x amplitude on the left hip's flexion at {ex.CHANGE:g} s; the distance "
            "is the worst hip or knee flexion channel's, in its (value, velocity / omega) plane, to the orbit the "
            "unpushed run traces (medians over the walks).",
            "",
        ]
        + _table(header, rows)
        + ["", "![recovery](benchmarks/recovery.png)"]
    )


def skate_section(headline: list[ClipHeadline]) -> list[str]:
    keys = list(headline[0].skate)
    rows = [[h.clip] + [_num(h.skate[k]) for k in keys] for h in headline]
    return [
        "Mean horizontal toe speed while planted (the 30% of frames where each toe is lowest), file units/s; "
        "forward speed is about 15 to 20 units/s. Fourier playback and the DMP model joint angles only (no "
        "root motion of their own), so they have no feet to measure.",
        "",
    ] + _table(["clip"] + keys, rows)


def feet_section(headline: list[ClipHeadline]) -> list[str]:
    rows = [
        [h.clip, k, _num(m.sliding), _num(m.skating, 3), _num(m.pfc), _num(m.penetration, 3)]
        for h in headline
        for k, m in h.feet.items()
    ]
    return [
        "By their published definitions ([foot-metrics.md](foot-metrics.md)), in metres (0.056444 per CMU unit): "
        "weighted foot sliding, mm per 30 fps frame; skating ratio, share of 20 fps steps; physical foot contact "
        "(x 10,000); foot penetration, share of frames. Takes last 12 s.",
        "",
    ] + _table(["clip", "motion", "sliding", "skating", "PFC", "penetration"], rows)


def cost_section(headline: list[ClipHeadline]) -> list[str]:
    rows = [[m, _time(_over(headline, lambda h: h.frame_seconds[m]))] for m in headline[0].frame_seconds]
    rows += [[f"fit: {m}", _time(_over(headline, lambda h: h.fit_seconds[m]))] for m in headline[0].fit_seconds]
    return [
        "cpgmotion is the core's player through the Python binding (one character, and "
        f"{BATCH} stepped together, per character); the baselines are this package's numpy implementations "
        "(one character, 10 s at 60 fps, divided by its frames). Fit times: the whole clip for cpgmotion "
        "(analysis, calibration, every channel); from the mean cycle for the baselines.",
        "",
    ] + _table(["what", "time"], rows)


def open_question_section(evaluation: Evaluation) -> list[str]:
    rows = []
    for a in evaluation.answers:
        if a.verdict != "fitted":
            rows.append([a.clip.kind, a.clip.name, a.verdict, "", "", "", "", ""])
            continue
        cells = []
        for name in ("speed 1.5", "speed 0.7", "tonic x1.2"):
            c = a.controls[name]
            if c.refused:
                cells.append(f"refused: {c.refused}")
                continue
            cells.append(
                f"{'stable' if c.stable else 'UNSTABLE'}, {'smooth' if c.smooth else 'NOT SMOOTH'} "
                f"({_num(c.jerk_ratio)})"
            )
        rows.append(
            [a.clip.kind, a.clip.name, "fitted", _num(a.period, 3), f"{_num(a.error[0])} / {_num(a.error[1])}"] + cells
        )
    header = [
        "motion",
        "clip",
        "verdict",
        "period (s)",
        "fit error hip+knee / all joints (deg)",
        "speed 1.5 (jerk ratio)",
        "speed 0.7",
        "tonic x1.2",
    ]
    return (
        [
            "Every clip in ../shared/mocap, fitted with `auto` harmonics. Stable: still periodic at the "
            "expected period (within 2%), main flexion amplitude within 0.5x to 2x; smooth: peak flexion jerk "
            "within 2x of the steady state and no jump beyond 1.5x the steady frame-to-frame change.",
            "",
        ]
        + _table(header, rows)
        + ["", "![open question](benchmarks/open_question.png)"]
    )


def native_and_browser_section(criterion: list[CriterionResult], web: dict | None, engine: dict | None) -> list[str]:
    """Criterion's medians (the Rust core, natively, one core), the browser bench and the
    engine bench, as `make bench` ran them; a bench that did not run says so."""
    out = []
    if criterion:
        rows = [[c.name, _time(c.median), f"{_time(c.low)} to {_time(c.high)}"] for c in criterion]
        out += (
            ["Criterion (`cargo bench -p cpgmotion-core`), median time per iteration with its 95% interval:", ""]
            + _table(["benchmark", "median", "95% interval"], rows)
            + [""]
        )
    else:
        out += ["Criterion did not run (no estimates found).", ""]
    if web:
        w, n = web["wasm"], web["native"]
        rows = [
            ["wasm in headless Chromium", _num(w["ms_per_frame"], 3), _num(w["us_per_character_frame"])],
            ["native (Python binding)", _num(n["ms_per_frame"], 3), _num(n["us_per_character_frame"])],
        ]
        out += (
            [
                f"The viewer's core: {web['characters']} characters stepped at 1/60 s with every pose read, "
                f"{web['frames']} frames ({web['browser']}); the bar is under {web['target_ms_per_frame']} ms "
                f"per frame: {'met' if web['met'] else 'NOT met'}; wasm takes {web['wasm_over_native']:.2f}x the "
                "native time.",
                "",
            ]
            + _table(["core", "ms per frame", "us per character-frame"], rows)
            + [""]
        )
    else:
        out += ["The browser bench did not run.", ""]
    if engine:
        out += [
            f"The engine (`cpgmotion bench`): {engine['ns_per_controller_step_single']:.1f} ns per controller-step "
            f"for one character, {engine['ns_per_controller_step_batch']:.1f} ns in a batch of "
            f"{engine['n_characters']}; the embedded walk fits in {engine['fit_ms_auto']:.0f} ms "
            f"({engine['fit_ms_paper']:.0f} ms in the paper's setting)."
        ]
        if "fit_folder_serial_s" in engine:
            out += [
                "",
                f"`cpgmotion fit` on the folder ../shared/mocap ({engine['fit_folder_clips']} clips, "
                f"{engine['fit_folder_fitted']} fitted): {engine['fit_folder_serial_s']:.2f} s on one core, "
                f"{engine['fit_folder_parallel_s']:.2f} s on {engine['fit_folder_jobs']}, "
                f"{engine['fit_folder_speedup']:.2f} times faster.",
            ]
    return out


#: The README's headline section lies between these lines; :func:`update_readme` rewrites it.
README_START, README_END = "<!-- benchmarks:headline:start -->", "<!-- benchmarks:headline:end -->"


def update_readme(evaluation: Evaluation, readme: Path, report_link: str) -> None:
    """Replaces the README's headline table (between :data:`README_START` and
    :data:`README_END`) by this evaluation's, with its provenance and a link to the rest."""
    text = read_text_input(readme, "README")
    if README_START not in text or README_END not in text:
        raise ValueError(f"{readme}: no {README_START} ... {README_END} section to update")
    head, rest = text.split(README_START, 1)
    _, tail = rest.split(README_END, 1)
    body = [
        README_START,
        provenance() + f" All the tables and figures: [{report_link}]({report_link}).",
        "",
        *headline_table(evaluation.headline),
        README_END,
    ]
    with atomic_write(readme) as fh:
        fh.write(head + "\n".join(body) + tail)


def write(
    evaluation: Evaluation,
    out: Path,
    criterion: Sequence[CriterionResult] = (),
    web: dict | None = None,
    engine: dict | None = None,
) -> None:
    """Writes ``out`` (markdown) and its figures into ``out``'s sibling folder
    ``benchmarks/``, with the other benches' results when given."""
    figures = out.parent / "benchmarks"
    figures.mkdir(parents=True, exist_ok=True)
    h = evaluation.headline
    plots.fit_error(h, figures / "fit_error.png")
    plots.jerk(h[0], figures / "jerk.png")
    plots.recovery(h[0], figures / "recovery.png")
    plots.open_question(evaluation.answers, figures / "open_question.png")
    lines = [
        "# Benchmarks",
        "",
        "Regenerated by `make bench` (`cpgmotion evaluate --out docs/benchmarks.md`); every number on this page "
        "comes from that run.",
        "",
        provenance(),
        "",
        "## Headline: cpgmotion against the paper and the baselines",
        "",
        f"The same walks, the same mean cycles, the same sudden changes at {ex.CHANGE:g} s (a run of "
        f"{ex.DURATION:g} s at {ex.FPS:g} fps). The baselines have 17 parameters per channel (DMP with "
        f"{DMP_BASIS} basis functions, Fourier with {FOURIER_HARMONICS} harmonics), cpgmotion its `auto` harmonics "
        "(at most 17). Jerk ratio: peak jerk over the two cycles after the change against the steady state's "
        "(before or after, the larger), the bar the player's tests hold it to (at most 2). "
        "cpgmotion's time per character-frame covers "
        f"all {h[0].joints} joints: {_time(_over(h, lambda c: c.frame_seconds['cpgmotion'] / c.joints))} per joint, "
        "against the paper's several us per joint.",
        "",
        *headline_table(h),
        "",
        "## Fit error against the number of parameters",
        "",
        *fit_error_section(h),
        "",
        "## Smoothness under sudden changes",
        "",
        *smoothness_section(h),
        "",
        "## Recovery after a push",
        "",
        *recovery_section(h),
        "",
        "## Foot skate",
        "",
        *skate_section(h),
        "",
        "## Foot metrics",
        "",
        *feet_section(h),
        "",
        "## Time per frame and fit time",
        "",
        *cost_section(h),
        "",
        "## The Rust core, the browser and the engine",
        "",
        *native_and_browser_section(list(criterion), web, engine),
        "",
        "## The open question: does the conversion suit other cyclic motions?",
        "",
        *open_question_section(evaluation),
        "",
        "## How it is measured",
        "",
        "- Methods: `python/cpgmotion/evaluation/methods.py`; baselines: `python/cpgmotion/baselines/` "
        "(rhythmic DMP after Ijspeert et al. 2013, Fourier playback with a phase variable, naive playback of the "
        "mean cycle at the playback rate); metrics: `python/cpgmotion/metrics/` (jerk by the central five-point "
        "stencil; recovery against the unpushed run's orbit).",
        "- cpgmotion's amplitude change scales every tonic (the network's homogeneity scales every controller's "
        "amplitude; the conversions then reshape the motion, as in the paper's figure 5); the baselines scale "
        "their output about its mean.",
        "- Naive playback and Fourier playback have no state, so a push cannot act on them.",
        "",
    ]
    with atomic_write(out) as fh:
        fh.write("\n".join(lines))
