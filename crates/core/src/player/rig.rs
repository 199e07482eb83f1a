//! A model compiled for playback: its conversions with their phases' sines and cosines
//! precomputed, the joints' mean rotations, where the root's channels are, and the
//! stiffness and tonic that give each speed at the fitted amplitude.

use crate::conversion::{chebyshev, mode};
use crate::cpg::{measure, ControllerState, Network, NetworkParams};
use crate::error::{Error, Result};
use crate::fit::calibrate::calibrate;
use crate::fit::projection::MAX_HARMONICS;
use crate::math;
use crate::mocap::roles::Role;
use crate::model::Model;
use glam::DQuat;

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
    /// Stiffness (and damping) factor.
    pub stiffness: f64,
    /// Tonic factor.
    pub tonic: f64,
    /// Each controller's gain: its amplitude over the fitted one, refined so its main
    /// channel keeps its fitted output amplitude, shape (n_controllers,).
    pub amplitude: Vec<f64>,
}

/// Most controllers a played model may have (the player keeps their states on the stack).
pub const MAX_CONTROLLERS: usize = 32;

/// One channel's conversion, ready to evaluate.
#[derive(Debug, Clone, Copy)]
pub struct CompiledConversion {
    /// Driving controller.
    pub controller: usize,
    /// 1 / scale.
    inverse_scale: f64,
    /// Number of modes.
    modes: usize,
    /// (cos phi_h, sin phi_h).
    cos_sin: [(f64, f64); MAX_HARMONICS],
    /// a_0..a_N.
    coefficients: [f64; MAX_HARMONICS + 1],
    /// Largest |m_h / s| over the fitted cycle, per mode: beyond it the argument of
    /// modes 3 and up is softly limited (see [`soft_limit`]).
    limits: [f64; MAX_HARMONICS],
}

/// Share of a mode's fitted range by which its argument may exceed it.
pub const EXTRAPOLATION: f64 = 0.1;

/// `z` when |z| <= `limit`, else limited smoothly to within `limit (1 + EXTRAPOLATION)`:
/// `limit + e tanh((|z| - limit) / e)` with e = EXTRAPOLATION x limit, which has the slope
/// and curvature of the identity where it starts (no kink, no jerk). A Chebyshev
/// polynomial of degree 3 to 8 fitted over the drive's range grows explosively beyond it
/// (T_8(1.25) = 128), and a push, a blend's first moments or a large tonic change take the
/// drive there; modes 1 and 2 (the paper's) extrapolate mildly and are left exact, so a
/// tonic change still reshapes the motion as in the paper's figure 5.
#[inline]
pub fn soft_limit(z: f64, limit: f64) -> f64 {
    let x = z.abs();
    if x <= limit {
        return z;
    }
    let e = EXTRAPOLATION * limit;
    (limit + e * math::tanh((x - limit) / e)).copysign(z)
}

impl CompiledConversion {
    /// The output for controller state (theta, dtheta) at angular frequency `omega`, the
    /// controller's amplitude being `gain` times the fitted one.
    #[inline]
    pub fn apply(&self, theta: f64, dtheta: f64, omega: f64, gain: f64) -> f64 {
        let k = self.inverse_scale / gain;
        self.apply_normalised(theta * k, dtheta * k / omega)
    }

    /// The output for the normalised state u = theta / s, v = dtheta / (Omega s) (s the
    /// controller's fitted amplitude, the same for every channel it drives: compute it
    /// once per controller).
    #[inline]
    pub fn apply_normalised(&self, u: f64, v: f64) -> f64 {
        let mut q = self.coefficients[0];
        for h in 0..self.modes {
            let m = mode(u, v, self.cos_sin[h]);
            let m = if h >= 2 { soft_limit(m, self.limits[h]) } else { m };
            q += self.coefficients[h + 1] * chebyshev(m, h + 1);
        }
        q
    }
}

/// A model ready to play.
#[derive(Debug, Clone)]
pub struct Rig {
    /// The model.
    pub model: Model,
    /// Every channel's conversion, in channel order.
    pub conversions: Vec<CompiledConversion>,
    /// The fitted angular frequency, rad/s.
    pub omega: f64,
    /// The compensation at each of [`COMPENSATION_SPEEDS`].
    pub compensation: Vec<SpeedCompensation>,
    /// Each joint's mean rotation.
    pub mean_rotations: Vec<DQuat>,
    /// Each controller's amplitude over the fitted cycle (half its range), rad.
    pub amplitude: Vec<f64>,
    /// Per controller, 1 / the scale its conversions normalise by (1 if it drives none).
    pub inverse_scale: Vec<f64>,
    /// Per joint, its rotation if none of its three channels moves (helper joints,
    /// fingers the capture never moved): computed once instead of every frame.
    pub constant_rotations: Vec<Option<DQuat>>,
}

/// Index of the first root channel (after three per joint).
pub fn root_channels(n_joints: usize) -> usize {
    3 * n_joints
}

impl Rig {
    /// Compiles `model` and measures its speed compensation: at each speed factor s the
    /// stiffness (damping at the same ratio) is calibrated to the frequency s f, and the
    /// tonic that restores the hip's amplitude there is, by the network's positive
    /// homogeneity (scaling every tonic scales every state and keeps the frequency), the
    /// ratio of the amplitudes.
    pub fn new(model: &Model) -> Result<Rig> {
        model.validate()?;
        if model.network.controllers.len() > MAX_CONTROLLERS {
            return Err(Error::Invalid(format!(
                "the model has {} controllers; the player plays at most {MAX_CONTROLLERS}",
                model.network.controllers.len()
            )));
        }
        let n_ctrl = model.network.controllers.len();
        let conversions: Vec<CompiledConversion> = model
            .channels
            .iter()
            .map(|c| {
                let conv = &c.conversion;
                let mut cos_sin = [(1.0, 0.0); MAX_HARMONICS];
                let mut coefficients = [0.0; MAX_HARMONICS + 1];
                let mut limits = [0.0; MAX_HARMONICS];
                for (h, &phase) in conv.phases.iter().enumerate() {
                    cos_sin[h] = (math::cos(phase), math::sin(phase));
                    let i = conv.controller;
                    limits[h] = (0..model.phase_samples())
                        .map(|s| {
                            let (theta, dtheta) =
                                (model.cycle_theta[s * n_ctrl + i], model.cycle_dtheta[s * n_ctrl + i]);
                            mode(theta / conv.scale, dtheta / (conv.omega * conv.scale), cos_sin[h]).abs()
                        })
                        .fold(0.0, f64::max);
                }
                coefficients[..conv.coefficients.len()].copy_from_slice(&conv.coefficients);
                CompiledConversion {
                    controller: conv.controller,
                    inverse_scale: 1.0 / conv.scale,
                    modes: conv.phases.len(),
                    cos_sin,
                    coefficients,
                    limits,
                }
            })
            .collect();
        let omega = std::f64::consts::TAU / model.network_period;
        let n = model.network.controllers.len();
        let amplitude = (0..n)
            .map(|i| {
                let column = model.cycle_theta.iter().skip(i).step_by(n);
                let (lo, hi) = column.fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
                0.5 * (hi - lo)
            })
            .collect();
        let mut inverse_scale = vec![1.0; n];
        for c in &model.channels {
            inverse_scale[c.conversion.controller] = 1.0 / c.conversion.scale;
        }
        let constant_rotations = (0..model.skeleton.joints.len())
            .map(|j| {
                let chans = &model.channels[3 * j..3 * j + 3];
                chans.iter().all(|c| c.conversion.phases.is_empty()).then(|| {
                    let r = glam::DVec3::new(
                        chans[0].conversion.coefficients[0],
                        chans[1].conversion.coefficients[0],
                        chans[2].conversion.coefficients[0],
                    );
                    model.mean_rotations[j] * crate::signals::rotations::exp(r)
                })
            })
            .collect();
        // Each controller's own joint's main channel (hip_l: the left hip's flexion).
        let main: Vec<Option<CompiledConversion>> = model
            .network
            .controllers
            .iter()
            .map(|c| {
                let channel = Role::parse(&c.name).and_then(|r| model.role_channel(r));
                channel.map(|ch| conversions[ch]).filter(|conv: &CompiledConversion| conv.modes > 0)
            })
            .collect();
        Ok(Rig {
            amplitude,
            inverse_scale,
            constant_rotations,
            compensation: measure_compensation(&model.network, &model.start_state, model.network_period, &main)?,
            conversions,
            omega,
            mean_rotations: model.mean_rotations.clone(),
            model: model.clone(),
        })
    }

    /// The compensation at speed factor `speed`, written into `amplitude` (shape
    /// (n_controllers,)): interpolated linearly in log speed between the measured speeds
    /// (log stiffness, tonic, amplitudes), the stiffness extrapolated as s^2 beyond them.
    /// Returns (stiffness factor, tonic factor).
    pub fn speed_factors(&self, speed: f64, amplitude: &mut [f64]) -> (f64, f64) {
        let x = speed.ln();
        let s = COMPENSATION_SPEEDS;
        let i = s.iter().position(|&v| v.ln() >= x).unwrap_or(s.len() - 1).max(1);
        let (x0, x1) = (s[i - 1].ln(), s[i].ln());
        let w = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
        let (a, b) = (&self.compensation[i - 1], &self.compensation[i]);
        for (out, (p, q)) in amplitude.iter_mut().zip(a.amplitude.iter().zip(&b.amplitude)) {
            *out = p * (1.0 - w) + q * w;
        }
        let k = math::exp(a.stiffness.ln() * (1.0 - w) + b.stiffness.ln() * w);
        let clamped = speed.clamp(s[0], s[s.len() - 1]);
        let beyond = (speed / clamped) * (speed / clamped);
        (k * beyond, a.tonic * (1.0 - w) + b.tonic * w)
    }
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

/// The gain at which `conversion`, fed the controller's `trace` at angular frequency
/// `omega`, has the output amplitude `target`: a few secant steps on the gain from
/// `start` (the output amplitude falls smoothly as the gain grows).
fn output_gain(
    conversion: &CompiledConversion,
    trace: &(Vec<f64>, Vec<f64>),
    omega: f64,
    start: f64,
    dt: f64,
    target: f64,
) -> Result<f64> {
    let output = |gain: f64| -> Result<f64> {
        let q: Vec<f64> = trace.0.iter().zip(&trace.1).map(|(&t, &d)| conversion.apply(t, d, omega, gain)).collect();
        amplitude(&q, dt, std::f64::consts::TAU / omega)
    };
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
fn measure_compensation(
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
        .map(|(conv, t)| {
            conv.map(|c| {
                let q: Vec<f64> = t.0.iter().zip(&t.1).map(|(&x, &v)| c.apply(x, v, omega, 1.0)).collect();
                amplitude(&q, dt, period)
            })
            .transpose()
        })
        .collect::<Result<_>>()?;
    COMPENSATION_SPEEDS
        .iter()
        .map(|&s| {
            if s == 1.0 {
                return Ok(SpeedCompensation { stiffness: 1.0, tonic: 1.0, amplitude: vec![1.0; reference.len()] });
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
                            // The trace scaled by the tonic factor is the compensated one.
                            let scaled = (
                                traces[i].0.iter().map(|x| x * tonic).collect(),
                                traces[i].1.iter().map(|x| x * tonic).collect(),
                            );
                            output_gain(&conv, &scaled, omega * s, state_gain, dt, target)
                        }
                        _ => Ok(state_gain),
                    }
                })
                .collect::<Result<_>>()?;
            Ok(SpeedCompensation {
                stiffness: cal.params.controllers[0].stiffness / params.controllers[0].stiffness,
                tonic,
                amplitude: gains,
            })
        })
        .collect()
}
