//! Steering (docs/player.md#steering): the direction of travel under a heading, a turn
//! rate or a path, and the lean into the turn.
//!
//! While a steering mode is active it owns the course (the mean direction of travel):
//! the clip's mean heading rate is taken out of the root's yaw rate and the commanded
//! yaw rate put in, so the within-cycle yaw oscillation of the clip's heading channel
//! stays. Every mode commands the filter input `x` of a yaw rate shaper, on the control
//! ticks: `x` moves by at most [`MAX_YAW_ACCELERATION`] x tick per tick, and the yaw
//! rate is `x` through three first-order stages of [`YAW_TIME_CONSTANT`], so the yaw
//! acceleration is continuous and the yaw jerk bounded. A heading drives `x` by a
//! braking profile on a reference course (which the course follows through the filter
//! with unit gain and a non-negative impulse response: monotonically, no overshoot).

mod csv;
mod path;
mod rig;

pub use csv::{parse_path_csv, MAX_PATH_FILE_BYTES};
pub use path::PathFollower;
pub use rig::SteeringRig;

use super::controls::MAX_TURN_RATE;
use crate::math;
use glam::{DQuat, DVec3};
use std::f64::consts::{PI, TAU};

/// Largest yaw acceleration of a steered turn, deg/s^2: from straight to the
/// [`MAX_TURN_RATE`] in half a second.
pub const MAX_YAW_ACCELERATION: f64 = 240.0;
/// Time constant of each of the three stages that smooth the yaw rate, s (0.18 s of lag
/// in all: short against a step, long against the 60 Hz tick).
pub const YAW_TIME_CONSTANT: f64 = 0.06;
/// Gravity, m/s^2, for the lean into a turn.
pub const GRAVITY: f64 = 9.81;

/// Share of the centripetal lean atan(v omega / g) a walker takes: the figure-8 walk of
/// ../shared/mocap leans 0.36, 0.59 and 0.22 of it over its three turns (0.84, 2.79 and
/// 0.69 degrees at radii of 1.95, 1.09 and 1.77 m), a least-squares share of 0.46 and of
/// 0.52 with the subject's own sideways lean fitted beside it (docs/turning.md). A walker
/// is no cyclist: the stance foot's push, not the whole body's tilt, turns most of the
/// path.
pub const LEAN_GAIN: f64 = 0.5;

/// What a steered character is asked to do.
#[derive(Debug, Clone, PartialEq)]
enum Mode {
    /// The clip's own heading (no steering: the root plays as captured).
    Off,
    /// Turn the course to this heading, rad (unwrapped near the reference course).
    Heading(f64),
    /// Turn at this rate, rad/s.
    TurnRate(f64),
    /// Follow a path.
    Path(Box<PathFollower>),
}

/// One character's steering: its mode, its course and the yaw rate shaper.
#[derive(Debug, Clone, PartialEq)]
pub struct Steering {
    mode: Mode,
    /// The course: world heading of the mean direction of travel, rad (unwrapped).
    course: f64,
    /// The course the shaper's input alone would give (a heading's braking profile acts on
    /// it): the course reaches it once the filter has settled.
    reference: f64,
    /// The shaper's input, rad/s.
    input: f64,
    /// The filter's stages, the output (the yaw rate) first, rad/s.
    stages: [f64; 3],
    /// The yaw rate at the last tick, rad/s (a pose between ticks moves from it to
    /// `stages[0]`, the rate at the next).
    rate_before: f64,
    /// Speed factor a path allows (infinite: no limit).
    speed_cap: f64,
}

impl Default for Steering {
    fn default() -> Steering {
        Steering {
            mode: Mode::Off,
            course: 0.0,
            reference: 0.0,
            input: 0.0,
            stages: [0.0; 3],
            rate_before: 0.0,
            speed_cap: f64::INFINITY,
        }
    }
}

/// `a` wrapped into (-pi, pi].
pub fn wrap(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w == -PI {
        PI
    } else {
        w
    }
}

/// The controls a steering tick sees: the character's ground position (file units),
/// smoothed speed factor and blend weight, the slowest speed factor the model plays.
pub struct TickInput {
    /// Where the root's path is (x, z), file units.
    pub position: [f64; 2],
    /// Smoothed speed factor.
    pub speed: f64,
    /// Slowest speed factor.
    pub min_speed: f64,
    /// Tick length, s.
    pub tick: f64,
    /// The yaw rate filter's step at this tick ([`yaw_alpha`]).
    pub alpha: f64,
}

/// The yaw rate filter's step per stage at a tick of `tick` s.
pub fn yaw_alpha(tick: f64) -> f64 {
    1.0 - math::exp(-tick / YAW_TIME_CONSTANT)
}

impl Steering {
    /// Whether a mode is active (the course is steered).
    pub fn active(&self) -> bool {
        self.mode != Mode::Off
    }

    /// Starts steering from the clip's own heading: `yaw` the root's yaw now (rad),
    /// `travel_yaw` the travel's direction relative to it, `states` the normalised
    /// controller states now (their phase gives the yaw oscillation, which the course
    /// leaves out), at speed factor `s` and blend weight `w`. No-op when a mode is active.
    /// The shaper starts at the clip's mean heading rate, so the yaw rate does not step.
    pub fn start(&mut self, rig: &SteeringRig, yaw: f64, travel_yaw: f64, states: &[(f64, f64)], s: f64, w: f64) {
        if self.active() {
            return;
        }
        let turn = s * rig.mean_turn(w);
        self.course = yaw + travel_yaw - rig.yaw_at(states);
        self.reference = self.course;
        self.input = turn;
        self.stages = [turn; 3];
        self.rate_before = turn;
    }

    /// Turn to world heading `degrees`, the shorter way.
    pub fn set_heading(&mut self, degrees: f64) {
        let target = degrees.to_radians();
        self.mode = Mode::Heading(self.reference + wrap(target - self.reference));
        self.speed_cap = f64::INFINITY;
    }

    /// Turn at `degrees_per_second`.
    pub fn set_turn_rate(&mut self, degrees_per_second: f64) {
        self.mode = Mode::TurnRate(degrees_per_second.to_radians());
        self.speed_cap = f64::INFINITY;
    }

    /// Follow `path` from where the character is, `position` (x, z).
    pub fn set_path(&mut self, mut path: PathFollower, position: [f64; 2]) {
        path.locate(position);
        self.mode = Mode::Path(Box::new(path));
    }

    /// The root's yaw rate (rad/s) when the clip's channels give `turn` (rad/s, already
    /// times the speed factor `s`) at blend weight `w` and the steered rate is `rate`:
    /// the clip's mean is replaced by the steered rate, its oscillation kept.
    pub fn yaw_velocity(&self, rig: &SteeringRig, turn: f64, s: f64, w: f64, rate: f64) -> f64 {
        turn - s * rig.mean_turn(w) + rate
    }

    /// The steered yaw rate at the next tick, rad/s.
    pub fn rate(&self) -> f64 {
        self.stages[0]
    }

    /// The steered yaw rate a fraction `f` of a tick after the last tick, rad/s.
    pub fn rate_at(&self, f: f64) -> f64 {
        self.rate_before + (self.stages[0] - self.rate_before) * f
    }

    /// The course, rad (unwrapped).
    pub fn course(&self) -> f64 {
        self.course
    }

    /// The speed factor `asked` as the path allows it (unchanged when it does not limit).
    pub fn capped(&self, asked: f64) -> f64 {
        if asked > self.speed_cap {
            self.speed_cap
        } else {
            asked
        }
    }

    /// Whether the speed follows a path's limit (the speed filter must run every tick).
    pub fn limits_speed(&self) -> bool {
        matches!(self.mode, Mode::Path(_))
    }

    /// A control tick: the course integrated over the tick just ended (trapezoidal, as
    /// the root's yaw), then the rate for the next tick shaped toward what the mode asks.
    pub fn tick(&mut self, rig: &SteeringRig, input: &TickInput) {
        let dt = input.tick;
        let max_rate = MAX_TURN_RATE.to_radians();
        let max_step = MAX_YAW_ACCELERATION.to_radians() * dt;
        self.course += 0.5 * (self.rate_before + self.stages[0]) * dt;
        let v = input.speed * rig.forward;
        let command = match &mut self.mode {
            Mode::Off => return,
            Mode::TurnRate(r) => *r,
            Mode::Heading(target) => {
                // Time-optimal braking at half the largest acceleration (the other half
                // is margin, so the acceleration bound never cuts the profile short),
                // linear in the last hundredths of a degree (no chatter on the grid).
                let e = *target - self.reference;
                let brake = (MAX_YAW_ACCELERATION.to_radians() * e.abs()).sqrt();
                e.signum() * max_rate.min(brake).min(e.abs() / (2.0 * dt))
            }
            // A clip that plays in place has no stride to follow a path with.
            Mode::Path(_) if rig.stride <= 0.0 => 0.0,
            Mode::Path(path) => {
                let (curvature, cap) = path.steer(input.position, self.course, rig.stride, v, 3.0 * YAW_TIME_CONSTANT);
                // A bend tighter than three quarters of the fastest turn at this speed
                // slows the character (the rest is the margin for corrections).
                let allowed = 0.75 * max_rate / (cap * rig.forward.abs()).max(1e-300);
                self.speed_cap = allowed.max(input.min_speed);
                (v * curvature).clamp(-max_rate, max_rate)
            }
        };
        let before = self.input;
        self.input += (command - self.input).clamp(-max_step, max_step);
        self.reference += 0.5 * (before + self.input) * dt;
        let alpha = input.alpha;
        self.rate_before = self.stages[0];
        self.stages[2] += (self.input - self.stages[2]) * alpha;
        self.stages[1] += (self.stages[2] - self.stages[1]) * alpha;
        self.stages[0] += (self.stages[1] - self.stages[0]) * alpha;
    }

    /// The lean into the turn at speed factor `s` and yaw rate `rate` (rad/s): a roll
    /// about the direction of travel (in the root's unturned frame) by
    /// atan(LEAN_GAIN v omega / g), toward the turn's centre, v the mean forward speed in
    /// m/s. Returns the rotation (to
    /// put between the heading and the travel joint's own) and the shift of the travel
    /// joint (unturned frame, file units) that keeps the point a leg's length below it in
    /// place.
    pub fn lean(rig: &SteeringRig, s: f64, rate: f64) -> (DQuat, DVec3) {
        let Some(metres) = rig.metres else { return (DQuat::IDENTITY, DVec3::ZERO) };
        // Turning from +Z toward +X (rate > 0), the centre is on the -(travel x up) side;
        // a positive roll about the travel tips the top toward +(travel x up), so the
        // roll is -atan(u). Its half angle's sine and cosine from cos = 1 / sqrt(1 + u^2),
        // without a transcendental function.
        let u = LEAN_GAIN * s * rig.forward * metres * rate / GRAVITY;
        let cos = 1.0 / (1.0 + u * u).sqrt();
        let (half_sin, half_cos) = (-u.signum() * (0.5 * (1.0 - cos)).sqrt(), (0.5 * (1.0 + cos)).sqrt());
        let [ax, az] = rig.travel_axis;
        let q = DQuat::from_xyzw(ax * half_sin, 0.0, az * half_sin, half_cos);
        let up = DVec3::new(0.0, rig.leg, 0.0);
        (q, q * up - up)
    }
}
