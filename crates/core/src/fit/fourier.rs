//! Fourier series of one cycle sampled at phases s / P (s = 0..P): the baseline the
//! conversion is judged against, and the seeds of its phases.

use crate::math;
use std::f64::consts::TAU;

/// Harmonics 0..=n of `cycle`: (amplitude, phase) with
/// `cycle[s] ~ sum_h amplitude_h cos(2 pi h s / P - phase_h)`; harmonic 0 is the mean
/// (phase 0). Needs `n < P / 2`.
pub fn harmonics(cycle: &[f64], n: usize) -> Vec<(f64, f64)> {
    let p = cycle.len() as f64;
    (0..=n)
        .map(|h| {
            let (mut re, mut im) = (0.0, 0.0);
            for (s, &v) in cycle.iter().enumerate() {
                let x = TAU * (h * s) as f64 / p;
                re += v * math::cos(x);
                im += v * math::sin(x);
            }
            let scale = if h == 0 { 1.0 / p } else { 2.0 / p };
            ((re * re + im * im).sqrt() * scale, math::atan2(im, re))
        })
        .collect()
}

/// RMS difference between `cycle` and its best series with harmonics 0..=n (the
/// least-squares fit on these samples: the truncated discrete Fourier series).
pub fn rms_error(cycle: &[f64], n: usize) -> f64 {
    let coefficients = harmonics(cycle, n);
    let p = cycle.len() as f64;
    let sum: f64 = cycle
        .iter()
        .enumerate()
        .map(|(s, &v)| {
            let fit: f64 = coefficients
                .iter()
                .enumerate()
                .map(|(h, &(a, phase))| a * math::cos(TAU * (h * s) as f64 / p - phase))
                .sum();
            (v - fit).powi(2)
        })
        .sum();
    (sum / p).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_amplitudes_and_phases_and_the_truncation_error() {
        let p = 100;
        let cycle: Vec<f64> = (0..p)
            .map(|s| {
                let x = TAU * s as f64 / p as f64;
                0.5 + 2.0 * math::cos(x - 0.3) + 0.7 * math::cos(2.0 * x - 1.1) + 0.1 * math::cos(5.0 * x)
            })
            .collect();
        let h = harmonics(&cycle, 2);
        assert!((h[0].0 - 0.5).abs() < 1e-12);
        assert!((h[1].0 - 2.0).abs() < 1e-12 && (h[1].1 - 0.3).abs() < 1e-12);
        assert!((h[2].0 - 0.7).abs() < 1e-12 && (h[2].1 - 1.1).abs() < 1e-12);
        // What is left after 2 harmonics is the 5th: RMS 0.1 / sqrt 2.
        assert!((rms_error(&cycle, 2) - 0.1 / 2f64.sqrt()).abs() < 1e-12);
        assert!(rms_error(&cycle, 5) < 1e-12);
    }
}
