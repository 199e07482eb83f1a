"""Foot metrics by their published definitions: weighted foot sliding (EgoEgo, CHOIS),
skating ratio (guided motion diffusion, GMD), physical foot contact (EDGE's PFC) and
foot penetration.

Inputs are world positions in metres, ``feet`` of shape (frames, 4, 3) with the joints in
the order of :data:`FOOT_ROLES` (left ankle, left toe, right ankle, right toe), ``root``
(frames, 3) for PFC, at ``fps`` frames per second with ``up`` the vertical axis (1 in
BVH). Sliding, skating and PFC first resample the positions to their own rate by linear
interpolation in time (frames at ``k / rate`` s up to the last input frame's time). Heights are taken
above the floor: by default :func:`floor_height`, the 5th percentile over the frames of
the lowest of the four foot joints' heights (at the input rate); the metrics with
heights (all but PFC) take an optional ``floor`` (m) instead.

- **Weighted foot sliding** (EgoEgo's ``compute_foot_sliding_for_smpl``, reused by
  CHOIS), at 30 fps: for each of the four joints, with ``H`` 8 cm for an ankle and 4 cm
  for a toe, the sum over frames ``t`` with height ``h_t < H`` of the horizontal
  displacement from frame ``t`` to ``t + 1`` times ``2 - 2^(h_t / H)``, divided by the
  number of frames (not of displacements), in mm per frame; the four averaged. As
  published the weight is not clamped: it exceeds 1 below the floor (up to 2).
- **Skating ratio** (GMD's ``calculate_skating_ratio``), at 20 fps, toes only: a toe is
  in contact from frame ``t`` to ``t + 1`` when it is under 5 cm at both, and skates
  there when in contact and its horizontal speed ``|p_{t+1} - p_t| * 20`` exceeds
  0.5 m/s, both itself and averaged over 5 such speeds centred on ``t`` (zeros beyond
  either end, as ``scipy.ndimage.uniform_filter1d(mode="constant")`` pads); the share of
  the ``frames - 1`` steps in which either toe skates.
- **Physical foot contact** (EDGE's ``calc_physical_score``), at 30 fps: the root's
  acceleration by second differences (m/s^2), its upward component clamped at 0, its
  norm divided by its largest value over the take; each foot's horizontal speed as the
  displacement per frame (m per 30 fps frame, as the code has it, not per second) of
  the slower of its ankle and toe, from frame ``t - 1`` to ``t``; the score is the mean
  over frames of left speed x right speed x normalised root acceleration, times 10,000
  (the scale EDGE reports). Lower is better: some foot is still whenever the body
  accelerates.
- **Foot penetration**: the share of the input frames (no resampling: it is a share of
  time) in which a foot joint is more than 1 cm under the floor.

Where this differs from the published code: the published metrics take SMPL joints of
data sets already at their rate and, for GMD, already put on the floor (HumanML3D sets
the lowest joint of a sequence to height 0); EgoEgo estimates the floor by clustering
still toe heights (DBSCAN). Here every metric measures above one floor, the 5th
percentile of the lowest foot joint, so that the four are taken on the same ground and a
few glitched frames do not move it; the joints are the skeleton's own ankles and toes
(found by the core's roles), not SMPL's; and EDGE's root acceleration divided by a
largest value of 0 (a root that never accelerates) gives a score of 0 here, not NaN.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt
from scipy.ndimage import uniform_filter1d

from .._native import CpgmotionError, Motion, read_bvh
from ._inputs import FloatArray, check_fps, check_up, finite_positions, horizontal_norm, positive_number

#: The foot joints, by the core's role names, in the order of ``feet``'s second axis.
FOOT_ROLES = ("ankle_l", "toe_l", "ankle_r", "toe_r")
#: The root whose acceleration PFC weighs.
ROOT_ROLE = "pelvis"
#: Percentile of the lowest foot joint's height that is the floor.
FLOOR_PERCENTILE = 5.0

#: Weighted foot sliding: rate, fps; height thresholds of the ankles and toes, m.
SLIDING_FPS = 30.0
ANKLE_HEIGHT, TOE_HEIGHT = 0.08, 0.04
#: Skating ratio: rate, fps; contact height, m; speed, m/s; averaging window, frames.
SKATING_FPS = 20.0
SKATING_HEIGHT, SKATING_SPEED, SKATING_WINDOW = 0.05, 0.5, 5
#: PFC: rate, fps; the scale it is reported at.
PFC_FPS = 30.0
PFC_SCALE = 10_000.0
#: Foot penetration: depth under the floor that counts, m.
PENETRATION_DEPTH = 0.01

_FEET_SHAPE = "(frames >= 2, 4, 3): left ankle, left toe, right ankle, right toe"


@dataclass(frozen=True)
class FootMetrics:
    """The four foot metrics of one motion.

    Attributes
    ----------
    sliding : float
        Weighted foot sliding, mm per frame at 30 fps.
    skating : float
        Skating ratio: share of the 20 fps steps with a toe skating.
    pfc : float
        Physical foot contact (x 10,000; lower is better).
    penetration : float
        Share of the frames with a foot joint more than 1 cm under the floor.
    floor : float
        The floor the heights were taken above, m on the up axis.
    """

    sliding: float
    skating: float
    pfc: float
    penetration: float
    floor: float


def _feet(feet: npt.ArrayLike, fps: float, up: int) -> FloatArray:
    p = finite_positions(feet, (None, 4, 3), _FEET_SHAPE)
    check_up(up)
    check_fps(fps)
    return p


def resample(positions: FloatArray, fps: float, rate: float) -> FloatArray:
    """``positions`` (frames, ...) at ``fps`` linearly interpolated at ``k / rate`` s,
    ``k = 0 .. floor((frames - 1) * rate / fps)``: shape (that + 1, ...)."""
    frames = positions.shape[0]
    if rate == fps:
        return positions
    # A tolerance so that a last frame at exactly k / rate s is not lost to rounding.
    count = math.floor((frames - 1) / fps * rate + 1e-9) + 1
    times = np.arange(frames) / fps
    flat = positions.reshape(frames, -1)
    # np.interp per column: exact on a still joint (a spline's evaluation is not).
    out = np.column_stack([np.interp(np.arange(count) / rate, times, c) for c in flat.T])
    return out.reshape((count, *positions.shape[1:]))


def _at_rate(p: FloatArray, fps: float, rate: float, least: int, what: str) -> FloatArray:
    out = resample(p, fps, rate)
    if out.shape[0] < least:
        raise CpgmotionError(
            f"too short for the {what}: {(p.shape[0] - 1) / fps:.4g} s (at least {(least - 1) / rate:.4g} s)"
        )
    return out


def floor_height(feet: npt.ArrayLike, up: int = 1) -> float:
    """The floor under ``feet`` (frames, 4, 3), m: the :data:`FLOOR_PERCENTILE`-th
    percentile over the frames of the lowest foot joint's height."""
    p = finite_positions(feet, (None, 4, 3), _FEET_SHAPE)
    check_up(up)
    return float(np.percentile(p[:, :, up].min(axis=1), FLOOR_PERCENTILE))


def _floor(p: FloatArray, up: int, floor: float | None) -> float:
    if floor is None:
        return floor_height(p, up)
    if not math.isfinite(floor):
        raise CpgmotionError(f"invalid floor height: {floor} (expected a finite number of metres)")
    return float(floor)


def foot_sliding(feet: npt.ArrayLike, fps: float, up: int = 1, floor: float | None = None) -> float:
    """Weighted foot sliding of ``feet`` (frames, 4, 3), m, at ``fps``: mm per frame at
    30 fps, the four joints averaged (module docstring)."""
    p = _feet(feet, fps, up)
    ground = _floor(p, up, floor)
    q = _at_rate(p, fps, SLIDING_FPS, 2, "foot sliding")
    height = q[:-1, :, up] - ground  # (frames - 1, 4): at the start of each step
    step = horizontal_norm(q[1:] - q[:-1], up)
    limit = np.array([ANKLE_HEIGHT, TOE_HEIGHT, ANKLE_HEIGHT, TOE_HEIGHT])
    weighted = np.where(height < limit, step * (2.0 - 2.0 ** (height / limit)), 0.0)
    return float(1000.0 * weighted.sum(axis=0).mean() / q.shape[0])


def skating_ratio(feet: npt.ArrayLike, fps: float, up: int = 1, floor: float | None = None) -> float:
    """Skating ratio of the toes of ``feet`` (frames, 4, 3), m, at ``fps``: the share of
    the 20 fps steps in which either toe skates (module docstring)."""
    p = _feet(feet, fps, up)
    ground = _floor(p, up, floor)
    toes = _at_rate(p, fps, SKATING_FPS, 2, "skating ratio")[:, [1, 3]]
    speed = horizontal_norm(toes[1:] - toes[:-1], up) * SKATING_FPS  # (steps, 2)
    mean_speed = uniform_filter1d(speed, size=SKATING_WINDOW, axis=0, mode="constant", origin=0)
    low = toes[:, :, up] - ground < SKATING_HEIGHT
    skating = low[:-1] & low[1:] & (speed > SKATING_SPEED) & (mean_speed > SKATING_SPEED)
    return float(skating.any(axis=1).mean())


def physical_foot_contact(feet: npt.ArrayLike, root: npt.ArrayLike, fps: float, up: int = 1) -> float:
    """EDGE's PFC of ``feet`` (frames, 4, 3) and ``root`` (frames, 3), m, at ``fps``:
    x 10,000, lower is better (module docstring; it has no heights, so no floor)."""
    p = _feet(feet, fps, up)
    r = finite_positions(root, (p.shape[0], 3), f"({p.shape[0]}, 3), as many frames as the feet", "root positions")
    both = _at_rate(np.concatenate([p, r[:, None, :]], axis=1), fps, PFC_FPS, 3, "physical foot contact")
    acceleration = np.diff(both[:, 4], n=2, axis=0) * PFC_FPS**2  # (frames - 2, 3)
    acceleration[:, up] = np.maximum(acceleration[:, up], 0.0)
    size = np.linalg.norm(acceleration, axis=1)
    if size.max() == 0.0:
        return 0.0
    step = horizontal_norm(both[2:, :4] - both[1:-1, :4], up)  # (frames - 2, 4)
    left, right = step[:, :2].min(axis=1), step[:, 2:].min(axis=1)
    return float(PFC_SCALE * np.mean(left * right * size / size.max()))


def foot_penetration(feet: npt.ArrayLike, fps: float, up: int = 1, floor: float | None = None) -> float:
    """Share of the frames of ``feet`` (frames, 4, 3), m, in which a foot joint is more
    than :data:`PENETRATION_DEPTH` under the floor."""
    p = _feet(feet, fps, up)
    ground = _floor(p, up, floor)
    return float((p[:, :, up].min(axis=1) < ground - PENETRATION_DEPTH).mean())


def foot_metrics(feet: npt.ArrayLike, root: npt.ArrayLike, fps: float, up: int = 1) -> FootMetrics:
    """The four metrics of ``feet`` (frames, 4, 3) and ``root`` (frames, 3), m, at
    ``fps``, above one floor (:func:`floor_height`)."""
    p = _feet(feet, fps, up)
    ground = floor_height(p, up)
    return FootMetrics(
        sliding=foot_sliding(p, fps, up, ground),
        skating=skating_ratio(p, fps, up, ground),
        pfc=physical_foot_contact(p, root, fps, up),
        penetration=foot_penetration(p, fps, up, ground),
        floor=ground,
    )


def guessed_unit(motion: Motion, name: str = "motion") -> float:
    """Metres per file unit of ``motion``, as the core guesses it from the legs; a
    skeleton no known unit makes an adult's raises one line prefixed with ``name``."""
    unit = motion.length_unit()
    if unit is None:
        raise CpgmotionError(f"{name}: no length unit makes its legs an adult's: give the metres per file unit")
    return float(unit["metres"])


def motion_foot_metrics(motion: Motion, unit: float | None = None, name: str = "motion") -> FootMetrics:
    """The four metrics of a BVH motion (a capture or a take) whose lengths are ``unit``
    m per file unit (CMU: 0.056444; None: the unit the core guesses from the legs): its
    ankles, toes and pelvis found by the core's roles, posed by the core's forward
    kinematics, Y up, without a T-pose first frame. ``name`` (the file) prefixes an
    error."""
    scale = positive_number(guessed_unit(motion, name) if unit is None else unit, "length unit", " m per file unit")
    roles = dict(motion.roles())
    missing = [r for r in (*FOOT_ROLES, ROOT_ROLE) if r not in roles]
    if missing:
        raise CpgmotionError(
            f"{name}: no joint found for the role{'s' if len(missing) > 1 else ''} {', '.join(missing)}"
        )
    names = motion.joint_names
    columns = [names.index(roles[r]) for r in (*FOOT_ROLES, ROOT_ROLE)]
    first = 1 if motion.frames >= 2 and motion.inspect()["t_pose"] else 0
    positions = np.asarray(motion.world_positions())[first:, columns] * scale
    try:
        return foot_metrics(positions[:, :4], positions[:, 4], motion.fps)
    except CpgmotionError as e:
        raise CpgmotionError(f"{name}: {e}") from None


def bvh_foot_metrics(path: str | Path, unit: float | None = None) -> FootMetrics:
    """The four metrics of the BVH file at ``path`` (:func:`motion_foot_metrics`; None:
    the guessed unit); a file the core cannot read raises its one-line ``PATH:LINE:
    problem``."""
    if unit is not None:
        positive_number(unit, "length unit", " m per file unit")
    return motion_foot_metrics(read_bvh(str(path)), unit, str(path))
