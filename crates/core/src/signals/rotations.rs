//! Joint rotations as continuous signals: each joint's local rotation relative to its
//! mean rotation, as a rotation vector (axis * angle, rad). Relative to the mean, the
//! rotations of cyclic motion stay far below 180 degrees, so the logarithm is continuous:
//! no Euler wraps, no gimbal lock.

use crate::math;
use crate::mocap::kinematics::local_transform;
use crate::mocap::Motion;
use glam::{DQuat, DVec3};

/// Rotation vector (axis * angle, rad) of a unit quaternion, angle in [0, pi].
pub fn log(q: DQuat) -> DVec3 {
    let q = if q.w < 0.0 { -q } else { q };
    let v = DVec3::new(q.x, q.y, q.z);
    let s = v.length();
    if s < 1e-12 {
        // Small angle: 2 asin(s) / s -> 2.
        return 2.0 * v;
    }
    v * (2.0 * math::atan2(s, q.w) / s)
}

/// Unit quaternion of a rotation vector.
pub fn exp(r: DVec3) -> DQuat {
    let angle = r.length();
    if angle < 1e-12 {
        return DQuat::from_xyzw(0.5 * r.x, 0.5 * r.y, 0.5 * r.z, 1.0).normalize();
    }
    let (s, c) = math::sin_cos(0.5 * angle);
    let v = r * (s / angle);
    DQuat::from_xyzw(v.x, v.y, v.z, c)
}

/// The mean of unit quaternions: the rotation minimising the summed squared geodesic
/// distance, by a few Gauss-Newton steps from the sign-aligned normalised sum.
pub fn mean_rotation(qs: &[DQuat]) -> DQuat {
    let Some(&first) = qs.first() else {
        return DQuat::IDENTITY;
    };
    let sum = qs.iter().fold(DVec3::ZERO.extend(0.0), |acc, &q| {
        let q = if q.dot(first) < 0.0 { -q } else { q };
        acc + glam::DVec4::new(q.x, q.y, q.z, q.w)
    });
    let mut mean = DQuat::from_vec4(sum).normalize();
    for _ in 0..4 {
        let step = qs.iter().fold(DVec3::ZERO, |acc, &q| acc + log(mean.inverse() * q)) / qs.len() as f64;
        mean = (mean * exp(step)).normalize();
        // Converged far below any visible angle (the mean only centres the signals).
        if step.length() < 1e-10 {
            break;
        }
    }
    mean
}

/// Local rotation of every joint in every frame of `frames`, shape (frames, n_joints).
pub fn local_rotations(motion: &Motion, frames: std::ops::Range<usize>) -> Vec<Vec<DQuat>> {
    let skeleton = &motion.skeleton;
    let starts = skeleton.channel_starts();
    frames
        .map(|f| {
            let values = motion.frame(f);
            (0..skeleton.joints.len())
                .map(|j| {
                    let n = skeleton.joints[j].channels.len();
                    local_transform(skeleton, j, &values[starts[j]..starts[j] + n]).1
                })
                .collect()
        })
        .collect()
}

/// `q` without its rotation about the world's up axis (Y): the swing left after
/// removing the twist, so a root that turns keeps a continuous, heading-free signal.
pub fn without_heading(q: DQuat) -> DQuat {
    let twist = DQuat::from_xyzw(0.0, q.y, 0.0, q.w);
    let len = twist.length();
    if len < 1e-12 {
        return q;
    }
    (twist / len).inverse() * q
}

/// Rotation vectors of every joint relative to its mean, from the local rotations of
/// every frame (shape (frames, n_joints), see [`local_rotations`]), shape
/// (frames, n_joints), rad, with the means, shape (n_joints,): the joint's local rotation
/// is `mean * exp(r)`. The root's heading is removed first (it is a signal of its own,
/// the heading rate, and a turning clip would otherwise wrap past 180 degrees).
pub fn relative_rotation_vectors(mut rotations: Vec<Vec<DQuat>>) -> (Vec<Vec<DVec3>>, Vec<DQuat>) {
    for f in &mut rotations {
        if let Some(root) = f.first_mut() {
            *root = without_heading(*root);
        }
    }
    let n_joints = rotations.first().map_or(0, Vec::len);
    let means: Vec<DQuat> =
        (0..n_joints).map(|j| mean_rotation(&rotations.iter().map(|f| f[j]).collect::<Vec<_>>())).collect();
    let vectors =
        rotations.iter().map(|f| f.iter().zip(&means).map(|(&q, m)| log(m.inverse() * q)).collect()).collect();
    (vectors, means)
}
