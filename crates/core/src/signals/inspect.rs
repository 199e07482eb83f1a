//! What `cpgmotion inspect` reports about a clip: its size and its cycles, in seconds
//! of the original clip (a dropped T-pose counts in the timeline).

use super::cycles::{analyse, CycleOptions};
use super::Signals;
use crate::error::{Error, Result};
use crate::mocap::Motion;

/// Fewest frames a clip needs to be analysed (a speed needs two).
pub const MIN_FRAMES: usize = 2;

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
    /// The joint that carries the clip's translation (the root signals are its).
    pub travel_joint: String,
    /// Whether the clip has no travel (a treadmill or in-place capture, see
    /// [`super::root::in_place`]): a take of it plays in place.
    pub in_place: bool,
}

/// Everything the analysis of a clip produces: its signals and their cycles.
#[derive(Debug, Clone, PartialEq)]
pub struct Analysis {
    /// The signals (T-pose dropped).
    pub signals: Signals,
    /// Channel names, e.g. `LeftUpLeg.rx`, `root.height`.
    pub channel_names: Vec<String>,
    /// Channel values, shape (frames, channels), frame-major.
    pub values: Vec<f64>,
    /// The cycles of the values.
    pub cycles: super::cycles::Cycles,
}

/// Signals and cycles of `motion`, with the default options. Fails on a clip of fewer
/// than [`MIN_FRAMES`] frames (a file may hold none: a reader accepts `Frames: 0`).
pub fn analyse_motion(motion: &Motion) -> Result<Analysis> {
    match motion.frames() {
        0 => return Err(Error::NotCyclic("the clip has no frames".into())),
        n if n < MIN_FRAMES => {
            return Err(Error::NotCyclic(format!("clip too short: {n} frame (the analysis needs {MIN_FRAMES})")))
        }
        _ => {}
    }
    let signals = Signals::of(motion);
    let names: Vec<String> = motion.skeleton.joints.iter().map(|j| j.name.clone()).collect();
    let (channel_names, values) = signals.channels(&names);
    let period_channels = signals.period_channels(MAX_PERIOD_CHANNEL_STEP);
    let cycles = analyse(&values, channel_names.len(), &period_channels, motion.frame_time, &CycleOptions::default());
    Ok(Analysis { signals, channel_names, values, cycles })
}

/// The summary of `motion`; fails as [`analyse_motion`] does.
pub fn inspect(motion: &Motion) -> Result<Inspection> {
    let Analysis { signals, cycles: c, .. } = analyse_motion(motion)?;
    let offset = signals.frames.start;
    let time = |f: usize| (f + offset) as f64 * motion.frame_time;
    Ok(Inspection {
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
        travel_joint: motion.skeleton.joints.get(signals.travel_joint).map_or(String::new(), |j| j.name.clone()),
        in_place: super::root::in_place(&motion.skeleton, &signals.root),
    })
}
