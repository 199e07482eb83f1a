//! Contact windows in the cycle's phase: when each foot is on the ground, learned from
//! the model played straight, and the weight and pivot of its lock at any phase.
//!
//! The phase of a character is the angle of its reference controller's normalised state
//! (u, v) = (theta, theta' / Omega) / (gain x scale): on the limit cycle it turns once a
//! cycle whatever the speed (Omega follows the speed, the gain the amplitude) or the
//! blend, and noise or a push only wobble it. The windows are measured on the same
//! phase, so its non-uniformity over the cycle cancels.

use crate::math;

/// Phase bins of the learned tables (the pivot, the contact flags).
pub const BINS: usize = 100;
/// Width of the moving mean that smooths the pivot table, bins.
const SMOOTH: usize = 5;
/// Length of the lock's catch at touchdown and of its release at lift-off, share of the
/// cycle (each at most half the window).
pub const RAMP: f64 = 0.08;
/// A foot joint is low when within this share of the leg's length above its lowest
/// over the cycle.
pub const LOW: f64 = 0.04;
/// A foot joint is still when its horizontal speed is under this share of the leg's
/// length per cycle (0.4 at a walk of 1.1 s and a 0.9 m leg: 0.33 m/s).
pub const STILL: f64 = 0.4;

/// The phase, in [0, 1), of the normalised state (u, v) of a controller: its angle
/// atan2(-v, u) in turns (theta = cos(2 pi p), theta' / Omega = -sin(2 pi p) is p).
pub fn phase_of(u: f64, v: f64) -> f64 {
    let p = math::atan2(-v, u) / std::f64::consts::TAU;
    if p < 0.0 {
        p + 1.0
    } else {
        p
    }
}

/// `x - y` in turns, into [0, 1).
pub fn wrap(x: f64) -> f64 {
    let r = x - x.floor();
    if r >= 1.0 {
        0.0
    } else {
        r
    }
}

/// One foot's contact window in phase and the lock's pivot along the foot over it.
#[derive(Debug, Clone, PartialEq)]
pub struct Window {
    /// Phase of touchdown, [0, 1).
    pub start: f64,
    /// Length of the window, share of the cycle, (0, 1).
    pub length: f64,
    /// Per phase bin, where the foot pivots: 0 at the ankle (heel strike), 1 at the toe
    /// (heel off), shape (BINS,).
    pub pivot: Vec<f64>,
}

/// 6 x^5 - 15 x^4 + 10 x^3 on [0, 1]: starts and ends with zero slope and curvature.
pub fn smootherstep(x: f64) -> f64 {
    let x = x.clamp(0.0, 1.0);
    x * x * x * (x * (6.0 * x - 15.0) + 10.0)
}

impl Window {
    /// The lock's weight at phase `p`: rising from 0 to 1 over [`RAMP`] after touchdown
    /// and falling back to 0 over as long before lift-off (C2 ramps, each at most half
    /// the window), 0 in the swing. The release ends at lift-off: a foot still held while
    /// the leg lifts it stretches the leg straight, and the knee then snaps to the bend
    /// of the swing when the lock lets go.
    pub fn weight(&self, p: f64) -> f64 {
        let x = wrap(p - self.start);
        if x >= self.length {
            return 0.0;
        }
        let ramp = RAMP.min(0.5 * self.length);
        smootherstep(x / ramp) * smootherstep((self.length - x) / ramp)
    }

    /// Whether phase `p` is inside the window.
    pub fn contains(&self, p: f64) -> bool {
        wrap(p - self.start) < self.length
    }

    /// The pivot at phase `p`: the periodic uniform cubic B-spline of the bins' values
    /// (at the bins' centres). It is C2 in the phase: a linear interpolation has a kink
    /// at every bin, which the anchor (moved along the foot by the pivot's change) and
    /// its height turn into jolts of the stance leg.
    pub fn pivot(&self, p: f64) -> f64 {
        let x = wrap(p) * BINS as f64 - 0.5;
        let i = x.floor();
        let f = x - i;
        let at = |k: f64| self.pivot[((i + k) as i64).rem_euclid(BINS as i64) as usize];
        let g = 1.0 - f;
        (g * g * g * at(-1.0)
            + (3.0 * f * f * f - 6.0 * f * f + 4.0) * at(0.0)
            + (3.0 * g * g * g - 6.0 * g * g + 4.0) * at(1.0)
            + f * f * f * at(2.0))
            / 6.0
    }

    /// The window of one foot from samples over at least a cycle: each sample's phase,
    /// and the ankle's and toe's heights above their lowest and horizontal speeds, in
    /// shares of the leg's length (per cycle for speeds). It opens where the ankle or
    /// the toe is low and still (touchdown) and closes where neither is low any more
    /// (lift-off). `None` if the foot is never low and still.
    pub fn learn(phase: &[f64], ankle: &[(f64, f64)], toe: &[(f64, f64)]) -> Option<Window> {
        let mut contact = [false; BINS];
        let mut low = [false; BINS];
        let mut seen = [false; BINS];
        let mut pivot = [0.0; BINS];
        let mut count = [0usize; BINS];
        for (k, &p) in phase.iter().enumerate() {
            let bin = ((wrap(p) * BINS as f64) as usize).min(BINS - 1);
            let ((ha, sa), (ht, st)) = (ankle[k], toe[k]);
            let down = (ha < LOW && sa < STILL) || (ht < LOW && st < STILL);
            contact[bin] |= down;
            low[bin] |= ha < LOW || ht < LOW;
            seen[bin] = true;
            // The lower joint carries the foot: the ankle at heel strike, the toe at
            // heel off, both when flat.
            let eps = 0.25 * LOW;
            pivot[bin] += (ha + eps) / (ha + ht + 2.0 * eps);
            count[bin] += 1;
        }
        // A bin no sample fell in takes its neighbours' (a gap of the sampling).
        for b in 0..BINS {
            if !seen[b] {
                let (l, r) = ((b + BINS - 1) % BINS, (b + 1) % BINS);
                contact[b] = contact[l] && contact[r];
                low[b] = low[l] && low[r];
            }
        }
        // The longest run of contact bins, round the cycle.
        if contact.iter().all(|&c| c) || !contact.iter().any(|&c| c) {
            return None;
        }
        let first_free = contact.iter().position(|&c| !c).expect("a bin without contact");
        let (mut best, mut run_start, mut run) = ((0, 0), 0, 0);
        for k in 1..=BINS {
            let b = (first_free + k) % BINS;
            if contact[b] {
                if run == 0 {
                    run_start = b;
                }
                run += 1;
                if run > best.1 {
                    best = (run_start, run);
                }
            } else {
                run = 0;
            }
        }
        // The foot stays planted until it lifts: at push-off the toe rolls and slides a
        // little while still on the ground.
        while best.1 < BINS - 1 && low[(best.0 + best.1) % BINS] {
            best.1 += 1;
        }
        let mut table = vec![0.0; BINS];
        for b in 0..BINS {
            table[b] = if count[b] > 0 { pivot[b] / count[b] as f64 } else { f64::NAN };
        }
        for b in 0..BINS {
            if table[b].is_nan() {
                let (l, r) = (table[(b + BINS - 1) % BINS], table[(b + 1) % BINS]);
                table[b] = if l.is_nan() {
                    r
                } else if r.is_nan() {
                    l
                } else {
                    0.5 * (l + r)
                };
            }
        }
        if table.iter().any(|x| x.is_nan()) {
            return None;
        }
        // Smoothed round the cycle (a moving mean over SMOOTH bins, three times: close to
        // a Gaussian), so that the anchor's height, which follows the pivot, has no kinks.
        for _ in 0..3 {
            let before = table.clone();
            for (b, t) in table.iter_mut().enumerate() {
                let sum: f64 = (0..SMOOTH).map(|k| before[(b + BINS + k - SMOOTH / 2) % BINS]).sum();
                *t = sum / SMOOTH as f64;
            }
        }
        Some(Window { start: best.0 as f64 / BINS as f64, length: best.1 as f64 / BINS as f64, pivot: table })
    }
}
