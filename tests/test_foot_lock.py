"""Planted feet (docs/planted-feet.md) on the real walks: the foot metrics of straight
takes at five speeds against the captures' own, the lock's smoothness, the contacts
read-out against the windows, and foot_lock=False giving the network's pure output."""

from functools import lru_cache
from pathlib import Path

import numpy as np
import pytest

from cpgmotion._native import Player, read_bvh, synth_take, write_take
from cpgmotion.fitting import fit
from cpgmotion.metrics.feet import motion_foot_metrics

MOCAP = Path(__file__).resolve().parents[2] / "shared" / "mocap"
WALKS = sorted((MOCAP / "walk").glob("*.bvh")) if MOCAP.is_dir() else []
needs_mocap = pytest.mark.skipif(not WALKS, reason=f"no walks at {MOCAP / 'walk'}")
#: CMU's length unit, m per file unit.
CMU = 0.056444
SPEEDS = (0.5, 0.7, 1.0, 1.5, 2.0)
LEG_ROLES = ("hip_l", "knee_l", "ankle_l", "hip_r", "knee_r", "ankle_r")


@lru_cache(maxsize=None)
def model(name: str):
    return fit(read_bvh(str(MOCAP / "walk" / name)))


@lru_cache(maxsize=None)
def capture_metrics(name: str):
    return motion_foot_metrics(read_bvh(str(MOCAP / "walk" / name)), CMU)


def take_metrics(name: str, speed: float, foot_lock: bool):
    return motion_foot_metrics(synth_take(model(name), duration=12.0, fps=60.0, speed=speed, foot_lock=foot_lock), CMU)


@needs_mocap
@pytest.mark.parametrize("clip", [p.name for p in WALKS])
def test_planted_feet_slide_and_skate_less_than_the_network_and_never_sink(clip):
    """Every walk at 0.5, 0.7, 1, 1.5 and 2 times its speed (all within every walk's
    speed range): with the lock the weighted foot sliding is at most the unlocked
    take's, the skating ratio at most the capture's own, and no foot sinks; at the
    captured speed the sliding is also within the capture's own plus 0.25 mm/frame."""
    cap = capture_metrics(clip)
    for speed in SPEEDS:
        locked, free = take_metrics(clip, speed, True), take_metrics(clip, speed, False)
        where = f"{clip} at {speed}x"
        assert locked.penetration == 0.0, f"{where}: penetration {locked.penetration}"
        assert locked.skating <= cap.skating, f"{where}: skating {locked.skating:.3f} > capture {cap.skating:.3f}"
        assert locked.sliding <= 0.75 * free.sliding, f"{where}: sliding {locked.sliding:.2f} vs {free.sliding:.2f}"
        if speed == 1.0:
            assert locked.sliding <= cap.sliding + 0.25, f"{where}: sliding {locked.sliding:.2f} vs {cap.sliding:.2f}"


def angular_jerk(rotations: np.ndarray, fps: float) -> np.ndarray:
    """Peak angular jerk of each joint of ``rotations`` (frames, joints, 4: x y z w),
    rad/s^3: the rotation vector between frames as the angular velocity, its second
    difference."""
    q0, q1 = rotations[:-1], rotations[1:]
    # conj(q0) * q1
    v0, w0, v1, w1 = -q0[..., :3], q0[..., 3:], q1[..., :3], q1[..., 3:]
    w = w0 * w1 - np.sum(v0 * v1, axis=-1, keepdims=True)
    v = w0 * v1 + w1 * v0 + np.cross(v0, v1)
    sign = np.where(w < 0, -1.0, 1.0)
    v, w = v * sign, w * sign
    norm = np.linalg.norm(v, axis=-1, keepdims=True)
    angle = 2.0 * np.arctan2(norm, w)
    omega = np.where(norm > 0, v / np.maximum(norm, 1e-300) * angle, 0.0) * fps
    jerk = np.linalg.norm(np.diff(omega, n=2, axis=0), axis=-1) * fps * fps
    return jerk.max(axis=0)


def leg_rotations(name: str, foot_lock: bool, speed: float, fps: float = 120.0, seconds: float = 8.0) -> np.ndarray:
    m = model(name)
    p = Player(m, foot_lock=foot_lock)
    p.set_speed(0, speed)
    roles = dict(m.roles())
    joints = [p.joint_names.index(roles[r]) for r in LEG_ROLES]
    frames = []
    for _ in range(int(seconds * fps)):
        p.advance(1.0 / fps)
        frames.append(p.rotations()[0, joints])
    return np.array(frames[int(2 * fps) :])


@needs_mocap
@pytest.mark.parametrize("clip", [p.name for p in WALKS])
def test_the_lock_is_smooth(clip):
    """The leg joints' peak angular jerk with the lock, at the captured speed and at 2x,
    is at most 1.5 times the unlocked take's: the catch and the release are C2 ramps
    over 8% of the cycle, so the lock adds a bounded third derivative (docs/planted-feet.md)."""
    for speed in (1.0, 2.0):
        locked = angular_jerk(leg_rotations(clip, True, speed), 120.0).max()
        free = angular_jerk(leg_rotations(clip, False, speed), 120.0).max()
        assert locked <= 1.5 * free, f"{clip} at {speed}x: peak jerk {locked:.0f} against {free:.0f} unlocked"


@needs_mocap
def test_contacts_agree_with_the_windows_and_each_foot_touches_down_once_a_cycle():
    """foot_contacts is whether each foot's phase is inside its learned window; each
    foot touches down about once a cycle, 1.6 times as often at 1.6x."""
    m = model(WALKS[0].name)
    p = Player(m, n_characters=2, seed=4)
    p.set_speed(1, 1.6)
    windows = p.foot_windows()
    assert windows is not None
    touchdowns = np.zeros((2, 2), dtype=int)
    before = p.foot_contacts()
    for _ in range(600):
        p.advance(1.0 / 60.0)
        contacts, phases = p.foot_contacts(), p.phases()
        assert contacts.shape == (2, 2) and contacts.dtype == bool
        for ch in range(2):
            for f, (start, length) in enumerate(windows):
                assert contacts[ch, f] == (((phases[ch] - start) % 1.0) < length)
        touchdowns += contacts & ~before
        before = contacts
    assert touchdowns.min() >= 7, touchdowns
    assert touchdowns[1].min() >= 1.4 * touchdowns[0].max(), touchdowns
    p.set_foot_lock(False)
    assert not p.foot_lock and not p.foot_contacts().any()


@needs_mocap
def test_foot_lock_off_is_the_networks_pure_output(tmp_path):
    """Off, a take is the player's without planted feet: write_take's bytes are
    synth_take's, and a Player whose lock was turned on and off before it played poses
    as one that never had it; on, the take differs."""
    m = model(WALKS[0].name)
    off = synth_take(m, duration=3.0, fps=30.0, seed=2, foot_lock=False).to_bvh()
    with open(tmp_path / "off.bvh", "w") as fh:
        write_take(fh, m, 3.0, 30.0, None, "script.toml", None, 2, None, False)
    assert (tmp_path / "off.bvh").read_text() == off
    assert synth_take(m, duration=3.0, fps=30.0, seed=2).to_bvh() != off
    never, undone = Player(m, foot_lock=False), Player(m)
    undone.set_foot_lock(False)
    for _ in range(45):
        never.advance(1 / 30)
        undone.advance(1 / 30)
        assert np.array_equal(never.rotations(), undone.rotations())
        assert np.array_equal(never.root_positions(), undone.root_positions())


def test_a_model_without_legs_plays_without_a_lock(tmp_path):
    """A model whose roles have no left hip (a roles file takes it away) cannot plant
    its feet: the flag reads False and no contacts are read out; a flag that is not a
    bool is refused."""
    from cpgmotion._native import synthetic_walk

    roles = tmp_path / "roles.toml"
    roles.write_text('[roles]\nhip_l = ""\n')
    m = fit(synthetic_walk(), roles=roles)
    p = Player(m)
    p.advance(0.5)
    assert not p.foot_lock and not p.foot_contacts().any() and p.foot_windows() is None
    assert Player(fit(synthetic_walk())).foot_lock
    with pytest.raises(TypeError):
        Player(m, foot_lock="yes")  # type: ignore[arg-type]
