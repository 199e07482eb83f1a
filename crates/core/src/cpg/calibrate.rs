//! The stiffness for a period: the common stiffness of a network's controllers at which
//! its steady period is a given one (docs/fitting.md, step 3), for the fit (the clip's
//! period) and the player's speed compensation (the period at each speed).
//!
//! The coupled network's frequency rises with stiffness (the PD resonance entrains the
//! oscillators: about sqrt(k) / 2 pi), so the stiffness that gives the period is found
//! by the secant method on log frequency against log stiffness, starting from the
//! resonance guess k = (2 pi / T)^2. Each evaluation continues from the state the
//! previous one ended in, so only the first pays for settling from the start state.

use super::{analysis, ControllerState, Network, NetworkParams};
use crate::error::{Error, Result};
use crate::math;
use std::f64::consts::TAU;

/// Relative frequency error at which the calibration stops.
const TOLERANCE: f64 = 2e-4;
/// Most network simulations the calibration may run.
const MAX_EVALUATIONS: usize = 12;
/// Cycles to settle from the start state, and after each change of stiffness.
const FIRST_SETTLE_CYCLES: f64 = 8.0;
const SETTLE_CYCLES: f64 = 2.0;
/// Cycles over which the frequency is measured.
const MEASURE_CYCLES: f64 = 3.0;

/// The network at the calibrated stiffness and where it is on its limit cycle.
#[derive(Debug, Clone)]
pub struct Calibration {
    /// The network, every controller at the calibrated stiffness (damping at the base
    /// ratio).
    pub params: NetworkParams,
    /// Measured period of the network, s.
    pub period: f64,
    /// State at the end of the last evaluation (on the limit cycle).
    pub state: Vec<ControllerState>,
    /// Network simulations run.
    pub evaluations: usize,
}

/// `base` with every controller at `stiffness` and damping keeping its ratio.
fn with_stiffness(base: &NetworkParams, stiffness: f64) -> NetworkParams {
    let mut params = base.clone();
    for c in &mut params.controllers {
        let ratio = c.damping / c.stiffness;
        c.stiffness = stiffness;
        c.damping = ratio * stiffness;
    }
    params
}

/// Runs `params` from `state` for `settle + measure` cycles of `period` s and measures
/// the frequency of controller `reference` over the last `measure` cycles. Returns the
/// frequency (None if it does not oscillate) and the end state.
fn measure_frequency(
    params: &NetworkParams,
    state: &[ControllerState],
    reference: usize,
    period: f64,
    settle: f64,
) -> Result<(Option<f64>, Vec<ControllerState>)> {
    let mut net = Network::new(params)?;
    net.set_states(state)?;
    let settle_steps = (settle * period / params.dt).ceil() as u64;
    let measure_steps = (MEASURE_CYCLES * period / params.dt).ceil() as usize;
    net.step(settle_steps);
    let mut theta = Vec::with_capacity(measure_steps);
    for _ in 0..measure_steps {
        net.step(1);
        theta.push(net.state(reference)?.theta);
    }
    let end = (0..params.controllers.len()).map(|i| net.state(i)).collect::<Result<Vec<_>>>()?;
    Ok((analysis::measure(&theta, params.dt).map(|o| o.frequency), end))
}

/// Finds the common stiffness of `base`'s controllers at which the network's steady
/// period, measured on controller `reference`, is `period` s.
pub fn calibrate(base: &NetworkParams, reference: usize, period: f64) -> Result<Calibration> {
    let target = 1.0 / period;
    let mut k = (TAU * target).powi(2);
    let mut state = base.start_state();
    let mut settle = FIRST_SETTLE_CYCLES;
    let mut previous: Option<(f64, f64)> = None; // (ln k, ln f - ln target)
    let mut last = (k, f64::NAN);
    for evaluation in 1..=MAX_EVALUATIONS {
        let params = with_stiffness(base, k);
        let (frequency, end) = measure_frequency(&params, &state, reference, period, settle)?;
        let Some(f) = frequency.filter(|f| f.is_finite() && *f > 0.0) else {
            return Err(Error::Invalid(format!(
                "the network does not oscillate at stiffness {k:.4} (aiming at a period of {period:.4} s)"
            )));
        };
        last = (k, f);
        let g = math::ln(f / target);
        if g.abs() < TOLERANCE {
            return Ok(Calibration { params, period: 1.0 / f, state: end, evaluations: evaluation });
        }
        // Secant on ln f(ln k); the first step assumes f ~ sqrt(k).
        let slope = match previous {
            Some((lk, pg)) if (math::ln(k) - lk).abs() > 1e-12 && (g - pg).abs() > 1e-12 => {
                (g - pg) / (math::ln(k) - lk)
            }
            _ => 0.5,
        };
        let slope = slope.clamp(0.1, 2.0);
        previous = Some((math::ln(k), g));
        k = math::exp(math::ln(k) - g / slope);
        state = end;
        settle = SETTLE_CYCLES;
    }
    Err(Error::Invalid(format!(
        "cannot lock the network to the clip's period of {period:.4} s: after {MAX_EVALUATIONS} simulations \
         it runs at {:.4} s (stiffness {:.4})",
        1.0 / last.1,
        last.0
    )))
}
