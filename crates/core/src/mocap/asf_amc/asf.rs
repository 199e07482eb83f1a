//! The ASF file: units, root, bone data and hierarchy.

use super::*;
use crate::error::{Result, Short};
use crate::mocap::kinematics::axis_rotation;
use crate::mocap::motion::{joint_name_problem, Axis};
use glam::DQuat;

// ---------------------------------------------------------------------------------------
// The ASF file

/// One degree of freedom of an AMC line.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Dof {
    /// Translation along an axis (root only).
    T(Axis),
    /// Rotation about an axis.
    R(Axis),
}

/// Parses `rx`, `TY` and the like; `None` for anything else.
pub(super) fn dof(word: &str) -> Option<Dof> {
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
pub(super) struct Angles {
    pub(super) values: [f64; 3],
    pub(super) order: [Axis; 3],
}

impl Angles {
    pub(super) const ZERO: Angles = Angles { values: [0.0; 3], order: [Axis::X, Axis::Y, Axis::Z] };

    /// The rotation, applying the angles in order about fixed axes (so the first is the
    /// rightmost factor).
    pub(super) fn quat(&self, radians: bool) -> DQuat {
        self.order.iter().fold(DQuat::IDENTITY, |q, &a| {
            let v = self.values[a.index()];
            axis_rotation(a, if radians { v.to_degrees() } else { v }) * q
        })
    }

    /// Whether the rotation is exactly the identity (every angle zero).
    pub(super) fn is_zero(&self) -> bool {
        self.values.iter().all(|&v| v == 0.0)
    }
}

/// The `:root` section.
#[derive(Debug)]
pub(super) struct RootDef {
    pub(super) line: usize,
    pub(super) order: Option<Vec<Dof>>,
    pub(super) axis: Option<[Axis; 3]>,
    pub(super) position: Option<[f64; 3]>,
    pub(super) orientation: Option<[f64; 3]>,
}

/// One `begin ... end` block of `:bonedata`, as it is being read.
#[derive(Debug)]
pub(super) struct BoneDef {
    /// The line of `begin`, of `name` and of `direction` (for messages).
    pub(super) line: usize,
    pub(super) name_line: usize,
    pub(super) direction_line: usize,
    pub(super) name: Option<String>,
    pub(super) direction: Option<[f64; 3]>,
    pub(super) length: Option<f64>,
    pub(super) axis: Option<Angles>,
    pub(super) dofs: Option<Vec<Axis>>,
    /// The previous line was `limits` or its continuation, so a line of numbers continues it.
    pub(super) in_limits: bool,
}

/// One line of `:hierarchy`: a parent and its children.
#[derive(Debug)]
pub(super) struct Link<'a> {
    pub(super) line: usize,
    pub(super) parent: &'a str,
    pub(super) children: Vec<&'a str>,
}

/// Where the reader is in the ASF.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Section {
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
pub(super) enum HierarchyState {
    Absent,
    BeforeBegin(usize),
    Open(usize),
    Closed,
}

/// Everything the ASF defines.
#[derive(Debug)]
pub(super) struct AsfDef<'a> {
    pub(super) radians: bool,
    pub(super) root: RootDef,
    pub(super) bones: Vec<BoneDef>,
    pub(super) links: Vec<Link<'a>>,
    /// The line of `:hierarchy`, if there is one.
    pub(super) hierarchy_line: Option<usize>,
}

pub(super) struct AsfParser<'a, 'l> {
    pub(super) limits: &'l Limits,
    pub(super) section: Section,
    pub(super) seen: Vec<String>,
    pub(super) radians: bool,
    pub(super) root: Option<RootDef>,
    pub(super) bones: Vec<BoneDef>,
    pub(super) open: Option<BoneDef>,
    pub(super) links: Vec<Link<'a>>,
    pub(super) hierarchy: HierarchyState,
    pub(super) hierarchy_line: Option<usize>,
}

impl<'a, 'l> AsfParser<'a, 'l> {
    pub(super) fn new(limits: &'l Limits) -> Self {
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

    pub(super) fn parse(mut self, text: &'a str) -> Result<AsfDef<'a>> {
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
        Ok(AsfDef {
            radians: self.radians,
            root,
            bones: self.bones,
            links: self.links,
            hierarchy_line: self.hierarchy_line,
        })
    }

    /// Refuses to leave a section with a block still open (a truncated or garbled file).
    pub(super) fn close_section(&mut self, line: usize) -> Result<()> {
        if let Some(bone) = &self.open {
            return err(File::Asf, line, format!("the bone block that begins at line {} has no 'end'", bone.line));
        }
        match self.hierarchy {
            HierarchyState::BeforeBegin(at) => err(File::Asf, line, format!(":hierarchy at line {at} has no 'begin'")),
            HierarchyState::Open(at) => {
                err(File::Asf, line, format!("the :hierarchy block that begins at line {at} has no 'end'"))
            }
            _ => Ok(()),
        }
    }

    pub(super) fn open_section(&mut self, line: usize, words: &[&str]) -> Result<()> {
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

    pub(super) fn content(&mut self, line: usize, words: &[&'a str]) -> Result<()> {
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
    pub(super) fn units(&mut self, line: usize, words: &[&str]) -> Result<()> {
        match words[0].to_ascii_lowercase().as_str() {
            "angle" => match words.get(1).map(|w| w.to_ascii_lowercase()).as_deref() {
                Some("deg") | Some("degree") | Some("degrees") if words.len() == 2 => self.radians = false,
                Some("rad") | Some("radian") | Some("radians") if words.len() == 2 => self.radians = true,
                _ => return err(File::Asf, line, "angle unit must be 'deg' or 'rad'"),
            },
            key @ ("mass" | "length") => {
                let v = single(line, words, key)?;
                if v <= 0.0 {
                    return err(File::Asf, line, format!("{key} unit must be > 0, found {}", Short(v)));
                }
            }
            _ => {}
        }
        Ok(())
    }

    pub(super) fn root_line(&mut self, line: usize, words: &[&str]) -> Result<()> {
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

    pub(super) fn bonedata(&mut self, line: usize, words: &[&str]) -> Result<()> {
        let key = words[0].to_ascii_lowercase();
        match (key.as_str(), self.open.take()) {
            ("begin", None) if words.len() == 1 => self.begin_bone(line),
            ("begin", Some(open)) => {
                err(File::Asf, line, format!("'begin' inside the bone block that begins at line {}", open.line))
            }
            ("end", Some(bone)) if words.len() == 1 => self.end_bone(line, bone),
            (_, None) => err(File::Asf, line, format!("expected 'begin' of a bone block, found {}", shown(words[0]))),
            (_, Some(mut bone)) => {
                bone_field(&mut bone, line, words)?;
                self.open = Some(bone);
                Ok(())
            }
        }
    }

    pub(super) fn begin_bone(&mut self, line: usize) -> Result<()> {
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
    pub(super) fn end_bone(&mut self, line: usize, bone: BoneDef) -> Result<()> {
        let missing =
            [("name", bone.name.is_none()), ("direction", bone.direction.is_none()), ("length", bone.length.is_none())];
        if let Some((field, _)) = missing.iter().find(|(_, absent)| *absent) {
            return err(File::Asf, line, format!("the bone block that begins at line {} has no {field}", bone.line));
        }
        self.bones.push(bone);
        Ok(())
    }

    pub(super) fn hierarchy_entry(&mut self, line: usize, words: &[&'a str]) -> Result<()> {
        let key = words[0].to_ascii_lowercase();
        match (self.hierarchy, key.as_str()) {
            (HierarchyState::BeforeBegin(_), "begin") if words.len() == 1 => {
                self.hierarchy = HierarchyState::Open(line)
            }
            (HierarchyState::Open(_), "end") if words.len() == 1 => self.hierarchy = HierarchyState::Closed,
            (HierarchyState::Open(_), _) if words.len() >= 2 => {
                self.links.push(Link { line, parent: words[0], children: words[1..].to_vec() })
            }
            (HierarchyState::Open(_), _) => {
                return err(
                    File::Asf,
                    line,
                    format!("hierarchy line names a parent ({}) but no children", shown(words[0])),
                )
            }
            _ => return err(File::Asf, line, format!("unexpected {} in :hierarchy", shown(words[0]))),
        }
        Ok(())
    }
}

/// The root's `order`: the AMC root line's values, each dof once.
pub(super) fn root_order(line: usize, words: &[&str]) -> Result<Vec<Dof>> {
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
pub(super) fn bone_field(bone: &mut BoneDef, line: usize, words: &[&str]) -> Result<()> {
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

/// A bone's name: not `root`, not a number (an AMC line of one number is a frame), and
/// a name a BVH file can carry ([`joint_name_problem`]).
pub(super) fn bone_name(line: usize, word: &str) -> Result<String> {
    if word.eq_ignore_ascii_case("root") || word.bytes().all(|b| b.is_ascii_digit()) {
        return err(File::Asf, line, format!("{} cannot be a bone name", shown(word)));
    }
    if let Some(problem) = joint_name_problem(word) {
        return err(File::Asf, line, problem);
    }
    Ok(word.to_string())
}

pub(super) fn bone_length(line: usize, words: &[&str]) -> Result<f64> {
    let v = single(line, words, "length")?;
    if v < 0.0 {
        return err(File::Asf, line, format!("length must be >= 0, found {}", Short(v)));
    }
    Ok(v)
}

/// `axis ax ay az [ORDER]`; the order defaults to XYZ.
pub(super) fn bone_axis(line: usize, words: &[&str]) -> Result<Angles> {
    let (numbers, order) = match words.len() {
        4 => (words, [Axis::X, Axis::Y, Axis::Z]),
        5 => (&words[..4], axis_order(line, words[4])?),
        n => return err(File::Asf, line, format!("axis needs 3 angles and a rotation order, found {} tokens", n - 1)),
    };
    Ok(Angles { values: triple(line, numbers, "axis angle")?, order })
}

/// `dof rx ry rz`: rotations only, each once.
pub(super) fn bone_dofs(line: usize, words: &[&str]) -> Result<Vec<Axis>> {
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
