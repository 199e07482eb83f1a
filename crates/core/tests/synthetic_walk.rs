//! The embedded demo walk (`mocap::synthetic_walk`): a cyclic clip of the requested
//! period, on a skeleton whose roles are found, with the feet on the ground and planted,
//! deterministic per seed, refused options named, and a BVH round trip.

use cpgmotion_core::error::Error;
use cpgmotion_core::mocap::kinematics;
use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::mocap::synthetic_walk::{synthetic_walk, WalkOptions};
use cpgmotion_core::mocap::{bvh, world_positions, Motion};
use cpgmotion_core::signals::inspect::inspect;
use glam::{DQuat, DVec3};

fn walk(options: WalkOptions) -> Motion {
    synthetic_walk(&options).expect("valid options")
}

fn joint(m: &Motion, name: &str) -> usize {
    m.skeleton.index_of(name).unwrap_or_else(|| panic!("no joint {name}"))
}

/// World position and rotation of every joint in frame `f`.
fn world_transforms(m: &Motion, f: usize) -> Vec<(DVec3, DQuat)> {
    kinematics::world_transforms(&m.skeleton, &m.skeleton.channel_starts(), m.frame(f))
}

/// The sole of each foot in frame `f`, world positions: the heel (8 cm below the ankle,
/// 5 cm behind it), the ball (2.5 cm below the toe joint) and the tip of the toes (under
/// the toes' End Site), in the frames of the foot and toe joints.
fn soles(m: &Motion, f: usize) -> [[DVec3; 3]; 2] {
    let world = world_transforms(m, f);
    ["Left", "Right"].map(|side| {
        let (ankle, foot) = world[joint(m, &format!("{side}Foot"))];
        let (toe, toes) = world[joint(m, &format!("{side}ToeBase"))];
        [
            ankle + foot * DVec3::new(0.0, -0.08, -0.05),
            toe + toes * DVec3::new(0.0, -0.025, 0.0),
            toe + toes * DVec3::new(0.0, -0.02, 0.055),
        ]
    })
}

fn lowest(points: &[DVec3]) -> f64 {
    points.iter().map(|p| p.y).fold(f64::INFINITY, f64::min)
}

// ---------------------------------------------------------------------------------------
// The clip as the analysis sees it

#[test]
fn inspect_finds_a_cyclic_clip_of_the_requested_period() {
    for (period, seed) in [(0.9, 1), (1.1, 1), (1.1, 7), (1.4, 3)] {
        let m = walk(WalkOptions { period, seed, ..WalkOptions::default() });
        let i = inspect(&m).unwrap();
        println!("period {period} seed {seed}: {i:?}");
        assert!(i.cyclic, "period {period}: {}", i.reason);
        assert!(!i.dropped_t_pose, "period {period}: the clip has no T-pose");
        assert!((i.period / period - 1.0).abs() < 0.01, "period {period}: measured {}", i.period);
        assert!(i.cycles >= 4, "period {period}: {} cycles", i.cycles);
        assert!(i.periodicity > 0.9, "period {period}: periodicity {}", i.periodicity);
    }
}

#[test]
fn the_defaults_give_six_cycles_of_1_1_s_at_120_fps() {
    let m = walk(WalkOptions::default());
    assert_eq!(m.frames(), 792);
    assert_eq!(m.fps(), 120.0);
    assert_eq!(m.skeleton.joints.len(), 22);
    assert_eq!(m.skeleton.n_channels(), 69);
}

#[test]
fn roles_map_every_role_to_the_intended_joint() {
    let m = walk(WalkOptions::default());
    let map = assign_roles(&m);
    let axis = [
        (Role::Pelvis, "Hips"),
        (Role::Spine, "LowerBack"),
        (Role::Chest, "Spine1"),
        (Role::Neck, "Neck"),
        (Role::Head, "Head"),
    ];
    let mut expected: Vec<(Role, String)> = axis.iter().map(|(r, j)| (*r, j.to_string())).collect();
    for (side, s) in [("Left", "l"), ("Right", "r")] {
        for (role, bone) in [
            ("hip", "UpLeg"),
            ("knee", "Leg"),
            ("ankle", "Foot"),
            ("toe", "ToeBase"),
            ("clavicle", "Shoulder"),
            ("shoulder", "Arm"),
            ("elbow", "ForeArm"),
            ("wrist", "Hand"),
        ] {
            expected.push((Role::parse(&format!("{role}_{s}")).unwrap(), format!("{side}{bone}")));
        }
    }
    assert_eq!(expected.len(), Role::COUNT);
    let named = map.named(&m.skeleton);
    for (role, name) in &expected {
        assert_eq!(
            map.get(*role).map(|j| m.skeleton.joints[j].name.as_str()),
            Some(name.as_str()),
            "{role}: {named:?}"
        );
    }
}

// ---------------------------------------------------------------------------------------
// The body

#[test]
fn feet_stay_below_the_pelvis_and_on_the_ground() {
    let m = walk(WalkOptions::default());
    let (hips, feet) =
        (joint(&m, "Hips"), ["LeftFoot", "LeftToeBase", "RightFoot", "RightToeBase"].map(|n| joint(&m, n)));
    for f in 0..m.frames() {
        let p = world_positions(&m, f);
        for &j in &feet {
            assert!(
                p[j][1] < p[hips][1] - 0.6,
                "frame {f}: {} at {:?}, hips at {:?}",
                m.skeleton.joints[j].name,
                p[j],
                p[hips]
            );
        }
        // Some sole point is on the ground (the generator rounds the corners of the
        // minimum, which leaves a few millimetres) and none is below it.
        let [l, r] = soles(&m, f);
        let ground = lowest(&l).min(lowest(&r));
        assert!((-1e-9..0.005).contains(&ground), "frame {f}: lowest sole point at {ground} m");
    }
}

#[test]
fn each_foot_is_planted_in_its_stance_and_clears_the_ground_in_its_swing() {
    for options in [WalkOptions::default(), WalkOptions { variation: 0.1, seed: 5, ..WalkOptions::default() }] {
        let m = walk(options);
        let all: Vec<[[DVec3; 3]; 2]> = (0..m.frames()).map(|f| soles(&m, f)).collect();
        let per_cycle = (options.period * options.fps).round() as usize;
        for side in 0..2 {
            // Stance is about 60% of a cycle, swing 40%: over the clip, and in every
            // stretch of one mean period (cycles vary, so a stretch is not exactly one).
            let heights: Vec<f64> = all.iter().map(|s| lowest(&s[side])).collect();
            let shares = |h: &[f64]| {
                let share = |keep: &dyn Fn(f64) -> bool| h.iter().filter(|&&v| keep(v)).count() as f64 / h.len() as f64;
                (share(&|v| v < 0.006), share(&|v| v > 0.01))
            };
            let (down, up) = shares(&heights);
            let what = format!("variation {} side {side}: down {down:.2}, up {up:.2}", options.variation);
            println!("{what}");
            assert!((0.5..0.7).contains(&down) && (0.3..0.45).contains(&up), "{what}");
            for (c, cycle) in heights.chunks_exact(per_cycle).enumerate() {
                let (down, up) = shares(cycle);
                assert!(down > 0.45 && up > 0.3, "{what}; cycle {c}: down {down:.2}, up {up:.2}");
            }
            // A sole point on the ground stays put until it lifts (a skating foot would
            // slide by about a stride's worth, tens of centimetres).
            for k in 0..3 {
                let mut run: Vec<DVec3> = Vec::new();
                for (f, s) in all.iter().enumerate() {
                    let p = s[side][k];
                    if p.y < 0.002 {
                        run.push(p);
                        continue;
                    }
                    if let (Some(first), Some(last)) = (run.first(), run.last()) {
                        let net = (*last - *first).with_y(0.0).length();
                        let path: f64 = run.windows(2).map(|w| (w[1] - w[0]).with_y(0.0).length()).sum();
                        assert!(
                            net < 0.01 && path < 0.02,
                            "side {side} point {k} up at frame {f}: slid {net:.4} m (path {path:.4} m)"
                        );
                    }
                    run.clear();
                }
            }
        }
    }
}

#[test]
fn the_root_moves_like_a_walking_pelvis() {
    let options = WalkOptions { variation: 0.0, ..WalkOptions::default() };
    let m = walk(options);
    let n = m.frames();
    let root = |f: usize, k: usize| m.frame(f)[k];
    let speed = (root(n - 1, 2) - root(0, 2)) / ((n - 1) as f64 * m.frame_time);
    assert!((1.2..1.4).contains(&speed), "forward speed {speed} m/s");
    let per_cycle = (options.period * options.fps).round() as usize;
    let cycle = 2 * per_cycle..3 * per_cycle;
    let range = |k: usize| {
        let v: Vec<f64> = cycle.clone().map(|f| root(f, k)).collect();
        (v.iter().copied().fold(f64::INFINITY, f64::min), v.iter().copied().fold(f64::NEG_INFINITY, f64::max))
    };
    let (low, high) = range(1);
    assert!((0.9..1.0).contains(&low) && (0.02..0.05).contains(&(high - low)), "pelvis height {low}..{high} m");
    let (left, right) = range(0);
    assert!((0.02..0.07).contains(&(right - left)), "lateral sway {} m", right - left);
    // The bob is at twice the gait frequency: a step later the height is the same; the
    // sway at the gait frequency: a step later it is mirrored.
    let step = per_cycle / 2;
    for f in cycle {
        assert!((root(f + step, 1) - root(f, 1)).abs() < 1e-3, "frame {f}: height a step later");
        assert!((root(f + step, 0) + root(f, 0)).abs() < 2e-3, "frame {f}: sway a step later");
    }
}

#[test]
fn the_joint_curves_have_the_shape_of_human_gait() {
    let options = WalkOptions { variation: 0.0, ..WalkOptions::default() };
    let m = walk(options);
    let per_cycle = (options.period * options.fps).round() as usize;
    let channel = |name: &str, axis: usize| {
        let j = joint(&m, name);
        // Channels are Zrotation Yrotation Xrotation on every joint but the root.
        let k = m.skeleton.channel_starts()[j] + 2 - axis;
        (0..m.frames()).map(|f| m.frame(f)[k]).collect::<Vec<f64>>()
    };
    let x = 0;
    let cycle = |v: &[f64]| v[per_cycle..2 * per_cycle].to_vec();
    let max = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let min = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let at = |v: &[f64], percent: usize| v[per_cycle + percent * per_cycle / 100];
    // BVH signs: hip flexion and ankle dorsiflexion are negative X rotations, knee
    // flexion positive.
    let hip: Vec<f64> = cycle(&channel("LeftUpLeg", x)).iter().map(|v| -v).collect();
    let knee = cycle(&channel("LeftLeg", x));
    let knee_all = channel("LeftLeg", x);
    assert!(
        (28.0..40.0).contains(&max(&hip)) && (-14.0..-6.0).contains(&min(&hip)),
        "hip {}..{}",
        min(&hip),
        max(&hip)
    );
    assert!((55.0..66.0).contains(&max(&knee)), "knee swing peak {}", max(&knee));
    // The loading-response bump: a local maximum of 10-20 deg in the first 25% of stance.
    let bump = (1..30).map(|p| at(&knee_all, p)).fold(f64::NEG_INFINITY, f64::max);
    assert!(
        (10.0..20.0).contains(&bump) && at(&knee_all, 40) < bump - 5.0,
        "knee bump {bump}, at 40% {}",
        at(&knee_all, 40)
    );
    let ankle: Vec<f64> = cycle(&channel("LeftFoot", x)).iter().map(|v| -v).collect();
    assert!(max(&ankle) > 8.0 && min(&ankle) < -12.0, "ankle {}..{}", min(&ankle), max(&ankle));
    // Left and right half a cycle apart; the arm swings against the leg of its side.
    let (hip_l, hip_r) = (channel("LeftUpLeg", x), channel("RightUpLeg", x));
    for f in per_cycle..2 * per_cycle {
        assert!((hip_l[f] - hip_r[f + per_cycle / 2]).abs() < 1e-6, "frame {f}: right hip half a cycle later");
    }
    let arm_l = channel("LeftArm", x);
    let c = |a: &[f64], b: &[f64]| {
        let r = per_cycle..2 * per_cycle;
        let (ma, mb) = (
            r.clone().map(|f| a[f]).sum::<f64>() / per_cycle as f64,
            r.clone().map(|f| b[f]).sum::<f64>() / per_cycle as f64,
        );
        r.map(|f| (a[f] - ma) * (b[f] - mb)).sum::<f64>()
    };
    assert!(c(&arm_l, &hip_l) < 0.0, "the left arm swings forward as the left leg goes back");
}

// ---------------------------------------------------------------------------------------
// Determinism and options

#[test]
fn the_same_seed_gives_the_same_bits_and_another_seed_other_values() {
    let a = walk(WalkOptions::default());
    let b = walk(WalkOptions::default());
    let bits = |m: &Motion| m.values.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    assert_eq!(bits(&a), bits(&b));
    // Another seed moves every driven channel (41 of the 69) differently.
    let c = walk(WalkOptions { seed: 2, ..WalkOptions::default() });
    let differ = a.values.iter().zip(&c.values).filter(|(p, q)| (*p - *q).abs() > 1e-3).count();
    let largest = a.values.iter().zip(&c.values).map(|(p, q)| (p - q).abs()).fold(0.0, f64::max);
    assert!(
        differ as f64 > 0.55 * a.values.len() as f64 && largest > 1.0,
        "{differ} of {} values differ, by up to {largest}",
        a.values.len()
    );
    // Without variation the seed does not matter and every cycle is the same.
    let still = |seed| walk(WalkOptions { seed, variation: 0.0, ..WalkOptions::default() });
    let (d, e) = (still(1), still(2));
    assert_eq!(bits(&d), bits(&e));
    let w = d.skeleton.n_channels();
    for f in 0..d.frames() - 132 {
        for k in 3..w {
            assert!((d.frame(f)[k] - d.frame(f + 132)[k]).abs() < 1e-6, "frame {f} channel {k}: a cycle later");
        }
    }
    // With variation, cycles differ.
    let k = d.skeleton.channel_starts()[joint(&d, "LeftLeg")] + 2;
    let change = (0..a.frames() - 132).map(|f| (a.frame(f)[k] - a.frame(f + 132)[k]).abs()).fold(0.0, f64::max);
    assert!(change > 1.0, "the knee changes by at most {change} deg from cycle to cycle");
}

#[test]
fn invalid_options_are_refused_with_the_option_named() {
    let d = WalkOptions::default();
    let cases = [
        ("cycles", WalkOptions { cycles: 0, ..d }),
        ("cycles", WalkOptions { cycles: 1_000_000, ..d }),
        ("period", WalkOptions { period: f64::NAN, ..d }),
        ("period", WalkOptions { period: -1.1, ..d }),
        ("period", WalkOptions { period: 0.0, ..d }),
        ("period", WalkOptions { period: 60.0, ..d }),
        ("fps", WalkOptions { fps: 0.0, ..d }),
        ("fps", WalkOptions { fps: f64::INFINITY, ..d }),
        ("fps", WalkOptions { fps: 1e9, ..d }),
        ("variation", WalkOptions { variation: -0.01, ..d }),
        ("variation", WalkOptions { variation: 0.5, ..d }),
        ("variation", WalkOptions { variation: f64::NAN, ..d }),
        ("frames", WalkOptions { cycles: 1000, period: 3.0, fps: 1000.0, ..d }),
    ];
    for (option, options) in cases {
        let err = synthetic_walk(&options).expect_err(option);
        let message = err.to_string();
        assert!(matches!(err, Error::InvalidParameter { .. }), "{option}: {err:?}");
        assert!(message.contains(&format!("synthetic walk {option}")), "{option}: {message}");
        assert!(!message.contains('\n'), "one line: {message}");
    }
    assert!(synthetic_walk(&WalkOptions { cycles: 1, period: 0.5, fps: 10.0, variation: 0.1, ..d }).is_ok());
}

#[test]
fn the_bvh_writer_output_reads_back_the_same() {
    let m = walk(WalkOptions::default());
    let back = bvh::read(bvh::write(&m).as_bytes()).expect("our own BVH reads back");
    assert_eq!(back.frames(), m.frames());
    assert_eq!(back.frame_time, m.frame_time);
    assert_eq!(back.skeleton.joints.len(), m.skeleton.joints.len());
    for (a, b) in m.skeleton.joints.iter().zip(&back.skeleton.joints) {
        assert_eq!((&a.name, a.parent, &a.channels), (&b.name, b.parent, &b.channels));
        assert_eq!(a.offset, b.offset, "{}", a.name);
        assert_eq!(a.end_site, b.end_site, "{}", a.name);
    }
    let worst = m.values.iter().zip(&back.values).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    assert!(worst <= 1e-4, "values differ by up to {worst}");
}
