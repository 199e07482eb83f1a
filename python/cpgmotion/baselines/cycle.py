"""The demonstrated cycle every baseline is fitted to, checked once.

A mean cycle is sampled at phases ``s / P`` of a period (``s = 0 .. P - 1``, the sample
at phase 1 being the first again), shape (P,) for one channel or (P, channels); this is
``Motion.analyse()["mean_cycle"]`` and ``Model.mean_cycles`` (model units: rad for the
joints' rotation-vector channels).
"""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError

FloatArray = npt.NDArray[np.float64]


def as_cycle(cycle: npt.ArrayLike, minimum: int = 4) -> FloatArray:
    """``cycle`` as a float array of shape (P, channels) (a 1-D cycle becomes one
    column); raises unless it is finite with at least ``minimum`` samples."""
    array = np.asarray(cycle, dtype=float)
    if array.ndim == 1:
        array = array[:, None]
    if array.ndim != 2 or array.shape[1] < 1:
        raise CpgmotionError(f"invalid cycle: shape {np.shape(cycle)} (expected (samples,) or (samples, channels))")
    if array.shape[0] < minimum:
        raise CpgmotionError(f"invalid cycle: {array.shape[0]} samples (expected at least {minimum})")
    bad = np.argwhere(~np.isfinite(array))
    if len(bad):
        s, c = bad[0]
        raise CpgmotionError(f"invalid cycle: sample {s} of channel {c} is {array[s, c]}")
    return array


def as_positive(value: float, what: str) -> float:
    """``value`` as a float; raises, naming ``what``, unless it is finite and > 0."""
    if isinstance(value, bool) or not isinstance(value, (int, float, np.floating, np.integer)):
        raise CpgmotionError(f"invalid {what}: {value!r} (expected a number)")
    if not math.isfinite(value) or value <= 0:
        raise CpgmotionError(f"invalid {what}: {value} (expected finite and > 0)")
    return float(value)


def as_period(period: float) -> float:
    """``period`` (s) as a float; raises unless it is finite and > 0."""
    return as_positive(period, "period (s)")


def amplitudes(cycle: FloatArray) -> FloatArray:
    """Half the peak-to-peak range of each column of ``cycle`` (P, C): shape (C,), the
    unit of a push's displacement."""
    return 0.5 * (cycle.max(axis=0) - cycle.min(axis=0))


def sample_phases(samples: int) -> FloatArray:
    """Phases of a cycle's samples, in periods: ``s / samples``, shape (samples,)."""
    return np.arange(samples) / samples
