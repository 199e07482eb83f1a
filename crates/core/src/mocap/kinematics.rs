//! Forward kinematics: world positions of every joint from a frame's channel values.
//!
//! Conventions (those of BVH): a joint's local transform translates by its offset, with
//! each position channel replacing the offset's component on that axis, then rotates by
//! its rotation channels applied in file order as intrinsic rotations
//! (`R = R_c1 * R_c2 * R_c3`). Quaternions are built with [`crate::math`] so every
//! target computes the same bits.

use super::motion::{Channel, Motion, Skeleton};
use crate::math;
use glam::{DQuat, DVec3};

/// Rotation of `degrees` about one axis.
pub fn axis_rotation(axis: super::motion::Axis, degrees: f64) -> DQuat {
    if degrees == 0.0 {
        // Helper joints and unused axes: most channels of a skeleton are exactly zero.
        return DQuat::IDENTITY;
    }
    let (s, c) = math::sin_cos(0.5 * degrees.to_radians());
    let mut v = [0.0; 3];
    v[axis.index()] = s;
    DQuat::from_xyzw(v[0], v[1], v[2], c)
}

/// Local translation and rotation of joint `j` given its channel values `values`
/// (one per channel of the joint, in order).
pub fn local_transform(skeleton: &Skeleton, j: usize, values: &[f64]) -> (DVec3, DQuat) {
    let joint = &skeleton.joints[j];
    let mut t = joint.offset;
    let mut q = DQuat::IDENTITY;
    for (&channel, &v) in joint.channels.iter().zip(values) {
        match channel {
            Channel::Position(a) => t[a.index()] = v,
            Channel::Rotation(a) => q *= axis_rotation(a, v),
        }
    }
    (DVec3::from_array(t), q)
}

/// World position and rotation of every joint for one frame's channel values `row`
/// (shape (n_channels,)), given the skeleton's [`channel_starts`](Skeleton::channel_starts);
/// shape (n_joints,), file units.
pub fn world_transforms(skeleton: &Skeleton, starts: &[usize], row: &[f64]) -> Vec<(DVec3, DQuat)> {
    let mut world: Vec<(DVec3, DQuat)> = Vec::with_capacity(skeleton.joints.len());
    for (j, joint) in skeleton.joints.iter().enumerate() {
        let (t, q) = local_transform(skeleton, j, &row[starts[j]..starts[j] + joint.channels.len()]);
        world.push(match joint.parent {
            None => (t, q),
            Some(p) => (world[p].0 + world[p].1 * t, world[p].1 * q),
        });
    }
    world
}

/// World positions of every joint in frame `frame`, shape (n_joints,) of xyz in file
/// units.
pub fn world_positions(motion: &Motion, frame: usize) -> Vec<[f64; 3]> {
    let skeleton = &motion.skeleton;
    let world = world_transforms(skeleton, &skeleton.channel_starts(), motion.frame(frame));
    world.into_iter().map(|(t, _)| t.to_array()).collect()
}

/// World positions of every joint in every frame, frame-major: shape
/// (frames, n_joints) of xyz in file units.
pub fn all_world_positions(motion: &Motion) -> Vec<[f64; 3]> {
    (0..motion.frames()).flat_map(|f| world_positions(motion, f)).collect()
}
