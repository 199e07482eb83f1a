//! Roles from the captured motion, not from how a file writes its local frames: every
//! clip of ../shared/mocap re-expressed with each joint's local frame turned by a random
//! rotation and position channels on every joint (the world motion unchanged) keeps its
//! roles, period and segment; a file whose left and right names are swapped gets the
//! roles its motion shows, and the conflict is reported.

use cpgmotion_core::mocap::kinematics::{local_transform, world_transforms};
use cpgmotion_core::mocap::roles::{assign_roles, side_conflicts, Role};
use cpgmotion_core::mocap::{asf_amc, bvh, Axis, Channel, Motion, Skeleton};
use cpgmotion_core::player::euler::bvh_angles;
use cpgmotion_core::signals::inspect::inspect;
use glam::{DQuat, DVec3};

mod support;
use support::{bvh_files, mocap_dir, Rng};

/// A uniformly random rotation (Shoemake's method).
fn random_rotation(rng: &mut Rng) -> DQuat {
    let (u1, u2, u3) = (rng.uniform(0.0, 1.0), rng.uniform(0.0, std::f64::consts::TAU), rng.uniform(0.0, 1.0));
    let u3 = u3 * std::f64::consts::TAU;
    let (a, b) = ((1.0 - u1).sqrt(), u1.sqrt());
    DQuat::from_xyzw(a * u2.sin(), a * u2.cos(), b * u3.sin(), b * u3.cos()).normalize()
}

/// `motion` with each joint's local frame turned by a random rotation `R_j` (the root's
/// too when `root` is set): local rotations become `R_parent^-1 q R_j`, offsets and End Sites are expressed
/// in the turned parent (`R_parent^-1 t`, `R_j^-1 e`), and every joint gets three position
/// channels holding its translation before its three rotations (in the joint's own
/// order, padded ZXY). The world positions of every joint are unchanged.
fn reexpressed(motion: &Motion, seed: u64, root: bool) -> Motion {
    let skeleton = &motion.skeleton;
    let mut rng = Rng::new(seed);
    let mut turns: Vec<DQuat> = skeleton.joints.iter().map(|_| random_rotation(&mut rng)).collect();
    if !root {
        turns[0] = DQuat::IDENTITY;
    }
    let parent_turn = |j: usize| skeleton.joints[j].parent.map_or(DQuat::IDENTITY, |p| turns[p]);
    let mut joints = skeleton.joints.clone();
    let mut axes: Vec<Vec<Axis>> = Vec::new();
    for (j, joint) in joints.iter_mut().enumerate() {
        let mut order: Vec<Axis> = joint
            .channels
            .iter()
            .filter_map(|c| match c {
                Channel::Rotation(a) => Some(*a),
                Channel::Position(_) => None,
            })
            .collect();
        for a in [Axis::Z, Axis::X, Axis::Y] {
            if !order.contains(&a) {
                order.push(a);
            }
        }
        order.truncate(3);
        joint.offset = (parent_turn(j).inverse() * DVec3::from_array(joint.offset)).to_array();
        joint.end_site = joint.end_site.map(|e| (turns[j].inverse() * DVec3::from_array(e)).to_array());
        joint.channels = [Axis::X, Axis::Y, Axis::Z].map(Channel::Position).into_iter().collect();
        joint.channels.extend(order.iter().map(|&a| Channel::Rotation(a)));
        axes.push(order);
    }
    let new_skeleton = Skeleton { joints };
    let starts = skeleton.channel_starts();
    let mut values = Vec::with_capacity(motion.frames() * 6 * skeleton.joints.len());
    let mut previous: Vec<Option<[f64; 3]>> = vec![None; skeleton.joints.len()];
    for f in 0..motion.frames() {
        let row = motion.frame(f);
        for (j, joint) in skeleton.joints.iter().enumerate() {
            let (t, q) = local_transform(skeleton, j, &row[starts[j]..starts[j] + joint.channels.len()]);
            let inverse = parent_turn(j).inverse();
            values.extend((inverse * t).to_array());
            let mut angles = [0.0; 3];
            bvh_angles(inverse * q * turns[j], &axes[j], previous[j].as_ref().map(|p| &p[..]), &mut angles);
            previous[j] = Some(angles);
            values.extend(angles);
        }
    }
    Motion::new(new_skeleton, motion.frame_time, values).unwrap()
}

/// Largest distance between the two motions' joints over every frame, relative to the
/// skeleton's size.
fn world_difference(a: &Motion, b: &Motion) -> f64 {
    let (sa, sb) = (a.skeleton.channel_starts(), b.skeleton.channel_starts());
    let mut worst: f64 = 0.0;
    let mut size: f64 = 0.0;
    for f in 0..a.frames() {
        let (wa, wb) = (world_transforms(&a.skeleton, &sa, a.frame(f)), world_transforms(&b.skeleton, &sb, b.frame(f)));
        for ((pa, _), (pb, _)) in wa.iter().zip(&wb) {
            worst = worst.max(pa.distance(*pb));
            size = size.max(pa.distance(wa[0].0));
        }
    }
    worst / size
}

/// Every clip of ../shared/mocap (the BVH files and the ASF/AMC pair).
fn clips() -> Vec<(String, Motion)> {
    let dir = mocap_dir();
    let mut out: Vec<(String, Motion)> = bvh_files(&dir)
        .into_iter()
        .map(|p| {
            (p.file_name().unwrap().to_string_lossy().into_owned(), bvh::read(&std::fs::read(&p).unwrap()).unwrap())
        })
        .collect();
    let asf = dir.join("other/asf_amc");
    let motion = asf_amc::read(
        &std::fs::read(asf.join("cmu_01.asf")).unwrap(),
        &std::fs::read(asf.join("cmu_01_01_forward_hops_turn.amc")).unwrap(),
    )
    .unwrap();
    out.push(("cmu_01_01.amc".into(), motion));
    out
}

/// `motion` re-expressed (see [`reexpressed`]), written as BVH and read back, checked to
/// move no joint.
fn through_a_file(name: &str, motion: &Motion, seed: u64, root: bool) -> Motion {
    let text = bvh::write(&reexpressed(motion, seed, root));
    let read = bvh::read(text.as_bytes()).unwrap();
    let moved = world_difference(motion, &read);
    assert!(moved < 1e-9, "{name}: the re-expressed file moves the joints by {moved:e} of the body's size");
    read
}

/// Roles with every joint's frame turned, the root's included. The period and segment
/// with every frame but the root's: the root's rotation is where the clip's heading is
/// read (its yaw about the world's up), so turning the root's own frame turns the heading
/// signals the analysis also sees.
#[test]
fn roles_period_and_segment_do_not_depend_on_the_files_local_frames() {
    for (k, (name, motion)) in clips().into_iter().enumerate() {
        let read = through_a_file(&name, &motion, 17 + k as u64, true);
        let (roles, turned_roles) = (assign_roles(&motion), assign_roles(&read));
        for role in Role::ALL {
            let named = |m: &Motion, j: Option<usize>| j.map(|j| m.skeleton.joints[j].name.clone());
            assert_eq!(
                named(&read, turned_roles.get(role)),
                named(&motion, roles.get(role)),
                "{name}: role {} in the re-expressed file",
                role.name()
            );
        }
        let read = through_a_file(&name, &motion, 17 + k as u64, false);
        assert_eq!(assign_roles(&read), roles, "{name}: roles with the root's frame kept");
        let (a, b) = (inspect(&motion).unwrap(), inspect(&read).unwrap());
        assert_eq!(a.dropped_t_pose, b.dropped_t_pose, "{name}: T-pose");
        assert_eq!(a.cyclic, b.cyclic, "{name}: verdict ({} / {})", a.reason, b.reason);
        if a.cyclic {
            assert!((a.period - b.period).abs() <= 0.01 * a.period, "{name}: period {} against {}", b.period, a.period);
            let frame = motion.frame_time;
            let moved = (a.segment.0 - b.segment.0).abs().max((a.segment.1 - b.segment.1).abs());
            assert!(moved <= 2.0 * frame + 1e-9, "{name}: segment {:?} against {:?}", b.segment, a.segment);
        }
    }
}

/// The clip with "Left" and "Right" swapped in every joint name (`LeftUpLeg` <->
/// `RightUpLeg`, `LHipJoint` <-> `RHipJoint`).
fn names_swapped(motion: &Motion) -> Motion {
    let mut m = motion.clone();
    for joint in &mut m.skeleton.joints {
        let n = &joint.name;
        joint.name = if let Some(rest) = n.strip_prefix("Left") {
            format!("Right{rest}")
        } else if let Some(rest) = n.strip_prefix("Right") {
            format!("Left{rest}")
        } else if let Some(rest) = n.strip_prefix('L').filter(|r| r.starts_with(char::is_uppercase)) {
            format!("R{rest}")
        } else if let Some(rest) = n.strip_prefix('R').filter(|r| r.starts_with(char::is_uppercase)) {
            format!("L{rest}")
        } else {
            n.clone()
        };
    }
    m
}

#[test]
fn swapped_side_names_get_the_roles_of_the_motion_and_a_conflict() {
    let path = mocap_dir().join("walk/cmu_05_01_walk.bvh");
    let motion = bvh::read(&std::fs::read(path).unwrap()).unwrap();
    let roles = assign_roles(&motion);
    assert!(side_conflicts(&motion.skeleton, &roles).is_empty(), "the original's names agree with its motion");
    for what in ["plain", "re-expressed"] {
        let swapped = names_swapped(&motion);
        let swapped = if what == "plain" { swapped } else { reexpressed(&swapped, 3, true) };
        let found = assign_roles(&swapped);
        // The same joints (by index) as the original: the motion decides, not the names.
        for role in Role::ALL {
            assert_eq!(found.get(role), roles.get(role), "{what}: role {}", role.name());
        }
        let conflicts = side_conflicts(&swapped.skeleton, &found);
        let names: Vec<&str> = conflicts.iter().map(|(r, _)| r.name()).collect();
        for role in ["hip_l", "knee_l", "ankle_l", "hip_r", "knee_r", "ankle_r", "shoulder_l", "elbow_r"] {
            assert!(names.contains(&role), "{what}: {role} is among the conflicts {names:?}");
        }
        let hip_l = conflicts.iter().find(|(r, _)| *r == Role::HipL).unwrap();
        assert_eq!(hip_l.1, "RightUpLeg", "{what}: the left hip is the joint named RightUpLeg");
    }
}
