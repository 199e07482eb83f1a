//! The root's motion as four continuous signals: height, lateral sway, forward speed and
//! heading rate. Heading comes from the root's quaternion, not its Euler channels, which
//! in real clips drift past +/-360 degrees.

use crate::math;
use crate::mocap::kinematics::local_transform;
use crate::mocap::Motion;
use glam::DVec3;
use std::f64::consts::{PI, TAU};

/// Root signals, one value per frame. Lengths in file units, angles in rad, rates per s.
#[derive(Debug, Clone, PartialEq)]
pub struct RootSignals {
    /// Height of the root above the origin (the up axis is Y, as in BVH).
    pub height: Vec<f64>,
    /// Sideways displacement from the mean path, across the heading.
    pub sway: Vec<f64>,
    /// Speed along the heading.
    pub forward_speed: Vec<f64>,
    /// Rate of change of the heading (yaw), rad/s.
    pub heading_rate: Vec<f64>,
}

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(TAU) - PI
}

/// Central differences (one-sided at the ends), per second.
fn derivative(x: &[f64], dt: f64) -> Vec<f64> {
    let n = x.len();
    (0..n)
        .map(|i| match (i, n) {
            (_, 0 | 1) => 0.0,
            (0, _) => (x[1] - x[0]) / dt,
            (i, n) if i == n - 1 => (x[i] - x[i - 1]) / dt,
            (i, _) => (x[i + 1] - x[i - 1]) / (2.0 * dt),
        })
        .collect()
}

/// The root signals over `frames`.
pub fn root_signals(motion: &Motion, frames: std::ops::Range<usize>) -> RootSignals {
    let skeleton = &motion.skeleton;
    let n = skeleton.joints[0].channels.len();
    let (positions, rotations): (Vec<DVec3>, Vec<_>) =
        frames.clone().map(|f| local_transform(skeleton, 0, &motion.frame(f)[..n])).unzip();
    // Heading: the root's most horizontal body axis, projected on the ground, unwrapped.
    let first_rotation = rotations.first().copied().unwrap_or_default();
    let axes = [DVec3::X, DVec3::Z, DVec3::Y];
    let axis = axes
        .into_iter()
        .max_by(|a, b| horizontal(first_rotation * *a).total_cmp(&horizontal(first_rotation * *b)))
        .unwrap_or(DVec3::X);
    let mut heading = Vec::with_capacity(rotations.len());
    for q in &rotations {
        let d = *q * axis;
        let yaw = math::atan2(d.x, d.z);
        heading.push(match heading.last() {
            Some(&prev) => prev + wrap(yaw - prev),
            None => yaw,
        });
    }
    let dt = motion.frame_time;
    let vx = derivative(&positions.iter().map(|p| p.x).collect::<Vec<_>>(), dt);
    let vz = derivative(&positions.iter().map(|p| p.z).collect::<Vec<_>>(), dt);
    // Travel direction relative to the heading, averaged over the clip.
    let (mut fx, mut fz) = (0.0, 0.0);
    for ((&h, &x), &z) in heading.iter().zip(&vx).zip(&vz) {
        let (s, c) = (math::sin(h), math::cos(h));
        fx += c * x - s * z;
        fz += s * x + c * z;
    }
    let offset = if fx.hypot(fz) > 1e-9 { math::atan2(fx, fz) } else { 0.0 };
    let mut forward_speed = Vec::with_capacity(heading.len());
    let mut lateral = Vec::with_capacity(heading.len());
    for ((&h, &x), &z) in heading.iter().zip(&vx).zip(&vz) {
        let a = h + offset;
        let (s, c) = (math::sin(a), math::cos(a));
        forward_speed.push(s * x + c * z);
        lateral.push(c * x - s * z);
    }
    // Sway: integrated lateral velocity with its mean removed (drift is path, not sway).
    let mut sway = Vec::with_capacity(lateral.len());
    let mut acc = 0.0;
    for v in &lateral {
        acc += v * dt;
        sway.push(acc);
    }
    detrend(&mut sway);
    RootSignals {
        height: positions.iter().map(|p| p.y).collect(),
        sway,
        forward_speed,
        heading_rate: derivative(&heading, dt),
    }
}

/// Where the root starts and which way it travels, so a player can put a take where the
/// clip was and move it the way the clip moved.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RootFrame {
    /// Yaw of the root's twist about the up axis (Y) in the first frame, rad (0 faces +Z).
    pub start_yaw: f64,
    /// Mean direction of travel relative to the twist, rad (speed-weighted circular mean).
    pub travel_yaw: f64,
    /// The root's position in the first frame, file units.
    pub start: [f64; 3],
}

/// Yaw of the twist of `q` about Y, rad.
pub fn twist_yaw(q: glam::DQuat) -> f64 {
    2.0 * math::atan2(q.y, q.w)
}

/// The root frame of `motion` over `frames`.
pub fn root_frame(motion: &Motion, frames: std::ops::Range<usize>) -> RootFrame {
    let skeleton = &motion.skeleton;
    let n = skeleton.joints[0].channels.len();
    let poses: Vec<(DVec3, glam::DQuat)> =
        frames.map(|f| local_transform(skeleton, 0, &motion.frame(f)[..n])).collect();
    let Some(&(start, first)) = poses.first() else {
        return RootFrame { start_yaw: 0.0, travel_yaw: 0.0, start: [0.0; 3] };
    };
    let (mut s, mut c) = (0.0, 0.0);
    for w in poses.windows(2) {
        let (d, q) = (w[1].0 - w[0].0, w[0].1);
        let travel = math::atan2(d.x, d.z) - twist_yaw(q);
        let weight = horizontal(d);
        s += weight * math::sin(travel);
        c += weight * math::cos(travel);
    }
    let travel_yaw = if math::hypot(s, c) > 1e-12 { math::atan2(s, c) } else { 0.0 };
    RootFrame { start_yaw: twist_yaw(first), travel_yaw, start: start.to_array() }
}

fn horizontal(v: DVec3) -> f64 {
    math::hypot(v.x, v.z)
}

/// Removes the least-squares line from `x`.
fn detrend(x: &mut [f64]) {
    let n = x.len() as f64;
    if n < 2.0 {
        return;
    }
    let mean_t = (n - 1.0) / 2.0;
    let mean_x = x.iter().sum::<f64>() / n;
    let (mut sxy, mut sxx) = (0.0, 0.0);
    for (i, &v) in x.iter().enumerate() {
        let t = i as f64 - mean_t;
        sxy += t * (v - mean_x);
        sxx += t * t;
    }
    let slope = sxy / sxx;
    for (i, v) in x.iter_mut().enumerate() {
        *v -= mean_x + slope * (i as f64 - mean_t);
    }
}
