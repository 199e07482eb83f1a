//! The steady cycle the conversions are fitted against (docs/fitting.md, step 4): the
//! network moved to the clip's period, then one cycle of the calibrated network
//! recorded, aligned to the clip's phase.

use crate::cpg::{Calibration, ControllerState, Network, NetworkParams};
use crate::error::Result;
use std::f64::consts::TAU;

/// Cycles run at the calibrated stiffness before the cycle is recorded.
const RECORD_SETTLE_CYCLES: f64 = 8.0;

/// `base` moved to the resonance of `period` s, k = (2 pi / period)^2. A clip faster
/// than `base`'s frequency keeps `base`'s damping ratio b / (2 sqrt(k)), so its b/k is
/// smaller: speed keeps b/k (the player's speed control, docs/player.md), and at the old
/// b/k twice a run's speed would be damped out of oscillating. A slower clip keeps
/// `base`'s b/k: more would pass more of the neurons' harmonics to the angle, which the
/// conversion then has to undo (the fit of a march's root channels gets measurably
/// worse).
pub fn at_clip_frequency(base: &NetworkParams, period: f64) -> NetworkParams {
    let k = (TAU / period).powi(2);
    let mut params = base.clone();
    for c in &mut params.controllers {
        let ratio = c.damping / c.stiffness * (c.stiffness / k).sqrt().min(1.0);
        c.stiffness = k;
        c.damping = ratio * k;
    }
    params
}

/// One steady cycle of every controller, sampled at the phases s / P of the clip's mean
/// cycle.
#[derive(Debug, Clone)]
pub struct SteadyCycle {
    /// The network's state at phase 0.
    pub start_state: Vec<ControllerState>,
    /// Controller angles, shape (P, n_controllers), rad.
    pub theta: Vec<f64>,
    /// Controller velocities, shape (P, n_controllers), rad/s.
    pub dtheta: Vec<f64>,
    /// Half the peak-to-peak range of each controller's angle, shape (n_controllers,).
    pub amplitude: Vec<f64>,
}

/// Cubic Hermite interpolation between (x0, d0) and (x1, d1) over a step `h`, at `tau`.
fn hermite(x0: f64, d0: f64, x1: f64, d1: f64, h: f64, tau: f64) -> f64 {
    let (t2, t3) = (tau * tau, tau * tau * tau);
    (2.0 * t3 - 3.0 * t2 + 1.0) * x0 + (t3 - 2.0 * t2 + tau) * h * d0 + (-2.0 * t3 + 3.0 * t2) * x1 + (t3 - t2) * h * d1
}

/// Records one cycle of the calibrated network, starting where controller `reference`'s
/// fundamental has phase `target_phase` modulo pi (the phase of the clip channel it will
/// drive, whose sign is arbitrary), so controller phase 0 is the clip's phase 0.
pub fn record_cycle(cal: &Calibration, reference: usize, target_phase: f64, samples: usize) -> Result<SteadyCycle> {
    let params = &cal.params;
    let (dt, period, n) = (params.dt, cal.period, params.controllers.len());
    let mut net = Network::new(params)?;
    net.set_states(&cal.state)?;
    // The amplitude settles more slowly than the frequency (time constant 2 / b): let it,
    // so the recorded cycle is the limit cycle the model will play.
    net.step((RECORD_SETTLE_CYCLES * period / dt).ceil() as u64);
    let steps = (2.6 * period / dt).ceil() as usize;
    let mut states: Vec<Vec<ControllerState>> = Vec::with_capacity(steps + 1);
    for step in 0..=steps {
        if step > 0 {
            net.step(1);
        }
        states.push((0..n).map(|i| net.state(i)).collect::<Result<_>>()?);
    }
    let accel = |s: &ControllerState, i: usize| {
        let c = &params.controllers[i];
        c.stiffness * (s.y() - s.theta) - c.damping * s.dtheta
    };
    // (theta, dtheta) of controller i at time t from the recording's start.
    let at = |t: f64, i: usize| {
        let k = ((t / dt).floor() as usize).min(steps - 1);
        let tau = t / dt - k as f64;
        let (a, b) = (&states[k][i], &states[k + 1][i]);
        (
            hermite(a.theta, a.dtheta, b.theta, b.dtheta, dt, tau),
            hermite(a.dtheta, accel(a, i), b.dtheta, accel(b, i), dt, tau),
        )
    };
    let phase_time = |s: usize| period * s as f64 / samples as f64;
    let first: Vec<f64> = (0..samples).map(|s| at(phase_time(s), reference).0).collect();
    let psi = super::fourier::harmonics(&first, 1)[1].1;
    // theta(t0 + p T) has fundamental phase psi - 2 pi t0 / T: make that target_phase.
    let shift = (psi - target_phase).rem_euclid(std::f64::consts::PI) / TAU;
    let origin = (shift * period / dt).round() as usize;
    let t0 = origin as f64 * dt;
    let mut theta = Vec::with_capacity(samples * n);
    let mut dtheta = Vec::with_capacity(samples * n);
    for s in 0..samples {
        for i in 0..n {
            let (x, v) = at(t0 + phase_time(s), i);
            theta.push(x);
            dtheta.push(v);
        }
    }
    let amplitude = (0..n)
        .map(|i| {
            let col = theta.iter().skip(i).step_by(n);
            let (lo, hi) = col.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), &x| (lo.min(x), hi.max(x)));
            0.5 * (hi - lo)
        })
        .collect();
    Ok(SteadyCycle { start_state: states[origin].clone(), theta, dtheta, amplitude })
}
