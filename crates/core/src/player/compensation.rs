//! The speed compensation: at each speed factor, the stiffness that gives that speed, the
//! tonic that keeps the fitted amplitude (the network's homogeneity), and each
//! controller's gain, which its conversions divide out.

use super::conversions::CompiledConversion;
use crate::cpg::{calibrate, measure, ControllerState, Network, NetworkParams};
use crate::error::{Error, Result};

/// Speed factors at which the compensation is measured: 2^(k/8) for k = -8..=8, the
/// player's range 0.5 to 2 (interpolation between neighbours 9% apart stays within 0.1%
/// of the measured amplitudes).
pub const COMPENSATION_SPEEDS: [f64; 17] = {
    // 2^(k/8), k = -8..=8, built by exact doubling/halving from the 2^(k/8) of k = 0..7.
    const EIGHTHS: [f64; 8] = [
        1.0,
        1.0905077326652577,
        1.189207115002721,
        1.2968395546510096,
        std::f64::consts::SQRT_2,
        1.5422108254079407,
        1.681792830507429,
        1.8340080864093424,
    ];
    let mut s = [0.0; 17];
    let mut k = 0;
    while k < 8 {
        s[k] = 0.5 * EIGHTHS[k];
        s[k + 8] = EIGHTHS[k];
        k += 1;
    }
    s[16] = 2.0;
    s
};

/// At one speed: the stiffness factor, the tonic factor, and each controller's amplitude
/// relative to the fitted one (after the tonic factor).
#[derive(Debug, Clone, PartialEq)]
pub struct SpeedCompensation {
    /// The speed factor.
    pub speed: f64,
    /// Stiffness (and damping) factor.
    pub stiffness: f64,
    /// Tonic factor.
    pub tonic: f64,
    /// Each controller's gain: its amplitude over the fitted one, refined so its main
    /// channel keeps its fitted output amplitude, shape (n_controllers,).
    pub amplitude: Vec<f64>,
}

/// Every controller's (theta, dtheta) when `params` runs from `state` for 3 periods,
/// sampled every step over 5 more, shape (n_controllers, steps) each.
fn trace(params: &NetworkParams, state: &[ControllerState], period: f64) -> Result<Vec<(Vec<f64>, Vec<f64>)>> {
    let n = params.controllers.len();
    let mut net = Network::new(params)?;
    net.set_states(state)?;
    net.step((3.0 * period / params.dt).ceil() as u64);
    let steps = (5.0 * period / params.dt).ceil() as usize;
    let mut traces = vec![(Vec::with_capacity(steps), Vec::with_capacity(steps)); n];
    for _ in 0..steps {
        net.step(1);
        for (i, (theta, dtheta)) in traces.iter_mut().enumerate() {
            let s = net.state(i)?;
            theta.push(s.theta);
            dtheta.push(s.dtheta);
        }
    }
    Ok(traces)
}

/// Amplitude (half the range, parabola-refined) of an oscillating `signal` sampled every
/// `dt` s; an error naming `period` if it does not oscillate.
fn amplitude(signal: &[f64], dt: f64, period: f64) -> Result<f64> {
    measure(signal, dt)
        .map(|o| o.amplitude)
        .ok_or_else(|| Error::Invalid(format!("the model's network stops oscillating at a period of {period:.3} s")))
}

/// Amplitude of `conversion`'s output over the controller's `trace` scaled by `scale`
/// (the tonic factor: by homogeneity, the compensated trace), at angular frequency
/// `omega` and `gain`.
fn output_amplitude(
    conversion: &CompiledConversion,
    trace: &(Vec<f64>, Vec<f64>),
    scale: f64,
    omega: f64,
    gain: f64,
    dt: f64,
) -> Result<f64> {
    let q: Vec<f64> =
        trace.0.iter().zip(&trace.1).map(|(&t, &d)| conversion.apply(t * scale, d * scale, omega, gain)).collect();
    amplitude(&q, dt, std::f64::consts::TAU / omega)
}

/// The gain at which `conversion`, fed the controller's `trace` scaled by `scale` at
/// angular frequency `omega`, has the output amplitude `target`: a few secant steps on
/// the gain from `start` (the output amplitude falls smoothly as the gain grows).
fn output_gain(
    conversion: &CompiledConversion,
    trace: &(Vec<f64>, Vec<f64>),
    scale: f64,
    omega: f64,
    start: f64,
    dt: f64,
    target: f64,
) -> Result<f64> {
    let output = |gain: f64| output_amplitude(conversion, trace, scale, omega, gain, dt);
    let (mut g0, mut e0) = (start, output(start)? - target);
    let mut g1 = start * (1.0 + 0.01 * e0.signum());
    for _ in 0..6 {
        let e1 = output(g1)? - target;
        if e1 == e0 || (e1 / target).abs() < 1e-6 {
            break;
        }
        let next = g1 - e1 * (g1 - g0) / (e1 - e0);
        // Stay near the state-based gain: the waveform changes only a few percent.
        let next = next.clamp(0.8 * start, 1.25 * start);
        (g0, e0, g1) = (g1, e1, next);
    }
    Ok(g1)
}

/// The compensation at every speed of [`COMPENSATION_SPEEDS`]: the stiffness calibrated
/// to the speed's frequency (the coupled network's frequency grows a little slower than
/// sqrt(k), so k s^2 would fall short), the tonic factor that restores the hip's
/// amplitude there, and each controller's gain. The damping ratio grows with the speed
/// (b/k is fixed), which changes the controllers' waveforms a little; so the gain of a
/// controller with a main channel (`main`, per controller: the conversion of its own
/// joint's main channel) is the one that restores that channel's output amplitude, and
/// the others' gain is their state's amplitude ratio.
pub(super) fn measure_compensation(
    params: &NetworkParams,
    start: &[ControllerState],
    period: f64,
    main: &[Option<CompiledConversion>],
) -> Result<Vec<SpeedCompensation>> {
    let dt = params.dt;
    let omega = std::f64::consts::TAU / period;
    let reference_trace = trace(params, start, period)?;
    let reference: Vec<f64> = reference_trace.iter().map(|t| amplitude(&t.0, dt, period)).collect::<Result<_>>()?;
    let reference_output: Vec<Option<f64>> = main
        .iter()
        .zip(&reference_trace)
        .map(|(conv, t)| conv.map(|c| output_amplitude(&c, t, 1.0, omega, 1.0, dt)).transpose())
        .collect::<Result<_>>()?;
    let at = |s: f64| -> Result<SpeedCompensation> {
        if s == 1.0 {
            return Ok(SpeedCompensation {
                speed: 1.0,
                stiffness: 1.0,
                tonic: 1.0,
                amplitude: vec![1.0; reference.len()],
            });
        }
        let cal = calibrate(params, 0, period / s)?;
        let traces = trace(&cal.params, &cal.state, cal.period)?;
        let a: Vec<f64> = traces.iter().map(|t| amplitude(&t.0, dt, cal.period)).collect::<Result<_>>()?;
        // Scaling every tonic by c scales every state by c (homogeneity).
        let tonic = reference[0] / a[0];
        let gains = (0..a.len())
            .map(|i| {
                let state_gain = tonic * a[i] / reference[i];
                match (main[i], reference_output[i]) {
                    (Some(conv), Some(target)) if target > 0.0 => {
                        output_gain(&conv, &traces[i], tonic, omega * s, state_gain, dt, target)
                    }
                    _ => Ok(state_gain),
                }
            })
            .collect::<Result<_>>()?;
        Ok(SpeedCompensation {
            speed: s,
            stiffness: cal.params.controllers[0].stiffness / params.controllers[0].stiffness,
            tonic,
            amplitude: gains,
        })
    };
    // Outward from speed 1, each way until the network stops oscillating (a fast run's
    // network can die before 2x): the model then plays the speeds measured.
    let one = COMPENSATION_SPEEDS.iter().position(|&s| s == 1.0).expect("speed 1 is measured");
    let mut slower: Vec<SpeedCompensation> =
        COMPENSATION_SPEEDS[..one].iter().rev().map_while(|&s| at(s).ok()).collect();
    slower.reverse();
    let faster = COMPENSATION_SPEEDS[one + 1..].iter().map_while(|&s| at(s).ok());
    Ok(slower.into_iter().chain(std::iter::once(at(1.0)?)).chain(faster).collect())
}
