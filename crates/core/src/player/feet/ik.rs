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

/// Rotation by `angle` rad about the unit `axis`.
fn axis_angle(axis: DVec3, angle: f64) -> DQuat {
    let (s, c) = math::sin_cos(0.5 * angle);
    DQuat::from_xyzw(axis.x * s, axis.y * s, axis.z * s, c)
}

/// The angle between unit vectors `a` and `b`, rad.
fn angle(a: DVec3, b: DVec3) -> f64 {
    math::acos(a.dot(b).clamp(-1.0, 1.0))
}

/// Solves `leg` for the ankle at `target` (world). `bend_axis` (unit, world) is used as
/// the knee's hinge when the leg is straight (its plane is then undefined): the knee's
/// bend axis as the model's cycle had it.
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
    let knee_axis = if normal.length() > 1e-9 * thigh * shin { normal.normalize() } else { bend_axis };
    // Angles at the hip (between hip-ankle and hip-knee) and at the knee, now and wanted.
    let hip_now = angle(ac_unit, ab);
    let knee_now = angle(-ab, (c - b) / shin);
    let hip_wanted =
        math::acos(((shin * shin - thigh * thigh - reach * reach) / (-2.0 * thigh * reach)).clamp(-1.0, 1.0));
    let knee_wanted =
        math::acos(((reach * reach - thigh * thigh - shin * shin) / (-2.0 * thigh * shin)).clamp(-1.0, 1.0));
    let bend_hip = axis_angle(knee_axis, hip_wanted - hip_now);
    let bend_knee = axis_angle(knee_axis, knee_wanted - knee_now);
    // The bend keeps the hip-to-ankle direction; swing it onto the target's.
    let swing = if distance > 0.0 {
        let t = to_target / distance;
        let cross = ac_unit.cross(t);
        if cross.length() > 1e-12 {
            axis_angle(cross.normalize(), angle(ac_unit, t))
        } else {
            DQuat::IDENTITY
        }
    } else {
        DQuat::IDENTITY
    };
    let hip_turn = swing * bend_hip;
    let knee = a + hip_turn * (b - a);
    let knee_turn = hip_turn * bend_knee;
    let ankle = knee + knee_turn * (c - b);
    Solution { hip_turn, knee_turn, knee, ankle }
}
