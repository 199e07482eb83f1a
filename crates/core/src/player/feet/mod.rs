//! Planted feet (docs/planted-feet.md): while a foot is in its contact window it stays
//! where it touched down, by two-bone IK on hip, knee and ankle with the foot at the
//! world orientation the unlocked pose gives it; the lock is caught and released over a
//! short ramp of the phase, and the root is moved by the stance feet's would-be slip so
//! that the body goes where its feet push it.
//!
//! [`contacts`] learns the windows in phase from the model played straight, [`ik`]
//! solves a leg, [`lock`] holds a character's lock state. The player calls
//! [`FootLock::pose`] once per character and frame, after the unlocked pose.

pub mod contacts;
pub mod ik;
pub mod lock;

use super::rig::Rig;
use super::Player;
use crate::mocap::roles::Role;
use contacts::{phase_of, Window};
use glam::{DQuat, DVec3};
use lock::{FeetState, FootState};

/// Cycles the model plays straight to learn its windows (the first starts on the limit
/// cycle; the rest covers the wrap of the phase).
const LEARN_CYCLES: f64 = 1.25;

/// One leg's joints and what was learned of it.
#[derive(Debug, Clone, PartialEq)]
struct Leg {
    /// From the skeleton's root down to the ankle (or the toe, when there is one).
    chain: Vec<usize>,
    /// Positions in `chain` of the hip, knee, ankle and toe (the ankle's if none).
    hip: usize,
    knee: usize,
    ankle: usize,
    toe: usize,
    /// The knee's bend axis in its own frame, where the cycle bends it most: the hinge
    /// when the leg is straight.
    bend_axis: DVec3,
    /// When the foot is planted.
    window: Window,
    /// The ankle's and the toe's lowest height over the cycle (world, file units): where
    /// each is held when the foot pivots on it.
    ground: [f64; 2],
}

/// A leg posed: the positions of the hip, knee, ankle and toe, and the rotations of
/// each of the hip, knee and ankle and of its parent.
struct Posed {
    hip: DVec3,
    knee: DVec3,
    ankle: DVec3,
    toe: DVec3,
    /// (parent's, own) of the hip, the knee and the ankle.
    rotations: [(DQuat, DQuat); 3],
}

impl Leg {
    /// The leg on `side` (0 left, 1 right) of `rig`'s model, without its window yet.
    fn joints(rig: &Rig, side: usize) -> Option<Leg> {
        let roles = &rig.model.roles;
        let [hip, knee, ankle, toe] = if side == 0 {
            [Role::HipL, Role::KneeL, Role::AnkleL, Role::ToeL]
        } else {
            [Role::HipR, Role::KneeR, Role::AnkleR, Role::ToeR]
        };
        let (hip, knee, ankle) = (roles.get(hip)?, roles.get(knee)?, roles.get(ankle)?);
        let skeleton = &rig.model.skeleton;
        let toe = roles.get(toe).filter(|&t| crate::signals::root::ancestors(skeleton, t).contains(&ankle));
        let end = toe.unwrap_or(ankle);
        let mut chain = crate::signals::root::ancestors(skeleton, end);
        chain.push(end);
        let at = |j: usize| chain.iter().position(|&c| c == j);
        let (h, k, a) = (at(hip)?, at(knee)?, at(ankle)?);
        if !(h < k && k < a) {
            return None;
        }
        let t = toe.and_then(at).unwrap_or(a);
        let window = Window { start: 0.0, length: 0.0, pivot: Vec::new() };
        Some(Leg { chain, hip: h, knee: k, ankle: a, toe: t, bend_axis: DVec3::X, window, ground: [0.0; 2] })
    }

    /// Forward kinematics of the chain from the local `rotations` of every joint and the
    /// travel joint's translation `root`, in the travel joint's parent's frame (see
    /// [`Rig::travel_parent`]).
    fn pose(&self, rig: &Rig, rotations: &[DQuat], root: DVec3) -> Posed {
        let mut p = Posed {
            hip: DVec3::ZERO,
            knee: DVec3::ZERO,
            ankle: DVec3::ZERO,
            toe: DVec3::ZERO,
            rotations: [(DQuat::IDENTITY, DQuat::IDENTITY); 3],
        };
        let (mut t, mut q) = (DVec3::ZERO, DQuat::IDENTITY);
        for (i, &j) in self.chain.iter().enumerate() {
            let local = if j == rig.model.travel_joint { root } else { rig.translations[j] };
            t += q * local;
            let parent = q;
            q *= rotations[j];
            if i == self.hip {
                (p.hip, p.rotations[0]) = (t, (parent, q));
            } else if i == self.knee {
                (p.knee, p.rotations[1]) = (t, (parent, q));
            } else if i == self.ankle {
                (p.ankle, p.rotations[2]) = (t, (parent, q));
            }
            if i == self.toe {
                p.toe = t;
            }
        }
        p
    }
}

/// The lock of one player: the legs of its (first) model and each character's state.
#[derive(Debug, Clone, PartialEq)]
pub struct FootLock {
    legs: Vec<Leg>,
    /// The controller whose phase is the character's.
    pub(super) reference: usize,
    /// Each character's state at its last tick.
    states: Vec<FeetState>,
    /// Each character's phase at its last frame.
    shown: Vec<f64>,
    /// Whether the lock acts (off, the offsets it built stay as they were).
    on: bool,
}

/// The controller whose phase times the feet: the left hip's, else the one that swings
/// most.
fn reference_controller(rig: &Rig) -> usize {
    let network = &rig.model.network;
    network.controllers.iter().position(|c| Role::parse(&c.name) == Some(Role::HipL)).unwrap_or_else(|| {
        let mut best = 0;
        for (i, a) in rig.amplitude.iter().enumerate() {
            if *a > rig.amplitude[best] {
                best = i;
            }
        }
        best
    })
}

impl FootLock {
    /// The lock of `rig`'s model for `n` characters: its legs from the model's roles and
    /// their windows from the model played straight for [`LEARN_CYCLES`]. `None` when
    /// the model has no two legs (hip, knee and ankle each) or a foot never touches down.
    fn learn(rig: &Rig, n: usize) -> Option<FootLock> {
        let mut legs = vec![Leg::joints(rig, 0)?, Leg::joints(rig, 1)?];
        let reference = reference_controller(rig);
        let mut player = Player::with_rigs(vec![rig.clone()], 1, 0).ok()?;
        let dt = rig.model.network.dt;
        let samples = (LEARN_CYCLES * rig.model.network_period / dt).ceil() as usize;
        let mut phases = Vec::with_capacity(samples);
        let mut posed: [Vec<(DVec3, DVec3)>; 2] = [Vec::with_capacity(samples), Vec::with_capacity(samples)];
        let mut lengths = [0.0; 2];
        let mut bends = [(f64::NEG_INFINITY, DVec3::X); 2];
        for _ in 0..samples {
            player.advance(dt).ok()?;
            phases.push(player.phase(0));
            for (f, leg) in legs.iter().enumerate() {
                let p = leg.pose(rig, player.rotations(0), player.root_position(0));
                let world = |x: DVec3| match rig.travel_parent {
                    Some((t, q)) => t + q * x,
                    None => x,
                };
                posed[f].push((world(p.ankle), world(p.toe)));
                let (a, b, c) = (p.hip, p.knee, p.ankle);
                lengths[f] = (b - a).length() + (c - b).length();
                let normal = (c - a).cross(b - a);
                let bend = normal.length() / ((b - a).length() * (c - b).length()).max(f64::MIN_POSITIVE);
                if bend > bends[f].0 {
                    bends[f] = (bend, p.rotations[1].1.inverse() * normal.normalize_or_zero());
                }
            }
        }
        let cycle = rig.model.network_period;
        for (f, leg) in legs.iter_mut().enumerate() {
            let length = lengths[f];
            if length.is_nan() || length <= 0.0 {
                return None;
            }
            let series = |pick: fn(&(DVec3, DVec3)) -> DVec3| -> Vec<(f64, f64)> {
                let points: Vec<DVec3> = posed[f].iter().map(pick).collect();
                let lowest = points.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
                (0..points.len())
                    .map(|k| {
                        let (a, b) = (points[k.saturating_sub(1)], points[(k + 1).min(points.len() - 1)]);
                        let span = ((k + 1).min(points.len() - 1) - k.saturating_sub(1)) as f64 * dt;
                        let speed = DVec3::new(b.x - a.x, 0.0, b.z - a.z).length() / span;
                        ((points[k].y - lowest) / length, speed * cycle / length)
                    })
                    .collect()
            };
            leg.window = Window::learn(&phases, &series(|p| p.0), &series(|p| p.1))?;
            let lowest =
                |pick: fn(&(DVec3, DVec3)) -> DVec3| posed[f].iter().map(|p| pick(p).y).fold(f64::INFINITY, f64::min);
            leg.ground = [lowest(|p| p.0), lowest(|p| p.1)];
            leg.bend_axis = bends[f].1;
        }
        Some(FootLock { legs, reference, states: vec![FeetState::default(); n], shown: vec![0.0; n], on: true })
    }

    /// Whether foot `f` (0 left, 1 right) of character `ch` is in its window now.
    fn contact(&self, ch: usize, f: usize) -> bool {
        self.on && self.legs[f].window.contains(self.shown[ch])
    }

    /// Character `ch`'s pose with planted feet: from its unlocked local `rotations` (every
    /// joint) and travel joint translation `root` (both changed in place) at the
    /// reference controller's normalised state `(u, v)`. The lock's state moves on only
    /// `on_tick` (a control tick's time); between ticks the pose is worked out from the
    /// last tick's, so the frame rate does not change the motion.
    pub(super) fn pose(
        &mut self,
        ch: usize,
        rig: &Rig,
        uv: (f64, f64),
        on_tick: bool,
        rotations: &mut [DQuat],
        root: &mut DVec3,
    ) {
        let to_local = |d: DVec3| match rig.travel_parent {
            Some((_, q)) => q.inverse() * d,
            None => d,
        };
        let mut state = self.states[ch];
        let s = &mut state;
        *root += to_local(s.offset);
        if !self.on {
            return;
        }
        let phase = phase_of(uv.0, uv.1);
        self.shown[ch] = phase;
        let posed = [self.legs[0].pose(rig, rotations, *root), self.legs[1].pose(rig, rotations, *root)];
        let above = |p: DVec3| match rig.travel_parent {
            Some((t, q)) => t + q * p,
            None => p,
        };
        let mut weights = [0.0; 2];
        let mut pivots = [0.0; 2];
        let mut ankles = [DVec3::ZERO; 2];
        let mut toes = [DVec3::ZERO; 2];
        let mut slips = [DVec3::ZERO; 2];
        let mut mean_weights = [0.0; 2];
        for (f, leg) in self.legs.iter().enumerate() {
            weights[f] = leg.window.weight(phase);
            pivots[f] = leg.window.pivot(phase);
            ankles[f] = above(posed[f].ankle);
            toes[f] = above(posed[f].toe) - ankles[f];
            let before = &s.feet[f];
            mean_weights[f] = 0.5 * (before.weight + weights[f]);
            if s.started {
                // The slip of the pivot's own point of the foot since the frame before.
                let slip = (ankles[f] - s.offset - before.raw_ankle) + (toes[f] - before.toe) * pivots[f];
                slips[f] = DVec3::new(slip.x, 0.0, slip.z);
            }
        }
        let shift = lock::root_shift(slips, mean_weights);
        s.offset += shift;
        *root += to_local(shift);
        for (f, leg) in self.legs.iter().enumerate() {
            let ankle = ankles[f] + shift;
            let (w, pivot, toe) = (weights[f], pivots[f], toes[f]);
            let before = s.feet[f];
            let mut anchor = before.anchor;
            if w > 0.0 {
                let now = ankle + toe * pivot;
                anchor = if before.weight == 0.0 {
                    let prior = s.started.then(|| before.ankle + before.toe * pivot);
                    lock::caught(prior, now, s.phase, phase, leg.window.start)
                } else {
                    // The pivot moves along the foot: its new point is where the foot is.
                    anchor + toe * (pivot - before.pivot)
                };
                // On the ground: the pivot's point of the foot as low as the cycle takes it.
                anchor.y = leg.ground[0] + (leg.ground[1] - leg.ground[0]) * pivot;
                let target = ankle + (anchor - toe * pivot - ankle) * w;
                let p = &posed[f];
                let pose = ik::LegPose { hip: above(p.hip) + shift, knee: above(p.knee) + shift, ankle };
                let above_rotation = rig.travel_parent.map_or(DQuat::IDENTITY, |(_, q)| q);
                let [hip, knee, foot] =
                    p.rotations.map(|(parent, own)| (above_rotation * parent, above_rotation * own));
                let solved = ik::solve(&pose, target, knee.1 * leg.bend_axis, w);
                // New local rotations: the hip and the knee turned, the foot kept at its
                // world orientation (the joints between them turn with their parents).
                rotations[leg.chain[leg.hip]] = hip.0.inverse() * solved.hip_turn * hip.1;
                rotations[leg.chain[leg.knee]] = (solved.hip_turn * knee.0).inverse() * solved.knee_turn * knee.1;
                rotations[leg.chain[leg.ankle]] = (solved.knee_turn * foot.0).inverse() * foot.1;
            }
            s.feet[f] = FootState { weight: w, pivot, anchor, raw_ankle: ankle - s.offset, ankle, toe };
        }
        s.phase = phase;
        s.started = true;
        if on_tick {
            self.states[ch] = state;
        }
    }

    /// Starts the lock anew for every character (keeping the offsets made so far).
    fn restart(&mut self) {
        for s in &mut self.states {
            s.started = false;
            s.feet = [FootState::default(); 2];
        }
    }
}

impl Player {
    /// Turns planted feet on or off for every character (docs/planted-feet.md). Off
    /// (a new player's default) the motion is the pure network's; on, each foot in its
    /// contact window stays where it touched down and the root follows the stance feet.
    /// A model without two legs among its roles, or whose feet never touch down, plays
    /// without a lock. Turned off while playing, the root keeps the offset the lock gave
    /// it.
    pub fn set_foot_lock(&mut self, on: bool) {
        match (&mut self.feet, on) {
            (Some(lock), _) => {
                if on && !lock.on {
                    lock.restart();
                }
                lock.on = on;
            }
            (None, true) => self.feet = FootLock::learn(&self.rigs[0], self.characters.len()),
            (None, false) => return,
        }
        for ch in 0..self.characters.len() {
            // The characters' poses stay a function of their state: posing again only
            // (re)starts the lock.
            let _ = self.pose_character(ch);
        }
    }

    /// Whether the feet are planted (see [`set_foot_lock`](Self::set_foot_lock)).
    pub fn foot_lock(&self) -> bool {
        self.feet.as_ref().is_some_and(|l| l.on)
    }

    /// Whether the left and right foot of character `ch` are in their contact windows
    /// at the last frame posed (both false without the lock).
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters).
    pub fn foot_contacts(&self, ch: usize) -> [bool; 2] {
        assert!(ch < self.characters.len(), "character {ch} out of range");
        match &self.feet {
            Some(lock) => [lock.contact(ch, 0), lock.contact(ch, 1)],
            None => [false; 2],
        }
    }

    /// The phase of character `ch`'s cycle now, in [0, 1): the angle of its reference
    /// controller's normalised state (the left hip's, else the one that swings most).
    ///
    /// # Panics
    /// If `ch` is not below [`n_characters`](Self::n_characters).
    pub fn phase(&self, ch: usize) -> f64 {
        let reference = self.feet.as_ref().map_or_else(|| reference_controller(&self.rigs[0]), |l| l.reference);
        let (u, v) = self.reference_state(ch, reference);
        phase_of(u, v)
    }

    /// The windows the lock learned, left and right, as (touchdown phase, share of the
    /// cycle); `None` without a lock.
    pub fn foot_windows(&self) -> Option<[(f64, f64); 2]> {
        self.feet.as_ref().map(|l| [0, 1].map(|f| (l.legs[f].window.start, l.legs[f].window.length)))
    }

    /// Controller `i`'s normalised state (u, v) of character `ch` at the last tick's
    /// speed, blend and gains (on a tick, as the pose has it).
    fn reference_state(&self, ch: usize, i: usize) -> (f64, f64) {
        let n = self.model().network.controllers.len();
        let c = &self.characters[ch];
        let (s, w) = (c.speed_now.0, c.blend_now.0);
        let mut states = [[(0.0, 0.0); super::rig::MAX_CONTROLLERS]; 2];
        let gains = &self.gains[ch * n..(ch + 1) * n];
        match self.normalised_states(ch, self.omega_at(s, w), w, gains, &mut states) {
            Ok(_) => states[0][i],
            Err(_) => (1.0, 0.0),
        }
    }
}
