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

use crate::error::{positive, Error, Result};
use crate::math;
use crate::mocap::kinematics::axis_rotation;
use crate::mocap::motion::{Axis, Channel, Joint, Motion, Skeleton};
use glam::{DMat3, DQuat, DVec3};
use std::collections::HashMap;
use std::f64::consts::{PI, TAU};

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
enum File {
    Asf,
    Amc,
}

fn parse_error(file: File, line: usize, message: impl std::fmt::Display) -> Error {
    let tag = match file {
        File::Asf => "asf",
        File::Amc => "amc",
    };
    Error::Parse { line, message: format!("{tag}: {message}") }
}

fn err<T>(file: File, line: usize, message: impl std::fmt::Display) -> Result<T> {
    Err(parse_error(file, line, message))
}

/// A token as it appears in a message: quoted, escaped (so the message stays one line) and
/// cut short (a garbage "token" can be megabytes long).
fn shown(word: &str) -> String {
    match word.char_indices().nth(40) {
        Some((i, _)) => format!("{:?}...", &word[..i]),
        None => format!("{word:?}"),
    }
}

/// The file as text, without a byte-order mark.
fn text(file: File, bytes: &[u8]) -> Result<&str> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes).or_else(|e| {
        let line = 1 + bytes[..e.valid_up_to()].iter().filter(|&&b| b == b'\n').count();
        err(file, line, "not text (invalid UTF-8)")
    })
}

/// The number of the last line, where a truncated file is reported.
fn last_line(text: &str) -> usize {
    text.lines().count().max(1)
}

/// The non-empty lines' tokens with their 1-based numbers. `#` starts a comment; commas
/// and parentheses separate tokens like spaces (the Acclaim definition says so; limits are
/// written `(-160.0 20.0)`).
fn numbered(text: &str) -> impl Iterator<Item = (usize, Vec<&str>)> {
    text.split('\n').enumerate().filter_map(|(i, line)| {
        let line = line.split('#').next().unwrap_or("");
        let words: Vec<&str> =
            line.split(|c: char| c.is_ascii_whitespace() || matches!(c, ',' | '(' | ')')).filter(|w| !w.is_empty()).collect();
        (!words.is_empty()).then_some((i + 1, words))
    })
}

fn number(file: File, line: usize, word: &str, what: &str) -> Result<f64> {
    match word.parse::<f64>() {
        Ok(v) if v.is_finite() => Ok(v),
        Ok(_) => err(file, line, format!("{what} is not finite: {}", shown(word))),
        Err(_) => err(file, line, format!("{what} is not a number: {}", shown(word))),
    }
}

/// Exactly three numbers after a keyword.
fn triple(line: usize, words: &[&str], what: &str) -> Result<[f64; 3]> {
    if words.len() != 4 {
        return err(File::Asf, line, format!("{what} needs 3 numbers, found {}", words.len() - 1));
    }
    Ok([number(File::Asf, line, words[1], what)?, number(File::Asf, line, words[2], what)?, number(File::Asf, line, words[3], what)?])
}

/// Exactly one number after a keyword.
fn single(line: usize, words: &[&str], what: &str) -> Result<f64> {
    if words.len() != 2 {
        return err(File::Asf, line, format!("{what} needs 1 number, found {}", words.len() - 1));
    }
    number(File::Asf, line, words[1], what)
}

fn axis_letter(c: char) -> Option<Axis> {
    match c.to_ascii_lowercase() {
        'x' => Some(Axis::X),
        'y' => Some(Axis::Y),
        'z' => Some(Axis::Z),
        _ => None,
    }
}

/// A rotation order such as `XYZ`: the three axes, each once.
fn axis_order(line: usize, word: &str) -> Result<[Axis; 3]> {
    let axes: Vec<Axis> = word.chars().map_while(axis_letter).collect();
    match axes[..] {
        [a, b, c] if word.len() == 3 && a != b && b != c && a != c => Ok([a, b, c]),
        _ => err(File::Asf, line, format!("rotation order must be a permutation of XYZ, found {}", shown(word))),
    }
}

// ---------------------------------------------------------------------------------------
// The ASF file

/// One degree of freedom of an AMC line.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Dof {
    /// Translation along an axis (root only).
    T(Axis),
    /// Rotation about an axis.
    R(Axis),
}

/// Parses `rx`, `TY` and the like; `None` for anything else.
fn dof(word: &str) -> Option<Dof> {
    let mut chars = word.chars();
    let (kind, letter, rest) = (chars.next()?, chars.next()?, chars.next());
    let axis = axis_letter(letter)?;
    match (kind.to_ascii_lowercase(), rest) {
        ('t', None) => Some(Dof::T(axis)),
        ('r', None) => Some(Dof::R(axis)),
        _ => None,
    }
}

/// An `axis`/`orientation` rotation as written: angles about X, Y, Z (file units) and the
/// order they apply in.
#[derive(Debug, Clone, Copy)]
struct Angles {
    values: [f64; 3],
    order: [Axis; 3],
}

impl Angles {
    const ZERO: Angles = Angles { values: [0.0; 3], order: [Axis::X, Axis::Y, Axis::Z] };

    /// The rotation, applying the angles in order about fixed axes (so the first is the
    /// rightmost factor).
    fn quat(&self, radians: bool) -> DQuat {
        self.order.iter().fold(DQuat::IDENTITY, |q, &a| {
            let v = self.values[a.index()];
            axis_rotation(a, if radians { v.to_degrees() } else { v }) * q
        })
    }

    /// Whether the rotation is exactly the identity (every angle zero).
    fn is_zero(&self) -> bool {
        self.values.iter().all(|&v| v == 0.0)
    }
}

/// The `:root` section.
#[derive(Debug)]
struct RootDef {
    line: usize,
    order: Option<Vec<Dof>>,
    axis: Option<[Axis; 3]>,
    position: Option<[f64; 3]>,
    orientation: Option<[f64; 3]>,
}

/// One `begin ... end` block of `:bonedata`, as it is being read.
#[derive(Debug)]
struct BoneDef {
    /// The line of `begin`, of `name` and of `direction` (for messages).
    line: usize,
    name_line: usize,
    direction_line: usize,
    name: Option<String>,
    direction: Option<[f64; 3]>,
    length: Option<f64>,
    axis: Option<Angles>,
    dofs: Option<Vec<Axis>>,
    /// The previous line was `limits` or its continuation, so a line of numbers continues it.
    in_limits: bool,
}

/// One line of `:hierarchy`: a parent and its children.
#[derive(Debug)]
struct Link<'a> {
    line: usize,
    parent: &'a str,
    children: Vec<&'a str>,
}

/// Where the reader is in the ASF.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Section {
    Preamble,
    Units,
    Root,
    Bonedata,
    Hierarchy,
    /// Text skipped to the next section: `:documentation`, `:version`, `:name`, and
    /// sections this reader does not use (such as `:skin`).
    Skipped,
}

/// Progress through `:hierarchy`'s `begin ... end`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum HierarchyState {
    Absent,
    BeforeBegin(usize),
    Open(usize),
    Closed,
}

/// Everything the ASF defines.
#[derive(Debug)]
struct AsfDef<'a> {
    radians: bool,
    root: RootDef,
    bones: Vec<BoneDef>,
    links: Vec<Link<'a>>,
    /// The line of `:hierarchy`, if there is one.
    hierarchy_line: Option<usize>,
}

struct AsfParser<'a, 'l> {
    limits: &'l Limits,
    section: Section,
    seen: Vec<String>,
    radians: bool,
    root: Option<RootDef>,
    bones: Vec<BoneDef>,
    open: Option<BoneDef>,
    links: Vec<Link<'a>>,
    hierarchy: HierarchyState,
    hierarchy_line: Option<usize>,
}

impl<'a, 'l> AsfParser<'a, 'l> {
    fn new(limits: &'l Limits) -> Self {
        AsfParser {
            limits,
            section: Section::Preamble,
            seen: Vec::new(),
            radians: false,
            root: None,
            bones: Vec::new(),
            open: None,
            links: Vec::new(),
            hierarchy: HierarchyState::Absent,
            hierarchy_line: None,
        }
    }

    fn parse(mut self, text: &'a str) -> Result<AsfDef<'a>> {
        for (line, words) in numbered(text) {
            if words[0].starts_with(':') {
                self.close_section(line)?;
                self.open_section(line, &words)?;
            } else {
                self.content(line, &words)?;
            }
        }
        let end = last_line(text);
        self.close_section(end)?;
        let Some(root) = self.root else { return err(File::Asf, end, "no :root section") };
        if !self.bones.is_empty() && self.hierarchy == HierarchyState::Absent {
            return err(File::Asf, end, "no :hierarchy section (the bones are not connected)");
        }
        Ok(AsfDef { radians: self.radians, root, bones: self.bones, links: self.links, hierarchy_line: self.hierarchy_line })
    }

    /// Refuses to leave a section with a block still open (a truncated or garbled file).
    fn close_section(&mut self, line: usize) -> Result<()> {
        if let Some(bone) = &self.open {
            return err(File::Asf, line, format!("the bone block that begins at line {} has no 'end'", bone.line));
        }
        match self.hierarchy {
            HierarchyState::BeforeBegin(at) => err(File::Asf, line, format!(":hierarchy at line {at} has no 'begin'")),
            HierarchyState::Open(at) => err(File::Asf, line, format!("the :hierarchy block that begins at line {at} has no 'end'")),
            _ => Ok(()),
        }
    }

    fn open_section(&mut self, line: usize, words: &[&str]) -> Result<()> {
        let name = words[0].to_ascii_lowercase();
        let known = matches!(name.as_str(), ":units" | ":root" | ":bonedata" | ":hierarchy");
        if known {
            if self.seen.contains(&name) {
                return err(File::Asf, line, format!("a second {name} section"));
            }
            // Only the four known names are kept, so this list stays short.
            self.seen.push(name.clone());
        }
        self.section = match name.as_str() {
            ":units" => Section::Units,
            ":root" => {
                self.root = Some(RootDef { line, order: None, axis: None, position: None, orientation: None });
                Section::Root
            }
            ":bonedata" => Section::Bonedata,
            ":hierarchy" => {
                self.hierarchy = HierarchyState::BeforeBegin(line);
                self.hierarchy_line = Some(line);
                Section::Hierarchy
            }
            _ => Section::Skipped,
        };
        let takes_value = matches!(self.section, Section::Skipped);
        if !takes_value && words.len() > 1 {
            return err(File::Asf, line, format!("unexpected {} after {name}", shown(words[1])));
        }
        Ok(())
    }

    fn content(&mut self, line: usize, words: &[&'a str]) -> Result<()> {
        match self.section {
            Section::Preamble => err(File::Asf, line, format!("{} before the first section keyword", shown(words[0]))),
            Section::Skipped => Ok(()),
            Section::Units => self.units(line, words),
            Section::Root => self.root_line(line, words),
            Section::Bonedata => self.bonedata(line, words),
            Section::Hierarchy => self.hierarchy_entry(line, words),
        }
    }

    /// `mass`, `length` (multipliers, checked) and `angle deg|rad`; other units are ignored.
    fn units(&mut self, line: usize, words: &[&str]) -> Result<()> {
        match words[0].to_ascii_lowercase().as_str() {
            "angle" => match words.get(1).map(|w| w.to_ascii_lowercase()).as_deref() {
                Some("deg") | Some("degree") | Some("degrees") if words.len() == 2 => self.radians = false,
                Some("rad") | Some("radian") | Some("radians") if words.len() == 2 => self.radians = true,
                _ => return err(File::Asf, line, "angle unit must be 'deg' or 'rad'"),
            },
            key @ ("mass" | "length") => {
                let v = single(line, words, key)?;
                if v <= 0.0 {
                    return err(File::Asf, line, format!("{key} unit must be > 0, found {v}"));
                }
            }
            _ => {}
        }
        Ok(())
    }

    fn root_line(&mut self, line: usize, words: &[&str]) -> Result<()> {
        let Some(root) = self.root.as_mut() else { return err(File::Asf, line, "root data outside :root") };
        let key = words[0].to_ascii_lowercase();
        let duplicate = match key.as_str() {
            "order" => root.order.replace(root_order(line, words)?).is_some(),
            "axis" if words.len() == 2 => root.axis.replace(axis_order(line, words[1])?).is_some(),
            "axis" => return err(File::Asf, line, "root axis needs one rotation order such as XYZ"),
            "position" => root.position.replace(triple(line, words, "root position")?).is_some(),
            "orientation" => root.orientation.replace(triple(line, words, "root orientation")?).is_some(),
            _ => return err(File::Asf, line, format!("unknown root field {}", shown(words[0]))),
        };
        if duplicate {
            return err(File::Asf, line, format!("root {key} given twice"));
        }
        Ok(())
    }

    fn bonedata(&mut self, line: usize, words: &[&str]) -> Result<()> {
        let key = words[0].to_ascii_lowercase();
        match (key.as_str(), self.open.take()) {
            ("begin", None) if words.len() == 1 => self.begin_bone(line),
            ("begin", Some(open)) => err(File::Asf, line, format!("'begin' inside the bone block that begins at line {}", open.line)),
            ("end", Some(bone)) if words.len() == 1 => self.end_bone(line, bone),
            (_, None) => err(File::Asf, line, format!("expected 'begin' of a bone block, found {}", shown(words[0]))),
            (_, Some(mut bone)) => {
                bone_field(&mut bone, line, words)?;
                self.open = Some(bone);
                Ok(())
            }
        }
    }

    fn begin_bone(&mut self, line: usize) -> Result<()> {
        if self.bones.len() >= self.limits.max_joints {
            return err(File::Asf, line, format!("more than {} bones", self.limits.max_joints));
        }
        self.open = Some(BoneDef {
            line,
            name_line: line,
            direction_line: line,
            name: None,
            direction: None,
            length: None,
            axis: None,
            dofs: None,
            in_limits: false,
        });
        Ok(())
    }

    /// Closes a bone block: the name, direction and length are required.
    fn end_bone(&mut self, line: usize, bone: BoneDef) -> Result<()> {
        let missing = [("name", bone.name.is_none()), ("direction", bone.direction.is_none()), ("length", bone.length.is_none())];
        if let Some((field, _)) = missing.iter().find(|(_, absent)| *absent) {
            return err(File::Asf, line, format!("the bone block that begins at line {} has no {field}", bone.line));
        }
        self.bones.push(bone);
        Ok(())
    }

    fn hierarchy_entry(&mut self, line: usize, words: &[&'a str]) -> Result<()> {
        let key = words[0].to_ascii_lowercase();
        match (self.hierarchy, key.as_str()) {
            (HierarchyState::BeforeBegin(_), "begin") if words.len() == 1 => self.hierarchy = HierarchyState::Open(line),
            (HierarchyState::Open(_), "end") if words.len() == 1 => self.hierarchy = HierarchyState::Closed,
            (HierarchyState::Open(_), _) if words.len() >= 2 => {
                self.links.push(Link { line, parent: words[0], children: words[1..].to_vec() })
            }
            (HierarchyState::Open(_), _) => {
                return err(File::Asf, line, format!("hierarchy line names a parent ({}) but no children", shown(words[0])))
            }
            _ => return err(File::Asf, line, format!("unexpected {} in :hierarchy", shown(words[0]))),
        }
        Ok(())
    }
}

/// The root's `order`: the AMC root line's values, each dof once.
fn root_order(line: usize, words: &[&str]) -> Result<Vec<Dof>> {
    let mut order = Vec::new();
    for w in &words[1..] {
        let d = dof(w).ok_or_else(|| parse_error(File::Asf, line, format!("unknown root dof {}", shown(w))))?;
        if order.contains(&d) {
            return err(File::Asf, line, format!("root dof {} given twice", shown(w)));
        }
        order.push(d);
    }
    Ok(order)
}

/// One line inside a bone block.
fn bone_field(bone: &mut BoneDef, line: usize, words: &[&str]) -> Result<()> {
    let key = words[0].to_ascii_lowercase();
    let continues_limits = bone.in_limits && words[0].parse::<f64>().is_ok();
    bone.in_limits = false;
    let duplicate = match key.as_str() {
        _ if continues_limits => {
            bone.in_limits = true;
            false
        }
        "limits" => {
            bone.in_limits = true;
            false
        }
        "id" | "bodymass" | "cofmass" => false,
        "name" if words.len() == 2 => {
            bone.name_line = line;
            bone.name.replace(bone_name(line, words[1])?).is_some()
        }
        "name" => return err(File::Asf, line, "a bone name is one word"),
        "direction" => {
            bone.direction_line = line;
            bone.direction.replace(triple(line, words, "direction")?).is_some()
        }
        "length" => bone.length.replace(bone_length(line, words)?).is_some(),
        "axis" => bone.axis.replace(bone_axis(line, words)?).is_some(),
        "dof" => bone.dofs.replace(bone_dofs(line, words)?).is_some(),
        _ => return err(File::Asf, line, format!("unknown bone field {}", shown(words[0]))),
    };
    if duplicate {
        return err(File::Asf, line, format!("bone {key} given twice"));
    }
    Ok(())
}

/// A bone's name: not `root`, and not a number (an AMC line of one number is a frame).
fn bone_name(line: usize, word: &str) -> Result<String> {
    if word.eq_ignore_ascii_case("root") || word.bytes().all(|b| b.is_ascii_digit()) {
        return err(File::Asf, line, format!("{} cannot be a bone name", shown(word)));
    }
    Ok(word.to_string())
}

fn bone_length(line: usize, words: &[&str]) -> Result<f64> {
    let v = single(line, words, "length")?;
    if v < 0.0 {
        return err(File::Asf, line, format!("length must be >= 0, found {v}"));
    }
    Ok(v)
}

/// `axis ax ay az [ORDER]`; the order defaults to XYZ.
fn bone_axis(line: usize, words: &[&str]) -> Result<Angles> {
    let (numbers, order) = match words.len() {
        4 => (words, [Axis::X, Axis::Y, Axis::Z]),
        5 => (&words[..4], axis_order(line, words[4])?),
        n => return err(File::Asf, line, format!("axis needs 3 angles and a rotation order, found {} tokens", n - 1)),
    };
    Ok(Angles { values: triple(line, numbers, "axis angle")?, order })
}

/// `dof rx ry rz`: rotations only, each once.
fn bone_dofs(line: usize, words: &[&str]) -> Result<Vec<Axis>> {
    let mut axes = Vec::new();
    for w in &words[1..] {
        match dof(w) {
            Some(Dof::R(a)) if !axes.contains(&a) => axes.push(a),
            Some(Dof::R(_)) => return err(File::Asf, line, format!("dof {} given twice", shown(w))),
            _ if w.eq_ignore_ascii_case("l") || matches!(dof(w), Some(Dof::T(_))) => {
                return err(File::Asf, line, format!("dof {} on a bone is not supported (only rx ry rz)", shown(w)))
            }
            _ => return err(File::Asf, line, format!("unknown dof {}", shown(w))),
        }
    }
    Ok(axes)
}

// ---------------------------------------------------------------------------------------
// From the definition to joints

/// A root or bone, ready to turn its AMC values into channel values.
#[derive(Debug)]
struct Segment {
    name: String,
    /// The AMC line's values, in order.
    dofs: Vec<Dof>,
    /// The `axis` rotation C.
    c: DQuat,
    /// C is the identity: rotation values pass through unchanged.
    exact: bool,
    /// Added to the translations (the root's preset `position`; zero for bones).
    position: [f64; 3],
    /// The bone's end relative to its start, `L * d` (zero for the root).
    end: [f64; 3],
    channels: Vec<Channel>,
}

/// The order joints are stored in (parents first) and each one's parent, by segment index;
/// segment 0 is the root, segment `i + 1` the `i`-th bone of the ASF.
#[derive(Debug)]
struct Tree {
    order: Vec<usize>,
    parent: Vec<Option<usize>>,
    has_children: Vec<bool>,
}

fn build(def: &AsfDef<'_>, limits: &Limits, end_line: usize) -> Result<(Vec<Segment>, Tree)> {
    let mut segments = vec![root_segment(&def.root, def.radians)?];
    for bone in &def.bones {
        segments.push(bone_segment(bone, def.radians)?);
    }
    let tree = tree(def, &segments, limits, end_line)?;
    if segments.iter().all(|s| s.dofs.is_empty()) {
        return err(File::Asf, def.root.line, "the skeleton has no degrees of freedom, so the AMC has nothing to say");
    }
    Ok((segments, tree))
}

fn root_segment(root: &RootDef, radians: bool) -> Result<Segment> {
    let Some(order) = root.order.clone() else { return err(File::Asf, root.line, ":root has no order line") };
    let orientation = Angles { values: root.orientation.unwrap_or([0.0; 3]), order: root.axis.unwrap_or(Angles::ZERO.order) };
    Ok(segment("root".into(), order, orientation, radians, root.position.unwrap_or([0.0; 3]), [0.0; 3]))
}

fn bone_segment(bone: &BoneDef, radians: bool) -> Result<Segment> {
    // end_bone guarantees these three.
    let (Some(name), Some(direction), Some(length)) = (&bone.name, bone.direction, bone.length) else {
        return err(File::Asf, bone.line, "incomplete bone block");
    };
    let dofs = bone.dofs.clone().unwrap_or_default().into_iter().map(Dof::R).collect();
    let end = bone_vector(bone.direction_line, direction, length)?;
    Ok(segment(name.clone(), dofs, bone.axis.unwrap_or(Angles::ZERO), radians, [0.0; 3], end))
}

/// `L * d` with `d` made a unit vector; a zero direction is fine only for a zero length.
fn bone_vector(line: usize, direction: [f64; 3], length: f64) -> Result<[f64; 3]> {
    let d = DVec3::from_array(direction);
    // Divide by the largest component first, so huge components cannot overflow the norm.
    let scale = d.abs().max_element();
    if scale == 0.0 {
        return if length == 0.0 { Ok([0.0; 3]) } else { err(File::Asf, line, "direction is zero but length is not") };
    }
    let v = (d / scale).normalize() * length;
    Ok(v.to_array())
}

fn segment(name: String, dofs: Vec<Dof>, axis: Angles, radians: bool, position: [f64; 3], end: [f64; 3]) -> Segment {
    let exact = axis.is_zero();
    let mut channels: Vec<Channel> =
        dofs.iter().filter_map(|d| if let Dof::T(a) = d { Some(Channel::Position(*a)) } else { None }).collect();
    let rotations: Vec<Axis> = dofs.iter().filter_map(|d| if let Dof::R(a) = d { Some(*a) } else { None }).collect();
    if exact {
        channels.extend(rotations.iter().rev().map(|&a| Channel::Rotation(a)));
    } else if !rotations.is_empty() {
        channels.extend([Axis::Z, Axis::Y, Axis::X].map(Channel::Rotation));
    }
    Segment { name, dofs, c: axis.quat(radians), exact, position, end, channels }
}

/// Links bones to parents from `:hierarchy` and orders them parents first (children in the
/// order listed). Every bone must hang below the root, which also rules out cycles.
fn tree(def: &AsfDef<'_>, segments: &[Segment], limits: &Limits, end_line: usize) -> Result<Tree> {
    let n = segments.len();
    let mut index: HashMap<&str, usize> = HashMap::with_capacity(n);
    for (i, s) in segments.iter().enumerate() {
        if index.insert(s.name.as_str(), i).is_some() {
            return err(File::Asf, def.bones[i - 1].name_line, format!("bone name {} is used twice", shown(&s.name)));
        }
    }
    let lookup = |line: usize, name: &str| {
        index.get(name).copied().ok_or_else(|| parse_error(File::Asf, line, format!("hierarchy names an unknown bone {}", shown(name))))
    };
    let mut parent: Vec<Option<usize>> = vec![None; n];
    let mut attached_at = vec![0usize; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for link in &def.links {
        let p = lookup(link.line, link.parent)?;
        for &child in &link.children {
            let c = lookup(link.line, child)?;
            if c == 0 || c == p {
                return err(File::Asf, link.line, format!("{} cannot be a child of {}", shown(child), shown(link.parent)));
            }
            if parent[c].is_some() {
                return err(File::Asf, link.line, format!("bone {} has a second parent (first at line {})", shown(child), attached_at[c]));
            }
            parent[c] = Some(p);
            attached_at[c] = link.line;
            children[p].push(c);
        }
    }
    let order = depth_first(&children, &attached_at, limits)?;
    if order.len() < n {
        let mut reached = vec![false; n];
        order.iter().for_each(|&s| reached[s] = true);
        let lost = (1..n).find(|&i| !reached[i]).unwrap_or(1);
        let line = def.hierarchy_line.unwrap_or(end_line);
        return err(File::Asf, line, format!("bone {} is not connected to the root", shown(&segments[lost].name)));
    }
    let has_children = children.iter().map(|c| !c.is_empty()).collect();
    Ok(Tree { order, parent, has_children })
}

/// Pre-order from the root with an explicit stack (no recursion, so no stack overflow).
fn depth_first(children: &[Vec<usize>], attached_at: &[usize], limits: &Limits) -> Result<Vec<usize>> {
    let mut order = Vec::with_capacity(children.len());
    let mut stack = vec![(0usize, 0usize)];
    while let Some((s, depth)) = stack.pop() {
        if depth > limits.max_depth {
            return err(File::Asf, attached_at[s], format!("bones nested deeper than {}", limits.max_depth));
        }
        order.push(s);
        stack.extend(children[s].iter().rev().map(|&c| (c, depth + 1)));
    }
    Ok(order)
}

fn skeleton(segments: &[Segment], tree: &Tree) -> Skeleton {
    let mut joint_of = vec![0usize; segments.len()];
    let mut joints = Vec::with_capacity(tree.order.len());
    for (j, &s) in tree.order.iter().enumerate() {
        joint_of[s] = j;
        let seg = &segments[s];
        let offset = match tree.parent[s] {
            None => seg.position,
            Some(p) => segments[p].end,
        };
        let leaf_bone = s != 0 && !tree.has_children[s];
        joints.push(Joint {
            name: seg.name.clone(),
            parent: tree.parent[s].map(|p| joint_of[p]),
            offset,
            channels: seg.channels.clone(),
            end_site: leaf_bone.then_some(seg.end),
        });
    }
    Skeleton { joints }
}

// ---------------------------------------------------------------------------------------
// Rotations

/// Intrinsic Z-Y-X Euler angles (radians) of `q`: `q = Rz(a) * Ry(b) * Rx(c)` with `b` in
/// [-pi/2, pi/2]. `c` is solved from what `a` and `b` leave, so even near `b = +/-pi/2`,
/// where `a` and `c` are ill-determined, the three angles give back `q` to rounding.
fn euler_zyx(q: DQuat) -> [f64; 3] {
    let m = DMat3::from_quat(q.normalize());
    let r = |i: usize, j: usize| m.col(j)[i];
    let a = math::atan2(r(1, 0), r(0, 0));
    let (sa, ca) = (math::sin(a), math::cos(a));
    let b = math::atan2(-r(2, 0), ca * r(0, 0) + sa * r(1, 0));
    let c = math::atan2(sa * r(0, 2) - ca * r(1, 2), ca * r(1, 1) - sa * r(0, 1));
    [a, b, c]
}

/// `x` shifted by whole turns to lie nearest `near`.
fn follow(x: f64, near: f64) -> f64 {
    x + TAU * ((near - x) / TAU).round()
}

/// Of the Z-Y-X triples equal as rotations to `e` (its twin `(a + pi, pi - b, c + pi)`
/// and whole-turn shifts of either), the one nearest `prev`.
fn nearest(e: [f64; 3], prev: [f64; 3]) -> [f64; 3] {
    let twin = [e[0] + PI, PI - e[1], e[2] + PI];
    let shifted = |t: [f64; 3]| [follow(t[0], prev[0]), follow(t[1], prev[1]), follow(t[2], prev[2])];
    let distance = |t: [f64; 3]| (0..3).map(|i| (t[i] - prev[i]).abs()).sum::<f64>();
    let (a, b) = (shifted(e), shifted(twin));
    if distance(a) <= distance(b) {
        a
    } else {
        b
    }
}

impl Segment {
    /// Appends this segment's channel values for one frame. `raw` holds the AMC values in
    /// dof order (translations in file units, rotations in degrees); `prev` the previous
    /// frame's Euler angles (radians) of a decomposed rotation.
    fn emit(&self, raw: &[f64], prev: &mut Option<[f64; 3]>, out: &mut Vec<f64>) {
        for (d, &v) in self.dofs.iter().zip(raw) {
            if let Dof::T(a) = d {
                out.push(self.position[a.index()] + v);
            }
        }
        let rotations = || self.dofs.iter().zip(raw).filter_map(|(d, &v)| if let Dof::R(a) = d { Some((*a, v)) } else { None });
        if self.exact {
            let start = out.len();
            out.extend(rotations().map(|(_, v)| v));
            out[start..].reverse();
        } else if rotations().next().is_some() {
            // M applies the dofs in order about fixed axes: each later one multiplies on the left.
            let m = rotations().fold(DQuat::IDENTITY, |m, (a, v)| axis_rotation(a, v) * m);
            let e = euler_zyx(self.c * m * self.c.conjugate());
            let e = prev.map_or(e, |p| nearest(e, p));
            *prev = Some(e);
            out.extend(e.map(f64::to_degrees));
        }
    }
}

// ---------------------------------------------------------------------------------------
// The AMC file

/// Reads AMC frames into channel values, frame-major.
struct AmcReader<'s> {
    segments: &'s [Segment],
    tree: &'s Tree,
    limits: &'s Limits,
    names: HashMap<&'s str, usize>,
    /// Where each segment's values start in `raw`.
    starts: Vec<usize>,
    /// This frame's AMC values, by segment, in degrees and file units.
    raw: Vec<f64>,
    /// The line each segment appeared on in this frame, if it has.
    seen: Vec<Option<usize>>,
    prev: Vec<Option<[f64; 3]>>,
    radians: bool,
    width: usize,
    /// The frame being read: its number and line.
    frame: Option<(u64, usize)>,
    /// The number of the frame read last.
    last_number: Option<u64>,
    frames: usize,
    values: Vec<f64>,
}

impl<'s> AmcReader<'s> {
    fn new(segments: &'s [Segment], tree: &'s Tree, radians: bool, limits: &'s Limits) -> Self {
        let mut starts = Vec::with_capacity(segments.len());
        let mut total = 0;
        for s in segments {
            starts.push(total);
            total += s.dofs.len();
        }
        AmcReader {
            segments,
            tree,
            limits,
            names: segments.iter().enumerate().map(|(i, s)| (s.name.as_str(), i)).collect(),
            starts,
            raw: vec![0.0; total],
            seen: vec![None; segments.len()],
            prev: vec![None; segments.len()],
            radians,
            width: segments.iter().map(|s| s.channels.len()).sum(),
            frame: None,
            last_number: None,
            frames: 0,
            values: Vec::new(),
        }
    }

    fn read(mut self, text: &str) -> Result<Vec<f64>> {
        for (line, words) in numbered(text) {
            if words[0].starts_with(':') {
                self.header(line, &words)?;
            } else if words.len() == 1 && words[0].bytes().all(|b| b.is_ascii_digit()) {
                self.finish_frame()?;
                self.start_frame(line, words[0])?;
            } else {
                self.bone_line(line, &words)?;
            }
        }
        self.finish_frame()?;
        if self.frames == 0 {
            return err(File::Amc, last_line(text), "no frames");
        }
        Ok(self.values)
    }

    /// `:FULLY-SPECIFIED`, `:DEGREES`, `:RADIANS` and the like, before the first frame.
    fn header(&mut self, line: usize, words: &[&str]) -> Result<()> {
        if self.frame.is_some() || self.last_number.is_some() {
            return err(File::Amc, line, format!("header keyword {} after the first frame", shown(words[0])));
        }
        match words[0].to_ascii_lowercase().as_str() {
            ":degrees" => self.radians = false,
            ":radians" => self.radians = true,
            _ => {}
        }
        Ok(())
    }

    /// A frame-number line: numbers must count up by one (a gap means lost or garbled data).
    fn start_frame(&mut self, line: usize, word: &str) -> Result<()> {
        let Ok(number) = word.parse::<u64>() else { return err(File::Amc, line, format!("frame number {} is too large", shown(word))) };
        if let Some(prev) = self.last_number {
            if Some(number) != prev.checked_add(1) {
                return err(File::Amc, line, format!("frame number {number} follows {prev}, expected {}", prev.saturating_add(1)));
            }
        }
        if self.frames >= self.limits.max_frames {
            return err(File::Amc, line, format!("more than {} frames", self.limits.max_frames));
        }
        if self.values.len() + self.width > self.limits.max_values {
            return err(File::Amc, line, format!("more than {} values", self.limits.max_values));
        }
        self.frame = Some((number, line));
        Ok(())
    }

    fn bone_line(&mut self, line: usize, words: &[&str]) -> Result<()> {
        let Some((number, _)) = self.frame else {
            return err(File::Amc, line, format!("{} before the first frame number", shown(words[0])));
        };
        let Some(&s) = self.names.get(words[0]) else {
            return err(File::Amc, line, format!("unknown bone {} (not in the ASF)", shown(words[0])));
        };
        if let Some(first) = self.seen[s] {
            return err(File::Amc, line, format!("frame {number} lists {} twice (first at line {first})", shown(words[0])));
        }
        let seg = &self.segments[s];
        if words.len() - 1 != seg.dofs.len() {
            let (found, expected) = (words.len() - 1, seg.dofs.len());
            return err(File::Amc, line, format!("frame {number} has {found} values for {}, expected {expected}", seg.name));
        }
        for (k, (w, d)) in words[1..].iter().zip(&seg.dofs).enumerate() {
            let v = number_of(line, w, d, &seg.name)?;
            self.raw[self.starts[s] + k] = match d {
                Dof::R(_) if self.radians => v.to_degrees(),
                Dof::R(_) => v,
                Dof::T(a) if (seg.position[a.index()] + v).is_finite() => v,
                Dof::T(_) => return err(File::Amc, line, format!("{} translation {v} overflows", seg.name)),
            };
        }
        self.seen[s] = Some(line);
        Ok(())
    }

    /// Checks the frame is complete and appends its channel values.
    fn finish_frame(&mut self) -> Result<()> {
        let Some((number, line)) = self.frame.take() else { return Ok(()) };
        self.last_number = Some(number);
        if let Some(s) = (0..self.segments.len()).find(|&s| self.seen[s].is_none() && !self.segments[s].dofs.is_empty()) {
            return err(File::Amc, line, format!("frame {number} has no line for {}", self.segments[s].name));
        }
        for &s in &self.tree.order {
            let raw = &self.raw[self.starts[s]..self.starts[s] + self.segments[s].dofs.len()];
            self.segments[s].emit(raw, &mut self.prev[s], &mut self.values);
        }
        self.seen.iter_mut().for_each(|x| *x = None);
        self.frames += 1;
        Ok(())
    }
}

/// An AMC value: finite; the message says which bone and what.
fn number_of(line: usize, word: &str, d: &Dof, bone: &str) -> Result<f64> {
    let what = match d {
        Dof::T(a) => format!("{bone} t{}", a.letter().to_ascii_lowercase()),
        Dof::R(a) => format!("{bone} r{}", a.letter().to_ascii_lowercase()),
    };
    number(File::Amc, line, word, &what)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn zyx(e: [f64; 3]) -> DQuat {
        axis_rotation(Axis::Z, e[0].to_degrees()) * axis_rotation(Axis::Y, e[1].to_degrees()) * axis_rotation(Axis::X, e[2].to_degrees())
    }

    fn same_rotation(p: DQuat, q: DQuat) -> bool {
        p.dot(q).abs() > 1.0 - 1e-13
    }

    #[test]
    fn euler_zyx_gives_back_the_rotation_even_at_gimbal_lock() {
        for e in [[0.3, -0.2, 1.1], [-2.9, 1.2, 3.0], [0.5, PI / 2.0, -0.4], [1.0, -PI / 2.0 + 1e-9, 2.0], [0.0, 0.0, 0.0]] {
            let q = zyx(e);
            let back = euler_zyx(q);
            assert!(same_rotation(zyx(back), q), "{e:?} -> {back:?}");
            assert!(back[1].abs() <= PI / 2.0 + 1e-12);
        }
    }

    #[test]
    fn nearest_keeps_the_rotation_and_follows_the_previous_angles() {
        let e = [3.1, 0.2, -3.1];
        let prev = [-3.1, 0.25, 3.1];
        let n = nearest(e, prev);
        assert!(same_rotation(zyx(n), zyx(e)));
        assert!((0..3).all(|i| (n[i] - prev[i]).abs() < 0.2), "{n:?}");
        // The twin triple is taken when it is the nearer one.
        let twin_prev = [e[0] + PI, PI - e[1], e[2] + PI];
        let t = nearest(e, twin_prev);
        assert!(same_rotation(zyx(t), zyx(e)));
        assert!((0..3).all(|i| (t[i] - twin_prev[i]).abs() < 1e-12), "{t:?}");
    }
}
