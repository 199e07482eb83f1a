//! The model of a problem's fits.

use super::projection::ChannelFit;
use super::Problem;
use crate::error::Result;
use crate::mocap::Motion;
use crate::model::{self, FitReport, Model};

impl Problem {
    /// The model of `fits` (one per target) to `motion`, the clip this problem was made
    /// from, with its `report`.
    pub fn model(&self, motion: &Motion, fits: &[ChannelFit], report: FitReport) -> Result<Model> {
        let a = &self.analysis;
        let offset = a.signals.frames.start;
        let time = |f: usize| (f + offset) as f64 * motion.frame_time;
        let channels = self
            .targets
            .iter()
            .zip(fits)
            .enumerate()
            .map(|(c, (t, f))| model::Channel {
                name: t.name.clone(),
                unit: t.unit,
                conversion: self.conversion(c, f),
                mean_cycle: t.cycle.clone(),
                variability: t.variability,
            })
            .collect();
        let model = Model {
            source: model::Source {
                file: String::new(),
                fps: motion.fps(),
                frames: motion.frames(),
                dropped_t_pose: a.signals.dropped_t_pose,
                segment: (time(a.cycles.segment.start), time(a.cycles.segment.end)),
            },
            skeleton: motion.skeleton.clone(),
            roles: self.roles.clone(),
            network: self.calibration.params.clone(),
            start_state: self.cycle.start_state.clone(),
            period: a.cycles.period,
            network_period: self.calibration.period,
            mean_rotations: a.signals.mean_rotations.clone(),
            root_frame: a.signals.root_frame,
            travel_joint: a.signals.travel_joint,
            held_translations: a.signals.held_translations.clone(),
            cycle_theta: self.cycle.theta.clone(),
            cycle_dtheta: self.cycle.dtheta.clone(),
            channels,
            report,
        };
        model.validate()?;
        Ok(model)
    }
}
