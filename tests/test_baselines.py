"""The baselines (cpgmotion.baselines) on signals whose answer is known, and on
a real walk (skipped without ../shared/mocap)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from cpgmotion import CpgmotionError, fit, measure_oscillation, read_bvh
from cpgmotion.baselines import (
    ALPHA_Z,
    FourierPlayback,
    MultiChannelDMP,
    NaivePlayback,
    Push,
    RhythmicDMP,
    Timeline,
    half_height_width,
)
from cpgmotion.baselines.dmp import cycle_derivatives
from cpgmotion.metrics import recovery, rms_error

ROOT = Path(__file__).resolve().parents[1]
WALK = ROOT.parent / "shared" / "mocap" / "walk" / "cmu_02_01_walk.bvh"

P = 100  # samples of a mean cycle, as the core makes them
PHASES = np.arange(P) / P


def harmonic_signal(phases: np.ndarray) -> np.ndarray:
    """Mean 0.3, harmonics 1, 2 and 3 of amplitudes 1, 0.4 and 0.2, at phases in periods."""
    x = 2 * np.pi * phases
    return 0.3 + np.sin(x) + 0.4 * np.cos(2 * x - 0.5) + 0.2 * np.sin(3 * x + 1.0)


def period_of(signal: np.ndarray, fps: float) -> float:
    found = measure_oscillation(np.ascontiguousarray(signal), 1.0 / fps)
    assert found is not None
    return 1.0 / found[0]


# --- rhythmic DMP -------------------------------------------------------------------


def test_spectral_derivatives_of_a_sinusoid_are_exact():
    period = 1.3
    w = 2 * np.pi / period
    dy, ddy = cycle_derivatives(np.sin(2 * np.pi * PHASES)[:, None], period)
    np.testing.assert_allclose(dy[:, 0], w * np.cos(2 * np.pi * PHASES), atol=1e-12)
    np.testing.assert_allclose(ddy[:, 0], -(w**2) * np.sin(2 * np.pi * PHASES), atol=1e-11)


def test_dmp_reproduces_a_sinusoid_with_the_error_of_its_basis_width():
    """Locally weighted regression over von Mises bumps of width h smooths harmonic k by
    about k^2 / h (two Gaussian smoothings of variance 1 / h), so the error of a sine of
    amplitude A tends to A / (h sqrt 2): with neighbours crossing at half height, h grows
    as N^2 and the error falls as 1 / N^2."""
    amplitude = 0.7
    signal = 0.2 + amplitude * np.sin(2 * np.pi * PHASES)
    errors = {}
    for n in (5, 10, 20, 40, 80):
        dmp = MultiChannelDMP.fit(signal, 1.0, n)
        errors[n] = rms_error(dmp.reproduce(P), signal)[0]
        predicted = amplitude / (half_height_width(n) * math.sqrt(2))
        if n >= 20:
            assert errors[n] == pytest.approx(predicted, rel=0.05), (n, errors[n], predicted)
    assert all(errors[2 * n] < 0.3 * errors[n] for n in (5, 10, 20, 40)), errors


def test_dmp_error_falls_with_the_basis_count_on_several_harmonics():
    signal = harmonic_signal(PHASES)
    errors = [rms_error(MultiChannelDMP.fit(signal, 0.9, n).reproduce(P), signal)[0] for n in (5, 10, 20, 40, 80)]
    assert all(b < 0.3 * a for a, b in zip(errors[1:], errors[2:])), errors
    assert all(b < a for a, b in zip(errors, errors[1:])), errors
    assert errors[-1] < 0.003, errors  # the range of the signal is about 2.7


def test_the_integrated_dmp_stays_on_its_limit_cycle_and_is_attracted_to_it():
    period, fps = 0.9, 120.0
    dmp = MultiChannelDMP.fit(harmonic_signal(PHASES), period, 20)
    played = dmp.play(Timeline(), 3 * period, fps)
    times = np.arange(len(played)) / fps
    expected = dmp.limit_cycle(2 * np.pi * times / period)[0]
    assert np.abs(played - expected).max() < 1e-5
    # Started at rest on the anchor, it converges to the same cycle within a period.
    from_rest = dmp.play(Timeline(), 3 * period, fps, initial=(dmp.anchor, [0.0]))
    assert np.abs(from_rest[0] - expected[0]).max() > 0.4  # starts well off the cycle
    late = times >= period
    assert np.abs(from_rest[late] - expected[late]).max() < 1e-4


@pytest.mark.parametrize("speed", [0.5, 1.5, 2.0])
def test_dmp_tau_scales_the_period(speed):
    period, fps = 1.1, 120.0
    dmp = MultiChannelDMP.fit(harmonic_signal(PHASES), period, 20)
    played = dmp.play(Timeline(speed=[(0.0, speed)]), 8 * period / speed, fps)
    assert period_of(played[:, 0], fps) == pytest.approx(period / speed, rel=0.002)
    # A change of speed in the middle of a run: the period after it is period / speed.
    switched = dmp.play(Timeline(speed=[(2 * period, speed)]), 2 * period + 8 * period / speed, fps)
    after = switched[round((2 * period + period / speed) * fps) :, 0]
    assert period_of(after, fps) == pytest.approx(period / speed, rel=0.002)


@pytest.mark.parametrize("factor", [0.5, 1.5])
def test_dmp_r_scales_the_amplitude_about_the_anchor(factor):
    period, fps = 1.0, 120.0
    dmp = MultiChannelDMP.fit(harmonic_signal(PHASES), period, 20)
    plain = dmp.play(Timeline(), 4 * period, fps)[:, 0]
    scaled = dmp.play(Timeline(amplitude=[(0.0, factor)]), 4 * period, fps)[:, 0]
    settled = slice(round(period * fps), None)  # the change's transient decays within a cycle
    g = dmp.anchor[0]
    np.testing.assert_allclose(scaled[settled] - g, factor * (plain[settled] - g), atol=1e-6)
    assert np.ptp(scaled[settled]) == pytest.approx(factor * np.ptp(plain[settled]), rel=1e-6)


def test_a_pushed_dmp_returns_to_its_cycle_as_the_critically_damped_system_predicts():
    """The transformation system is linear, so the pushed run minus the unpushed one is
    the free response of y'' + alpha y' + alpha^2/4 y = 0 in phase units:
    A (d (1 + alpha s / 2) + v s) exp(-alpha s / 2), s the phase since the push (rad)."""
    period, fps, t_push = 1.0, 120.0, 1.5
    signal = harmonic_signal(PHASES)
    dmp = MultiChannelDMP.fit(np.column_stack([signal, -signal]), period, 20)
    push = Push(t_push, channel=0, displacement=0.5, velocity=-0.3)
    plain = dmp.play(Timeline(), 5 * period, fps)
    pushed = dmp.play(Timeline(pushes=[push]), 5 * period, fps)
    times = np.arange(len(plain)) / fps
    s = 2 * np.pi * np.clip(times - t_push, 0.0, None) / period
    a = dmp.amplitude[0]
    free = np.where(times >= t_push, a * (0.5 * (1 + ALPHA_Z * s / 2) - 0.3 * s) * np.exp(-ALPHA_Z * s / 2), 0.0)
    np.testing.assert_allclose(pushed[:, 0] - plain[:, 0], free, atol=1e-5 * a)
    np.testing.assert_array_equal(pushed[:, 1], plain[:, 1])  # the other channel is not pushed
    # The recovery metric agrees: the free response falls below 5% of the amplitude for good
    # once d (1 + x) - (2 v / alpha) x = 0.1 exp(x), x = alpha s / 2 (found numerically).
    x = np.linspace(0.0, 20.0, 200001)
    above = np.abs(0.5 * (1 + x) - 0.3 * 2 / ALPHA_Z * x) * np.exp(-x) * a > 0.05 * (0.5 * np.ptp(plain[-120:, 0]))
    predicted = x[np.flatnonzero(above)[-1]] * 2 / ALPHA_Z / (2 * np.pi)  # cycles
    found = recovery(pushed, plain, fps, period, t_push, channels=[0], reference="aligned")
    assert found.cycles == pytest.approx(predicted, abs=1.0 / (period * fps))
    assert found.shift == pytest.approx(0.0, abs=1e-6)  # the phase is not disturbed


def test_dmp_parameter_count():
    dmp = MultiChannelDMP.fit(np.column_stack([harmonic_signal(PHASES)] * 3), 1.0, 12)
    assert dmp.parameters_per_channel == 13 and dmp.n_parameters == 3 * 13 + 1
    assert RhythmicDMP.fit(harmonic_signal(PHASES), 1.0, 12).n_parameters == 13


# --- Fourier playback ---------------------------------------------------------------


def test_fourier_playback_reproduces_a_signal_of_its_harmonics_exactly():
    signal = harmonic_signal(PHASES)
    for h in (3, 5, 20):
        assert np.abs(FourierPlayback.fit(signal, 1.0, h).reproduce(P)[:, 0] - signal).max() < 1e-9
    # With two harmonics, what is left is the third: RMS 0.2 / sqrt 2.
    assert rms_error(FourierPlayback.fit(signal, 1.0, 2).reproduce(P), signal)[0] == pytest.approx(
        0.2 / math.sqrt(2), abs=1e-12
    )
    # Per-channel counts: each column its own; a column with 0 harmonics is its mean.
    both = FourierPlayback.fit(np.column_stack([signal, signal]), 1.0, [3, 0])
    np.testing.assert_allclose(both.reproduce(P)[:, 0], signal, atol=1e-9)
    np.testing.assert_allclose(both.reproduce(P)[:, 1], 0.3, atol=1e-12)
    assert list(both.parameters_per_channel) == [7, 1] and both.n_parameters == 9


def test_fourier_playback_at_speed_2_halves_the_period_and_amplitude_scales_about_the_mean():
    period, fps = 1.2, 120.0
    playback = FourierPlayback.fit(harmonic_signal(PHASES), period, 3)
    fast = playback.play(Timeline(speed=[(0.0, 2.0)]), 6.0, fps)[:, 0]
    times = np.arange(len(fast)) / fps
    np.testing.assert_allclose(fast, harmonic_signal(2 * times / period), atol=1e-9)
    assert period_of(fast, fps) == pytest.approx(period / 2, rel=1e-4)
    # A switch to speed 2 at 2.5 s keeps the pose and continues at twice the phase rate.
    switched = playback.play(Timeline(speed=[(2.5, 2.0)]), 6.0, fps)[:, 0]
    phase = np.where(times < 2.5, times, 2.5 + 2 * (times - 2.5)) / period
    np.testing.assert_allclose(switched, harmonic_signal(phase), atol=1e-9)
    bigger = playback.play(Timeline(amplitude=[(0.0, 1.5)]), 2.0, fps)[:, 0]
    np.testing.assert_allclose(bigger - 0.3, 1.5 * (harmonic_signal(times[: len(bigger)] / period) - 0.3), atol=1e-9)


# --- naive playback -----------------------------------------------------------------


@pytest.mark.parametrize("interpolation", ["cubic", "linear"])
def test_naive_playback_at_rate_1_reproduces_the_clip(interpolation):
    fps = 30.0
    rng = np.random.default_rng(5)
    clip = rng.normal(size=(45, 4))  # any samples: they are read back exactly
    playback = NaivePlayback.from_clip(clip, fps, interpolation)
    played = playback.play(Timeline(), 3.0, fps)  # 90 frames: the clip twice over
    np.testing.assert_allclose(played, np.vstack([clip, clip]), atol=1e-12)
    assert playback.loop_duration == pytest.approx(1.5)


def test_naive_playback_interpolates_a_cycle_between_samples():
    """At 4x the sample rate, the periodic cubic spline of a sampled sine is within its
    interpolation error; linear interpolation is off by up to A (w h)^2 / 8."""
    period = 1.0
    playback = NaivePlayback.from_cycle(np.sin(2 * np.pi * PHASES), period)
    played = playback.play(Timeline(), 2.0, 4 * P / period)[:, 0]
    exact = np.sin(2 * np.pi * np.arange(len(played)) / (4 * P))
    assert np.abs(played - exact).max() < 1e-6
    linear = NaivePlayback.from_cycle(np.sin(2 * np.pi * PHASES), period, "linear").play(Timeline(), 2.0, 4 * P)
    assert np.abs(linear[:, 0] - exact).max() == pytest.approx((2 * np.pi / P) ** 2 / 8, rel=0.05)


def test_a_rate_switch_of_naive_playback_multiplies_the_velocity_at_once():
    period, fps, t_switch = 1.0, 120.0, 2.0
    playback = NaivePlayback.from_cycle(np.sin(2 * np.pi * PHASES), period)
    played = playback.play(Timeline(speed=[(t_switch, 1.5)]), 5.0, fps)[:, 0]
    k = round(t_switch * fps)
    before = (played[k] - played[k - 1]) * fps  # the last step before the switch
    after = (played[k + 1] - played[k]) * fps  # the first step after it
    clip_velocity = 2 * np.pi * np.cos(2 * np.pi * t_switch / period)
    assert before == pytest.approx(clip_velocity, rel=0.01)
    assert after == pytest.approx(1.5 * clip_velocity, rel=0.01)
    assert period_of(played[k:], fps) == pytest.approx(period / 1.5, rel=1e-3)


# --- bad input ----------------------------------------------------------------------


@pytest.mark.parametrize(
    ("make", "message"),
    [
        (lambda: Timeline(speed=[(-1.0, 1.5)]), "speed change 0: time -1 s is before the start"),
        (lambda: Timeline(speed=[(2.0, 1.5), (1.0, 1.0)]), "speed change 1: time 1 s comes before"),
        (lambda: Timeline(amplitude=[(1.0, 0.0)]), "amplitude change 0: factor 0 (expected > 0)"),
        (lambda: Timeline(speed=[(1.0, math.nan)]), "speed change 0 factor: nan"),
        (lambda: Timeline(speed=[1.0]), "speed change 0: 1.0 (expected (time, factor))"),
        (lambda: Timeline(pushes=[Push(1.0, 0, 0.0)]), "push 0: displacement and velocity are both 0"),
        (lambda: FourierPlayback.fit(np.zeros(P), 1.0, 50), "harmonics of channel 0: 50 needs more than 100 samples"),
        (lambda: FourierPlayback.fit(np.zeros(P), 0.0, 2), "invalid period (s): 0.0"),
        (lambda: FourierPlayback.fit(np.zeros((P, 2)), 1.0, [1, 2, 3]), "3 counts for 2 channels"),
        (lambda: MultiChannelDMP.fit(np.zeros(P), 1.0, 101), "101 is more than the cycle's 100 samples"),
        (lambda: MultiChannelDMP.fit(np.full(P, np.nan), 1.0, 10), "sample 0 of channel 0 is nan"),
        (lambda: MultiChannelDMP.fit(np.zeros(P), 1.0, 10, derivatives="euler"), "unknown derivative method 'euler'"),
        (lambda: NaivePlayback.from_cycle(np.zeros(P), 1.0, "nearest"), "unknown interpolation 'nearest'"),
        (
            lambda: FourierPlayback.fit(np.zeros(P), 1.0, 2).play(Timeline(pushes=[Push(1.0, 0, 0.5)]), 2.0, 60.0),
            "Fourier playback has no state to push",
        ),
        (
            lambda: NaivePlayback.from_cycle(np.zeros(P), 1.0).play(Timeline(pushes=[Push(1.0, 0, 0.5)]), 2.0, 60.0),
            "naive playback has no state to push",
        ),
        (
            lambda: MultiChannelDMP.fit(np.zeros(P), 1.0, 4).play(Timeline(pushes=[Push(1.0, 3, 0.5)]), 2.0, 60.0),
            "push 0: channel 3 out of range (the DMP has 1 channels)",
        ),
        (lambda: FourierPlayback.fit(np.zeros(P), 1.0, 2).play(Timeline(), -1.0, 60.0), "invalid duration: -1 s"),
    ],
)
def test_bad_input_raises_one_line_errors_naming_the_problem(make, message):
    with pytest.raises(CpgmotionError) as info:
        make()
    assert message in str(info.value) and "\n" not in str(info.value), str(info.value)


# --- a real walk --------------------------------------------------------------------


@pytest.mark.skipif(not WALK.is_file(), reason=f"no motion capture at {WALK}")
def test_dmp_and_fourier_fit_the_mean_cycle_of_a_real_walk():
    motion = read_bvh(str(WALK))
    signals = motion.analyse()
    cycle, period = signals["mean_cycle"], signals["period"]
    model = fit(motion)
    report = json.loads(model.report_json())["channels"]
    legs = [model.role_channel(role) for role in ("hip_l", "hip_r", "knee_l", "knee_r")]
    # Fourier at each channel's own harmonic count is the core's Fourier baseline.
    fourier = FourierPlayback.fit(cycle, period, [c["harmonics"] for c in report])
    np.testing.assert_allclose(
        rms_error(fourier.reproduce(cycle.shape[0]), cycle, model.unit_factors),
        [c["fourier_rms_error"] for c in report],
        rtol=1e-9,
        atol=1e-12,
    )
    # The DMP: its error falls as basis functions are added; with 64 the hips and knees
    # are within a quarter of a degree, under the clip's own cycle-to-cycle variability.
    errors = {
        n: rms_error(MultiChannelDMP.fit(cycle, period, n).reproduce(cycle.shape[0]), cycle, model.unit_factors)
        for n in (8, 16, 32, 64)
    }
    for n in (8, 16, 32):
        assert np.all(errors[2 * n][legs] < 0.6 * errors[n][legs]), (n, errors[n][legs], errors[2 * n][legs])
    assert np.all(errors[64][legs] < 0.25), errors[64][legs]
    variability = np.array([c["variability"] for c in report])
    assert np.all(errors[64][legs] < variability[legs])
    # Played, the DMP's second cycle is its fitted cycle.
    fps = 120.0
    dmp = MultiChannelDMP.fit(cycle, period, 32)
    played = dmp.play(Timeline(), 2 * period + 0.1, fps)
    times = np.arange(len(played)) / fps
    expected = dmp.limit_cycle(2 * np.pi * times / period)[0]
    assert np.abs(played - expected)[:, legs].max() < 1e-4  # rad
