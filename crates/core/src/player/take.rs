//! Controlled takes: a character played under a control script, recorded as a motion on
//! the fitted clip's own skeleton (same joint names, hierarchy, offsets and channel
//! orders), so it lines up with the capture in any tool and writes as BVH.

use super::euler::bvh_angles;
use super::script::Script;
use super::Player;
use crate::error::{Error, Result};
use crate::mocap::{Axis, Channel, Motion};

/// Longest take, s.
pub const MAX_DURATION: f64 = 3600.0;
/// Frame rates a take may have, frames per second.
pub const FPS_RANGE: (f64, f64) = (1.0, 1000.0);

/// Character 0 of `player` played for `duration` s at `fps` frames per second under
/// `script` (each event takes effect at the first frame at or after its time). Frame 0 is
/// the pose at the start; the take has round(duration x fps) frames.
pub fn record_take(player: &mut Player, script: &Script, duration: f64, fps: f64) -> Result<Motion> {
    if !(duration.is_finite() && duration > 0.0 && duration <= MAX_DURATION) {
        return Err(Error::InvalidParameter {
            name: "take duration".into(),
            value: duration,
            expected: format!("must be > 0 and at most {MAX_DURATION} s"),
        });
    }
    if !(fps.is_finite() && (FPS_RANGE.0..=FPS_RANGE.1).contains(&fps)) {
        return Err(Error::InvalidParameter {
            name: "frames per second".into(),
            value: fps,
            expected: format!("must be within {} to {}", FPS_RANGE.0, FPS_RANGE.1),
        });
    }
    script.validate_duration(duration)?;
    let skeleton = player.model().skeleton.clone();
    let frames = (duration * fps).round().max(1.0) as usize;
    let width = skeleton.n_channels();
    let axes: Vec<Vec<Axis>> = skeleton
        .joints
        .iter()
        .map(|j| j.channels.iter().filter_map(|c| if let Channel::Rotation(a) = c { Some(*a) } else { None }).collect())
        .collect();
    let mut values = Vec::with_capacity(frames * width);
    let mut previous: Vec<Vec<f64>> = axes.iter().map(|a| vec![0.0; a.len()]).collect();
    let mut angles = [0.0; 8];
    let mut next_event = 0;
    for f in 0..frames {
        if f > 0 {
            player.advance(1.0 / fps)?;
        }
        let now = f as f64 / fps;
        while let Some(e) = script.events.get(next_event).filter(|e| e.time <= now + 1e-9) {
            player.apply(0, &e.action).map_err(|err| Error::Parse { line: e.line, message: err.to_string() })?;
            next_event += 1;
        }
        let root = player.root_position(0);
        for (j, joint) in skeleton.joints.iter().enumerate() {
            let n = axes[j].len();
            let out = &mut angles[..n.min(8)];
            bvh_angles(player.rotations(0)[j], &axes[j], (f > 0).then_some(&previous[j][..]), out);
            previous[j].copy_from_slice(out);
            let mut rotation = out.iter();
            for channel in &joint.channels {
                values.push(match channel {
                    Channel::Position(a) if j == 0 => root.to_array()[a.index()],
                    Channel::Position(a) => joint.offset[a.index()],
                    Channel::Rotation(_) => *rotation.next().expect("one angle per rotation channel"),
                });
            }
        }
    }
    Motion::new(skeleton, 1.0 / fps, values)
}
