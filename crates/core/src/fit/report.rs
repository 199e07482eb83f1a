//! The fit report: per channel, the fitted controller's error against the mean cycle
//! beside the best Fourier series with as many harmonics, and the clip's own
//! cycle-to-cycle variability, all in report units (degrees for angles).

use super::projection::ChannelFit;
use super::{fourier, Problem};

/// One channel's line of the report.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelReport {
    /// Channel name.
    pub name: String,
    /// Report unit: `deg`, `length`, `length/s` or `deg/s`.
    pub unit: String,
    /// Name of the driving controller.
    pub controller: String,
    /// Modes of its conversion.
    pub harmonics: usize,
    /// RMS error of the fitted controller against the mean cycle.
    pub rms_error: f64,
    /// RMS error of the best Fourier series with as many harmonics.
    pub fourier_rms_error: f64,
    /// Cycle-to-cycle variability of the channel in the clip.
    pub variability: f64,
    /// Time to fit this channel, s (None where the platform has no clock).
    pub fit_time: Option<f64>,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq)]
pub struct FitReport {
    /// Optimiser: `vp`, `ga`, `simplex` or `anneal`.
    pub method: String,
    /// `auto`, the fixed number of modes, or `paper` (see [`super::FitOptions::paper`]).
    pub harmonics: String,
    /// The clip's period, s.
    pub period: f64,
    /// The calibrated network's period, s.
    pub network_period: f64,
    /// The calibrated common stiffness, 1/s^2.
    pub stiffness: f64,
    /// Network simulations the calibration ran.
    pub calibration_runs: usize,
    /// Analysis and calibration time, s.
    pub setup_time: Option<f64>,
    /// Whole fit time, s.
    pub fit_time: Option<f64>,
    /// One line per channel, in channel order.
    pub channels: Vec<ChannelReport>,
}

impl FitReport {
    /// The report of `fits` (one per target of `problem`), fitted in `times`.
    pub fn new(
        problem: &Problem,
        fits: &[ChannelFit],
        times: &[Option<f64>],
        method: &str,
        harmonics: &str,
        setup_time: Option<f64>,
        fit_time: Option<f64>,
    ) -> FitReport {
        let params = &problem.calibration.params;
        let channels = problem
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
            period: problem.analysis.cycles.period,
            network_period: problem.calibration.period,
            stiffness: params.controllers.first().map_or(0.0, |c| c.stiffness),
            calibration_runs: problem.calibration.evaluations,
            setup_time,
            fit_time,
            channels,
        }
    }
}
