//! Signals of a clip (docs/mocap.md): every joint's rotation relative to its mean as a
//! rotation vector, and the root's height, sway, forward speed and heading rate; the
//! synthetic T-pose that starts many conversions is detected and dropped.

pub mod cycles;
pub mod inspect;
pub mod root;
pub mod rotations;

use crate::mocap::Motion;
use glam::DVec3;
pub use root::{RootFrame, RootSignals};

/// The continuous signals of a clip, over `frames` of the motion.
#[derive(Debug, Clone, PartialEq)]
pub struct Signals {
    /// Frames of the motion used (the T-pose, if any, excluded).
    pub frames: std::ops::Range<usize>,
    /// Seconds per frame.
    pub frame_time: f64,
    /// Whether frame 0 was a synthetic T-pose and was dropped.
    pub dropped_t_pose: bool,
    /// Rotation vectors relative to each joint's mean, shape (frames, n_joints), rad.
    pub rotations: Vec<Vec<DVec3>>,
    /// Each joint's mean local rotation (the travel joint's in the world, without
    /// heading), shape (n_joints,): frame f's rotation is
    /// `mean_rotations[j] * exp(rotations[f][j])`.
    pub mean_rotations: Vec<glam::DQuat>,
    /// The joint that carries the clip's translation (see [`root::travel_joint`]): the
    /// root signals are its.
    pub travel_joint: usize,
    /// The local translation each other joint with position channels holds (see
    /// [`root::held_translations`]), shape (n_joints,).
    pub held_translations: Vec<Option<[f64; 3]>>,
    /// The root's signals.
    pub root: RootSignals,
    /// Where the root starts and which way it travels.
    pub root_frame: RootFrame,
}

/// How far the joints turn between frames `a` and `a + 1`, rad: the angle three quarters
/// of the joints stay within. Not the largest: a finger or a foot near gimbal lock flips
/// now and then, while a synthetic first pose moves most joints at once. The angle of
/// `p^-1 q` does not depend on how the file writes a joint's local frame.
fn jump(rotations: &[Vec<glam::DQuat>], a: usize) -> f64 {
    let mut angles: Vec<f64> =
        rotations[a].iter().zip(&rotations[a + 1]).map(|(p, q)| rotations::log(p.inverse() * *q).length()).collect();
    angles.sort_by(f64::total_cmp);
    angles.get(angles.len() * 3 / 4).copied().unwrap_or(0.0)
}

/// Share of the rotation channels of frame `f` that are exactly zero, leaving out the
/// travel joint `travel` and the joints above it (the root, which turns).
fn zero_rotations(motion: &Motion, f: usize, travel: usize) -> f64 {
    let mut above = root::ancestors(&motion.skeleton, travel);
    above.push(travel);
    let rotations: Vec<f64> = motion
        .skeleton
        .joints
        .iter()
        .enumerate()
        .flat_map(|(j, joint)| joint.channels.iter().map(move |c| (j, c)))
        .zip(motion.frame(f))
        .filter(|((j, c), _)| !above.contains(j) && matches!(c, crate::mocap::Channel::Rotation(_)))
        .map(|(_, &v)| v)
        .collect();
    rotations.iter().filter(|v| v.abs() < 1e-9).count() as f64 / rotations.len().max(1) as f64
}

/// Whether frame 0 is a synthetic pose: nearly every joint rotation exactly zero while
/// frame 1's are not (the T-pose that MotionBuilder- and Daz-friendly conversions put
/// first), or a jump into frame 1 far larger than the capture's later frame-to-frame
/// changes (it is smooth at 120 fps); the second holds however the file writes its local
/// frames.
pub fn starts_with_t_pose(motion: &Motion) -> bool {
    let n = motion.frames().min(T_POSE_WINDOW);
    t_pose_in(motion, &rotations::local_rotations(motion, 0..n), root::travel_joint(motion))
}

/// Smallest jump into frame 1 (see [`jump`]) that makes frame 0 a synthetic pose,
/// degrees: the real T-poses of ../shared/mocap jump 7 to 45 degrees, captures 0.5 to 2
/// between frames at 120 fps.
const T_POSE_JUMP: f64 = 5.0;

/// Frames [`starts_with_t_pose`] looks at.
const T_POSE_WINDOW: usize = 241;

/// [`starts_with_t_pose`] given the local rotations of the first frames (any number) and
/// the travel joint.
fn t_pose_in(motion: &Motion, rotations: &[Vec<glam::DQuat>], travel: usize) -> bool {
    let n = rotations.len().min(T_POSE_WINDOW);
    if n < 10 {
        return false;
    }
    if zero_rotations(motion, 0, travel) >= 0.8 && zero_rotations(motion, 1, travel) < 0.5 {
        return true;
    }
    let first = jump(rotations, 0);
    let mut later: Vec<f64> = (1..n - 1).map(|a| jump(rotations, a)).collect();
    later.sort_by(f64::total_cmp);
    let typical = later[later.len() * 9 / 10];
    first > T_POSE_JUMP.to_radians() && first > 8.0 * typical
}

/// Turns the travel joint's local rotations (`local[f][travel]`, shape (frames, n_joints))
/// into world rotations, its (static) ancestors' rotations composed, so its heading is
/// the world's. The root's are left as they are.
fn in_the_world(motion: &Motion, travel: usize, local: &mut [Vec<glam::DQuat>]) {
    let above = root::ancestors(&motion.skeleton, travel);
    if above.is_empty() {
        return;
    }
    for f in local {
        let parent = above.iter().fold(glam::DQuat::IDENTITY, |q, &j| q * f[j]);
        f[travel] = parent * f[travel];
    }
}

impl Signals {
    /// The signals of `motion`, without its T-pose if it starts with one.
    pub fn of(motion: &Motion) -> Signals {
        let travel = root::travel_joint(motion);
        let mut local = rotations::local_rotations(motion, 0..motion.frames());
        let dropped_t_pose = t_pose_in(motion, &local, travel);
        if dropped_t_pose {
            local.remove(0);
        }
        let frames = usize::from(dropped_t_pose)..motion.frames();
        in_the_world(motion, travel, &mut local);
        let (rotations, mean_rotations) = rotations::relative_rotation_vectors(local, travel);
        Signals {
            rotations,
            mean_rotations,
            travel_joint: travel,
            held_translations: root::held_translations(motion, frames.clone(), travel),
            root: root::root_signals(motion, frames.clone(), travel),
            root_frame: root::root_frame(motion, frames.clone(), travel),
            frames,
            frame_time: motion.frame_time,
            dropped_t_pose,
        }
    }

    /// Number of frames.
    pub fn len(&self) -> usize {
        self.rotations.len()
    }

    /// Whether there is no frame.
    pub fn is_empty(&self) -> bool {
        self.rotations.is_empty()
    }

    /// Indices, within [`Signals::channels`], of the joint-rotation channels to find
    /// periods with: the three of every joint that moves (the standard deviation of its
    /// rotation vector above 0.5 degree) and never jumps by more than `max_step` rad
    /// between frames. Real clips have flips (a foot near gimbal lock turning 170 degrees
    /// in one frame) that would swamp the rest. Whole joints, because a joint's rotation
    /// vector turns with the frame its file writes it in: its three components together
    /// (their variance, the correlations summed over them) do not.
    pub fn period_channels(&self, max_step: f64) -> Vec<usize> {
        let n_joints = self.rotations.first().map_or(0, Vec::len);
        let frames = self.rotations.len().max(1) as f64;
        let mut out = Vec::new();
        for j in 0..n_joints {
            let mean = self.rotations.iter().map(|f| f[j]).sum::<glam::DVec3>() / frames;
            let variance = self.rotations.iter().map(|f| (f[j] - mean).length_squared()).sum::<f64>() / frames;
            let jumps = self.rotations.windows(2).any(|w| (w[1][j] - w[0][j]).length() > max_step);
            if variance.sqrt() > 0.5f64.to_radians() && !jumps {
                out.extend([3 * j, 3 * j + 1, 3 * j + 2]);
            }
        }
        out
    }

    /// Every channel as a column: three per joint (rotation vector, rad), then the root's
    /// height, sway, forward speed and heading rate. Shape (frames, channels), frame-major,
    /// with the channel names.
    pub fn channels(&self, joint_names: &[String]) -> (Vec<String>, Vec<f64>) {
        let mut names: Vec<String> =
            joint_names.iter().flat_map(|j| ["x", "y", "z"].map(|a| format!("{j}.r{a}"))).collect();
        names.extend(["root.height", "root.sway", "root.forward_speed", "root.heading_rate"].map(String::from));
        let mut values = Vec::with_capacity(self.len() * names.len());
        for (f, joints) in self.rotations.iter().enumerate() {
            for r in joints {
                values.extend(r.to_array());
            }
            let root = &self.root;
            values.extend([root.height[f], root.sway[f], root.forward_speed[f], root.heading_rate[f]]);
        }
        (names, values)
    }
}
