//! World positions of a played pose: a front draws a player's character from its local
//! rotations and root position, not from channel values.

use crate::mocap::Skeleton;
use glam::{DQuat, DVec3};

/// Every joint's world position, shape (n_joints,) of xyz in file units, for the local
/// `rotations` (shape (n_joints,)) and the local `translation` of each joint (e.g.
/// [`crate::player::Player::translation`]), with the conventions of
/// [`crate::mocap::kinematics`] and of the player's takes.
pub fn world_positions(
    skeleton: &Skeleton,
    translation: impl Fn(usize) -> DVec3,
    rotations: &[DQuat],
) -> Vec<[f64; 3]> {
    let mut world: Vec<(DVec3, DQuat)> = Vec::with_capacity(skeleton.joints.len());
    for (j, (joint, &q)) in skeleton.joints.iter().zip(rotations).enumerate() {
        world.push(match joint.parent {
            None => (translation(j), q),
            Some(p) => (world[p].0 + world[p].1 * translation(j), world[p].1 * q),
        });
    }
    world.into_iter().map(|(t, _)| t.to_array()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mocap::kinematics;
    use crate::mocap::synthetic_walk::{synthetic_walk, WalkOptions};

    #[test]
    fn a_clips_own_pose_gives_its_forward_kinematics() {
        // The local transforms of a frame, put back through the pose, land where forward
        // kinematics of the frame's channels puts every joint.
        let walk = synthetic_walk(&WalkOptions::default()).unwrap();
        let s = &walk.skeleton;
        let starts = s.channel_starts();
        let f = 37;
        let row = walk.frame(f);
        let local: Vec<(DVec3, DQuat)> = (0..s.joints.len())
            .map(|j| kinematics::local_transform(s, j, &row[starts[j]..starts[j] + s.joints[j].channels.len()]))
            .collect();
        let rotations: Vec<DQuat> = local.iter().map(|l| l.1).collect();
        let got = world_positions(s, |j| local[j].0, &rotations);
        let want = kinematics::world_positions(&walk, f);
        assert_eq!(got.len(), want.len());
        for (a, b) in got.iter().zip(&want) {
            for k in 0..3 {
                assert!((a[k] - b[k]).abs() < 1e-12, "{a:?} vs {b:?}");
            }
        }
    }
}
