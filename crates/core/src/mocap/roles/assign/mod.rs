//! Assigning roles from the skeleton's topology and geometry, with names as hints, in
//! the steps of the [roles module's documentation](super): the trunk ([`trunk`]: the
//! leg and arm hubs, the spine and the head chain), the limb chains ([`limbs`]: the
//! joints of each leg and arm), left and right ([`sides`]) and the axis ([`axis`]:
//! pelvis, spine, chest, neck, head). This module holds the entry points, the skeleton
//! as the steps see it ([`Body`]) and [`Body::assign`], which chains them.

mod axis;
mod limbs;
mod sides;
mod trunk;

use super::names::{name_hint, Kind, NameHint};
use super::{Role, RoleMap};
use crate::mocap::kinematics::world_transforms;
use crate::mocap::motion::{Channel, Motion, Skeleton};
use glam::DVec3;
use limbs::Limb;

// ---------------------------------------------------------------------------------------
// Assignment

/// Finds the roles of `motion`'s joints from its captured poses and names: the steps run
/// on [`POSE_SAMPLES`] frames spread over the clip (the rest pose, offsets and End Sites,
/// when it has no frames), and the roles most of them give win. The captured poses, not
/// the rest pose, because a file may write its local frames any way (each joint's frame
/// rotated, the rest offsets along local axes): what a pose puts where does not depend on
/// that. Joints whose rotations are zero in every frame count as helpers where a point
/// holds several joints. See the module documentation for the method.
pub fn assign_roles(motion: &Motion) -> RoleMap {
    let skeleton = &motion.skeleton;
    if !parents_first(skeleton) {
        return RoleMap::new();
    }
    let carries_data = carries_data(motion);
    let maps = poses(motion)
        .into_iter()
        .filter_map(|(pos, ends)| Body::new(skeleton, pos, ends, carries_data.clone()).map(|body| body.assign()));
    most_common(maps)
}

/// Frames of a clip whose poses vote on the roles: enough that a few odd poses (a foot
/// raised high, a bend over) are outvoted.
const POSE_SAMPLES: usize = 15;

/// Joint and End Site positions of [`POSE_SAMPLES`] frames evenly spread over the clip,
/// or of the rest pose when it has none.
fn poses(motion: &Motion) -> Vec<(Vec<DVec3>, Ends)> {
    let skeleton = &motion.skeleton;
    let frames = motion.frames();
    if frames == 0 {
        return rest_pose(skeleton).into_iter().collect();
    }
    let starts = skeleton.channel_starts();
    let samples = POSE_SAMPLES.min(frames);
    (0..samples)
        .map(|k| {
            let f = if samples == 1 { 0 } else { k * (frames - 1) / (samples - 1) };
            let world = world_transforms(skeleton, &starts, motion.frame(f));
            let ends = skeleton
                .joints
                .iter()
                .zip(&world)
                .map(|(joint, (t, q))| joint.end_site.map(|e| *t + *q * DVec3::from_array(e)))
                .collect();
            (world.into_iter().map(|(t, _)| t).collect(), ends)
        })
        .collect()
}

/// The map given most often, of the non-empty ones if there are any (ties: the first
/// given).
fn most_common(maps: impl Iterator<Item = RoleMap>) -> RoleMap {
    let mut counts: Vec<(RoleMap, usize)> = Vec::new();
    for map in maps {
        match counts.iter_mut().find(|(m, _)| *m == map) {
            Some((_, n)) => *n += 1,
            None => counts.push((map, 1)),
        }
    }
    let score = |(m, n): &(RoleMap, usize)| (!m.is_empty(), *n);
    let best = counts.iter().enumerate().max_by(|(i, a), (j, b)| score(a).cmp(&score(b)).then(j.cmp(i)));
    best.map(|(_, (m, _))| m.clone()).unwrap_or_default()
}

/// Finds the roles of `skeleton`'s joints with the joints at `positions` (world
/// positions of one frame, e.g. from [`world_positions`](super::kinematics::world_positions)).
/// Without End Sites, the feet's direction comes from the toe joints only. An empty map if
/// `positions` does not have one entry per joint.
pub fn assign_roles_in_pose(skeleton: &Skeleton, positions: &[[f64; 3]]) -> RoleMap {
    let n = skeleton.joints.len();
    if positions.len() != n || !parents_first(skeleton) {
        return RoleMap::new();
    }
    let pos = positions.iter().map(|&p| DVec3::from_array(p)).collect();
    match Body::new(skeleton, pos, vec![None; n], vec![true; n]) {
        Some(body) => body.assign(),
        None => RoleMap::new(),
    }
}

fn parents_first(skeleton: &Skeleton) -> bool {
    skeleton.joints.iter().enumerate().all(|(j, joint)| joint.parent.is_none_or(|p| p < j))
}

type Ends = Vec<Option<DVec3>>;

/// Joint and End Site positions with every rotation zero (offsets only).
fn rest_pose(skeleton: &Skeleton) -> Option<(Vec<DVec3>, Ends)> {
    if !parents_first(skeleton) {
        return None;
    }
    let mut pos: Vec<DVec3> = Vec::with_capacity(skeleton.joints.len());
    for joint in &skeleton.joints {
        let base = joint.parent.map_or(DVec3::ZERO, |p| pos[p]);
        pos.push(base + DVec3::from_array(joint.offset));
    }
    let ends =
        skeleton.joints.iter().zip(&pos).map(|(joint, &p)| joint.end_site.map(|e| p + DVec3::from_array(e))).collect();
    Some((pos, ends))
}

/// Whether each joint has a rotation channel that is non-zero in some frame. With no
/// frames, every joint with rotation channels counts.
fn carries_data(motion: &Motion) -> Vec<bool> {
    let skeleton = &motion.skeleton;
    let starts = skeleton.channel_starts();
    let frames = motion.frames();
    skeleton
        .joints
        .iter()
        .zip(starts)
        .map(|(joint, start)| {
            joint.channels.iter().enumerate().any(|(k, c)| {
                matches!(c, Channel::Rotation(_))
                    && (frames == 0 || (0..frames).any(|f| motion.frame(f)[start + k] != 0.0))
            })
        })
        .collect()
}

/// Joints closer than this fraction of the skeleton's size are at the same place.
const SAME_PLACE: f64 = 1e-4;

/// The skeleton with what assignment needs: positions, name hints, tree measures.
struct Body<'a> {
    skeleton: &'a Skeleton,
    pos: Vec<DVec3>,
    ends: Ends,
    hints: Vec<NameHint>,
    carries_data: Vec<bool>,
    children: Vec<Vec<usize>>,
    /// Joints on the longest path from the joint to a leaf, the joint included.
    depth: Vec<usize>,
    /// Joints in the subtree, the joint included.
    size: Vec<usize>,
    /// Distance below which two joints are at the same place.
    eps: f64,
}

impl<'a> Body<'a> {
    fn new(skeleton: &'a Skeleton, pos: Vec<DVec3>, ends: Ends, carries_data: Vec<bool>) -> Option<Body<'a>> {
        let n = skeleton.joints.len();
        if n == 0 || pos.len() != n || pos.iter().any(|p| !p.is_finite()) {
            return None;
        }
        let mut children = vec![Vec::new(); n];
        for (j, joint) in skeleton.joints.iter().enumerate() {
            if let Some(p) = joint.parent {
                children[p].push(j);
            }
        }
        let (mut depth, mut size) = (vec![1; n], vec![1; n]);
        // Parents come first, so walking backwards sees every child before its parent.
        for j in (0..n).rev() {
            depth[j] += children[j].iter().map(|&c| depth[c]).max().unwrap_or(0);
            size[j] += children[j].iter().map(|&c| size[c]).sum::<usize>();
        }
        let extent = pos.iter().chain(ends.iter().flatten()).map(|p| p.distance(pos[0])).fold(0.0, f64::max);
        // Without extent there is no geometry, and names alone are not trusted.
        if !(extent > 0.0 && extent.is_finite()) {
            return None;
        }
        let hints = skeleton.joints.iter().map(|j| name_hint(&j.name)).collect();
        Some(Body { skeleton, pos, ends, hints, carries_data, children, depth, size, eps: SAME_PLACE * extent })
    }

    /// The roles, step by step: trunk, limbs, sides, axis.
    fn assign(&self) -> RoleMap {
        let trunk = self.trunk();
        let mut map = RoleMap::new();
        let legs = trunk.legs.map(|(hub, legs)| legs.map(|c| self.limb(hub, c, Limb::Leg)));
        let arms = trunk.arms.as_ref().map(|a| a.arms.map(|c| self.limb(a.hub, c, Limb::Arm)));
        let left = self.left_direction(&trunk, legs.as_ref());
        if let Some(legs) = legs {
            self.put_pair(&mut map, Limb::Leg, legs, left);
        }
        // The spine cannot twist half a turn, so the shoulders' left is the hips' left,
        // which holds even when the chest faces elsewhere than the feet.
        let hip_line = match (map.get(Role::HipL), map.get(Role::HipR)) {
            (Some(l), Some(r)) => {
                Some(self.pos[l] - self.pos[r]).filter(|d| d.length() > self.eps).map(DVec3::normalize)
            }
            _ => None,
        };
        if let Some(arms) = arms {
            self.put_pair(&mut map, Limb::Arm, arms, hip_line.or(left));
        }
        self.put_axis(&mut map, &trunk);
        map
    }

    // --- the tree, as every step walks it --------------------------------------------

    fn is_helper(&self, j: usize) -> bool {
        self.hints[j].kind == Kind::Helper
    }

    /// The joints from the root down to `j`, both included.
    fn path_from_root(&self, j: usize) -> Vec<usize> {
        let mut path = vec![j];
        let mut k = j;
        while let Some(p) = self.skeleton.joints[k].parent {
            path.push(p);
            k = p;
        }
        path.reverse();
        path
    }

    fn subtree(&self, j: usize) -> Vec<usize> {
        let mut out = Vec::with_capacity(self.size[j]);
        let mut stack = vec![j];
        while let Some(k) = stack.pop() {
            out.push(k);
            stack.extend(self.children[k].iter().copied());
        }
        out
    }

    fn centroid(&self, j: usize) -> DVec3 {
        let joints = self.subtree(j);
        joints.iter().map(|&k| self.pos[k]).sum::<DVec3>() / joints.len() as f64
    }

    /// The path from `start` down the deepest children to a leaf, helpers left out.
    fn chain(&self, start: usize) -> Vec<usize> {
        let mut chain = vec![start];
        let mut j = start;
        while let Some(next) =
            self.children[j].iter().copied().max_by_key(|&c| (self.depth[c], self.size[c], std::cmp::Reverse(c)))
        {
            chain.push(next);
            j = next;
        }
        chain.retain(|&j| !self.is_helper(j));
        chain
    }
}
