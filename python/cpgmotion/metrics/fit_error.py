"""Fit error against the mean cycle, and its table against the number of parameters."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Iterable, Sequence

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError

FloatArray = npt.NDArray[np.float64]


def _matching(output: npt.ArrayLike, reference: npt.ArrayLike) -> tuple[FloatArray, FloatArray]:
    a, b = np.asarray(output, dtype=float), np.asarray(reference, dtype=float)
    a, b = (x[:, None] if x.ndim == 1 else x for x in (a, b))
    if a.shape != b.shape or a.ndim != 2:
        raise CpgmotionError(f"invalid cycles: shapes {a.shape} and {b.shape} (expected the same (samples, channels))")
    if not (np.all(np.isfinite(a)) and np.all(np.isfinite(b))):
        raise CpgmotionError("invalid cycles: not every value is finite")
    return a, b


def rms_error(output: npt.ArrayLike, reference: npt.ArrayLike, unit_factors: npt.ArrayLike | None = None) -> FloatArray:
    """RMS over the samples of ``output - reference``, per channel.

    Parameters
    ----------
    output, reference : array, shape (P, C) (or (P,))
        A model's cycle and the mean cycle, sampled at the same phases, model units.
    unit_factors : array, shape (C,), optional
        Multiplies each channel's error: ``Model.unit_factors`` turns model units (rad)
        into report units (degrees for angle channels).

    Returns
    -------
    ndarray, shape (C,)
    """
    a, b = _matching(output, reference)
    error = np.sqrt(np.mean((a - b) ** 2, axis=0))
    if unit_factors is None:
        return error
    factors = np.asarray(unit_factors, dtype=float)
    if factors.shape != error.shape:
        raise CpgmotionError(f"invalid unit factors: shape {factors.shape} for {error.size} channels")
    return error * factors


@dataclass(frozen=True)
class FitErrorRow:
    """One method's fit error at its parameter count.

    Attributes
    ----------
    method : str
    parameters : int
        Parameters per channel (the equal-parameter comparison's axis).
    rms : float
        RMS over the channels of the per-channel errors (report units).
    worst : float
        The largest per-channel error.
    worst_channel : int
        Its channel.
    """

    method: str
    parameters: int
    rms: float
    worst: float
    worst_channel: int


def fit_error_table(
    entries: Iterable[tuple[str, int, npt.ArrayLike]], channels: Sequence[int] | None = None
) -> list[FitErrorRow]:
    """Tabulates per-channel errors against the number of parameters.

    ``entries``: (method, parameters per channel, errors of shape (C,)) each, e.g. from
    :func:`rms_error`; ``channels``: the columns to summarise (default all). Rows sorted
    by parameter count, then method."""
    rows = []
    for method, parameters, errors in entries:
        errors = np.asarray(errors, dtype=float)
        picked = errors if channels is None else errors[list(channels)]
        if picked.size == 0:
            raise CpgmotionError(f"no channels to tabulate for {method}")
        worst = int(np.argmax(picked))
        rows.append(
            FitErrorRow(
                method,
                int(parameters),
                float(np.sqrt(np.mean(picked**2))),
                float(picked[worst]),
                worst if channels is None else int(list(channels)[worst]),
            )
        )
    return sorted(rows, key=lambda r: (r.parameters, r.method))
