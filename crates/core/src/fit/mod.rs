//! Fitting adjustable controllers to a clip (paper section 3; docs/fitting.md).
//!
//! 1. The clip's signals and cycles (T-pose dropped, steady segment, mean cycle).
//! 2. The humanoid network calibrated to the clip's period ([`calibrate()`]), and one
//!    steady cycle of every controller recorded ([`cycle`]), aligned so the hip's
//!    fundamental has the phase of the clip's main hip channel.
//! 3. Every channel (three per joint and four of the root) gets a conversion driven by
//!    the controller of its limb ([`drivers`]), fitted by variable projection
//!    ([`projection`]).
//!
//! [`Problem`] holds the per-channel objectives after steps 1 and 2, so other optimisers
//! (the paper's comparison) can fit the same conversions.

pub mod cycle;
pub mod drivers;
pub mod fourier;
pub mod least_squares;
mod model;
pub mod projection;
mod report;

use crate::conversion::{Conversion, MAX_HARMONICS};
use crate::cpg::{calibrate, Calibration, NetworkParams};
use crate::error::{Error, Result};
use crate::mocap::roles::RoleMap;
use crate::mocap::Motion;
use crate::model::{Model, Unit};
use crate::signals::cycles::main_axis;
use crate::signals::inspect::{analyse_motion, Analysis};
use cycle::{at_clip_frequency, record_cycle, SteadyCycle};
use projection::{ChannelFit, Drive, Projection};
use std::f64::consts::TAU;

/// Auto harmonics: a mode must lower the error by this fraction...
const AUTO_MIN_GAIN: f64 = 0.1;
/// ...and by this fraction of the channel's peak-to-peak range over the cycle.
const AUTO_MIN_GAIN_OF_RANGE: f64 = 0.002;
/// ...and, for angles and the heading rate, by 0.02 degree (or degree per second): finer
/// detail is invisible.
const AUTO_MIN_GAIN_OF_ANGLE: f64 = 0.02 * std::f64::consts::PI / 180.0;

/// How far above the Fourier series' error a fit must be to get the harder search.
const HARDER_SEARCH_ABOVE_FOURIER: f64 = 1.03;
/// Random starts of the harder search (see [`Problem::fit_channel`]).
const HARDER_SEARCH_STARTS: usize = 24;

/// How many modes each channel's conversion gets.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Harmonics {
    /// The same number for every channel (the paper's is 2).
    Fixed(usize),
    /// Per channel, the fewest modes N (up to 8) such that neither N + 1 nor N + 2 modes
    /// would pay for themselves: lower the RMS error against the mean cycle by at least
    /// 10%, by at least 0.2% of the channel's peak-to-peak range and, for angles, by at
    /// least 0.02 degree. Every mode adds motion
    /// at a higher multiple of the stride frequency (the vibration the paper warns of),
    /// so a mode that buys little accuracy is not worth its high-frequency content.
    Auto,
}

impl Harmonics {
    /// Parses `auto` or a number from 1 to 8.
    pub fn parse(text: &str) -> Result<Harmonics> {
        let text = text.trim();
        if text.eq_ignore_ascii_case("auto") {
            return Ok(Harmonics::Auto);
        }
        match text.parse::<usize>() {
            Ok(n) if (1..=MAX_HARMONICS).contains(&n) => Ok(Harmonics::Fixed(n)),
            _ => Err(Error::Invalid(format!(
                "invalid harmonics `{}`: expected `auto` or a whole number from 1 to {MAX_HARMONICS}",
                text.escape_debug()
            ))),
        }
    }

    /// `auto` or the number.
    pub fn label(self) -> String {
        match self {
            Harmonics::Auto => "auto".into(),
            Harmonics::Fixed(n) => n.to_string(),
        }
    }
}

/// Reports progress and, where the platform has a clock, time (the core itself has no
/// clock: `std::time` does not exist in the browser).
pub trait Observer {
    /// Seconds since any fixed origin, if known.
    fn now(&mut self) -> Option<f64> {
        None
    }
    /// `done` of `total` channels fitted.
    fn progress(&mut self, _done: usize, _total: usize) {}
}

/// An observer that reports nothing.
pub struct Silent;
impl Observer for Silent {}

/// One channel to fit: its mean cycle and which controller drives it.
#[derive(Debug, Clone, PartialEq)]
pub struct Target {
    /// Channel name, e.g. `LeftUpLeg.rx`, `root.height`.
    pub name: String,
    /// Its units.
    pub unit: Unit,
    /// Index of the driving controller.
    pub controller: usize,
    /// Mean cycle, shape (P,), in the channel's units.
    pub cycle: Vec<f64>,
    /// Cycle-to-cycle variability, in the channel's units.
    pub variability: f64,
}

/// Everything the conversions are fitted against: the clip's analysis, the calibrated
/// network and its steady cycle, and one target per channel.
#[derive(Debug, Clone)]
pub struct Problem {
    /// The clip's signals and cycles.
    pub analysis: Analysis,
    /// The roles the drivers came from.
    pub roles: RoleMap,
    /// The calibrated network.
    pub calibration: Calibration,
    /// One steady cycle of every controller.
    pub cycle: SteadyCycle,
    /// The network's angular frequency, rad/s.
    pub omega: f64,
    /// Every channel, in the order of [`Analysis::channel_names`].
    pub targets: Vec<Target>,
    /// Per controller, (theta / s, dtheta / (Omega s)) over the cycle, shape (P,) each.
    drives: Vec<(Vec<f64>, Vec<f64>)>,
}

impl Problem {
    /// Analyses `motion`, calibrates `network` (every controller's stiffness set to the
    /// common value that gives the clip's period) and records its steady cycle. Fails
    /// with the reason when the clip is not cyclic.
    pub fn new(motion: &Motion, roles: RoleMap, network: &NetworkParams) -> Result<Problem> {
        network.validate()?;
        let analysis = analyse_motion(motion)?;
        let cycles = &analysis.cycles;
        if !cycles.cyclic {
            return Err(Error::NotCyclic(format!("the clip is not cyclic: {}", cycles.reason)));
        }
        let width = analysis.channel_names.len();
        let samples = cycles.mean_cycle.len() / width;
        let n_joints = motion.skeleton.joints.len();
        let joint_drivers = drivers::joint_drivers(&motion.skeleton, &roles);
        let controller = |name: &str| network.index_of(name);
        let mut targets = Vec::with_capacity(width);
        for (c, name) in analysis.channel_names.iter().enumerate() {
            let (unit, driver) = if c < 3 * n_joints {
                (Unit::Angle, joint_drivers[c / 3])
            } else {
                let unit = match c - 3 * n_joints {
                    0 | 1 => Unit::Length,
                    2 => Unit::Speed,
                    _ => Unit::AngularSpeed,
                };
                (unit, "pelvis")
            };
            targets.push(Target {
                name: name.clone(),
                unit,
                controller: controller(driver)?,
                cycle: (0..samples).map(|s| cycles.mean_cycle[s * width + c]).collect(),
                variability: cycles.variability[c],
            });
        }
        // The reference: the largest rotation channel the left hip drives (or, without
        // legs, the largest rotation channel), whose phase the network's cycle takes.
        let spread = |t: &&Target| fourier::harmonics(&t.cycle, 1)[1].0;
        let hip = controller("hip_l").ok();
        let angles = || targets.iter().filter(|t| t.unit == Unit::Angle);
        let reference = angles()
            .filter(|t| Some(t.controller) == hip)
            .max_by(|a, b| spread(a).total_cmp(&spread(b)))
            .or_else(|| angles().max_by(|a, b| spread(a).total_cmp(&spread(b))))
            .ok_or_else(|| Error::Invalid("the clip has no joint rotations to fit".into()))?;
        let (ref_controller, ref_phase) = (reference.controller, fourier::harmonics(&reference.cycle, 1)[1].1);
        let calibration = calibrate(&at_clip_frequency(network, cycles.period), ref_controller, cycles.period)?;
        let cycle = record_cycle(&calibration, ref_controller, ref_phase, samples)?;
        let omega = TAU / calibration.period;
        let n = network.controllers.len();
        let drives = (0..n)
            .map(|i| {
                let s = cycle.amplitude[i].max(1e-12);
                let u = cycle.theta.iter().skip(i).step_by(n).map(|x| x / s).collect();
                let v = cycle.dtheta.iter().skip(i).step_by(n).map(|x| x / (omega * s)).collect();
                (u, v)
            })
            .collect();
        Ok(Problem { analysis, roles, calibration, cycle, omega, targets, drives })
    }

    /// The drive of channel `c`.
    pub fn drive(&self, c: usize) -> Drive<'_> {
        let (u, v) = &self.drives[self.targets[c].controller];
        Drive { u, v }
    }

    /// Mean squared error of a conversion of channel `c` (the comparison's objective).
    pub fn objective(&self, c: usize, phases: &[f64], coefficients: &[f64]) -> f64 {
        projection::objective(self.drive(c), &self.targets[c].cycle, phases, coefficients)
    }

    /// Fits channel `c` by variable projection with `harmonics` modes. Where the fit
    /// ends 3% above the best Fourier series of as many harmonics (which a good fit matches,
    /// the drive being near-sinusoidal), the search probably stopped in a local minimum,
    /// and a seeded multi-start search tries to do better.
    pub fn fit_channel(&self, c: usize, harmonics: Harmonics, projection: &mut Projection) -> ChannelFit {
        let fit = self.fit_channel_incrementally(c, harmonics, projection);
        let target = &self.targets[c].cycle;
        // With one or two modes every candidate was refined: nothing is left to find.
        if fit.phases.len() > 2
            && fit.rms_error > HARDER_SEARCH_ABOVE_FOURIER * fourier::rms_error(target, fit.phases.len())
        {
            projection.search_harder(self.drive(c), target, fit, HARDER_SEARCH_STARTS, c as u64)
        } else {
            fit
        }
    }

    /// The conversion of channel `c` that holds its mean.
    pub fn constant_fit(&self, c: usize) -> ChannelFit {
        let cycle = &self.targets[c].cycle;
        let mean = cycle.iter().sum::<f64>() / cycle.len() as f64;
        ChannelFit { phases: vec![], coefficients: vec![mean], rms_error: fourier::rms_error(cycle, 0) }
    }

    /// Index of the rotation component of joint `joint` that moves most.
    pub fn main_channel(&self, joint: usize) -> usize {
        main_axis(3 * joint, |c| &self.targets[c].cycle)
    }

    /// How each channel is fitted under `options`: with its number of modes, or `None`
    /// to hold its mean. In paper mode (the paper's section 3.3) only the seven hinge
    /// joints move, each about its main axis with two modes, and each elbow about its
    /// main axis with one mode of its shoulder's controller (the paper makes it
    /// proportional to the shoulder).
    pub fn plan(&self, options: &FitOptions) -> Vec<Option<Harmonics>> {
        if !options.paper {
            return vec![Some(options.harmonics); self.targets.len()];
        }
        use crate::mocap::roles::Role::*;
        let mut plan = vec![None; self.targets.len()];
        for (role, modes) in [
            (HipL, 2),
            (HipR, 2),
            (KneeL, 2),
            (KneeR, 2),
            (Pelvis, 2),
            (ShoulderL, 2),
            (ShoulderR, 2),
            (ElbowL, 1),
            (ElbowR, 1),
        ] {
            if let Some(joint) = self.roles.get(role) {
                plan[self.main_channel(joint)] = Some(Harmonics::Fixed(modes));
            }
        }
        plan
    }

    fn fit_channel_incrementally(&self, c: usize, harmonics: Harmonics, projection: &mut Projection) -> ChannelFit {
        let target = &self.targets[c];
        let mean = target.cycle.iter().sum::<f64>() / target.cycle.len() as f64;
        let range = target.cycle.iter().fold(0.0f64, |m, x| m.max((x - mean).abs()));
        if range < 1e-12 {
            // A constant channel (a helper joint the capture never moves).
            return self.constant_fit(c);
        }
        match harmonics {
            Harmonics::Fixed(n) => {
                let n = n.clamp(1, MAX_HARMONICS);
                projection.fit_increasing(self.drive(c), &target.cycle, n, |_| false).pop().expect("n >= 1")
            }
            Harmonics::Auto => {
                // Keep adding modes while one of the next two pays: lowers the error by
                // at least a tenth, by 0.2% of the channel's range and by 0.02 degree (a
                // gait's knee needs its third harmonic though its second buys little).
                let (lo, hi) =
                    target.cycle.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
                let visible = match target.unit {
                    Unit::Angle | Unit::AngularSpeed => AUTO_MIN_GAIN_OF_ANGLE,
                    Unit::Length | Unit::Speed => 0.0,
                };
                let floor = (AUTO_MIN_GAIN_OF_RANGE * (hi - lo)).max(visible);
                let pays = |from: f64, to: f64| from - to >= (AUTO_MIN_GAIN * from).max(floor);
                let mut errors: Vec<f64> = Vec::with_capacity(MAX_HARMONICS);
                let fits = projection.fit_increasing(self.drive(c), &target.cycle, MAX_HARMONICS, |f| {
                    errors.push(f.rms_error);
                    let n = errors.len();
                    n >= 3 && !pays(errors[n - 3], errors[n - 2]) && !pays(errors[n - 3], errors[n - 1])
                });
                let errors: Vec<f64> = fits.iter().map(|f| f.rms_error).collect();
                let chosen = (0..fits.len())
                    .find(|&n| errors[n + 1..errors.len().min(n + 3)].iter().all(|&e| !pays(errors[n], e)))
                    .unwrap_or(fits.len() - 1);
                fits.into_iter().nth(chosen).expect("chosen among the fits")
            }
        }
    }

    /// Channel `c`'s target; an error naming the number of channels if there is none.
    pub fn target(&self, c: usize) -> Result<&Target> {
        self.targets
            .get(c)
            .ok_or_else(|| Error::Invalid(format!("no channel {c}: the clip has {}", self.targets.len())))
    }

    /// A fit of channel `c` with the given conversion (from another optimiser), its error
    /// computed here. Fails on wrong lengths or non-finite values.
    pub fn channel_fit(&self, c: usize, phases: &[f64], coefficients: &[f64]) -> Result<ChannelFit> {
        let name = &self.target(c)?.name;
        if phases.len() > MAX_HARMONICS || coefficients.len() != phases.len() + 1 {
            return Err(Error::Invalid(format!(
                "{}: {} phases and {} coefficients (expected at most {MAX_HARMONICS} phases and one coefficient more)",
                name,
                phases.len(),
                coefficients.len()
            )));
        }
        if let Some(v) =
            phases.iter().chain(coefficients).find(|v| !v.is_finite() || v.abs() > crate::error::MAX_MAGNITUDE)
        {
            return Err(Error::Invalid(format!("{}: conversion value {v} is not finite within +/-1e6", name)));
        }
        let rms_error = self.objective(c, phases, coefficients).sqrt();
        Ok(ChannelFit { phases: phases.to_vec(), coefficients: coefficients.to_vec(), rms_error })
    }

    /// The conversion of channel `c` with the fitted `fit`.
    pub fn conversion(&self, c: usize, fit: &ChannelFit) -> Conversion {
        let controller = self.targets[c].controller;
        Conversion {
            controller,
            omega: self.omega,
            scale: self.cycle.amplitude[controller].max(1e-12),
            phases: fit.phases.clone(),
            coefficients: fit.coefficients.clone(),
        }
    }
}

/// Options of [`fit`].
#[derive(Debug, Clone, PartialEq)]
pub struct FitOptions {
    /// Modes per channel.
    pub harmonics: Harmonics,
    /// The paper's setting: seven hinge joints with two modes (see [`Problem::plan`]);
    /// `harmonics` is then ignored.
    pub paper: bool,
    /// The network to calibrate (its stiffness is replaced).
    pub network: NetworkParams,
}

impl Default for FitOptions {
    fn default() -> Self {
        FitOptions {
            harmonics: Harmonics::Auto,
            paper: false,
            network: NetworkParams::humanoid(crate::cpg::DEFAULT_STIFFNESS),
        }
    }
}

/// Fits a model to `motion` with the joint `roles`, by variable projection.
pub fn fit(motion: &Motion, roles: RoleMap, options: &FitOptions, observer: &mut dyn Observer) -> Result<Model> {
    let start = observer.now();
    let problem = Problem::new(motion, roles, &options.network)?;
    let setup = elapsed(start, observer.now());
    let total = problem.targets.len();
    let samples = problem.targets.first().map_or(0, |t| t.cycle.len());
    let mut projection = Projection::new(samples);
    let mut fits = Vec::with_capacity(total);
    let mut times = Vec::with_capacity(total);
    for (c, plan) in problem.plan(options).into_iter().enumerate() {
        let t = observer.now();
        fits.push(match plan {
            Some(harmonics) => problem.fit_channel(c, harmonics, &mut projection),
            None => problem.constant_fit(c),
        });
        times.push(elapsed(t, observer.now()));
        observer.progress(c + 1, total);
    }
    let fit_time = elapsed(start, observer.now());
    let harmonics = if options.paper { "paper".to_string() } else { options.harmonics.label() };
    let report = problem.report(&fits, &times, "vp", &harmonics, setup, fit_time);
    problem.model(motion, &fits, report)
}

fn elapsed(start: Option<f64>, end: Option<f64>) -> Option<f64> {
    Some(end? - start?)
}
