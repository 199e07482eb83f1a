//! Hints from joint names: what kind of bone a name suggests, and which side.

use super::{Role, Side};

// ---------------------------------------------------------------------------------------
// Name hints

/// What a joint's name says it is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Kind {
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
pub(super) struct NameHint {
    pub(super) kind: Kind,
    pub(super) side: Option<Side>,
}

/// Words that mark a helper joint.
pub(super) const HELPER_WORDS: [&str; 8] = ["end", "nub", "twist", "roll", "site", "helper", "dummy", "null"];

/// Leading words of naming schemes that carry no meaning (`mixamorig:`, `Bip01 `).
pub(super) const PREFIX_WORDS: [&str; 5] = ["mixamorig", "bip", "character", "armature", "biped"];

/// Bone words of every convention, after lower-casing and removing separators and the
/// side.
pub(super) fn kind_of(base: &str, has_side: bool) -> Option<Kind> {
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
pub(super) fn name_hint(name: &str) -> NameHint {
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
pub(super) fn words(name: &str) -> Vec<String> {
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

pub(super) fn flush(words: &mut Vec<String>, word: &mut String) {
    if !word.is_empty() {
        words.push(std::mem::take(word));
    }
}

/// Drops `mixamorig`, `Bip01`, ... and the digits that follow them.
pub(super) fn drop_prefix_words(words: &mut Vec<String>) {
    let mut n = 0;
    while n < words.len()
        && (PREFIX_WORDS.contains(&words[n].as_str()) || n > 0 && words[n].bytes().all(|b| b.is_ascii_digit()))
    {
        n += 1;
    }
    words.drain(..n);
}

/// Removes the side from the words and returns it: a word `left`/`l`/`right`/`r`, a
/// leading `left`/`right` glued to the bone (`leftupleg`), or a leading `l`/`r` glued to a
/// known bone word (ASF's `lfemur`, `rhumerus`).
pub(super) fn take_side(words: &mut Vec<String>) -> Option<Side> {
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
pub(super) fn fits(role: Role, kind: Kind) -> bool {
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
// Names against roles

/// The roles in `map` whose joint's name says the other side (`LeftUpLeg` as `hip_r`):
/// (role, joint name) in role order. Empty when every side-named joint is on its named
/// side; joints whose names say no side are never listed.
pub fn side_conflicts(skeleton: &super::Skeleton, map: &super::RoleMap) -> Vec<(Role, String)> {
    let mut out: Vec<(Role, String)> = map
        .iter()
        .filter(|&(role, j)| {
            let named = name_hint(&skeleton.joints[j].name).side;
            role.side().is_some() && named.is_some() && named != role.side()
        })
        .map(|(role, j)| (role, skeleton.joints[j].name.clone()))
        .collect();
    out.sort_by_key(|(role, _)| *role);
    out
}
