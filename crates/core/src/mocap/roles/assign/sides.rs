//! Step 3, left and right from geometry: left is `up x forward`, up from the ankles to
//! the pelvis and from the pelvis to the chest, forward the way the feet point and the
//! knees bend; the arms follow the hips' left-right line. Only where that cannot be
//! measured do the names decide, and failing those the side with larger x.

use super::limbs::{Limb, LimbJoints};
use super::trunk::Trunk;
use super::{Body, SAME_PLACE};
use crate::mocap::roles::{RoleMap, Side};
use glam::DVec3;

/// Weight of the knees' bend against the feet's direction when finding forward.
const KNEE_WEIGHT: f64 = 2.0;

impl Body<'_> {
    /// The character's left: `up x forward`, with up from the feet to the pelvis plus from
    /// the pelvis to the chest (either alone fails when bending over or lying), and
    /// forward from the feet (ankle to toe) and the knees (a bent knee juts forward of the
    /// line from hip to ankle; a raised foot may point anywhere). `None` when these do not
    /// tell.
    pub(super) fn left_direction(&self, trunk: &Trunk, legs: Option<&[LimbJoints; 2]>) -> Option<DVec3> {
        let legs = legs?;
        let pelvis = self.pos[trunk.pelvis?];
        let ankles: Vec<DVec3> = legs.iter().filter_map(|l| l[2]).map(|j| self.pos[j]).collect();
        let mut up = DVec3::ZERO;
        if !ankles.is_empty() {
            up += (pelvis - ankles.iter().sum::<DVec3>() / ankles.len() as f64).normalize_or_zero();
        }
        if let Some(a) = &trunk.arms {
            up += (self.pos[a.hub] - pelvis).normalize_or_zero();
        }
        let up = up.normalize_or_zero();
        let feet: DVec3 = legs.iter().filter_map(|l| self.foot_direction(l)).sum();
        let knees: DVec3 = legs.iter().filter_map(|l| self.knee_bend(l)).sum();
        let forward = feet + KNEE_WEIGHT * knees;
        let forward = forward - up * forward.dot(up);
        let left = up.cross(forward).normalize_or_zero();
        (left != DVec3::ZERO && forward.length() > SAME_PLACE).then_some(left)
    }

    /// Unit vector from ankle to toe, or to the ankle's End Site.
    fn foot_direction(&self, leg: &LimbJoints) -> Option<DVec3> {
        let ankle = leg[2]?;
        let tip = leg[3].map(|t| self.pos[t]).or(self.ends[ankle])?;
        Some((tip - self.pos[ankle]).normalize_or_zero())
    }

    /// How far, and which way, the knee lies off the line from hip to ankle, per unit of
    /// thigh length: zero for a straight leg, towards the front for a bent one.
    fn knee_bend(&self, leg: &LimbJoints) -> Option<DVec3> {
        let (hip, knee, ankle) = (self.pos[leg[0]?], self.pos[leg[1]?], self.pos[leg[2]?]);
        let line = ankle - hip;
        let t = if line.length_squared() > 0.0 {
            ((knee - hip).dot(line) / line.length_squared()).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let thigh = knee.distance(hip);
        (thigh > self.eps).then(|| (knee - (hip + t * line)) / thigh)
    }

    /// Puts a pair of limbs into `map`, each on its side.
    pub(super) fn put_pair(&self, map: &mut RoleMap, limb: Limb, pair: [LimbJoints; 2], left: Option<DVec3>) {
        let first_is_left = self.first_is_left(limb, &pair, left);
        for (k, joints) in pair.iter().enumerate() {
            let side = if (k == 0) == first_is_left { Side::Left } else { Side::Right };
            for (role, joint) in limb.roles(side).into_iter().zip(joints) {
                if let Some(j) = *joint {
                    map.set(role, Some(j));
                }
            }
        }
    }

    /// Geometry first (which limb lies further along `left`), then the names, then x.
    fn first_is_left(&self, limb: Limb, pair: &[LimbJoints; 2], left: Option<DVec3>) -> bool {
        let offsets =
            || limb.side_order().into_iter().filter_map(|k| Some(self.pos[pair[0][k]?] - self.pos[pair[1][k]?]));
        if let Some(left) = left {
            if let Some(d) = offsets().map(|d| d.dot(left)).find(|d| d.abs() > self.eps) {
                return d > 0.0;
            }
        }
        let (a, b) = (self.named_side(&pair[0]), self.named_side(&pair[1]));
        if a != b {
            return a == Some(Side::Left) || b == Some(Side::Right);
        }
        offsets().map(|d| d.x).find(|x| x.abs() > self.eps).is_none_or(|x| x > 0.0)
    }

    /// The side most of a limb's joint names give.
    fn named_side(&self, joints: &LimbJoints) -> Option<Side> {
        let sides = joints.iter().flatten().filter_map(|&j| self.hints[j].side);
        let (l, r) = sides.fold((0, 0), |(l, r), s| if s == Side::Left { (l + 1, r) } else { (l, r + 1) });
        match l.cmp(&r) {
            std::cmp::Ordering::Greater => Some(Side::Left),
            std::cmp::Ordering::Less => Some(Side::Right),
            std::cmp::Ordering::Equal => None,
        }
    }
}
