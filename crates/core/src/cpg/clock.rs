//! The accumulator that turns arbitrary frame times into whole fixed steps, so a run
//! does not depend on the caller's frame rate.

use crate::error::{Error, Result};

/// Tolerance, in steps, when converting elapsed time to a step count: frame times such
/// as 1/144 s do not sum exactly, and 10 s must still be exactly 10/dt steps.
const STEP_TOLERANCE: f64 = 1e-7;

/// Largest frame time accepted by [`Accumulator::advance`], s.
pub const MAX_FRAME_TIME: f64 = 3600.0;

/// Counts fixed steps owed for the frame time given so far.
///
/// Elapsed time is summed with Neumaier compensation, so after millions of frames the
/// step count is still that of the exact sum.
#[derive(Debug, Clone, PartialEq)]
pub struct Accumulator {
    dt: f64,
    sum: f64,
    compensation: f64,
    steps: u64,
}

impl Accumulator {
    /// A clock at t = 0 with step `dt` (validated by the network).
    pub fn new(dt: f64) -> Self {
        Accumulator { dt, sum: 0.0, compensation: 0.0, steps: 0 }
    }

    /// Adds `frame_time` seconds and returns how many fixed steps are now due.
    pub fn advance(&mut self, frame_time: f64) -> Result<u64> {
        if !(frame_time.is_finite() && (0.0..=MAX_FRAME_TIME).contains(&frame_time)) {
            return Err(Error::InvalidParameter {
                name: "frame time".into(),
                value: frame_time,
                expected: format!("must be finite and within 0..={MAX_FRAME_TIME} s"),
            });
        }
        let t = self.sum + frame_time;
        self.compensation +=
            if self.sum.abs() >= frame_time.abs() { (self.sum - t) + frame_time } else { (frame_time - t) + self.sum };
        self.sum = t;
        let target = ((self.sum + self.compensation) / self.dt + STEP_TOLERANCE).floor() as u64;
        let due = target.saturating_sub(self.steps);
        self.steps += due;
        Ok(due)
    }

    /// Records `n` steps taken directly (not through frame time).
    pub fn add_steps(&mut self, n: u64) {
        self.steps += n;
        // Keep caller time and step time in agreement.
        self.sum = self.steps as f64 * self.dt;
        self.compensation = 0.0;
    }

    /// Fixed steps taken so far.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// Simulated time, `steps * dt`, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.dt
    }

    /// The fixed step, s.
    pub fn dt(&self) -> f64 {
        self.dt
    }
}
