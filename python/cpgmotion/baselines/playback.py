"""Naive playback-rate change of the captured motion: what a game engine does to play a
clip faster.

The samples of a clip (or of its mean cycle) are looped and read at a clip time
``u(t) = integral of rate dt``: a rate change takes effect at once, so the pose stays
continuous while its velocity jumps by the rate ratio (and its acceleration by the
square). Between samples the loop is interpolated periodically, channel by channel
(rotation vectors, as our signals are, interpolate per component without wraps):

- ``"cubic"`` (the default): a periodic cubic spline through the samples (scipy's
  ``CubicSpline``, ``bc_type="periodic"``), twice continuously differentiable, so its
  jerk is finite;
- ``"linear"``: straight lines between samples (velocity steps at every sample).

A clip that is not exactly periodic has a seam where its last frame is followed by its
first; loop a mean cycle for a seamless baseline. An amplitude factor scales each channel
about its mean over the loop, at once. Parameters: every stored sample (samples x
channels) plus the sample rate.
"""

from __future__ import annotations

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError
from ..extras import needs
from .controls import Timeline, frame_times, integral, value_at
from .cycle import as_cycle, as_period, as_positive

with needs("eval", "the baselines"):
    from scipy.interpolate import CubicSpline

FloatArray = npt.NDArray[np.float64]

#: Interpolations of the looped samples, the default first.
INTERPOLATIONS = ("cubic", "linear")


class NaivePlayback:
    """A looped sequence of samples played at a variable rate.

    Parameters
    ----------
    samples : array, shape (S, channels)
        The loop; sample S would be sample 0 again.
    sample_rate : float
        Samples per second at rate 1 (the clip's fps, or P / period for a mean cycle).
    interpolation : one of :data:`INTERPOLATIONS`
    """

    def __init__(self, samples: npt.ArrayLike, sample_rate: float, interpolation: str = "cubic") -> None:
        if interpolation not in INTERPOLATIONS:
            raise CpgmotionError(
                f"unknown interpolation '{interpolation}' (expected one of: {', '.join(INTERPOLATIONS)})"
            )
        self.samples = as_cycle(samples)
        self.sample_rate = as_positive(sample_rate, "sample rate (samples/s)")
        self.interpolation = interpolation
        count = self.samples.shape[0]
        # Periodic spline over one loop: knots at the samples and at the loop's end, where
        # the first sample comes back.
        self._spline = CubicSpline(
            np.arange(count + 1), np.vstack([self.samples, self.samples[:1]]), bc_type="periodic", axis=0
        )

    @classmethod
    def from_clip(cls, values: npt.ArrayLike, fps: float, interpolation: str = "cubic") -> "NaivePlayback":
        """The whole clip ``values`` (frames, channels) captured at ``fps``, looped."""
        return cls(values, fps, interpolation)

    @classmethod
    def from_cycle(cls, cycle: npt.ArrayLike, period: float, interpolation: str = "cubic") -> "NaivePlayback":
        """A mean cycle (P, channels) of ``period`` s, looped."""
        cycle = as_cycle(cycle)
        return cls(cycle, cycle.shape[0] / as_period(period), interpolation)

    @property
    def n_channels(self) -> int:
        return self.samples.shape[1]

    @property
    def loop_duration(self) -> float:
        """Length of the loop at rate 1, s."""
        return self.samples.shape[0] / self.sample_rate

    @property
    def mean(self) -> FloatArray:
        """Each channel's mean over the loop, shape (channels,)."""
        return self.samples.mean(axis=0)

    @property
    def n_parameters(self) -> int:
        """Every stored sample, plus the sample rate."""
        return self.samples.size + 1

    def at(self, clip_times: npt.ArrayLike) -> FloatArray:
        """The loop at ``clip_times`` (M,) s of clip time (any real value: it loops):
        shape (M, channels)."""
        count = self.samples.shape[0]
        position = np.mod(np.atleast_1d(np.asarray(clip_times, dtype=float)) * self.sample_rate, count)
        if self.interpolation == "cubic":
            return self._spline(position)
        before = np.floor(position).astype(np.int64) % count
        fraction = (position - np.floor(position))[:, None]
        return (1.0 - fraction) * self.samples[before] + fraction * self.samples[(before + 1) % count]

    def play(self, timeline: Timeline, duration: float, fps: float) -> FloatArray:
        """Output under ``timeline`` (its speed is the playback rate) at frames ``k / fps``
        over ``duration`` s: shape (frames, channels), starting at the loop's first
        sample. Pushes are refused (no state to push)."""
        timeline.refuse_pushes("naive playback")
        times = frame_times(duration, fps)
        scale = value_at(timeline.amplitude, times)[:, None]
        return self.mean + scale * (self.at(integral(timeline.speed, times)) - self.mean)
