//! The BVH writer: the layout Blender's importer and three.js' BVHLoader read (tabs,
//! one frame per line, `End Site` blocks), with values printed so that reading them back
//! gives the same numbers (shortest round-trip form).

use crate::mocap::motion::{Joint, Motion};
use std::fmt::Write;

/// The motion as BVH text.
pub fn write(motion: &Motion) -> String {
    let skeleton = &motion.skeleton;
    let mut children = vec![Vec::new(); skeleton.joints.len()];
    for (j, joint) in skeleton.joints.iter().enumerate() {
        if let Some(p) = joint.parent {
            children[p].push(j);
        }
    }
    let mut out = String::from("HIERARCHY\n");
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
        let _ = writeln!(out, "{pad}\tCHANNELS {}{}", joint.channels.len(), channel_list(joint));
        stack.push((j, depth, true));
        for &c in children[j].iter().rev() {
            stack.push((c, depth + 1, false));
        }
    }
    let _ = writeln!(out, "MOTION\nFrames: {}\nFrame Time: {}", motion.frames(), motion.frame_time);
    for f in 0..motion.frames() {
        let row: Vec<String> = motion.frame(f).iter().map(|v| format!("{v}")).collect();
        out.push_str(&row.join(" "));
        out.push('\n');
    }
    out
}

fn triple(v: [f64; 3]) -> String {
    format!("{} {} {}", v[0], v[1], v[2])
}

fn channel_list(joint: &Joint) -> String {
    joint.channels.iter().map(|c| format!(" {}", c.bvh_name())).collect()
}
