//! Whatever parameters a user passes, the engine either refuses them with an error or
//! produces finite output: never a panic, never NaN.

mod support;

use cpgmotion_core::cpg::clock::MAX_FRAME_TIME;
use cpgmotion_core::cpg::{simulate, Control, Network, NetworkParams, ParameterChange, DEFAULT_STIFFNESS};
use support::Rng;

/// A value that is often valid, sometimes at an edge, sometimes garbage.
fn wild(rng: &mut Rng, typical: f64) -> f64 {
    match (rng.uniform(0.0, 10.0)) as u32 {
        0 => f64::NAN,
        1 => {
            [f64::INFINITY, f64::NEG_INFINITY, 0.0, -0.0, f64::MAX, f64::MIN_POSITIVE][(rng.uniform(0.0, 6.0)) as usize]
        }
        2 => -typical * rng.uniform(0.0, 3.0),
        3 => typical * 10f64.powf(rng.uniform(-12.0, 12.0)),
        _ => typical * rng.uniform(0.2, 3.0),
    }
}

#[test]
fn random_parameters_are_refused_or_give_finite_motion() {
    let mut rng = Rng::new(7);
    let (mut accepted, mut refused) = (0, 0);
    for _ in 0..400 {
        let mut p = NetworkParams::humanoid(DEFAULT_STIFFNESS);
        // One parameter of one controller, coupling or the step goes wild.
        let c = &mut p.controllers[(rng.uniform(0.0, 7.0)) as usize];
        match (rng.uniform(0.0, 12.0)) as u32 {
            0 => c.stiffness = wild(&mut rng, DEFAULT_STIFFNESS),
            1 => c.damping = wild(&mut rng, 1.2),
            2 => c.tonic[0] = wild(&mut rng, 1.0),
            3 => c.tonic[1] = wild(&mut rng, 1.0),
            4 => c.oscillator.tau_x = wild(&mut rng, 0.2),
            5 => c.oscillator.tau_a = wild(&mut rng, 2.0),
            6 => c.oscillator.beta = wild(&mut rng, 2.5),
            7 => c.oscillator.mutual_inhibition = wild(&mut rng, 2.0),
            8 => c.oscillator.feedback_gain = wild(&mut rng, 5.0),
            9 => c.start_bias = wild(&mut rng, 0.1),
            10 => p.couplings[(rng.uniform(0.0, 10.0)) as usize].weight = wild(&mut rng, 6.0),
            _ => p.dt = wild(&mut rng, 1.0 / 600.0),
        }
        let schedule =
            [ParameterChange { time: 0.5, controller: None, control: Control::Stiffness, value: wild(&mut rng, 60.0) }];
        match simulate(&p, None, 2.0, &schedule) {
            Ok(trace) => {
                accepted += 1;
                assert!(trace.theta.iter().chain(&trace.x1).chain(&trace.dtheta).all(|v| v.is_finite()), "{p:?}");
            }
            Err(e) => {
                refused += 1;
                let message = e.to_string();
                assert!(!message.is_empty() && !message.contains('\n'), "{message}");
            }
        }
    }
    // Both paths were exercised.
    assert!(accepted > 50 && refused > 50, "accepted {accepted}, refused {refused}");
}

#[test]
fn random_runtime_controls_and_frame_times_never_break_a_running_network() {
    let mut rng = Rng::new(11);
    let mut net = Network::new(&NetworkParams::humanoid(DEFAULT_STIFFNESS)).unwrap();
    let n = net.n_controllers();
    let (mut accepted, mut refused, mut frames) = (0, 0, 0);
    for _ in 0..2000 {
        let ctrl = (rng.uniform(0.0, 9.0)) as usize; // sometimes out of range
        let control = Control::ALL[(rng.uniform(0.0, 4.0)) as usize];
        let typical = if control == Control::Stiffness { DEFAULT_STIFFNESS } else { 1.0 };
        let value = wild(&mut rng, typical);
        let before = (ctrl < n).then(|| net.control(ctrl, control).unwrap());
        match net.set_control(ctrl, control, value) {
            Ok(()) => {
                accepted += 1;
                assert!(
                    ctrl < n && value.is_finite() && value > 0.0,
                    "controller {ctrl}: {control:?} {value} accepted"
                );
                assert_eq!(net.control(ctrl, control).unwrap(), value);
            }
            Err(e) => {
                refused += 1;
                let message = e.to_string();
                assert!(!message.contains('\n'), "{message}");
                // Only what is out of range is refused (an everyday value never), and a
                // refusal changes nothing.
                assert!(
                    ctrl >= n || !(value > 0.2 * typical && value < 3.0 * typical),
                    "controller {ctrl}: {control:?} {value} refused: {message}"
                );
                match before {
                    Some(before) => assert_eq!(net.control(ctrl, control).unwrap(), before, "{message}"),
                    None => assert!(message.contains(&ctrl.to_string()), "{message}"),
                }
            }
        }
        let frame_time = wild(&mut rng, 1.0 / 60.0);
        let time = net.time();
        if !(frame_time.is_finite() && frame_time >= 0.0) || frame_time > MAX_FRAME_TIME {
            let message = net.advance(frame_time).unwrap_err().to_string();
            assert!(message.contains("frame time") && !message.contains('\n'), "{frame_time}: {message}");
            assert_eq!(net.time(), time, "a refused frame time moves no time");
        } else if frame_time <= 0.05 {
            net.advance(frame_time).unwrap();
            frames += 1;
        }
    }
    assert!(
        accepted > 300 && refused > 300 && frames > 1000,
        "accepted {accepted}, refused {refused}, {frames} frames"
    );
    for i in 0..n {
        let s = net.state(i).unwrap();
        assert!([s.x1, s.x2, s.a1, s.a2, s.theta, s.dtheta].iter().all(|v| v.is_finite()));
    }
}
