//! Helpers shared by the engine's integration tests.
#![allow(dead_code)]

use cpgmotion_core::cpg::{measure, simulate, NetworkParams, Oscillation, ParameterChange, Trace};

/// Simulates and returns the trace (panics on invalid parameters: tests pass valid ones).
pub fn run(params: &NetworkParams, duration: f64, schedule: &[ParameterChange]) -> Trace {
    simulate(params, None, duration, schedule).expect("valid parameters")
}

/// Samples of controller `ctrl`'s angle between `from` and `to` seconds.
pub fn theta_window(trace: &Trace, ctrl: usize, from: f64, to: f64) -> Vec<f64> {
    let dt = trace.time[1] - trace.time[0];
    let (a, b) = ((from / dt).round() as usize, ((to / dt).round() as usize).min(trace.n_samples() - 1));
    trace.column(&trace.theta, ctrl)[a..=b].to_vec()
}

/// Frequency and amplitude of controller `ctrl` between `from` and `to` seconds.
pub fn oscillation(trace: &Trace, ctrl: usize, from: f64, to: f64) -> Oscillation {
    let dt = trace.time[1] - trace.time[0];
    measure(&theta_window(trace, ctrl, from, to), dt).expect("an oscillation")
}

/// A small deterministic generator (xorshift64*) so tests need no RNG crate.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let u = (self.0.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * u
    }
}
