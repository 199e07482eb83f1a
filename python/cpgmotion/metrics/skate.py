"""Foot skate: how fast a foot slides horizontally while it should be planted.

A foot is in contact at a frame when it is low and not moving vertically:

    height - ground <= height_tolerance   and   |vertical speed| <= vertical_speed_tolerance

with, by default, ``ground`` its lowest height in the take, ``height_tolerance`` 10% of
its vertical range and ``vertical_speed_tolerance`` 10% of its peak vertical speed (so
the defaults work in any length unit; pass absolute values to compare takes). Speeds are
central differences of the positions (one-sided at the ends), file units per s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import numpy.typing as npt

from ._inputs import FloatArray, check_fps, check_up, finite_positions, horizontal_norm

BoolArray = npt.NDArray[np.bool_]

#: Default tolerances, as fractions of the foot's vertical range and peak vertical speed.
HEIGHT_FRACTION = 0.1
VERTICAL_SPEED_FRACTION = 0.1


@dataclass(frozen=True)
class FootSkate:
    """Horizontal speed of a foot while in contact.

    Attributes
    ----------
    mean_speed : float
        Mean over the contact frames, units/s (0 without contact).
    peak_speed : float
        Largest over the contact frames, units/s (0 without contact).
    contact_fraction : float
        Share of the frames in contact.
    """

    mean_speed: float
    peak_speed: float
    contact_fraction: float


def _velocities(positions: npt.ArrayLike, fps: float, up: int) -> tuple[FloatArray, FloatArray]:
    p = finite_positions(positions, (None, 3), "(frames >= 2, 3)")
    check_up(up)
    check_fps(fps)
    return p, np.gradient(p, 1.0 / fps, axis=0)


def foot_contacts(
    positions: npt.ArrayLike,
    fps: float,
    up: int = 1,
    ground: float | None = None,
    height_tolerance: float | None = None,
    vertical_speed_tolerance: float | None = None,
) -> BoolArray:
    """Contact at each frame of a foot's world ``positions`` (frames, 3), file units, at
    ``fps``; ``up`` is the vertical axis (1 in BVH). Shape (frames,)."""
    p, v = _velocities(positions, fps, up)
    height = p[:, up]
    ground = float(height.min()) if ground is None else float(ground)
    if height_tolerance is None:
        height_tolerance = HEIGHT_FRACTION * float(np.ptp(height))
    if vertical_speed_tolerance is None:
        vertical_speed_tolerance = VERTICAL_SPEED_FRACTION * float(np.abs(v[:, up]).max())
    return (height - ground <= height_tolerance) & (np.abs(v[:, up]) <= vertical_speed_tolerance)


def foot_skate(
    positions: npt.ArrayLike,
    fps: float,
    up: int = 1,
    ground: float | None = None,
    height_tolerance: float | None = None,
    vertical_speed_tolerance: float | None = None,
) -> FootSkate:
    """Horizontal speed of a foot (``positions`` (frames, 3), file units, at ``fps``)
    over the frames of :func:`foot_contacts`: units per s."""
    p, v = _velocities(positions, fps, up)
    contact = foot_contacts(p, fps, up, ground, height_tolerance, vertical_speed_tolerance)
    horizontal = horizontal_norm(v, up)
    if not contact.any():
        return FootSkate(0.0, 0.0, 0.0)
    return FootSkate(float(horizontal[contact].mean()), float(horizontal[contact].max()), float(contact.mean()))
