//! Root motion: where a character's travel joint is. Forward progress is the
//! forward-speed channel times the speed factor s (so the stride length stays the
//! captured one), the heading the integral of the heading-rate channel times s, both
//! integrated trapezoidally on the control ticks; height and sway come from their
//! channels. The result moves the travel joint in the world, then in its parent's frame.

use super::character::Character;
use super::steering::{Steering, SteeringRig};
use crate::math;
use glam::{DQuat, DVec3};

/// Integrates character `c`'s root over a tick of `duration` s ending at `velocity`
/// (forward speed, heading rate); `travel_yaw` (rad) turns the heading into the
/// direction of travel.
pub(super) fn integrate_root(c: &mut Character, velocity: (f64, f64), duration: f64, travel_yaw: f64) {
    advance_root(&mut c.yaw, &mut c.path, c.velocity, velocity, duration, travel_yaw);
}

/// The travel joint's world position (file units) and heading rotation of character
/// `c`, `partial` s after its last tick, from the root channels' outputs `root` (height,
/// sway, forward speed, heading rate) at speed factor `s`: the path integrated to the
/// last tick and on over the part of a tick since, sway across it and height up. A
/// steered character (`steering`: its rig, the blend weight and the fraction of a tick
/// since the last) turns at its steered rate and leans into the turn.
pub(super) fn root_pose(
    c: &Character,
    root: [f64; 4],
    s: f64,
    partial: f64,
    travel_yaw: f64,
    steering: Option<(&SteeringRig, f64, f64)>,
) -> (DVec3, DQuat) {
    let [height, sway, forward, turn] = root;
    let mut velocity = (s * forward, s * turn);
    let mut lean = None;
    if let Some((rig, w, f)) = steering {
        let rate = c.steering.rate_at(f);
        velocity.1 = c.steering.yaw_velocity(rig, velocity.1, s, w, rate);
        lean = Some(Steering::lean(rig, s, rate, travel_yaw));
    }
    let (mut yaw, mut path) = (c.yaw, c.path);
    advance_root(&mut yaw, &mut path, c.velocity, velocity, partial, travel_yaw);
    let travel = yaw + travel_yaw;
    let (sin, cos) = (math::sin(travel), math::cos(travel));
    let position = DVec3::new(path[0] + sway * cos, height, path[1] - sway * sin);
    let heading = yaw_rotation(yaw);
    match lean {
        None => (position, heading),
        Some((roll, shift)) => (position + heading * shift, heading * roll),
    }
}

/// `position` and `rotation` (of the travel joint, in the world) in the frame of its
/// parent, whose world transform is `parent`: returns the position, turns the rotation.
pub(super) fn in_parent_frame(parent: (DVec3, DQuat), position: DVec3, rotation: &mut DQuat) -> DVec3 {
    let inverse = parent.1.inverse();
    *rotation = inverse * *rotation;
    inverse * (position - parent.0)
}

/// Rotation by `yaw` rad about the up axis (Y).
fn yaw_rotation(yaw: f64) -> DQuat {
    let (s, c) = (math::sin(0.5 * yaw), math::cos(0.5 * yaw));
    DQuat::from_xyzw(0.0, s, 0.0, c)
}

/// Moves a heading `yaw` and a ground `path` (x, z) on by `duration` s, trapezoidally
/// between the velocities (forward speed, heading rate) `from` and `to`.
fn advance_root(yaw: &mut f64, path: &mut [f64; 2], from: (f64, f64), to: (f64, f64), duration: f64, travel_yaw: f64) {
    let start = *yaw;
    *yaw += 0.5 * (from.1 + to.1) * duration;
    let travel = 0.5 * (start + *yaw) + travel_yaw;
    let distance = 0.5 * (from.0 + to.0) * duration;
    path[0] += distance * math::sin(travel);
    path[1] += distance * math::cos(travel);
}
