//! The BVH writer: the layout Blender's importer and three.js' BVHLoader read (tabs,
//! one frame per line, `End Site` blocks, three rotations on every joint but the root,
//! which keeps its channels, six in every capture), with values printed so that reading
//! them back gives the same numbers (shortest round-trip form).

use crate::mocap::motion::{Axis, Channel, Joint, Motion, Skeleton};
use std::fmt::Write;

/// Rotation axes added to a joint with fewer than three, in this order.
const PADDING_AXES: [Axis; 3] = [Axis::Z, Axis::Y, Axis::X];

/// The motion as BVH text.
pub fn write(motion: &Motion) -> String {
    let writer = Writer::new(&motion.skeleton);
    let mut out = String::new();
    writer.header(motion.frames(), motion.frame_time, &mut out);
    writer.frames(&motion.values, &mut out);
    out
}

/// The BVH text of one skeleton, written in parts so that a long take streams to its
/// file: [`header`](Self::header) once, then [`frames`](Self::frames) chunk by chunk.
/// The parts joined are [`write`]'s text, byte for byte.
#[derive(Debug, Clone)]
pub struct Writer {
    /// HIERARCHY up to (not including) MOTION.
    hierarchy: String,
    /// Per written channel, in file order: the motion's value index within a frame, or
    /// None for an added rotation (always 0).
    layout: Vec<Option<usize>>,
    /// Channels of a frame of the motion.
    width: usize,
}

impl Writer {
    /// The writer of motions on `skeleton`.
    pub fn new(skeleton: &Skeleton) -> Writer {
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
        Writer { hierarchy: out, layout, width: next }
    }

    /// Appends the hierarchy and the MOTION header of `frames` frames `frame_time` s apart.
    pub fn header(&self, frames: usize, frame_time: f64, out: &mut String) {
        out.push_str(&self.hierarchy);
        let _ = writeln!(out, "MOTION\nFrames: {frames}\nFrame Time: {frame_time}");
    }

    /// Appends one line per frame of `values`, frame-major, shape (frames, channels of
    /// the skeleton); a partial last frame is not written.
    pub fn frames(&self, values: &[f64], out: &mut String) {
        if self.width == 0 {
            return;
        }
        for frame in values.chunks_exact(self.width) {
            for (k, i) in self.layout.iter().enumerate() {
                if k > 0 {
                    out.push(' ');
                }
                let _ = write!(out, "{}", i.map_or(0.0, |i| frame[i]));
            }
            out.push('\n');
        }
    }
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
