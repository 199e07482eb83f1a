//! Two-bone inverse kinematics of a leg (hip, knee, ankle), analytic: the knee bends in
//! its own plane to make the hip-to-ankle distance the target's, then the whole leg
//! swings by the smallest rotation that points it at the target. The reach is limited
//! softly below the leg's full length, so a target that runs away straightens the knee
//! smoothly instead of snapping it.

use crate::math;
use glam::{DQuat, DVec3};

/// Share of the leg's full length (thigh + shin) from which the reach is limited softly.
pub const SOFT_REACH: f64 = 0.98;
/// Bend of the knee (rad) under which the IK changes it less than the reach asks
/// (see [`solve`]): 11 degrees.
pub const STRAIGHT: f64 = 0.2;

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
/// `d` up to [`SOFT_REACH`] x `full`, then approaching `full` as a hyperbolic tangent,
/// never reaching it. It is continuous with its first and second derivatives there (an
/// exponential approach is only C1: its curvature steps, which jolts the knee each time
/// a stretched leg crosses the start of the limit).
pub fn soft_reach(d: f64, full: f64) -> f64 {
    let start = SOFT_REACH * full;
    if d <= start {
        return d;
    }
    let room = full - start;
    start + room * math::tanh((d - start) / room)
}

/// The share of the wanted change of the knee's bend that a knee bent by `bend` (rad,
/// signed) takes: 1 from [`STRAIGHT`] on, a C2 ramp of |bend| below, 0 when straight.
fn straight_share(bend: f64) -> f64 {
    super::contacts::smootherstep(bend.abs() / STRAIGHT)
}

/// The rotation by `angle` (rad) about the unit `axis` (the crate's sine and cosine,
/// the same bits native and wasm).
fn about(axis: DVec3, angle: f64) -> DQuat {
    let (s, c) = math::sin_cos(0.5 * angle);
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
/// straight. `softness` in [0, 1] is how much of the soft limit of the reach applies
/// (the reach is `d - softness (d - soft_reach(d))`): the lock passes its weight, so
/// that a lock starting to act on a stretched leg does not pull its ankle in at once.
pub fn solve(leg: &LegPose, target: DVec3, bend_axis: DVec3, softness: f64) -> Solution {
    let (a, b, c) = (leg.hip, leg.knee, leg.ankle);
    let (thigh, shin) = ((b - a).length(), (c - b).length());
    let to_target = target - a;
    let distance = to_target.length();
    // The reach: softly short of straight, and no shorter than the knee can fold.
    let low = (thigh - shin).abs() + 1e-9 * (thigh + shin);
    let reach = (distance - softness * (distance - soft_reach(distance, thigh + shin))).max(low);
    let ac = c - a;
    let ab = (b - a) / thigh;
    let ac_unit = ac / ac.length();
    let normal = ac.cross(b - a);
    // The knee's axis, turned to the side its bend axis says (a knee bent past straight
    // has its normal the other way round).
    let knee_axis = match normal.length() > 1e-9 * thigh * shin {
        true if normal.dot(bend_axis) < 0.0 => -normal.normalize(),
        true => normal.normalize(),
        false => bend_axis,
    };
    // The knee's signed bend (0 straight, positive forward, negative past straight) now
    // and wanted, by the law of cosines (reach^2 = thigh^2 + shin^2 + 2 thigh shin cos).
    let shin_unit = (c - b) / shin;
    let bend_now = math::atan2(-ab.cross(shin_unit).dot(knee_axis), ab.dot(shin_unit));
    let cos_wanted = (reach * reach - thigh * thigh - shin * shin) / (2.0 * thigh * shin);
    let wanted = math::acos(cos_wanted.clamp(-1.0, 1.0));
    // Near straight the bend is a square root of the reach's shortfall: following the
    // reach there would turn a smooth motion of the target into jolts of the knee, and
    // the law of cosines knows no bend past straight. There the knee keeps its own bend
    // (full share of the change from STRAIGHT on, a C2 ramp below), and the ankle falls
    // a little short of the target along the leg.
    let bend = bend_now + straight_share(bend_now) * (wanted - bend_now);
    // The angle at the hip between hip-to-ankle and hip-to-knee of a bend.
    let hip_angle = |bend: f64| {
        let (s, c) = math::sin_cos(bend);
        math::atan2(shin * s, thigh + shin * c)
    };
    let bend_hip = about(knee_axis, hip_angle(bend) - hip_angle(bend_now));
    let bend_knee = about(knee_axis, bend_now - bend);
    // The bend keeps the hip-to-ankle direction; swing it onto the target's.
    let swing = if distance > 0.0 { arc(ac_unit, to_target / distance) } else { DQuat::IDENTITY };
    let hip_turn = swing * bend_hip;
    let knee = a + hip_turn * (b - a);
    let knee_turn = hip_turn * bend_knee;
    let ankle = knee + knee_turn * (c - b);
    Solution { hip_turn, knee_turn, knee, ankle }
}
