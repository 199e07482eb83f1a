//! From the ASF definition to joints: segments, the bone tree, the skeleton.

use super::asf::*;
use super::*;
use crate::error::Result;
use crate::mocap::motion::{Axis, Channel, Joint, Skeleton};
use glam::{DQuat, DVec3};
use std::collections::HashMap;

// ---------------------------------------------------------------------------------------
// From the definition to joints

/// A root or bone, ready to turn its AMC values into channel values.
#[derive(Debug)]
pub(super) struct Segment {
    pub(super) name: String,
    /// The AMC line's values, in order.
    pub(super) dofs: Vec<Dof>,
    /// The `axis` rotation C.
    pub(super) c: DQuat,
    /// C is the identity: rotation values pass through unchanged.
    pub(super) exact: bool,
    /// Added to the translations (the root's preset `position`; zero for bones).
    pub(super) position: [f64; 3],
    /// The bone's end relative to its start, `L * d` (zero for the root).
    pub(super) end: [f64; 3],
    pub(super) channels: Vec<Channel>,
}

/// The order joints are stored in (parents first) and each one's parent, by segment index;
/// segment 0 is the root, segment `i + 1` the `i`-th bone of the ASF.
#[derive(Debug)]
pub(super) struct Tree {
    pub(super) order: Vec<usize>,
    pub(super) parent: Vec<Option<usize>>,
    pub(super) has_children: Vec<bool>,
}

pub(super) fn build(def: &AsfDef<'_>, limits: &Limits, end_line: usize) -> Result<(Vec<Segment>, Tree)> {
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

pub(super) fn root_segment(root: &RootDef, radians: bool) -> Result<Segment> {
    let Some(order) = root.order.clone() else { return err(File::Asf, root.line, ":root has no order line") };
    let orientation =
        Angles { values: root.orientation.unwrap_or([0.0; 3]), order: root.axis.unwrap_or(Angles::ZERO.order) };
    Ok(segment("root".into(), order, orientation, radians, root.position.unwrap_or([0.0; 3]), [0.0; 3]))
}

pub(super) fn bone_segment(bone: &BoneDef, radians: bool) -> Result<Segment> {
    // end_bone guarantees these three.
    let (Some(name), Some(direction), Some(length)) = (&bone.name, bone.direction, bone.length) else {
        return err(File::Asf, bone.line, "incomplete bone block");
    };
    let dofs = bone.dofs.clone().unwrap_or_default().into_iter().map(Dof::R).collect();
    let end = bone_vector(bone.direction_line, direction, length)?;
    Ok(segment(name.clone(), dofs, bone.axis.unwrap_or(Angles::ZERO), radians, [0.0; 3], end))
}

/// `L * d` with `d` made a unit vector; a zero direction is fine only for a zero length.
pub(super) fn bone_vector(line: usize, direction: [f64; 3], length: f64) -> Result<[f64; 3]> {
    let d = DVec3::from_array(direction);
    // Divide by the largest component first, so huge components cannot overflow the norm.
    let scale = d.abs().max_element();
    if scale == 0.0 {
        return if length == 0.0 { Ok([0.0; 3]) } else { err(File::Asf, line, "direction is zero but length is not") };
    }
    let v = (d / scale).normalize() * length;
    Ok(v.to_array())
}

pub(super) fn segment(
    name: String,
    dofs: Vec<Dof>,
    axis: Angles,
    radians: bool,
    position: [f64; 3],
    end: [f64; 3],
) -> Segment {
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
pub(super) fn tree(def: &AsfDef<'_>, segments: &[Segment], limits: &Limits, end_line: usize) -> Result<Tree> {
    let n = segments.len();
    let mut index: HashMap<&str, usize> = HashMap::with_capacity(n);
    for (i, s) in segments.iter().enumerate() {
        if index.insert(s.name.as_str(), i).is_some() {
            return err(File::Asf, def.bones[i - 1].name_line, format!("bone name {} is used twice", shown(&s.name)));
        }
    }
    let lookup = |line: usize, name: &str| {
        index
            .get(name)
            .copied()
            .ok_or_else(|| parse_error(File::Asf, line, format!("hierarchy names an unknown bone {}", shown(name))))
    };
    let mut parent: Vec<Option<usize>> = vec![None; n];
    let mut attached_at = vec![0usize; n];
    let mut children: Vec<Vec<usize>> = vec![Vec::new(); n];
    for link in &def.links {
        let p = lookup(link.line, link.parent)?;
        for &child in &link.children {
            let c = lookup(link.line, child)?;
            if c == 0 || c == p {
                return err(
                    File::Asf,
                    link.line,
                    format!("{} cannot be a child of {}", shown(child), shown(link.parent)),
                );
            }
            if parent[c].is_some() {
                return err(
                    File::Asf,
                    link.line,
                    format!("bone {} has a second parent (first at line {})", shown(child), attached_at[c]),
                );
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
pub(super) fn depth_first(children: &[Vec<usize>], attached_at: &[usize], limits: &Limits) -> Result<Vec<usize>> {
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

pub(super) fn skeleton(segments: &[Segment], tree: &Tree) -> Skeleton {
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
