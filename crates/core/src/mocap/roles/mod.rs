//! Skeleton roles: which joint is the pelvis, the spine, chest, neck and head, and on each
//! side the hip, knee, ankle, toe, clavicle, shoulder, elbow and wrist.
//!
//! Role names are the controller names (`hip_l` is the thigh joint whose rotation is hip
//! flexion, `shoulder_l` the upper-arm joint, `clavicle_l` the collar).
//!
//! # How roles are found
//!
//! Names alone cannot be trusted: `LeftShoulder` is the clavicle in the CMU
//! MotionBuilder-friendly and Mixamo skeletons and the upper arm in the CMU
//! 3dsMax-friendly one, constant helper joints (`LHipJoint`) sit where no role is, and a
//! mirrored file can call the right leg "Left". So the structure comes from the topology
//! and the geometry, and names are only hints. The geometry is that of the captured
//! poses (15 frames spread over the clip vote; the rest pose only without frames), since
//! a file may write each joint's local frame any way it likes and its rest pose need not
//! be a standing figure; [`side_conflicts`] lists the joints whose names say the other
//! side from the one the motion gives:
//!
//! 1. **Trunk.** From the root, walk down while a joint has a single *major* child (one
//!    with at least three joints below it, counting itself). The first joint with three or
//!    more major children is the leg hub: the child with the largest subtree is the spine,
//!    of the others the two that reach lowest are the legs, provided they are a matched
//!    pair (chains of about the same length; lengths, unlike directions, hold in every
//!    pose). Walking up the spine the same way, the first joint with two or more major
//!    children is the arm hub (the chest): the child that points most upwards is the head
//!    chain, the two others are the arms. Without legs, the first branching joint is
//!    taken as the chest of an upper-body skeleton.
//! 2. **Limb chains.** Each limb is the path from the hub down its deepest children to a
//!    leaf. Joints named as helpers (`twist`, `roll`, `end`, `nub`, ...) are dropped, and
//!    consecutive joints at the same place (zero offsets, e.g. `LHipJoint` at the hips,
//!    `LeftFingerBase` at the hand) form one *point*. The limb's end is anchored at the
//!    ankle (leg) or wrist (arm), with at least two points before it: the first point named
//!    as a foot/ankle or hand/wrist; else, for an arm, the first point where the chain
//!    branches (the fingers); else the distal end of the last *long* segment (at least half
//!    the limb's longest; feet, hands, toes and fingers are short, and a leaf's End Site
//!    does not count). From the anchor, points are counted back towards the body: knee and
//!    hip, or elbow, shoulder and clavicle; the point after the ankle is the toe. Points
//!    further up the chain (the pelvis-side `LHipJoint`) get no role.
//! 3. **Left and right** come from geometry: up is the sum of the directions from the
//!    ankles to the pelvis and from the pelvis to the chest, forward the way the feet point
//!    (ankle to toe, or to the ankle's End Site) plus the way the knees
//!    bend, and left is `up x forward` (right-handed axes, as in BVH). Of the two legs, the
//!    one whose hip lies further along left is the left leg. The arms follow the hips'
//!    left-right line (the spine cannot twist half a turn, while the chest may face away
//!    from the feet). Only when that cannot be measured (no legs, or degenerate geometry)
//!    do the names' "Left"/"Right" decide, and failing those the side with larger x.
//! 4. **Axis.** Pelvis: the joint between the root and the leg hub named pelvis or hips,
//!    else the leg hub. Spine: the first joint above the pelvis on the way to the chest.
//!    Chest: the arm hub. Neck: the first joint of the head chain. Head: the joint of the
//!    head chain named head, else where the chain ends or branches (eyes, jaw). (3ds Max
//!    Biped hangs the arms from the joint named neck: then that is the neck, and the joint
//!    below it the chest.)
//!
//! Where a point holds several joints, the one whose name fits the role is taken, else the
//! first that carries motion data, else the first.
//!
//! A roles file (TOML) overrides single roles:
//!
//! ```toml
//! [roles]
//! knee_l = "LeftLeg"
//! neck = ""          # no joint for this role
//! ```

mod assign;
mod names;
mod overrides;

pub use assign::{assign_roles, assign_roles_in_pose};
pub use names::side_conflicts;
pub use overrides::{apply_overrides, roles_from_toml, Override};

use super::motion::Skeleton;
use crate::error::{Error, Result};
use std::fmt;
use std::str::FromStr;

// ---------------------------------------------------------------------------------------
// Roles

/// Left or right, from the character's point of view.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Side {
    /// The character's left.
    Left,
    /// The character's right.
    Right,
}

/// What a joint does in the body. The snake_case [`name`](Role::name)s are the controller
/// names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Role {
    /// The root of the body's motion (hips).
    Pelvis,
    /// The lowest spine joint above the pelvis.
    Spine,
    /// The joint the arms hang from.
    Chest,
    /// The lowest neck joint.
    Neck,
    /// The head.
    Head,
    /// Left thigh joint (its rotation is hip flexion).
    HipL,
    /// Left shin joint (knee).
    KneeL,
    /// Left foot joint (ankle).
    AnkleL,
    /// Left toe joint.
    ToeL,
    /// Left collar.
    ClavicleL,
    /// Left upper-arm joint.
    ShoulderL,
    /// Left forearm joint (elbow).
    ElbowL,
    /// Left hand joint (wrist).
    WristL,
    /// Right thigh joint.
    HipR,
    /// Right shin joint.
    KneeR,
    /// Right foot joint.
    AnkleR,
    /// Right toe joint.
    ToeR,
    /// Right collar.
    ClavicleR,
    /// Right upper-arm joint.
    ShoulderR,
    /// Right forearm joint.
    ElbowR,
    /// Right hand joint.
    WristR,
}

const ROLE_NAMES: [&str; Role::COUNT] = [
    "pelvis",
    "spine",
    "chest",
    "neck",
    "head",
    "hip_l",
    "knee_l",
    "ankle_l",
    "toe_l",
    "clavicle_l",
    "shoulder_l",
    "elbow_l",
    "wrist_l",
    "hip_r",
    "knee_r",
    "ankle_r",
    "toe_r",
    "clavicle_r",
    "shoulder_r",
    "elbow_r",
    "wrist_r",
];

impl Role {
    /// Number of roles.
    pub const COUNT: usize = 21;

    /// Every role, in the fixed order used to list them: the axis from pelvis to head,
    /// then the left leg and arm, then the right leg and arm.
    pub const ALL: [Role; Role::COUNT] = [
        Role::Pelvis,
        Role::Spine,
        Role::Chest,
        Role::Neck,
        Role::Head,
        Role::HipL,
        Role::KneeL,
        Role::AnkleL,
        Role::ToeL,
        Role::ClavicleL,
        Role::ShoulderL,
        Role::ElbowL,
        Role::WristL,
        Role::HipR,
        Role::KneeR,
        Role::AnkleR,
        Role::ToeR,
        Role::ClavicleR,
        Role::ShoulderR,
        Role::ElbowR,
        Role::WristR,
    ];

    /// Position in [`Role::ALL`].
    pub fn index(self) -> usize {
        self as usize
    }

    /// The snake_case name, e.g. `knee_l`.
    pub fn name(self) -> &'static str {
        ROLE_NAMES[self.index()]
    }

    /// The role called `name` (as [`name`](Role::name) gives it, in any case).
    pub fn parse(name: &str) -> Option<Role> {
        let name = name.trim();
        Role::ALL.into_iter().find(|r| r.name().eq_ignore_ascii_case(name))
    }

    /// The side of a limb role; `None` for the axis (pelvis to head).
    pub fn side(self) -> Option<Side> {
        match self.index() {
            5..=12 => Some(Side::Left),
            13.. => Some(Side::Right),
            _ => None,
        }
    }

    /// The same role on the other side (the axis roles are their own mirror).
    pub fn mirrored(self) -> Role {
        match self.side() {
            Some(Side::Left) => Role::ALL[self.index() + 8],
            Some(Side::Right) => Role::ALL[self.index() - 8],
            None => self,
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Role {
    type Err = Error;

    fn from_str(s: &str) -> Result<Role> {
        Role::parse(s).ok_or_else(|| Error::Invalid(unknown_role_message(s)))
    }
}

fn unknown_role_message(name: &str) -> String {
    format!("unknown role `{}` (expected one of: {})", name.escape_debug(), ROLE_NAMES.join(" "))
}

// ---------------------------------------------------------------------------------------
// The map

/// Which joint (by index in the skeleton) has each role: at most one joint per role and
/// at most one role per joint.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct RoleMap {
    joints: [Option<usize>; Role::COUNT],
}

impl RoleMap {
    /// A map with no roles.
    pub fn new() -> RoleMap {
        RoleMap::default()
    }

    /// The joint with `role`.
    pub fn get(&self, role: Role) -> Option<usize> {
        self.joints[role.index()]
    }

    /// The role of joint `joint`.
    pub fn role_of(&self, joint: usize) -> Option<Role> {
        Role::ALL.into_iter().find(|&r| self.get(r) == Some(joint))
    }

    /// Gives `role` to `joint` (`None`: to no joint). A joint has one role, so any other
    /// role `joint` had is cleared.
    pub fn set(&mut self, role: Role, joint: Option<usize>) {
        if let Some(j) = joint {
            if let Some(previous) = self.role_of(j) {
                self.joints[previous.index()] = None;
            }
        }
        self.joints[role.index()] = joint;
    }

    /// The roles found and their joints, in the order of [`Role::ALL`].
    pub fn iter(&self) -> impl Iterator<Item = (Role, usize)> + '_ {
        Role::ALL.into_iter().filter_map(|r| self.get(r).map(|j| (r, j)))
    }

    /// Number of roles found.
    pub fn len(&self) -> usize {
        self.joints.iter().flatten().count()
    }

    /// True when no role is found.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The roles found and their joints' names in `skeleton`, in the order of
    /// [`Role::ALL`] (for reports such as the `roles` of the inspect JSON). Joints the
    /// skeleton does not have are left out.
    pub fn named<'s>(&self, skeleton: &'s Skeleton) -> Vec<(Role, &'s str)> {
        self.iter().filter_map(|(r, j)| skeleton.joints.get(j).map(|joint| (r, joint.name.as_str()))).collect()
    }

    /// Applies the overrides of a roles file (see [`roles_from_toml`]).
    pub fn apply_toml(&mut self, text: &str, skeleton: &Skeleton) -> Result<()> {
        let overrides = roles_from_toml(text, skeleton)?;
        apply_overrides(self, &overrides);
        Ok(())
    }
}
