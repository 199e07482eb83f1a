//! Assigning roles from the skeleton's topology and geometry, with names as hints.

use super::names::*;
use super::{Role, RoleMap, Side};
use crate::mocap::motion::{Channel, Motion, Skeleton};
use glam::DVec3;

// ---------------------------------------------------------------------------------------
// Assignment

/// Finds the roles of `motion`'s joints from its rest pose (the offsets, with End Sites)
/// and names; joints whose rotations are zero in every frame count as helpers where a
/// point holds several joints. See the module documentation for the method.
pub fn assign_roles(motion: &Motion) -> RoleMap {
    let skeleton = &motion.skeleton;
    let Some((pos, ends)) = rest_pose(skeleton) else { return RoleMap::new() };
    let carries_data = carries_data(motion);
    match Body::new(skeleton, pos, ends, carries_data) {
        Some(body) => body.assign(),
        None => RoleMap::new(),
    }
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

/// Minimum number of joints below a joint (itself included) for it to start a limb, the
/// spine or the head chain.
const MAJOR_DEPTH: usize = 3;

/// Joints closer than this fraction of the skeleton's size are at the same place.
const SAME_PLACE: f64 = 1e-4;

/// Two chains whose lengths are within this ratio are a left/right pair.
const MATCHED_PAIR: f64 = 0.75;

/// Weight of the knees' bend against the feet's direction when finding forward.
const KNEE_WEIGHT: f64 = 2.0;

/// A segment at least this fraction of a limb's longest is a long bone (thigh, shin,
/// upper arm, forearm), shorter ones are hand, foot, fingers, toes.
const LONG_BONE: f64 = 0.5;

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

/// The trunk: where the legs and the spine part, and where the arms and head part.
struct Trunk {
    pelvis: Option<usize>,
    legs: Option<(usize, [usize; 2])>,
    arms: Option<ArmHub>,
}

/// The chest, the first joints of the two arms and of the head chain.
struct ArmHub {
    hub: usize,
    arms: [usize; 2],
    head: Option<usize>,
}

/// One place along a limb: the joints there, in chain order.
struct Point {
    members: Vec<usize>,
    pos: DVec3,
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum Limb {
    Leg,
    Arm,
}

impl Limb {
    /// Roles from the body outwards, left then right. The leg's anchor (ankle) is the
    /// third, the arm's (wrist) the fourth.
    fn roles(self, side: Side) -> [Role; 4] {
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
    fn side_order(self) -> [usize; 4] {
        match self {
            Limb::Leg => [0, 1, 2, 3],
            Limb::Arm => [1, 2, 0, 3],
        }
    }
}

/// The joints of one limb, in the order of [`Limb::roles`].
type LimbJoints = [Option<usize>; 4];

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

    // --- trunk -----------------------------------------------------------------------

    fn is_helper(&self, j: usize) -> bool {
        self.hints[j].kind == Kind::Helper
    }

    /// Children that can start a limb, the spine or the head chain.
    fn majors(&self, j: usize) -> Vec<usize> {
        self.children[j].iter().copied().filter(|&c| self.depth[c] >= MAJOR_DEPTH && !self.is_helper(c)).collect()
    }

    /// Follows single major children from `start` to the first joint with two or more.
    fn first_branching(&self, start: usize) -> Option<(usize, Vec<usize>)> {
        let mut j = start;
        loop {
            let majors = self.majors(j);
            match majors.len() {
                0 => return None,
                1 => j = majors[0],
                _ => return Some((j, majors)),
            }
        }
    }

    fn trunk(&self) -> Trunk {
        let Some((j, majors)) = self.first_branching(0) else {
            return Trunk { pelvis: self.named_pelvis(0), legs: None, arms: None };
        };
        match self.legs_at(j, &majors) {
            Some((spine, legs)) => {
                let arms = self.first_branching(spine).and_then(|(hub, m)| self.arms_at(hub, &m, Some(j)));
                let pelvis = self.named_pelvis(j).or(Some(j));
                Trunk { pelvis, legs: Some((j, legs)), arms }
            }
            // No legs below: an upper-body skeleton whose first branching is the chest.
            None => {
                Trunk { pelvis: self.named_pelvis(j).or(Some(0)), legs: None, arms: self.arms_at(j, &majors, None) }
            }
        }
    }

    /// At a leg hub: the spine (largest subtree) and the two legs (of the other majors,
    /// the two that reach lowest). `None` unless the two legs are a matched pair (chains
    /// of about the same length), which tells a leg hub from the chest of an upper-body
    /// skeleton (arm, arm, head); lengths, unlike directions, hold in every pose.
    fn legs_at(&self, hub: usize, majors: &[usize]) -> Option<(usize, [usize; 2])> {
        if majors.len() < 3 {
            return None;
        }
        let spine = *majors.iter().max_by_key(|&&c| (self.size[c], std::cmp::Reverse(c)))?;
        let up = (self.centroid(spine) - self.pos[hub]).normalize_or_zero();
        let lowest = |c: usize| {
            self.subtree(c).into_iter().map(|j| (self.pos[j] - self.pos[hub]).dot(up)).fold(f64::INFINITY, f64::min)
        };
        let mut others: Vec<(f64, usize)> = majors.iter().filter(|&&c| c != spine).map(|&c| (lowest(c), c)).collect();
        others.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        let (a, b) = (others[0].1, others[1].1);
        self.matched_pair(hub, a, b).then_some((spine, [a.min(b), a.max(b)]))
    }

    /// Whether the chains from `hub` through `a` and `b` have about the same length, as
    /// left and right limbs do.
    fn matched_pair(&self, hub: usize, a: usize, b: usize) -> bool {
        let (la, lb) = (self.chain_length(hub, a), self.chain_length(hub, b));
        la.min(lb) >= MATCHED_PAIR * la.max(lb) && la > self.eps
    }

    /// Length of the path from `hub` along the chain that starts at `start`.
    fn chain_length(&self, hub: usize, start: usize) -> f64 {
        let chain = self.chain(start);
        std::iter::once(hub)
            .chain(chain.iter().copied())
            .zip(chain.iter().copied())
            .map(|(a, b)| self.pos[a].distance(self.pos[b]))
            .sum()
    }

    /// At an arm hub: the two arms and the head chain. With three or more majors the head
    /// chain is the one pointing most upwards (from `leg_hub`, else +Y); with two, both are
    /// arms and the head is the deepest other child.
    fn arms_at(&self, hub: usize, majors: &[usize], leg_hub: Option<usize>) -> Option<ArmHub> {
        let up = leg_hub
            .map(|l| (self.pos[hub] - self.pos[l]).normalize_or_zero())
            .filter(|u| *u != DVec3::ZERO)
            .unwrap_or(DVec3::Y);
        let upness = |c: usize| (self.centroid(c) - self.pos[hub]).normalize_or_zero().dot(up);
        let head = match majors.len() {
            0 | 1 => return None,
            2 => self.children[hub]
                .iter()
                .copied()
                .filter(|c| !majors.contains(c) && !self.is_helper(*c))
                .max_by_key(|&c| (self.depth[c], std::cmp::Reverse(c))),
            _ => majors.iter().copied().max_by(|&a, &b| upness(a).total_cmp(&upness(b)).then(b.cmp(&a))),
        };
        let rest: Vec<usize> = majors.iter().copied().filter(|&c| Some(c) != head).collect();
        let arms = self.farthest_pair(&rest)?;
        Some(ArmHub { hub, arms, head })
    }

    /// The two of `candidates` whose subtrees lie farthest apart.
    fn farthest_pair(&self, candidates: &[usize]) -> Option<[usize; 2]> {
        let mut best: Option<(f64, [usize; 2])> = None;
        for (i, &a) in candidates.iter().enumerate() {
            for &b in &candidates[i + 1..] {
                let d = self.centroid(a).distance(self.centroid(b));
                if best.is_none_or(|(bd, _)| d > bd) {
                    best = Some((d, [a, b]));
                }
            }
        }
        best.map(|(_, pair)| pair)
    }

    /// The joint from the root down to `hub` (inclusive) best named as the pelvis:
    /// `pelvis` before `hips`/`hip`.
    fn named_pelvis(&self, hub: usize) -> Option<usize> {
        let path = self.path_from_root(hub);
        let rank = |j: usize| match self.hints[j].kind {
            Kind::Pelvis if self.skeleton.joints[j].name.to_ascii_lowercase().contains("pelvis") => 2,
            Kind::Pelvis => 1,
            _ => 0,
        };
        path.into_iter().filter(|&j| rank(j) > 0).max_by_key(|&j| (rank(j), j))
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

    // --- limbs -----------------------------------------------------------------------

    /// The limb starting at `start` below `hub`: its joints in the order of
    /// [`Limb::roles`].
    fn limb(&self, hub: usize, start: usize, limb: Limb) -> LimbJoints {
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

    // --- sides -----------------------------------------------------------------------

    /// The character's left: `up x forward`, with up from the feet to the pelvis plus from
    /// the pelvis to the chest (either alone fails when bending over or lying), and
    /// forward from the feet (ankle to toe) and the knees (a bent knee juts forward of the
    /// line from hip to ankle; a raised foot may point anywhere). `None` when these do not
    /// tell.
    fn left_direction(&self, trunk: &Trunk, legs: Option<&[LimbJoints; 2]>) -> Option<DVec3> {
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
    fn put_pair(&self, map: &mut RoleMap, limb: Limb, pair: [LimbJoints; 2], left: Option<DVec3>) {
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

    // --- axis ------------------------------------------------------------------------

    fn put_axis(&self, map: &mut RoleMap, trunk: &Trunk) {
        let set = |map: &mut RoleMap, role: Role, joint: Option<usize>| {
            if let Some(j) = joint.filter(|&j| map.role_of(j).is_none()) {
                map.set(role, Some(j));
            }
        };
        set(map, Role::Pelvis, trunk.pelvis);
        let Some(arms) = &trunk.arms else { return };
        let spine = self.spine_path(arms.hub, trunk.pelvis);
        let head_chain = arms.head.map(|h| self.head_chain(h)).unwrap_or_default();
        let head = head_chain.last().copied();
        let mut neck = head_chain.first().copied().filter(|&n| Some(n) != head);
        let mut chest = Some(arms.hub);
        // 3ds Max Biped: the arms hang from the joint named neck, right below the head.
        if neck.is_none() && self.hints[arms.hub].kind == Kind::Neck && spine.len() >= 2 {
            neck = Some(arms.hub);
            chest = spine.last().copied();
        }
        set(map, Role::Spine, spine.first().copied().filter(|&s| Some(s) != chest));
        set(map, Role::Chest, chest);
        set(map, Role::Neck, neck);
        set(map, Role::Head, head);
    }

    /// Joints strictly between the pelvis (or, if the pelvis is not below it, the root)
    /// and the chest, from the bottom, helpers left out.
    fn spine_path(&self, chest: usize, pelvis: Option<usize>) -> Vec<usize> {
        let mut path = self.path_from_root(chest);
        path.pop();
        if let Some(i) = pelvis.and_then(|p| path.iter().position(|&j| j == p)) {
            path.drain(..=i);
        }
        path.retain(|&j| !self.is_helper(j));
        path
    }

    /// From the neck up to the head: to the joint named head, else to where the chain
    /// ends or branches (eyes, jaw).
    fn head_chain(&self, start: usize) -> Vec<usize> {
        let mut chain = vec![start];
        let mut j = start;
        loop {
            if self.hints[j].kind == Kind::Head {
                return chain;
            }
            let next: Vec<usize> = self.children[j].iter().copied().filter(|&c| !self.is_helper(c)).collect();
            if next.len() != 1 {
                break;
            }
            j = next[0];
            chain.push(j);
        }
        // No joint named head on the single path: look deeper for one before giving up.
        match self.subtree(start).into_iter().filter(|&k| self.hints[k].kind == Kind::Head).min() {
            Some(h) => self.path_from_root(h).into_iter().skip_while(|&k| k != start).collect(),
            None => chain,
        }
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
