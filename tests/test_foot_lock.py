"""Planted feet (docs/planted-feet.md) on the real walks: the foot metrics of straight
takes at five speeds against the captures' own, the contacts read-out against the
windows, and foot_lock=False giving the network's pure output."""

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


@lru_cache(maxsize=None)
def model(name: str):
    return fit(read_bvh(str(MOCAP / "walk" / name)))


def take_metrics(name: str, speed: float, foot_lock: bool):
    return motion_foot_metrics(synth_take(model(name), duration=12.0, fps=60.0, speed=speed, foot_lock=foot_lock), CMU)


@needs_mocap
@pytest.mark.parametrize("clip", [p.name for p in WALKS])
def test_planted_feet_slide_less_than_the_network_and_barely_sink(clip):
    """Every walk at 0.5, 0.7, 1, 1.5 and 2 times its speed (all within every walk's
    speed range), 12 s at 60 fps: with the lock the weighted foot sliding is below the
    unlocked take's up to 1.5x (at 2x within 10% of it), and a foot is more than 1 cm
    under the floor in at most 2% of the frames. The figures beside the captures' own
    are in docs/planted-feet.md; the captures' own sliding and skating are not reached
    everywhere."""
    for speed in SPEEDS:
        locked, free = take_metrics(clip, speed, True), take_metrics(clip, speed, False)
        where = f"{clip} at {speed}x"
        assert locked.penetration <= 0.02, f"{where}: penetration {locked.penetration}"
        bound = free.sliding * (1.0 if speed <= 1.5 else 1.1)
        assert locked.sliding < bound, f"{where}: sliding {locked.sliding:.2f} vs {free.sliding:.2f} unlocked"


@needs_mocap
def test_contacts_agree_with_the_windows_and_each_foot_touches_down_once_a_cycle():
    """foot_contacts is whether each foot's phase is inside its learned window; each
    foot touches down about once a cycle, 1.6 times as often at 1.6x."""
    m = model(WALKS[0].name)
    p = Player(m, n_characters=2, seed=4, foot_lock=True)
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
    as one that never had it; off is the default; on, the take differs."""
    m = model(WALKS[0].name)
    off = synth_take(m, duration=3.0, fps=30.0, seed=2, foot_lock=False).to_bvh()
    with open(tmp_path / "off.bvh", "w") as fh:
        write_take(fh, m, 3.0, 30.0, seed=2, foot_lock=False)
    assert (tmp_path / "off.bvh").read_text() == off
    assert synth_take(m, duration=3.0, fps=30.0, seed=2).to_bvh() == off
    assert synth_take(m, duration=3.0, fps=30.0, seed=2, foot_lock=True).to_bvh() != off
    never, undone = Player(m), Player(m, foot_lock=True)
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
    p = Player(m, foot_lock=True)
    p.advance(0.5)
    assert not p.foot_lock and not p.foot_contacts().any() and p.foot_windows() is None
    assert Player(fit(synthetic_walk()), foot_lock=True).foot_lock
    with pytest.raises(TypeError):
        Player(m, foot_lock="yes")  # type: ignore[arg-type]


def test_synth_plants_the_feet_when_told(tmp_path):
    """`cpgmotion synth` writes synth_take's take without the lock, and with --foot-lock
    the take with it, byte for byte."""
    import subprocess
    import sys

    from cpgmotion._native import synthetic_walk
    from cpgmotion.fitting import save_model

    m = fit(synthetic_walk())
    save_model(m, tmp_path / "walk.json")
    for flags, lock in (((), False), (("--foot-lock",), True)):
        out = tmp_path / f"take{lock}.bvh"
        args = ["synth", str(tmp_path / "walk.json"), "-o", str(out), "--duration", "2", *flags]
        done = subprocess.run(
            [sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=120
        )
        assert done.returncode == 0, done.stderr
        assert out.read_text() == synth_take(m, duration=2.0, foot_lock=lock).to_bvh()


def leg_jerk(clip: str, foot_lock: bool, fps: float = 120.0) -> float:
    """Peak angular jerk (rad/s^3) over the leg joints (hips, knees, ankles, toes) of a
    12 s straight take at ``fps``, 2 to 8 s: the norm of the central five-point third
    difference of each joint's rotation vector about its mean rotation."""
    m = model(clip)
    roles = dict(read_bvh(str(MOCAP / "walk" / clip)).roles())
    p = Player(m, foot_lock=foot_lock)
    legs = [p.joint_names.index(roles[r]) for s in "lr" for r in (f"hip_{s}", f"knee_{s}", f"ankle_{s}", f"toe_{s}")]
    q = np.empty((int(12 * fps), len(legs), 4))
    for k in range(len(q)):
        p.advance(1 / fps)
        q[k] = p.rotations()[0][legs]
    for k in range(1, len(q)):  # each quaternion on the side of the one before
        q[k][np.sum(q[k] * q[k - 1], axis=-1) < 0] *= -1
    mean = q.mean(axis=0)
    mean /= np.linalg.norm(mean, axis=-1, keepdims=True)
    conj = mean * np.array([-1.0, -1.0, -1.0, 1.0])
    w = conj[..., 3] * q[..., 3] - np.sum(conj[..., :3] * q[..., :3], -1)
    v = conj[..., 3, None] * q[..., :3] + q[..., 3, None] * conj[..., :3] + np.cross(conj[..., :3], q[..., :3])
    n = np.linalg.norm(v, axis=-1)
    r = v * (2 * np.arctan2(n, w) / np.maximum(n, 1e-300))[..., None]
    jerk = np.linalg.norm(r[4:] - 2 * r[3:-1] + 2 * r[1:-3] - r[:-4], axis=-1) * 0.5 * fps**3
    return float(jerk[int(2 * fps) - 2 : int(8 * fps) - 2].max())


@needs_mocap
@pytest.mark.parametrize("clip", ["cmu_02_01_walk.bvh", "cmu_05_01_walk.bvh", "cmu_06_01_walk.bvh"])
def test_the_lock_adds_bounded_jerk_to_the_legs(clip):
    """At the captured speed, 120 fps, the legs' peak angular jerk with the lock is at
    most 8 times the unlocked take's (measured 5.7 to 6.5x; 21 to 23x when the release
    followed lift-off; the goal is 2x, not reached: docs/planted-feet.md)."""
    if not (MOCAP / "walk" / clip).exists():
        pytest.skip(f"no {clip}")
    locked, free = leg_jerk(clip, True), leg_jerk(clip, False)
    assert locked <= 8.0 * free, f"{clip}: {locked:.0f} against {free:.0f} rad/s^3 unlocked"
