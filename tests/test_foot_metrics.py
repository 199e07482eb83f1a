"""The foot metrics by their published definitions (cpgmotion.metrics.feet), each on a
constructed motion whose answer is derived here, and on the shared captures."""

import math
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError
from cpgmotion._native import read_bvh, synthetic_walk
from cpgmotion.evaluation import experiments, report
from cpgmotion.evaluation.run import ClipHeadline
from cpgmotion.fitting import fit
from cpgmotion.metrics import (
    bvh_foot_metrics,
    floor_height,
    foot_metrics,
    foot_penetration,
    foot_sliding,
    motion_foot_metrics,
    physical_foot_contact,
    skating_ratio,
)
from cpgmotion.metrics.feet import ANKLE_HEIGHT, TOE_HEIGHT

MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
needs_mocap = pytest.mark.skipif(not MOCAP.is_dir(), reason=f"no motion capture at {MOCAP}")
#: Metres per CMU length unit.
CMU_UNIT = 0.056444
#: Up axis of the constructed motions (Y, as in BVH).
UP = 1


def feet_of(t, joints):
    """(frames, 4, 3) from four (x, height) pairs, each a number or an array over ``t``
    (left ankle, left toe, right ankle, right toe; z = 0)."""
    out = np.zeros((len(t), 4, 3))
    for j, (x, height) in enumerate(joints):
        out[:, j, 0] = x
        out[:, j, UP] = height
    return out


def frames_at(duration, rate):
    """Frames of a resampling at ``rate`` of a motion lasting ``duration`` s."""
    return math.floor(duration * rate + 1e-9) + 1


# --- weighted foot sliding ----------------------------------------------------------


@pytest.mark.parametrize("joint, limit", [(0, ANKLE_HEIGHT), (1, TOE_HEIGHT), (3, TOE_HEIGHT)])
@pytest.mark.parametrize("height", [0.0, 0.01, 0.03])
def test_a_joint_dragged_at_a_known_speed_and_height_slides_by_the_weighted_displacement(joint, limit, height):
    """Dragged at v m/s at height h above a floor the other foot's toe stands on: at 30 fps
    each of the F - 1 steps moves v / 30 m with weight 2 - 2^(h / H); the sum over F
    frames, in mm, over four joints."""
    fps, duration, speed = 120.0, 2.0, 0.3
    t = np.arange(round(duration * fps) + 1) / fps
    still = [(0.0, 0.2), (0.0, 0.2), (0.5, 0.2), (0.5, 0.2)]
    still[3 if joint < 2 else 1] = (0.5, 0.0)  # the other toe on the floor
    still[joint] = (speed * t, height)
    feet = feet_of(t, still)
    frames = frames_at(duration, 30.0)
    expected = 1000 * (frames - 1) * (speed / 30) * (2 - 2 ** (height / limit)) / frames / 4
    assert floor_height(feet, UP) == 0.0
    assert foot_sliding(feet, fps, UP) == pytest.approx(expected, rel=1e-9)


def test_a_planted_foot_and_a_foot_at_exactly_the_threshold_do_not_slide():
    fps = 100.0
    t = np.arange(301) / fps
    planted = feet_of(t, [(0.0, 0.02), (0.1, 0.0), (0.4, 0.02), (0.5, 0.0)])
    assert foot_sliding(planted, fps, UP) == 0.0
    # Every joint moving fast at exactly its threshold H (h < H is the published test).
    at_limit = feet_of(t, [(t, ANKLE_HEIGHT), (t, TOE_HEIGHT), (t, ANKLE_HEIGHT), (t, TOE_HEIGHT)])
    assert foot_sliding(at_limit, fps, UP, floor=0.0) == 0.0
    # Just under it, the weight is small but not 0.
    below = feet_of(t, [(t, 0.079), (t, 0.039), (t, 0.079), (t, 0.039)])
    assert 0 < foot_sliding(below, fps, UP, floor=0.0) < 0.05 * 1000 / 30


def test_heights_are_taken_above_the_floor():
    """The same drag 1 m higher, on a floor 1 m higher, slides the same."""
    fps = 60.0
    t = np.arange(121) / fps
    low = feet_of(t, [(0.0, 0.2), (0.4 * t, 0.01), (0.5, 0.2), (0.5, 0.0)])
    high = low + np.array([0.0, 1.0, 0.0])
    assert floor_height(high, UP) == pytest.approx(1.0)
    assert foot_sliding(high, fps, UP) == pytest.approx(foot_sliding(low, fps, UP), rel=1e-9)


# --- skating ratio ------------------------------------------------------------------


@pytest.mark.parametrize("speed, height", [(0.4, 0.01), (0.6, 0.01), (0.6, 0.06)])
def test_a_toe_dragged_on_the_ground_skates_above_half_a_metre_per_second(speed, height):
    """At 20 fps, F frames give F - 1 steps. Under 5 cm at 0.6 m/s, every step is in
    contact and fast, but the 5-step mean pads with zeros: the first two and the last two
    average at most 4/5 x 0.6 = 0.48 m/s, so F - 5 of F - 1 skate. At 0.4 m/s or 6 cm
    up, none."""
    fps, duration = 120.0, 3.0
    t = np.arange(round(duration * fps) + 1) / fps
    feet = feet_of(t, [(0.0, 0.2), (speed * t, height), (0.5, 0.2), (0.5, 0.0)])
    frames = frames_at(duration, 20.0)
    expected = (frames - 5) / (frames - 1) if speed > 0.5 and height < 0.05 else 0.0
    assert skating_ratio(feet, fps, UP) == pytest.approx(expected, abs=1e-12)


def test_either_toe_skating_counts_once_and_ankles_do_not_count():
    fps = 60.0
    t = np.arange(241) / fps
    both = feet_of(t, [(0.0, 0.0), (0.7 * t, 0.0), (0.0, 0.0), (0.8 * t, 0.0)])
    one = feet_of(t, [(0.0, 0.0), (0.7 * t, 0.0), (0.0, 0.0), (0.0, 0.0)])
    ankles = feet_of(t, [(0.9 * t, 0.0), (0.0, 0.0), (0.9 * t, 0.0), (0.0, 0.0)])
    assert skating_ratio(both, fps, UP) == skating_ratio(one, fps, UP) > 0.8
    assert skating_ratio(ankles, fps, UP) == 0.0


# --- physical foot contact ----------------------------------------------------------


@pytest.mark.parametrize("axis", [0, UP])
def test_pfc_of_a_steadily_accelerating_root_over_sliding_feet(axis):
    """A root accelerating steadily (normalised acceleration 1 at every frame) over feet
    whose slower joints move u and w m/s: each 30 fps frame gives (u / 30)(w / 30), and
    PFC is 10,000 times that. A planted foot gives 0."""
    fps, a = 120.0, 2.0
    t = np.arange(361) / fps
    root = np.zeros((len(t), 3))
    root[:, UP] = 0.9
    root[:, axis] += 0.5 * a * t**2
    u, w = 0.3, 0.6
    # The left ankle is faster than the left toe: the toe's speed counts.
    feet = feet_of(t, [(2 * u * t, 0.08), (u * t, 0.0), (w * t, 0.08), (w * t, 0.0)])
    assert physical_foot_contact(feet, root, fps, UP) == pytest.approx(10_000 * (u / 30) * (w / 30), rel=1e-6)
    planted = feet.copy()
    planted[:, 3, 0] = 0.0
    assert physical_foot_contact(planted, root, fps, UP) == pytest.approx(0.0, abs=1e-12)


def test_pfc_ignores_a_root_accelerating_downwards():
    """The upward component is clamped at 0: a root only falling needs no support."""
    fps = 120.0
    t = np.arange(241) / fps
    root = np.zeros((len(t), 3))
    root[:, UP] = 0.9 - 2.0 * t**2
    feet = feet_of(t, [(0.3 * t, 0.08), (0.3 * t, 0.0), (0.6 * t, 0.08), (0.6 * t, 0.0)])
    assert physical_foot_contact(feet, root, fps, UP) == 0.0


# --- foot penetration ---------------------------------------------------------------


def test_a_foot_two_centimetres_under_the_floor_penetrates():
    """200 frames on a floor at 0; 4 with the left toe 2 cm under it count, 4 with it
    half a centimetre under do not (the depth must exceed 1 cm); 8 of 200 keeps the 5th
    percentile at 0."""
    fps = 100.0
    t = np.arange(200) / fps
    toe = np.zeros(len(t))
    toe[50:54] = -0.02
    toe[120:124] = -0.005
    feet = feet_of(t, [(0.0, 0.08), (0.0, toe), (0.3, 0.08), (0.3, 0.0)])
    assert floor_height(feet, UP) == 0.0
    assert foot_penetration(feet, fps, UP) == pytest.approx(4 / 200)
    # Against a floor 1 cm higher, all eight are more than 1 cm under it.
    assert foot_penetration(feet, fps, UP, floor=0.01) == pytest.approx(8 / 200)


# --- resampling ---------------------------------------------------------------------


def stepping(fps, duration=4.0):
    """A smooth two-footed gait at 1.2 m/s (1 s cycle): each toe's speed 1.2(1 - cos)
    stops once a cycle where it touches down; height 6 sin^2; ankles 7 cm above and
    15 cm behind the toes; the root bobs 2 cm twice a cycle."""
    t = np.arange(round(duration * fps) + 1) / fps
    v, period = 1.2, 1.0
    joints = []
    for shift in (0.0, 0.5):
        s = 2 * np.pi * (t / period + shift)
        x = v * t - v * period / (2 * np.pi) * np.sin(s)
        height = 0.06 * np.sin(s / 2) ** 2
        joints += [(x - 0.15, height + 0.07), (x, height)]
    root = np.column_stack([v * t, 0.9 + 0.02 * np.cos(4 * np.pi * t / period), np.zeros_like(t)])
    return feet_of(t, joints), root


def test_the_same_motion_at_60_and_120_fps_gives_the_same_figures():
    """Resampled to 30 and 20 fps, both rates land on the same instants: PFC (no
    heights) agrees to rounding and skating exactly; sliding within 2%, as the floor (the
    5th percentile of a toe that touches 0 only at an instant) depends on how densely it
    is sampled. At 50 fps linear interpolation errs by up to dt^2 / 8 x the acceleration
    (about 4% of the root's bob once differentiated twice): PFC within 6%."""
    high = foot_metrics(*stepping(120.0), 120.0, UP)
    same = foot_metrics(*stepping(60.0), 60.0, UP)
    assert high.sliding > 1 and high.skating > 0.05 and high.pfc > 0
    assert same.pfc == pytest.approx(high.pfc, rel=1e-9) and same.skating == high.skating
    assert same.sliding == pytest.approx(high.sliding, rel=0.02)
    other = foot_metrics(*stepping(50.0), 50.0, UP)
    assert other.sliding == pytest.approx(high.sliding, rel=0.02)
    assert other.pfc == pytest.approx(high.pfc, rel=0.06)
    # One step of 80 at 20 fps may cross the 0.5 m/s threshold either way.
    assert abs(other.skating - high.skating) <= 1 / 80 + 1e-12
    # Unresampled, a sum per frame at 120 fps would be about a quarter of one at 30 fps.
    assert foot_metrics(*stepping(30.0), 30.0, UP).sliding == pytest.approx(high.sliding, rel=0.02)


# --- BVH files ----------------------------------------------------------------------


#: Speed of the rigid slide, m/s.
SLIDE = 0.4


def rigid_slide(tmp_path, unit):
    """The demo walk's skeleton held in one of its poses, its root sliding 0.4 m/s
    forward: every foot joint slides at 0.4 m/s at its own constant height."""
    walk = synthetic_walk()
    values = np.tile(np.asarray(walk.values)[100], (241, 1))
    values[:, 2] += SLIDE / unit * np.arange(241) / walk.fps
    motion = walk.with_values(values)
    path = tmp_path / "slide.bvh"
    path.write_text(motion.to_bvh())
    return path, read_bvh(str(path))


@pytest.mark.parametrize("unit", [1.0, 0.5])
def test_a_bvh_sliding_rigidly_slides_by_its_joints_heights(tmp_path, unit):
    """Heights in metres are the file's times the unit; the floor is the lowest joint's
    (constant) height; each joint under its H adds (F - 1) x (0.4 / 30) m x its weight,
    over F frames at 30 fps."""
    path, motion = rigid_slide(tmp_path, unit)
    names, roles = motion.joint_names, dict(motion.roles())
    heights = np.array(
        [
            np.asarray(motion.world_positions())[0, names.index(roles[r]), UP] * unit
            for r in ("ankle_l", "toe_l", "ankle_r", "toe_r")
        ]
    )
    heights -= heights.min()
    limits = np.array([ANKLE_HEIGHT, TOE_HEIGHT, ANKLE_HEIGHT, TOE_HEIGHT])
    weights = np.where(heights < limits, 2 - 2 ** (heights / limits), 0.0)
    frames = frames_at(240 / motion.fps, 30.0)
    expected = 1000 * (frames - 1) * (SLIDE / 30) * weights.mean() / frames
    metrics = bvh_foot_metrics(path, unit)
    assert weights.max() == 1.0  # the lowest joint counts in full
    assert metrics.sliding == pytest.approx(expected, rel=1e-6)
    assert metrics.penetration == 0.0
    # The root's acceleration is rounding only, yet normalised by its largest (as
    # published): PFC is at most 10,000 x (0.4 / 30)^2.
    assert metrics.pfc <= 10_000 * (SLIDE / 30) ** 2
    assert metrics.skating == 0.0  # under 0.5 m/s


def test_bad_input_is_refused_in_one_line(tmp_path):
    t = np.arange(60) / 60.0
    feet = feet_of(t, [(0.0, 0.1), (0.0, 0.0), (0.3, 0.1), (0.3, 0.0)])
    root = np.zeros((60, 3))
    nan = feet.copy()
    nan[10, 1, 0] = math.nan
    cases = [
        (lambda: foot_sliding(nan, 60.0), r"not every value is finite"),
        (lambda: skating_ratio(feet[:, :2], 60.0), r"shape \(60, 2, 3\)"),
        (lambda: foot_penetration(feet[:, :, :2], 60.0), r"shape \(60, 4, 2\)"),
        (lambda: foot_sliding(feet[:1], 60.0), r"shape \(1, 4, 3\)"),
        (lambda: foot_metrics(feet, root[:50], 60.0), r"invalid root positions: shape \(50, 3\)"),
        (lambda: foot_sliding(feet, 0.0), r"invalid frames per second: 0.0"),
        (lambda: skating_ratio(feet, -30.0), r"invalid frames per second: -30.0"),
        (lambda: physical_foot_contact(feet, root, math.nan), r"invalid frames per second: nan"),
        (lambda: foot_sliding(feet, 60.0, up=3), r"invalid up axis 3"),
        (lambda: foot_sliding(feet, 60.0, floor=math.inf), r"invalid floor height"),
        (lambda: foot_sliding(feet[:2], 60.0), r"too short for the foot sliding"),
        (lambda: bvh_foot_metrics(tmp_path / "any.bvh", 0.0), r"invalid length unit: 0.0"),
        (lambda: bvh_foot_metrics(tmp_path / "any.bvh", -1.0), r"invalid length unit: -1.0"),
        (lambda: motion_foot_metrics(synthetic_walk(), math.nan), r"invalid length unit: nan"),
    ]
    for call, message in cases:
        with pytest.raises(CpgmotionError, match=message) as e:
            call()
        assert "\n" not in str(e.value)


def test_a_bvh_without_toes_or_unreadable_names_the_file(tmp_path):
    bad = tmp_path / "bad.bvh"
    bad.write_text("HIERARCHY\nROOT Hips\n{\n")
    with pytest.raises(CpgmotionError, match=r"bad\.bvh:\d+") as e:
        bvh_foot_metrics(bad, 0.01)
    assert "\n" not in str(e.value)
    legless = tmp_path / "legless.bvh"
    legless.write_text(
        "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition Zrotation Yrotation Xrotation\n"
        "  JOINT Head\n  {\n    OFFSET 0 10 0\n    CHANNELS 3 Zrotation Yrotation Xrotation\n"
        "    End Site\n    {\n      OFFSET 0 5 0\n    }\n  }\n}\nMOTION\nFrames: 3\nFrame Time: 0.01\n"
        + "0 17 0 0 0 0 0 0 0\n"
        * 3
    )
    with pytest.raises(CpgmotionError, match=r"legless\.bvh: no joint found for the roles ankle_l, toe_l") as e:
        bvh_foot_metrics(legless, 0.056444)
    assert "\n" not in str(e.value)


# --- in the evaluation ---------------------------------------------------------------


def test_the_evaluation_reports_them_for_the_capture_beside_the_takes():
    motion = synthetic_walk()  # metres
    figures = experiments.foot_figures(motion, fit(motion), unit=1.0)
    assert list(figures) == ["capture", "cpgmotion", "cpgmotion 1.5x"]
    assert figures["capture"] == motion_foot_metrics(motion, 1.0)
    # Faster, the same stride slides further per frame.
    assert figures["cpgmotion 1.5x"].sliding > figures["cpgmotion"].sliding > 0
    headline = ClipHeadline("demo", feet=figures)
    rows = [line for line in report.feet_section([headline]) if line.startswith("| demo |")]
    assert [r.split(" | ")[1] for r in rows] == list(figures)
    assert f"| {figures['cpgmotion'].sliding:.2f} | {figures['cpgmotion'].skating:.3f} |" in rows[1]


# --- the shared captures --------------------------------------------------------------


@needs_mocap
def test_a_captures_t_pose_first_frame_is_left_out():
    motion = read_bvh(str(MOCAP / "walk" / "cmu_05_01_walk.bvh"))
    assert motion.inspect()["t_pose"]
    assert motion_foot_metrics(motion, CMU_UNIT) == motion_foot_metrics(motion.slice(1, motion.frames), CMU_UNIT)


@needs_mocap
@pytest.mark.parametrize("folder", ["walk", "run"])
def test_the_captures_own_figures_are_those_of_real_feet(folder):
    """Real captures (CMU units): a few mm per frame of sliding at most, skating a
    minority of the steps, (almost) no penetration, and a floor within a few cm of 0."""
    for path in sorted((MOCAP / folder).glob("*.bvh")):
        m = bvh_foot_metrics(path, CMU_UNIT)
        assert 0 < m.sliding < 5, path.name
        assert 0 <= m.skating < 0.25, path.name
        assert m.penetration < 0.01, path.name
        assert abs(m.floor) < 0.05, path.name
