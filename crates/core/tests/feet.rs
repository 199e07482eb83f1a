//! Planted feet: the two-bone IK, the contact windows and the lock in the player
//! (docs/planted-feet.md). The foot metrics of takes are measured in tests/test_foot_lock.py.

mod support;

use cpgmotion_core::fit::{fit, FitOptions, Silent};
use cpgmotion_core::mocap::bvh;
use cpgmotion_core::mocap::roles::{assign_roles, Role};
use cpgmotion_core::model::Model;
use cpgmotion_core::player::controls::Action;
use cpgmotion_core::player::feet::ik::{soft_reach, solve, LegPose, SOFT_REACH};
use cpgmotion_core::player::Player;
use glam::{DQuat, DVec3};
use std::sync::OnceLock;

/// A leg: hip at the origin, thigh 0.45 down and a little forward, shin 0.42.
fn leg() -> (LegPose, DQuat, DQuat) {
    let hip_rotation = DQuat::from_rotation_x(0.3) * DQuat::from_rotation_z(0.1);
    let knee_rotation = hip_rotation * DQuat::from_rotation_x(-0.6);
    let hip = DVec3::new(0.1, 0.9, 0.0);
    let knee = hip + hip_rotation * DVec3::new(0.0, -0.45, 0.0);
    let ankle = knee + knee_rotation * DVec3::new(0.0, -0.42, 0.0);
    (LegPose { hip, knee, ankle }, hip_rotation, knee_rotation)
}

/// The way the leg of `pose` bends: (ankle - hip) x (knee - hip).
fn bend(pose: &LegPose) -> DVec3 {
    (pose.ankle - pose.hip).cross(pose.knee - pose.hip).normalize()
}

#[test]
fn ik_reaches_a_reachable_target_and_keeps_the_bones() {
    let (pose, hip_rotation, knee_rotation) = leg();
    let foot = knee_rotation * DQuat::from_rotation_x(0.4);
    for target in [
        pose.ankle + DVec3::new(0.05, 0.03, -0.1),
        pose.ankle + DVec3::new(-0.1, 0.2, 0.15),
        pose.hip + DVec3::new(0.0, -0.5, 0.3),
        pose.ankle,
    ] {
        let s = solve(&pose, target, bend(&pose), 1.0);
        assert!((s.ankle - target).length() < 1e-9, "ankle {:?} target {target:?}", s.ankle);
        // The new rotations carry the bones to the new knee and ankle.
        let (hip2, knee2) = (s.hip_turn * hip_rotation, s.knee_turn * knee_rotation);
        let knee = pose.hip + hip2 * DVec3::new(0.0, -0.45, 0.0);
        let ankle = knee + knee2 * DVec3::new(0.0, -0.42, 0.0);
        assert!((knee - s.knee).length() < 1e-12 && (ankle - target).length() < 1e-9);
        // The knee stays in the plane of the leg as it was (the hinge turns with the
        // swing only): its bend axis, hip to knee x knee to ankle, is the old one swung.
        let old = (pose.knee - pose.hip).cross(pose.ankle - pose.knee).normalize();
        let new = (s.knee - pose.hip).cross(ankle - s.knee).normalize();
        let swung = (s.hip_turn * old).normalize();
        assert!((new - swung).length() < 1e-9, "knee left its plane: {new:?} against {swung:?}");
        // The foot's world orientation is what the caller keeps: its local rotation under
        // the new shin gives back the same world rotation.
        let local = knee2.inverse() * foot;
        assert!((knee2 * local).abs_diff_eq(foot, 1e-12));
    }
}

#[test]
fn ik_clamps_an_unreachable_target_softly() {
    let (pose, _, _) = leg();
    let full = 0.45 + 0.42;
    let direction = DVec3::new(0.2, -1.0, 0.1).normalize();
    let mut last = 0.0;
    for k in 0..200 {
        let d = 0.5 + 0.01 * k as f64;
        let s = solve(&pose, pose.hip + direction * d, bend(&pose), 1.0);
        let reach = (s.ankle - pose.hip).length();
        assert!(reach <= full + 1e-12, "reach {reach} at {d}: beyond the leg");
        assert!((reach - soft_reach(d, full)).abs() < 1e-9);
        // Along the line to the target, and never shrinking as the target runs away.
        assert!(((s.ankle - pose.hip).normalize() - direction).length() < 1e-6);
        assert!(reach >= last - 1e-12);
        if d <= SOFT_REACH * full {
            assert!((reach - d).abs() < 1e-9);
        }
        last = reach;
    }
    // Continuous with its slope where the limit starts.
    let start = SOFT_REACH * full;
    let slope = (soft_reach(start + 1e-7, full) - soft_reach(start, full)) / 1e-7;
    assert!((slope - 1.0).abs() < 1e-5, "slope {slope}");
    // Near straight the knee keeps its own bend, continuously through straight: legs
    // bent a little forward, straight and a little past straight (as captures have them)
    // asked for the same target end with knees close together (no flip to the other
    // side), and the ankle is on the line to the target.
    let thigh = (pose.knee - pose.hip).normalize();
    let across = bend(&pose).cross(thigh);
    let bent = |side: f64| LegPose { ankle: pose.knee + (thigh + across * side).normalize() * 0.42, ..pose };
    let target = pose.hip + thigh * 0.8 + across * 0.02;
    let knees: Vec<DVec3> = [-0.004, 0.0, 0.004].map(|side| solve(&bent(side), target, bend(&pose), 1.0).knee).into();
    assert!((knees[0] - knees[1]).length() < 2e-3 && (knees[2] - knees[1]).length() < 2e-3, "{knees:?}");
    for side in [0.05, -0.05] {
        let leg = bent(side);
        let s = solve(&leg, target, bend(&pose), 1.0);
        assert!(((s.ankle - pose.hip).normalize() - (target - pose.hip).normalize()).length() < 1e-9);
    }
    // A target inside the hip folds the knee as far as it goes, without NaN.
    let s = solve(&pose, pose.hip, bend(&pose), 1.0);
    assert!(s.ankle.is_finite() && s.knee.is_finite());
}

fn fitted(rel: &str) -> Model {
    let motion = bvh::read(&std::fs::read(support::mocap_dir().join(rel)).unwrap()).unwrap();
    fit(&motion, assign_roles(&motion), &FitOptions::default(), &mut Silent).unwrap()
}

fn walk() -> &'static Model {
    static M: OnceLock<Model> = OnceLock::new();
    M.get_or_init(|| fitted("walk/cmu_05_01_walk.bvh"))
}

/// Every joint's world position of character 0 (file units), shape (n_joints,).
fn world(player: &Player) -> Vec<DVec3> {
    let m = player.model();
    let mut out: Vec<(DVec3, DQuat)> = Vec::new();
    for (j, joint) in m.skeleton.joints.iter().enumerate() {
        let (t, q) = (player.translation(0, j), player.rotations(0)[j]);
        out.push(match joint.parent {
            None => (t, q),
            Some(p) => (out[p].0 + out[p].1 * t, out[p].1 * q),
        });
    }
    out.into_iter().map(|(t, _)| t).collect()
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn a_new_player_plays_without_the_lock_and_off_is_the_same_bits() {
    let m = walk();
    let mut plain = Player::new(m, None, 1, 3).unwrap();
    let mut off = Player::new(m, None, 1, 3).unwrap();
    off.set_foot_lock(true);
    off.set_foot_lock(false);
    let mut on = Player::new(m, None, 1, 3).unwrap();
    on.set_foot_lock(true);
    assert!(!plain.foot_lock() && !off.foot_lock() && on.foot_lock());
    let mut differs = false;
    for _ in 0..120 {
        for p in [&mut plain, &mut off, &mut on] {
            p.advance(1.0 / 60.0).unwrap();
        }
        // Off from the start (never planted): the same bits.
        assert_eq!(plain.rotations(0), off.rotations(0));
        assert_eq!(plain.root_position(0), off.root_position(0));
        assert_eq!(plain.foot_contacts(0), [false; 2]);
        differs |= plain.rotations(0) != on.rotations(0);
    }
    assert!(differs, "the lock changed nothing");
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn contacts_follow_the_windows_and_the_planted_foot_holds_still() {
    let m = walk();
    let mut p = Player::new(m, None, 1, 0).unwrap();
    p.set_foot_lock(true);
    let windows = p.foot_windows().expect("a walk has legs");
    eprintln!("windows {windows:?}");
    let ankle = [Role::AnkleL, Role::AnkleR].map(|r| m.roles.get(r).unwrap());
    let leg = {
        let w = world(&p);
        let (h, k) = (m.roles.get(Role::HipL).unwrap(), m.roles.get(Role::KneeL).unwrap());
        (w[k] - w[h]).length() + (w[ankle[0]] - w[k]).length()
    };
    let mut previous = world(&p);
    let mut held = [0usize; 2];
    let mut drift = [0.0f64; 2];
    for _ in 0..(8.0 * 120.0) as usize {
        p.advance(1.0 / 120.0).unwrap();
        let phase = p.phase(0);
        let contacts = p.foot_contacts(0);
        let w = world(&p);
        for f in 0..2 {
            let (start, length) = windows[f];
            let inside = (phase - start).rem_euclid(1.0) < length;
            assert_eq!(contacts[f], inside, "foot {f} at phase {phase}");
            // Well inside the window (past the catch, before the release, with the
            // pivot on the ankle or rolling to the toe) the ankle moves far less than a
            // free foot's millimetres per frame.
            let x = (phase - start).rem_euclid(1.0);
            if x > 0.1 && x < 0.35 * length {
                drift[f] = drift[f].max((w[ankle[f]] - previous[ankle[f]]).length() / leg);
                held[f] += 1;
            }
        }
        previous = w;
    }
    assert!(held.iter().all(|&n| n > 50), "held {held:?}");
    eprintln!("largest ankle step while planted: {:?} leg lengths per 1/120 s", drift);
    assert!(drift.iter().all(|&d| d < 1e-3), "planted ankle moved {drift:?} leg lengths in a frame");
}

#[test]
#[cfg_attr(mocap_missing, ignore = "needs the motion capture at ../shared/mocap")]
fn the_lock_is_deterministic_and_the_same_at_30_and_60_fps() {
    let m = walk();
    let play = |fps: f64| {
        let mut p = Player::new(m, None, 1, 7).unwrap();
        p.set_foot_lock(true);
        p.apply(0, &Action::Speed { factor: 1.3, ramp: 1.0 }).unwrap();
        let mut out = Vec::new();
        for f in 1..=(6.0 * fps) as usize {
            p.advance(1.0 / fps).unwrap();
            if f % (fps as usize / 30) == 0 {
                out.push(world(&p));
            }
        }
        out
    };
    let (a, b, again) = (play(30.0), play(60.0), play(30.0));
    for (k, (x, y)) in a.iter().zip(&b).enumerate().step_by(10) {
        let d = x.iter().zip(y).map(|(p, q)| (*p - *q).length()).fold(0.0, f64::max);
        eprintln!("frame {k}: {:.3} mm root {:.3} mm", d * 56.444, (x[0] - y[0]).length() * 56.444);
    }
    assert_eq!(a, again);
    let worst =
        a.iter().zip(&b).flat_map(|(x, y)| x.iter().zip(y).map(|(p, q)| (*p - *q).length())).fold(0.0, f64::max);
    // File units (CMU: 0.056444 m): 1 cm is 0.18.
    eprintln!("30 against 60 fps: largest joint distance {worst:.5} units ({:.2} mm)", worst * 56.444);
    assert_eq!(worst, 0.0, "30 and 60 fps differ by {worst} units");
}
