"""The turning measurements (cpgmotion.metrics.turning) on constructed walks whose answers
are derived here (a figure walking a circle of known radius and speed, with a known lean,
pelvis yaw oscillation and foot placement), on bad input, and on the shared captures."""

import math
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError
from cpgmotion.metrics import bvh_turning_metrics, turning_metrics

MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
needs_mocap = pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")
FIGURE8 = MOCAP / "noncyclic" / "cmu_91_62_walk_figure8.bvh"
#: Metres per CMU length unit.
CMU_UNIT = 0.056444
UP = np.array([0.0, 1.0, 0.0])


def forward(psi):
    """Unit ground vectors (..., 3) of heading ``psi`` (rad), Y up: from +Z toward +X."""
    return np.stack([np.sin(psi), np.zeros_like(psi), np.cos(psi)], axis=-1)


def left(psi):
    """Unit ground vectors (..., 3) to the left of heading ``psi``: up x forward."""
    return np.stack([np.cos(psi), np.zeros_like(psi), -np.sin(psi)], axis=-1)


def circle_walk(
    radius=2.0,
    speed=1.2,
    turn=1,
    lean=0.0,
    pelvis_yaw=0.0,
    sway=0.0,
    half_width=0.1,
    period=1.0,
    fps=120.0,
    cycles=8,
):
    """(frames, 8, 3) joints of a figure walking at ``speed`` m/s on a circle of
    ``radius`` m (None: a straight line along +Z) turning left (``turn`` 1) or right
    (-1), with the pelvis swaying ``sway`` m sideways and yawing ``pelvis_yaw`` degrees
    (both sinusoids over a stride, at 0 at the start of each stride), the neck leaning
    ``lean`` degrees toward the centre (to the left when straight), and the feet
    ``half_width`` m either side of the path, each planted for 60% of a ``period`` s
    stride at mid-stance's place on its own circle, lifted 15 cm between."""
    t = np.arange(round(cycles * period * fps) + 1) / fps
    omega = 0.0 if radius is None else turn * speed / radius
    psi = omega * t

    def on_path(time, lateral):
        """Ground points at ``lateral`` m to the left of the path at ``time``."""
        heading, lateral = omega * time, np.asarray(lateral)[..., None]
        if radius is None:
            return speed * time[..., None] * forward(heading) + lateral * left(heading)
        return -(turn * radius - lateral) * left(heading)  # the centre at the origin

    phase = 2 * math.pi * t / period
    pelvis = on_path(t, sway * np.sin(phase)) + 0.9 * UP
    facing = psi + math.radians(pelvis_yaw) * np.sin(phase)
    centre = (1.0 if radius is None else turn) * left(psi)
    neck = pelvis + 0.5 * (math.cos(math.radians(lean)) * UP + math.sin(math.radians(lean)) * centre)
    joints = [pelvis, pelvis + half_width * left(facing), pelvis - half_width * left(facing), neck]
    for side, delay in ((1, 0.1), (-1, 0.1 + period / 2)):
        k = np.floor((t - delay) / period)
        local = (t - delay - k * period) / period  # 0 .. 1 through the stride
        here = on_path(delay + (k + 0.3) * period, side * half_width)
        there = on_path(delay + (k + 1.3) * period, side * half_width)
        swing = np.clip((local - 0.6) / 0.4, 0.0, 1.0)
        # Lifted above the contact height before moving, put down after.
        moved = np.clip((swing - 0.25) / 0.5, 0.0, 1.0)
        moved = moved * moved * (3 - 2 * moved)
        toe = here + (there - here) * moved[:, None] + (0.15 * np.sin(math.pi * swing))[:, None] * UP
        joints += [toe + 0.08 * UP, toe]
    return np.stack(joints, axis=1), fps


def chord(radius, speed, period):
    """The length of a circle's chord walked in one ``period`` at ``speed``."""
    return 2 * radius * math.sin(speed * period / radius / 2) if radius else speed * period


# --- constructed walks ------------------------------------------------------------


@pytest.mark.parametrize("turn", [1, -1])
@pytest.mark.parametrize(
    "radius, speed, lean, yaw", [(2.0, 1.2, 4.0, 6.0), (1.0, 0.8, 2.5, 10.0), (3.5, 1.5, 0.0, 3.0)]
)
def test_a_circle_walk_gives_its_speed_radius_yaw_rate_yaw_lean_and_strides(turn, radius, speed, lean, yaw):
    """Once per cycle the pelvis is on the circle, so the chords give the speed, radius and
    yaw rate exactly; the travel's heading between chord middles is the tangent's, so the
    yaw oscillation and the lean come back whole; the feet are planted on circles
    half_width inside and outside, one stride's arc apart."""
    half_width = 0.1
    joints, fps = circle_walk(radius, speed, turn, lean, yaw, half_width=half_width)
    m = turning_metrics(joints, fps)
    assert m.period == pytest.approx(1.0, abs=1e-12)
    assert len(m.turns) == 1
    for s in (m.walk, m.turns[0]):
        assert s.side == ("left" if turn > 0 else "right")
        assert s.speed == pytest.approx(speed, rel=1e-9)
        assert s.radius == pytest.approx(radius, rel=1e-9)
        assert s.yaw_rate == pytest.approx(turn * math.degrees(speed / radius), rel=1e-9)
        assert s.pelvis_yaw == pytest.approx(yaw, abs=1e-9)
        assert s.lean == pytest.approx(lean, abs=1e-9)
        # The same angle on the inner and outer circle.
        angle = speed / radius
        assert s.inner_stride == pytest.approx(2 * (radius - half_width) * math.sin(angle / 2), rel=1e-9)
        assert s.outer_stride == pytest.approx(2 * (radius + half_width) * math.sin(angle / 2), rel=1e-9)
        assert s.stride_ratio == pytest.approx((radius - half_width) / (radius + half_width), rel=1e-9)


def test_a_straight_walk_has_no_turn_an_infinite_radius_and_equal_strides():
    joints, fps = circle_walk(None, 1.3, lean=-1.5, pelvis_yaw=5.0, cycles=6)
    m = turning_metrics(joints, fps)
    assert m.turns == ()
    w = m.walk
    assert w.yaw_rate == 0.0 and w.radius == math.inf and w.side == "left"
    assert w.speed == pytest.approx(1.3, rel=1e-12)
    assert w.pelvis_yaw == pytest.approx(5.0, abs=1e-9)
    assert w.lean == pytest.approx(-1.5, abs=1e-9)  # to the right: a negative lean toward the left
    assert w.inner_stride == pytest.approx(1.3, rel=1e-12) and w.stride_ratio == pytest.approx(1.0, rel=1e-12)
    assert w.cycles == 5  # between the middles of the first and last of 6 chords


def test_the_pelvis_sway_over_a_stride_leaves_speed_radius_and_strides_unchanged():
    still, fps = circle_walk(2.0, 1.2, sway=0.0)
    swaying, _ = circle_walk(2.0, 1.2, sway=0.05)
    a, b = turning_metrics(still, fps).walk, turning_metrics(swaying, fps).walk
    assert (b.speed, b.radius, b.yaw_rate, b.stride_ratio) == pytest.approx(
        (a.speed, a.radius, a.yaw_rate, a.stride_ratio), rel=1e-12
    )
    # The sideways sway is not a yaw, and moves the neck with the pelvis: no lean.
    assert abs(b.pelvis_yaw) < 1e-9 and abs(b.lean) < 1e-9


def test_a_left_then_right_walk_gives_two_turns_of_their_sides_and_radii():
    """Eight cycles on a left circle of 2 m, then eight on a right circle of 1.5 m tangent
    to it (an S), same speed: two turns, each with its own radius and side, the first
    ending where the second begins (the junction falls on a cycle's sample, and the turn
    between the two chords meeting there is under the turn threshold)."""
    fps, speed = 120.0, 1.0
    first, _ = circle_walk(2.0, speed, 1, cycles=8, half_width=0.0)
    second, _ = circle_walk(1.5, speed, -1, cycles=8, half_width=0.0)
    # The first circle's end point and heading, where the second begins.
    end = speed * 8 / 2.0
    turn = np.array([[math.cos(end), 0, math.sin(end)], [0, 1, 0], [-math.sin(end), 0, math.cos(end)]])
    second = second - second[:1, :1] * np.array([1, 0, 1])
    second = second @ turn.T + first[-1:, :1] * np.array([1, 0, 1])
    # The feet's phase runs on (a whole number of strides): a foot's constructed places
    # do jump at the junction, so only the pelvis path is compared (half_width 0).
    joints = np.concatenate([first, second[1:]])
    m = turning_metrics(joints, fps)
    assert [s.side for s in m.turns] == ["left", "right"]
    assert m.turns[0].radius == pytest.approx(2.0, rel=1e-9)
    assert m.turns[1].radius == pytest.approx(1.5, rel=1e-9)
    assert m.turns[0].end == pytest.approx(8.0) and m.turns[1].start == pytest.approx(8.0)


def test_the_up_axis_is_any_axis():
    """The same walk with Z up (axes turned cyclically, y -> z, z -> x, x -> y) measures
    the same."""
    joints, fps = circle_walk(2.0, 1.2, -1, 3.0, 6.0)
    z_up = joints[..., [2, 0, 1]]
    a, b = turning_metrics(joints, fps).walk, turning_metrics(z_up, fps, up=2).walk
    for field in a.__dataclass_fields__:
        assert getattr(b, field) == pytest.approx(getattr(a, field), rel=1e-9, abs=1e-9), field


# --- bad input ---------------------------------------------------------------------


@pytest.mark.parametrize(
    "change, message",
    [
        (
            lambda j, f: (j[:, :7], f, 1),
            r"invalid joint positions: shape \(961, 7, 3\) \(expected \(frames >= 2, 8, 3\)",
        ),
        (lambda j, f: (np.where(np.arange(961)[:, None, None] == 5, np.nan, j), f, 1), "not every value is finite"),
        (lambda j, f: (j, 0.0, 1), r"invalid frames per second: 0.0 \(expected > 0\)"),
        (lambda j, f: (j, f, 3), r"invalid up axis 3 \(expected 0, 1 or 2\)"),
        (lambda j, f: (j[:150], f, 1), "no gait cycle: no foot has two contacts"),
        (
            lambda j, f: (j[:230], f, 1),
            r"too short for the turning measurements: 1.908 s \(at least 2 gait cycles of 1 s\)",
        ),
        (lambda j, f: (j[:260], f, 1), "no stride of the outer foot between 0 s and 2 s"),
        (
            lambda j, f: (j * np.array([0.05, 1, 0.05]), f, 1),
            "no walk: fewer than 2 cycles in a row at 0.2 m/s or more",
        ),
    ],
)
def test_bad_input_gives_one_line(change, message):
    joints, fps = circle_walk(2.0, 1.2)
    with pytest.raises(CpgmotionError, match=message) as e:
        turning_metrics(*change(joints, fps))
    assert "\n" not in str(e.value)


def test_a_file_that_is_not_a_walk_names_the_file(tmp_path):
    text = tmp_path / "notes.bvh"
    text.write_text("not a motion\n")
    with pytest.raises(CpgmotionError, match=rf"^{text}:1: ") as e:
        bvh_turning_metrics(text, CMU_UNIT)
    assert "\n" not in str(e.value)
    with pytest.raises(CpgmotionError, match=r"invalid length unit: -1 m per file unit \(expected > 0\)"):
        bvh_turning_metrics(text, -1)


def test_a_skeleton_without_a_neck_or_a_leg_names_the_missing_roles(tmp_path):
    clip = tmp_path / "stick.bvh"
    clip.write_text(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
        "  JOINT Chest\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
        "    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\n"
        "MOTION\nFrames: 2\nFrame Time: 0.01\n0 0 0 0 0 0 0 0 0\n0 0 0 0 0 0 0 0 0\n"
    )
    with pytest.raises(CpgmotionError, match=rf"^{clip}: no joint found for the roles ") as e:
        bvh_turning_metrics(clip, 0.05)
    assert "\n" not in str(e.value)


# --- the shared captures -----------------------------------------------------------

#: The straight walks' sanity bounds: no lean beyond 2 degrees, strides equal within 5%.
STRAIGHT_LEAN, STRAIGHT_RATIO = 2.0, 0.05


@needs_mocap
@pytest.mark.parametrize("clip", sorted(p.name for p in (MOCAP / "walk").glob("*.bvh")) if MOCAP.is_dir() else [])
def test_the_straight_captures_do_not_turn_lean_or_favour_a_foot(clip):
    path = MOCAP / "walk" / clip
    if clip == "cmu_07_01_walk.bvh":
        # 2.6 s: one stride of a foot at most, whose contacts the file's ends cut.
        with pytest.raises(CpgmotionError, match=rf"^{path}: no gait cycle"):
            bvh_turning_metrics(path, CMU_UNIT)
        return
    m = bvh_turning_metrics(path, CMU_UNIT)
    assert m.turns == ()
    assert abs(m.walk.yaw_rate) < 5.0
    assert abs(m.walk.lean) < STRAIGHT_LEAN
    assert abs(m.walk.stride_ratio - 1) < STRAIGHT_RATIO


@needs_mocap
def test_the_figure8_turns_both_ways_leaning_in_with_a_shorter_inner_stride():
    m = bvh_turning_metrics(FIGURE8, CMU_UNIT)
    sides = [s.side for s in m.turns]
    assert "left" in sides and "right" in sides
    for s in m.turns:
        assert 0.7 < s.speed < 1.2 and 0.8 < s.radius < 2.5
        assert s.lean > 0 and s.stride_ratio < 1
    tightest = min(m.turns, key=lambda s: s.radius)
    assert tightest.lean > STRAIGHT_LEAN
