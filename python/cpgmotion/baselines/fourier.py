"""Fourier playback with a phase variable: the classic kinematic baseline.

Each channel is a truncated Fourier series of the mean cycle,

    y_c(p) = a_0 + sum_{h=1..H_c} a_h cos(2 pi h p) + b_h sin(2 pi h p),

fitted by least squares on the cycle's samples at phases ``p = s / P`` (on equally spaced
samples this is the truncated discrete Fourier series, the core's ``fourier_rms_error``).
It plays by a phase ``p`` (in periods) that advances at ``speed / period``: a speed
change changes the phase rate at once (the pose stays continuous, its velocity jumps by
the speed ratio); an amplitude factor ``a`` scales each channel about its mean,
``a_0 + a (y_c - a_0)``, also at once (so the pose jumps).

Parameters per channel: ``2 H_c + 1`` (mean, and a cosine and a sine coefficient per
harmonic), plus one period shared by all channels.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError
from .controls import Timeline, frame_times, integral, value_at
from .cycle import as_cycle, as_period, sample_phases

FloatArray = npt.NDArray[np.float64]
IntArray = npt.NDArray[np.int64]


def design_matrix(phases: FloatArray, harmonics: int) -> FloatArray:
    """Columns 1, cos(2 pi p), sin(2 pi p), ..., cos(2 pi H p), sin(2 pi H p) at
    ``phases`` (M,) in periods: shape (M, 2 H + 1)."""
    angle = 2 * np.pi * np.outer(phases, np.arange(1, harmonics + 1))
    columns = np.empty((len(phases), 2 * harmonics + 1))
    columns[:, 0] = 1.0
    columns[:, 1::2] = np.cos(angle)
    columns[:, 2::2] = np.sin(angle)
    return columns


def _harmonics_per_channel(harmonics: int | Sequence[int], channels: int, samples: int) -> IntArray:
    counts = np.asarray(harmonics)
    if counts.dtype.kind not in "iuf":
        raise CpgmotionError(f"invalid harmonics: {harmonics!r} (expected whole numbers >= 0)")
    if counts.ndim == 0:
        counts = np.full(channels, counts)
    if counts.shape != (channels,):
        raise CpgmotionError(f"invalid harmonics: {counts.size} counts for {channels} channels")
    for c, h in enumerate(counts):
        if not (np.isfinite(h) and float(h).is_integer() and h >= 0):
            raise CpgmotionError(f"invalid harmonics of channel {c}: {h} (expected a whole number >= 0)")
        if 2 * h >= samples:
            raise CpgmotionError(
                f"invalid harmonics of channel {c}: {int(h)} needs more than {2 * int(h)} samples, "
                f"the cycle has {samples}"
            )
    return counts.astype(np.int64)


@dataclass(frozen=True)
class FourierPlayback:
    """Per-channel truncated Fourier series of a cycle, played by a phase variable.

    Attributes
    ----------
    coefficients : ndarray, shape (2 H + 1, channels)
        Rows a_0, a_1, b_1, ..., a_H, b_H (H the largest count; a channel with fewer
        harmonics has zeros beyond them), in the cycle's units.
    harmonics : ndarray of int, shape (channels,)
        H_c of each channel.
    period : float
        The cycle's period at speed 1, s.
    """

    coefficients: FloatArray
    harmonics: IntArray
    period: float

    @classmethod
    def fit(cls, cycle: npt.ArrayLike, period: float, harmonics: int | Sequence[int]) -> "FourierPlayback":
        """Least-squares series of ``cycle`` (P,) or (P, channels), sampled at phases
        s / P of ``period`` s, with ``harmonics`` (one count, or one per channel; each
        needs ``2 H < P``)."""
        cycle = as_cycle(cycle)
        period = as_period(period)
        samples, channels = cycle.shape
        counts = _harmonics_per_channel(harmonics, channels, samples)
        largest = int(counts.max())
        coefficients = np.zeros((2 * largest + 1, channels))
        phases = sample_phases(samples)
        for h in np.unique(counts):
            columns = np.flatnonzero(counts == h)
            solution, *_ = np.linalg.lstsq(design_matrix(phases, int(h)), cycle[:, columns], rcond=None)
            coefficients[: 2 * h + 1, columns] = solution
        return cls(coefficients, counts, period)

    @property
    def n_channels(self) -> int:
        return self.coefficients.shape[1]

    @property
    def mean(self) -> FloatArray:
        """Each channel's mean over the cycle (a_0), shape (channels,)."""
        return self.coefficients[0]

    @property
    def parameters_per_channel(self) -> IntArray:
        """2 H_c + 1 for each channel, shape (channels,)."""
        return 2 * self.harmonics + 1

    @property
    def n_parameters(self) -> int:
        """Every channel's coefficients plus the shared period."""
        return int(self.parameters_per_channel.sum()) + 1

    def evaluate(self, phases: npt.ArrayLike) -> FloatArray:
        """The series at ``phases`` (M,) in periods (any real value: it is periodic):
        shape (M, channels)."""
        phases = np.atleast_1d(np.asarray(phases, dtype=float))
        largest = (self.coefficients.shape[0] - 1) // 2
        return design_matrix(phases, largest) @ self.coefficients

    def reproduce(self, samples: int) -> FloatArray:
        """The series at the phases s / samples of a cycle: shape (samples, channels),
        to compare with the mean cycle it was fitted to."""
        return self.evaluate(sample_phases(samples))

    def play(self, timeline: Timeline, duration: float, fps: float) -> FloatArray:
        """Output under ``timeline`` at frames ``k / fps`` over ``duration`` s: shape
        (frames, channels). The phase starts at 0 (the cycle's first sample) and is the
        exact integral of speed / period; pushes are refused (no state to push)."""
        timeline.refuse_pushes("Fourier playback")
        times = frame_times(duration, fps)
        phases = integral(timeline.speed, times) / self.period
        scale = value_at(timeline.amplitude, times)[:, None]
        return self.mean + scale * (self.evaluate(phases) - self.mean)
