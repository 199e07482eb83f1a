//! What the engine must show: entrainment, homogeneity, smooth stiffness changes, the
//! humanoid's gait, frame-rate independence, determinism.

mod support;

use cpgmotion_core::cpg::{
    phase_lag, simulate, Control, ControllerState, Network, NetworkBatch, NetworkParams, ParameterChange,
    DEFAULT_STIFFNESS,
};
use std::f64::consts::{PI, TAU};
use support::{oscillation, run, theta_window, Rng};

fn stiffness_for(hz: f64) -> f64 {
    (TAU * hz).powi(2)
}

/// Frequency of the oscillator alone: no angle feedback, so the PD only follows it.
fn free_frequency() -> f64 {
    let mut p = NetworkParams::single("j", stiffness_for(1.0));
    p.controllers[0].oscillator.feedback_gain = 0.0;
    oscillation(&run(&p, 120.0, &[]), 0, 60.0, 120.0).frequency
}

#[test]
fn one_controller_entrains_to_the_pd_resonance() {
    let free = free_frequency();
    // Two 4x stiffness ranges, both well above the free frequency.
    for base_hz in [0.5, 1.0] {
        assert!(base_hz > 1.5 * free, "free frequency {free:.3} Hz is not well below {base_hz} Hz");
        let mut measured = Vec::new();
        for factor in [1.0, 1.5, 2.0, 3.0, 4.0] {
            let k = stiffness_for(base_hz) * factor;
            let f = oscillation(&run(&NetworkParams::single("j", k), 60.0, &[]), 0, 30.0, 60.0).frequency;
            let resonance = k.sqrt() / TAU;
            assert!((f / resonance - 1.0).abs() < 0.05, "k = {k:.1}: {f:.4} Hz vs resonance {resonance:.4} Hz");
            measured.push(f);
        }
        let doubling = measured[4] / measured[0];
        assert!((doubling / 2.0 - 1.0).abs() < 0.03, "quadrupling k from {base_hz} Hz gave x{doubling:.4}");
    }
}

#[test]
fn scaling_both_tonics_scales_the_amplitude_and_keeps_the_frequency() {
    let base = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let a = run(&base, 40.0, &[]);
    for scale in [2.0, 1.5] {
        let mut scaled = base.clone();
        for c in &mut scaled.controllers {
            c.tonic = [scale, scale];
        }
        let b = run(&scaled, 40.0, &[]);
        for ctrl in 0..base.controllers.len() {
            let (oa, ob) = (oscillation(&a, ctrl, 20.0, 40.0), oscillation(&b, ctrl, 20.0, 40.0));
            let ratio = ob.amplitude / oa.amplitude;
            assert!((ratio / scale - 1.0).abs() < 1e-6, "x{scale}, controller {ctrl}: amplitude ratio {ratio:.9}");
            assert!((ob.frequency / oa.frequency - 1.0).abs() < 1e-6, "x{scale}, controller {ctrl}: frequency changed");
        }
    }
}

/// Largest step-to-step change of an angle over a window of samples.
fn largest_step(samples: &[f64]) -> f64 {
    samples.windows(2).map(|w| (w[1] - w[0]).abs()).fold(0.0, f64::max)
}

#[test]
fn doubling_stiffness_and_damping_raises_the_frequency_by_sqrt2_without_a_jump() {
    // The paper's figure 2(a): one controller, k and b doubled at 10 s and again at 20 s.
    let p = NetworkParams::single("j", DEFAULT_STIFFNESS);
    let (k, b) = (p.controllers[0].stiffness, p.controllers[0].damping);
    let change = |time, control, value| ParameterChange { time, controller: None, control, value };
    let schedule = [
        change(10.0, Control::Stiffness, 2.0 * k),
        change(10.0, Control::Damping, 2.0 * b),
        change(20.0, Control::Stiffness, 4.0 * k),
        change(20.0, Control::Damping, 4.0 * b),
    ];
    // Long segments so each settles: the amplitude time constant is 2/b.
    let segment = 30.0;
    let schedule: Vec<_> = schedule.iter().map(|c| ParameterChange { time: c.time / 10.0 * segment, ..*c }).collect();
    let trace = run(&p, 3.0 * segment, &schedule);
    let steady = |i: f64| (i * segment - 8.0, i * segment - 0.01);
    for change in [1.0, 2.0] {
        let (b0, b1) = steady(change);
        let (a0, a1) = steady(change + 1.0);
        let before = oscillation(&trace, 0, b0, b1);
        let after = oscillation(&trace, 0, a0, a1);
        let rise = after.frequency / before.frequency;
        assert!((rise / 2f64.sqrt() - 1.0).abs() < 0.03, "change {change}: frequency x{rise:.4}");
        let t = change * segment;
        let transition = largest_step(&theta_window(&trace, 0, t - 0.5, t + 5.0));
        let steady_step =
            largest_step(&theta_window(&trace, 0, b0, b1)).max(largest_step(&theta_window(&trace, 0, a0, a1)));
        assert!(
            transition <= 1.5 * steady_step,
            "change {change}: step {transition:.3e} rad in the transition vs {steady_step:.3e} steady"
        );
    }
}

fn wrapped(angle: f64) -> f64 {
    (angle + PI).rem_euclid(TAU) - PI
}

/// Degrees by which the gait of `trace` between `from` and `to` s misses the anti-phase
/// relations: left/right hips, and each shoulder against the hip of its side.
fn gait_error_degrees(p: &NetworkParams, trace: &cpgmotion_core::cpg::Trace, from: f64, to: f64) -> f64 {
    let idx = |n: &str| p.index_of(n).unwrap();
    let off = |a: &str, b: &str| {
        let (wa, wb) = (theta_window(trace, idx(a), from, to), theta_window(trace, idx(b), from, to));
        wrapped(phase_lag(&wa, &wb, p.dt).unwrap() - PI).abs().to_degrees()
    };
    off("hip_l", "hip_r").max(off("hip_l", "shoulder_l")).max(off("hip_r", "shoulder_r"))
}

/// From 10 random starts near rest, one common frequency and the anti-phase
/// gait (within 10 degrees) within 5 cycles. The angle coupling and the dampers do it:
/// over 100 seeded starts (this loop widened) the worst was 0.68 degrees by cycle 5,
/// the median 0.45 (with the angle coupling alone 9.0; docs/engine.md), so 2 degrees
/// is asserted.
#[test]
fn humanoid_locks_into_the_anti_phase_gait_from_random_starts_near_rest() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let mut rng = Rng::new(2);
    let mut locked_by_cycle_5 = 0;
    for trial in 0..10 {
        // Near rest: small random firing rates, adaptations and angles.
        let start: Vec<ControllerState> = (0..p.controllers.len())
            .map(|_| ControllerState {
                x1: rng.uniform(0.0, 0.05),
                x2: rng.uniform(0.0, 0.05),
                a1: rng.uniform(0.0, 0.05),
                a2: rng.uniform(0.0, 0.05),
                theta: rng.uniform(-0.05, 0.05),
                dtheta: rng.uniform(-0.05, 0.05),
            })
            .collect();
        let trace = simulate(&p, Some(&start), 60.0, &[]).unwrap();
        // Cycles 5 to 10 (about 5 s to 10 s at 1 Hz): one common frequency.
        let f0 = oscillation(&trace, 0, 5.0, 10.0).frequency;
        for ctrl in 0..p.controllers.len() {
            let f = oscillation(&trace, ctrl, 5.0, 10.0).frequency;
            assert!((f / f0 - 1.0).abs() < 0.01, "trial {trial}: controller {ctrl} at {f:.4} Hz, hip_l {f0:.4} Hz");
        }
        let by_cycle_5 = gait_error_degrees(&p, &trace, 5.0, 10.0);
        if by_cycle_5 < 10.0 {
            locked_by_cycle_5 += 1;
        }
        assert!(by_cycle_5 < 2.0, "trial {trial}: gait {by_cycle_5:.2} degrees from anti-phase in cycles 5 to 10");
        let late = gait_error_degrees(&p, &trace, 50.0, 60.0);
        assert!(late < 2.0, "trial {trial}: gait {late:.1} degrees from anti-phase after 50 cycles");
    }
    assert_eq!(locked_by_cycle_5, 10, "only {locked_by_cycle_5} of 10 starts in the anti-phase gait by cycle 5");
}

#[test]
fn humanoid_start_state_is_the_anti_phase_gait() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let trace = run(&p, 40.0, &[]);
    // While the amplitude grows from the rest point (the first 10 s) the phases are
    // within 1.5 degrees of the gait (measured 1.4 to 1.5), then within 0.5.
    let early = gait_error_degrees(&p, &trace, 2.0, 10.0);
    assert!(early < 2.0, "gait {early:.2} degrees from anti-phase in 2 to 10 s");
    let steady = gait_error_degrees(&p, &trace, 20.0, 40.0);
    assert!(steady < 0.5, "gait {steady:.2} degrees from anti-phase in 20 to 40 s");
}

#[test]
fn frame_rate_does_not_change_the_state_at_10_s() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let at_10s = |fps: u32| {
        let mut net = Network::new(&p).unwrap();
        for _ in 0..10 * fps {
            net.advance(1.0 / fps as f64).unwrap();
        }
        assert_eq!(net.steps(), (10.0 / p.dt).round() as u64, "{fps} fps");
        (0..7).map(|i| net.state(i).unwrap()).collect::<Vec<_>>()
    };
    let reference = at_10s(60);
    for fps in [30, 144] {
        for (a, b) in at_10s(fps).iter().zip(&reference) {
            for (x, y) in
                [(a.x1, b.x1), (a.x2, b.x2), (a.a1, b.a1), (a.a2, b.a2), (a.theta, b.theta), (a.dtheta, b.dtheta)]
            {
                assert!((x - y).abs() <= 1e-12, "{fps} fps: {x} vs {y}");
            }
        }
    }
}

#[test]
fn frame_times_shorter_than_a_step_accumulate() {
    let p = NetworkParams::single("j", DEFAULT_STIFFNESS);
    let mut net = Network::new(&p).unwrap();
    let mut taken = 0;
    for _ in 0..1000 {
        taken += net.advance(p.dt / 4.0).unwrap();
    }
    assert_eq!(taken, 250);
    assert!(net.advance(f64::NAN).is_err());
    assert!(net.advance(-1e-3).is_err());
    assert_eq!(net.steps(), 250, "a rejected frame time takes no step");
}

#[test]
fn runs_are_bit_identical_and_batches_match_single_networks() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS * 1.3);
    let a = run(&p, 10.0, &[]);
    let b = run(&p, 10.0, &[]);
    assert!(a.theta.iter().zip(&b.theta).all(|(x, y)| x.to_bits() == y.to_bits()));
    assert!(a.x1.iter().zip(&b.x1).all(|(x, y)| x.to_bits() == y.to_bits()));

    // Characters with different controls in one batch equal their own single networks,
    // in both layouts: 3 characters get a record each, 11 share records eight at a time
    // (not a multiple of eight: exercises the padded block).
    for n_chars in [3, 11] {
        let mut batch = NetworkBatch::new(&p, n_chars).unwrap();
        let mut singles: Vec<Network> = (0..n_chars).map(|_| Network::new(&p).unwrap()).collect();
        for (ch, single) in singles.iter_mut().enumerate() {
            let tonic = 1.0 + 0.1 * ch as f64;
            batch.set_control(ch, 0, Control::Tonic1, tonic).unwrap();
            single.set_control(0, Control::Tonic1, tonic).unwrap();
        }
        batch.step(2000);
        for (ch, single) in singles.iter_mut().enumerate() {
            single.step(2000);
            for i in 0..7 {
                let (s, b) = (single.state(i).unwrap(), batch.state(ch, i).unwrap());
                assert_eq!(s.theta.to_bits(), b.theta.to_bits(), "{n_chars} characters: {ch} controller {i}");
                assert_eq!(s.x2.to_bits(), b.x2.to_bits(), "{n_chars} characters: {ch} controller {i}");
            }
        }
    }
}

/// The player's speed-up warp: scaling one character's neurons multiplies exactly its
/// x and adaptation, in both layouts, and leaves its joints and every other character's
/// bits alone; a factor or result out of range is refused and changes nothing.
#[test]
fn scaling_a_characters_neurons_touches_nothing_else() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    for n_chars in [1, 3, 11] {
        let mut batch = NetworkBatch::new(&p, n_chars).unwrap();
        batch.step(1234);
        let before: Vec<Vec<ControllerState>> =
            (0..n_chars).map(|ch| (0..7).map(|i| batch.state(ch, i).unwrap()).collect()).collect();
        let target = n_chars / 2;
        batch.scale_neurons(target, 1.25).unwrap();
        for (ch, states) in before.iter().enumerate() {
            for (i, b) in states.iter().enumerate() {
                let a = batch.state(ch, i).unwrap();
                let factor = if ch == target { 1.25 } else { 1.0 };
                for (x, y) in [(a.x1, b.x1), (a.x2, b.x2), (a.a1, b.a1), (a.a2, b.a2)] {
                    assert_eq!(x.to_bits(), (y * factor).to_bits(), "{n_chars} characters: {ch} controller {i}");
                }
                assert_eq!((a.theta.to_bits(), a.dtheta.to_bits()), (b.theta.to_bits(), b.dtheta.to_bits()));
            }
        }
        let now: Vec<ControllerState> = (0..7).map(|i| batch.state(target, i).unwrap()).collect();
        for bad in [0.0, -1.0, f64::NAN, f64::INFINITY, 1e300] {
            let message = batch.scale_neurons(target, bad).unwrap_err().to_string();
            assert!(message.contains("neuron"), "{bad}: {message}");
            assert_eq!((0..7).map(|i| batch.state(target, i).unwrap()).collect::<Vec<_>>(), now, "{bad}");
        }
        assert!(batch.scale_neurons(n_chars, 1.1).unwrap_err().to_string().contains("out of range"));
    }
}

#[test]
fn invalid_parameters_name_the_parameter() {
    let expect_err = |p: NetworkParams, needle: &str| {
        let e = Network::new(&p).expect_err("should be refused").to_string();
        assert!(e.contains(needle), "message '{e}' should name {needle}");
        assert!(!e.contains('\n'), "one line: {e}");
    };
    for bad in [-1.0, 0.0, f64::NAN, f64::INFINITY] {
        expect_err(NetworkParams::humanoid(bad), "stiffness");
    }
    for bad in [0.0, -0.01, f64::NAN] {
        expect_err(NetworkParams { dt: bad, ..NetworkParams::humanoid(DEFAULT_STIFFNESS) }, "dt");
    }
    let with = |f: &dyn Fn(&mut NetworkParams)| {
        let mut p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
        f(&mut p);
        p
    };
    // Outside 1 + tau_x/tau_a < w < 1 + beta.
    expect_err(
        with(&|p| p.controllers[2].oscillator.mutual_inhibition = 1.05),
        "mutual_inhibition of controller knee_l",
    );
    expect_err(with(&|p| p.controllers[2].oscillator.mutual_inhibition = 3.6), "mutual_inhibition");
    expect_err(with(&|p| p.controllers[0].oscillator.tau_a = -2.0), "tau_a");
    expect_err(with(&|p| p.controllers[0].damping = f64::NAN), "damping");
    expect_err(with(&|p| p.controllers[0].tonic = [1.0, 0.0]), "tonic2");
    // Finite but absurd: refused before anything can overflow.
    expect_err(with(&|p| p.controllers[0].tonic = [f64::MAX, 1.0]), "tonic1 of controller hip_l");
    expect_err(with(&|p| p.couplings[3].weight = -1e300), "weight of coupling");
    expect_err(with(&|p| p.couplings[0].weight = f64::NAN), "weight of coupling hip_l -> hip_r");
    expect_err(with(&|p| p.couplings[0].to = 99), "coupling 0");
    expect_err(with(&|p| p.couplings[1].damping_weight = f64::NAN), "damping_weight of coupling hip_r -> hip_l");
    // The dampers multiply the damping a step must stay stable under: hip_l's two
    // (e = 2 from hip_r) allow 2 / (dt x 5) = 192 1/s at 1/480 s, knee_l's 240.
    expect_err(with(&|p| p.controllers[0].damping = 200.0), "damping of controller hip_l: 200 (with dt");
    assert!(Network::new(&with(&|p| p.controllers[2].damping = 200.0)).is_ok());
    // A step too coarse for the stiffness would not be stable.
    expect_err(with(&|p| p.dt = 0.09), "dt");

    let mut net = Network::new(&NetworkParams::humanoid(DEFAULT_STIFFNESS)).unwrap();
    let e = net.set_control(0, Control::Stiffness, f64::NAN).unwrap_err().to_string();
    assert!(e.contains("stiffness of controller hip_l"), "{e}");
    let e = net.set_control(0, Control::Damping, 200.0).unwrap_err().to_string();
    assert!(e.contains("must be at most 192"), "{e}");
    assert!(net.set_control(9, Control::Stiffness, 1.0).is_err());
    assert!(net.state(9).is_err());
}

#[test]
fn extreme_valid_parameters_never_produce_nan() {
    let mut p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let k_max = (cpgmotion_core::cpg::params::MAX_DT_TIMES_OMEGA / p.dt).powi(2);
    for (i, c) in p.controllers.iter_mut().enumerate() {
        c.stiffness = if i % 2 == 0 { k_max } else { 1e-3 };
        c.damping = 1e-6;
        c.tonic = [1e-9, 1e6];
    }
    let trace = run(&p, 20.0, &[]);
    assert!(trace.theta.iter().chain(&trace.x1).chain(&trace.dtheta).all(|v| v.is_finite()));
    // Every damping at the largest its dampers allow, from a start off the gait.
    let mut p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    for i in 0..p.controllers.len() {
        p.controllers[i].damping = cpgmotion_core::cpg::params::max_damping(p.dt, p.damping_spread(i));
    }
    let mut start = p.start_state();
    start[0].theta = 1.0;
    let trace = simulate(&p, Some(&start), 20.0, &[]).unwrap();
    assert!(trace.dtheta.iter().all(|v| v.is_finite() && v.abs() < 1e3), "the damped step stays stable");
}

/// The dampers between the PDs (docs/engine.md) act only off the gait: from the
/// start state (in the gait's pattern) the humanoid runs the same with and without
/// them, and a pushed hip comes back to its partner's mirror many times faster.
#[test]
fn dampers_are_silent_in_the_gait_and_pull_a_pushed_hip_back() {
    let with = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let mut without = with.clone();
    without.couplings.iter_mut().for_each(|c| c.damping_weight = 0.0);
    assert!(with.couplings.iter().any(|c| c.damping_weight != 0.0));
    let (a, b) = (run(&with, 20.0, &[]), run(&without, 20.0, &[]));
    let apart = a.theta.iter().zip(&b.theta).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(apart < 1e-9, "the gait differs by {apart:e} rad");
    // Push hip_l by half its amplitude at 20 s; 2 s later (about two cycles), how far
    // are the hips from mirror images (theta_l + theta_r), relative to the amplitude?
    let amplitude = oscillation(&a, 0, 10.0, 20.0).amplitude;
    let mismatch = |p: &NetworkParams| {
        let mut net = Network::new(p).unwrap();
        net.step((20.0 / p.dt).round() as u64);
        let mut hip = net.state(0).unwrap();
        hip.theta += 0.5 * amplitude;
        net.set_state(0, hip).unwrap();
        net.step((2.0 / p.dt).round() as u64);
        let mut worst = 0.0f64;
        for _ in 0..(1.0 / p.dt) as usize {
            net.step(1);
            worst = worst.max((net.state(0).unwrap().theta + net.state(1).unwrap().theta).abs());
        }
        worst / amplitude
    };
    let (damped, undamped) = (mismatch(&with), mismatch(&without));
    eprintln!("hips off their mirror 2 to 3 s after a push: {damped:.4} with dampers, {undamped:.4} without");
    // Measured 0.0012 against 0.17.
    assert!(damped < 0.1 * undamped, "{damped:.4} against {undamped:.4}");
}

#[test]
fn humanoid_keeps_a_clean_limit_cycle_from_half_to_twice_the_speed() {
    for speed in [0.5, 0.75, 1.0, 1.5, 2.0] {
        let p = NetworkParams::humanoid(DEFAULT_STIFFNESS * speed * speed);
        // Slow speeds settle slowly (amplitude time constant 2/b): judge the last 20 cycles.
        let duration = 60.0 + 20.0 / speed;
        let trace = run(&p, duration, &[]);
        let from = duration - 20.0 / speed;
        let f0 = oscillation(&trace, 0, from, duration).frequency;
        for ctrl in 0..p.controllers.len() {
            let o = oscillation(&trace, ctrl, from, duration);
            assert!(
                (o.frequency / f0 - 1.0).abs() < 1e-3,
                "speed {speed}: controller {ctrl} at {:.4} Hz vs {f0:.4}",
                o.frequency
            );
            assert!(o.amplitude > 0.1, "speed {speed}: controller {ctrl} amplitude {:.3}", o.amplitude);
            // Clean: every cycle's peak is the same.
            let w = theta_window(&trace, ctrl, from, duration);
            let peaks: Vec<f64> = w.windows(3).filter(|s| s[1] > s[0] && s[1] >= s[2]).map(|s| s[1]).collect();
            let spread = peaks.iter().fold(f64::NEG_INFINITY, |a, &b| a.max(b))
                - peaks.iter().fold(f64::INFINITY, |a, &b| a.min(b));
            assert!(spread < 1e-3 * o.amplitude, "speed {speed}: controller {ctrl} peaks vary by {spread:.2e}");
        }
        assert!((f0 / speed - 1.0).abs() < 0.06, "speed {speed}: network at {f0:.3} Hz");
    }
}

/// The player's per-tick write: four controls at once, checked as `set_control` checks
/// them (its fast comparison against precomputed limits must refuse exactly what the
/// full check refuses), and nothing changes when one is refused.
#[test]
fn writing_a_controllers_controls_at_once_checks_each_and_is_all_or_nothing() {
    let p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
    let mut batch = NetworkBatch::new(&p, 3).unwrap();
    let read = |b: &NetworkBatch, ctrl: usize| Control::ALL.map(|c| b.control(1, ctrl, c).unwrap());
    batch.set_controls_with_warp(1, 2, [50.0, 1.5, 1.2, 0.8], 0.0).unwrap();
    assert_eq!(read(&batch, 2), [50.0, 1.5, 1.2, 0.8]);
    // The warp lowers the damping the step integrates with.
    batch.set_controls_with_warp(1, 2, [50.0, 1.5, 1.2, 0.8], 0.5).unwrap();
    assert_eq!(read(&batch, 2)[1], 1.0);
    let before = read(&batch, 0);
    let refused = [
        ([50.0, 1.5, 1.2, f64::NAN], 0.0, "tonic2 of controller hip_l"),
        ([-1.0, 1.5, 1.2, 0.8], 0.0, "stiffness of controller hip_l"),
        ([(0.5 / p.dt).powi(2) * 1.0001, 1.5, 1.2, 0.8], 0.0, "dt * sqrt(stiffness) <= 0.5"),
        // hip_l's dampers (e = 2) allow 2 / (dt x 5) = 192 1/s.
        (
            [50.0, 193.0, 1.2, 0.8],
            0.0,
            "damping of controller hip_l: 193 (with dt = 0.0020833333333333333 s it must be at most 192",
        ),
        ([50.0, 1.5, 1.2, 0.8], -200.0, "time warp of controller hip_l"),
        ([50.0, 1.5, 1.2, 2e6], 0.0, "tonic2 of controller hip_l: 2000000 (must be > 0 and <= 1e6)"),
    ];
    for (values, warp, needle) in refused {
        let e = batch.set_controls_with_warp(1, 0, values, warp).unwrap_err().to_string();
        assert!(e.contains(needle), "{values:?}, warp {warp}: '{e}' should contain '{needle}'");
        assert_eq!(read(&batch, 0), before, "nothing changes when a value is refused");
    }
    // At the limits exactly: accepted.
    let largest_damping = cpgmotion_core::cpg::params::max_damping(p.dt, p.damping_spread(0));
    batch.set_controls_with_warp(1, 0, [(0.5 / p.dt).powi(2), largest_damping, 1e6, 1e-300], 0.0).unwrap();
    assert_eq!(read(&batch, 0)[1], largest_damping);
}
