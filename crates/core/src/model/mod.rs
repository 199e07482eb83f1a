//! A fitted model: everything needed to replay and steer a clip's motion, and what it
//! was fitted from. Saved as versioned JSON ([`schema`]; documented in docs/model.md).

mod report;
pub mod schema;
mod unit;

pub use report::{ChannelReport, FitReport};
pub use unit::Unit;

use crate::conversion::Conversion;
use crate::cpg::{ControllerState, NetworkParams};
use crate::error::Result;
use crate::mocap::roles::RoleMap;
use crate::mocap::Skeleton;
use glam::DQuat;

/// Where a model came from.
#[derive(Debug, Clone, PartialEq)]
pub struct Source {
    /// File name of the clip (set by the front that read it; empty if unknown).
    pub file: String,
    /// Frames per second of the clip.
    pub fps: f64,
    /// Frames in the clip.
    pub frames: usize,
    /// Whether its first frame was a synthetic T-pose and was dropped.
    pub dropped_t_pose: bool,
    /// The steady segment fitted, start and end, s of the clip.
    pub segment: (f64, f64),
}

/// One output channel: its conversion and the clip's mean cycle it imitates.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    /// Name, e.g. `LeftUpLeg.rx` (joint rotation-vector component) or `root.height`.
    pub name: String,
    /// Units.
    pub unit: Unit,
    /// The conversion from its controller's state.
    pub conversion: Conversion,
    /// The clip's mean cycle, shape (P,), in the channel's units.
    pub mean_cycle: Vec<f64>,
    /// The clip's cycle-to-cycle variability, in the channel's units.
    pub variability: f64,
}

/// A fitted model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// The clip fitted.
    pub source: Source,
    /// The clip's skeleton (joint names, hierarchy, offsets, channel orders).
    pub skeleton: Skeleton,
    /// The joint roles the drivers came from.
    pub roles: RoleMap,
    /// The calibrated network.
    pub network: NetworkParams,
    /// The network's state at phase 0 of the clip's mean cycle, on its limit cycle.
    pub start_state: Vec<ControllerState>,
    /// The clip's period, s.
    pub period: f64,
    /// The network's period at the calibrated stiffness, s.
    pub network_period: f64,
    /// Each joint's mean local rotation (the travel joint's in the world, without
    /// heading), shape (n_joints,).
    pub mean_rotations: Vec<DQuat>,
    /// Where the clip's root starts and which way it travels.
    pub root_frame: crate::signals::RootFrame,
    /// The joint that carries the clip's translation: the root signals and the played
    /// root position are its (the skeleton's root, or the first moving joint below a
    /// static one).
    pub travel_joint: usize,
    /// The local translation each other joint with position channels holds in a take
    /// (file units), `None` for the joints without, shape (n_joints,).
    pub held_translations: Vec<Option<[f64; 3]>>,
    /// Controller angles over one steady cycle, shape (P, n_controllers), rad.
    pub cycle_theta: Vec<f64>,
    /// Controller velocities over one steady cycle, shape (P, n_controllers), rad/s.
    pub cycle_dtheta: Vec<f64>,
    /// Every channel: three per joint, then root height, sway, forward speed and
    /// heading rate.
    pub channels: Vec<Channel>,
    /// The fit report.
    pub report: FitReport,
}

impl Model {
    /// Phase samples per cycle, P.
    pub fn phase_samples(&self) -> usize {
        self.cycle_theta.len() / self.network.controllers.len().max(1)
    }

    /// The converted output of every channel over the recorded steady cycle, shape
    /// (P, channels), in the channels' units: what the model plays against the clip's
    /// mean cycle.
    pub fn cycle_outputs(&self) -> Vec<f64> {
        let n = self.network.controllers.len();
        let mut out = Vec::with_capacity(self.phase_samples() * self.channels.len());
        for s in 0..self.phase_samples() {
            for ch in &self.channels {
                let i = ch.conversion.controller;
                out.push(ch.conversion.apply(self.cycle_theta[s * n + i], self.cycle_dtheta[s * n + i]));
            }
        }
        out
    }

    /// Index in [`channels`](Self::channels) of the rotation component of joint `joint`
    /// that moves most over the mean cycle (largest standard deviation): the hinge axis
    /// of a hip or knee, its flexion.
    pub fn main_channel(&self, joint: usize) -> usize {
        crate::signals::cycles::main_axis(3 * joint, |c| &self.channels[c].mean_cycle)
    }

    /// The main channel ([`main_channel`](Self::main_channel)) of the joint with `role`.
    pub fn role_channel(&self, role: crate::mocap::roles::Role) -> Option<usize> {
        self.roles.get(role).map(|j| self.main_channel(j))
    }

    /// The clip's ground speed, file units/s: its forward speed averaged over the mean
    /// cycle (what a take plays at speed factor 1 without steering).
    pub fn clip_speed(&self) -> f64 {
        // After three rotation components per joint: height, sway, forward speed, heading rate.
        let forward = &self.channels[3 * self.skeleton.joints.len() + 2].mean_cycle;
        forward.iter().sum::<f64>() / forward.len().max(1) as f64
    }

    /// Checks the model's internal consistency (what a loaded file must satisfy).
    pub fn validate(&self) -> Result<()> {
        schema::validate(self)
    }

    /// The model as JSON text (the current schema version).
    pub fn to_json(&self) -> String {
        schema::to_json(self)
    }

    /// Reads a model from JSON text; errors name the line or the field.
    pub fn from_json(text: &str) -> Result<Model> {
        schema::from_json(text)
    }
}
