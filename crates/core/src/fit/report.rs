//! The fit report of a problem's fits (the record itself is the model's,
//! [`crate::model::FitReport`]).

use super::projection::ChannelFit;
use super::{fourier, Problem};
use crate::model::{ChannelReport, FitReport};

impl Problem {
    /// The report of `fits` (one per target), fitted in `times` s, by `method` (`vp`,
    /// `ga`, `simplex` or `anneal`) with `harmonics` (`auto`, a number or `paper`).
    pub fn report(
        &self,
        fits: &[ChannelFit],
        times: &[Option<f64>],
        method: &str,
        harmonics: &str,
        setup_time: Option<f64>,
        fit_time: Option<f64>,
    ) -> FitReport {
        let params = &self.calibration.params;
        let channels = self
            .targets
            .iter()
            .zip(fits)
            .zip(times)
            .map(|((t, f), &time)| {
                let k = t.unit.to_report();
                ChannelReport {
                    name: t.name.clone(),
                    unit: t.unit.report_name().into(),
                    controller: params.controllers[t.controller].name.clone(),
                    harmonics: f.phases.len(),
                    rms_error: f.rms_error * k,
                    fourier_rms_error: fourier::rms_error(&t.cycle, f.phases.len()) * k,
                    variability: t.variability * k,
                    fit_time: time,
                }
            })
            .collect();
        FitReport {
            method: method.into(),
            harmonics: harmonics.into(),
            period: self.analysis.cycles.period,
            network_period: self.calibration.period,
            stiffness: params.controllers.first().map_or(0.0, |c| c.stiffness),
            calibration_runs: self.calibration.evaluations,
            setup_time,
            fit_time,
            channels,
        }
    }
}
