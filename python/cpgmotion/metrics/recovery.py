"""Recovery after a push: cycles until the motion is back on its limit cycle, and the
phase relation of the limbs afterwards.

A pushed oscillator returns to its limit cycle (its orbit) but in general with a lasting
phase shift, and in a coupled network the limbs' phases may relax much more slowly than
their shapes. Comparing the pushed run with the unpushed one frame by frame would call a
recovered but shifted motion unrecovered, so :func:`recovery` offers two references,
both built from the unpushed run:

- ``"orbit"`` (the default): each channel's distance, in the plane of its value and its
  velocity over the angular frequency (velocity by central differences; both in units of
  its amplitude), to the closed curve the unpushed channel traces (its states at the
  frames after the push, ordered by phase); no timing enters, so a lasting or slowly
  drifting phase does not count. The worst channel decides. Pair it with
  :func:`phase_relation_change` for the limbs' phase relation ("back on the cycle,
  limbs back in their relation").
- ``"aligned"``: the unpushed run shifted in time by the single ``delta`` in
  [-period, 0] that best matches the pushed run over its last period (its asymptotic
  phase; least squares over the channels scaled by their amplitudes, refined below a
  frame on a cubic spline of the unpushed run), compared value by value. Stricter: the
  limbs' phase relation and any phase still drifting count.

The run has recovered from the first frame after which the deviation stays within
``tolerance`` (5%) of each channel's amplitude to the end of the record.

The phase relation of the limbs: :func:`phase_relations` (each channel's first harmonic
against a reference channel's) and :func:`phase_relation_change` (each channel's own
alignment, pushed on unpushed, minus the reference channel's).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError
from ..extras import needs

with needs("eval", "the push-recovery metric"):
    from scipy.interpolate import CubicSpline
    from scipy.optimize import minimize_scalar

FloatArray = npt.NDArray[np.float64]

#: Channels whose amplitude is below this fraction of the largest are not judged (a
#: joint that does not move has no amplitude to be within 5% of).
STILL = 1e-6

#: References of :func:`recovery`, the default first.
REFERENCES = ("orbit", "aligned")


@dataclass(frozen=True)
class Recovery:
    """How a pushed run came back to the limit cycle.

    Attributes
    ----------
    cycles : float
        (recovery time - push time) / period; ``inf`` unless the run stays within the
        tolerance over at least its whole last period.
    seconds : float
        The same in s.
    peak : float
        Largest deviation after the push, in multiples of the channel's amplitude.
    shift : float or None
        ``"aligned"`` only: delta, s, wrapped to (-period / 2, period / 2]; at the end
        the pushed run plays the unpushed one ``shift`` s ahead (its lasting phase shift).
    deviation : array
        The worst channel's deviation at each frame from the push on, in multiples of its
        amplitude (what ``cycles`` and ``peak`` are read from), shape (frames after the push,).
    """

    cycles: float
    seconds: float
    peak: float
    shift: float | None
    deviation: FloatArray = field(compare=False, repr=False)


def _runs(pushed: npt.ArrayLike, unpushed: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    a, b = np.asarray(pushed, dtype=float), np.asarray(unpushed, dtype=float)
    a, b = (x[:, None] if x.ndim == 1 else x for x in (a, b))
    if a.shape != b.shape or a.ndim != 2:
        raise CpgmotionError(f"invalid runs: shapes {a.shape} and {b.shape} (expected the same (frames, channels))")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise CpgmotionError("invalid runs: not every value is finite")
    return a, b


def recovery(
    pushed: npt.ArrayLike,
    unpushed: npt.ArrayLike,
    fps: float,
    period: float,
    push_time: float,
    tolerance: float = 0.05,
    channels: Sequence[int] | None = None,
    reference: str = "orbit",
) -> Recovery:
    """Cycles until ``pushed`` stays within ``tolerance`` of the limit cycle.

    Parameters
    ----------
    pushed, unpushed : array, shape (frames, C)
        The same run with and without the push, frames at ``k / fps``.
    period : float
        The motion's period, s (its angular frequency scales velocities, it bounds the
        alignment and converts time to cycles).
    push_time : float
        When the push happened, s; at least a period after the start and two before
        the end.
    tolerance : float
        Fraction of each channel's amplitude (half its peak-to-peak range over the
        unpushed run's last period).
    channels : columns judged (default: every column that moves, see :data:`STILL`).
    reference : one of :data:`REFERENCES` (see the module's description).
    """
    if reference not in REFERENCES:
        raise CpgmotionError(f"unknown reference '{reference}' (expected one of: {', '.join(REFERENCES)})")
    a, b = _runs(pushed, unpushed)
    if not (np.isfinite(fps) and fps > 0 and np.isfinite(period) and period > 0):
        raise CpgmotionError(f"invalid fps {fps} or period {period} (expected > 0)")
    length = round(period * fps)
    if not (period <= push_time <= a.shape[0] / fps - 2 * period):
        raise CpgmotionError(
            f"invalid push time {push_time} s: needs a period ({period:g} s) before it and two after it "
            f"in the {a.shape[0] / fps:g} s run"
        )
    picked = list(range(a.shape[1])) if channels is None else list(channels)
    a, b = a[:, picked], b[:, picked]
    amplitude = 0.5 * np.ptp(b[-length:], axis=0)
    moving = amplitude > STILL * amplitude.max() if amplitude.max() > 0 else np.zeros_like(amplitude, dtype=bool)
    if not moving.any():
        raise CpgmotionError("no channel moves in the unpushed run: nothing to recover")
    a, b = a[:, moving] / amplitude[moving], b[:, moving] / amplitude[moving]

    last = a.shape[0] - length  # the first frame of the last period
    first = int(math.ceil(push_time * fps - 1e-9))
    shift = None
    if reference == "aligned":
        times = np.arange(a.shape[0]) / fps
        calm = CubicSpline(times, b, axis=0)
        shift = _alignment(a[last:], calm, times[last:], period, fps)
        deviation = np.abs(a[first:] - calm(times[first:] + shift)).max(axis=1)
    else:
        deviation = _orbit_distance(a, b, first, fps, period)
    outside = np.flatnonzero(deviation > tolerance)
    back = first if len(outside) == 0 else first + int(outside[-1]) + 1
    seconds = max(back / fps - push_time, 0.0) if back < last else math.inf
    return Recovery(
        seconds / period, seconds, float(deviation.max()), None if shift is None else _wrap(shift, period), deviation
    )


def _phase_plane(x: FloatArray, fps: float, w: float) -> FloatArray:
    """(x, x' / w) at frames 1 .. F - 2 of ``x`` (F, C), x' by central differences:
    shape (F - 2, C, 2)."""
    return np.stack([x[1:-1], (x[2:] - x[:-2]) * (0.5 * fps / w)], axis=-1)


def _orbit_distance(pushed: FloatArray, calm: FloatArray, first: int, fps: float, period: float) -> FloatArray:
    """For frames ``first`` .. F - 2: max over channels of the distance from the pushed
    channel's (x, x' / w) (w = 2 pi / period, x' by central differences) to the closed
    polyline through the calm channel's states at those frames ordered by their phase
    (time modulo the period). The frames of many periods fall at different phases, so
    the polyline is dense; where the runs agree the distance is exactly 0. Shape
    (F - 1 - first,)."""
    w = 2.0 * np.pi / period
    frames = np.arange(max(first, 1), pushed.shape[0] - 1)
    state = _phase_plane(pushed, fps, w)[frames - 1]  # (f, C, 2)
    order = np.argsort((frames / fps) % period, kind="stable")
    orbit = _phase_plane(calm, fps, w)[frames[order] - 1]  # (M, C, 2), by phase
    segment = np.roll(orbit, -1, axis=0) - orbit  # the closed polyline's M segments
    length2 = np.maximum((segment**2).sum(axis=-1), 1e-300)  # (M, C)
    distance = np.empty((len(frames), orbit.shape[1]))
    for c in range(orbit.shape[1]):
        for lo in range(0, len(frames), 128):  # chunks keep the (frames, M) tables small
            gap = state[lo : lo + 128, None, c, :] - orbit[None, :, c, :]  # (f, M, 2)
            along = np.clip((gap * segment[None, :, c, :]).sum(axis=-1) / length2[None, :, c], 0.0, 1.0)
            off = gap - along[..., None] * segment[None, :, c, :]
            distance[lo : lo + 128, c] = np.sqrt((off**2).sum(axis=-1).min(axis=1))
    return distance.max(axis=1)


def _wrap(shift: float, period: float) -> float:
    """``shift`` wrapped to (-period / 2, period / 2]."""
    return float(period / 2 - (period / 2 - shift) % period)


def _alignment(target: FloatArray, reference: CubicSpline, times: FloatArray, period: float, fps: float) -> float:
    """The shift delta in [-period, 0] s minimising the mean squared difference between
    ``target`` (frames, C), sampled at ``times``, and ``reference(times + delta)``.

    Whole frames first (the misfit has a minimum per period of every harmonic), then
    below a frame around the best by a bounded scalar search; shifts 0 and -period are
    the same phase, so near either end both are searched and the better kept."""

    def misfit(shift: float) -> float:
        return float(np.mean((target - reference(times + shift)) ** 2))

    grid = -np.arange(round(period * fps)) / fps
    best = float(grid[int(np.argmin([misfit(s) for s in grid]))])
    centres = [best] + ([-period] if best > -1.0 / fps else []) + ([0.0] if best < -period + 1.0 / fps else [])
    refined = [
        minimize_scalar(
            misfit,
            bounds=(max(-period, c - 1 / fps), min(0.0, c + 1 / fps)),
            method="bounded",
            options={"xatol": 1e-6 / fps},
        ).x
        for c in centres
    ]
    return float(min(refined, key=misfit))


def phase_relations(
    signals: npt.ArrayLike, fps: float, period: float, reference: int, start: float = 0.0
) -> FloatArray:
    """Phase of every channel's first harmonic behind channel ``reference``'s, in cycles
    in (-1/2, 1/2], over the whole periods from ``start`` s; NaN for a channel without
    a first harmonic. Shape (C,).

    The first harmonic at the known ``period`` is defined whatever the waveform (a knee's
    two bumps per stride make mean crossings ambiguous)."""
    x = np.asarray(signals, dtype=float)
    if x.ndim != 2 or not 0 <= reference < x.shape[1]:
        raise CpgmotionError(f"invalid signals {x.shape} or reference channel {reference}")
    first = int(math.ceil(start * fps - 1e-9))
    whole = math.floor((x.shape[0] - first) / (period * fps))
    if whole < 1:
        raise CpgmotionError(f"no whole period of {period:g} s after {start:g} s in {x.shape[0]} frames at {fps:g} fps")
    frames = first + np.arange(round(whole * period * fps))
    # The first Fourier coefficient of each channel, summed over (the frames nearest to)
    # whole periods.
    rotation = np.exp(-2j * np.pi * frames / (period * fps))
    harmonic = rotation @ (x[frames] - x[frames].mean(axis=0))
    still = np.abs(harmonic) <= STILL * np.abs(harmonic).max()
    lag = (np.angle(harmonic[reference]) - np.angle(harmonic)) / (2 * math.pi)
    return np.where(still, math.nan, 0.5 - (0.5 - lag) % 1.0)


def phase_relation_change(
    pushed: npt.ArrayLike,
    unpushed: npt.ArrayLike,
    fps: float,
    period: float,
    reference: int,
    channels: Sequence[int],
    start: float,
) -> FloatArray:
    """How far each of ``channels`` moved in phase relative to channel ``reference``,
    pushed against unpushed, over the frames from ``start`` s to the end: cycles in
    (-1/2, 1/2], shape (len(channels),). Zero: the limbs are back in their phase relation.

    Each channel's phase shift is its own alignment of the pushed run on the unpushed one
    (the whole waveform, as in :func:`recovery`); the change is that shift minus the
    reference channel's, over the period, with the sign of :func:`phase_relations` (a
    channel delayed by the push lags more: positive)."""
    a, b = _runs(pushed, unpushed)
    first = int(math.ceil(start * fps - 1e-9))
    if not (period <= start and a.shape[0] - first >= round(period * fps)):
        raise CpgmotionError(f"invalid start {start} s: needs a period ({period:g} s) before it and one after it")
    times = np.arange(a.shape[0]) / fps

    def shift(c: int) -> float:
        return _alignment(a[first:, c : c + 1], CubicSpline(times, b[:, c : c + 1], axis=0), times[first:], period, fps)

    lead = shift(reference)
    return np.array([_wrap(lead - shift(c), period) / period for c in channels])
