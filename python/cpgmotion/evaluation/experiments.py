"""The experiments of the evaluation, each on one clip and one or more fitted methods.

Every control change is sudden (one frame) and happens at :data:`CHANGE` s, after the
motion has played steadily from its start; runs last :data:`DURATION` s at :data:`FPS`.
Jerk is measured on the hip and knee flexion channels (the joints every method is asked
to reproduce, and where the paper shows its figures) and, separately, on every joint
channel.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError, Model, Motion, Player, measure_oscillation, synth_take
from ..baselines import NaivePlayback, Push, Timeline
from ..metrics import SuddenChange, angular_jerk, foot_skate, recovery, rms_error, sudden_change
from ..metrics.feet import FootMetrics, guessed_unit, motion_foot_metrics
from ..metrics.timing import median_seconds, time_per_character_frame
from .methods import CpgPlayed, Fitted

FloatArray = npt.NDArray[np.float64]

#: When the change happens, s; how long a run lasts, s; frames per second.
CHANGE, DURATION, FPS = 8.0, 20.0, 60.0
#: The sudden changes compared.
SPEED_UP, AMPLITUDE_UP = 1.5, 1.2
#: The push: half the amplitude on the first flexion role's channel (the left hip).
PUSH_SIZE = 0.5
#: Share of a take's frames in which a foot counts as planted: its lowest.
CONTACT_SHARE = 0.3


@dataclass(frozen=True)
class Channels:
    """Which output columns the measures use, for one clip (its cpgmotion model's)."""

    flexion: list[int]
    joints: list[int]
    unit_factors: FloatArray

    @staticmethod
    def of(model: Model) -> "Channels":
        """From the core's model view: the main channels of its flexion roles found (in
        their order), the channels in degrees, and every channel's unit factor."""
        view = model.view()
        main = view["main_channels"]
        flexion = [main[r] for r in view["flexion_roles"] if r in main]
        joints = [i for i, c in enumerate(view["channels"]) if c["unit"] == "deg"]
        return Channels(flexion, joints, np.array([c["factor"] for c in view["channels"]]))


def fit_errors(fitted: Fitted, model: Model, channels: Channels) -> tuple[float, float]:
    """RMS error (deg) of a method's steady cycle against the clip's mean cycle: over the
    hip and knee flexion channels, and over every joint channel."""
    target = np.asarray(model.mean_cycles)
    samples = target.shape[0]
    if isinstance(fitted.played, CpgPlayed):
        output = np.asarray(fitted.played.model.cycle_outputs())
    else:
        output = np.asarray(fitted.played.reproduce(samples))  # type: ignore[attr-defined]
    errors = rms_error(output, target, channels.unit_factors)
    rms = lambda cols: float(np.sqrt(np.mean(np.square(errors[cols]))))  # noqa: E731
    return rms(channels.flexion), rms(channels.joints)


@dataclass(frozen=True)
class Smoothness:
    """A sudden change's jerk on the flexion channels and on every joint channel, and
    the flexion channels' largest |jerk| per frame (rad/s^3, shape (frames - 4,), row j
    at frame j + 2)."""

    flexion: SuddenChange
    joints: SuddenChange
    trace: FloatArray


def sudden(fitted: Fitted, timeline: Timeline, channels: Channels, period_after: float) -> Smoothness:
    """Plays ``timeline`` (one sudden change at :data:`CHANGE`) and measures its jerk."""
    out = fitted.played.play(timeline, DURATION, FPS)
    measure = lambda cols: sudden_change(out[:, cols], FPS, CHANGE, fitted.period, period_after)  # noqa: E731
    trace = np.abs(angular_jerk(out[:, channels.flexion], FPS)).max(axis=1)
    return Smoothness(measure(channels.flexion), measure(channels.joints), trace)


def speed_change(fitted: Fitted, channels: Channels) -> Smoothness:
    return sudden(fitted, Timeline(speed=[(CHANGE, SPEED_UP)]), channels, fitted.period / SPEED_UP)


def amplitude_change(fitted: Fitted, channels: Channels) -> Smoothness:
    return sudden(fitted, Timeline(amplitude=[(CHANGE, AMPLITUDE_UP)]), channels, fitted.period)


@dataclass(frozen=True)
class PushRecovery:
    """After the push: cycles until every flexion channel stays within 5% of its orbit
    (``inf`` if not within the run), the largest deviation (multiples of the amplitude),
    and the distance per cycle after the push, shape (cycles,)."""

    cycles: float
    peak: float
    per_cycle: FloatArray


def push_recovery(fitted: Fitted, channels: Channels, duration: float = 40.0) -> PushRecovery:
    """Half the amplitude on the left hip's flexion channel at :data:`CHANGE` s, against
    the same run unpushed (the metric's orbit reference)."""
    hip = channels.flexion[0]
    calm = fitted.played.play(Timeline(), duration, FPS)[:, channels.flexion]
    pushed = fitted.played.play(Timeline(pushes=[Push(CHANGE, hip, PUSH_SIZE)]), duration, FPS)[:, channels.flexion]
    r = recovery(pushed, calm, FPS, fitted.period, CHANGE)
    length = round(fitted.period * FPS)
    whole = len(r.deviation) // length
    per_cycle = r.deviation[: whole * length].reshape(whole, length).max(axis=1)
    return PushRecovery(r.cycles, r.peak, per_cycle)


@dataclass(frozen=True)
class Control:
    """Whether a control keeps the motion stable (periodic at the expected period within
    2%, flexion amplitude within ``[0.5, 2]`` of the steady one) and smooth (peak flexion
    jerk at most twice the steady state's, no jump larger than 1.5x the steady
    frame-to-frame change)."""

    stable: bool
    smooth: bool
    period_ratio: float
    jerk_ratio: float
    refused: str | None = None


def control_check(fitted: Fitted, channels: Channels, timeline: Timeline, speed: float) -> Control:
    """Plays ``timeline`` (one sudden change to ``speed`` or the amplitude at
    :data:`CHANGE`); a control the model refuses (a speed beyond the range its network
    oscillates over) is neither stable nor smooth, with the refusal."""
    try:
        out = fitted.played.play(timeline, DURATION, FPS)
    except CpgmotionError as e:
        return Control(False, False, math.nan, math.nan, str(e).splitlines()[0])
    main = out[:, channels.flexion[0] if channels.flexion else channels.joints[0]]
    before, after = main[: round(CHANGE * FPS)], main[round((CHANGE + 4 * fitted.period / speed) * FPS) :]
    a, b = measure_oscillation(before, 1 / FPS), measure_oscillation(after, 1 / FPS)
    cols = channels.flexion or channels.joints
    s = sudden_change(out[:, cols], FPS, CHANGE, fitted.period, fitted.period / speed)
    if a is None or b is None or not np.all(np.isfinite(out)):
        return Control(False, False, math.nan, s.ratio)
    period_ratio = a[0] / b[0]
    stable = abs(period_ratio * speed - 1) < 0.02 and 0.5 <= b[1] / a[1] <= 2
    smooth = s.ratio <= 2 and s.jump <= 1.5 * s.steady_jump
    return Control(stable, smooth, period_ratio, s.ratio)


def foot_speeds(motion: Motion, model: Model) -> dict[str, float]:
    """Mean horizontal foot speed while planted, units/s, both feet averaged, for the
    capture, a cpgmotion take at speed 1 and at 1.5, and naive playback of the capture at
    1.5 (its frames resampled by :class:`~cpgmotion.baselines.NaivePlayback`, linearly:
    a periodic cubic through a capture's Euler channels overshoots at their glitches and
    wraps, and posed by the core's forward kinematics). A foot counts as planted in the :data:`CONTACT_SHARE`
    of a take's frames where it is lowest: the same share for every take, so their slides
    compare (a generated take's ground can sit a little off the capture's, and
    heel-to-toe roll makes fixed height or vertical-speed gates select very different
    frames in different takes)."""
    roles = dict(motion.roles())
    feet = [roles[r] for r in ("toe_l", "toe_r") if r in roles] or [roles[r] for r in ("ankle_l", "ankle_r")]
    names = motion.joint_names
    first, last = motion.analyse()["frames"]  # without a T-pose first frame
    fps = motion.fps

    def skate(positions: FloatArray) -> float:
        found = []
        for f in feet:
            p = positions[:, names.index(f)]
            low = float(np.percentile(p[:, 1], 100 * CONTACT_SHARE) - p[:, 1].min())
            found.append(foot_skate(p, fps, 1, height_tolerance=low, vertical_speed_tolerance=math.inf))
        return float(np.mean([s.mean_speed for s in found]))

    capture = motion.slice(first, last)
    out = {"capture": skate(np.asarray(capture.world_positions()))}
    # One pass through the capture at 1.5x, ending before the loop's seam.
    naive = NaivePlayback.from_clip(capture.values, fps, "linear")
    duration = (capture.frames - 1) / fps / SPEED_UP
    resampled = naive.play(Timeline(speed=[(0.0, SPEED_UP)]), duration, fps)
    out["naive playback 1.5x"] = skate(np.asarray(capture.with_values(resampled).world_positions()))
    for label, speed in (("cpgmotion", 1.0), ("cpgmotion 1.5x", SPEED_UP)):
        take = synth_take(model, duration=12.0, fps=fps, speed=speed)
        out[label] = skate(np.asarray(take.world_positions()))
    return out


def foot_figures(motion: Motion, model: Model, unit: float | None = None) -> dict[str, FootMetrics]:
    """The published foot metrics (docs/foot-metrics.md) of the capture and of 12 s
    cpgmotion takes at speed 1 and 1.5, lengths ``unit`` m per file unit (None: the
    unit guessed from the capture's legs)."""
    unit = guessed_unit(motion, "capture") if unit is None else unit
    out = {"capture": motion_foot_metrics(motion, unit)}
    for label, speed in (("cpgmotion", 1.0), ("cpgmotion 1.5x", SPEED_UP)):
        out[label] = motion_foot_metrics(synth_take(model, duration=12.0, fps=FPS, speed=speed), unit)
    return out


def frame_cost(fitted: Fitted, characters: int) -> float:
    """Seconds per character-frame at 60 fps: the core's player stepping ``characters``
    together (cpgmotion), or the baseline's own play of a 10 s run divided by its frames
    (one character; Python and numpy)."""
    if isinstance(fitted.played, CpgPlayed):
        player = Player(fitted.played.model, n_characters=characters)
        return time_per_character_frame(lambda: player.advance(1 / 60), characters, frames=300, repeats=3)
    seconds = median_seconds(lambda: fitted.played.play(Timeline(), 10.0, 60.0), repeats=3)
    return seconds / 600
