//! A model compiled for playback: its conversions with their phases' sines and cosines
//! precomputed, the joints' mean rotations, where the root's channels are, and the
//! stiffness and tonic that give each speed at the fitted amplitude.

use crate::conversion::{chebyshev, mode};
use crate::cpg::{measure, ControllerState, Network, NetworkParams};
use crate::error::{Error, Result};
use crate::fit::calibrate::calibrate;
use crate::fit::projection::MAX_HARMONICS;
use crate::math;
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
    /// Amplitude of each controller over its fitted amplitude, shape (n_controllers,).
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
        let conversions = model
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
        Ok(Rig {
            amplitude,
            inverse_scale,
            constant_rotations,
            compensation: measure_compensation(&model.network, &model.start_state, model.network_period)?,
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

/// Amplitude of every controller when `params` runs from `state` for 3 periods, measured
/// over 5 more, shape (n_controllers,).
fn amplitudes(params: &NetworkParams, state: &[ControllerState], period: f64) -> Result<Vec<f64>> {
    let n = params.controllers.len();
    let mut net = Network::new(params)?;
    net.set_states(state)?;
    net.step((3.0 * period / params.dt).ceil() as u64);
    let steps = (5.0 * period / params.dt).ceil() as usize;
    let mut theta = vec![Vec::with_capacity(steps); n];
    for _ in 0..steps {
        net.step(1);
        for (i, t) in theta.iter_mut().enumerate() {
            t.push(net.state(i)?.theta);
        }
    }
    theta
        .iter()
        .map(|t| {
            measure(t, params.dt).map(|o| o.amplitude).ok_or_else(|| {
                Error::Invalid(format!("the model's network stops oscillating at a period of {period:.3} s"))
            })
        })
        .collect()
}

/// The compensation at every speed of [`COMPENSATION_SPEEDS`]: the stiffness calibrated
/// to the speed's frequency (the coupled network's frequency grows a little slower than
/// sqrt(k), so k s^2 would fall short), the tonic factor that restores the hip's
/// amplitude there, and what it leaves of the other controllers' amplitudes.
fn measure_compensation(
    params: &NetworkParams,
    start: &[ControllerState],
    period: f64,
) -> Result<Vec<SpeedCompensation>> {
    let reference = amplitudes(params, start, period)?;
    COMPENSATION_SPEEDS
        .iter()
        .map(|&s| {
            if s == 1.0 {
                return Ok(SpeedCompensation { stiffness: 1.0, tonic: 1.0, amplitude: vec![1.0; reference.len()] });
            }
            let cal = calibrate(params, 0, period / s)?;
            let a = amplitudes(&cal.params, &cal.state, cal.period)?;
            // Scaling every tonic by c scales every amplitude by c (homogeneity).
            let tonic = reference[0] / a[0];
            Ok(SpeedCompensation {
                stiffness: cal.params.controllers[0].stiffness / params.controllers[0].stiffness,
                tonic,
                amplitude: a.iter().zip(&reference).map(|(x, r)| tonic * x / r).collect(),
            })
        })
        .collect()
}
