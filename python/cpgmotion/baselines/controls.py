"""The control timeline every baseline plays under, and the frame clock they share.

A :class:`Timeline` lists sudden changes (each takes effect at once, from its time on):
speed factors, amplitude factors, and pushes. Speed and amplitude start at 1. Baselines
turn a timeline into output signals of shape (frames, channels) sampled at ``k / fps``
s, ``k = 0 .. round(duration * fps) - 1`` (the frame count of ``synth_take``), so the
metrics can compare them with the player's takes.

Bad input raises :class:`~cpgmotion.CpgmotionError` (a ``ValueError``) with a one-line
message naming the entry.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError

FloatArray = npt.NDArray[np.float64]

#: Largest frame count a baseline will render (one hour at 1000 fps): a guard against a
#: typo that would allocate gigabytes.
MAX_FRAMES = 3_600_000


@dataclass(frozen=True)
class Change:
    """A control set at once: from ``time`` s on, the control has ``value``."""

    time: float
    value: float


@dataclass(frozen=True)
class Push:
    """An impulse on one channel's state at ``time`` s (the player's push, per channel).

    Attributes
    ----------
    time : float
        When it happens, s.
    channel : int
        Column of the output pushed.
    displacement : float
        Added to the channel's value, in multiples of its amplitude (half the
        peak-to-peak range of the fitted cycle), like ``Player.push``'s ``theta``.
    velocity : float
        Added to its rate of change, in multiples of amplitude x angular frequency
        (2 pi speed / period, at the speed of the moment), like ``Player.push``'s
        ``dtheta``.
    """

    time: float
    channel: int
    displacement: float
    velocity: float = 0.0


def _finite(value: float, what: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise CpgmotionError(f"invalid {what}: {value!r} (expected a number)")
    if not math.isfinite(value):
        raise CpgmotionError(f"invalid {what}: {value} (expected a finite number)")
    return float(value)


def _changes(entries: Iterable[Change | tuple[float, float]], name: str) -> tuple[Change, ...]:
    """Validated changes in time order: times >= 0 and non-decreasing, values > 0."""
    out: list[Change] = []
    for k, entry in enumerate(entries):
        if isinstance(entry, Change):
            time, value = entry.time, entry.value
        elif isinstance(entry, (tuple, list)) and len(entry) == 2:
            time, value = entry
        else:
            raise CpgmotionError(f"invalid {name} change {k}: {entry!r} (expected (time, factor))")
        time = _finite(time, f"{name} change {k} time")
        value = _finite(value, f"{name} change {k} factor")
        if time < 0:
            raise CpgmotionError(f"invalid {name} change {k}: time {time:g} s is before the start")
        if value <= 0:
            raise CpgmotionError(f"invalid {name} change {k}: factor {value:g} (expected > 0)")
        if out and time < out[-1].time:
            raise CpgmotionError(
                f"invalid {name} change {k}: time {time:g} s comes before the previous change at {out[-1].time:g} s"
            )
        out.append(Change(time, value))
    return tuple(out)


def _pushes(entries: Iterable[Push]) -> tuple[Push, ...]:
    out: list[Push] = []
    for k, push in enumerate(entries):
        if not isinstance(push, Push):
            raise CpgmotionError(f"invalid push {k}: {push!r} (expected a Push)")
        time = _finite(push.time, f"push {k} time")
        if time < 0:
            raise CpgmotionError(f"invalid push {k}: time {time:g} s is before the start")
        if isinstance(push.channel, bool) or not isinstance(push.channel, (int, np.integer)) or push.channel < 0:
            raise CpgmotionError(f"invalid push {k}: channel {push.channel!r} (expected an index >= 0)")
        displacement = _finite(push.displacement, f"push {k} displacement")
        velocity = _finite(push.velocity, f"push {k} velocity")
        if displacement == 0 and velocity == 0:
            raise CpgmotionError(f"invalid push {k}: displacement and velocity are both 0")
        out.append(Push(time, int(push.channel), displacement, velocity))
    return tuple(sorted(out, key=lambda p: p.time))


@dataclass(frozen=True, init=False)
class Timeline:
    """Sudden control changes over a run.

    ``speed`` and ``amplitude``: changes as :class:`Change` or ``(time s, factor)``
    pairs in time order (factor > 0; 1 plays as fitted). ``pushes``: :class:`Push`
    entries. An empty timeline plays the fitted cycle unchanged.
    """

    speed: tuple[Change, ...]
    amplitude: tuple[Change, ...]
    pushes: tuple[Push, ...]

    def __init__(
        self,
        speed: Sequence[Change | tuple[float, float]] = (),
        amplitude: Sequence[Change | tuple[float, float]] = (),
        pushes: Sequence[Push] = (),
    ) -> None:
        object.__setattr__(self, "speed", _changes(speed, "speed"))
        object.__setattr__(self, "amplitude", _changes(amplitude, "amplitude"))
        object.__setattr__(self, "pushes", _pushes(pushes))

    def check_channels(self, n_channels: int, baseline: str) -> None:
        """Raises if a push names a channel beyond ``n_channels``."""
        for k, push in enumerate(self.pushes):
            if push.channel >= n_channels:
                raise CpgmotionError(
                    f"invalid push {k}: channel {push.channel} out of range ({baseline} has {n_channels} channels)"
                )

    def refuse_pushes(self, baseline: str) -> None:
        """Raises if there is a push: an open-loop playback has no state a push could move
        and nothing that would bring it back, so any answer would be invented."""
        if self.pushes:
            raise CpgmotionError(
                f"{baseline} has no state to push (its output is a function of the phase alone): "
                "remove the pushes from the timeline"
            )


def value_at(changes: Sequence[Change], times: FloatArray) -> FloatArray:
    """The piecewise-constant control at ``times`` (any shape, s): 1 before the first
    change, each change's value from its time on."""
    times = np.asarray(times, dtype=float)
    if not changes:
        return np.ones_like(times)
    starts = np.array([c.time for c in changes])
    values = np.concatenate([[1.0], [c.value for c in changes]])
    return values[np.searchsorted(starts, times, side="right")]


def integral(changes: Sequence[Change], times: FloatArray) -> FloatArray:
    """Exact integral from 0 to ``times`` (any shape, s) of the piecewise-constant control:
    the phase (in periods, times 1/period) of a playback whose rate is the control."""
    times = np.asarray(times, dtype=float)
    starts = np.concatenate([[0.0], [c.time for c in changes]])
    values = np.concatenate([[1.0], [c.value for c in changes]])
    # Integral up to each change's start, then the last change's value beyond it.
    at_starts = np.concatenate([[0.0], np.cumsum(np.diff(starts) * values[:-1])])
    k = np.searchsorted(starts, times, side="right") - 1
    k = np.clip(k, 0, len(starts) - 1)
    return at_starts[k] + values[k] * (times - starts[k])


def frame_times(duration: float, fps: float) -> FloatArray:
    """Times of the frames of a run, s: ``k / fps`` for ``k < round(duration * fps)``.

    Shape (frames,)."""
    duration = _finite(duration, "duration")
    fps = _finite(fps, "frames per second")
    if duration <= 0:
        raise CpgmotionError(f"invalid duration: {duration:g} s (expected > 0)")
    if fps <= 0:
        raise CpgmotionError(f"invalid frames per second: {fps:g} (expected > 0)")
    frames = round(duration * fps)
    if frames < 1 or frames > MAX_FRAMES:
        raise CpgmotionError(f"invalid run: {duration:g} s at {fps:g} fps is {frames} frames (1 to {MAX_FRAMES})")
    return np.arange(frames) / fps
