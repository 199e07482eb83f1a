//! A model compiled for playback: its conversions, the joints' mean rotations, where the
//! root's channels are, and its speed compensation.

use super::compensation::{measure_compensation, SpeedCompensation};
use super::conversions::{CompiledConversion, ConversionLanes};
use super::joint_lanes::JointLanes;
use crate::error::{Error, Result};
use crate::math;
use crate::mocap::roles::Role;
use crate::model::Model;
use glam::{DQuat, DVec3};

/// Most controllers a played model may have (the player keeps their states on the stack).
pub const MAX_CONTROLLERS: usize = 32;
/// A model ready to play.
#[derive(Debug, Clone)]
pub struct Rig {
    /// The model.
    pub model: Model,
    /// Every channel's conversion, in channel order.
    pub conversions: Vec<CompiledConversion>,
    /// The same conversions laid out for evaluation four channels at a time.
    pub lanes: ConversionLanes,
    /// The root's two velocity channels (forward speed, heading rate) alone, laid out
    /// the same way: the control tick integrates the root with them.
    pub root_velocity_lanes: ConversionLanes,
    /// The fitted angular frequency, rad/s.
    pub omega: f64,
    /// The compensation at each of [`COMPENSATION_SPEEDS`] the model's network keeps
    /// oscillating at (a contiguous run around 1, in increasing speed).
    pub compensation: Vec<SpeedCompensation>,
    /// (ln speed, ln stiffness factor) of each compensation entry: the tick
    /// interpolates in logs, and computing them there was 4% of a blending crowd's frame.
    log_compensation: Vec<(f64, f64)>,
    /// Each joint's mean rotation.
    pub mean_rotations: Vec<DQuat>,
    /// Each controller's amplitude over the fitted cycle (half its range), rad.
    pub amplitude: Vec<f64>,
    /// Per controller, 1 / the scale its conversions normalise by (1 if it drives none).
    pub inverse_scale: Vec<f64>,
    /// Per joint, its rotation if none of its three channels moves (helper joints,
    /// fingers the capture never moved): computed once instead of every frame.
    pub constant_rotations: Vec<Option<DQuat>>,
    /// The other joints with their mean rotations, laid out to be posed four at a time.
    pub joint_lanes: JointLanes,
    /// Each joint's local translation in a take: its held one or its offset (the travel
    /// joint's is played instead), shape (n_joints,), file units.
    pub translations: Vec<DVec3>,
    /// The world transform of the travel joint's parent (its ancestors hold still), to
    /// take the played root from the world into that frame; `None` when the travel joint
    /// is the root.
    pub travel_parent: Option<(DVec3, DQuat)>,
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
        let conversions: Vec<CompiledConversion> =
            (0..model.channels.len()).map(|c| CompiledConversion::compile(model, c)).collect();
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
        let constant_rotations: Vec<Option<DQuat>> = (0..model.skeleton.joints.len())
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
                channel.map(|ch| conversions[ch]).filter(|conv: &CompiledConversion| conv.modes() > 0)
            })
            .collect();
        let root = root_channels(model.skeleton.joints.len());
        let moving: Vec<usize> = (0..constant_rotations.len()).filter(|&j| constant_rotations[j].is_none()).collect();
        let compensation = measure_compensation(&model.network, &model.start_state, model.network_period, &main)?;
        let translations: Vec<DVec3> = model
            .skeleton
            .joints
            .iter()
            .zip(&model.held_translations)
            .map(|(j, held)| DVec3::from_array(held.unwrap_or(j.offset)))
            .collect();
        let travel_parent = model.skeleton.joints[model.travel_joint].parent.map(|_| {
            let above = crate::signals::root::ancestors(&model.skeleton, model.travel_joint);
            above.iter().fold((DVec3::ZERO, DQuat::IDENTITY), |(t, q), &j| {
                let rotation = constant_rotations[j].unwrap_or(model.mean_rotations[j]);
                (t + q * translations[j], q * rotation)
            })
        });
        Ok(Rig {
            translations,
            travel_parent,
            log_compensation: compensation.iter().map(|c| (math::ln(c.speed), math::ln(c.stiffness))).collect(),
            compensation,
            joint_lanes: JointLanes::new(&model.mean_rotations, &moving),
            amplitude,
            inverse_scale,
            constant_rotations,
            lanes: ConversionLanes::new(&conversions),
            root_velocity_lanes: ConversionLanes::new(&conversions[root + 2..root + 4]),
            conversions,
            omega,
            mean_rotations: model.mean_rotations.clone(),
            model: model.clone(),
        })
    }

    /// The slowest and fastest speed factors the model plays: those of
    /// [`COMPENSATION_SPEEDS`] (0.5 to 2) its network keeps oscillating at.
    pub fn speed_range(&self) -> (f64, f64) {
        (self.compensation[0].speed, self.compensation[self.compensation.len() - 1].speed)
    }

    /// The compensation at speed factor `speed` (within [`speed_range`](Self::speed_range)),
    /// written into `amplitude` (shape (n_controllers,)): interpolated linearly in log
    /// speed between the measured speeds (log stiffness, tonic, amplitudes). Returns
    /// (stiffness factor, tonic factor).
    pub fn speed_factors(&self, speed: f64, amplitude: &mut [f64]) -> (f64, f64) {
        let (c, logs) = (&self.compensation, &self.log_compensation);
        if c.len() == 1 {
            amplitude.copy_from_slice(&c[0].amplitude[..amplitude.len()]);
            return (c[0].stiffness, c[0].tonic);
        }
        let x = math::ln(speed);
        let i = logs.iter().position(|&(log_speed, _)| log_speed >= x).unwrap_or(c.len() - 1).max(1);
        let (a, b) = (&c[i - 1], &c[i]);
        let ((x0, k0), (x1, k1)) = (logs[i - 1], logs[i]);
        let w = ((x - x0) / (x1 - x0)).clamp(0.0, 1.0);
        for (out, (p, q)) in amplitude.iter_mut().zip(a.amplitude.iter().zip(&b.amplitude)) {
            *out = p * (1.0 - w) + q * w;
        }
        let k = math::exp(k0 * (1.0 - w) + k1 * w);
        (k, a.tonic * (1.0 - w) + b.tonic * w)
    }
}
