//! Fitting one channel's conversion by variable projection (docs/fitting.md,
//! "Variable projection").
//!
//! For fixed phases the conversion is linear in its coefficients, so they come from
//! least squares and the fit is a search over the phases alone (Golub and Pereyra's
//! variable projection). Mode h carries harmonic h: for a near-sinusoidal controller
//! angle `u = cos(x - psi_u)`, `T_h(m_h)` is `cos(h x - h (psi_u - phi_h))`, so matching
//! the channel's h-th Fourier phase psi_h gives h candidates
//! `phi_h = psi_u - (psi_h + j pi) / h` (the sign of a_h covers the other half). Modes are added one at a time: the
//! new one starts at its best candidate, then Levenberg-Marquardt refines all phases on
//! the projected residual with Kaufman's Jacobian.

use super::fourier;
use super::least_squares::{dot, solve_spd, Qr};
use crate::conversion::{chebyshev, chebyshev_derivative, mode, MAX_HARMONICS};
use crate::math;
use std::f64::consts::PI;

/// Relative gain below which Levenberg-Marquardt stops: the error is then known to
/// better than a millionth, far below anything visible.
const CONVERGED: f64 = 1e-6;
/// Steps each candidate of a new mode gets before the best is refined to convergence.
const CANDIDATE_STEPS: usize = 6;
/// Candidates of a new mode that are refined.
const REFINED_CANDIDATES: usize = 3;
/// Most steps of the final refinement.
const MAX_STEPS: usize = 50;

/// The driving controller over one cycle, sampled at the target's phases: `u` is
/// theta / s and `v` is dtheta / (Omega s), shape (P,) each.
#[derive(Debug, Clone, Copy)]
pub struct Drive<'a> {
    /// Normalised angle.
    pub u: &'a [f64],
    /// Normalised velocity.
    pub v: &'a [f64],
}

/// A fitted conversion of one channel.
#[derive(Debug, Clone, PartialEq)]
pub struct ChannelFit {
    /// Phases phi_1..phi_N, rad.
    pub phases: Vec<f64>,
    /// Coefficients a_0..a_N, in the channel's units.
    pub coefficients: Vec<f64>,
    /// RMS error against the target, in the channel's units.
    pub rms_error: f64,
}

/// Reusable buffers of the fit of channels with P phase samples.
#[derive(Debug, Clone)]
pub struct Projection {
    qr: Qr,
    residual: Vec<f64>,
    coefficients: Vec<f64>,
    jacobian: Vec<f64>,
}

/// Mean squared error of the conversion (`phases`, `coefficients`) driven by `drive`
/// against `target`: the objective every optimiser of the comparison minimises.
pub fn objective(drive: Drive<'_>, target: &[f64], phases: &[f64], coefficients: &[f64]) -> f64 {
    let cs: Vec<(f64, f64)> = phases.iter().map(|&p| (math::cos(p), math::sin(p))).collect();
    let mut sum = 0.0;
    for (s, &t) in target.iter().enumerate() {
        let mut q = coefficients[0];
        for (h, (&c, &a)) in cs.iter().zip(&coefficients[1..]).enumerate() {
            q += a * chebyshev(mode(drive.u[s], drive.v[s], c), h + 1);
        }
        sum += (q - t) * (q - t);
    }
    sum / target.len() as f64
}

impl Projection {
    /// Buffers for P phase samples.
    pub fn new(samples: usize) -> Projection {
        Projection {
            qr: Qr::with_capacity(samples, MAX_HARMONICS + 1),
            residual: vec![0.0; samples],
            coefficients: vec![0.0; MAX_HARMONICS + 1],
            jacobian: vec![0.0; samples * MAX_HARMONICS],
        }
    }

    /// Least squares for the coefficients at `phases`; leaves the residual and the
    /// coefficients in the buffers and returns the residual sum of squares.
    fn project(&mut self, drive: Drive<'_>, target: &[f64], phases: &[f64]) -> f64 {
        let p = target.len();
        let cs: Vec<(f64, f64)> = phases.iter().map(|&f| (math::cos(f), math::sin(f))).collect();
        self.qr.factor(p, phases.len() + 1, |j, out| {
            for (s, o) in out.iter_mut().enumerate() {
                *o = if j == 0 { 1.0 } else { chebyshev(mode(drive.u[s], drive.v[s], cs[j - 1]), j) };
            }
        });
        self.residual.clear();
        self.residual.extend_from_slice(target);
        self.coefficients.resize(phases.len() + 1, 0.0);
        self.qr.solve(&mut self.residual, &mut self.coefficients);
        dot(&self.residual, &self.residual)
    }

    /// Kaufman's Jacobian of the projected residual with respect to the phases, at the
    /// state [`project`](Self::project) left, in the rotated basis Q^T (which keeps dot
    /// products): rows h-1 for phi_h, shape (N, P). Also returns the gradient term
    /// `g_h = d_h . r` (the residual r is already orthogonal to the columns).
    fn jacobian(&mut self, drive: Drive<'_>, phases: &[f64], gradient: &mut [f64]) {
        let p = self.residual.len();
        self.jacobian.resize(p * phases.len(), 0.0);
        for (i, &phase) in phases.iter().enumerate() {
            let h = i + 1;
            let (c, s) = (math::cos(phase), math::sin(phase));
            let a = self.coefficients[h];
            let row = &mut self.jacobian[i * p..(i + 1) * p];
            for (k, out) in row.iter_mut().enumerate() {
                let m = mode(drive.u[k], drive.v[k], (c, s));
                let dm = -drive.u[k] * s + drive.v[k] * c;
                *out = a * chebyshev_derivative(m, h) * dm;
            }
            gradient[i] = dot(row, &self.residual);
            // J_h = -P_perp d_h; its dot products are those of Q^T d_h without the
            // components along the columns.
            self.qr.rotate_out(row);
        }
    }

    /// Levenberg-Marquardt on all `phases` from where they are, for at most
    /// `iterations` steps or until a step gains less than [`CONVERGED`] of the residual;
    /// returns the final residual sum of squares (and leaves that fit in the buffers).
    fn refine(&mut self, drive: Drive<'_>, target: &[f64], phases: &mut [f64], iterations: usize) -> f64 {
        let n = phases.len();
        let p = target.len();
        let mut rss = self.project(drive, target, phases);
        let mut lambda = 1e-3;
        let mut trial = phases.to_vec();
        let mut g = vec![0.0; n];
        for _ in 0..iterations {
            self.jacobian(drive, phases, &mut g);
            let mut jtj = vec![0.0; n * n];
            for a in 0..n {
                let ja = &self.jacobian[a * p..(a + 1) * p];
                for b in 0..=a {
                    let jb = &self.jacobian[b * p..(b + 1) * p];
                    let v = dot(ja, jb);
                    jtj[a * n + b] = v;
                    jtj[b * n + a] = v;
                }
            }
            let mut improved = false;
            for _ in 0..8 {
                let mut m = jtj.clone();
                for a in 0..n {
                    m[a * n + a] += lambda * (jtj[a * n + a] + 1e-12);
                }
                let mut step = g.clone();
                if solve_spd(&mut m, &mut step, n).is_none() {
                    lambda *= 10.0;
                    continue;
                }
                for ((t, &f), d) in trial.iter_mut().zip(phases.iter()).zip(&step) {
                    *t = f + d;
                }
                let new = self.project(drive, target, &trial);
                if new < rss {
                    let gain = rss - new;
                    phases.copy_from_slice(&trial);
                    rss = new;
                    lambda = (lambda / 3.0).max(1e-12);
                    improved = gain > CONVERGED * rss.max(1e-300);
                    break;
                }
                lambda *= 4.0;
            }
            if !improved {
                // Leave the buffers at the accepted phases.
                rss = self.project(drive, target, phases);
                break;
            }
        }
        rss
    }

    /// Refines a conversion from the starting `phases` (their number is N).
    pub fn fit_from(&mut self, drive: Drive<'_>, target: &[f64], phases: &[f64]) -> ChannelFit {
        let mut phases = phases.to_vec();
        let rss = self.refine(drive, target, &mut phases, MAX_STEPS);
        ChannelFit {
            phases: phases.iter().map(|&f| f.rem_euclid(2.0 * PI)).collect(),
            coefficients: self.coefficients.clone(),
            rms_error: (rss / target.len() as f64).sqrt(),
        }
    }

    /// Tries `starts` pseudo-random phase vectors (seeded by `seed`) of `fit`'s number of
    /// modes, each refined a few steps, the best to the end; returns it if it beats
    /// `fit`, else `fit`. For channels where the incremental search stopped in a local
    /// minimum (their error above the Fourier series', which a good fit matches).
    pub fn search_harder(
        &mut self,
        drive: Drive<'_>,
        target: &[f64],
        fit: ChannelFit,
        starts: usize,
        seed: u64,
    ) -> ChannelFit {
        let n = fit.phases.len();
        if n == 0 {
            return fit;
        }
        let mut random = crate::random::SplitMix64(seed);
        let mut best = (f64::INFINITY, Vec::new());
        for _ in 0..starts {
            let mut phases: Vec<f64> = (0..n).map(|_| 2.0 * PI * random.unit()).collect();
            let rss = self.refine(drive, target, &mut phases, CANDIDATE_STEPS);
            if rss < best.0 {
                best = (rss, phases);
            }
        }
        let candidate = self.fit_from(drive, target, &best.1);
        if candidate.rms_error < fit.rms_error {
            candidate
        } else {
            fit
        }
    }

    /// Fits conversions of 1, 2, ... modes to `target` (shape (P,)), each seeded from the
    /// previous one, and hands each to `accept`; stops after `max_harmonics` or when
    /// `accept` returns true. Returns every fit made, fewest modes first.
    pub fn fit_increasing(
        &mut self,
        drive: Drive<'_>,
        target: &[f64],
        max_harmonics: usize,
        mut accept: impl FnMut(&ChannelFit) -> bool,
    ) -> Vec<ChannelFit> {
        let max_harmonics = max_harmonics.clamp(1, MAX_HARMONICS);
        let psi_u = fourier::harmonics(drive.u, 1)[1].1;
        let psi = fourier::harmonics(target, max_harmonics);
        let p = target.len() as f64;
        let mut phases: Vec<f64> = Vec::with_capacity(max_harmonics);
        let mut fits = Vec::with_capacity(max_harmonics);
        for h in 1..=max_harmonics {
            // Mode h from its most promising candidates (least squares with the others
            // where they are), each refined a few steps; the best is refined to the end.
            // Refining several, not just the one whose least-squares fit looks best,
            // avoids most local minima.
            let mut trial = phases.clone();
            trial.push(0.0);
            let mut candidates: Vec<(f64, f64)> = (0..h)
                .map(|j| {
                    let phase = psi_u - (psi[h].1 + j as f64 * PI) / h as f64;
                    trial[h - 1] = phase;
                    (self.project(drive, target, &trial), phase)
                })
                .collect();
            candidates.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut best = (f64::INFINITY, Vec::new());
            for &(_, phase) in candidates.iter().take(REFINED_CANDIDATES) {
                trial[..h - 1].copy_from_slice(&phases);
                trial[h - 1] = phase;
                let rss = self.refine(drive, target, &mut trial, CANDIDATE_STEPS);
                if rss < best.0 {
                    best = (rss, trial.clone());
                }
            }
            phases = best.1;
            let rss = self.refine(drive, target, &mut phases, MAX_STEPS);
            let fit = ChannelFit {
                phases: phases.iter().map(|&f| f.rem_euclid(2.0 * PI)).collect(),
                coefficients: self.coefficients.clone(),
                rms_error: (rss / p).sqrt(),
            };
            let done = accept(&fit);
            fits.push(fit);
            if done {
                break;
            }
        }
        fits
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    fn sinusoidal_drive(p: usize) -> (Vec<f64>, Vec<f64>) {
        let x = |s: usize| TAU * s as f64 / p as f64 - 0.4;
        ((0..p).map(|s| math::cos(x(s))).collect(), (0..p).map(|s| -math::sin(x(s))).collect())
    }

    #[test]
    fn a_sinusoidal_drive_fits_any_series_of_as_many_harmonics_exactly() {
        let p = 100;
        let (u, v) = sinusoidal_drive(p);
        let target: Vec<f64> = (0..p)
            .map(|s| {
                let x = TAU * s as f64 / p as f64;
                0.2 + 0.5 * math::cos(x - 2.0) - 0.3 * math::cos(2.0 * x + 0.7) + 0.1 * math::cos(3.0 * x - 0.1)
            })
            .collect();
        let mut projection = Projection::new(p);
        let fits = projection.fit_increasing(Drive { u: &u, v: &v }, &target, 3, |_| false);
        assert_eq!(fits.len(), 3);
        assert!(fits[0].rms_error > 0.1, "one mode cannot hold three harmonics");
        assert!(fits[2].rms_error < 1e-9, "rms {}", fits[2].rms_error);
        let f = &fits[2];
        let mse = objective(Drive { u: &u, v: &v }, &target, &f.phases, &f.coefficients);
        assert!((mse.sqrt() - f.rms_error).abs() < 1e-9);
    }
}
