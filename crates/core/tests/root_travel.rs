//! Travel carried below the root: every walk and run rewritten with a static root joint
//! above the hips (the hips' own position channels carrying the travel), and again with
//! position channels on every joint holding their offsets, inspects, fits and plays as
//! the capture did; a clip captured in place plays in place, with the warning.

mod support;

use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::mocap::{bvh, kinematics, Axis, Channel, Joint, Motion, Skeleton};
use cpgmotion_core::model::Model;
use cpgmotion_core::player::script::Script;
use cpgmotion_core::player::take::record_take;
use cpgmotion_core::player::Player;
use cpgmotion_core::signals::inspect::{analyse_motion, inspect, Analysis};
use std::path::Path;

const POSITIONS: [Channel; 3] = [Channel::Position(Axis::X), Channel::Position(Axis::Y), Channel::Position(Axis::Z)];

/// `m` below a new root `Reference` whose six channels are zero in every frame; with
/// `every_joint`, every joint without position channels gets them first, holding its
/// offset.
fn below_a_static_root(m: &Motion, every_joint: bool) -> Motion {
    let rotations = [Axis::Z, Axis::Y, Axis::X].map(Channel::Rotation);
    let mut joints = vec![Joint {
        name: "Reference".into(),
        parent: None,
        offset: [0.0; 3],
        channels: [POSITIONS, rotations].concat(),
        end_site: None,
    }];
    let mut added = Vec::new();
    for j in &m.skeleton.joints {
        let mut j = j.clone();
        j.parent = Some(j.parent.map_or(0, |p| p + 1));
        let add = every_joint && !j.channels.iter().any(|c| matches!(c, Channel::Position(_)));
        if add {
            j.channels = [&POSITIONS[..], &j.channels].concat();
        }
        added.push(add.then_some(j.offset));
        joints.push(j);
    }
    let skeleton = Skeleton { joints };
    let starts = m.skeleton.channel_starts();
    let mut values = Vec::with_capacity(m.frames() * skeleton.n_channels());
    for f in 0..m.frames() {
        let row = m.frame(f);
        values.extend([0.0; 6]);
        for (j, joint) in m.skeleton.joints.iter().enumerate() {
            if let Some(offset) = added[j] {
                values.extend(offset);
            }
            values.extend(&row[starts[j]..starts[j] + joint.channels.len()]);
        }
    }
    Motion::new(skeleton, m.frame_time, values).unwrap()
}

/// `m` with its root's horizontal position held at the first frame's: the capture on a
/// treadmill.
fn in_place(m: &Motion) -> Motion {
    let mut out = m.clone();
    let width = m.skeleton.n_channels();
    for (k, c) in m.skeleton.joints[0].channels.iter().enumerate() {
        if matches!(c, Channel::Position(Axis::X | Axis::Z)) {
            for f in 1..m.frames() {
                out.values[f * width + k] = m.values[k];
            }
        }
    }
    out
}

/// Written as BVH into `dir` and read back, as a user's file would be.
fn through_a_file(m: &Motion, dir: &Path, name: &str) -> Motion {
    let path = dir.join(name);
    std::fs::write(&path, bvh::write(m)).unwrap();
    bvh::read(&std::fs::read(&path).unwrap()).unwrap()
}

/// Index of the channel `name` in an analysis.
fn channel(a: &Analysis, name: &str) -> usize {
    a.channel_names.iter().position(|c| c == name).unwrap()
}

/// (mean forward speed, vertical bob amplitude: half the range of the height) over the
/// mean cycle of the root signals, from the core's analysis of `m`.
fn travel_and_bob(m: &Motion) -> (f64, f64) {
    let a = analyse_motion(m).unwrap();
    assert!(a.cycles.cyclic, "{}", a.cycles.reason);
    let width = a.channel_names.len();
    let column = |c: usize| a.cycles.mean_cycle.iter().skip(c).step_by(width).copied().collect::<Vec<f64>>();
    let speed = column(channel(&a, "root.forward_speed"));
    let height = column(channel(&a, "root.height"));
    let (lo, hi) = height.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| (l.min(x), h.max(x)));
    (speed.iter().sum::<f64>() / speed.len() as f64, 0.5 * (hi - lo))
}

/// The fit report's RMS errors of the hips' and knees' flexion channels, degrees.
fn hip_and_knee_errors(model: &Model) -> Vec<f64> {
    [Role::HipL, Role::HipR, Role::KneeL, Role::KneeR]
        .iter()
        .map(|&r| model.report.channels[model.role_channel(r).unwrap()].rms_error)
        .collect()
}

/// A take of `model` with no controls: eight of its cycles at 120 fps.
fn take(model: &Model) -> Motion {
    let mut player = Player::new(model, None, 1, 0).unwrap();
    record_take(&mut player, &Script::parse("", &model.network).unwrap(), 8.0 * model.period, 120.0).unwrap()
}

fn column_of(m: &Motion, j: usize, k: usize) -> Vec<f64> {
    let start = m.skeleton.channel_starts()[j] + k;
    (0..m.frames()).map(|f| m.frame(f)[start]).collect()
}

/// One clip: the original's figures against both rewrites'. Returns lines to print.
fn check_clip(path: &Path, dir: &Path) -> Vec<String> {
    let clip = path.file_name().unwrap().to_string_lossy().to_string();
    let original = bvh::read(&std::fs::read(path).unwrap()).unwrap();
    let hips = original.skeleton.joints[0].name.clone();
    let reference = fit(&original, assign_roles(&original), &FitOptions::default(), &mut Silent).unwrap();
    let (speed, bob) = travel_and_bob(&original);
    let errors = hip_and_knee_errors(&reference);
    assert_eq!(reference.travel_joint, 0, "{clip}");
    // The CMU skeleton's own take: its root carries the travel, and it is the bar (its
    // motion bits are fixed; against the capture's mean cycle it is off by the fit's own
    // error, printed).
    let (cmu_speed, cmu_bob) = travel_and_bob(&take(&reference));
    let mut lines = vec![format!(
        "{clip}: the CMU skeleton's take against the capture: speed {:+.3}%, bob {:+.3}%",
        100.0 * (cmu_speed / speed - 1.0),
        100.0 * (cmu_bob / bob - 1.0)
    )];
    for every_joint in [false, true] {
        let variant = if every_joint { "positions on every joint" } else { "static root" };
        let name = format!("{variant}, {clip}");
        let m = through_a_file(&below_a_static_root(&original, every_joint), dir, &format!("{every_joint}_{clip}"));
        // The rewrite's travel, height and sway are found in the hips: the capture's own.
        let (found_speed, found_bob) = travel_and_bob(&m);
        assert!((found_speed / speed - 1.0).abs() < 1e-9 && (found_bob / bob - 1.0).abs() < 1e-9, "{name}");
        let report = inspect(&m).unwrap();
        assert_eq!(report.travel_joint, hips, "{name}");
        assert!(!report.in_place, "{name}");
        let model = fit(&m, assign_roles(&m), &FitOptions::default(), &mut Silent).unwrap();
        assert_eq!(model.skeleton.joints[model.travel_joint].name, hips, "{name}");
        let model = Model::from_json(&model.to_json()).unwrap();
        let take = take(&model);
        // The travel stays in the hips: the static root's channels are zero in every frame,
        // every other joint's positions are the offsets they held.
        for (j, joint) in take.skeleton.joints.iter().enumerate() {
            for (k, c) in joint.channels.iter().enumerate() {
                let values = column_of(&take, j, k);
                match c {
                    _ if j == 0 => assert!(values.iter().all(|&v| v == 0.0), "{name}: {}", joint.name),
                    Channel::Position(a) if j != model.travel_joint => {
                        assert!(values.iter().all(|&v| v == joint.offset[a.index()]), "{name}: {}", joint.name)
                    }
                    _ => {}
                }
            }
        }
        let (take_speed, take_bob) = travel_and_bob(&take);
        let (speed_off, bob_off) = (take_speed / cmu_speed - 1.0, take_bob / cmu_bob - 1.0);
        assert!(speed_off.abs() < 0.01, "{name}: forward speed {take_speed:.3} against {cmu_speed:.3}");
        assert!(bob_off.abs() < 0.05, "{name}: bob {take_bob:.4} against {cmu_bob:.4}");
        // The hips travel in the world too (forward kinematics of the take).
        let (a, b) =
            (kinematics::world_positions(&take, 0)[1], kinematics::world_positions(&take, take.frames() - 1)[1]);
        let distance = (b[0] - a[0]).hypot(b[2] - a[2]);
        assert!(
            distance > 0.5 * speed * take.frames() as f64 * take.frame_time,
            "{name}: the hips moved {distance:.2}"
        );
        let got = hip_and_knee_errors(&model);
        let worst = got.iter().zip(&errors).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        assert!(worst < 0.05, "{name}: hip and knee errors {got:.3?} against {errors:.3?} deg");
        lines.push(format!(
            "{name}: speed {:+.4}%, bob {:+.4}% from the CMU take's, hip and knee errors differ by {worst:.4} deg",
            100.0 * speed_off,
            100.0 * bob_off
        ));
    }
    lines
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn travel_below_a_static_root_plays_as_the_capture_did() {
    let mocap = support::mocap_dir();
    let clips: Vec<_> = ["walk", "run"].iter().flat_map(|d| support::bvh_files(&mocap.join(d))).collect();
    assert!(clips.len() >= 8, "{} clips", clips.len());
    let dir = tempfile_dir("static_root");
    let workers = std::thread::available_parallelism().map_or(1, |n| n.get()).min(clips.len());
    let next = std::sync::atomic::AtomicUsize::new(0);
    let lines: Vec<String> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..workers)
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let i = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        let Some(clip) = clips.get(i) else { return out };
                        out.extend(check_clip(clip, &dir));
                    }
                })
            })
            .collect();
        handles.into_iter().flat_map(|h| h.join().unwrap()).collect()
    });
    std::fs::remove_dir_all(&dir).unwrap();
    for line in lines {
        println!("{line}");
    }
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_clip_captured_in_place_plays_in_place_with_the_warning() {
    let mocap = support::mocap_dir();
    let walk = bvh::read(&std::fs::read(mocap.join("walk/cmu_05_01_walk.bvh")).unwrap()).unwrap();
    assert!(!inspect(&walk).unwrap().in_place);
    let treadmill = in_place(&walk);
    let report = inspect(&treadmill).unwrap();
    assert!(report.in_place && report.cyclic, "{report:?}");
    assert_eq!(report.travel_joint, walk.skeleton.joints[0].name);
    let model = fit(&treadmill, assign_roles(&treadmill), &FitOptions::default(), &mut Silent).unwrap();
    let take = take(&model);
    let (a, b) = (kinematics::world_positions(&take, 0)[0], kinematics::world_positions(&take, take.frames() - 1)[0]);
    let (speed, _) = travel_and_bob(&walk);
    let distance = (b[0] - a[0]).hypot(b[2] - a[2]);
    // Against the walk's own travel over the take's time.
    let walked = speed * take.frames() as f64 * take.frame_time;
    assert!(distance < 1e-3 * walked, "the take moved {distance:.4} (the walk {walked:.1})");
}

/// A fresh folder under the build's temporary directory.
fn tempfile_dir(name: &str) -> std::path::PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("{name}_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// A model's travel joint and held positions survive its file; a file from before them
/// (version 3) travels in the root; a travel joint that is not a joint is refused.
#[test]
fn the_travel_joint_is_kept_in_the_model_file() {
    let walk =
        below_a_static_root(&cpgmotion_core::mocap::synthetic_walk::synthetic_walk(&Default::default()).unwrap(), true);
    let model = fit(&walk, assign_roles(&walk), &FitOptions::default(), &mut Silent).unwrap();
    assert_eq!(model.travel_joint, 1);
    assert_eq!(model.held_translations[2], Some(walk.skeleton.joints[2].offset));
    let text = model.to_json();
    assert_eq!(Model::from_json(&text).unwrap(), model);
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert_eq!(v["root"]["joint"], walk.skeleton.joints[1].name.as_str());
    v["root"]["joint"] = "Nowhere".into();
    let err = Model::from_json(&v.to_string()).unwrap_err().to_string();
    assert_eq!(err, "invalid model: root.joint: no joint `Nowhere`");
    let refused = |edit: &dyn Fn(&mut serde_json::Value)| {
        let mut w: serde_json::Value = serde_json::from_str(&text).unwrap();
        edit(&mut w);
        Model::from_json(&w.to_string()).unwrap_err().to_string()
    };
    let hips = walk.skeleton.joints[1].name.clone();
    assert_eq!(
        refused(&|w| w["held_positions"][hips.as_str()] = serde_json::json!([0.0, 1.0, 0.0])),
        format!("invalid model: held_positions ({hips}): the travel joint's position is played, not held")
    );
    assert_eq!(
        refused(&|w| w["held_positions"]["Reference"] = serde_json::json!([0.0, 1e300, 0.0])),
        "invalid model: held_positions (Reference): 1e300 is not a finite number within +/-1e6"
    );
    v["version"] = 3.into();
    v["root"].as_object_mut().unwrap().remove("joint");
    v.as_object_mut().unwrap().remove("held_positions");
    let older = Model::from_json(&v.to_string()).unwrap();
    assert_eq!(older.travel_joint, 0);
    assert!(older.held_translations.iter().all(Option::is_none));
}

/// A joint's position channel that wiggles (by a millimetre-sized amount, as some
/// exports write them) is held at its mean in a take; one that holds still keeps its
/// value, even where it differs from the joint's offset.
#[test]
fn other_position_channels_hold_what_they_held() {
    let mut walk =
        below_a_static_root(&cpgmotion_core::mocap::synthetic_walk::synthetic_walk(&Default::default()).unwrap(), true);
    let width = walk.skeleton.n_channels();
    let starts = walk.skeleton.channel_starts();
    let (wiggling, shifted) = (3, 4);
    for f in 0..walk.frames() {
        walk.values[f * width + starts[wiggling]] += 0.05 * (0.37 * f as f64).sin();
        walk.values[f * width + starts[shifted] + 1] = 1.25;
    }
    let mean =
        (0..walk.frames()).map(|f| walk.values[f * width + starts[wiggling]]).sum::<f64>() / walk.frames() as f64;
    let model = fit(&walk, assign_roles(&walk), &FitOptions::default(), &mut Silent).unwrap();
    assert_eq!(model.travel_joint, 1, "the wiggle below the hips carries no travel");
    let take = take(&model);
    let x = column_of(&take, wiggling, 0);
    assert!(x.iter().all(|&v| (v - mean).abs() < 1e-12), "{} against the mean {mean}", x[0]);
    assert!(column_of(&take, shifted, 1).iter().all(|&v| v == 1.25));
    assert_ne!(walk.skeleton.joints[shifted].offset[1], 1.25);
}
