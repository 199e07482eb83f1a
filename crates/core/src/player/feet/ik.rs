//! Two-bone inverse kinematics of a leg (hip, knee, ankle), analytic: the knee bends in
//! its own plane to make the hip-to-ankle distance the target's, then the whole leg
//! swings by the smallest rotation that points it at the target. The reach is limited
//! softly below the leg's full length, so a target that runs away straightens the knee
//! smoothly instead of snapping it.

use crate::math;
use glam::{DQuat, DVec3};

/// Share of the leg's full length (thigh + shin) from which the reach is limited softly.
pub const SOFT_REACH: f64 = 0.98;

/// A leg posed in the world: the positions of its three joints.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LegPose {
    /// Hip position, world.
    pub hip: DVec3,
    /// Knee position, world.
    pub knee: DVec3,
    /// Ankle position, world.
    pub ankle: DVec3,
}

/// The solved leg: how the hip and the knee turn (world rotations applied on the left of
/// their world rotations: `hip_turn * hip_rotation` is the hip's new one), and where the
/// knee and the ankle now are.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Solution {
    /// The hip's turn, world.
    pub hip_turn: DQuat,
    /// The knee's turn, world (the hip's and the knee's own bend).
    pub knee_turn: DQuat,
    /// The knee's new position, world.
    pub knee: DVec3,
    /// The ankle's new position, world: the target, or the nearest the leg reaches.
    pub ankle: DVec3,
}

/// The reach at a hip-to-target distance `d` of a leg whose full length is `full`:
/// `d` up to [`SOFT_REACH`] x `full`, then approaching `full` exponentially (continuous
/// with its first derivative there), never reaching it.
pub fn soft_reach(d: f64, full: f64) -> f64 {
    let start = SOFT_REACH * full;
    if d <= start {
        return d;
    }
    let room = full - start;
    start + room * (1.0 - math::exp(-(d - start) / room))
}

/// (cos, sin) of half the angle whose cosine is `c` (the angle in [0, pi]).
fn half(c: f64) -> (f64, f64) {
    let c = c.clamp(-1.0, 1.0);
    ((0.5 * (1.0 + c)).sqrt(), (0.5 * (1.0 - c)).sqrt())
}

/// Rotation about the unit `axis` from the angle whose half has the cosine and sine
/// `from` to the angle whose cosine is `to` (in [0, pi]): by their difference, from the
/// half angles' sines and cosines (no transcendental function).
fn turn(axis: DVec3, from: (f64, f64), to: f64) -> DQuat {
    let ((cf, sf), (ct, st)) = (from, half(to));
    let (c, s) = (ct * cf + st * sf, st * cf - ct * sf);
    DQuat::from_xyzw(axis.x * s, axis.y * s, axis.z * s, c)
}

/// The smallest rotation taking the unit vector `a` onto the unit vector `b`.
fn arc(a: DVec3, b: DVec3) -> DQuat {
    let w = 1.0 + a.dot(b);
    let v = a.cross(b);
    if w < 1e-12 {
        // Half a turn: about any axis across `a`.
        let across = if a.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
        let axis = a.cross(across).normalize();
        return DQuat::from_xyzw(axis.x, axis.y, axis.z, 0.0);
    }
    DQuat::from_xyzw(v.x, v.y, v.z, w).normalize()
}

/// Solves `leg` for the ankle at `target` (world). `bend_axis` (unit, world) is the
/// way the knee bends, (ankle - hip) x (knee - hip) of a bent leg (the model's cycle
/// where it bends most): the hinge where the leg is straight (its plane is then
/// undefined), and the side the knee goes back to where the pose has it bent past
/// straight.
pub fn solve(leg: &LegPose, target: DVec3, bend_axis: DVec3) -> Solution {
    let (a, b, c) = (leg.hip, leg.knee, leg.ankle);
    let (thigh, shin) = ((b - a).length(), (c - b).length());
    let to_target = target - a;
    let distance = to_target.length();
    // The reach: softly short of straight, and no shorter than the knee can fold.
    let low = (thigh - shin).abs() + 1e-9 * (thigh + shin);
    let reach = soft_reach(distance, thigh + shin).max(low);
    let ac = c - a;
    let (ac_length, ab) = (ac.length(), (b - a) / thigh);
    let ac_unit = ac / ac_length;
    let normal = ac.cross(b - a);
    // Bent past straight (the knee on the other side of the hip-ankle line than its
    // bend axis says): the angles are measured the other way round the axis, so the
    // solution bends the knee forward again, continuously through straight.
    let past = normal.dot(bend_axis) < 0.0;
    let knee_axis = match normal.length() > 1e-9 * thigh * shin {
        true if past => -normal.normalize(),
        true => normal.normalize(),
        false => bend_axis,
    };
    // Cosines of the angles at the hip (between hip-ankle and hip-knee) and at the knee,
    // now and wanted (the law of cosines); the angles now as their halves' (cos, sin).
    let (hip_c, hip_s) = half(ac_unit.dot(ab));
    let (knee_c, knee_s) = half((-ab).dot((c - b) / shin));
    let (hip_now, knee_now) =
        if past { ((hip_c, -hip_s), (-knee_c, knee_s)) } else { ((hip_c, hip_s), (knee_c, knee_s)) };
    let hip_wanted = (shin * shin - thigh * thigh - reach * reach) / (-2.0 * thigh * reach);
    let knee_wanted = (reach * reach - thigh * thigh - shin * shin) / (-2.0 * thigh * shin);
    let bend_hip = turn(knee_axis, hip_now, hip_wanted);
    let bend_knee = turn(knee_axis, knee_now, knee_wanted);
    // The bend keeps the hip-to-ankle direction; swing it onto the target's.
    let swing = if distance > 0.0 { arc(ac_unit, to_target / distance) } else { DQuat::IDENTITY };
    let hip_turn = swing * bend_hip;
    let knee = a + hip_turn * (b - a);
    let knee_turn = hip_turn * bend_knee;
    let ankle = knee + knee_turn * (c - b);
    Solution { hip_turn, knee_turn, knee, ankle }
}
