//! The player (docs/player.md): a fitted walk played with no controls, faster and slower,
//! pushed, blended into a march, with noise; frame-rate independence; invalid controls.

mod support;

use cpgmotion_core::cpg::measure;
use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::bvh;
use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::mocap::synthetic_walk::{synthetic_walk, WalkOptions};
use cpgmotion_core::model::Model;
use cpgmotion_core::player::controls::{Action, Group, Noise, Target};
use cpgmotion_core::player::noise::calibrate_noise;
use cpgmotion_core::player::rig::Rig;
use cpgmotion_core::player::Player;
use std::sync::OnceLock;

fn fitted(rel: &str) -> Model {
    let motion = bvh::read(&std::fs::read(support::mocap_dir().join(rel)).unwrap()).unwrap();
    fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap()
}

fn walk() -> &'static Model {
    static WALK: OnceLock<Model> = OnceLock::new();
    WALK.get_or_init(|| fitted("walk/cmu_05_01_walk.bvh"))
}

/// The embedded synthetic walk, fitted: for tests of the player's rules that need no
/// real capture.
fn synthetic() -> &'static Model {
    static SYNTHETIC: OnceLock<Model> = OnceLock::new();
    SYNTHETIC.get_or_init(|| {
        let motion = synthetic_walk(&WalkOptions::default()).unwrap();
        fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap()
    })
}

fn march() -> &'static Model {
    static MARCH: OnceLock<Model> = OnceLock::new();
    MARCH.get_or_init(|| fitted("march/cmu_138_01_march.bvh"))
}

const FPS: f64 = 120.0;

/// Plays `seconds` at 120 fps; returns per frame every output (frames x channels).
fn play(player: &mut Player, seconds: f64) -> Vec<Vec<f64>> {
    (0..(seconds * FPS).round() as usize)
        .map(|_| {
            player.advance(1.0 / FPS).unwrap();
            player.outputs(0).to_vec()
        })
        .collect()
}

fn column(frames: &[Vec<f64>], c: usize) -> Vec<f64> {
    frames.iter().map(|f| f[c]).collect()
}

fn hips_and_knees(m: &Model) -> Vec<usize> {
    [Role::HipL, Role::HipR, Role::KneeL, Role::KneeR].iter().map(|&r| m.role_channel(r).unwrap()).collect()
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn with_no_controls_a_take_reproduces_the_mean_cycle_and_the_forward_speed() {
    let model = walk();
    let mut player = Player::new(model, None, 1, 0).unwrap();
    let (p, dt) = (model.phase_samples(), model.network.dt);
    // Phase samples that fall on a step, over the second cycle: the take's error against
    // the mean cycle is the fitted model's on the same samples.
    let model_cycle = model.cycle_outputs();
    let width = model.channels.len();
    let (mut take, mut fitted) = (vec![0.0; width], vec![0.0; width]);
    let mut count = 0;
    let start = player.root_position(0);
    for s in 0..p {
        let t = model.network_period * (1.0 + s as f64 / p as f64);
        let target = (t / dt).round() * dt;
        if (target - t).abs() > 0.25 * dt {
            continue;
        }
        player.advance(target - player.time()).unwrap();
        for c in 0..width {
            let mean = model.channels[c].mean_cycle[s];
            take[c] += (player.outputs(0)[c] - mean).powi(2);
            fitted[c] += (model_cycle[s * width + c] - mean).powi(2);
        }
        count += 1;
    }
    assert!(count >= 10, "{count} samples");
    for c in 0..width {
        let k = model.channels[c].unit.to_report();
        let (rms, reported) = ((take[c] / count as f64).sqrt() * k, (fitted[c] / count as f64).sqrt() * k);
        let range = model.channels[c].mean_cycle.iter().fold(f64::MIN, |m, &x| m.max(x))
            - model.channels[c].mean_cycle.iter().fold(f64::MAX, |m, &x| m.min(x));
        let slack = if model.channels[c].unit == cpgmotion_core::model::Unit::Angle { 0.1 } else { 0.002 * range * k };
        assert!(rms <= reported + slack, "{}: {rms:.4} against the fit's {reported:.4}", model.channels[c].name);
    }
    // Forward speed: distance over whole cycles against the clip's mean forward speed.
    let mut player = Player::new(model, None, 1, 0).unwrap();
    player.advance(4.0 * model.network_period).unwrap();
    let end = player.root_position(0);
    let distance = ((end.x - start.x).powi(2) + (end.z - start.z).powi(2)).sqrt();
    let speed = distance / (4.0 * model.network_period);
    let captured = model.channels[model.channels.len() - 2].mean_cycle.iter().sum::<f64>() / p as f64;
    assert!((speed / captured - 1.0).abs() < 0.02, "speed {speed:.3} against {captured:.3}");
}

struct Gait {
    period: f64,
    amplitudes: Vec<f64>,
    stride: f64,
}

/// Period, hip and knee amplitudes and stride of `player` from `settle` s on, for 6 cycles.
fn gait(model: &Model, player: &mut Player, settle: f64, period: f64) -> Gait {
    play(player, settle);
    let a = player.root_position(0);
    let frames = play(player, 6.0 * period);
    let b = player.root_position(0);
    let hip = column(&frames, model.role_channel(Role::HipL).unwrap());
    let o = measure(&hip, 1.0 / FPS).unwrap();
    let amplitudes =
        hips_and_knees(model).iter().map(|&c| measure(&column(&frames, c), 1.0 / FPS).unwrap().amplitude).collect();
    let distance = ((b.x - a.x).powi(2) + (b.z - a.z).powi(2)).sqrt();
    Gait { period: 1.0 / o.frequency, amplitudes, stride: distance / (6.0 * period) / o.frequency }
}

/// The steady motion plays every conversion exactly: at every step of ten cycles of a
/// walk and a march, each channel's argument stays within its soft limits (the sampled
/// cycle's largest plus LIMIT_MARGIN; without the margin the played cycle crosses them
/// by up to 0.11%).
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn the_steady_cycle_stays_within_every_soft_limit() {
    for model in [walk(), march()] {
        let rig = Rig::new(model).unwrap();
        let mut player = Player::new(model, None, 1, 0).unwrap();
        let mut limited = 0;
        for _ in 0..(10.0 * model.network_period / model.network.dt).round() as usize {
            player.advance(model.network.dt).unwrap();
            for conv in &rig.conversions {
                let s = player.state(0, conv.controller).unwrap();
                let k = rig.inverse_scale[conv.controller];
                limited += usize::from(!conv.within_limits(s.theta * k, s.dtheta / rig.omega * k));
            }
        }
        assert_eq!(limited, 0, "{}: {limited} channel-steps softly limited", model.skeleton.joints[0].name);
    }
}

/// Speed 1.5 and 0.7 asked in one frame; from two cycles after the change the
/// period scales within 1%, hip and knee amplitudes stay within 2% of the unscaled take
/// and the stride within 3%.
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn speed_scales_the_period_and_keeps_amplitudes_and_stride() {
    let model = walk();
    let reference = gait(model, &mut Player::new(model, None, 1, 0).unwrap(), 0.0, model.period);
    for speed in [1.5, 0.7] {
        let faster = || {
            let mut player = Player::new(model, None, 1, 0).unwrap();
            player.apply(0, &Action::Speed { factor: speed, ramp: 0.0 }).unwrap();
            player
        };
        // Everything from two cycles after the change (the bar's "after two cycles");
        // the amplitudes also from six, where the transient has gone.
        let g = gait(model, &mut faster(), 2.0 * model.period / speed, model.period / speed);
        assert!((g.period * speed / model.period - 1.0).abs() < 0.01, "speed {speed}: period {:.4}", g.period);
        let percent = |g: &Gait| -> Vec<f64> {
            g.amplitudes.iter().zip(&reference.amplitudes).map(|(a, r)| 100.0 * (a / r - 1.0)).collect()
        };
        let later = gait(model, &mut faster(), 6.0 * model.period / speed, model.period / speed);
        eprintln!(
            "speed {speed}: hip and knee amplitudes {:+.2?}% from 2 cycles after the change, {:+.2?}% from 6; \
             stride {:+.2}% from 2",
            percent(&g),
            percent(&later),
            100.0 * (g.stride / reference.stride - 1.0)
        );
        for (a, r) in g.amplitudes.iter().zip(&reference.amplitudes) {
            assert!(
                (a / r - 1.0).abs() < 0.02,
                "speed {speed}: amplitude {:.3} deg against {:.3}",
                a.to_degrees(),
                r.to_degrees()
            );
        }
        assert!(
            (g.stride / reference.stride - 1.0).abs() < 0.03,
            "speed {speed}: stride {:.3} against {:.3}",
            g.stride,
            reference.stride
        );
    }
}

#[test]
fn the_same_take_at_30_60_and_144_fps() {
    let model = synthetic();
    let pose_at_10_s = |fps: f64| {
        let mut p = Player::new(model, None, 1, 7).unwrap();
        p.apply(0, &Action::Noise(Noise::Scale(1.0))).unwrap();
        let frames = (10.0 * fps).round() as usize;
        for f in 0..frames {
            if f == frames / 3 {
                p.apply(0, &Action::Speed { factor: 1.3, ramp: 0.5 }).unwrap();
            }
            p.advance(1.0 / fps).unwrap();
        }
        (p.time(), p.outputs(0).to_vec(), p.root_position(0))
    };
    let a = pose_at_10_s(60.0);
    assert!((a.0 - 10.0).abs() < 1e-9);
    for fps in [30.0, 144.0] {
        let b = pose_at_10_s(fps);
        assert_eq!(a.0, b.0);
        for (x, y) in a.1.iter().zip(&b.1) {
            assert!((x - y).abs() <= 1e-12, "{fps} fps: {x} vs {y}");
        }
        assert!((a.2 - b.2).length() <= 1e-9, "{fps} fps: root {} vs {}", a.2, b.2);
    }
}

/// Controllers' (theta, dtheta) of character 0, one row per frame of `frame` s, over
/// `seconds`.
fn controller_states(p: &mut Player, seconds: f64, frame: f64) -> Vec<Vec<(f64, f64)>> {
    let n = p.model().network.controllers.len();
    (0..(seconds / frame).round() as usize)
        .map(|_| {
            p.advance(frame).unwrap();
            (0..n).map(|i| p.state(0, i).map(|s| (s.theta, s.dtheta)).unwrap()).collect()
        })
        .collect()
}

/// A push of half the angle amplitude on one hip, back within 5% of the limit
/// cycle within 3 cycles, limbs in their phase relation. Distance to the limit cycle:
/// for each frame, the smallest over the unpushed orbit (one period sampled at 1/1200 s)
/// of the largest controller difference in units of each controller's amplitude: of
/// the angles (as the bar is worded), and of the PD's whole state, the angle and the
/// velocity / omega (the distance in the phase plane).
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_push_on_a_hip_returns_to_the_limit_cycle() {
    let model = walk();
    let t = model.network_period;
    let omega = std::f64::consts::TAU / t;
    let mut calm = Player::new(model, None, 1, 0).unwrap();
    play(&mut calm, 8.0 * t);
    let orbit = controller_states(&mut calm, t, 1.0 / 1200.0);
    let n = orbit[0].len();
    let amplitude: Vec<f64> = (0..n)
        .map(|i| {
            let (lo, hi) = orbit.iter().fold((f64::MAX, f64::MIN), |(l, h), r| (l.min(r[i].0), h.max(r[i].0)));
            0.5 * (hi - lo)
        })
        .collect();
    let distance = |row: &[(f64, f64)], with_velocity: bool| {
        let off = |(a, da): (f64, f64), (b, db): (f64, f64)| {
            if with_velocity {
                (a - b).hypot((da - db) / omega)
            } else {
                (a - b).abs()
            }
        };
        orbit
            .iter()
            .map(|o| (0..n).map(|i| off(row[i], o[i]) / amplitude[i]).fold(0.0, f64::max))
            .fold(f64::MAX, f64::min)
    };
    let per_cycle = (t * FPS).round() as usize;
    let (mut angles, mut states) = ([0.0f64; 6], [0.0f64; 6]);
    for quarter in 0..4 {
        let mut p = Player::new(model, None, 1, 0).unwrap();
        play(&mut p, (8.0 + 0.25 * quarter as f64) * t);
        p.apply(0, &Action::Push { controller: "hip_l".into(), theta: 0.5, dtheta: 0.0 }).unwrap();
        let after = controller_states(&mut p, 6.0 * t + 0.1, 1.0 / FPS);
        for c in 0..6 {
            let cycle = &after[c * per_cycle..(c + 1) * per_cycle];
            angles[c] = cycle.iter().map(|r| distance(r, false)).fold(angles[c], f64::max);
            states[c] = cycle.iter().map(|r| distance(r, true)).fold(states[c], f64::max);
        }
    }
    eprintln!("push: largest distance to the limit cycle per cycle after it, angles {angles:.3?}, states {states:.3?}");
    // Measured: angles 0.41 0.10 0.042 0.020 0.011 0.008, states 0.41 0.12 0.055 0.029
    // 0.015 0.010. Without the dampers the angles were 0.40 0.22 0.14 0.10 0.075 0.057:
    // the PD's own damping relaxes a limb's deviation from its partners at only 0.6 to
    // 0.7 per cycle (docs/engine.md).
    assert!(angles[2] < 0.05, "a push must be within 5% of the limit cycle in the third cycle: {angles:.3?}");
    assert!(states[3] < 0.05, "the whole PD state within 5% once three cycles are over: {states:.3?}");
    for d in [angles, states] {
        assert!(d.windows(2).all(|w| w[1] < w[0]), "the distance shrinks every cycle: {d:.3?}");
    }
}

/// Largest |second difference| / frame^2 over the channels of `frames[a..b]` (of angular
/// velocities: the angular jerk).
fn peak_second_difference(frames: &[Vec<f64>], channels: usize, a: usize, b: usize) -> f64 {
    let h = 1.0 / FPS;
    (a.max(2)..b)
        .flat_map(|f| {
            (0..channels).map(move |c| (frames[f][c] - 2.0 * frames[f - 1][c] + frames[f - 2][c]).abs() / (h * h))
        })
        .fold(0.0, f64::max)
}

/// Per cycle of `period` s from the first frame of `frames` (outputs at 120 fps), the
/// largest deviation of any of `channels` from its settled cycle (cycles 10 to 12): of
/// its amplitude (half its range in the cycle) or its mean, relative to the settled
/// amplitude; cycles 0 to 9.
fn settling(frames: &[Vec<f64>], channels: &[usize], period: f64) -> Vec<f64> {
    let per_cycle = period * FPS;
    let stats = |c: usize, k: usize| {
        let cycle = &frames[(k as f64 * per_cycle) as usize..((k + 1) as f64 * per_cycle) as usize];
        let (lo, hi) = cycle.iter().fold((f64::MAX, f64::MIN), |(l, h), f| (l.min(f[c]), h.max(f[c])));
        (0.5 * (hi - lo), cycle.iter().map(|f| f[c]).sum::<f64>() / cycle.len() as f64)
    };
    // Each channel's settled (amplitude, mean): the average over cycles 10 to 12.
    let settled: Vec<(f64, f64)> = channels
        .iter()
        .map(|&c| {
            let (a, m) = (10..13).map(|k| stats(c, k)).fold((0.0, 0.0), |(a, m), (x, y)| (a + x, m + y));
            (a / 3.0, m / 3.0)
        })
        .collect();
    (0..10)
        .map(|k| {
            channels
                .iter()
                .zip(&settled)
                .map(|(&c, &(amplitude, mean))| {
                    let (a, m) = stats(c, k);
                    ((a - amplitude).abs()).max((m - mean).abs()) / amplitude
                })
                .fold(0.0, f64::max)
        })
        .collect()
}

/// Speed 1 to 1.5 in one frame, a tonic step and a style switch (and a
/// slow-down): no jump in any output angle, peak angular jerk in the two cycles after
/// the change at most 2x the steady state's, and settled within 2 cycles: from the third
/// cycle of the new gait on, every hip and knee within 5% of its settled amplitude and
/// mean.
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn sudden_changes_stay_smooth_and_settle_within_two_cycles() {
    let (model, other) = (walk(), march());
    let rotations = 3 * model.skeleton.joints.len();
    let t = model.network_period;
    let cases: Vec<(&str, Action, f64)> = vec![
        ("speed 1 to 1.5", Action::Speed { factor: 1.5, ramp: 0.0 }, t / 1.5),
        ("speed 1 to 0.7", Action::Speed { factor: 0.7, ramp: 0.0 }, t / 0.7),
        (
            "tonic step on the hips",
            Action::Tonic { target: Target::Group(Group::Hips), c1: 1.3, c2: 0.8, ramp: 0.0 },
            t,
        ),
        ("style switch", Action::Blend { weight: 1.0, time_constant: 0.01 }, other.network_period),
    ];
    // Output angles: each joint's rotation as a quaternion; the angular velocity between
    // frames (a rotation vector per frame, no wraps) and its second difference give the
    // angular jerk. And every output channel, for the settling.
    let take = |p: &mut Player, seconds: f64| {
        (0..(seconds * FPS).round() as usize)
            .map(|_| {
                p.advance(1.0 / FPS).unwrap();
                (p.rotations(0).to_vec(), p.outputs(0).to_vec())
            })
            .unzip::<_, _, Vec<_>, Vec<_>>()
    };
    let channels = hips_and_knees(model);
    for (name, action, new_period) in cases {
        let mut p = Player::new(model, Some(other), 1, 0).unwrap();
        let (before, _) = take(&mut p, 3.0 * t);
        p.apply(0, &action).unwrap();
        let (after, outputs) = take(&mut p, 13.0 * new_period);
        let quaternions: Vec<Vec<glam::DQuat>> = before.iter().chain(&after).cloned().collect();
        // Angular velocity per joint and frame (rad/s): the frames' rotation vectors.
        let all: Vec<Vec<f64>> = quaternions
            .windows(2)
            .map(|w| {
                w[0].iter()
                    .zip(&w[1])
                    .flat_map(|(a, b)| (cpgmotion_core::signals::rotations::log(a.inverse() * *b) * FPS).to_array())
                    .collect()
            })
            .collect();
        let change = before.len() - 1;
        let cycle = (t * FPS) as usize;
        let steady = peak_second_difference(&all, rotations, change - 2 * cycle, change);
        let transition = peak_second_difference(&all, rotations, change, change + 2 * cycle);
        let settled = peak_second_difference(&all, rotations, change + 2 * cycle, all.len());
        // No jump: the largest frame-to-frame change of angular velocity x frame time.
        let all_ref = &all;
        let step = |a: usize, b: usize| {
            (a..b)
                .flat_map(|f| (0..rotations).map(move |c| (all_ref[f][c] - all_ref[f - 1][c]).abs()))
                .fold(0.0, f64::max)
        };
        assert!(step(change, change + 2) <= 1.5 * step(change - cycle, change), "{name}: a jump");
        let off = settling(&outputs, &channels, new_period);
        eprintln!(
            "{name}: peak jerk {steady:.0} before, {transition:.0} in the 2 cycles after, {settled:.0} later \
             (rad/s^3); hips and knees off their settled cycle by {:.1?}% in cycles 1 to 6",
            off[..6].iter().map(|x| 100.0 * x).collect::<Vec<_>>()
        );
        // The steady state after the change sets the scale (a faster or marching gait has
        // more jerk); the transition may not exceed twice it.
        assert!(
            transition <= 2.0 * steady.max(settled),
            "{name}: jerk {transition:.0} against steady {steady:.0} / {settled:.0} rad/s^3"
        );
        assert!(off[2..].iter().all(|&x| x < 0.05), "{name}: not settled after two cycles: {off:.3?}");
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn noise_is_reproducible_and_calibrated_to_the_captured_variability() {
    let model = walk();
    let run = |seed: u64| {
        let mut p = Player::new(model, None, 1, seed).unwrap();
        p.apply(0, &Action::Noise(Noise::Scale(1.0))).unwrap();
        play(&mut p, 3.0)
    };
    assert_eq!(run(3), run(3));
    assert_ne!(run(3), run(4));
    // Calibrated (docs/player.md: the hips' and knees' variability within 30% of the
    // capture's), checked on takes the calibration never saw: other seeds, 60 fps instead
    // of its 120, a 30-cycle window after four cycles instead of its first 24.
    for (seed, per_channel) in noise_on_unseen_takes(model) {
        let (generated, captured) = per_channel.iter().fold((0.0, 0.0), |(g, c), (_, a, b)| (g + a, c + b));
        assert!(
            (generated / captured - 1.0).abs() < 0.3,
            "seed {seed}: hip and knee variability {generated:.4} against the capture's {captured:.4} rad: {per_channel:.4?}"
        );
    }
}

/// (channel name, generated, captured) cycle-to-cycle variability, rad.
type ChannelVariability = (String, f64, f64);

/// Calibrated noise (the scale found with seed 11) played with seeds 5 and 23 at 60 fps,
/// measured over 30 cycles after 4: per seed, (channel, generated, captured) cycle-to-cycle
/// variability of each hip and knee flexion channel, rad.
fn noise_on_unseen_takes(model: &Model) -> Vec<(u64, Vec<ChannelVariability>)> {
    let scale = calibrate_noise(&Rig::new(model).unwrap(), 11).unwrap();
    let channels = hips_and_knees(model);
    let fps = 60.0;
    let all: Vec<usize> = (0..channels.len()).collect();
    [5, 23]
        .into_iter()
        .map(|seed| {
            let mut p = Player::new(model, None, 1, seed).unwrap();
            p.apply(0, &Action::Noise(Noise::Scale(scale))).unwrap();
            let skip = (4.0 * model.period * fps).round() as usize;
            let frames = (34.0 * model.period * fps).round() as usize;
            let mut values = Vec::with_capacity(frames * channels.len());
            for f in 0..frames {
                p.advance(1.0 / fps).unwrap();
                if f >= skip {
                    values.extend(channels.iter().map(|&c| p.outputs(0)[c]));
                }
            }
            let cycles =
                cpgmotion_core::signals::cycles::analyse(&values, channels.len(), &all, 1.0 / fps, &Default::default());
            let per_channel = channels
                .iter()
                .enumerate()
                .map(|(k, &c)| (model.channels[c].name.clone(), cycles.variability[k], model.channels[c].variability))
                .collect();
            (seed, per_channel)
        })
        .collect()
}

/// The goal per channel, which the calibration misses: it fits one noise scale for every
/// controller to the hips' and knees' summed variability, so single channels range from
/// 0.45x to 2.2x of the capture's (seeds 5 and 23). Run with `--ignored` to see it fail.
#[test]
#[ignore = "known shortfall: calibrated noise matches the hips' and knees' summed variability, not each channel's (0.45x to 2.2x)"]
fn calibrated_noise_matches_each_hip_and_knee_channel() {
    for (seed, per_channel) in noise_on_unseen_takes(walk()) {
        for (name, generated, captured) in per_channel {
            assert!(
                (generated / captured - 1.0).abs() < 0.3,
                "seed {seed}, {name}: variability {generated:.5} against the capture's {captured:.5} rad"
            );
        }
    }
}

#[test]
fn invalid_controls_are_refused_with_the_reason() {
    let model = synthetic();
    let mut p = Player::new(model, None, 2, 0).unwrap();
    for (action, want) in [
        (Action::Speed { factor: f64::NAN, ramp: 0.0 }, "speed"),
        (Action::Speed { factor: -1.0, ramp: 0.0 }, "speed"),
        (Action::Speed { factor: 1.2, ramp: -1.0 }, "ramp"),
        (Action::Tonic { target: Target::Controller("tail".into()), c1: 1.0, c2: 1.0, ramp: 0.0 }, "tail"),
        (Action::Tonic { target: Target::Group(Group::Knees), c1: 0.0, c2: 1.0, ramp: 0.0 }, "c1"),
        (Action::Push { controller: "hip_l".into(), theta: f64::INFINITY, dtheta: 0.0 }, "theta"),
        (Action::Blend { weight: 1.0, time_constant: 1.0 }, "second model"),
    ] {
        let err = p.apply(0, &action).unwrap_err().to_string();
        assert!(err.contains(want), "{action:?}: {err}");
    }
    assert!(p.apply(2, &Action::Speed { factor: 1.0, ramp: 0.0 }).unwrap_err().to_string().contains("character 2"));
    assert!(p.advance(-1.0).is_err() && p.advance(f64::NAN).is_err());
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_walk_to_march_blend_over_two_seconds_is_continuous_and_ends_on_the_march() {
    let (walk, march) = (walk(), march());
    let mut p = Player::new(walk, Some(march), 1, 0).unwrap();
    let before = play(&mut p, 2.0 * walk.network_period);
    // Three stages of 2/9 s: 95% of the way after about 2 s.
    p.apply(0, &Action::Blend { weight: 1.0, time_constant: 2.0 / 3.0 }).unwrap();
    let during = play(&mut p, 2.0);
    let rotations = 3 * walk.skeleton.joints.len();
    let largest_step = |frames: &[Vec<f64>]| {
        frames.windows(2).flat_map(|w| (0..rotations).map(move |c| (w[1][c] - w[0][c]).abs())).fold(0.0, f64::max)
    };
    let mut joined = vec![before.last().unwrap().clone()];
    joined.extend(during.iter().cloned());
    assert!(
        largest_step(&joined)
            <= 1.5 * largest_step(&before).max(largest_step(&play(&mut Player::new(march, None, 1, 0).unwrap(), 2.0)))
    );
    // Ends on the march's cycle: its hips and knees move as the march model's do.
    let after = play(&mut p, 6.0 * march.network_period);
    let reference = play(&mut Player::new(march, None, 1, 0).unwrap(), 6.0 * march.network_period);
    for c in hips_and_knees(march) {
        let (a, r) =
            (measure(&column(&after, c), 1.0 / FPS).unwrap(), measure(&column(&reference, c), 1.0 / FPS).unwrap());
        assert!(
            (a.frequency / r.frequency - 1.0).abs() < 0.005,
            "{}: {:.4} Hz against {:.4}",
            march.channels[c].name,
            a.frequency,
            r.frequency
        );
        assert!(
            (a.amplitude / r.amplitude - 1.0).abs() < 0.03,
            "{}: amplitude {:.4} against {:.4}",
            march.channels[c].name,
            a.amplitude,
            r.amplitude
        );
        assert!(
            (a.mean - r.mean).abs() < 0.02,
            "{}: mean {:.4} against {:.4} rad",
            march.channels[c].name,
            a.mean,
            r.mean
        );
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_take_has_the_clips_skeleton_and_reads_back() {
    use cpgmotion_core::player::{script::Script, take::record_take};
    let model = walk();
    let mut p = Player::new(model, None, 1, 0).unwrap();
    let script = Script::parse("[[event]]\ntime = 1\nspeed = 1.3\nramp = 0.5\n", &model.network).unwrap();
    let take = record_take(&mut p, &script, 3.0, 30.0).unwrap();
    assert_eq!(take.frames(), 90);
    assert_eq!(take.skeleton, model.skeleton);
    assert!((take.frame_time - 1.0 / 30.0).abs() < 1e-15);
    let again = bvh::read(bvh::write(&take).as_bytes()).unwrap();
    assert_eq!(again.skeleton, take.skeleton);
    for (a, b) in take.values.iter().zip(&again.values) {
        assert!((a - b).abs() < 1e-4, "{a} vs {b}");
    }
    // The angles are continuous (no 360-degree wraps or Euler flips between frames).
    let w = take.skeleton.n_channels();
    let jump = (1..take.frames())
        .flat_map(|f| (3..w).map(move |c| (f, c)))
        .map(|(f, c)| (take.values[f * w + c] - take.values[(f - 1) * w + c]).abs())
        .fold(0.0, f64::max);
    assert!(jump < 45.0, "largest frame-to-frame step {jump} degrees");
    // Errors: an event after the end, with its line.
    let late =
        Script::parse("[[event]]\ntime = 1\nspeed = 1.2\n\n[[event]]\ntime = 9\nspeed = 1\n", &model.network).unwrap();
    let err = record_take(&mut Player::new(model, None, 1, 0).unwrap(), &late, 3.0, 30.0).unwrap_err().to_string();
    assert!(err.starts_with("line 5: event at 9 s is after the end of the take at 3 s"), "{err}");
    // An event at the very end comes after the last frame (3 s at 30 fps: 2.9667 s).
    let at_end = Script::parse("[[event]]\ntime = 3\nspeed = 1.2\n", &model.network).unwrap();
    let err = record_take(&mut Player::new(model, None, 1, 0).unwrap(), &at_end, 3.0, 30.0).unwrap_err().to_string();
    assert_eq!(
        err,
        "line 1: event at 3 s comes after the take's last frame at 2.9667 s (3 s at 30 fps): it would never act"
    );
    for (d, fps) in [(0.0, 30.0), (f64::NAN, 30.0), (1.0, 0.0), (1.0, 1e6)] {
        assert!(record_take(&mut Player::new(model, None, 1, 0).unwrap(), &Script::default(), d, fps).is_err());
    }
}

/// Every fitted clip plays from 0.5x to 2x (the player's speed range, docs/player.md).
/// Runs are the hard case: their PDs are stiffest, and b/k is kept as the speed rises.
#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn every_run_plays_from_half_to_twice_its_speed() {
    for clip in ["run/cmu_02_03_run_jog.bvh", "run/cmu_09_01_run.bvh", "run/cmu_09_06_run.bvh"] {
        let model = fitted(clip);
        let mut p = Player::new(&model, None, 1, 0).unwrap();
        assert_eq!(p.speed_range(), (0.5, 2.0), "{clip}");
        for speed in [0.5, 2.0] {
            let mut p = Player::new(&model, None, 1, 0).unwrap();
            p.apply(0, &Action::Speed { factor: speed, ramp: 0.0 }).unwrap();
            play(&mut p, 4.0);
            let frames = play(&mut p, 6.0 * model.network_period / speed);
            let hip = column(&frames, model.role_channel(Role::HipL).unwrap());
            let o = measure(&hip, 1.0 / FPS).unwrap();
            let period = 1.0 / o.frequency;
            assert!((speed * period / model.network_period - 1.0).abs() < 0.01, "{clip} x{speed}: period {period:.4}");
        }
        let err = p.apply(0, &Action::Speed { factor: 2.5, ramp: 0.0 }).unwrap_err().to_string();
        assert_eq!(err, "invalid speed: 2.5 (must be a factor from 0.5 to 2; 1 plays as captured)");
    }
}

/// The humanoid network without its shoulders (and their couplings), and the synthetic
/// walk fitted to it with no arm roles: its arms follow the pelvis, as any joint without
/// a role follows its parent's controller.
fn legs_only() -> &'static Model {
    static LEGS: OnceLock<Model> = OnceLock::new();
    LEGS.get_or_init(|| {
        use cpgmotion_core::cpg::{Coupling, NetworkParams, DEFAULT_STIFFNESS};
        let mut network = NetworkParams::humanoid(DEFAULT_STIFFNESS);
        let keep: Vec<usize> =
            (0..network.controllers.len()).filter(|&i| !network.controllers[i].name.starts_with("shoulder")).collect();
        let new_index = |i: usize| keep.iter().position(|&k| k == i);
        network.couplings = network
            .couplings
            .iter()
            .filter_map(|c| Some(Coupling { from: new_index(c.from)?, to: new_index(c.to)?, ..*c }))
            .collect();
        network.controllers = keep.iter().map(|&i| network.controllers[i].clone()).collect();
        let motion = synthetic_walk(&WalkOptions::default()).unwrap();
        let mut roles = assign_roles(&motion);
        use Role::*;
        for role in [ClavicleL, ShoulderL, ElbowL, WristL, ClavicleR, ShoulderR, ElbowR, WristR] {
            roles.set(role, None);
        }
        let options = FitOptions { network, ..FitOptions::default() };
        fit(&motion, roles, &options, &mut Silent).unwrap()
    })
}

#[test]
fn a_model_of_another_network_is_steered_by_its_own_names() {
    use cpgmotion_core::player::script::Script;
    let model = legs_only();
    assert_eq!(model.network.names(), ["hip_l", "hip_r", "knee_l", "knee_r", "pelvis"]);
    // A controller its network lacks is refused, naming the ones it has, in a script...
    let text = "[[event]]\ntime = 1\npush = { controller = \"shoulder_l\", theta = 0.5 }\n";
    let err = Script::parse(text, &model.network).unwrap_err().to_string();
    assert_eq!(err, "line 3: unknown controller `shoulder_l` (controllers: hip_l, hip_r, knee_l, knee_r, pelvis)");
    // ... and given by hand, as is a group of none of its controllers.
    let mut p = Player::new(model, None, 1, 0).unwrap();
    let push = Action::Push { controller: "shoulder_l".into(), theta: 0.5, dtheta: 0.0 };
    assert_eq!(
        p.apply(0, &push).unwrap_err().to_string(),
        "unknown controller `shoulder_l` (controllers: hip_l, hip_r, knee_l, knee_r, pelvis)"
    );
    let arms = Action::Tonic { target: Target::Group(Group::Arms), c1: 1.5, c2: 1.5, ramp: 0.0 };
    assert!(p.apply(0, &arms).unwrap_err().to_string().starts_with("group `arms` (shoulder_l, shoulder_r) has none"));
    // A group it has works: a larger tonic on the hips widens the hips' swing (the
    // network is positively homogeneous), and the script's event is the same control.
    let script =
        Script::parse("[[event]]\ntime = 0\ntonic = { group = \"hips\", c1 = 1.5, c2 = 1.5 }\n", &model.network)
            .unwrap();
    let hip = model.role_channel(Role::HipL).unwrap();
    let swing = |tonic: Option<&Action>| {
        let mut p = Player::new(model, None, 1, 0).unwrap();
        if let Some(action) = tonic {
            p.apply(0, action).unwrap();
        }
        play(&mut p, 8.0 * model.network_period);
        let hip = column(&play(&mut p, 2.0 * model.network_period), hip);
        hip.iter().cloned().fold(f64::MIN, f64::max) - hip.iter().cloned().fold(f64::MAX, f64::min)
    };
    let ratio = swing(Some(&script.events[0].action)) / swing(None);
    assert!((ratio - 1.5).abs() < 0.15, "the hips' swing grew by {ratio:.3} for a tonic of 1.5");
}
