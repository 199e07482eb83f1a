"""Checks and helpers the foot metrics share (:mod:`.skate`, :mod:`.feet`)."""

from __future__ import annotations

import math

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError

FloatArray = npt.NDArray[np.float64]


def finite_positions(
    positions: npt.ArrayLike, shape: tuple[int | None, ...], expected: str, what: str = "foot positions"
) -> FloatArray:
    """``positions`` as floats, refused unless its shape matches ``shape`` (None: any
    size; the first axis, frames, at least 2) and every value is finite; ``expected``
    describes the shape and ``what`` the array for the message."""
    p = np.asarray(positions, dtype=float)
    fits = p.ndim == len(shape) and all(s is None or n == s for n, s in zip(p.shape, shape))
    if not fits or p.shape[0] < 2:
        raise CpgmotionError(f"invalid {what}: shape {p.shape} (expected {expected})")
    if not np.all(np.isfinite(p)):
        raise CpgmotionError(f"invalid {what}: not every value is finite")
    return p


def check_up(up: int) -> None:
    """Refuses an up axis other than 0, 1 or 2."""
    if up not in (0, 1, 2):
        raise CpgmotionError(f"invalid up axis {up} (expected 0, 1 or 2)")


def positive_number(value: float, what: str, unit: str = "") -> float:
    """``value`` as a float, refused unless it is a finite number above 0 (``what`` and
    ``unit`` name it in the message)."""
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = math.nan
    if not (math.isfinite(number) and number > 0):
        raise CpgmotionError(f"invalid {what}: {value}{unit} (expected > 0)")
    return number


def check_fps(fps: float) -> None:
    """Refuses a frame rate that is not a finite number above 0."""
    positive_number(fps, "frames per second")


def horizontal_norm(vectors: FloatArray, up: int) -> FloatArray:
    """Length of ``vectors`` (..., 3) in the ground plane (without the ``up`` axis)."""
    return np.linalg.norm(np.delete(vectors, up, axis=-1), axis=-1)
