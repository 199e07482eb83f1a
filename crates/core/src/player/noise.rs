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

/// Characters of a trial take, characters 0 to 3 of the player's seed: each its own
/// noise, their variabilities averaged. The variability of one take of 30 cycles is a
/// noisy estimate, the network letting a deviation of the gait relax over several
/// cycles; four give the mean to about half its spread.
pub const TRIAL_CHARACTERS: usize = 4;

/// Cycles a trial take plays before it is measured: the noise starts from rest and the
/// gait's response to it builds up over a few cycles.
const TRIAL_WARM_UP_CYCLES: f64 = 4.0;

/// Cycles a trial take is measured over.
const TRIAL_CYCLES: f64 = 30.0;

/// The noise scale at which a played take's cycle-to-cycle variability of the hip and
/// knee flexion channels matches the clip's (summed), from seeded trial takes of
/// [`TRIAL_CHARACTERS`] characters and 30 cycles after a warm-up: bisection on log scale
/// (the variability grows with the noise, not linearly: once the period jitters, whole
/// cycles misalign).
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

/// Summed cycle-to-cycle variability of `channels` at noise `scale`, the mean over the
/// characters of a trial take of `rig` (compiled once: its speed compensation costs 16
/// calibrations), each measured by the cycle analysis of the clip's own variability.
fn played_variability(rig: &Rig, channels: &[usize], scale: f64, seed: u64) -> Result<f64> {
    let model = &rig.model;
    let mut player = Player::with_rigs(vec![rig.clone()], TRIAL_CHARACTERS, seed)?;
    for c in &mut player.characters {
        c.variation.scale = scale;
    }
    let frame = 1.0 / 120.0;
    let skip = (TRIAL_WARM_UP_CYCLES * model.period / frame) as usize;
    let frames = (TRIAL_CYCLES * model.period / frame) as usize;
    let width = channels.len();
    let mut values: Vec<Vec<f64>> = (0..TRIAL_CHARACTERS).map(|_| Vec::with_capacity(frames * width)).collect();
    for f in 0..skip + frames {
        player.advance(frame)?;
        if f >= skip {
            for (ch, v) in values.iter_mut().enumerate() {
                v.extend(channels.iter().map(|&c| player.outputs(ch)[c]));
            }
        }
    }
    let all: Vec<usize> = (0..width).collect();
    let summed =
        |v: &Vec<f64>| analyse(v, width, &all, frame, &CycleOptions::default()).variability.iter().sum::<f64>();
    Ok(values.iter().map(summed).sum::<f64>() / TRIAL_CHARACTERS as f64)
}
