//! One character's controls: what the user asked for (targets, ramps), their smoothed
//! values, its natural variation (seeded noise) and where its root has got to.
//!
//! Every control reaches the network through a third-order filter ([`Smoothed`], stage
//! time constant [`CONTROL_TIME_CONSTANT`]), updated on a fixed grid of control ticks, so a change made
//! in one frame never makes the stiffness or the tonic jump (which would make the
//! motion's jerk spike), and the motion does not depend on the caller's frame rate.

use super::steering::Steering;
use crate::math;
use crate::random::SplitMix64;

/// Time constant of each of the three stages of the filter every control passes through,
/// s (a step settles to 95% in about 6.3 of them: 1.1 s).
pub const CONTROL_TIME_CONSTANT: f64 = 0.18;

/// Shortest time constant of a blend (its three stages together), s: a style switch
/// asked to be faster still takes this long, so the motion's jerk stays within the two
/// gaits' own (walk to march in 0.25 s: 0.94x the march's peak jerk).
pub const MIN_BLEND_TIME_CONSTANT: f64 = 0.25;

/// Stiffness and tonic fluctuation at noise scale 1: relative standard deviation.
pub const NOISE_STIFFNESS: f64 = 0.04;
/// See [`NOISE_STIFFNESS`].
pub const NOISE_TONIC: f64 = 0.04;

/// A value moving linearly from `from` to `to` between `start` and `end` (s).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Ramp {
    from: f64,
    to: f64,
    start: f64,
    end: f64,
}

impl Ramp {
    /// Constant `value`.
    pub fn constant(value: f64) -> Ramp {
        Ramp { from: value, to: value, start: 0.0, end: 0.0 }
    }

    /// The value at time `t`.
    pub fn at(&self, t: f64) -> f64 {
        if t >= self.end {
            self.to
        } else if t <= self.start {
            self.from
        } else {
            self.from + (self.to - self.from) * (t - self.start) / (self.end - self.start)
        }
    }

    /// Whether the value stays constant from `t` on.
    pub fn done(&self, t: f64) -> bool {
        t >= self.end
    }

    /// From its value at `now` to `to` over `duration` s.
    pub fn retarget(&mut self, now: f64, to: f64, duration: f64) {
        *self = Ramp { from: self.at(now), to, start: now, end: now + duration.max(0.0) };
    }
}

/// A critically damped third-order filter (three equal first-order stages): after a step
/// of its input, its output's first and second derivatives start from zero, so a control
/// that steps (or a style that switches) makes neither the motion nor its jerk jump.
/// `.0` is the output.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Smoothed(pub f64, f64, f64);

impl Smoothed {
    /// At rest at `value`.
    pub fn at(value: f64) -> Smoothed {
        Smoothed(value, value, value)
    }

    /// One tick toward `target`; `alpha` = 1 - exp(-tick / stage time constant). Snaps to
    /// the target once within a 1e-13 relative so a settled control stops changing.
    /// Returns whether the output changed.
    pub fn follow(&mut self, target: f64, alpha: f64) -> bool {
        if self.0 == target && self.1 == target && self.2 == target {
            return false;
        }
        self.2 += (target - self.2) * alpha;
        self.1 += (self.2 - self.1) * alpha;
        let next = self.0 + (self.1 - self.0) * alpha;
        let close = |x: f64| (x - target).abs() <= 1e-13 * target.abs().max(1e-300);
        if close(next) && close(self.1) && close(self.2) {
            *self = Smoothed::at(target);
        } else {
            self.0 = next;
        }
        true
    }
}

/// The random sequence of character `character` of a player seeded with `seed`.
fn character_random(seed: u64, character: usize) -> SplitMix64 {
    SplitMix64(seed ^ (character as u64).wrapping_mul(0xD1B5_4A32_D192_ED03))
}

/// Per controller, an Ornstein-Uhlenbeck process (unit variance) for its stiffness and
/// one for its tonic.
#[derive(Debug, Clone, PartialEq)]
pub struct Variation {
    /// Relative size (0 off, 1 the default [`NOISE_STIFFNESS`] and [`NOISE_TONIC`]).
    pub scale: f64,
    /// (stiffness, tonic) process of each controller.
    pub state: Vec<[f64; 2]>,
    random: SplitMix64,
}

impl Variation {
    /// Off, for `n` controllers, seeded.
    pub fn new(n: usize, seed: u64, character: usize) -> Variation {
        Variation { scale: 0.0, state: vec![[0.0; 2]; n], random: character_random(seed, character) }
    }

    /// One tick of `tick` s with correlation time `tau` s (exact discretisation).
    pub fn step(&mut self, tick: f64, tau: f64) {
        if self.scale == 0.0 {
            return;
        }
        let a = math::exp(-tick / tau);
        let b = (1.0 - a * a).sqrt();
        for s in &mut self.state {
            for x in s.iter_mut() {
                *x = a * *x + b * self.random.normal();
            }
        }
    }

    /// Factors (stiffness, tonic) of controller `i` now.
    pub fn factors(&self, i: usize) -> (f64, f64) {
        let [k, c] = self.state[i];
        ((1.0 + self.scale * NOISE_STIFFNESS * k).max(0.5), (1.0 + self.scale * NOISE_TONIC * c).max(0.5))
    }
}

/// What one character is asked to do and where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct Character {
    /// Speed factor requested.
    pub speed: Ramp,
    /// Tonic (c1, c2) requested per controller.
    pub tonic: Vec<[Ramp; 2]>,
    /// Blend weight toward the second model requested, and its time constant, s.
    pub blend: (f64, f64),
    /// Smoothed speed factor.
    pub speed_now: Smoothed,
    /// Smoothed tonic per controller.
    pub tonic_now: Vec<[Smoothed; 2]>,
    /// Smoothed blend weight.
    pub blend_now: Smoothed,
    /// The smoothed speed and blend weight of the tick before (and the player's
    /// `gains_before`): a pose between two ticks moves from them to the current ones, so
    /// the outputs, which follow these directly, never step at a tick (the network's
    /// controls may: it integrates them).
    pub speed_before: f64,
    /// See [`speed_before`](Self::speed_before).
    pub blend_before: f64,
    /// Natural variation.
    pub variation: Variation,
    /// Heading: yaw of the root's twist, rad.
    pub yaw: f64,
    /// The root's path on the ground (x, z) at the last tick, file units.
    pub path: [f64; 2],
    /// (forward speed, heading rate) at the last tick.
    pub velocity: (f64, f64),
    /// Heading, turn rate or path, and the course they steer.
    pub steering: Steering,
    /// The conversions' angular frequency when the controls were last written, rad/s.
    pub written_omega: f64,
    /// Tonic compensation factor when the controls were last written.
    pub written_compensation: f64,
    /// The network's controls still need writing (noise just turned off).
    pub dirty: bool,
    /// Every control has reached what was asked and no ramp is running: [`follow`](Self::follow)
    /// has nothing to do until a control is asked again (which clears it).
    pub settled: bool,
}

impl Character {
    /// At rest with tonic `tonic` per controller and the conversions at `omega` rad/s,
    /// speed 1, no blend, no variation.
    pub fn new(tonic: &[[f64; 2]], omega: f64, yaw: f64, start: [f64; 2], seed: u64, index: usize) -> Character {
        Character {
            speed: Ramp::constant(1.0),
            tonic: tonic.iter().map(|&[a, b]| [Ramp::constant(a), Ramp::constant(b)]).collect(),
            blend: (0.0, CONTROL_TIME_CONSTANT),
            speed_now: Smoothed::at(1.0),
            tonic_now: tonic.iter().map(|&[a, b]| [Smoothed::at(a), Smoothed::at(b)]).collect(),
            blend_now: Smoothed::at(0.0),
            speed_before: 1.0,
            blend_before: 0.0,
            variation: Variation::new(tonic.len(), seed, index),
            yaw,
            path: start,
            velocity: (0.0, 0.0),
            steering: Steering::default(),
            written_omega: omega,
            written_compensation: 1.0,
            dirty: false,
            settled: true,
        }
    }

    /// Moves the smoothed controls one tick toward what is asked at time `t`; returns
    /// whether any changed (a settled character's network controls need no writing).
    pub fn follow(&mut self, t: f64, alpha: f64, tick: f64) -> bool {
        self.speed_before = self.speed_now.0;
        self.blend_before = self.blend_now.0;
        let changed = !self.settled && self.follow_controls(t, alpha, tick);
        changed || self.variation.scale != 0.0 || self.dirty
    }

    /// One tick of every control's filter; whether any moved. Marks the character
    /// settled when none did and no ramp is running.
    fn follow_controls(&mut self, t: f64, alpha: f64, tick: f64) -> bool {
        let mut changed = self.speed_now.follow(self.steering.capped(self.speed.at(t)), alpha);
        for (now, asked) in self.tonic_now.iter_mut().zip(&self.tonic) {
            changed |= now[0].follow(asked[0].at(t), alpha);
            changed |= now[1].follow(asked[1].at(t), alpha);
        }
        let (weight, tc) = self.blend;
        if self.blend_now.0 != weight || self.blend_now.1 != weight {
            // The blend's time constant is the whole filter's: a third per stage.
            let tc = tc.max(MIN_BLEND_TIME_CONSTANT);
            changed |= self.blend_now.follow(weight, 1.0 - math::exp(-3.0 * tick / tc));
        }
        let ramping = !(self.speed.done(t) && self.tonic.iter().all(|[c1, c2]| c1.done(t) && c2.done(t)))
            || self.steering.limits_speed();
        self.settled = !changed && !ramping;
        changed
    }
}
