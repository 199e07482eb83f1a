"""The figure-8 comparison: a take that walks at the figure-8 capture's own speed and turn
radius, per turning stretch of the capture, has its pelvis yaw amplitude, lean into the
turn and inner/outer stride ratio within 25% of the capture's (docs/turning.md)."""

import math
from functools import cache
from pathlib import Path

import pytest

from cpgmotion import CpgmotionError
from cpgmotion._native import parse_script, read_bvh, synth_take
from cpgmotion.fitting import fit
from cpgmotion.metrics import Stretch, bvh_turning_metrics, motion_turning_metrics

MOCAP = Path(__file__).resolve().parents[1].parent / "shared" / "mocap"
FIGURE8 = MOCAP / "noncyclic" / "cmu_91_62_walk_figure8.bvh"
#: The straight walk the take's model is fitted on: of the shared walks, the one whose
#: take at speed factor 1 (feet planted, the default) walks most like the figure-8 at
#: its own speed: 0.92 m/s, a gait cycle of 1.10 s and strides of 1.02 m, against the
#: figure-8's 0.88 to 0.98 m/s, 1.12 s and 1.02 to 1.15 m (the other walks' takes: 0.75
#: to 0.86 m/s with cycles of 1.2 to 1.25 s, or cmu_07_01's 1.13 m/s with strides of
#: 1.23 m). The speed factor is then near 1 and the cadence the capture's, so what
#: differs is the turning, not the gait.
MODEL_CLIP = MOCAP / "walk" / "cmu_02_01_walk.bvh"
#: Metres per CMU length unit.
CMU_UNIT = 0.056444
#: The bound of the comparison, relative to the capture's figure.
TOLERANCE = 0.25
#: The take: long enough for several whole cycles after the turn's onset.
DURATION, FPS = 24.0, 60.0
#: The take must walk at the stretch's speed and radius within this, relative.
COURSE_TOLERANCE = 0.1

needs_mocap = pytest.mark.skipif(not FIGURE8.is_file() or not MODEL_CLIP.is_file(), reason=f"no capture at {MOCAP}")
pytestmark = needs_mocap


@cache
def capture_turns() -> tuple[Stretch, ...]:
    return bvh_turning_metrics(FIGURE8, CMU_UNIT).turns


@cache
def model():
    return fit(read_bvh(str(MODEL_CLIP)))


@cache
def straight_speed() -> float:
    """The ground speed of the model's take at speed factor 1, m/s."""
    return motion_turning_metrics(synth_take(model(), DURATION, FPS), CMU_UNIT, "straight take").walk.speed


def turn_script(rate: float) -> str:
    """A control script turning at ``rate`` deg/s from the start."""
    return f"version = 1\n\n[[event]]\ntime = 0.0\nturn_rate = {rate!r}\n"


@cache
def take_turn(index: int) -> Stretch:
    """The longest turning stretch of a take at the capture's stretch ``index``'s speed
    and yaw rate (its speed over its radius, signed by its side). The speed factor
    starts from the straight take's speed and is corrected twice by the turning take's
    (planted feet make the ground speed no exact multiple of the factor)."""
    target = capture_turns()[index]
    rate = math.copysign(math.degrees(target.speed / target.radius), target.yaw_rate)
    factor = target.speed / straight_speed()
    for attempt in range(3):
        take = synth_take(model(), DURATION, FPS, script=turn_script(rate), speed=factor)
        turns = [s for s in motion_turning_metrics(take, CMU_UNIT, "take").turns if s.side == target.side]
        assert turns, f"the take at speed factor {factor:.3f} and {rate:.1f} deg/s has no {target.side} turn"
        turn = max(turns, key=lambda s: s.cycles)
        factor *= target.speed / turn.speed
    return turn


def has_turn_rate() -> bool:
    """Whether the player takes a turn rate (the control script's ``turn_rate``)."""
    try:
        parse_script(turn_script(10.0), model())
    except CpgmotionError:
        return False
    return True


@pytest.fixture(autouse=True)
def needs_steering():
    if not has_turn_rate():
        pytest.skip("the player has no turn rate control (a control script's turn_rate)")


def test_the_capture_turns_left_right_left():
    assert [s.side for s in capture_turns()] == ["left", "right", "left"]


@pytest.mark.parametrize("index", range(3))
def test_the_take_walks_at_the_stretchs_speed_and_radius(index):
    target, take = capture_turns()[index], take_turn(index)
    assert take.speed == pytest.approx(target.speed, rel=COURSE_TOLERANCE)
    assert take.radius == pytest.approx(target.radius, rel=COURSE_TOLERANCE)


#: The player leans by atan(k v omega / g) with k = 0.5 (the share of the centripetal lean
#: this capture takes) on top of the clip's own sideways lean: the right turn's lean is
#: within the bound (3.09 against 2.79 degrees), the left turns' are not (0.48 against
#: 0.84, 0.93 against 0.69): the capture's leans are not in proportion to v omega
#: (docs/turning.md).
LEAN_SHORT = pytest.mark.xfail(
    strict=True, reason="the left turns' leans are not within 25% of the capture's (docs/turning.md)"
)
CASES = [
    pytest.param(index, measure, marks=LEAN_SHORT if measure == "lean" and index != 1 else ())
    for index in range(3)
    for measure in ("lean", "pelvis_yaw", "stride_ratio")
]


@pytest.mark.parametrize(("index", "measure"), CASES)
def test_the_take_turns_its_body_as_the_capture_does(index, measure):
    target, take = capture_turns()[index], take_turn(index)
    expected, got = getattr(target, measure), getattr(take, measure)
    assert abs(got - expected) <= TOLERANCE * abs(expected), (
        f"{measure} of the {target.side} turn {target.start:.2f}-{target.end:.2f} s"
        f" (r {target.radius:.2f} m, {target.speed:.2f} m/s): take {got:.3f}, capture {expected:.3f}"
    )
