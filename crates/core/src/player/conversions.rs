//! A channel's conversion compiled for playback (its phases' sines and cosines
//! precomputed, its arguments softly limited beyond the fitted range), and every
//! channel's conversion laid out to run four channels at a time with the same bits.

use crate::conversion::{chebyshev, mode, MAX_HARMONICS};
use crate::math;
use crate::model::Model;
use wide::f64x4;

/// One channel's conversion, ready to evaluate.
#[derive(Debug, Clone, Copy)]
pub struct CompiledConversion {
    /// Driving controller.
    pub controller: usize,
    /// 1 / scale.
    inverse_scale: f64,
    /// Number of modes.
    modes: usize,
    /// (cos phi_h, sin phi_h).
    cos_sin: [(f64, f64); MAX_HARMONICS],
    /// a_0..a_N.
    coefficients: [f64; MAX_HARMONICS + 1],
    /// Largest |m_h / s| over the fitted cycle, per mode, raised by [`LIMIT_MARGIN`]:
    /// beyond it the argument of modes 3 and up is softly limited (see [`soft_limit`]).
    limits: [f64; MAX_HARMONICS],
}

/// Share by which a mode's soft limit lies beyond the largest argument among the fitted
/// cycle's samples. The steady motion's peaks fall between the samples and its played
/// cycle differs slightly from the recorded one (up to 0.11% beyond on two walks and the
/// march, 100 samples a cycle); without the margin the steady motion was softly limited
/// a few times a frame, which bent it slightly and took every such lane group down the
/// scalar path.
pub const LIMIT_MARGIN: f64 = 0.01;

/// Share of a mode's fitted range by which its argument may exceed it.
pub const EXTRAPOLATION: f64 = 0.1;

/// `z` when |z| <= `limit`, else limited smoothly to within `limit (1 + EXTRAPOLATION)`:
/// `limit + e tanh((|z| - limit) / e)` with e = EXTRAPOLATION x limit, which has the slope
/// and curvature of the identity where it starts (no kink, no jerk). A Chebyshev
/// polynomial of degree 3 to 8 fitted over the drive's range grows explosively beyond it
/// (T_8(1.25) = 128), and a push, a blend's first moments or a large tonic change take the
/// drive there; modes 1 and 2 (the paper's) extrapolate mildly and are left exact, so a
/// tonic change still reshapes the motion as in the paper's figure 5.
#[inline]
pub fn soft_limit(z: f64, limit: f64) -> f64 {
    let x = z.abs();
    if x <= limit {
        return z;
    }
    let e = EXTRAPOLATION * limit;
    (limit + e * math::tanh((x - limit) / e)).copysign(z)
}

impl CompiledConversion {
    /// Channel `c` of `model`, compiled: its modes' limits are the largest |m_h / s| over
    /// the model's fitted cycle, plus [`LIMIT_MARGIN`].
    pub fn compile(model: &Model, c: usize) -> CompiledConversion {
        let conv = &model.channels[c].conversion;
        let n_ctrl = model.network.controllers.len();
        let mut cos_sin = [(1.0, 0.0); MAX_HARMONICS];
        let mut coefficients = [0.0; MAX_HARMONICS + 1];
        let mut limits = [0.0; MAX_HARMONICS];
        for (h, &phase) in conv.phases.iter().enumerate() {
            cos_sin[h] = (math::cos(phase), math::sin(phase));
            let i = conv.controller;
            limits[h] = (0..model.phase_samples())
                .map(|s| {
                    let (theta, dtheta) = (model.cycle_theta[s * n_ctrl + i], model.cycle_dtheta[s * n_ctrl + i]);
                    mode(theta / conv.scale, dtheta / (conv.omega * conv.scale), cos_sin[h]).abs()
                })
                .fold(0.0, f64::max)
                * (1.0 + LIMIT_MARGIN);
        }
        coefficients[..conv.coefficients.len()].copy_from_slice(&conv.coefficients);
        CompiledConversion {
            controller: conv.controller,
            inverse_scale: 1.0 / conv.scale,
            modes: conv.phases.len(),
            cos_sin,
            coefficients,
            limits,
        }
    }

    /// Number of modes (0: a constant).
    pub fn modes(&self) -> usize {
        self.modes
    }

    /// Whether the normalised state (u, v) (see [`apply_normalised`](Self::apply_normalised))
    /// is within every soft limit, so the conversion is exact there.
    pub fn within_limits(&self, u: f64, v: f64) -> bool {
        (2..self.modes).all(|h| mode(u, v, self.cos_sin[h]).abs() <= self.limits[h])
    }

    /// The output for controller state (theta, dtheta) at angular frequency `omega`, the
    /// controller's amplitude being `gain` times the fitted one.
    #[inline]
    pub fn apply(&self, theta: f64, dtheta: f64, omega: f64, gain: f64) -> f64 {
        let k = self.inverse_scale / gain;
        self.apply_normalised(theta * k, dtheta * k / omega)
    }

    /// The output for the normalised state u = theta / s, v = dtheta / (Omega s) (s the
    /// controller's fitted amplitude, the same for every channel it drives: compute it
    /// once per controller).
    #[inline]
    pub fn apply_normalised(&self, u: f64, v: f64) -> f64 {
        let mut q = self.coefficients[0];
        for h in 0..self.modes {
            let m = mode(u, v, self.cos_sin[h]);
            let m = if h >= 2 { soft_limit(m, self.limits[h]) } else { m };
            q += self.coefficients[h + 1] * chebyshev(m, h + 1);
        }
        q
    }
}

/// Channels evaluated side by side, one per SIMD lane.
const LANES: usize = 4;

/// Mode h of up to [`LANES`] channels' conversions (lane l: the group's channel l).
#[derive(Debug, Clone, Copy)]
struct ModeLanes {
    cos: f64x4,
    sin: f64x4,
    /// a_h.
    coefficient: f64x4,
    /// Where the argument's soft limit starts (modes 3 and up; infinite in lanes without
    /// this mode).
    limit: f64x4,
    /// A mask: set in the lanes whose channel has this mode.
    active: f64x4,
}

/// Up to [`LANES`] channels evaluated together.
#[derive(Debug, Clone, Copy)]
struct ChannelGroup {
    /// Output channel of each used lane (`len` of them).
    channels: [usize; LANES],
    len: usize,
    /// Driving controller of each lane (padding lanes repeat lane 0's).
    controllers: [usize; LANES],
    /// a_0.
    constant: f64x4,
    /// Its modes are `ConversionLanes::modes[first..first + count]`.
    first: usize,
    count: usize,
}

/// Every channel's conversion laid out to be evaluated four channels at a time (one per
/// SIMD lane of `wide::f64x4`): the same IEEE operations in the same order per lane as
/// [`CompiledConversion::apply_normalised`], so the same bits, at a quarter of the
/// instructions. Channels are grouped by their number of modes (most first), so the
/// lanes of a group rarely idle; channels without a mode are constants.
#[derive(Debug, Clone)]
pub struct ConversionLanes {
    /// (channel, a_0) of every channel without a mode.
    constants: Vec<(usize, f64)>,
    groups: Vec<ChannelGroup>,
    modes: Vec<ModeLanes>,
}

impl ConversionLanes {
    /// Lays out `conversions` (in channel order).
    pub fn new(conversions: &[CompiledConversion]) -> ConversionLanes {
        let constants =
            conversions.iter().enumerate().filter(|(_, c)| c.modes == 0).map(|(i, c)| (i, c.coefficients[0])).collect();
        let mut moving: Vec<usize> = (0..conversions.len()).filter(|&i| conversions[i].modes > 0).collect();
        // Stable: equal mode counts keep channel order.
        moving.sort_by_key(|&i| std::cmp::Reverse(conversions[i].modes));
        let mut groups = Vec::with_capacity(moving.len().div_ceil(LANES));
        let mut modes = Vec::new();
        for chunk in moving.chunks(LANES) {
            let lane = |l: usize| &conversions[chunk[l.min(chunk.len() - 1)]];
            let lanes = |f: &dyn Fn(usize) -> f64| f64x4::new(std::array::from_fn(f));
            let count = lane(0).modes;
            let first = modes.len();
            for h in 0..count {
                let has = |l: usize| l < chunk.len() && h < lane(l).modes;
                modes.push(ModeLanes {
                    cos: lanes(&|l| lane(l).cos_sin[h].0),
                    sin: lanes(&|l| lane(l).cos_sin[h].1),
                    coefficient: lanes(&|l| lane(l).coefficients[h + 1]),
                    limit: lanes(&|l| if has(l) { lane(l).limits[h] } else { f64::INFINITY }),
                    active: lanes(&|l| if has(l) { 1.0 } else { 0.0 }).simd_gt(f64x4::ZERO),
                });
            }
            groups.push(ChannelGroup {
                channels: std::array::from_fn(|l| chunk[l.min(chunk.len() - 1)]),
                len: chunk.len(),
                controllers: std::array::from_fn(|l| lane(l).controller),
                constant: lanes(&|l| lane(l).coefficients[0]),
                first,
                count,
            });
        }
        ConversionLanes { constants, groups, modes }
    }

    /// Every channel's output into `outputs` (shape (channels,)) from each controller's
    /// normalised state (u, v) (see [`CompiledConversion::apply_normalised`]), shape
    /// (n_controllers,).
    pub fn evaluate(&self, states: &[(f64, f64)], outputs: &mut [f64]) {
        for &(c, a0) in &self.constants {
            outputs[c] = a0;
        }
        for g in &self.groups {
            let u = f64x4::new(g.controllers.map(|i| states[i].0));
            let v = f64x4::new(g.controllers.map(|i| states[i].1));
            let modes = &self.modes[g.first..g.first + g.count];
            // One copy per mode count: the loops unroll, every degree known.
            let q = match g.count {
                1 => group_output::<1>(modes, u, v, g.constant),
                2 => group_output::<2>(modes, u, v, g.constant),
                3 => group_output::<3>(modes, u, v, g.constant),
                4 => group_output::<4>(modes, u, v, g.constant),
                5 => group_output::<5>(modes, u, v, g.constant),
                6 => group_output::<6>(modes, u, v, g.constant),
                7 => group_output::<7>(modes, u, v, g.constant),
                _ => group_output::<MAX_HARMONICS>(modes, u, v, g.constant),
            }
            .to_array();
            for (&c, &x) in g.channels[..g.len].iter().zip(&q) {
                outputs[c] = x;
            }
        }
    }
}

/// The outputs of a group's lanes with `N` modes (`modes`, shape (N,)) at the normalised
/// states (u, v): [`CompiledConversion::apply_normalised`] lane by lane. Written out mode
/// by mode so that every loop unrolls (each mode's degree is a constant).
#[inline(always)]
fn group_output<const N: usize>(modes: &[ModeLanes], u: f64x4, v: f64x4, constant: f64x4) -> f64x4 {
    assert!(modes.len() == N && N <= MAX_HARMONICS);
    let mut q = constant;
    q = mode_term::<1>(&modes[0], u, v, q);
    if N > 1 {
        q = mode_term::<2>(&modes[1], u, v, q);
    }
    if N > 2 {
        q = mode_term::<3>(&modes[2], u, v, q);
    }
    if N > 3 {
        q = mode_term::<4>(&modes[3], u, v, q);
    }
    if N > 4 {
        q = mode_term::<5>(&modes[4], u, v, q);
    }
    if N > 5 {
        q = mode_term::<6>(&modes[5], u, v, q);
    }
    if N > 6 {
        q = mode_term::<7>(&modes[6], u, v, q);
    }
    if N > 7 {
        q = mode_term::<8>(&modes[7], u, v, q);
    }
    q
}

/// `q` plus mode `m`'s term a_D T_D(mode), D its degree (1-based), in the lanes that have it.
#[inline(always)]
fn mode_term<const D: usize>(m: &ModeLanes, u: f64x4, v: f64x4, q: f64x4) -> f64x4 {
    let z = u * m.cos + v * m.sin;
    let z = if D >= 3 { soft_limit_lanes(z, m.limit) } else { z };
    m.active.select(q + m.coefficient * chebyshev_lanes::<D>(z), q)
}

/// [`soft_limit`] in every lane: exact while every |z| is within its limit (the usual
/// case), lane by lane through the scalar function otherwise (NaN included).
#[inline]
fn soft_limit_lanes(z: f64x4, limit: f64x4) -> f64x4 {
    if z.abs().simd_le(limit).all() {
        return z;
    }
    let (z, limit) = (z.to_array(), limit.to_array());
    f64x4::new(std::array::from_fn(|l| soft_limit(z[l], limit[l])))
}

/// [`chebyshev`] in every lane, degree `D` >= 1: the same recurrence.
#[inline(always)]
fn chebyshev_lanes<const D: usize>(z: f64x4) -> f64x4 {
    let two_z = f64x4::splat(2.0) * z;
    let (mut previous, mut current) = (f64x4::ONE, z);
    for _ in 1..D {
        (previous, current) = (current, two_z * current - previous);
    }
    current
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::random::SplitMix64;

    /// `count` conversions of random shape (0 to 8 modes, 3 controllers), with limits
    /// small enough that some arguments go beyond them.
    fn random_conversions(rng: &mut SplitMix64, count: usize) -> Vec<CompiledConversion> {
        (0..count)
            .map(|_| {
                let modes = (rng.next_u64() % (MAX_HARMONICS as u64 + 1)) as usize;
                let mut c = CompiledConversion {
                    controller: (rng.next_u64() % 3) as usize,
                    inverse_scale: 1.0,
                    modes,
                    cos_sin: [(1.0, 0.0); MAX_HARMONICS],
                    coefficients: [0.0; MAX_HARMONICS + 1],
                    limits: [0.0; MAX_HARMONICS],
                };
                c.coefficients[0] = rng.symmetric();
                for h in 0..modes {
                    let phase = rng.uniform(-3.2, 3.2);
                    c.cos_sin[h] = (math::cos(phase), math::sin(phase));
                    c.coefficients[h + 1] = rng.symmetric();
                    c.limits[h] = rng.uniform(0.5, 1.5);
                }
                c
            })
            .collect()
    }

    #[test]
    fn the_lanes_give_every_channel_the_bits_of_its_own_conversion() {
        let mut rng = SplitMix64(5);
        // 23 channels: groups of four with a partly filled last one.
        let conversions = random_conversions(&mut rng, 23);
        let lanes = ConversionLanes::new(&conversions);
        let mut outputs = vec![f64::NAN; conversions.len()];
        let mut limited = 0;
        for trial in 0..500 {
            // Mostly within the limits, sometimes far beyond (soft-limited lanes), and
            // one non-finite state.
            let spread = if trial % 5 == 0 { 4.0 } else { 1.0 };
            let mut states: Vec<(f64, f64)> =
                (0..3).map(|_| (spread * rng.symmetric(), spread * rng.symmetric())).collect();
            if trial == 7 {
                states[1].0 = f64::NAN;
            }
            lanes.evaluate(&states, &mut outputs);
            for (c, conv) in conversions.iter().enumerate() {
                let (u, v) = states[conv.controller];
                let want = conv.apply_normalised(u, v);
                assert_eq!(
                    outputs[c].to_bits(),
                    want.to_bits(),
                    "channel {c}, trial {trial}: {} vs {want}",
                    outputs[c]
                );
                limited += usize::from(!conv.within_limits(u, v));
            }
        }
        assert!(limited > 100, "only {limited} evaluations reached a soft limit");
    }
}
