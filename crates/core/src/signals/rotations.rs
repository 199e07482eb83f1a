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

/// Terms kept of each series of [`half_angle_series`]: at half a turn the first left
/// out is below 1e-19.
const SERIES_TERMS: usize = 12;

/// 1 / (2n + k)! for n below [`SERIES_TERMS`]: k = 0 for the cosine's series, 1 for the
/// sine's.
const fn inverse_factorials(k: usize) -> [f64; SERIES_TERMS] {
    let mut out = [1.0; SERIES_TERMS];
    let mut factorial = 1.0;
    let mut i = 1;
    while i < 2 * SERIES_TERMS + k {
        factorial *= i as f64;
        if i >= k && (i - k) % 2 == 0 {
            out[(i - k) / 2] = 1.0 / factorial;
        }
        i += 1;
    }
    out
}

const COSINE_SERIES: [f64; SERIES_TERMS] = inverse_factorials(0);
const SINE_SERIES: [f64; SERIES_TERMS] = inverse_factorials(1);

/// Largest squared angle [`half_angle_series`] serves: half a turn.
pub const SERIES_MAX_SQUARED: f64 = std::f64::consts::PI * std::f64::consts::PI;

/// (cos(a / 2), sin(a / 2) / a) from `squared` = a^2 <= [`SERIES_MAX_SQUARED`], by their
/// even power series in a^2: no square root, division or libm call, and the same
/// operations in any lane type (`splat` makes a constant of it), so the player's
/// four-joint lanes give [`exp`]'s bits.
#[inline(always)]
pub fn half_angle_series<T>(squared: T, splat: impl Fn(f64) -> T) -> (T, T)
where
    T: Copy + std::ops::Add<Output = T> + std::ops::Mul<Output = T>,
{
    let y = splat(-0.25) * squared;
    let sum = |series: &[f64; SERIES_TERMS]| {
        let mut acc = splat(series[SERIES_TERMS - 1]);
        for &c in series[..SERIES_TERMS - 1].iter().rev() {
            acc = acc * y + splat(c);
        }
        acc
    };
    (sum(&COSINE_SERIES), splat(0.5) * sum(&SINE_SERIES))
}

/// Unit quaternion of a rotation vector: up to half a turn by [`half_angle_series`]
/// (within 5e-16 of libm's sine and cosine, unit test), beyond by them.
pub fn exp(r: DVec3) -> DQuat {
    let squared = r.length_squared();
    let (c, s) = if squared <= SERIES_MAX_SQUARED {
        half_angle_series(squared, |v| v)
    } else {
        let angle = squared.sqrt();
        let (s, c) = math::sin_cos(0.5 * angle);
        (c, s / angle)
    };
    let v = r * s;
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
/// is `mean * exp(r)`. The heading of joint `travel` (the travel joint, whose rotation
/// the caller gives in the world) is removed first (it is a signal of its own, the
/// heading rate, and a turning clip would otherwise wrap past 180 degrees).
pub fn relative_rotation_vectors(mut rotations: Vec<Vec<DQuat>>, travel: usize) -> (Vec<Vec<DVec3>>, Vec<DQuat>) {
    for f in &mut rotations {
        if let Some(root) = f.get_mut(travel) {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The quaternion of `r` from libm's sine and cosine.
    fn exp_by_sin_cos(r: DVec3) -> DQuat {
        let angle = r.length();
        let (s, c) = math::sin_cos(0.5 * angle);
        let v = r * (s / angle);
        DQuat::from_xyzw(v.x, v.y, v.z, c)
    }

    #[test]
    fn the_series_matches_the_sine_and_cosine_up_to_half_a_turn() {
        let axis = DVec3::new(0.36, -0.48, 0.8);
        let mut worst = 0.0f64;
        for i in 1..=20_000 {
            let r = axis * (std::f64::consts::PI * i as f64 / 20_000.0);
            let (a, b) = (exp(r), exp_by_sin_cos(r));
            worst = worst.max((a - b).length()).max((a.length() - 1.0).abs());
        }
        assert!(worst < 5e-16, "largest difference {worst:e}");
        // Across half a turn, where the series hands over to libm.
        let half = axis * std::f64::consts::PI;
        assert!((exp(half * (1.0 + 1e-12)) - exp(half)).length() < 1e-11);
        assert_eq!(exp(DVec3::ZERO), DQuat::IDENTITY);
    }

    #[test]
    fn log_undoes_exp() {
        for r in [DVec3::new(1e-9, 0.0, -2e-9), DVec3::new(0.3, -1.2, 0.5), DVec3::new(-2.0, 1.5, 1.0)] {
            assert!((log(exp(r)) - r).length() < 1e-14, "{r}");
        }
    }
}
