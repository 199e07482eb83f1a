//! What `cpgmotion inspect` reports about a clip: its size and its cycles, in seconds
//! of the original clip (a dropped T-pose counts in the timeline).

use super::cycles::{analyse, CycleOptions};
use super::Signals;
use crate::mocap::Motion;

/// Largest frame-to-frame jump (rad) a channel may make and still find periods: larger
/// ones are conversion flips, not motion.
pub const MAX_PERIOD_CHANNEL_STEP: f64 = 0.5235987755982988; // 30 degrees

/// The summary of a clip.
#[derive(Debug, Clone, PartialEq)]
pub struct Inspection {
    /// Frames per second.
    pub fps: f64,
    /// Frames in the file.
    pub frames: usize,
    /// Duration of the file, s.
    pub duration: f64,
    /// Whether frame 0 is a synthetic T-pose (dropped from the analysis).
    pub dropped_t_pose: bool,
    /// The steady cyclic segment, start and end, s.
    pub segment: (f64, f64),
    /// Period, s (0 when none was found).
    pub period: f64,
    /// Whole cycles cut in the segment.
    pub cycles: usize,
    /// Normalised autocorrelation at the period over the segment.
    pub periodicity: f64,
    /// Whether the clip is cyclic.
    pub cyclic: bool,
    /// Why (or why not).
    pub reason: String,
}

/// Signals, cycles and the summary of `motion`.
pub fn inspect(motion: &Motion) -> Inspection {
    let signals = Signals::of(motion);
    let names: Vec<String> = motion.skeleton.joints.iter().map(|j| j.name.clone()).collect();
    let (channels, values) = signals.channels(&names);
    let period_channels = signals.period_channels(MAX_PERIOD_CHANNEL_STEP);
    let c = analyse(&values, channels.len(), &period_channels, motion.frame_time, &CycleOptions::default());
    let offset = signals.frames.start;
    let time = |f: usize| (f + offset) as f64 * motion.frame_time;
    Inspection {
        fps: motion.fps(),
        frames: motion.frames(),
        duration: motion.frames() as f64 * motion.frame_time,
        dropped_t_pose: signals.dropped_t_pose,
        segment: (time(c.segment.start), time(c.segment.end)),
        period: c.period,
        cycles: c.starts.len().saturating_sub(1),
        periodicity: c.periodicity,
        cyclic: c.cyclic,
        reason: c.reason,
    }
}
