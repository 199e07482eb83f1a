//! The player (docs/player.md): a fitted model played in real time by many characters,
//! each with its own controls, and the export of controlled takes.
//!
//! Time runs on three grids: the network's fixed step (`dt`), control ticks every
//! [`CONTROL_TICK`] s (controls filtered and written to the network, noise advanced, the
//! root integrated), and the caller's frames (any frame time: whole steps through the
//! accumulator; the pose is computed at the end). Only the first two shape the motion, so
//! the same controls give the same motion at 30, 60 or 144 fps.
//!
//! Controls (each smoothed, see [`character`]):
//! - speed s: the stiffness calibrated to give s times the frequency (about s^2 k; the
//!   damping keeps its ratio), Omega = s Omega_0, and every tonic scaled by the factor that
//!   keeps the hip's amplitude (exact by the network's homogeneity); what that leaves of
//!   the other controllers' amplitudes the conversions divide out ([`rig::Rig::speed_factors`]);
//! - tonic (c1, c2) per controller or group;
//! - a blend toward a second model of the same skeleton: stiffness, damping, Omega,
//!   compensation and conversions move with the blend weight; each joint's mean rotation
//!   moves along the arc between the two models' means, its motion about it blends linearly;
//! - natural variation: stiffness and tonic fluctuate (Ornstein-Uhlenbeck, seeded);
//! - a push: an impulse on a controller's angle and velocity.
//!
//! Root motion ([`root_motion`]): forward progress is the forward-speed channel times s
//! (so the stride length stays the captured one), the heading the integral of the
//! heading-rate channel times s; height and sway come from their channels. They move the
//! model's travel joint (the clip's root, or the joint below a static root that carried
//! the capture's translation), in the world, then in its parent's frame.
//!
//! The controls, their limits and rules are [`controls`]; the control script's file
//! format [`script`]; the calibration of natural variation [`noise`].

pub mod character;
pub mod compensation;
pub mod controls;
pub mod conversions;
pub mod euler;
pub mod feet;
pub mod joint_lanes;
pub mod noise;
pub mod rig;
pub mod root_motion;
pub mod script;
pub mod steering;
pub mod take;

use crate::cpg::{ControllerState, NetworkBatch};
use crate::error::{Error, Result};
use crate::math;
use crate::model::Model;
use crate::signals::rotations;
use character::{Character, CONTROL_TIME_CONSTANT};
use controls::{Action, Noise};
use glam::{DQuat, DVec3};
use joint_lanes::BlendLanes;
use rig::{root_channels, Rig, MAX_CONTROLLERS};
use root_motion::{in_parent_frame, integrate_root, root_pose};
use steering::{PathFollower, SteeringRig, TickInput};

/// Interval between control ticks, s (a whole number of steps of the default dt).
pub const CONTROL_TICK: f64 = 1.0 / 60.0;

/// Fraction of a slow-down's change of time scale taken out of the PD velocities as it
/// happens: all of it leaves the amplitude short once the speed has settled (the slower
/// PD's larger resonance builds up only over its envelope time); three quarters was the
/// best of a sweep (docs/decisions.md).
const SLOW_DOWN_WARP: f64 = 0.75;

/// Fraction of a speed-up's tonic compensation that also moves the neurons' states (x
/// and adaptation) as it happens: each tick that raises the compensation by a factor r
/// scales them by r^SPEED_UP_NEURON_WARP, since the adaptation would reach its new cycle
/// only with its 2 s time constant and meanwhile overdrive the PD; 0.3 was the best of a
/// sweep (docs/decisions.md). Slow-downs move the PD velocities instead (SLOW_DOWN_WARP).
const SPEED_UP_NEURON_WARP: f64 = 0.3;

/// Most characters one player may hold.
pub const MAX_CHARACTERS: usize = 1_000_000;

// Kept inside Python and wasm objects: see the same check on the networks.
const _: () = assert!(std::mem::align_of::<Player>() <= 16);

/// Many characters playing one model (and optionally blending toward a second).
#[derive(Debug, Clone)]
pub struct Player {
    rigs: Vec<Rig>,
    network: NetworkBatch,
    characters: Vec<Character>,
    tick_steps: u64,
    /// Frame times turned into whole steps (the remainder carries over).
    clock: crate::cpg::Accumulator,
    /// Steps taken since the last tick.
    since_tick: u64,
    /// Steps taken in all.
    steps: u64,
    alpha: f64,
    /// Per character, each controller's amplitude at the current speed over the fitted
    /// one (after the tonic compensation), which its conversions divide out, shape
    /// (n_characters, n_controllers). Here, not in [`Character`], so that the pose reads
    /// them in one sweep: one heap vector per character cost a cache miss each (6% of a
    /// 10,000-character frame).
    gains: Vec<f64>,
    /// The same at the tick before (see [`Character::speed_before`]).
    gains_before: Vec<f64>,
    /// Per character, every channel's output at the current step.
    outputs: Vec<f64>,
    /// Per character, the second model's outputs (blends only).
    other: Vec<f64>,
    /// Every joint's rotation in a blend (blends only).
    blend_lanes: Option<BlendLanes>,
    /// Per character, every joint's local rotation.
    rotations: Vec<DQuat>,
    /// Per character, the root's position.
    root_positions: Vec<DVec3>,
    /// Noise scale that reproduces the captured variability (computed when first asked).
    calibrated_noise: Option<f64>,
    seed: u64,
    /// What steering needs of the models.
    steering: SteeringRig,
    /// Planted feet, once turned on ([`feet`]).
    feet: Option<feet::FootLock>,
}

/// Checks that two models can blend: the same skeleton and the same controllers.
fn check_same_rig(a: &Model, b: &Model) -> Result<()> {
    let names = |m: &Model| m.skeleton.joints.iter().map(|j| j.name.clone()).collect::<Vec<_>>();
    if names(a) != names(b) {
        return Err(Error::Invalid("the two models have different skeletons: a blend needs the same joints".into()));
    }
    let controllers = |m: &Model| m.network.controllers.iter().map(|c| c.name.clone()).collect::<Vec<_>>();
    if controllers(a) != controllers(b) || a.network.dt != b.network.dt {
        return Err(Error::Invalid(
            "the two models have different networks: a blend needs the same controllers".into(),
        ));
    }
    if a.travel_joint != b.travel_joint {
        let name = |m: &Model| m.skeleton.joints[m.travel_joint].name.clone();
        return Err(Error::Invalid(format!(
            "the two models travel in different joints ({} and {}): a blend needs the same",
            name(a),
            name(b)
        )));
    }
    Ok(())
}

impl Player {
    /// `n_characters` characters playing `model`, and able to blend toward `blend_to`.
    /// Every character starts on the model's limit cycle at phase 0, where the clip's root
    /// started. `seed` seeds the natural variation (each character its own sequence).
    pub fn new(model: &Model, blend_to: Option<&Model>, n_characters: usize, seed: u64) -> Result<Player> {
        if n_characters == 0 || n_characters > MAX_CHARACTERS {
            return Err(Error::Invalid(format!("{n_characters} characters (expected 1 to {MAX_CHARACTERS})")));
        }
        let mut rigs = vec![Rig::new(model)?];
        if let Some(b) = blend_to {
            check_same_rig(model, b)?;
            rigs.push(Rig::new(b)?);
        }
        Player::with_rigs(rigs, n_characters, seed)
    }

    /// `n_characters` characters playing compiled `rigs` (the first, blending toward the
    /// second if there is one): the rest of [`new`](Self::new), without compiling again.
    fn with_rigs(rigs: Vec<Rig>, n_characters: usize, seed: u64) -> Result<Player> {
        let model = &rigs[0].model;
        let mut network = NetworkBatch::new(&model.network, n_characters)?;
        for ch in 0..n_characters {
            for (i, s) in model.start_state.iter().enumerate() {
                network.set_state(ch, i, *s)?;
            }
        }
        let tonic: Vec<[f64; 2]> = model.network.controllers.iter().map(|c| c.tonic).collect();
        let r = &model.root_frame;
        let omega = rigs[0].omega;
        let characters = (0..n_characters)
            .map(|i| Character::new(&tonic, omega, r.start_yaw, [r.start[0], r.start[2]], seed, i))
            .collect();
        let tick_steps = ((CONTROL_TICK / model.network.dt).round() as u64).max(1);
        let tick = tick_steps as f64 * model.network.dt;
        let n_joints = model.skeleton.joints.len();
        let n_channels = model.channels.len();
        let mut player = Player {
            network,
            characters,
            tick_steps,
            clock: crate::cpg::Accumulator::new(model.network.dt),
            since_tick: 0,
            steps: 0,
            alpha: 1.0 - math::exp(-tick / CONTROL_TIME_CONSTANT),
            gains: vec![1.0; n_characters * model.network.controllers.len()],
            gains_before: vec![1.0; n_characters * model.network.controllers.len()],
            outputs: vec![0.0; n_characters * n_channels],
            other: if rigs.len() > 1 { vec![0.0; n_characters * n_channels] } else { Vec::new() },
            blend_lanes: rigs.get(1).map(|b| {
                let a = &rigs[0];
                let means: Vec<DQuat> = (0..n_joints).map(|j| mean_rotation(a, j)).collect();
                // The shorter way from the first model's mean rotation to the second's.
                let arcs: Vec<DVec3> =
                    (0..n_joints).map(|j| rotations::log(means[j].inverse() * mean_rotation(b, j))).collect();
                let moving = |rig: &Rig| rig.constant_rotations.iter().map(Option::is_none).collect::<Vec<bool>>();
                BlendLanes::new(&means, &arcs, [&moving(a), &moving(b)])
            }),
            rotations: vec![DQuat::IDENTITY; n_characters * n_joints],
            root_positions: vec![DVec3::ZERO; n_characters],
            calibrated_noise: None,
            seed,
            steering: SteeringRig::new(&rigs),
            feet: None,
            rigs: Vec::new(),
        };
        player.rigs = rigs;
        for ch in 0..n_characters {
            player.characters[ch].velocity = player.root_velocity(ch)?;
            player.pose_character(ch)?;
        }
        Ok(player)
    }

    /// Number of characters.
    pub fn n_characters(&self) -> usize {
        self.characters.len()
    }

    /// The model played (the first one).
    pub fn model(&self) -> &Model {
        &self.rigs[0].model
    }

    /// Time since the start, s.
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.model().network.dt
    }

    fn tick_length(&self) -> f64 {
        self.tick_steps as f64 * self.model().network.dt
    }

    fn check_character(&self, ch: usize) -> Result<()> {
        if ch < self.characters.len() {
            Ok(())
        } else {
            Err(Error::Invalid(format!("character {ch} out of range (the player has {})", self.characters.len())))
        }
    }

    /// The speed factors every model of the player can play (0.5 to 2, narrower where a
    /// fast clip's network stops oscillating first).
    pub fn speed_range(&self) -> (f64, f64) {
        self.rigs.iter().map(Rig::speed_range).fold((0.0, f64::INFINITY), |(lo, hi), (a, b)| (lo.max(a), hi.min(b)))
    }

    fn check_speed_range(&self, factor: f64) -> Result<()> {
        let (lo, hi) = self.speed_range();
        if (lo..=hi).contains(&factor) {
            return Ok(());
        }
        Err(Error::InvalidParameter {
            name: "speed".into(),
            value: factor,
            expected: format!(
                "this model plays speed factors from {lo:.3} to {hi:.3}; beyond them its network stops oscillating"
            ),
        })
    }

    /// Carries out `action` for character `ch` from now.
    pub fn apply(&mut self, ch: usize, action: &Action) -> Result<()> {
        self.check_character(ch)?;
        let now = self.time();
        if !matches!(action, Action::Push { .. } | Action::Noise(_)) {
            // Checked below; a refused control leaves the filters as they were, so
            // waking them costs one idle tick at most.
            self.characters[ch].settled = false;
        }
        match action {
            Action::Speed { factor, ramp } => {
                controls::check_speed(*factor)?;
                controls::check_ramp(*ramp)?;
                self.check_speed_range(*factor)?;
                self.characters[ch].speed.retarget(now, *factor, *ramp);
            }
            Action::Tonic { target, c1, c2, ramp } => {
                controls::check_tonic(*c1, *c2)?;
                controls::check_ramp(*ramp)?;
                for i in target.controllers(&self.model().network)? {
                    let t = &mut self.characters[ch].tonic[i];
                    t[0].retarget(now, *c1, *ramp);
                    t[1].retarget(now, *c2, *ramp);
                }
            }
            Action::Push { controller, theta, dtheta } => {
                controls::check_push(*theta, *dtheta)?;
                let i = controls::check_controller(controller, &self.model().network)?;
                let amplitude = self.rigs[0].amplitude[i];
                let omega = self.omega(ch);
                let mut s: ControllerState = self.network.state(ch, i)?;
                s.theta += theta * amplitude;
                s.dtheta += dtheta * amplitude * omega;
                self.network.set_state(ch, i, s)?;
            }
            Action::Blend { weight, time_constant } => {
                controls::check_blend(*weight, *time_constant)?;
                if self.rigs.len() < 2 {
                    return Err(Error::Invalid("a blend needs a second model (--blend-with)".into()));
                }
                self.characters[ch].blend = (*weight, *time_constant);
            }
            Action::Noise(noise) => {
                controls::check_noise(*noise)?;
                let scale = match noise {
                    Noise::Off => 0.0,
                    Noise::Scale(s) => *s,
                    Noise::Calibrated => self.calibrated_noise()?,
                };
                let c = &mut self.characters[ch];
                // Turning noise off leaves the controls where the noise put them: write once more.
                c.dirty = c.variation.scale != 0.0 && scale == 0.0;
                c.variation.scale = scale;
            }
            Action::Heading { degrees } => {
                controls::check_heading(*degrees)?;
                self.start_steering(ch)?;
                self.characters[ch].steering.set_heading(*degrees);
            }
            Action::TurnRate { degrees_per_second } => {
                controls::check_turn_rate(*degrees_per_second)?;
                self.start_steering(ch)?;
                self.characters[ch].steering.set_turn_rate(*degrees_per_second);
            }
            Action::Path { points, looped } => {
                let path = PathFollower::new(controls::path_points(points)?, *looped);
                self.start_steering(ch)?;
                let c = &mut self.characters[ch];
                c.steering.set_path(path, c.path);
            }
        }
        Ok(())
    }

    /// Hands character `ch`'s course to steering (once): from its root's yaw now, less
    /// the yaw oscillation at its phase.
    fn start_steering(&mut self, ch: usize) -> Result<()> {
        let n = self.model().network.controllers.len();
        let c = &self.characters[ch];
        if c.steering.active() {
            return Ok(());
        }
        let (s, w) = (c.speed_now.0, c.blend_now.0);
        let mut states = [[(0.0, 0.0); MAX_CONTROLLERS]; 2];
        self.normalised_states(ch, self.omega_at(s, w), w, &self.gains[ch * n..(ch + 1) * n], &mut states)?;
        let travel_yaw = self.model().root_frame.travel_yaw;
        let c = &mut self.characters[ch];
        c.steering.start(&self.steering, c.yaw, travel_yaw, &states[0][..n], s, w);
        Ok(())
    }

    /// Character `ch`'s heading: the world direction of its travel in the ground plane,
    /// deg in (-180, 180], from +Z toward +X. Steered, the course (the mean direction);
    /// otherwise the clip's own, at the last control tick.
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters).
    pub fn heading(&self, ch: usize) -> f64 {
        let c = &self.characters[ch];
        let course = if c.steering.active() { c.steering.course() } else { c.yaw + self.model().root_frame.travel_yaw };
        steering::wrap(course).to_degrees()
    }

    /// Character `ch`'s yaw rate, deg/s: steered, the course's; otherwise the root's, at
    /// the last control tick.
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters).
    pub fn yaw_rate(&self, ch: usize) -> f64 {
        let c = &self.characters[ch];
        let rate = if c.steering.active() { c.steering.rate_at(0.0) } else { c.velocity.1 };
        rate.to_degrees()
    }

    /// The noise scale whose generated cycle-to-cycle variability matches the clip's
    /// (see [`noise::calibrate_noise`]), computed once.
    fn calibrated_noise(&mut self) -> Result<f64> {
        if let Some(s) = self.calibrated_noise {
            return Ok(s);
        }
        let s = noise::calibrate_noise(&self.rigs[0], self.seed)?;
        self.calibrated_noise = Some(s);
        Ok(s)
    }

    /// Angular frequency the conversions of character `ch` use now, rad/s.
    fn omega(&self, ch: usize) -> f64 {
        let c = &self.characters[ch];
        self.omega_at(c.speed_now.0, c.blend_now.0)
    }

    /// The conversions' angular frequency at speed `s` and blend weight `w`, rad/s.
    fn omega_at(&self, s: f64, w: f64) -> f64 {
        let base = match self.rigs.get(1) {
            Some(b) => (1.0 - w) * self.rigs[0].omega + w * b.omega,
            None => self.rigs[0].omega,
        };
        s * base
    }

    /// Advances every character by `frame_time` s and computes their poses.
    pub fn advance(&mut self, frame_time: f64) -> Result<()> {
        let mut due = self.clock.advance(frame_time)?;
        while due > 0 {
            let chunk = due.min(self.tick_steps - self.since_tick);
            self.network.step(chunk);
            self.steps += chunk;
            self.since_tick += chunk;
            due -= chunk;
            if self.since_tick == self.tick_steps {
                self.since_tick = 0;
                self.tick()?;
                if due > 0 && self.foot_lock() {
                    // Planted feet keep their state on the tick grid (docs/planted-feet.md).
                    for ch in 0..self.characters.len() {
                        self.pose_character(ch)?;
                    }
                }
            }
        }
        for ch in 0..self.characters.len() {
            self.pose_character(ch)?;
        }
        Ok(())
    }

    /// A control tick: integrate the root over the tick, then filter the controls and
    /// write them to the network.
    fn tick(&mut self) -> Result<()> {
        let (t, tick, alpha) = (self.time(), self.tick_length(), self.alpha);
        let tau = self.model().network_period;
        let travel_yaw = self.rigs[0].model.root_frame.travel_yaw;
        let min_speed = self.speed_range().0;
        self.gains_before.copy_from_slice(&self.gains);
        for ch in 0..self.characters.len() {
            let mut velocity = self.root_velocity(ch)?;
            let c = &mut self.characters[ch];
            if c.steering.active() {
                let (s, w) = (c.speed_now.0, c.blend_now.0);
                velocity.1 = c.steering.yaw_velocity(&self.steering, velocity.1, s, w, c.steering.rate());
            }
            integrate_root(c, velocity, tick, travel_yaw);
            c.velocity = velocity;
            if c.steering.active() {
                let input = TickInput { position: c.path, speed: c.speed_now.0, min_speed, tick };
                c.steering.tick(&self.steering, &input);
            }
            let changed = c.follow(t, alpha, tick);
            c.variation.step(tick, tau);
            if changed {
                c.dirty = false;
                self.write_controls(ch)?;
            }
        }
        Ok(())
    }

    /// Writes character `ch`'s smoothed controls into the network, and keeps the gains
    /// its conversions divide out.
    fn write_controls(&mut self, ch: usize) -> Result<()> {
        let (s, w) = (self.characters[ch].speed_now.0, self.characters[ch].blend_now.0);
        let a = &self.rigs[0];
        let n = a.model.network.controllers.len();
        let gains = &mut self.gains[ch * n..(ch + 1) * n];
        let (stiffness, compensation) = {
            let fa = a.speed_factors(s, gains);
            match self.rigs.get(1).filter(|_| w > 0.0) {
                Some(b) => {
                    let mut other = [1.0; MAX_CONTROLLERS];
                    let fb = b.speed_factors(s, &mut other[..gains.len()]);
                    for (g, o) in gains.iter_mut().zip(other) {
                        *g = (1.0 - w) * *g + w * o;
                    }
                    ((1.0 - w) * fa.0 + w * fb.0, (1.0 - w) * fa.1 + w * fb.1)
                }
                None => fa,
            }
        };
        // As the motion slows (its time scale omega falling at rate d ln(omega)/dt), the
        // velocities slow with it: on the new cycle, at the same phase, they are about
        // omega'/omega as fast. The PD's velocity gets + warp x dtheta, i.e. damping
        // - warp. Without it the excess velocity after a slow-down decays only as
        // exp(-b t / 2): 5 s at 0.7x. The warp removes SLOW_DOWN_WARP of the time
        // scale's change, not all of it (see there). Not when speeding up: the PD's
        // stiffness brings the velocities up within a cycle, and warping them too makes
        // the amplitude lead the conversions' gains (which follow the smoothed speed)
        // into the range where a toe's 8-mode conversion jerks (1.7x more). A backward
        // difference: one tick late, but the warps add up to the exact
        // SLOW_DOWN_WARP x ln(omega_end / omega_start).
        let (omega, tick) = (self.omega(ch), self.tick_length());
        let c = &mut self.characters[ch];
        let warp = SLOW_DOWN_WARP * (math::ln(omega / c.written_omega) / tick).min(0.0);
        c.written_omega = omega;
        // Once the time scale has settled, write once more with no warp.
        c.dirty |= warp != 0.0;
        // The neurons' share of a speed-up: see SPEED_UP_NEURON_WARP.
        let raised = compensation / c.written_compensation;
        c.written_compensation = compensation;
        if raised > 1.0 {
            self.network.scale_neurons(ch, math::exp(SPEED_UP_NEURON_WARP * math::ln(raised)))?;
        }
        let a = &self.rigs[0];
        let c = &self.characters[ch];
        for i in 0..a.model.network.controllers.len() {
            let ca = &a.model.network.controllers[i];
            let (mut k, mut b) = (ca.stiffness, ca.damping);
            if let Some(rb) = self.rigs.get(1) {
                let cb = &rb.model.network.controllers[i];
                k = (1.0 - w) * k + w * cb.stiffness;
                b = (1.0 - w) * b + w * cb.damping;
            }
            let (nk, nc) = c.variation.factors(i);
            let scale = stiffness * nk;
            let tonic = c.tonic_now[i];
            let values = [k * scale, b * scale, tonic[0].0 * compensation * nc, tonic[1].0 * compensation * nc];
            self.network.set_controls_with_warp(ch, i, values, warp)?;
        }
        Ok(())
    }

    /// (forward speed, heading rate) of character `ch` now: the root channels times s.
    fn root_velocity(&self, ch: usize) -> Result<(f64, f64)> {
        let n = self.model().network.controllers.len();
        let c = &self.characters[ch];
        let (s, w) = (c.speed_now.0, c.blend_now.0);
        let mut states = [[(0.0, 0.0); MAX_CONTROLLERS]; 2];
        let gains = &self.gains[ch * n..(ch + 1) * n];
        let blending = self.normalised_states(ch, self.omega_at(s, w), w, gains, &mut states)?;
        let mut velocity = [0.0; 2];
        self.rigs[0].root_velocity_lanes.evaluate(&states[0][..n], &mut velocity);
        if blending {
            let mut other = [0.0; 2];
            self.rigs[1].root_velocity_lanes.evaluate(&states[1][..n], &mut other);
            for (v, o) in velocity.iter_mut().zip(other) {
                *v = (1.0 - w) * *v + w * o;
            }
        }
        Ok((s * velocity[0], s * velocity[1]))
    }

    /// Each controller's normalised state (u, v) of character `ch` into `states[r]` for
    /// each rig r (the second only while blending, at weight `w` > 0): its angle and
    /// velocity divided by its amplitude gain (`gains`, shape (n_controllers,)) and by
    /// its conversions' fitted scale, the velocity also by `omega` (rad/s). Returns
    /// whether the second rig's states were written.
    fn normalised_states(
        &self,
        ch: usize,
        omega: f64,
        w: f64,
        gains: &[f64],
        states: &mut [[(f64, f64); MAX_CONTROLLERS]; 2],
    ) -> Result<bool> {
        let n = self.model().network.controllers.len();
        let blending = self.rigs.len() > 1 && w > 0.0;
        let mut joints = [(0.0, 0.0); MAX_CONTROLLERS];
        self.network.joint_states(ch, &mut joints[..n])?;
        for (i, &(theta, dtheta)) in joints[..n].iter().enumerate() {
            let g = 1.0 / gains[i];
            let (theta, velocity) = (theta * g, dtheta * g / omega);
            let k = self.rigs[0].inverse_scale[i];
            states[0][i] = (theta * k, velocity * k);
            if blending {
                let k = self.rigs[1].inverse_scale[i];
                states[1][i] = (theta * k, velocity * k);
            }
        }
        Ok(blending)
    }

    /// Every output, rotation and the root position of character `ch` now.
    fn pose_character(&mut self, ch: usize) -> Result<()> {
        let n_channels = self.model().channels.len();
        let n_joints = self.model().skeleton.joints.len();
        let n = self.model().network.controllers.len();
        // Between two ticks the speed, blend and gains move from the last tick's values
        // to the current ones (see Character::speed_before).
        let f = self.since_tick as f64 / self.tick_steps as f64;
        let lerp = |before: f64, now: f64| before + (now - before) * f;
        let c = &self.characters[ch];
        let (s, w) = (lerp(c.speed_before, c.speed_now.0), lerp(c.blend_before, c.blend_now.0));
        let omega = self.omega_at(s, w);
        let mut gains = [1.0; MAX_CONTROLLERS];
        let (before, now) = (&self.gains_before[ch * n..(ch + 1) * n], &self.gains[ch * n..(ch + 1) * n]);
        for (g, (&before, &now)) in gains.iter_mut().zip(before.iter().zip(now)) {
            *g = lerp(before, now);
        }
        let mut states = [[(0.0, 0.0); MAX_CONTROLLERS]; 2];
        self.normalised_states(ch, omega, w, &gains[..n], &mut states)?;
        let outputs = &mut self.outputs[ch * n_channels..(ch + 1) * n_channels];
        let rotations = &mut self.rotations[ch * n_joints..(ch + 1) * n_joints];
        let a = &self.rigs[0];
        a.lanes.evaluate(&states[0][..n], outputs);
        match self.rigs.get(1).zip(self.blend_lanes.as_ref()).filter(|_| w > 0.0) {
            None => {
                for (q, constant) in rotations.iter_mut().zip(&a.constant_rotations) {
                    if let Some(c) = constant {
                        *q = *c;
                    }
                }
                a.joint_lanes.evaluate(outputs, rotations);
            }
            Some((b, blend)) => {
                let other = &mut self.other[ch * n_channels..(ch + 1) * n_channels];
                b.lanes.evaluate(&states[1][..n], other);
                // Each joint's mean rotation moves along the fixed arc from the first
                // model's to the second's, and its motion about the mean (a rotation
                // vector) blends linearly. Slerping the two live rotations instead whips
                // round where they are nearly half a turn apart (a clip's foot near gimbal
                // lock): there the arc's axis swings with every small change of either.
                blend.evaluate(w, [outputs, other], rotations);
                for (o, x) in outputs.iter_mut().zip(other.iter()) {
                    *o = (1.0 - w) * *o + w * x;
                }
            }
        }
        let first = root_channels(n_joints);
        let partial = self.since_tick as f64 * a.model.network.dt;
        let travel_yaw = a.model.root_frame.travel_yaw;
        let root = [outputs[first], outputs[first + 1], outputs[first + 2], outputs[first + 3]];
        let c = &self.characters[ch];
        let steering = c.steering.active().then_some((&self.steering, w, f));
        let (position, heading) = root_pose(c, root, s, partial, travel_yaw, steering);
        let travel = a.model.travel_joint;
        rotations[travel] = heading * rotations[travel];
        self.root_positions[ch] = match a.travel_parent {
            None => position,
            Some(parent) => in_parent_frame(parent, position, &mut rotations[travel]),
        };
        if let Some(feet) = self.feet.as_mut() {
            let on_tick = self.since_tick == 0;
            feet.pose(ch, a, states[0][feet.reference], on_tick, rotations, &mut self.root_positions[ch]);
        }
        Ok(())
    }

    /// Every joint's local rotation of character `ch`, shape (n_joints,).
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters) (as slice indexing does).
    pub fn rotations(&self, ch: usize) -> &[DQuat] {
        let n = self.model().skeleton.joints.len();
        &self.rotations[ch * n..(ch + 1) * n]
    }

    /// The root position of character `ch`, file units: the translation of the model's
    /// travel joint in its parent's frame (the root's in the world).
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters).
    pub fn root_position(&self, ch: usize) -> DVec3 {
        self.root_positions[ch]
    }

    /// The local translation of joint `j` of character `ch`, file units: the root
    /// position for the travel joint, the held translation or offset for the others.
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters) or `j` not a joint.
    pub fn translation(&self, ch: usize, j: usize) -> DVec3 {
        let rig = &self.rigs[0];
        if j == rig.model.travel_joint {
            self.root_positions[ch]
        } else {
            rig.translations[j]
        }
    }

    /// Every channel's output of character `ch` (model units), shape (channels,).
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters).
    pub fn outputs(&self, ch: usize) -> &[f64] {
        let n = self.model().channels.len();
        &self.outputs[ch * n..(ch + 1) * n]
    }

    /// The state of controller `i` of character `ch`.
    pub fn state(&self, ch: usize, i: usize) -> Result<ControllerState> {
        self.network.state(ch, i)
    }
}

/// The rotation joint `j` of `rig` oscillates about: its mean, or its fixed rotation.
fn mean_rotation(rig: &Rig, j: usize) -> DQuat {
    rig.constant_rotations[j].unwrap_or(rig.mean_rotations[j])
}
