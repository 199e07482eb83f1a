"""The metrics of the evaluation (cpgmotion.metrics), each on a constructed signal whose
answer is known."""

import math

import numpy as np
import pytest

from cpgmotion import CpgmotionError
from cpgmotion.metrics import (
    angular_jerk,
    fit_error_table,
    foot_contacts,
    foot_skate,
    largest_jump,
    median_seconds,
    peak_jerk,
    phase_relation_change,
    phase_relations,
    recovery,
    rms_error,
    sudden_change,
    time_per_character_frame,
)

# --- fit error ----------------------------------------------------------------------


def test_rms_error_per_channel_in_report_units():
    phases = np.arange(100) / 100
    reference = np.column_stack([np.sin(2 * np.pi * phases), np.cos(2 * np.pi * phases)])
    output = reference + np.column_stack([np.full(100, 0.01), 0.02 * np.sin(4 * np.pi * phases)])
    np.testing.assert_allclose(rms_error(output, reference), [0.01, 0.02 / math.sqrt(2)], rtol=1e-12)
    degrees = rms_error(output, reference, unit_factors=[180 / math.pi, 1.0])
    np.testing.assert_allclose(degrees, [0.01 * 180 / math.pi, 0.02 / math.sqrt(2)], rtol=1e-12)
    with pytest.raises(CpgmotionError, match=r"shapes \(100, 2\) and \(99, 2\)"):
        rms_error(output, reference[:99])


def test_fit_error_table_sorts_by_parameter_count_and_names_the_worst_channel():
    rows = fit_error_table(
        [("dmp", 17, [0.3, 0.4, 0.0]), ("fourier", 17, [0.1, 0.2, 0.5]), ("fourier", 5, [1.0, 3.0, 2.0])]
    )
    assert [(r.method, r.parameters) for r in rows] == [("fourier", 5), ("dmp", 17), ("fourier", 17)]
    assert rows[0].worst == 3.0 and rows[0].worst_channel == 1
    assert rows[1].rms == pytest.approx(math.sqrt((0.09 + 0.16) / 3))
    legs = fit_error_table([("fourier", 17, [0.1, 0.2, 0.5])], channels=[0, 1])[0]
    assert legs.worst_channel == 1 and legs.rms == pytest.approx(math.sqrt((0.01 + 0.04) / 2))


# --- jerk and jumps -----------------------------------------------------------------


def test_a_cubic_has_jerk_6_everywhere():
    fps = 100.0
    t = np.arange(201) / fps
    jerk = angular_jerk(np.column_stack([t**3, 2 * t**3 - t**2 + 5]), fps)
    assert jerk.shape == (197, 2)
    np.testing.assert_allclose(jerk, [[6.0, 12.0]] * 197, rtol=1e-6)
    assert peak_jerk(t**3, fps) == pytest.approx(6.0, rel=1e-6)


@pytest.mark.parametrize(("amplitude", "frequency", "fps"), [(0.5, 1.0, 120.0), (0.2, 2.5, 60.0)])
def test_a_sinusoid_has_peak_jerk_a_w_cubed(amplitude, frequency, fps):
    """The stencil loses (w h)^2 / 4 of a sinusoid's jerk, and the sampled peak at most
    1 - cos(w h / 2) of it."""
    w = 2 * np.pi * frequency
    t = np.arange(round(4 * fps)) / fps
    found = peak_jerk(amplitude * np.sin(w * t + 0.3), fps)
    h = 1 / fps
    assert found <= amplitude * w**3
    assert found >= amplitude * w**3 * (1 - (w * h) ** 2 / 4) * math.cos(w * h / 2)


def test_peak_jerk_and_jumps_look_only_inside_their_window():
    fps = 50.0
    x = np.zeros(200)
    x[120:] = 0.25  # a step at frame 120 (2.4 s)
    assert largest_jump(x, fps) == 0.25
    assert largest_jump(x, fps, start=2.4, stop=2.42) == 0.25  # the step into frame 120
    assert largest_jump(x, fps, stop=2.4) == 0.0
    assert largest_jump(x, fps, start=2.42) == 0.0
    # The stencils centred on frames 118 to 121 reach the step, each with +-0.25 / (2 h^3).
    jerk = angular_jerk(x, fps)[:, 0]
    np.testing.assert_allclose(np.abs(jerk[118 - 2 : 122 - 2]), 0.125 * fps**3, rtol=1e-12)
    assert peak_jerk(x, fps) == pytest.approx(0.125 * fps**3, rel=1e-12)
    assert peak_jerk(x, fps, stop=118 / fps) == 0.0
    assert peak_jerk(x, fps, start=122 / fps) == 0.0
    assert peak_jerk(x, fps, stop=119 / fps) == pytest.approx(0.125 * fps**3, rel=1e-12)
    with pytest.raises(CpgmotionError, match="empty window"):
        peak_jerk(x, fps, start=3.0, stop=3.0)


def test_a_sudden_speed_switch_of_a_sinusoid_has_the_jerk_of_its_velocity_step():
    """A phase-continuous switch from w to 1.5 w at a zero crossing steps the velocity by
    dv = 0.5 A w: the stencil turns that into dv / (2 h^2) at the frames either side, on
    top of the smooth jerk (at most A (1.5 w)^3)."""
    amplitude, frequency, fps, change = 0.4, 1.0, 60.0, 3.0
    w = 2 * np.pi * frequency
    t = np.arange(round(7 * fps)) / fps
    x = amplitude * np.sin(w * np.where(t < change, t, change + 1.5 * (t - change)))
    report = sudden_change(x, fps, change, 1 / frequency, 1 / (1.5 * frequency))
    dv = 0.5 * amplitude * w
    assert abs(report.transition - dv * fps**2 / 2) <= amplitude * (1.5 * w) ** 3
    assert report.before == pytest.approx(amplitude * w**3, rel=0.01)
    assert report.settled == pytest.approx(amplitude * (1.5 * w) ** 3, rel=0.01)
    assert report.ratio == pytest.approx(report.transition / report.settled)
    assert report.ratio > 5  # naive switching is far from "at most 2x the steady peak"
    # No jump: the steps at the change are those of the faster motion, 1.5 A w h at most.
    assert report.jump <= 1.5 * amplitude * w / fps and report.steady_jump <= amplitude * w / fps


def test_a_smooth_change_has_a_jerk_ratio_near_1_and_an_amplitude_step_is_a_jump():
    fps, change = 60.0, 3.0
    t = np.arange(round(7 * fps)) / fps
    # Amplitude ramped smoothly from 1 to 1.2 over 2 s (a raised cosine).
    ramp = 1 + 0.1 * (1 - np.cos(np.pi * np.clip((t - change) / 2, 0, 1)))
    smooth = ramp * np.sin(2 * np.pi * t)
    assert sudden_change(smooth, fps, change, 1.0, 1.0).ratio < 1.1
    # An amplitude step 1 -> 1.2 at a crest: the frame at the change is 1.2, the one before cos(w h).
    stepped = np.where(t < change, 1.0, 1.2) * np.cos(2 * np.pi * t)
    report = sudden_change(stepped, fps, change, 1.0, 1.0)
    assert report.jump == pytest.approx(1.2 - math.cos(2 * np.pi / fps), rel=1e-9)
    assert report.jump > 1.5 * report.steady_jump


# --- recovery after a push ----------------------------------------------------------


def pushed_sine(fps, period, push, offset=0.0, decay=0.5, phase_shift=0.0, duration=8.0):
    t = np.arange(round(duration * fps)) / fps
    after = t >= push
    calm = np.sin(2 * np.pi * t / period)
    pushed = np.sin(2 * np.pi * t / period + np.where(after, phase_shift, 0.0)) + np.where(
        after, offset * np.exp(-(t - push) / decay), 0.0
    )
    return pushed, calm


def test_a_decaying_offset_recovers_in_the_predicted_cycles_against_the_aligned_run():
    """An offset D exp(-t / tau) on a unit sinusoid is within 5% from tau ln(D / 0.05)."""
    fps, period, push = 120.0, 1.0, 1.5
    for offset, decay in [(0.5, 0.5), (1.0, 0.3), (-0.8, 0.8)]:
        pushed, calm = pushed_sine(fps, period, push, offset, decay)
        found = recovery(pushed, calm, fps, period, push, reference="aligned")
        predicted = decay * math.log(abs(offset) / 0.05) / period
        assert found.cycles == pytest.approx(predicted, abs=1 / fps), (offset, decay)
        assert found.peak == pytest.approx(abs(offset), rel=1e-4)
        assert abs(found.shift) < 1e-4 * period


def test_the_aligned_reference_takes_out_a_lasting_phase_shift():
    fps, period, push = 120.0, 1.2, 1.5
    pushed, calm = pushed_sine(fps, period, push, 0.5, 0.4, phase_shift=0.8)
    found = recovery(
        np.column_stack([pushed, 0 * pushed]), np.column_stack([calm, 0 * calm]), fps, period, push, reference="aligned"
    )
    assert found.cycles == pytest.approx(0.4 * math.log(0.5 / 0.05) / period, abs=1 / fps)
    # The pushed run leads by 0.8 rad: it plays the unpushed one 0.8 / w s ahead.
    assert found.shift == pytest.approx(0.8 / (2 * np.pi) * period, abs=1e-4 * period)
    # An offset that never decays never recovers, against either reference.
    stuck, calm = pushed_sine(fps, period, push, 0.2, 1e9)
    for reference in ("aligned", "orbit"):
        assert recovery(stuck, calm, fps, period, push, reference=reference).cycles == math.inf
    with pytest.raises(CpgmotionError, match="needs a period"):
        recovery(pushed, calm, fps, period, 0.5)
    with pytest.raises(CpgmotionError, match="unknown reference 'unpushed'"):
        recovery(pushed, calm, fps, period, 1.5, reference="unpushed")


def test_the_orbit_reference_ignores_a_drifting_phase_but_not_a_shape_error():
    """x = sin(w t + phi(t)), the phase drifting by 0.8 (1 - exp(-t / 3 s)) after the push:
    on its orbit, (x, x' / w) is off the unit circle by |phi' / w| |cos| <= 0.8 / (3 w)
    (under 5%), so it never leaves; against the aligned run it is back only when the
    drift left is under 0.05 rad, 3 ln(0.8 / 0.05) s after (to within half a period: the
    deviation of a shifted sine peaks twice a cycle). An amplitude
    1 + D exp(-t / tau) is off its orbit by D exp(-t / tau) (1 +- 1 / (tau w))."""
    fps, period, push = 120.0, 1.0, 1.5
    w = 2 * np.pi / period
    t = np.arange(round(30 * fps)) / fps  # the drift left at the end (the aligned shift takes it) is 6e-5 rad
    after = np.clip(t - push, 0.0, None)
    calm = np.sin(w * t)
    drifting = np.sin(w * t + 0.8 * (1 - np.exp(-after / 3.0)))
    orbit = recovery(drifting, calm, fps, period, push)
    assert orbit.cycles == 0.0 and orbit.peak < 0.05  # the spline rounds the kink at the push a little
    aligned = recovery(drifting, calm, fps, period, push, reference="aligned")
    assert aligned.cycles == pytest.approx(3.0 * math.log(0.8 / 0.05) / period, abs=0.5)
    tau, size = 2.0, 0.5
    shrinking = (1 + size * np.exp(-after / tau) * (t >= push)) * np.sin(w * t)
    found = recovery(shrinking, calm, fps, period, push)
    assert found.cycles == pytest.approx(tau * math.log(size / 0.05) / period, abs=(1 / w + 1 / fps) / period)


def test_phase_relations_and_their_change_after_a_push():
    fps, period = 120.0, 1.0
    t = np.arange(round(10 * fps)) / fps
    w = 2 * np.pi / period
    # A knee-like limb with two bumps per cycle (it crosses its mean twice going up).
    knee = lambda lag: np.sin(w * t - 2 * np.pi * lag) + 0.8 * np.sin(2 * (w * t - 2 * np.pi * lag))  # noqa: E731
    before = np.column_stack([np.sin(w * t), np.sin(w * t - np.pi), knee(0.25)])
    lags = phase_relations(before, fps, period, 0)
    np.testing.assert_allclose((lags - [0.0, 0.5, 0.25] + 0.5) % 1.0 - 0.5, 0.0, atol=1e-9)  # modulo a cycle
    # After a push the second limb lags 0.1 cycle more and the third 0.03 less.
    after = np.column_stack([np.sin(w * t), np.sin(w * t - np.pi - 0.2 * np.pi), knee(0.22)])
    change = phase_relation_change(after, before, fps, period, 0, [1, 2], start=2.0)
    np.testing.assert_allclose(change, [0.1, -0.03], atol=1e-5)
    # The whole body shifted together keeps its relations.
    shifted = np.column_stack([np.sin(w * t - 1.0), np.sin(w * t - np.pi - 1.0), knee(0.25 + 1.0 / (2 * np.pi))])
    np.testing.assert_allclose(
        phase_relation_change(shifted, before, fps, period, 0, [1, 2], start=2.0), 0.0, atol=1e-5
    )


# --- foot skate ---------------------------------------------------------------------


def test_a_foot_sliding_on_the_ground_skates_at_its_speed_and_not_when_lifted():
    fps, speed = 100.0, 0.5
    t = np.arange(200) / fps
    on_ground = t < 1.0
    # Slides along (0.6, 0, 0.8) at 0.5 units/s while down; then lifted 5 units and moving fast.
    x = np.where(on_ground, 0.6 * speed * t, 0.6 * speed + 2.0 * (t - 1.0))
    z = np.where(on_ground, 0.8 * speed * t, 0.8 * speed)
    y = np.where(on_ground, 0.0, 5.0)
    positions = np.column_stack([x, y, z])
    skate = foot_skate(positions, fps, ground=0.0, height_tolerance=0.5, vertical_speed_tolerance=1.0)
    assert skate.mean_speed == pytest.approx(speed, rel=1e-9) and skate.peak_speed == pytest.approx(speed, rel=1e-9)
    # The last frame down touches the lift in its central difference: 99 frames of 200.
    assert skate.contact_fraction == pytest.approx(99 / 200)
    lifted = foot_skate(
        positions[on_ground] + [0.0, 5.0, 0.0], fps, ground=0.0, height_tolerance=0.5, vertical_speed_tolerance=1.0
    )
    assert (lifted.mean_speed, lifted.peak_speed, lifted.contact_fraction) == (0.0, 0.0, 0.0)
    planted = foot_skate(np.tile([1.0, 0.0, 2.0], (50, 1)), fps)
    assert planted.mean_speed == 0.0 and planted.contact_fraction == 1.0


def test_default_contact_thresholds_on_a_stepping_foot():
    """Stance 60% of the cycle slipping at 0.1 units/s; swing: height 10 sin^2(s) and
    horizontal speed 0.1 + 3 sin^2(s), s from 0 to pi. The defaults (10% of the range, 10%
    of the peak vertical speed) admit the swing's ends where |sin 2s| <= 0.1, i.e.
    s <= asin(0.1) / 2 at either end."""
    fps, period = 1000.0, 1.0
    t = np.arange(round(4 * period * fps)) / fps
    cycle = t % period
    swing = cycle >= 0.6
    s = np.where(swing, np.pi * (cycle - 0.6) / 0.4, 0.0)
    horizontal_speed = 0.1 + 3.0 * np.sin(s) ** 2
    x = np.cumsum(horizontal_speed) / fps
    positions = np.column_stack([x, 10.0 * np.sin(s) ** 2, np.zeros_like(x)])
    contact = foot_contacts(positions, fps)
    expected = 0.6 + 0.4 * 2 * (math.asin(0.1) / 2) / np.pi
    assert contact.mean() == pytest.approx(expected, abs=3 / (period * fps))
    skate = foot_skate(positions, fps)
    assert 0.1 <= skate.mean_speed < 0.1 + 3.0 * math.sin(math.asin(0.1) / 2) ** 2
    with pytest.raises(CpgmotionError, match=r"shape \(10, 2\)"):
        foot_skate(np.zeros((10, 2)), fps)


# --- timing helpers (their arithmetic, not the clock) -------------------------------


def test_timing_helpers_call_the_function_as_often_as_they_say():
    calls = []
    assert median_seconds(lambda: calls.append(1), repeats=4, warmup=2) >= 0.0
    assert len(calls) == 6
    calls.clear()
    per_frame = time_per_character_frame(lambda: calls.append(1), characters=10, frames=7, repeats=3)
    assert len(calls) == 7 * 4 and per_frame >= 0.0  # one untimed block, three timed
    with pytest.raises(CpgmotionError, match="invalid repeats: 0"):
        median_seconds(lambda: None, repeats=0)
