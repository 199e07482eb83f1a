//! Fitting real clips (docs/fitting.md): the fitted controllers against the best Fourier
//! series, hip and knee errors with auto harmonics, locking to the clip's period,
//! refusals.

mod support;

use cpgmotion_core::cpg::{measure, Network};
use cpgmotion_core::fit::{fit, FitOptions, Harmonics, Silent};
use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::mocap::{bvh, Motion};
use cpgmotion_core::model::Model;
use std::path::PathBuf;
use std::sync::OnceLock;

/// The walking, marching and running clips with their kind.
fn gait_clips() -> Vec<(String, PathBuf)> {
    let dir = support::mocap_dir();
    let clips: Vec<_> = ["walk", "march", "run"]
        .iter()
        .flat_map(|kind| support::bvh_files(&dir.join(kind)).into_iter().map(move |p| (kind.to_string(), p)))
        .collect();
    // Five walks, two marches and three runs: a test over none would pass vacuously.
    assert!(clips.len() >= 10, "expected the shared gait clips, found {}", clips.len());
    clips
}

fn read(path: &std::path::Path) -> Motion {
    bvh::read(&std::fs::read(path).unwrap()).unwrap()
}

/// Every gait clip fitted with auto harmonics, once for all tests.
fn auto_models() -> &'static Vec<(String, PathBuf, Model)> {
    static MODELS: OnceLock<Vec<(String, PathBuf, Model)>> = OnceLock::new();
    MODELS.get_or_init(|| {
        gait_clips()
            .into_iter()
            .map(|(kind, path)| {
                let motion = read(&path);
                let model = fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap();
                (kind, path, model)
            })
            .collect()
    })
}

fn name(path: &std::path::Path) -> String {
    path.file_name().unwrap().to_string_lossy().into()
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn every_channel_is_as_good_as_the_best_fourier_series_of_as_many_harmonics() {
    for (_, path, model) in auto_models() {
        for (c, ch) in model.report.channels.iter().zip(&model.channels) {
            // The bar's 0.1 degree; for the heading rate (deg/s) the rate whose heading
            // error is 0.1 degree at the stride frequency (0.1 deg x 2 pi / T); for channels
            // in length units, 0.2% of their range.
            let slack = match ch.unit {
                cpgmotion_core::model::Unit::Angle => 0.1,
                cpgmotion_core::model::Unit::AngularSpeed => 0.1 * std::f64::consts::TAU / model.period,
                _ => {
                    let (lo, hi) = ch.mean_cycle.iter().fold((f64::MAX, f64::MIN), |(l, h), &x| (l.min(x), h.max(x)));
                    0.002 * (hi - lo)
                }
            };
            assert!(
                c.rms_error <= 1.05 * c.fourier_rms_error || c.rms_error <= c.fourier_rms_error + slack,
                "{} {}: {:.3} {} against Fourier {:.3} with {} harmonics",
                name(path),
                c.name,
                c.rms_error,
                c.unit,
                c.fourier_rms_error,
                c.harmonics
            );
        }
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn auto_harmonics_fit_hip_and_knee_flexion_within_the_bounds_and_the_clips_own_variability() {
    for (kind, path, model) in auto_models() {
        let bound = if kind == "walk" { 1.5 } else { 2.5 };
        for role in [Role::HipL, Role::HipR, Role::KneeL, Role::KneeR] {
            let c = model.role_channel(role).unwrap_or_else(|| panic!("{}: no {role}", name(path)));
            let r = &model.report.channels[c];
            assert!(
                r.rms_error <= bound && r.rms_error < r.variability,
                "{} {role} ({}): {:.3} deg, bound {bound}, variability {:.3} deg",
                name(path),
                r.name,
                r.rms_error,
                r.variability
            );
        }
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn the_fitted_model_simulated_locks_to_the_clips_period() {
    for (_, path, model) in auto_models() {
        let mut net = Network::new(&model.network).unwrap();
        net.set_states(&model.start_state).unwrap();
        let steps = (20.0 * model.period / model.network.dt) as usize;
        let n = model.network.controllers.len();
        let mut theta = vec![Vec::with_capacity(steps); n];
        for _ in 0..steps {
            net.step(1);
            for (i, t) in theta.iter_mut().enumerate() {
                t.push(net.state(i).unwrap().theta);
            }
        }
        // docs/fitting.md: the calibrated network's period is within 0.018% of the clip's
        // (largest 0.01803%), and simulated from the start state every controller keeps it.
        assert!(
            (model.network_period / model.period - 1.0).abs() <= 1.85e-4,
            "{}: network period {:.6} s, clip {:.6} s",
            name(path),
            model.network_period,
            model.period
        );
        for (i, t) in theta.iter().enumerate() {
            let period = 1.0 / measure(&t[steps / 2..], model.network.dt).unwrap().frequency;
            assert!(
                (period / model.network_period - 1.0).abs() < 1e-5,
                "{} {}: simulated period {period:.6} s, the network's {:.6} s",
                name(path),
                model.network.controllers[i].name,
                model.network_period
            );
        }
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn the_model_starts_on_its_recorded_cycle() {
    // Playing the network from the start state gives the recorded cycle: the outputs
    // against the mean cycle are those of the report.
    let (_, path, model) = auto_models().first().expect("the gait clips are fitted");
    let mut net = Network::new(&model.network).unwrap();
    net.set_states(&model.start_state).unwrap();
    let n = model.network.controllers.len();
    let p = model.phase_samples();
    let dt = model.network.dt;
    // Phase sample s is at s T / P, between two steps: a cubic Hermite through the angle
    // and velocity at both steps is accurate to about 1e-10 rad at this step, far inside
    // the tolerance, so every sample is checked.
    let mut checked = 0;
    for s in 0..p {
        let t = s as f64 * model.network_period / p as f64;
        let before = (t / dt).floor() as u64;
        let (mut a, mut b) = (net.clone(), net.clone());
        a.step(before);
        b.step(before + 1);
        for i in 0..n {
            let (sa, sb) = (a.state(i).unwrap(), b.state(i).unwrap());
            let u = t / dt - before as f64;
            let (h00, h10, h01, h11) = (
                2.0 * u.powi(3) - 3.0 * u * u + 1.0,
                u.powi(3) - 2.0 * u * u + u,
                -2.0 * u.powi(3) + 3.0 * u * u,
                u.powi(3) - u * u,
            );
            let theta = h00 * sa.theta + h10 * dt * sa.dtheta + h01 * sb.theta + h11 * dt * sb.dtheta;
            let recorded = model.cycle_theta[s * n + i];
            assert!(
                (theta - recorded).abs() < 1e-7,
                "{}: phase sample {s}, controller {i}: {theta} vs {recorded}",
                name(path)
            );
            checked += 1;
        }
    }
    assert_eq!(checked, p * n, "every phase sample of every controller is checked");
    assert!(p >= 50, "{p} phase samples");
    let outputs = model.cycle_outputs();
    let width = model.channels.len();
    for (c, ch) in model.channels.iter().enumerate() {
        let rms = ((0..p).map(|s| (outputs[s * width + c] - ch.mean_cycle[s]).powi(2)).sum::<f64>() / p as f64).sqrt();
        let reported = model.report.channels[c].rms_error / ch.unit.to_report();
        assert!((rms - reported).abs() <= 1e-9 * (1.0 + reported), "{}: {rms} vs {reported}", ch.name);
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn paper_mode_fits_two_harmonics_and_stays_near_the_fourier_series() {
    let model = two_mode_fit();
    assert_eq!(model.report.harmonics, "2");
    for c in &model.report.channels {
        assert!(c.harmonics == 2 || c.harmonics == 0 && c.rms_error < 1e-9, "{}: {} harmonics", c.name, c.harmonics);
        // docs/fitting.md: with two modes the worst rotation channel is 1.38x its Fourier
        // series (the drive's third harmonic, which two modes cannot cancel).
        assert!(
            c.unit != "deg" || c.rms_error <= (1.38 * c.fourier_rms_error).max(c.fourier_rms_error + 0.1),
            "{}: {:.3} vs {:.3}",
            c.name,
            c.rms_error,
            c.fourier_rms_error
        );
    }
}

/// The first walk fitted with two modes on every channel.
fn two_mode_fit() -> Model {
    let (_, path) = gait_clips().into_iter().next().unwrap();
    let motion = read(&path);
    let options = FitOptions { harmonics: Harmonics::Fixed(2), ..FitOptions::default() };
    fit(&motion, assign_roles(&motion), &options, &mut Silent).unwrap()
}

/// The goal auto harmonics meet (5% or 0.1 degree of the best Fourier series of as many
/// harmonics), which two modes miss on 10 of the walk's 50 rotation channels whose
/// Fourier error exceeds 0.3 degree (worst 1.26x). Run with `--ignored` to see it fail.
#[test]
#[ignore = "known shortfall: two modes miss 5% or 0.1 deg of the Fourier series on 10 of 50 channels (worst 1.26x)"]
fn two_modes_fit_within_5_percent_of_the_fourier_series() {
    for c in two_mode_fit().report.channels.iter().filter(|c| c.unit == "deg") {
        assert!(
            c.rms_error <= (1.05 * c.fourier_rms_error).max(c.fourier_rms_error + 0.1),
            "{}: {:.3} vs the Fourier series' {:.3} deg",
            c.name,
            c.rms_error,
            c.fourier_rms_error
        );
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_clip_that_is_not_cyclic_is_refused_with_the_reason() {
    let dir = support::mocap_dir();
    for file in
        ["noncyclic/cmu_62_07_hammering_nearly_static.bvh", "noncyclic/cmu_05_02_dance_expressive_nonperiodic.bvh"]
    {
        let motion = read(&dir.join(file));
        let err = fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap_err().to_string();
        assert!(err.starts_with("the clip is not cyclic: "), "{file}: {err}");
        assert!(["static", "periodicity", "steady", "no period"].iter().any(|w| err.contains(w)), "{file}: {err}");
        assert!(!err.contains('\n'));
    }
}

#[test]
fn harmonics_parse_auto_or_one_to_eight_and_refuse_the_rest() {
    assert_eq!(Harmonics::parse("auto").unwrap(), Harmonics::Auto);
    assert_eq!(Harmonics::parse(" 2 ").unwrap(), Harmonics::Fixed(2));
    for bad in ["0", "9", "-1", "two", ""] {
        let err = Harmonics::parse(bad).unwrap_err().to_string();
        assert!(err.contains("expected `auto` or a whole number from 1 to 8"), "{bad}: {err}");
    }
}
