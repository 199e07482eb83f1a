//! Natural variation's calibration: the noise scale at which a played take varies from
//! cycle to cycle as much as the captured clip did (`noise = "calibrated"`). The noise
//! itself (Ornstein-Uhlenbeck fluctuation of stiffness and tonic, seeded per character)
//! is [`super::character`]'s.

use super::rig::Rig;
use super::Player;
use crate::error::Result;
use crate::math;
use crate::mocap::roles::Role;
use crate::signals::cycles::{analyse, CycleOptions};

/// Largest noise scale the calibration may choose.
pub const MAX_CALIBRATED_NOISE: f64 = 10.0;

/// The noise scale at which a played take's cycle-to-cycle variability of the hip and
/// knee flexion channels matches the clip's (summed), from seeded trial takes of 24
/// cycles: bisection on log scale (the variability grows with the noise, not linearly:
/// once the period jitters, whole cycles misalign).
pub fn calibrate_noise(rig: &Rig, seed: u64) -> Result<f64> {
    let model = &rig.model;
    let channels: Vec<usize> =
        [Role::HipL, Role::HipR, Role::KneeL, Role::KneeR].iter().filter_map(|&r| model.role_channel(r)).collect();
    if channels.is_empty() {
        return Ok(1.0);
    }
    let captured: f64 = channels.iter().map(|&c| model.channels[c].variability).sum::<f64>();
    let (mut lo, mut hi) = (math::ln(1e-3), math::ln(MAX_CALIBRATED_NOISE));
    for _ in 0..8 {
        let mid = 0.5 * (lo + hi);
        let generated = played_variability(rig, &channels, math::exp(mid), seed)?;
        if generated > captured {
            hi = mid;
        } else {
            lo = mid;
        }
    }
    Ok(math::exp(0.5 * (lo + hi)))
}

/// Summed cycle-to-cycle variability of `channels` in a take of `rig` at noise `scale`
/// (the rig compiled once: its speed compensation costs 16 calibrations).
fn played_variability(rig: &Rig, channels: &[usize], scale: f64, seed: u64) -> Result<f64> {
    let model = &rig.model;
    let mut player = Player::with_rigs(vec![rig.clone()], 1, seed)?;
    player.characters[0].variation.scale = scale;
    let frame = 1.0 / 120.0;
    let frames = (24.0 * model.period / frame) as usize;
    let mut values = Vec::with_capacity(frames * channels.len());
    for _ in 0..frames {
        player.advance(frame)?;
        values.extend(channels.iter().map(|&c| player.outputs(0)[c]));
    }
    let all: Vec<usize> = (0..channels.len()).collect();
    let cycles = analyse(&values, channels.len(), &all, frame, &CycleOptions::default());
    Ok(cycles.variability.iter().sum())
}
