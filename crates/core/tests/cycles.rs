//! Cycle analysis on the real clips: verdicts, the period against an independent
//! estimate from foot contacts, the steady segment and the mean cycle.

use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::mocap::{all_world_positions, bvh, Motion};
use cpgmotion_core::signals::cycles::{analyse, CycleOptions, Cycles};
use cpgmotion_core::signals::Signals;
use std::path::{Path, PathBuf};

mod support;

fn mocap(rel: &str) -> PathBuf {
    support::mocap_dir().join(rel)
}

fn read(path: &Path) -> Motion {
    bvh::read(&std::fs::read(path).unwrap()).unwrap()
}

fn cycles_of(m: &Motion) -> (Signals, Cycles) {
    let s = Signals::of(m);
    let names: Vec<String> = m.skeleton.joints.iter().map(|j| j.name.clone()).collect();
    let (channels, values) = s.channels(&names);
    let step = cpgmotion_core::signals::inspect::MAX_PERIOD_CHANNEL_STEP;
    let c = analyse(&values, channels.len(), &s.period_channels(step), m.frame_time, &CycleOptions::default());
    (s, c)
}

const CYCLIC: [&str; 12] = [
    "walk/cmu_02_01_walk.bvh",
    "walk/cmu_05_01_walk.bvh",
    "walk/cmu_06_01_walk.bvh",
    "walk/cmu_07_01_walk.bvh",
    "walk/cmu_104_02_walk_neutral.bvh",
    "march/cmu_138_01_march.bvh",
    "march/cmu_08_07_walk_exaggerated_stride.bvh",
    "run/cmu_02_03_run_jog.bvh",
    "run/cmu_09_01_run.bvh",
    "run/cmu_09_06_run.bvh",
    "other/cmu_79_04_digging.bvh",
    "other/cmu_02_05_punch_strike.bvh",
];

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn locomotion_digging_and_punching_are_cyclic() {
    for rel in CYCLIC {
        let path = mocap(rel);
        let (_, c) = cycles_of(&read(&path));
        assert!(c.cyclic, "{rel}: {}", c.reason);
        assert!((0.5..2.0).contains(&c.period), "{rel}: period {}", c.period);
        assert!(c.periodicity >= 0.7, "{rel}: periodicity {}", c.periodicity);
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn the_jumping_jacks_part_is_cyclic() {
    let path = mocap("other/cmu_13_29_jumping_jacks_twists_squats.bvh");
    let m = read(&path);
    let part = m.slice(0..(3.8 / m.frame_time) as usize);
    let (_, c) = cycles_of(&part);
    assert!(c.cyclic, "{}", c.reason);
    assert!((0.6..1.5).contains(&c.period), "period {}", c.period);
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn near_static_and_non_periodic_clips_are_not_cyclic_and_say_why() {
    for (rel, why) in [
        ("noncyclic/cmu_62_07_hammering_nearly_static.bvh", "no period"),
        // No period repeats through the dance: no steady segment, or one too weak.
        ("noncyclic/cmu_05_02_dance_expressive_nonperiodic.bvh", "resembles the next"),
        ("other/cmu_141_16_wave_hello.bvh", "periods, fewer than"),
    ] {
        let path = mocap(rel);
        let (_, c) = cycles_of(&read(&path));
        assert!(!c.cyclic, "{rel}: {}", c.reason);
        assert!(c.reason.contains(why), "{rel}: reason '{}' should mention '{why}'", c.reason);
    }
}

/// Period from foot contacts, by forward kinematics, independent of the joint-angle
/// autocorrelation: a foot (its ankle) is in contact while it is both low (below 40% of
/// its height range over frames `from..to`) and slow (horizontal speed below 20% of its
/// 95th-percentile speed); it lands where a contact starts after at least 0.15 s of
/// swing, at the sub-frame where its speed falls through the threshold. The period is the
/// least-squares slope of landing time against stride number, both feet together (each
/// with its own offset), s.
///
/// Height alone is not enough: in the exaggerated stride the swinging foot dips as low as
/// the standing one, and a clip that ends mid-swing leaves a spurious last "landing".
/// Speed alone is not either: the marching foot hangs still at the top of its lift.
/// Thresholds from 15% to 30% of the speed and 30% to 50% of the height give the same
/// verdict on every clip (within 1.7%).
fn contact_period(m: &Motion, from: usize, to: usize, guess: f64) -> f64 {
    let (roles, positions) = (assign_roles(m), all_world_positions(m));
    let feet = [Role::AnkleL, Role::AnkleR]
        .map(|r| landings(m, &positions, roles.get(r).expect("both ankles found"), from, to));
    let (mut kk, mut kt) = (0.0, 0.0);
    for times in feet.iter().filter(|t| !t.is_empty()) {
        // Stride numbers from the autocorrelation's period: only to count strides (a
        // miscount would show as a 50% error, not hide one).
        let k: Vec<f64> = times.iter().map(|t| ((t - times[0]) / guess).round()).collect();
        let (mk, mt) = (mean(&k), mean(times));
        kk += k.iter().map(|k| (k - mk).powi(2)).sum::<f64>();
        kt += k.iter().zip(times).map(|(k, t)| (k - mk) * (t - mt)).sum::<f64>();
    }
    assert!(kk > 0.0, "fewer than two landings of either foot");
    kt / kk
}

fn mean(x: &[f64]) -> f64 {
    x.iter().sum::<f64>() / x.len() as f64
}

/// Landing times of joint `foot` in frames `from..to` of `m`, s (see [`contact_period`]);
/// `positions` are the world positions of every joint, frame-major.
fn landings(m: &Motion, positions: &[[f64; 3]], foot: usize, from: usize, to: usize) -> Vec<f64> {
    let n_joints = m.skeleton.joints.len();
    let at = |f: usize| positions[f * n_joints + foot];
    let dt = m.frame_time;
    let frames = from.max(1)..to.min(m.frames() - 1);
    let speed: Vec<f64> = frames
        .clone()
        .map(|f| {
            let (a, b) = (at(f - 1), at(f + 1));
            (b[0] - a[0]).hypot(b[2] - a[2]) / (2.0 * dt)
        })
        .collect();
    let height: Vec<f64> = frames.clone().map(|f| at(f)[1]).collect();
    let mut sorted = speed.clone();
    sorted.sort_by(f64::total_cmp);
    let slow = 0.2 * sorted[(0.95 * (sorted.len() - 1) as f64) as usize];
    let (lo, hi) = height.iter().fold((f64::MAX, f64::MIN), |(lo, hi), &y| (lo.min(y), hi.max(y)));
    let low = lo + 0.4 * (hi - lo);
    let contact: Vec<bool> = speed.iter().zip(&height).map(|(&v, &y)| v < slow && y < low).collect();
    let min_swing = (0.15 / dt) as usize;
    let (mut out, mut swing) = (Vec::new(), 0);
    for i in 1..contact.len() {
        if !contact[i - 1] && speed[i - 1] >= slow {
            swing += 1;
        }
        if contact[i] && !contact[i - 1] {
            if swing >= min_swing {
                // Where the speed fell through the threshold, if that ended the swing.
                let f = if speed[i - 1] >= slow && speed[i] < slow {
                    (speed[i - 1] - slow) / (speed[i - 1] - speed[i])
                } else {
                    0.0
                };
                out.push((frames.start + i - 1) as f64 * dt + f * dt);
            }
            swing = 0;
        }
    }
    out
}

/// The period within 2% on every walking and marching clip (measured: within 0.35%).
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn walking_and_marching_periods_agree_with_foot_contacts() {
    for rel in &CYCLIC[..7] {
        let path = mocap(rel);
        let m = read(&path);
        let (s, c) = cycles_of(&m);
        let (from, to) = (s.frames.start + c.segment.start, s.frames.start + c.segment.end);
        let contacts = contact_period(&m, from, to, c.period);
        let error = c.period / contacts - 1.0;
        println!(
            "{rel}: autocorrelation {:.4} s, foot contacts {contacts:.4} s ({:+.2}%), {:.1} periods",
            c.period,
            100.0 * error,
            c.segment.len() as f64 * m.frame_time / c.period
        );
        assert!(error.abs() < 0.02, "{rel}: autocorrelation {:.4} s, foot contacts {contacts:.4} s", c.period);
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn the_mean_cycle_has_the_shape_and_variability_of_the_cycles() {
    let path = mocap("walk/cmu_104_02_walk_neutral.bvh");
    let m = read(&path);
    let (s, c) = cycles_of(&m);
    let names: Vec<String> = m.skeleton.joints.iter().map(|j| j.name.clone()).collect();
    let (channels, _) = s.channels(&names);
    assert!(c.starts.len() >= 4, "{} cycle starts", c.starts.len());
    assert_eq!(c.mean_cycle.len(), 100 * channels.len());
    assert_eq!(c.variability.len(), channels.len());
    // Cycles are cut one period apart, to within 5%.
    for w in c.starts.windows(2) {
        let len = (w[1] - w[0]) * m.frame_time;
        assert!((len / c.period - 1.0).abs() < 0.05, "cycle of {len:.3} s vs period {:.3} s", c.period);
    }
    // Hip flexion swings tens of degrees, and varies from cycle to cycle by far less.
    let hip = channels.iter().position(|n| n == "LeftUpLeg.rx").unwrap();
    let swing: Vec<f64> = (0..100).map(|p| c.mean_cycle[p * channels.len() + hip]).collect();
    let range = swing.iter().cloned().fold(f64::MIN, f64::max) - swing.iter().cloned().fold(f64::MAX, f64::min);
    assert!(range.to_degrees() > 20.0, "hip swing {:.1} deg", range.to_degrees());
    assert!(c.variability[hip] < 0.2 * range, "variability {:.2} deg", c.variability[hip].to_degrees());
    assert!(s.dropped_t_pose, "the MB conversion starts with a T-pose");
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn the_synthetic_t_pose_of_the_conversions_is_dropped() {
    for rel in [
        "walk/cmu_05_01_walk.bvh",
        "march/cmu_138_01_march.bvh",
        "noncyclic/cmu_05_02_dance_expressive_nonperiodic.bvh",
    ] {
        let path = mocap(rel);
        let m = read(&path);
        let s = Signals::of(&m);
        assert!(s.dropped_t_pose && s.frames == (1..m.frames()), "{rel}");
    }
    // Without its first frame the same clip starts in motion: nothing more is dropped.
    let path = mocap("walk/cmu_05_01_walk.bvh");
    let m = read(&path);
    let s = Signals::of(&m.slice(1..m.frames()));
    assert!(!s.dropped_t_pose && s.frames.start == 0);
}
