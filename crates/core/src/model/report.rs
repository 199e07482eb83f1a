//! The fit report a model keeps: per channel, the fitted controller's error against the
//! mean cycle beside the best Fourier series with as many harmonics, and the clip's own
//! cycle-to-cycle variability, all in report units (degrees for angles).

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
    /// `auto`, the fixed number of modes, or `paper` (the paper's seven hinges).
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
