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
//! and the geometry, and names are only hints:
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
//!    (ankle to toe, or to the ankle's End Site in the rest pose) plus the way the knees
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

use super::motion::{Channel, Motion, Skeleton};
use crate::error::{Error, Result};
use glam::DVec3;
use serde::Deserialize;
use std::collections::BTreeMap;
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

// ---------------------------------------------------------------------------------------
// Overrides from a TOML file

/// One entry of a roles file: `role` goes to `joint` (`None`: to no joint).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Override {
    /// The role.
    pub role: Role,
    /// Index of its joint in the skeleton, or `None` to leave the role without a joint.
    pub joint: Option<usize>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RolesFile {
    #[serde(default)]
    roles: BTreeMap<toml::Spanned<String>, toml::Spanned<String>>,
}

/// Reads a roles file: a `[roles]` table whose keys are role names and whose values are
/// joint names of `skeleton` (exact), or `""` for no joint. Returns the overrides in file
/// order. Errors ([`Error::Parse`], one line, with the 1-based line): malformed TOML,
/// anything but the `[roles]` table, a value that is not a string, an unknown role, an
/// unknown joint, a joint given to two roles.
pub fn roles_from_toml(text: &str, skeleton: &Skeleton) -> Result<Vec<Override>> {
    let file: RolesFile = toml::from_str(text).map_err(|e| toml_error(text, &e))?;
    let mut entries: Vec<_> = file.roles.into_iter().collect();
    // The map is sorted by name; report and apply in file order instead.
    entries.sort_by_key(|(key, _)| key.span().start);
    let mut overrides: Vec<Override> = Vec::with_capacity(entries.len());
    for (key, value) in entries {
        let line = line_at(text, key.span().start);
        let role =
            Role::parse(key.get_ref()).ok_or_else(|| Error::Parse { line, message: unknown_role_message(key.get_ref()) })?;
        let joint = joint_by_name(skeleton, value.get_ref(), role, line)?;
        if let Some(other) = overrides.iter().find(|o| joint.is_some() && o.joint == joint) {
            let message = format!("joint `{}` given to both {} and {}", value.get_ref().escape_debug(), other.role, role);
            return Err(Error::Parse { line, message });
        }
        overrides.push(Override { role, joint });
    }
    Ok(overrides)
}

/// Applies `overrides` in order (see [`RoleMap::set`]).
pub fn apply_overrides(map: &mut RoleMap, overrides: &[Override]) {
    for o in overrides {
        map.set(o.role, o.joint);
    }
}

fn joint_by_name(skeleton: &Skeleton, name: &str, role: Role, line: usize) -> Result<Option<usize>> {
    if name.is_empty() {
        return Ok(None);
    }
    match skeleton.index_of(name) {
        Some(j) => Ok(Some(j)),
        None => Err(Error::Parse { line, message: format!("unknown joint `{}` for role {role}", name.escape_debug()) }),
    }
}

fn toml_error(text: &str, e: &toml::de::Error) -> Error {
    let line = e.span().map_or(1, |s| line_at(text, s.start));
    // toml's messages can span lines; ours are one line.
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    Error::Parse { line, message: format!("roles file: {message}") }
}

/// 1-based line of byte `offset` in `text`.
fn line_at(text: &str, offset: usize) -> usize {
    let end = offset.min(text.len());
    1 + text.as_bytes()[..end].iter().filter(|&&b| b == b'\n').count()
}

// ---------------------------------------------------------------------------------------
// Name hints

/// What a joint's name says it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
    Pelvis,
    Spine,
    Chest,
    Neck,
    Head,
    Clavicle,
    /// "Shoulder": the clavicle in some conventions, the upper arm in others.
    Shoulder,
    UpperArm,
    Forearm,
    Hand,
    Thigh,
    Shin,
    Foot,
    Toe,
    /// The pelvis-side link to the thigh (CMU's `LHipJoint`, ASF's `lhipjoint`).
    HipJoint,
    /// Twist, roll, end and similar joints: never a role, and not a point of a chain.
    Helper,
    Other,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct NameHint {
    kind: Kind,
    side: Option<Side>,
}

/// Words that mark a helper joint.
const HELPER_WORDS: [&str; 8] = ["end", "nub", "twist", "roll", "site", "helper", "dummy", "null"];

/// Leading words of naming schemes that carry no meaning (`mixamorig:`, `Bip01 `).
const PREFIX_WORDS: [&str; 5] = ["mixamorig", "bip", "character", "armature", "biped"];

/// Bone words of every convention, after lower-casing and removing separators and the
/// side.
fn kind_of(base: &str, has_side: bool) -> Option<Kind> {
    let kind = match base {
        "pelvis" | "hips" => Kind::Pelvis,
        // Daz's "hip" is the pelvis; 3dsMax's "LeftHip" is the thigh.
        "hip" if has_side => Kind::Thigh,
        "hip" => Kind::Pelvis,
        "spine" | "abdomen" | "lowerback" | "upperback" | "waist" | "torso" | "back" | "lowerspine" => Kind::Spine,
        "chest" | "thorax" | "upperchest" | "ribcage" | "upperspine" => Kind::Chest,
        "neck" | "lowerneck" | "upperneck" => Kind::Neck,
        "head" => Kind::Head,
        "clavicle" | "collar" | "collarbone" | "clav" => Kind::Clavicle,
        "shoulder" => Kind::Shoulder,
        "arm" | "upperarm" | "humerus" | "shldr" | "uparm" | "bicep" => Kind::UpperArm,
        "forearm" | "lowerarm" | "radius" | "elbow" | "ulna" | "lowarm" => Kind::Forearm,
        "hand" | "wrist" => Kind::Hand,
        "upleg" | "upperleg" | "thigh" | "femur" => Kind::Thigh,
        "leg" | "lowerleg" | "shin" | "tibia" | "knee" | "calf" | "lowleg" => Kind::Shin,
        "foot" | "ankle" => Kind::Foot,
        "toe" | "toes" | "toebase" | "ball" => Kind::Toe,
        "hipjoint" => Kind::HipJoint,
        _ => return None,
    };
    Some(kind)
}

/// Reads the hint of a joint name: case-insensitive, separators, camelCase, digits and
/// prefixes (`mixamorig:`, `Bip01 `) ignored.
fn name_hint(name: &str) -> NameHint {
    let mut words = words(name);
    drop_prefix_words(&mut words);
    if words.iter().any(|w| HELPER_WORDS.contains(&w.as_str())) {
        return NameHint { kind: Kind::Helper, side: None };
    }
    let side = take_side(&mut words);
    let base: String = words.iter().filter(|w| !w.bytes().all(|b| b.is_ascii_digit())).map(String::as_str).collect();
    let kind = kind_of(&base, side.is_some()).unwrap_or(Kind::Other);
    NameHint { kind, side }
}

/// Lower-case words of a name: split at separators, at lower-to-upper case changes
/// (`LeftUpLeg`), before the last capital of a run (`LHipJoint`: `L`, `Hip`, `Joint`) and
/// between letters and digits. A namespace (`mixamorig:`, `Armature|`) is dropped.
fn words(name: &str) -> Vec<String> {
    let name = name.rsplit([':', '|']).next().unwrap_or(name);
    let chars: Vec<char> = name.chars().collect();
    let mut words = Vec::new();
    let mut word = String::new();
    for (i, &c) in chars.iter().enumerate() {
        if !c.is_alphanumeric() {
            flush(&mut words, &mut word);
            continue;
        }
        let prev = if i > 0 { chars[i - 1] } else { ' ' };
        let next = chars.get(i + 1).copied().unwrap_or(' ');
        let case_break = c.is_uppercase() && (prev.is_lowercase() || prev.is_uppercase() && next.is_lowercase());
        let digit_break = prev.is_alphanumeric() && (c.is_ascii_digit() != prev.is_ascii_digit());
        if case_break || digit_break {
            flush(&mut words, &mut word);
        }
        word.extend(c.to_lowercase());
    }
    flush(&mut words, &mut word);
    words
}

fn flush(words: &mut Vec<String>, word: &mut String) {
    if !word.is_empty() {
        words.push(std::mem::take(word));
    }
}

/// Drops `mixamorig`, `Bip01`, ... and the digits that follow them.
fn drop_prefix_words(words: &mut Vec<String>) {
    let mut n = 0;
    while n < words.len() && (PREFIX_WORDS.contains(&words[n].as_str()) || n > 0 && words[n].bytes().all(|b| b.is_ascii_digit()))
    {
        n += 1;
    }
    words.drain(..n);
}

/// Removes the side from the words and returns it: a word `left`/`l`/`right`/`r`, a
/// leading `left`/`right` glued to the bone (`leftupleg`), or a leading `l`/`r` glued to a
/// known bone word (ASF's `lfemur`, `rhumerus`).
fn take_side(words: &mut Vec<String>) -> Option<Side> {
    let side_of = |w: &str| match w {
        "left" | "l" => Some(Side::Left),
        "right" | "r" => Some(Side::Right),
        _ => None,
    };
    if let Some(i) = words.iter().position(|w| side_of(w).is_some()) {
        let side = side_of(&words.remove(i));
        return side;
    }
    let first = words.first()?.clone();
    for (prefix, side) in [("left", Side::Left), ("right", Side::Right), ("l", Side::Left), ("r", Side::Right)] {
        if let Some(rest) = first.strip_prefix(prefix) {
            let glued_word = prefix.len() > 1 && !rest.is_empty();
            let glued_letter = prefix.len() == 1 && kind_of(rest, true).is_some();
            if glued_word || glued_letter {
                words[0] = rest.to_string();
                return Some(side);
            }
        }
    }
    None
}

/// The kinds of name that fit a role.
fn fits(role: Role, kind: Kind) -> bool {
    let kinds: &[Kind] = match role {
        Role::Pelvis => &[Kind::Pelvis],
        Role::Spine => &[Kind::Spine],
        Role::Chest => &[Kind::Chest],
        Role::Neck => &[Kind::Neck],
        Role::Head => &[Kind::Head],
        Role::HipL | Role::HipR => &[Kind::Thigh],
        Role::KneeL | Role::KneeR => &[Kind::Shin],
        Role::AnkleL | Role::AnkleR => &[Kind::Foot],
        Role::ToeL | Role::ToeR => &[Kind::Toe],
        Role::ClavicleL | Role::ClavicleR => &[Kind::Clavicle, Kind::Shoulder],
        Role::ShoulderL | Role::ShoulderR => &[Kind::UpperArm, Kind::Shoulder],
        Role::ElbowL | Role::ElbowR => &[Kind::Forearm],
        Role::WristL | Role::WristR => &[Kind::Hand],
    };
    kinds.contains(&kind)
}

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
    let ends = skeleton.joints.iter().zip(&pos).map(|(joint, &p)| joint.end_site.map(|e| p + DVec3::from_array(e))).collect();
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
                matches!(c, Channel::Rotation(_)) && (frames == 0 || (0..frames).any(|f| motion.frame(f)[start + k] != 0.0))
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
            (Some(l), Some(r)) => Some(self.pos[l] - self.pos[r]).filter(|d| d.length() > self.eps).map(DVec3::normalize),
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
            None => Trunk { pelvis: self.named_pelvis(j).or(Some(0)), legs: None, arms: self.arms_at(j, &majors, None) },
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
        let lowest =
            |c: usize| self.subtree(c).into_iter().map(|j| (self.pos[j] - self.pos[hub]).dot(up)).fold(f64::INFINITY, f64::min);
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
        let up =
            leg_hub.map(|l| (self.pos[hub] - self.pos[l]).normalize_or_zero()).filter(|u| *u != DVec3::ZERO).unwrap_or(DVec3::Y);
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
        let Some(a) = self.name_anchor(&points, &filled, limb).or_else(branched).or_else(|| length_anchor(&points, &filled))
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
        let t = if line.length_squared() > 0.0 { ((knee - hip).dot(line) / line.length_squared()).clamp(0.0, 1.0) } else { 0.0 };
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
        let offsets = || limb.side_order().into_iter().filter_map(|k| Some(self.pos[pair[0][k]?] - self.pos[pair[1][k]?]));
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
