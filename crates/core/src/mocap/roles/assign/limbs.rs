//! Step 2, the limb chains: each limb the path from its hub down the deepest children,
//! helpers dropped and joints at one place merged into a point; anchored at the ankle
//! or wrist (by name, else where an arm branches into fingers, else after the last long
//! segment), the other roles counted back towards the body from the anchor.

use super::Body;
use crate::mocap::roles::names::{fits, Kind};
use crate::mocap::roles::{Role, Side};
use glam::DVec3;

/// A segment at least this fraction of a limb's longest is a long bone (thigh, shin,
/// upper arm, forearm), shorter ones are hand, foot, fingers, toes.
const LONG_BONE: f64 = 0.5;

/// One place along a limb: the joints there, in chain order.
struct Point {
    members: Vec<usize>,
    pos: DVec3,
}

#[derive(Clone, Copy, PartialEq, Eq)]
pub(super) enum Limb {
    Leg,
    Arm,
}

impl Limb {
    /// Roles from the body outwards, left then right. The leg's anchor (ankle) is the
    /// third, the arm's (wrist) the fourth.
    pub(super) fn roles(self, side: Side) -> [Role; 4] {
        match (self, side) {
            (Limb::Leg, Side::Left) => [Role::HipL, Role::KneeL, Role::AnkleL, Role::ToeL],
            (Limb::Leg, Side::Right) => [Role::HipR, Role::KneeR, Role::AnkleR, Role::ToeR],
            (Limb::Arm, Side::Left) => [Role::ClavicleL, Role::ShoulderL, Role::ElbowL, Role::WristL],
            (Limb::Arm, Side::Right) => [Role::ClavicleR, Role::ShoulderR, Role::ElbowR, Role::WristR],
        }
    }

    fn anchor_kind(self) -> Kind {
        match self {
            Limb::Leg => Kind::Foot,
            Limb::Arm => Kind::Hand,
        }
    }

    /// Order in which the limb's joints are compared to tell left from right: the hip,
    /// or the shoulder, first (they stay on their side in any pose).
    pub(super) fn side_order(self) -> [usize; 4] {
        match self {
            Limb::Leg => [0, 1, 2, 3],
            Limb::Arm => [1, 2, 0, 3],
        }
    }
}

/// The joints of one limb, in the order of [`Limb::roles`].
pub(super) type LimbJoints = [Option<usize>; 4];

impl Body<'_> {
    /// The limb starting at `start` below `hub`: its joints in the order of
    /// [`Limb::roles`].
    pub(super) fn limb(&self, hub: usize, start: usize, limb: Limb) -> LimbJoints {
        let points = self.points(hub, &self.chain(start));
        // Indices of the points that hold joints (the first may hold only the hub).
        let filled: Vec<usize> = (0..points.len()).filter(|&i| !points[i].members.is_empty()).collect();
        let branched = || (limb == Limb::Arm).then(|| self.branch_anchor(&points, &filled)).flatten();
        let Some(a) =
            self.name_anchor(&points, &filled, limb).or_else(branched).or_else(|| length_anchor(&points, &filled))
        else {
            return [None; 4];
        };
        let at = |k: Option<usize>| k.and_then(|k| filled.get(k)).map(|&i| &points[i]);
        let slots = match limb {
            Limb::Leg => [Some(a - 2), Some(a - 1), Some(a), Some(a + 1)],
            Limb::Arm => [a.checked_sub(3), Some(a - 2), Some(a - 1), Some(a)],
        };
        let roles = limb.roles(Side::Left);
        std::array::from_fn(|k| at(slots[k]).map(|p| self.pick(p, roles[k])))
    }

    /// The places along `chain`, starting with the hub's (which holds chain joints only if
    /// they sit at the hub).
    fn points(&self, hub: usize, chain: &[usize]) -> Vec<Point> {
        let mut points = vec![Point { members: Vec::new(), pos: self.pos[hub] }];
        for &j in chain {
            match points.last_mut() {
                Some(last) if last.pos.distance(self.pos[j]) <= self.eps => last.members.push(j),
                _ => points.push(Point { members: vec![j], pos: self.pos[j] }),
            }
        }
        points
    }

    /// Index in `filled` of the first point named as the limb's anchor (foot, hand) with
    /// room for the two roles above it.
    fn name_anchor(&self, points: &[Point], filled: &[usize], limb: Limb) -> Option<usize> {
        (2..filled.len()).find(|&k| points[filled[k]].members.iter().any(|&j| self.hints[j].kind == limb.anchor_kind()))
    }

    /// Index in `filled` of the first point where the chain branches (the fingers spread
    /// from the hand), with room for the two roles above it.
    fn branch_anchor(&self, points: &[Point], filled: &[usize]) -> Option<usize> {
        let branches = |j: usize| self.children[j].iter().filter(|&&c| !self.is_helper(c)).count() >= 2;
        (2..filled.len()).find(|&k| points[filled[k]].members.iter().any(|&j| branches(j)))
    }

    /// The joint of `point` for `role`: the one named for it, else the first carrying
    /// data, else the first.
    fn pick(&self, point: &Point, role: Role) -> usize {
        let m = &point.members;
        let named = m.iter().copied().find(|&j| fits(role, self.hints[j].kind));
        named.or_else(|| m.iter().copied().find(|&j| self.carries_data[j])).unwrap_or(m[0])
    }
}

/// Index in `filled` of the point at the distal end of the last long segment (the ankle
/// after the shin, the wrist after the forearm), with room for the two roles above it.
fn length_anchor(points: &[Point], filled: &[usize]) -> Option<usize> {
    let segments: Vec<f64> = points.windows(2).map(|w| w[0].pos.distance(w[1].pos)).collect();
    let longest = segments.iter().copied().fold(0.0, f64::max);
    if filled.len() < 3 || longest <= 0.0 {
        return None;
    }
    let last_long = segments.iter().rposition(|&s| s >= LONG_BONE * longest)?;
    let anchor = filled.iter().position(|&i| i == last_long + 1)?;
    Some(anchor.max(2))
}
