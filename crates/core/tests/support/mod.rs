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

/// The shared motion-capture folder (`../shared/mocap` beside the repository). Tests that
/// call this carry `#[cfg_attr(mocap_missing, ignore = ...)]` (the build script sets
/// `mocap_missing` when the folder is absent), so they are reported ignored, not run.
pub fn mocap_dir() -> std::path::PathBuf {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/mocap");
    assert!(dir.is_dir(), "no motion capture at {} (the tests need ../shared/mocap)", dir.display());
    dir
}

/// Every `.bvh` file below `dir`, sorted.
pub fn bvh_files(dir: &std::path::Path) -> Vec<std::path::PathBuf> {
    let mut out = Vec::new();
    let mut todo = vec![dir.to_path_buf()];
    while let Some(d) = todo.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                todo.push(path);
            } else if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("bvh")) {
                out.push(path);
            }
        }
    }
    out.sort();
    out
}

/// Per frame of `rotations` (each frame every joint's rotation, frames `1 / fps` s
/// apart), every joint's angular velocity between it and the next frame, rad/s (a
/// rotation vector per joint, flattened): its second difference is the angular jerk.
pub fn angular_velocities(rotations: &[Vec<glam::DQuat>], fps: f64) -> Vec<Vec<f64>> {
    rotations
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(&w[1])
                .flat_map(|(a, b)| (cpgmotion_core::signals::rotations::log(a.inverse() * *b) * fps).to_array())
                .collect()
        })
        .collect()
}

/// Largest |second difference| x fps^2 of any channel of `frames[a..b]` (of angular
/// velocities at `fps`: the angular jerk, rad/s^3).
pub fn peak_second_difference(frames: &[Vec<f64>], fps: f64, a: usize, b: usize) -> f64 {
    (a.max(2)..b.min(frames.len()))
        .flat_map(|f| {
            frames[f].iter().zip(&frames[f - 1]).zip(&frames[f - 2]).map(|((x, y), z)| (x - 2.0 * y + z).abs())
        })
        .fold(0.0, f64::max)
        * fps
        * fps
}
