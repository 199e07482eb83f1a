//! The BVH writer: the layout Blender's importer and three.js' BVHLoader read (tabs,
//! one frame per line, `End Site` blocks, three rotations on every joint but the root,
//! which keeps its channels, six in every capture), with values printed so that reading
//! them back gives the same numbers (shortest round-trip form).

use crate::mocap::motion::{Axis, Channel, Joint, Motion};
use std::fmt::Write;

/// Rotation axes added to a joint with fewer than three, in this order.
const PADDING_AXES: [Axis; 3] = [Axis::Z, Axis::Y, Axis::X];

/// The motion as BVH text.
pub fn write(motion: &Motion) -> String {
    let skeleton = &motion.skeleton;
    let mut children = vec![Vec::new(); skeleton.joints.len()];
    for (j, joint) in skeleton.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(j);
        }
    }
    // Where each joint's values start in a frame of the motion.
    let mut first = Vec::with_capacity(skeleton.joints.len());
    let mut next = 0;
    for joint in &skeleton.joints {
        first.push(next);
        next += joint.channels.len();
    }
    let mut out = String::from("HIERARCHY\n");
    // Per written channel, in file order: the motion's value index, or None for an
    // added rotation (always 0).
    let mut layout: Vec<Option<usize>> = Vec::with_capacity(next);
    // Depth-first over children, with an explicit stack of (joint, depth, closing?).
    let mut stack = vec![(0usize, 0usize, false)];
    while let Some((j, depth, closing)) = stack.pop() {
        let pad = "\t".repeat(depth);
        let joint = &skeleton.joints[j];
        if closing {
            if let Some(end) = joint.end_site {
                let _ = writeln!(out, "{pad}\tEnd Site\n{pad}\t{{\n{pad}\t\tOFFSET {}\n{pad}\t}}", triple(end));
            }
            let _ = writeln!(out, "{pad}}}");
            continue;
        }
        let kind = if joint.parent.is_none() { "ROOT" } else { "JOINT" };
        let _ = writeln!(out, "{pad}{kind} {}\n{pad}{{\n{pad}\tOFFSET {}", joint.name, triple(joint.offset));
        let channels = written_channels(joint);
        let names: String = channels.iter().map(|c| format!(" {}", c.bvh_name())).collect();
        let _ = writeln!(out, "{pad}\tCHANNELS {}{names}", channels.len());
        layout.extend(channels.iter().map(|c| joint.channels.iter().position(|o| o == c).map(|k| first[j] + k)));
        stack.push((j, depth, true));
        for &c in children[j].iter().rev() {
            stack.push((c, depth + 1, false));
        }
    }
    let _ = writeln!(out, "MOTION\nFrames: {}\nFrame Time: {}", motion.frames(), motion.frame_time);
    for f in 0..motion.frames() {
        let frame = motion.frame(f);
        let row: Vec<String> = layout.iter().map(|i| format!("{}", i.map_or(0.0, |i| frame[i]))).collect();
        out.push_str(&row.join(" "));
        out.push('\n');
    }
    out
}

/// A joint's channels as written: its own, then for a joint other than the root the
/// rotation axes it lacks (a zero angle about an axis is the identity wherever it comes
/// in the order, so the pose is the same). Blender's importer refuses a joint with one
/// or two rotations (an ASF joint may have 0, 1 or 2); the root is written as it is.
fn written_channels(joint: &Joint) -> Vec<Channel> {
    let mut channels = joint.channels.clone();
    if joint.parent.is_some() {
        for axis in PADDING_AXES {
            if !channels.contains(&Channel::Rotation(axis)) {
                channels.push(Channel::Rotation(axis));
            }
        }
    }
    channels
}

fn triple(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}
