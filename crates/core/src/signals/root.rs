//! The root's motion as four continuous signals: height, lateral sway, forward speed and
//! heading rate. Heading comes from the root's quaternion, not its Euler channels, which
//! in real clips drift past +/-360 degrees.
//!
//! "The root" is the joint that carries the clip's translation ([`travel_joint`]): the
//! skeleton's root, or, below a static root (a common export), the joint whose position
//! channels move. Its signals are taken in the world, its static ancestors' transforms
//! composed.

use crate::math;
use crate::mocap::kinematics::local_transform;
use crate::mocap::{Channel, Motion, Skeleton};
use glam::{DQuat, DVec3};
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

/// Largest range of values, relative to the largest magnitude (at least 1), a channel
/// may span over the clip and still hold still: exports that write one value in every
/// frame repeat it exactly, float noise stays far below.
const STILL: f64 = 1e-9;

/// Whether channel `k` of the frame (an index within a row) holds still over `motion`.
fn still(motion: &Motion, k: usize) -> bool {
    let (lo, hi, big) = (0..motion.frames())
        .map(|f| motion.frame(f)[k])
        .fold((f64::INFINITY, f64::NEG_INFINITY, 1.0f64), |(lo, hi, big), v| (lo.min(v), hi.max(v), big.max(v.abs())));
    hi - lo <= STILL * big
}

/// Summed range of joint `j`'s position channels over `motion`, file units.
fn position_range(motion: &Motion, start: usize, j: usize) -> f64 {
    let joint = &motion.skeleton.joints[j];
    let range = |k: usize| {
        let (lo, hi) = (0..motion.frames())
            .map(|f| motion.frame(f)[start + k])
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(v), hi.max(v)));
        hi - lo
    };
    joint.channels.iter().enumerate().filter(|(_, c)| matches!(c, Channel::Position(_))).map(|(k, _)| range(k)).sum()
}

/// The joint that carries `motion`'s translation: among the joints whose ancestors all
/// hold still (every channel) and whose position channels move, the one whose positions
/// move most; the root if there is none (a clip without moving positions).
pub fn travel_joint(motion: &Motion) -> usize {
    let skeleton = &motion.skeleton;
    let starts = skeleton.channel_starts();
    let mut static_joint = vec![false; skeleton.joints.len()];
    let mut best: Option<(usize, f64)> = None;
    for (j, joint) in skeleton.joints.iter().enumerate() {
        // Below a moving joint nothing carries the clip's travel.
        if !joint.parent.is_none_or(|p| static_joint[p]) {
            continue;
        }
        let still_channels: Vec<bool> = (0..joint.channels.len()).map(|k| still(motion, starts[j] + k)).collect();
        static_joint[j] = still_channels.iter().all(|&s| s);
        let moves = joint.channels.iter().zip(&still_channels).any(|(c, &s)| matches!(c, Channel::Position(_)) && !s);
        if moves {
            let range = position_range(motion, starts[j], j);
            if best.is_none_or(|(_, r)| range > r) {
                best = Some((j, range));
            }
        }
    }
    best.map_or(0, |(j, _)| j)
}

/// Every joint strictly above `joint`, the root first.
pub fn ancestors(skeleton: &Skeleton, joint: usize) -> Vec<usize> {
    let mut out = Vec::new();
    let mut j = skeleton.joints[joint].parent;
    while let Some(p) = j {
        out.push(p);
        j = skeleton.joints[p].parent;
    }
    out.reverse();
    out
}

/// Joint `joint`'s world translation and rotation in frame `f` of `motion` (the root's
/// is its local transform).
pub fn world_transform(motion: &Motion, f: usize, joint: usize) -> (DVec3, DQuat) {
    let skeleton = &motion.skeleton;
    let starts = skeleton.channel_starts();
    let row = motion.frame(f);
    let local = |j: usize| local_transform(skeleton, j, &row[starts[j]..starts[j] + skeleton.joints[j].channels.len()]);
    let mut chain = ancestors(skeleton, joint).into_iter();
    let Some(first) = chain.next() else { return local(joint) };
    let (mut t, mut q) = local(first);
    for j in chain.chain([joint]) {
        let (lt, lq) = local(j);
        t += q * lt;
        q *= lq;
    }
    (t, q)
}

/// The local translation each joint with position channels (other than `travel`, the
/// travel joint) holds in a take: its offset, with each position channel's mean over
/// `frames` on the axis it replaces; `None` for the other joints. Shape (n_joints,),
/// file units. Channels that hold still keep their value exactly.
pub fn held_translations(motion: &Motion, frames: std::ops::Range<usize>, travel: usize) -> Vec<Option<[f64; 3]>> {
    let skeleton = &motion.skeleton;
    let starts = skeleton.channel_starts();
    let held = |k: usize| {
        if still(motion, k) {
            (motion.frames() > 0).then(|| motion.frame(0)[k])
        } else {
            (!frames.is_empty()).then(|| frames.clone().map(|f| motion.frame(f)[k]).sum::<f64>() / frames.len() as f64)
        }
    };
    let mut out = vec![None; skeleton.joints.len()];
    for (j, joint) in skeleton.joints.iter().enumerate().filter(|&(j, _)| j != travel) {
        for (k, c) in joint.channels.iter().enumerate() {
            if let Channel::Position(a) = c {
                let t = out[j].get_or_insert(joint.offset);
                if let Some(v) = held(starts[j] + k) {
                    t[a.index()] = v;
                }
            }
        }
    }
    out
}

/// Mean forward speed, in skeleton sizes per second, below which a clip has no travel
/// (a treadmill or in-place capture): CMU's walks make 0.3 to 0.9, its runs 1.3 to 1.8,
/// its in-place punching, digging, waving, jumping jacks and near-idle hammering 0.004
/// to 0.013.
pub const IN_PLACE_SPEED: f64 = 0.02;

/// The size of `skeleton`: the diagonal of the box around its joints in the rest pose
/// (offsets only), file units.
pub fn skeleton_size(skeleton: &Skeleton) -> f64 {
    let mut world: Vec<DVec3> = Vec::with_capacity(skeleton.joints.len());
    for joint in &skeleton.joints {
        let base = joint.parent.map_or(DVec3::ZERO, |p| world[p]);
        world.push(base + DVec3::from_array(joint.offset));
    }
    let lo = world.iter().fold(DVec3::INFINITY, |a, &p| a.min(p));
    let hi = world.iter().fold(DVec3::NEG_INFINITY, |a, &p| a.max(p));
    if world.is_empty() {
        0.0
    } else {
        (hi - lo).length()
    }
}

/// Whether the root signals `root` of a clip on `skeleton` have no travel: a mean
/// forward speed below [`IN_PLACE_SPEED`] skeleton sizes per second.
pub fn in_place(skeleton: &Skeleton, root: &RootSignals) -> bool {
    let n = root.forward_speed.len().max(1) as f64;
    let speed = root.forward_speed.iter().sum::<f64>() / n;
    speed.abs() < IN_PLACE_SPEED * skeleton_size(skeleton)
}

/// The root signals over `frames`, of the travel joint `joint`.
pub fn root_signals(motion: &Motion, frames: std::ops::Range<usize>, joint: usize) -> RootSignals {
    let (positions, rotations): (Vec<DVec3>, Vec<_>) =
        frames.clone().map(|f| world_transform(motion, f, joint)).unzip();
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
    let offset = if math::hypot(fx, fz) > 1e-9 { math::atan2(fx, fz) } else { 0.0 };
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

/// The root frame of `motion` over `frames`, of the travel joint `joint`.
pub fn root_frame(motion: &Motion, frames: std::ops::Range<usize>, joint: usize) -> RootFrame {
    let poses: Vec<(DVec3, glam::DQuat)> = frames.map(|f| world_transform(motion, f, joint)).collect();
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
