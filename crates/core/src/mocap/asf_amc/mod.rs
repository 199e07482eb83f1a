//! The ASF/AMC reader (the Acclaim skeleton and motion files, the CMU database's native
//! format), into the same [`Motion`] as BVH, so that
//! [`world_positions`](super::kinematics::world_positions) gives the joint positions the
//! ASF/AMC definition gives.
//!
//! # What ASF/AMC means
//!
//! Each bone `b` has, in the rest pose and in world axes, a unit `direction` `d_b` and a
//! `length` `L_b`; an `axis` of three angles about X, Y and Z, applied in the order its
//! token gives (`XYZ`: X first) about fixed axes, which makes the rotation `C_b`; and
//! rotation `dof`s whose AMC values make `M_b`, again applied in their listed order about
//! fixed axes (`dof rx ry rz` is `M = Rz * Ry * Rx`; CMU's notes say the same of the root's
//! `order`). A bone starts where its parent ends, turns by
//! `W_b = W_parent * C_b * M_b * C_b^-1` and ends at `start + L_b * W_b * d_b`. The root has
//! no length: it sits at its `position` plus the AMC translation and turns by
//! `W_root = C_root * M_root * C_root^-1`, with `C_root` from its `orientation` (angles
//! applied in its `axis` order) and `M_root` from the rotations of its `order`.
//!
//! # How it maps to the motion type
//!
//! Every bone becomes a [`Joint`] with the bone's name, placed at the bone's *start*; the
//! root is the joint `root`. Rest frames stay aligned with the world axes, so a joint's
//! offset is its parent bone's `L * d` unrotated (zero for the bones that hang off the
//! root), a leaf bone gets an End Site at its own `L * d`, and a joint's local rotation is
//! `Q_b = C_b * M_b * C_b^-1`: the product of the `Q`s along the chain is then `W_b`.
//! Channels, per joint:
//!
//! * root translations: one `*position` channel per `T` in `order`, in that order, with
//!   value `position + t` (a position channel replaces the offset's component).
//! * rotations where `C_b` is the identity (`axis 0 0 0`; in CMU files the root, hips,
//!   spine, neck, head and clavicles): the AMC values pass through bit for bit, one
//!   channel per dof, in reverse dof order (fixed-axes `rx ry rz` is the intrinsic
//!   `Zrotation Yrotation Xrotation`).
//! * other rotations: three channels `Zrotation Yrotation Xrotation`, the Euler angles of
//!   `Q_b` (the order the CMU BVH conversions use). On the first frame the Y angle lies in
//!   [-90, 90] degrees; after that, of the two Euler triples of each rotation and their
//!   360-degree shifts, the one nearest the previous frame is taken, so channels do not
//!   wrap at +/-180.
//! * bones without rotation dofs get no channels.
//!
//! # Units and assumptions
//!
//! Lengths stay in the files' units: the `:units length` multiplier is checked but not
//! applied, so the numbers are those of the files and of the CMU BVH conversions (for CMU,
//! metres = units * 0.0254 / 0.45). Angles come out in degrees; `:units angle rad` (for
//! the ASF's angles and, unless the AMC says `:DEGREES`, the AMC's) and an AMC `:RADIANS`
//! are converted. An AMC has no frame rate: [`read`] assumes the CMU database's 120 Hz
//! ([`CMU_FRAME_TIME`]); [`read_with`] takes another. Names are matched exactly, keywords
//! in any case; `#` starts a comment; commas and parentheses count as spaces (as the
//! Acclaim definition says); CRLF, tabs and a UTF-8 byte-order mark are accepted.
//! Translation and length dofs on bones (`tx ty tz l`, which CMU files do not use) are
//! refused with an error that says so.
//!
//! # Robustness
//!
//! Malformed input gives [`Error::Parse`] with the 1-based line and a one-line message that
//! starts with `asf:` or `amc:`; it never panics. Sizes are bounded by [`Limits`] and
//! nothing is allocated from a count the files merely claim.

mod amc;
mod asf;
mod rotations;
mod skeleton;

use crate::error::{positive, Error, Result};
use crate::mocap::motion::{Axis, Motion};
use amc::*;
use asf::*;
use skeleton::*;

/// Seconds per AMC frame in the CMU database (captured at 120 Hz); AMC files do not say.
pub const CMU_FRAME_TIME: f64 = 1.0 / 120.0;

pub use crate::mocap::limits::Limits;

/// Reads an ASF skeleton and an AMC motion at the CMU frame rate ([`CMU_FRAME_TIME`]) and
/// default [`Limits`]. Lengths in ASF units, angles in degrees.
pub fn read(asf: &[u8], amc: &[u8]) -> Result<Motion> {
    read_with(asf, amc, CMU_FRAME_TIME, &Limits::default())
}

/// Reads an ASF skeleton and an AMC motion whose frames are `frame_time` seconds apart.
pub fn read_with(asf: &[u8], amc: &[u8], frame_time: f64, limits: &Limits) -> Result<Motion> {
    positive(|| "frame time".into(), frame_time)?;
    let asf_text = text(File::Asf, asf)?;
    let definition = AsfParser::new(limits).parse(asf_text)?;
    let (segments, tree) = build(&definition, limits, last_line(asf_text))?;
    let amc_text = text(File::Amc, amc)?;
    let values = AmcReader::new(&segments, &tree, definition.radians, limits).read(amc_text)?;
    let skeleton = skeleton(&segments, &tree);
    Motion::new(skeleton, frame_time, values).or_else(|e| err(File::Amc, last_line(amc_text), e))
}

// ---------------------------------------------------------------------------------------
// Lines and tokens

/// Which of the two files a message is about.
#[derive(Debug, Clone, Copy)]
pub(super) enum File {
    Asf,
    Amc,
}

pub(super) fn parse_error(file: File, line: usize, message: impl std::fmt::Display) -> Error {
    let tag = match file {
        File::Asf => "asf",
        File::Amc => "amc",
    };
    Error::Parse { line, message: format!("{tag}: {message}") }
}

pub(super) fn err<T>(file: File, line: usize, message: impl std::fmt::Display) -> Result<T> {
    Err(parse_error(file, line, message))
}

/// A token as it appears in a message: quoted, escaped (so the message stays one line) and
/// cut short (a garbage "token" can be megabytes long).
pub(super) fn shown(word: &str) -> String {
    match word.char_indices().nth(40) {
        Some((i, _)) => format!("{:?}...", &word[..i]),
        None => format!("{word:?}"),
    }
}

/// The file as text, without a byte-order mark.
pub(super) fn text(file: File, bytes: &[u8]) -> Result<&str> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).or_else(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        err(file, line, "not text (invalid UTF-8)")
    })
}

/// The number of the last line, where a truncated file is reported.
pub(super) fn last_line(text: &str) -> usize {
    text.lines().count().max(1)
}

/// The non-empty lines' tokens with their 1-based numbers. `#` starts a comment; commas
/// and parentheses separate tokens like spaces (the Acclaim definition says so; limits are
/// written `(-160.0 20.0)`).
pub(super) fn numbered(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.split('\n').enumerate().filter_map(|(i, line)| {
        let line = line.split('#').next().unwrap_or("");
        let words: Vec<&str> = line
            .split(|c: char| c.is_ascii_whitespace() || matches!(c, ',' | '(' | ')'))
            .filter(|w| !w.is_empty())
            .collect();
        (!words.is_empty()).then_some((i + 1, words))
    })
}

pub(super) fn number(file: File, line: usize, word: &str, what: &str) -> Result<f64> {
    match word.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => err(file, line, format!("{what} is not finite: {}", shown(word))),
        Err(_) => err(file, line, format!("{what} is not a number: {}", shown(word))),
    }
}

/// Exactly three numbers after a keyword.
pub(super) fn triple(line: usize, words: &[&str], what: &str) -> Result<[f64; 3]> {
    if words.len() != 4 {
        return err(File::Asf, line, format!("{what} needs 3 numbers, found {}", words.len() - 1));
    }
    Ok([
        number(File::Asf, line, words[1], what)?,
        number(File::Asf, line, words[2], what)?,
        number(File::Asf, line, words[3], what)?,
    ])
}

/// Exactly one number after a keyword.
pub(super) fn single(line: usize, words: &[&str], what: &str) -> Result<f64> {
    if words.len() != 2 {
        return err(File::Asf, line, format!("{what} needs 1 number, found {}", words.len() - 1));
    }
    number(File::Asf, line, words[1], what)
}

pub(super) fn axis_letter(c: char) -> Option<Axis> {
    match c.to_ascii_lowercase() {
        'x' => Some(Axis::X),
        'y' => Some(Axis::Y),
        'z' => Some(Axis::Z),
        _ => None,
    }
}

/// A rotation order such as `XYZ`: the three axes, each once.
pub(super) fn axis_order(line: usize, word: &str) -> Result<[Axis; 3]> {
    let axes: Vec<Axis> = word.chars().map_while(axis_letter).collect();
    match axes[..] {
        [a, b, c] if word.len() == 3 && a != b && b != c && a != c => Ok([a, b, c]),
        _ => err(File::Asf, line, format!("rotation order must be a permutation of XYZ, found {}", shown(word))),
    }
}
