//! Measuring an oscillation: frequency, amplitude and relative phase of sampled signals.
//! Used to annotate figures, by tests, and to calibrate stiffness to a period (`calibrate.rs`).

use crate::math;
use std::f64::consts::TAU;

/// Frequency and size of a sampled oscillation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillation {
    /// Frequency, Hz, from the mean period between upward crossings of the mean.
    pub frequency: f64,
    /// Half the peak-to-peak range over the whole cycles measured.
    pub amplitude: f64,
    /// Mean of the signal.
    pub mean: f64,
    /// Number of whole cycles measured.
    pub cycles: usize,
}

/// Times (s) at which `signal`, sampled every `dt` s from t = 0, crosses `level`
/// upwards, linearly interpolated between samples.
pub fn upward_crossings(signal: &[f64], dt: f64, level: f64) -> Vec<f64> {
    signal
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[0] < level && w[1] >= level)
        .map(|(i, w)| (i as f64 + (level - w[0]) / (w[1] - w[0])) * dt)
        .collect()
}

fn mean(signal: &[f64]) -> f64 {
    signal.iter().sum::<f64>() / signal.len() as f64
}

/// Frequency and amplitude of `signal` (sampled every `dt` s), or `None` when it holds
/// fewer than two whole cycles or is flat (range below `1e-9`).
pub fn measure(signal: &[f64], dt: f64) -> Option<Oscillation> {
    if signal.len() < 3 || dt.is_nan() || dt <= 0.0 {
        return None;
    }
    let m = mean(signal);
    let crossings = upward_crossings(signal, dt, m);
    if crossings.len() < 3 {
        return None;
    }
    let (first, last) = (crossings[0], crossings[crossings.len() - 1]);
    let window = &signal[(first / dt).floor() as usize..=((last / dt).ceil() as usize).min(signal.len() - 1)];
    let (hi, lo) = (extremum(window, 1.0), -extremum(window, -1.0));
    // NaN anywhere makes the range NaN: refused with the flat signals.
    if (hi - lo).is_nan() || hi - lo <= 1e-9 {
        return None;
    }
    let cycles = crossings.len() - 1;
    Some(Oscillation { frequency: cycles as f64 / (last - first), amplitude: 0.5 * (hi - lo), mean: m, cycles })
}

/// Largest value of `sign * signal`, refined by the parabola through the best sample and
/// its neighbours, so the peak of a smooth signal is found to O(dt^4) instead of O(dt^2).
fn extremum(signal: &[f64], sign: f64) -> f64 {
    let (i, &best) =
        signal.iter().enumerate().max_by(|a, b| (sign * a.1).total_cmp(&(sign * b.1))).expect("non-empty window");
    let best = sign * best;
    if i == 0 || i + 1 == signal.len() {
        return best;
    }
    let (l, r) = (sign * signal[i - 1], sign * signal[i + 1]);
    let curvature = l - 2.0 * best + r;
    if curvature < 0.0 {
        best - 0.125 * (r - l) * (r - l) / curvature
    } else {
        best
    }
}

/// Phase of `other` behind `reference`, in radians within (-pi, pi]: the circular mean,
/// over the upward mean-crossings of `other`, of the time since the reference's last
/// upward crossing in units of the reference's period. Both are sampled every `dt` s.
/// `None` when either signal has fewer than two whole cycles.
pub fn phase_lag(reference: &[f64], other: &[f64], dt: f64) -> Option<f64> {
    let period = 1.0 / measure(reference, dt)?.frequency;
    measure(other, dt)?;
    let rc = upward_crossings(reference, dt, mean(reference));
    let oc = upward_crossings(other, dt, mean(other));
    let (mut s, mut c) = (0.0, 0.0);
    let mut count = 0usize;
    for &t in &oc {
        if let Some(&r) = rc.iter().rev().find(|&&r| r <= t) {
            let phase = TAU * (t - r) / period;
            s += math::sin(phase);
            c += math::cos(phase);
            count += 1;
        }
    }
    if count == 0 {
        return None;
    }
    Some(math::atan2(s, c))
}
