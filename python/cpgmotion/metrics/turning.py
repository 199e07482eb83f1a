"""Turning measurements of a walk: per turning stretch its ground speed, turn radius and
yaw rate, the pelvis's yaw oscillation about the direction of travel, the trunk's lean
into the turn and the inner/outer stride ratio (docs/turning.md has the maths and the
sources).

Inputs are world positions in metres, ``joints`` of shape (frames, 8, 3) with the joints
in the order of :data:`TURNING_ROLES` (pelvis, left and right hip, neck, left ankle, left
toe, right ankle, right toe), at ``fps`` frames per second with ``up`` the vertical axis
(1 in BVH). Headings are measured in the ground plane, in degrees, counter-clockwise seen
from above (with Y up: from +Z toward +X, the player's ``atan2(dx, dz)``), so a positive
yaw rate is a left turn.

- **Contacts and the gait cycle**: a foot is planted at a frame when its toe is under
  5 cm above the floor and its horizontal speed (central differences) is at most
  0.5 m/s: the contact height and skating speed of the foot metrics' skating ratio
  (planted is in contact and not skating), above their floor (the 5th percentile of the
  lowest foot joint). A contact is a run of planted frames (runs less than 0.2 s apart
  joined: no swing is that short) lasting at least 0.1 s and cut by neither end of the
  motion, placed at the toe's mean ground position over the run. The gait cycle (stride period) ``T``
  is the median time between successive contacts of the same foot, ``N`` = round(T fps)
  frames (below, ``T`` stands for ``N / fps``, the time between the path's samples).
- **The path**: the pelvis's ground position once per cycle, ``q_k`` at frame ``k N``,
  so that its sway and bob (periodic over a stride) drop out; chord ``k`` is ``q_{k+1} -
  q_k``, its heading ``psi_k``, its speed ``|chord| / T``. A chord walks when its speed
  is at least 0.2 m/s and at least 75% of the median speed of the chords above 0.2 m/s
  (starting and stopping are not steady walking); the turn per cycle is ``alpha_k =
  psi_{k+1} - psi_k``.
- **Turning stretches**: runs of at least two successive turns per cycle of one sign
  with ``|alpha_k| / T`` at least 10 deg/s, between walking chords. The walk as a whole
  is the longest run of walking chords (at least two).
- Over a stretch of chords ``i .. J``: the **yaw rate** ``omega = (psi_J - psi_i) / ((J
  - i) T)``; the chords of a circle of radius ``r`` turning ``a = |omega| T`` per cycle
  are ``2 r sin(a / 2)`` long, so the **speed** is ``v = mean |chord| / T * (a / 2) /
  sin(a / 2)`` (the arc, not the chord) and the **radius** ``r = v / |omega|`` (infinite
  on a straight stretch).
- Between the middles of chords ``i`` and ``J`` (``J - i`` whole cycles) the direction of
  travel ``psi(t)`` is the chords' heading interpolated linearly at their middle times:
  the **pelvis yaw amplitude** is half the peak-to-peak, per cycle, of the pelvis's
  facing (perpendicular to the hip-to-hip line) minus ``psi(t)``, less the line from
  its value at the cycle's first frame to that at the next cycle's first (so a drift of
  the facing against the path within a cycle does not count), averaged over the cycles; the **lean** is the mean tilt of the pelvis-to-neck line from vertical toward
  the turn's centre (positive into the turn; on a stretch that does not turn, toward the
  left).
- **Strides**: the distance between successive contacts of one foot (0.5 to 1.5 ``T``
  apart) whose first contact starts within the stretch's frames; the inner foot is on the
  turn's side (left for a positive yaw rate), and the **stride ratio** is the inner foot's
  mean stride over the outer's.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import numpy.typing as npt

from .._native import CpgmotionError, Motion, read_bvh
from ._inputs import FloatArray, check_fps, check_up, finite_positions, positive_number
from .feet import SKATING_HEIGHT, SKATING_SPEED, floor_height, guessed_unit

#: The joints, by the core's role names, in the order of ``joints``'s second axis.
TURNING_ROLES = ("pelvis", "hip_l", "hip_r", "neck", "ankle_l", "toe_l", "ankle_r", "toe_r")
#: A planted toe: under this height above the floor (m) and at most this speed (m/s).
CONTACT_HEIGHT, CONTACT_SPEED = SKATING_HEIGHT, SKATING_SPEED
#: A contact lasts at least this long, s (shorter runs of planted frames are noise).
MIN_CONTACT = 0.1
#: Runs of planted frames closer than this, s, are one contact (no swing is that short).
MIN_SWING = 0.2
#: A chord walks at this speed or above, m/s, and at this share or more of the median
#: speed of those that do (the cycles of starting and stopping are not steady walking).
WALK_SPEED, STEADY_SHARE = 0.2, 0.75
#: A cycle turns at this yaw rate or above, deg/s.
TURN_RATE = 10.0
#: A turning stretch has at least this many turns per cycle in a row.
MIN_TURNS = 2
#: Successive contacts of a foot are one stride when this many cycles apart, at least
#: and at most (outside, a contact was missed or the walk paused).
MIN_STRIDE_CYCLES, MAX_STRIDE_CYCLES = 0.5, 1.5

_JOINTS_SHAPE = "(frames >= 2, 8, 3): pelvis, hip_l, hip_r, neck, ankle_l, toe_l, ankle_r, toe_r"


@dataclass(frozen=True)
class Stretch:
    """The turning measurements of one stretch of a walk.

    Attributes
    ----------
    start, end : float
        The stretch's first and last frame's time, s (frames of the given positions).
    cycles : int
        Whole gait cycles the pelvis yaw and the lean are taken over.
    speed : float
        Ground speed of the pelvis's path, m/s.
    radius : float
        Turn radius, m (``inf`` when the stretch does not turn).
    yaw_rate : float
        Mean rate of change of the direction of travel, deg/s (positive: a left turn).
    pelvis_yaw : float
        Pelvis yaw amplitude about the direction of travel, deg (half peak-to-peak).
    lean : float
        Mean tilt of the trunk toward the turn's centre, deg (positive: into the turn).
    inner_stride, outer_stride : float
        Mean stride lengths of the foot on the turn's side and of the other, m.
    stride_ratio : float
        ``inner_stride / outer_stride``.
    """

    start: float
    end: float
    cycles: int
    speed: float
    radius: float
    yaw_rate: float
    pelvis_yaw: float
    lean: float
    inner_stride: float
    outer_stride: float
    stride_ratio: float

    @property
    def side(self) -> str:
        """The side the stretch turns to: "left" (a yaw rate of 0 too) or "right"."""
        return "left" if self.yaw_rate >= 0 else "right"


@dataclass(frozen=True)
class TurningMetrics:
    """The turning measurements of a walk.

    Attributes
    ----------
    period : float
        The gait cycle (stride period), s.
    walk : Stretch
        The walk as a whole: its longest run of walking cycles.
    turns : tuple[Stretch, ...]
        Its turning stretches, in time order.
    """

    period: float
    walk: Stretch
    turns: tuple[Stretch, ...]


@dataclass(frozen=True)
class _Contact:
    start: int  # first planted frame
    position: FloatArray  # mean toe position over the contact, (3,)


def _ground_axes(up: int) -> tuple[int, int]:
    # The two ground axes in cyclic order after ``up``: (z, x) for Y up, so that
    # atan2(second, first) is the heading counter-clockwise seen from above.
    return (up + 1) % 3, (up + 2) % 3


def _heading(vectors: FloatArray, up: int) -> FloatArray:
    first, second = _ground_axes(up)
    return np.arctan2(vectors[..., second], vectors[..., first])


def _left(heading: FloatArray, up: int) -> FloatArray:
    """Unit ground vectors (..., 3) to the left of ``heading`` (radians)."""
    first, second = _ground_axes(up)
    out = np.zeros((*np.shape(heading), 3))
    out[..., first] = -np.sin(heading)
    out[..., second] = np.cos(heading)
    return out


def _runs(mask: npt.NDArray[np.bool_]) -> list[tuple[int, int]]:
    """Maximal runs of True in ``mask`` as (first, last) indices."""
    edges = np.flatnonzero(np.diff(np.concatenate([[0], mask.astype(np.int8), [0]])))
    return [(int(a), int(b) - 1) for a, b in zip(edges[::2], edges[1::2])]


def _contacts(toe: FloatArray, fps: float, up: int, floor: float) -> list[_Contact]:
    first, second = _ground_axes(up)
    velocity = np.gradient(toe, 1.0 / fps, axis=0)
    speed = np.hypot(velocity[:, first], velocity[:, second])
    planted = (toe[:, up] - floor < CONTACT_HEIGHT) & (speed <= CONTACT_SPEED)
    runs = _runs(planted)
    # A foot cannot swing in less than MIN_SWING: shorter gaps split one contact.
    merged: list[list[int]] = []
    for a, b in runs:
        if merged and a - merged[-1][1] - 1 < MIN_SWING * fps:
            merged[-1][1] = b
        else:
            merged.append([a, b])
    frames = toe.shape[0]
    return [
        _Contact(a, toe[a : b + 1].mean(axis=0))
        for a, b in merged
        # A contact cut by either end of the motion has no whole position.
        if b - a + 1 >= MIN_CONTACT * fps - 1e-9 and a > 0 and b < frames - 1
    ]


def _period(left: list[_Contact], right: list[_Contact], fps: float) -> float:
    gaps = [b.start - a.start for foot in (left, right) for a, b in zip(foot, foot[1:])]
    if not gaps:
        raise CpgmotionError("no gait cycle: no foot has two contacts (a toe under 5 cm and still)")
    return float(np.median(gaps)) / fps


def _strides(contacts: list[_Contact], start: int, end: int, frames_per_cycle: int, up: int) -> list[float]:
    first, second = _ground_axes(up)
    return [
        float(math.hypot(*(b.position - a.position)[[first, second]]))
        for a, b in zip(contacts, contacts[1:])
        if start <= a.start <= end
        and MIN_STRIDE_CYCLES * frames_per_cycle <= b.start - a.start <= MAX_STRIDE_CYCLES * frames_per_cycle
    ]


class _Walk:
    """A walk's contacts, gait cycle and once-per-cycle path."""

    def __init__(self, p: FloatArray, fps: float, up: int) -> None:
        self.p, self.fps, self.up = p, fps, up
        floor = floor_height(p[:, 4:], up)
        self.left = _contacts(p[:, 5], fps, up, floor)
        self.right = _contacts(p[:, 7], fps, up, floor)
        self.period = _period(self.left, self.right, fps)
        self.n = max(round(self.period * fps), 1)
        self.step = self.n / fps  # the time between the path's samples, s
        q = p[:: self.n, 0]
        if q.shape[0] < 3:
            raise CpgmotionError(
                f"too short for the turning measurements: {(p.shape[0] - 1) / fps:.4g} s"
                f" (at least 2 gait cycles of {self.period:.4g} s)"
            )
        chords = np.diff(q, axis=0)
        first, second = _ground_axes(up)
        self.length = np.hypot(chords[:, first], chords[:, second])
        self.psi = np.unwrap(_heading(chords, up))
        speed = self.length / self.step
        moving = speed >= WALK_SPEED
        self.walking = moving & (speed >= STEADY_SHARE * np.median(speed[moving])) if moving.any() else moving

    def stretches(self) -> tuple[tuple[int, int], list[tuple[int, int]]]:
        """The longest run of walking chords and the turning stretches, as (first, last)
        chord indices."""
        walks = [r for r in _runs(self.walking) if r[1] > r[0]]
        if not walks:
            raise CpgmotionError(
                f"no walk: fewer than 2 cycles in a row at {WALK_SPEED} m/s or more (gait cycle {self.period:.4g} s)"
            )
        walk = max(walks, key=lambda r: r[1] - r[0])
        rate = np.degrees(np.diff(self.psi)) / self.step
        both = self.walking[:-1] & self.walking[1:]
        turns = []
        for sign in (1.0, -1.0):
            turns += [(a, b + 1) for a, b in _runs(both & (sign * rate >= TURN_RATE)) if b - a + 1 >= MIN_TURNS]
        return walk, sorted(turns)

    def measure(self, i: int, last: int) -> Stretch:
        """The measurements over chords ``i .. last`` (at least 2)."""
        p, fps, up, n, step = self.p, self.fps, self.up, self.n, self.step
        turned = float(self.psi[last] - self.psi[i])
        omega = turned / ((last - i) * step)  # rad/s
        a = abs(omega) * step
        arc = 1.0 if a == 0.0 else (a / 2) / math.sin(a / 2)
        speed = float(self.length[i : last + 1].mean()) / step * arc
        radius = math.inf if omega == 0.0 else speed / abs(omega)
        # Whole cycles between the middles of the first and last chords.
        begin, cycles = round((i + 0.5) * n), last - i
        frames = np.arange(begin, begin + cycles * n + 1)  # with the frame ending the last cycle
        psi = np.interp(frames, (np.arange(i, last + 1) + 0.5) * n, self.psi[i : last + 1])
        facing = _heading(np.cross(p[frames, 1] - p[frames, 2], np.eye(3)[up]), up)  # left x up: forward
        offset = np.unwrap(np.angle(np.exp(1j * (facing - psi))))
        # Each cycle from its first frame to the next cycle's first, less the line between
        # the two: a periodic yaw is kept whole, a drift within the cycle taken out.
        cycle = offset[np.arange(cycles)[:, None] * n + np.arange(n + 1)]
        cycle = cycle - (cycle[:, -1:] - cycle[:, :1]) * np.arange(n + 1) / n
        pelvis_yaw = float(np.degrees(np.mean(np.ptp(cycle, axis=1) / 2)))
        frames, psi = frames[:-1], psi[:-1]
        trunk = p[frames, 3] - p[frames, 0]
        centre = (1.0 if omega >= 0 else -1.0) * _left(psi, up)
        lean = float(np.degrees(np.mean(np.arctan2(np.sum(trunk * centre, axis=1), trunk[:, up]))))
        start, end = i * n, (last + 1) * n
        inner, outer = (self.left, self.right) if omega >= 0 else (self.right, self.left)
        strides = [_strides(foot, start, end, n, up) for foot in (inner, outer)]
        for side, foot in zip(("inner", "outer"), strides):
            if not foot:
                raise CpgmotionError(f"no stride of the {side} foot between {start / fps:.4g} s and {end / fps:.4g} s")
        inner_stride, outer_stride = (float(np.mean(s)) for s in strides)
        return Stretch(
            start=start / fps,
            end=end / fps,
            cycles=cycles,
            speed=speed,
            radius=radius,
            yaw_rate=math.degrees(omega),
            pelvis_yaw=pelvis_yaw,
            lean=lean,
            inner_stride=inner_stride,
            outer_stride=outer_stride,
            stride_ratio=inner_stride / outer_stride,
        )


def turning_metrics(joints: npt.ArrayLike, fps: float, up: int = 1) -> TurningMetrics:
    """The turning measurements of ``joints`` (frames, 8, 3), m, in the order of
    :data:`TURNING_ROLES`, at ``fps`` with ``up`` vertical (module docstring)."""
    p = finite_positions(joints, (None, 8, 3), _JOINTS_SHAPE, "joint positions")
    check_up(up)
    check_fps(fps)
    walk = _Walk(p, float(fps), up)
    whole, turns = walk.stretches()
    return TurningMetrics(
        period=walk.period,
        walk=walk.measure(*whole),
        turns=tuple(walk.measure(a, b) for a, b in turns),
    )


def motion_turning_metrics(motion: Motion, unit: float | None = None, name: str = "motion") -> TurningMetrics:
    """The turning measurements of a BVH motion whose lengths are ``unit`` m per file
    unit (CMU: 0.056444; None: the unit the core guesses from the legs): its joints of
    :data:`TURNING_ROLES` found by the core's roles, posed by the core's forward
    kinematics, Y up, without a T-pose first frame (times count from the frame after
    it). ``name`` (the file) prefixes an error."""
    scale = positive_number(guessed_unit(motion, name) if unit is None else unit, "length unit", " m per file unit")
    roles = dict(motion.roles())
    missing = [r for r in TURNING_ROLES if r not in roles]
    if missing:
        raise CpgmotionError(
            f"{name}: no joint found for the role{'s' if len(missing) > 1 else ''} {', '.join(missing)}"
        )
    names = motion.joint_names
    columns = [names.index(roles[r]) for r in TURNING_ROLES]
    first = 1 if motion.frames >= 2 and motion.inspect()["t_pose"] else 0
    positions = np.asarray(motion.world_positions())[first:, columns] * scale
    try:
        return turning_metrics(positions, motion.fps)
    except CpgmotionError as e:
        raise CpgmotionError(f"{name}: {e}") from None


def bvh_turning_metrics(path: str | Path, unit: float | None = None) -> TurningMetrics:
    """The turning measurements of the BVH file at ``path``
    (:func:`motion_turning_metrics`; None: the guessed unit); a file the core cannot
    read raises its one-line ``PATH:LINE: problem``."""
    if unit is not None:
        positive_number(unit, "length unit", " m per file unit")
    return motion_turning_metrics(read_bvh(str(path)), unit, str(path))
