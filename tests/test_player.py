"""The player's bindings, `cpgmotion synth` and `cpgmotion figure 5`, on models fitted to
real clips of ../shared/mocap (the tests that need a clip skip when it is absent)."""

import json
import math
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError, Player, fit, measure_oscillation, read_bvh, save_model, synth_take
from cpgmotion._native import synthetic_walk

ROOT = Path(__file__).resolve().parents[1]
WEB = ROOT / "web"
MOCAP = ROOT.parent / "shared" / "mocap"
WALK = MOCAP / "walk" / "cmu_05_01_walk.bvh"
MARCH = MOCAP / "march" / "cmu_138_01_march.bvh"


def require(clip: Path) -> Path:
    """``clip``, or a skip naming it: only the tests that play a fitted clip need one."""
    if not clip.is_file():
        pytest.skip(f"no motion capture at {MOCAP} (needs {clip.name})")
    return clip


def cli(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, "-m", "cpgmotion.cli", *args], capture_output=True, text=True, timeout=300)


def play(player: Player, seconds: float, fps: float = 60.0) -> np.ndarray:
    """Outputs of every character at every frame, frame 0 the current pose: shape
    (frames + 1, n_characters, channels)."""
    frames = [player.outputs()]
    for _ in range(round(seconds * fps)):
        player.advance(1.0 / fps)
        frames.append(player.outputs())
    return np.array(frames)


@pytest.fixture(scope="module")
def walk():
    return fit(read_bvh(str(require(WALK))))


@pytest.fixture(scope="module")
def march():
    return fit(read_bvh(str(require(MARCH))))


@pytest.fixture(scope="module")
def files(tmp_path_factory, walk):
    """The walk's model file and its paper-mode model file."""
    folder = tmp_path_factory.mktemp("models")
    paths = {"walk": folder / "walk.json", "paper": folder / "walk_paper.json"}
    save_model(walk.with_source_file(WALK.name), paths["walk"])
    save_model(fit(read_bvh(str(WALK)), paper=True).with_source_file(WALK.name), paths["paper"])
    return paths


# --- the Player ---------------------------------------------------------------------


def test_arrays_have_their_shapes_and_rotations_are_unit_quaternions(walk):
    player = Player(walk, n_characters=3, seed=1)
    joints, channels = len(player.joint_names), len(walk.channel_names)
    assert player.n_characters == 3 and player.channel_names == walk.channel_names
    assert player.joint_names == read_bvh(str(WALK)).joint_names
    for _ in range(90):
        player.advance(1.0 / 60.0)
    assert player.time == pytest.approx(1.5, abs=1e-12)
    rotations, roots, outputs = player.rotations(), player.root_positions(), player.outputs()
    assert rotations.shape == (3, joints, 4) and roots.shape == (3, 3) and outputs.shape == (3, channels)
    assert np.all(np.isfinite(rotations)) and np.all(np.isfinite(roots)) and np.all(np.isfinite(outputs))
    np.testing.assert_allclose(np.linalg.norm(rotations, axis=2), 1.0, atol=1e-12)
    # Without controls every character plays the same motion, and the root walks forward.
    np.testing.assert_array_equal(outputs[0], outputs[2])
    start = Player(walk).root_positions()[0]
    speed = walk.mean_cycles[:, walk.channel_names.index("root.forward_speed")].mean()
    assert np.hypot(*(roots[0] - start)[[0, 2]]) == pytest.approx(1.5 * speed, rel=0.2)


def test_same_seed_gives_identical_arrays_and_noise_differs_with_the_seed(walk):
    def noisy(seed: int, noise) -> tuple[np.ndarray, ...]:
        player = Player(walk, n_characters=2, seed=seed)
        for ch in range(2):
            player.set_noise(ch, noise)
        outputs = play(player, 4.0)
        return outputs, player.rotations(), player.root_positions()

    first, again, other = noisy(7, 0.5), noisy(7, 0.5), noisy(8, 0.5)
    for a, b in zip(first, again):
        np.testing.assert_array_equal(a, b)
    assert np.abs(first[0] - other[0]).max() > 1e-3
    assert np.abs(first[0][:, 0] - first[0][:, 1]).max() > 1e-3  # each character its own sequence
    # With the noise off the seed changes nothing.
    np.testing.assert_array_equal(noisy(7, "off")[0], noisy(8, 0.0)[0])


def test_speed_1_5_shortens_the_hip_period_by_1_over_1_5(walk):
    hip = walk.role_channel("hip_l")
    player = Player(walk, n_characters=2)
    player.set_speed(1, 1.5)
    outputs = play(player, 12.0, fps=120.0)
    settled = outputs[round(2 * walk.period * 120.0) :, :, hip]  # two cycles at speed 1
    steady, fast = (measure_oscillation(np.ascontiguousarray(settled[:, ch]), 1 / 120.0) for ch in (0, 1))
    assert steady is not None and fast is not None
    assert 1.0 / steady[0] == pytest.approx(walk.period, rel=0.01)
    assert (1.0 / fast[0]) / (1.0 / steady[0]) == pytest.approx(1 / 1.5, rel=0.01)
    # The control of character 1 leaves character 0 alone: it plays as a player of its own.
    np.testing.assert_array_equal(outputs[:, 0], play(Player(walk), 12.0, fps=120.0)[:, 0])


def test_the_motion_does_not_depend_on_the_frame_rate(walk):
    def after_two_seconds(fps: int) -> tuple[np.ndarray, ...]:
        player = Player(walk, seed=3)
        player.set_speed(0, 1.3, 0.5)
        player.set_noise(0, 0.3)
        for _ in range(2 * fps):
            player.advance(1.0 / fps)
        return player.outputs(), player.rotations(), player.root_positions()

    reference = after_two_seconds(60)
    for fps in (30, 144):
        for a, b in zip(after_two_seconds(fps), reference):
            np.testing.assert_array_equal(a, b)


def test_a_walk_to_march_blend_is_continuous(walk, march):
    """Over 4 s of blending (time constant 0.7 s), no output changes between frames by
    more than 1.5x its largest change per frame in the steady states on either side
    (the walk before, the march after: the march moves up to twice as fast, so the walk
    alone is no bound), and the blend ends on the march."""
    player = Player(walk, blend_with=march)
    before = play(player, 3.0)[:, 0]
    player.set_blend(0, 1.0, 0.7)
    during = play(player, 4.0)[:, 0]
    after = play(player, 3.0)[:, 0]
    step = lambda x: np.abs(np.diff(x, axis=0)).max(axis=0)  # noqa: E731
    steady = np.maximum(step(before), step(after))
    jumps = step(np.vstack([before[-1:], during]))
    moving = steady > 1e-9
    worst = int(np.argmax(np.where(moving, jumps / np.where(moving, steady, 1.0), 0.0)))
    assert np.all(jumps[moving] <= 1.5 * steady[moving]), (walk.channel_names[worst], jumps[worst], steady[worst])
    assert np.all(jumps[~moving] <= 1e-9)
    # After 4 s (5.7 time constants) the character plays the march's cycle.
    hip = march.role_channel("hip_l")
    alone = measure_oscillation(np.ascontiguousarray(play(Player(march), 6.0)[:, 0, hip]), 1 / 60.0)
    blended = measure_oscillation(np.ascontiguousarray(after[:, hip]), 1 / 60.0)
    assert blended[0] == pytest.approx(alone[0], rel=0.01) and blended[1] == pytest.approx(alone[1], rel=0.02)


@pytest.mark.parametrize(
    ("control", "named"),
    [
        (lambda p: p.set_speed(0, math.nan), "invalid speed: NaN"),
        (lambda p: p.set_speed(0, -1.0), "invalid speed: -1"),
        (lambda p: p.set_speed(0, 1.5, ramp=math.inf), "invalid ramp: inf"),
        (lambda p: p.set_tonic(0, "hip", 1.2, 0.8), "unknown controller or group `hip`"),
        (lambda p: p.set_tonic(0, "hips", math.nan, 0.8), "invalid tonic c1: NaN"),
        (lambda p: p.set_tonic(0, "knee_l", 1.0, 0.0), "invalid tonic c2: 0"),
        (lambda p: p.push(0, "knee", 0.5), "unknown controller `knee`"),
        (lambda p: p.push(0, "hip_l", math.nan), "invalid push theta: NaN"),
        (lambda p: p.push(0, "hip_l", 0.0), "theta and dtheta are both 0"),
        (lambda p: p.set_blend(0, 1.0, 0.5), "a blend needs a second model"),
        (lambda p: p.set_noise(0, "loud"), "invalid noise `loud`"),
        (lambda p: p.set_noise(0, math.nan), "invalid noise: NaN"),
        (lambda p: p.set_noise(0, True), "invalid noise: a boolean"),
        (lambda p: p.set_speed(2, 1.5), "character 2 out of range (the player has 2)"),
        (lambda p: p.set_tonic(-1, "hips", 1.0, 1.0), "character -1 out of range"),
        (lambda p: p.push(10**6, "hip_l", 0.5), "character 1000000 out of range"),
        (lambda p: p.advance(math.nan), "invalid frame time: NaN"),
        (lambda p: p.advance(-0.01), "invalid frame time: -0.01"),
    ],
)
def test_invalid_controls_raise_one_line_errors_naming_the_problem(walk, control, named):
    player = Player(walk, n_characters=2)
    with pytest.raises(CpgmotionError) as info:
        control(player)
    message = str(info.value)
    assert named in message and "\n" not in message, message
    # The player is still usable after a refused control.
    player.advance(0.1)
    assert np.all(np.isfinite(player.outputs()))


@pytest.mark.parametrize(
    ("kwargs", "named"),
    [
        ({"n_characters": 0}, "0 characters"),
        ({"n_characters": -3}, "-3 characters"),
        ({"seed": -1}, "invalid seed: -1"),
    ],
)
def test_invalid_players_raise_one_line_errors(walk, kwargs, named):
    with pytest.raises(CpgmotionError, match=re.escape(named)):
        Player(walk, **kwargs)


def test_a_blend_needs_the_same_skeleton(walk):
    other = fit(synthetic_walk())  # the embedded clip: 22 joints, the CMU clips 31
    with pytest.raises(CpgmotionError, match="different skeletons"):
        Player(walk, blend_with=other)
    with pytest.raises(CpgmotionError, match="different skeletons"):
        synth_take(walk, 2.0, blend_with=other)


def test_synth_take_script_errors_name_the_script_and_line(walk):
    script = "version = 1\n\n[[event]]\ntime = 1.0\nsped = 1.5\n"
    with pytest.raises(CpgmotionError, match=r"^walk\.toml:5: unknown key `sped` in event"):
        synth_take(walk, 4.0, 60.0, script, "walk.toml")
    after_end = "[[event]]\ntime = 5.0\nspeed = 1.5\n"
    with pytest.raises(CpgmotionError, match=r"^walk\.toml:1: event at 5 s is after the end of the take at 4 s"):
        synth_take(walk, 4.0, 60.0, after_end, "walk.toml")
    with pytest.raises(CpgmotionError, match=r"^invalid speed: 3 "):
        synth_take(walk, 4.0, speed=3.0)


def test_synth_take_follows_its_script(walk):
    """A speed event at 2 s: the take equals the unscripted take up to the frame before,
    and differs after."""
    plain = synth_take(walk, 4.0, 60.0).values
    faster = synth_take(walk, 4.0, 60.0, "[[event]]\ntime = 2\nspeed = 1.5\n").values
    np.testing.assert_array_equal(plain[:121], faster[:121])
    assert np.abs(plain[-1] - faster[-1]).max() > 1.0


# --- cpgmotion synth ----------------------------------------------------------------


def test_synth_writes_a_take_on_the_clip_skeleton(files, tmp_path):
    out = tmp_path / "take.bvh"
    script = tmp_path / "script.toml"
    script.write_text(
        "[[event]]\ntime = 1.0\nspeed = 1.5\nramp = 0.5\n\n[[event]]\ntime = 2.5\n"
        'tonic = { group = "hips", c1 = 1.2, c2 = 0.8 }\n\n[[event]]\ntime = 3.0\n'
        'push = { controller = "hip_l", theta = 0.5 }\n'
    )
    result = cli(
        "synth",
        str(files["walk"]),
        "-o",
        str(out),
        "--duration",
        "4",
        "--fps",
        "50",
        "--script",
        str(script),
        "--seed",
        "3",
    )
    assert result.returncode == 0, result.stderr
    assert "200 frames, 4 s at 50 fps" in result.stdout and "3 events applied" in result.stdout
    assert "speed 1.5 over 0.5 s" in result.stdout and "push hip_l" in result.stdout
    take, clip = read_bvh(str(out)), read_bvh(str(WALK))
    assert take.frames == round(4 * 50) and take.frame_time == pytest.approx(1 / 50, rel=1e-9)
    assert take.joint_names == clip.joint_names
    assert take.parents == clip.parents
    np.testing.assert_allclose(take.offsets, clip.offsets, rtol=0, atol=1e-9)
    assert take.channels == clip.channels
    assert np.all(np.isfinite(take.values))
    assert sorted(p.name for p in tmp_path.iterdir()) == ["script.toml", "take.bvh"]  # no temporary file left


def test_the_take_plot_measures_what_each_event_did(files, tmp_path):
    from cpgmotion.figures import take_plot
    from cpgmotion.fitting import load_model
    from cpgmotion.synth import synth

    script = tmp_path / "script.toml"
    script.write_text(
        "[[event]]\ntime = 5.0\nspeed = 1.5\n\n[[event]]\ntime = 11.0\n"
        'tonic = { group = "hips", c1 = 1.3, c2 = 0.8 }\n\n[[event]]\ntime = 16.0\n'
        'push = { controller = "hip_l", theta = 0.5 }\n'
    )
    take = synth(files["walk"], tmp_path / "take.bvh", 21.0, 60.0, script=script)
    model = load_model(files["walk"])
    plot = take_plot(take, model, tmp_path / "take.png")
    assert (tmp_path / "take.png").read_bytes().startswith(b"\x89PNG")
    steady, faster, tonic, pushed = plot.stretches
    assert [s.cause for s in plot.stretches] == [
        "start",
        "speed 1.5",
        "tonic hips 1.3/0.8",
        "push hip_l theta 0.5 dtheta 0",
    ]
    assert plot.degrees.shape == (take.motion.frames, 4) and plot.forward_speed.shape == (take.motion.frames,)
    # The period follows the speed, the stride (forward speed x period) and amplitudes stay.
    assert steady.period == pytest.approx(model.period, rel=0.01)
    assert faster.period == pytest.approx(model.period / 1.5, rel=0.01)
    assert faster.forward_speed * faster.period == pytest.approx(steady.forward_speed * steady.period, rel=0.03)
    np.testing.assert_allclose(faster.amplitudes, steady.amplitudes, rtol=0.05)
    # The hips' tonic reshapes the hips; after the push the motion is back on its cycle.
    assert abs(tonic.amplitudes[0] / faster.amplitudes[0] - 1) > 0.05
    np.testing.assert_allclose(pushed.amplitudes, tonic.amplitudes, rtol=0.03)
    assert "per stretch" in plot.describe() and plot.describe().count(" deg, forward speed ") == 4


@pytest.mark.skipif(shutil.which("node") is None, reason="Node.js is needed to run three.js")
@pytest.mark.skipif(not (WEB / "node_modules" / "three").is_dir(), reason="run 'make setup' (npm ci in web/)")
def test_three_js_reads_the_take(files, tmp_path):
    out = tmp_path / "take.bvh"
    result = cli("synth", str(files["walk"]), "-o", str(out), "--duration", "3", "--fps", "30", "--speed", "1.2")
    assert result.returncode == 0, result.stderr
    take = read_bvh(str(out))
    three = json.loads(
        subprocess.run(
            ["node", WEB / "tests" / "bvh_three.mjs", out, "45"], cwd=WEB, capture_output=True, text=True, check=True
        ).stdout
    )
    assert len(three["names"]) == len(take.joint_names) and three["names"] == take.joint_names
    assert three["frames"] == 90
    # three.js keeps times in float32.
    assert three["duration"] / (three["frames"] - 1) == pytest.approx(1 / 30, rel=1e-6)


@pytest.mark.parametrize(
    ("args", "script", "named"),
    [
        (["--speed", "nan"], None, "invalid speed: NaN"),
        (["--speed", "-1"], None, "invalid speed: -1"),
        (["--duration", "0"], None, "invalid take duration: 0"),
        (["--fps", "5000"], None, "invalid frames per second: 5000"),
        ([], "[[event]]\ntime = 1\nsped = 1.5\n", "script.toml:3: unknown key `sped` in event"),
        (
            [],
            "[[event]]\ntime = 3\nspeed = 1.2\n\n[[event]]\ntime = 2\nspeed = 1\n",
            "script.toml:5: event at 2 s comes before the previous event at 3 s",
        ),
        (["--duration", "5"], "[[event]]\ntime = 6\nspeed = 1.2\n", "script.toml:1: event at 6 s is after the end"),
        (
            ["--duration", "5", "--fps", "10"],
            "[[event]]\ntime = 4.95\nspeed = 1.2\n",
            "script.toml:1: event at 4.95 s comes after the take's last frame at 4.9000 s (5 s at 10 fps)",
        ),
        (
            [],
            '[[event]]\ntime = 1\npush = { controller = "knee", theta = 0.5 }\n',
            "script.toml:3: unknown controller `knee`",
        ),
        (
            [],
            '[[event]]\ntime = 1\ntonic = { group = "hip", c1 = 1.2, c2 = 0.8 }\n',
            "script.toml:3: unknown group `hip`",
        ),
        ([], "[[event]]\ntime = 1\nspeed = nan\n", "script.toml:3: invalid speed: NaN"),
        (
            [],
            "[[event]]\ntime = 1\nblend = { weight = 1.0, time_constant = 0.5 }\n",
            "script.toml:1: a blend needs a second model",
        ),
    ],
)
def test_synth_errors_are_one_line_with_exit_code_2(files, tmp_path, args, script, named):
    out = tmp_path / "take.bvh"
    extra = []
    if script is not None:
        (tmp_path / "script.toml").write_text(script)
        extra = ["--script", str(tmp_path / "script.toml")]
    result = cli("synth", str(files["walk"]), "-o", str(out), *args, *extra)
    assert result.returncode == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and named in lines[0], result.stderr
    assert not out.exists()


def test_synth_refuses_a_malformed_model_and_writing_over_an_input(files, tmp_path):
    bad = tmp_path / "bad.json"
    bad.write_text('{"format": "cpgmotion-model", "version": 1,\n"x": nan}\n')
    result = cli("synth", str(bad), "-o", str(tmp_path / "take.bvh"))
    assert result.returncode == 2 and result.stderr.startswith(f"error: {bad}")
    assert len(result.stderr.strip().splitlines()) == 1, result.stderr
    before = files["walk"].read_bytes()
    result = cli("synth", str(files["walk"]), "-o", str(files["walk"]))
    assert result.returncode == 2 and "refusing to write" in result.stderr
    assert files["walk"].read_bytes() == before


# --- cpgmotion figure 5 -------------------------------------------------------------

NUMBERS = re.compile(r"(\w+) \S+ amplitude ([\d.]+) -> ([\d.]+) deg, mean ([-+][\d.]+) -> ([-+][\d.]+) deg")


def test_figure5_writes_two_pngs_and_prints_the_numbers(files, tmp_path):
    result = cli("figure", "5", str(files["paper"]), "--out", str(tmp_path))
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["figure5a.png", "figure5b.png"]
    assert all((tmp_path / n).read_bytes().startswith(b"\x89PNG") for n in ("figure5a.png", "figure5b.png"))
    lines = {line[:9]: line for line in result.stdout.splitlines() if line.startswith("figure 5")}
    assert sorted(lines) == ["figure 5a", "figure 5b"] and "note:" not in result.stdout  # a two-mode model
    a = {m[0]: [float(v) for v in m[1:]] for m in NUMBERS.findall(lines["figure 5a"])}
    b = {m[0]: [float(v) for v in m[1:]] for m in NUMBERS.findall(lines["figure 5b"])}
    assert sorted(a) == sorted(b) == ["hip_l", "hip_r", "knee_l", "knee_r"]
    # Hips 2.4/1.2: the hips swing wider and flex more on average; knees 0.9/1.5: the
    # knees swing wider with their mean moved the other way; the other joints change little.
    for side in ("hip_l", "hip_r"):
        before, after, mean_before, mean_after = a[side]
        assert after > 1.5 * before and mean_after - mean_before > 5.0, a[side]
        assert b[side][1] == pytest.approx(b[side][0], rel=0.05), b[side]
    for side in ("knee_l", "knee_r"):
        before, after, mean_before, mean_after = b[side]
        assert after > 1.3 * before and mean_after - mean_before < -3.0, b[side]


@pytest.mark.parametrize(
    ("args", "named"),
    [
        ([], "figure 5 needs one model file"),
        (["a.json", "b.json"], "figure 5 needs one model file"),
        (["missing.json"], "No such file"),
    ],
)
def test_figure5_argument_errors_exit_2(tmp_path, args, named):
    result = cli("figure", "5", *args, "--out", str(tmp_path))
    assert result.returncode == 2 and named in result.stderr, result.stderr
    assert len(result.stderr.strip().splitlines()) == 1


def test_figure5_notes_a_model_with_more_than_two_modes(walk, tmp_path):
    from cpgmotion.figures import figure5

    result = figure5(walk, tmp_path)
    assert result.note is not None and "two-mode model" in result.note
    assert [p.name for p in result.paths] == ["figure5a.png", "figure5b.png"]
