//! What steering needs of a model, measured once per player: the clip's mean heading
//! rate and forward speed over the fitted cycle, the yaw oscillation about the course per
//! phase sample, the length unit and the leg for the lean, the stride for a path.

use super::super::rig::{root_channels, Rig};
use crate::math;
use crate::mocap::units::{guess_length_unit, leg_length, TYPICAL_LEG};

/// What steering needs of the model played, measured once per player.
#[derive(Debug, Clone, PartialEq)]
pub struct SteeringRig {
    /// The heading-rate channel's mean over the fitted cycle, rad/s, per rig (the second
    /// of a blend too).
    pub(super) mean_turn: Vec<f64>,
    /// The forward-speed channel's mean over the fitted cycle, file units/s.
    pub(super) forward: f64,
    /// Metres per file unit (None: no legs to guess it from, and no lean).
    pub(super) metres: Option<f64>,
    /// Thigh and shin together, file units: the lean pivots this far below the travel
    /// joint (about the ankles), so the feet stay where they were.
    pub(super) leg: f64,
    /// The yaw oscillation about the course over the fitted cycle (the integral of the
    /// heading rate less its mean, less that integral's mean), rad, per phase sample.
    yaw_cycle: Vec<f64>,
    /// Each phase sample's normalised controller states (u, v), shape (P, n_controllers).
    cycle_states: Vec<(f64, f64)>,
    /// Distance of one cycle at the captured speed, file units.
    pub(super) stride: f64,
    /// The direction of travel in the root's unturned frame (x, z): the lean's axis.
    pub(super) travel_axis: [f64; 2],
}

impl SteeringRig {
    /// Measures `rigs` (the model played and the one it blends toward, if any).
    pub fn new(rigs: &[Rig]) -> SteeringRig {
        let rig = &rigs[0];
        let model = &rig.model;
        let n = model.network.controllers.len();
        let p = model.phase_samples();
        let root = root_channels(model.skeleton.joints.len());
        let channel = |r: &Rig, c: usize| -> Vec<f64> {
            (0..p)
                .map(|s| {
                    let i = r.model.channels[c].conversion.controller;
                    let k = s * n + i;
                    r.conversions[c].apply(r.model.cycle_theta[k], r.model.cycle_dtheta[k], r.omega, 1.0)
                })
                .collect()
        };
        let mean = |x: &[f64]| x.iter().sum::<f64>() / x.len().max(1) as f64;
        let mean_turn: Vec<f64> = rigs.iter().map(|r| mean(&channel(r, root + 3))).collect();
        let turn = channel(rig, root + 3);
        let dt = model.network_period / p.max(1) as f64;
        let mut yaw = 0.0;
        let mut yaw_cycle = Vec::with_capacity(p);
        for s in 0..p {
            yaw_cycle.push(yaw);
            yaw += 0.5 * (turn[s] + turn[(s + 1) % p] - 2.0 * mean_turn[0]) * dt;
        }
        let offset = mean(&yaw_cycle);
        yaw_cycle.iter_mut().for_each(|y| *y -= offset);
        let cycle_states = (0..p * n)
            .map(|k| {
                let i = k % n;
                let scale = rig.inverse_scale[i];
                (model.cycle_theta[k] * scale, model.cycle_dtheta[k] * scale / rig.omega)
            })
            .collect();
        let forward = mean(&channel(rig, root + 2));
        let leg = leg_length(&model.skeleton, &model.roles);
        let metres =
            guess_length_unit(&model.skeleton, &model.roles).map(|u| u.metres).or_else(|| leg.map(|l| TYPICAL_LEG / l));
        SteeringRig {
            mean_turn,
            forward,
            metres,
            leg: leg.unwrap_or(0.0),
            yaw_cycle,
            cycle_states,
            stride: forward.abs() * model.network_period,
            travel_axis: [math::sin(model.root_frame.travel_yaw), math::cos(model.root_frame.travel_yaw)],
        }
    }

    /// The clip's mean heading rate at blend weight `w`, rad/s at speed 1.
    pub(super) fn mean_turn(&self, w: f64) -> f64 {
        match self.mean_turn.get(1) {
            Some(b) if w > 0.0 => (1.0 - w) * self.mean_turn[0] + w * b,
            _ => self.mean_turn[0],
        }
    }

    /// The yaw oscillation about the course, rad, at the phase sample whose normalised
    /// states are nearest `states` (shape (n_controllers,)).
    pub(super) fn yaw_at(&self, states: &[(f64, f64)]) -> f64 {
        let n = states.len();
        let distance = |s: usize| -> f64 {
            let cycle = &self.cycle_states[s * n..(s + 1) * n];
            cycle.iter().zip(states).map(|(a, b)| (a.0 - b.0) * (a.0 - b.0) + (a.1 - b.1) * (a.1 - b.1)).sum()
        };
        let nearest =
            (0..self.yaw_cycle.len()).map(|s| (distance(s), s)).fold(
                (f64::INFINITY, 0),
                |a, b| {
                    if b.0 < a.0 {
                        b
                    } else {
                        a
                    }
                },
            );
        self.yaw_cycle.get(nearest.1).copied().unwrap_or(0.0)
    }
}
