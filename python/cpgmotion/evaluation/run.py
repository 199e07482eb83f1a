"""Runs the evaluation: the headline comparison on the walks and the open question on
every clip. Returns plain results; :mod:`.report` writes them out."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np

from .._native import CpgmotionError, Motion
from ..baselines import Timeline
from ..metrics.feet import FootMetrics
from . import experiments as ex
from .clips import CYCLIC, MOCAP, NON_CYCLIC, WALKS, Clip
from .methods import Fitted, fit_cpgmotion, fit_dmp, fit_fourier, fit_naive, refused

#: Parameters per channel at which the methods' fit errors are compared (2N + 1 for
#: cpgmotion's N modes and Fourier's N harmonics, N + 1 for a DMP's N basis functions).
PARAMETER_COUNTS = (3, 5, 9, 17)
#: The baselines' sizes in the control experiments: 17 parameters per channel, the most
#: cpgmotion's auto harmonics use.
DMP_BASIS, FOURIER_HARMONICS = 16, 8
#: Characters stepped together for cpgmotion's batch frame cost.
BATCH = 1000


@dataclass
class ClipHeadline:
    """One walk's figures, per method name."""

    clip: str
    fit_error: dict[str, dict[int, tuple[float, float]]] = field(default_factory=dict)
    speed: dict[str, ex.Smoothness] = field(default_factory=dict)
    amplitude: dict[str, ex.Smoothness] = field(default_factory=dict)
    push: dict[str, ex.PushRecovery | None] = field(default_factory=dict)
    frame_seconds: dict[str, float] = field(default_factory=dict)
    fit_seconds: dict[str, float] = field(default_factory=dict)
    skate: dict[str, float] = field(default_factory=dict)
    feet: dict[str, FootMetrics] = field(default_factory=dict)
    joints: int = 0
    auto_parameters: float = math.nan
    auto_error: tuple[float, float] = (math.nan, math.nan)


@dataclass
class ClipAnswer:
    """One clip's row of the open question."""

    clip: Clip
    verdict: str
    period: float = math.nan
    error: tuple[float, float] = (math.nan, math.nan)
    controls: dict[str, ex.Control] = field(default_factory=dict)


def _baselines(fitted_cpg: Fitted) -> tuple[np.ndarray, float]:
    assert isinstance(fitted_cpg.played, ex.CpgPlayed)
    model = fitted_cpg.played.model
    return np.asarray(model.mean_cycles), model.period


def headline_clip(clip: Clip, mocap: Path, log: Callable[[str], None]) -> ClipHeadline:
    """Every headline figure on one walk."""
    motion = clip.load(mocap)
    out = ClipHeadline(clip.name)
    cpg = fit_cpgmotion(motion)
    model = cpg.played.model  # type: ignore[attr-defined]
    channels = ex.Channels.of(model)
    cycle, period = _baselines(cpg)
    out.joints = len(motion.joint_names)
    out.auto_parameters = cpg.parameters_per_channel
    out.auto_error = ex.fit_errors(cpg, model, channels)
    for p in PARAMETER_COUNTS:
        n = (p - 1) // 2
        for fitted in (fit_cpgmotion(motion, str(n)), fit_fourier(cycle, period, n), fit_dmp(cycle, period, p - 1)):
            family = fitted.method.split(" ")[0]
            out.fit_error.setdefault(family, {})[p] = ex.fit_errors(fitted, model, channels)
    methods = [
        cpg,
        fit_dmp(cycle, period, DMP_BASIS),
        fit_fourier(cycle, period, FOURIER_HARMONICS),
        fit_naive(cycle, period),
    ]
    for m in methods:
        log(f"  {clip.name}: {m.method}")
        out.speed[m.method] = ex.speed_change(m, channels)
        out.amplitude[m.method] = ex.amplitude_change(m, channels)
        try:
            out.push[m.method] = ex.push_recovery(m, channels)
        except CpgmotionError:
            out.push[m.method] = None  # no state to push
        out.frame_seconds[m.method] = ex.frame_cost(m, 1)
        out.fit_seconds[m.method] = m.fit_seconds
    out.frame_seconds[f"cpgmotion ({BATCH} characters)"] = ex.frame_cost(cpg, BATCH)
    out.skate = ex.foot_speeds(motion, model)
    out.feet = ex.foot_figures(motion, model)
    return out


def answer_clip(clip: Clip, mocap: Path) -> ClipAnswer:
    """Fit error, period and whether the controls keep one clip stable and smooth."""
    try:
        motion: Motion = clip.load(mocap)
        cpg = fit_cpgmotion(motion)
    except CpgmotionError as e:
        return ClipAnswer(clip, f"refused: {refused(e)}")
    model = cpg.played.model  # type: ignore[attr-defined]
    channels = ex.Channels.of(model)
    answer = ClipAnswer(clip, "fitted", model.period, ex.fit_errors(cpg, model, channels))
    checks = {
        "speed 1.5": (Timeline(speed=[(ex.CHANGE, 1.5)]), 1.5),
        "speed 0.7": (Timeline(speed=[(ex.CHANGE, 0.7)]), 0.7),
        "tonic x1.2": (Timeline(amplitude=[(ex.CHANGE, ex.AMPLITUDE_UP)]), 1.0),
    }
    for name, (timeline, speed) in checks.items():
        answer.controls[name] = ex.control_check(cpg, channels, timeline, speed)
    return answer


@dataclass
class Evaluation:
    headline: list[ClipHeadline]
    answers: list[ClipAnswer]


def evaluate(
    mocap: Path = MOCAP,
    log: Callable[[str], None] = lambda _: None,
    walks: tuple[Clip, ...] = WALKS,
    clips: tuple[Clip, ...] = CYCLIC + NON_CYCLIC,
) -> Evaluation:
    """The whole evaluation (a few minutes)."""
    if not mocap.is_dir():
        raise CpgmotionError(f"{mocap}: the shared motion-capture folder is missing (expected ../shared/mocap)")
    headline = []
    for clip in walks:
        log(f"headline: {clip.name}")
        headline.append(headline_clip(clip, mocap, log))
    answers = []
    for clip in clips:
        log(f"open question: {clip.name}")
        answers.append(answer_clip(clip, mocap))
    return Evaluation(headline, answers)
