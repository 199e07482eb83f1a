"""Transition smoothness: peak angular jerk, and the largest frame-to-frame jump.

Angles are (frames, channels) arrays sampled at ``fps`` (rad; the rotation-vector
components of ``Player.outputs()`` or a baseline's ``play``); frame ``i`` is at
``i / fps`` s. The jerk is the third derivative by the five-point central stencil

    x'''(i) = (x[i+2] - 2 x[i+1] + 2 x[i-1] - x[i-2]) / (2 h^3),   h = 1 / fps,

exact for polynomials up to degree 4 (so a cubic t^3 gives 6) and second-order accurate
otherwise (a sinusoid of angular frequency w loses a fraction (w h)^2 / 4). It is
defined at frames 2 .. frames - 3; a window takes the frames whose stencil centre lies
in it, so the stencil reaches two frames beyond either end.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError

FloatArray = npt.NDArray[np.float64]


def _angles(angles: npt.ArrayLike, fps: float, minimum: int) -> tuple[FloatArray, float]:
    array = np.asarray(angles, dtype=float)
    if array.ndim == 1:
        array = array[:, None]
    if array.ndim != 2 or array.shape[0] < minimum:
        raise CpgmotionError(f"invalid angles: shape {np.shape(angles)} (expected (frames >= {minimum}, channels))")
    if not np.all(np.isfinite(array)):
        raise CpgmotionError("invalid angles: not every value is finite")
    if not (np.isfinite(fps) and fps > 0):
        raise CpgmotionError(f"invalid frames per second: {fps} (expected > 0)")
    return array, float(fps)


def angular_jerk(angles: npt.ArrayLike, fps: float) -> FloatArray:
    """Third time derivative of ``angles`` (frames, C) by the central five-point
    stencil: shape (frames - 4, C), row ``j`` at frame ``j + 2``; rad/s^3 for rad."""
    x, fps = _angles(angles, fps, 5)
    return (x[4:] - 2.0 * x[3:-1] + 2.0 * x[1:-3] - x[:-4]) * (0.5 * fps**3)


def _window(frames: int, fps: float, start: float | None, stop: float | None, first: int, last: int) -> slice:
    """Frames i with first <= i <= last and start <= i / fps < stop (None: unbounded)."""
    lo = first if start is None else max(first, int(np.ceil(start * fps - 1e-9)))
    hi = last + 1 if stop is None else min(last + 1, int(np.ceil(stop * fps - 1e-9)))
    if hi <= lo:
        raise CpgmotionError(f"empty window [{start}, {stop}) s in {frames} frames at {fps:g} fps")
    return slice(lo, hi)


def peak_jerk(angles: npt.ArrayLike, fps: float, start: float | None = None, stop: float | None = None) -> float:
    """Largest |jerk| over the channels and the frames whose stencil centre lies in
    [``start``, ``stop``) s (default: all): rad/s^3 for rad."""
    jerk = angular_jerk(angles, fps)
    frames = jerk.shape[0] + 4
    window = _window(frames, fps, start, stop, 2, frames - 3)
    return float(np.abs(jerk[window.start - 2 : window.stop - 2]).max())


def largest_jump(angles: npt.ArrayLike, fps: float, start: float | None = None, stop: float | None = None) -> float:
    """Largest |x[i] - x[i-1]| over the channels and the frames i in [``start``,
    ``stop``) s: the biggest change between two frames (rad for rad), to show that no
    output angle jumps."""
    x, fps = _angles(angles, fps, 2)
    window = _window(x.shape[0], fps, start, stop, 1, x.shape[0] - 1)
    return float(np.abs(x[window] - x[window.start - 1 : window.stop - 1]).max())


@dataclass(frozen=True)
class SuddenChange:
    """Peak jerk around a sudden change (rad/s^3) and the jumps at it (rad).

    Attributes
    ----------
    before : float
        Steady state before: the two cycles up to the change (stencils that do not reach it).
    transition : float
        From the first stencil that reaches the change to ``cycles`` periods after it.
    settled : float
        After that, to the end.
    ratio : float
        transition / max(before, settled): the player's bar, "at most 2x the steady-state
        peak" (the state after sets the scale when the change makes the motion faster).
    jump : float
        Largest frame-to-frame change over the two frames at the change.
    steady_jump : float
        Largest frame-to-frame change over the cycle before it.
    """

    before: float
    transition: float
    settled: float
    ratio: float
    jump: float
    steady_jump: float


def sudden_change(
    angles: npt.ArrayLike, fps: float, change: float, period_before: float, period_after: float, cycles: float = 2.0
) -> SuddenChange:
    """Smoothness of ``angles`` (frames, C) at ``fps`` around a change at ``change`` s,
    with the motion's period ``period_before`` and ``period_after`` s.

    Needs two periods before the change and ``cycles`` periods and a few frames after.
    """
    reach = 2.0 / fps  # the stencil's half width
    before = peak_jerk(angles, fps, change - 2.0 * period_before, change - reach)
    transition = peak_jerk(angles, fps, change - reach, change + cycles * period_after)
    settled = peak_jerk(angles, fps, change + cycles * period_after)
    jump = largest_jump(angles, fps, change, change + 2.0 / fps)
    steady_jump = largest_jump(angles, fps, change - period_before, change)
    return SuddenChange(before, transition, settled, transition / max(before, settled), jump, steady_jump)
