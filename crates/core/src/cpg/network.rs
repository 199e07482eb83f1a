//! Running networks: one character ([`Network`]) or many independent characters of the
//! same model ([`NetworkBatch`]), each in the faster of the two layouts for its size
//! ([`super::layout`]). Both layouts do the same operations in the same order, so every
//! character's results are the same bits however it is run.

use super::clock::Accumulator;
use super::dynamics::{rk4_steps, Controls, Rk4Scratch, Vars, N_VARS};
use super::lane::{lane, pos, set_lane, with_lane, Two, V, WIDTH};
use super::layout::{AnyLayout, CharacterLanes, ControllerLanes};
use super::params::{control_limit, validate_control, Control, NetworkParams};
use crate::error::{Error, Result, MAX_MAGNITUDE};

/// Largest number of characters in one batch.
pub const MAX_CHARACTERS: usize = 1 << 20;

/// Largest magnitude accepted in a state set by the caller.
const MAX_STATE: f64 = 1e6;

/// The state of one controller.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ControllerState {
    /// Firing rate of neuron 1.
    pub x1: f64,
    /// Firing rate of neuron 2.
    pub x2: f64,
    /// Adaptation of neuron 1.
    pub a1: f64,
    /// Adaptation of neuron 2.
    pub a2: f64,
    /// Joint angle, rad.
    pub theta: f64,
    /// Joint velocity, rad/s.
    pub dtheta: f64,
}

impl ControllerState {
    /// Oscillator output y = [x1]+ - [x2]+, the PD rest position.
    pub fn y(&self) -> f64 {
        pos(self.x1) - pos(self.x2)
    }

    /// In the order x1, x2, a1, a2, theta, dtheta.
    fn as_array(&self) -> [f64; N_VARS] {
        [self.x1, self.x2, self.a1, self.a2, self.theta, self.dtheta]
    }

    fn from_array([x1, x2, a1, a2, theta, dtheta]: [f64; N_VARS]) -> Self {
        ControllerState { x1, x2, a1, a2, theta, dtheta }
    }
}

impl NetworkParams {
    /// The state a network starts from: every controller at its uncoupled rest point
    /// (x = a = c / (1 + w + beta)), with the two neurons unbalanced by the controller's
    /// `start_bias` so that the oscillation starts at once and in the intended mode.
    pub fn start_state(&self) -> Vec<ControllerState> {
        self.controllers
            .iter()
            .map(|c| {
                let o = &c.oscillator;
                let rest = |tonic: f64| tonic / (1.0 + o.mutual_inhibition + o.beta);
                let (r1, r2) = (rest(c.tonic[0]), rest(c.tonic[1]));
                ControllerState {
                    x1: r1 * (1.0 + c.start_bias),
                    x2: r2 * (1.0 - c.start_bias),
                    a1: r1,
                    a2: r2,
                    theta: 0.0,
                    dtheta: 0.0,
                }
            })
            .collect()
    }
}

/// The engine behind both fronts: `n_chars` characters in blocks laid out by `layout`.
#[derive(Debug, Clone)]
struct Engine {
    params: NetworkParams,
    layout: AnyLayout,
    n_chars: usize,
    /// `n_blocks * block_records` records; block b's are the b-th `block_records`.
    state: Vec<Vars>,
    /// One control record per state record.
    controls: Vec<Controls>,
    scratch: Rk4Scratch,
    clock: Accumulator,
    /// Per controller, the largest value of each control ([`Control::ALL`] order) that
    /// [`validate_control`] accepts: the player's per-tick writes compare against them
    /// (one division and a square root per check were 3% of a blending crowd's frame).
    control_limits: Vec<[f64; 4]>,
}

impl Engine {
    /// `n_chars` characters in the layout `choose` picks for validated parameters.
    fn new(params: &NetworkParams, n_chars: usize, choose: impl Fn(&NetworkParams) -> AnyLayout) -> Result<Self> {
        params.validate()?;
        if n_chars == 0 || n_chars > MAX_CHARACTERS {
            return Err(Error::Invalid(format!("a batch needs 1 to {MAX_CHARACTERS} characters, got {n_chars}")));
        }
        let layout = choose(params);
        let records = layout.block_records(params.controllers.len());
        let n_blocks = n_chars.div_ceil(layout.block_characters());
        // Unused lanes stay at zero state with zero controls: their derivatives are
        // exactly zero, so they cost time but never produce NaN.
        let mut engine = Engine {
            params: params.clone(),
            layout,
            n_chars,
            state: vec![Vars::zero(); n_blocks * records],
            controls: vec![Controls::zero(); n_blocks * records],
            scratch: Rk4Scratch::new(records),
            control_limits: (0..params.controllers.len())
                .map(|i| Control::ALL.map(|c| control_limit(c, params.dt, params.damping_spread(i)).min(MAX_MAGNITUDE)))
                .collect(),
            clock: Accumulator::new(params.dt),
        };
        let start = params.start_state();
        for ch in 0..n_chars {
            for (i, c) in params.controllers.iter().enumerate() {
                for control in Control::ALL {
                    engine.write_control(ch, i, control, c.control(control));
                }
                engine.write_state(ch, i, start[i]);
            }
        }
        Ok(engine)
    }

    fn n(&self) -> usize {
        self.params.controllers.len()
    }

    fn check(&self, ch: usize, ctrl: usize) -> Result<()> {
        if ch >= self.n_chars {
            return Err(Error::Invalid(format!("character {ch} out of range (batch has {})", self.n_chars)));
        }
        if ctrl >= self.n() {
            return Err(Error::Invalid(format!("controller {ctrl} out of range (network has {})", self.n())));
        }
        Ok(())
    }

    /// Index of the first record of character `ch`'s block, and its place in the block.
    fn block_of(&self, ch: usize) -> (usize, usize) {
        let per_block = self.layout.block_characters();
        ((ch / per_block) * self.layout.block_records(self.n()), ch % per_block)
    }

    /// Index of the record of controller `ctrl` of character `ch`, and its lane.
    fn record(&self, ch: usize, ctrl: usize) -> (usize, usize) {
        let (first, c) = self.block_of(ch);
        let (r, l) = self.layout.place(c, ctrl);
        (first + r, l)
    }

    /// The lane vector holding `control` in a controls record.
    fn control_lanes(c: &mut Controls, control: Control) -> &mut V {
        match control {
            Control::Stiffness => &mut c.pd.0[0],
            Control::Damping => &mut c.pd.0[1],
            Control::Tonic1 => &mut c.tonic.0[0],
            Control::Tonic2 => &mut c.tonic.0[1],
        }
    }

    fn write_control(&mut self, ch: usize, ctrl: usize, control: Control, value: f64) {
        let (r, l) = self.record(ch, ctrl);
        set_lane(Self::control_lanes(&mut self.controls[r], control), l, value);
    }

    fn read_state(&self, ch: usize, ctrl: usize) -> Result<ControllerState> {
        self.check(ch, ctrl)?;
        let (r, l) = self.record(ch, ctrl);
        Ok(ControllerState::from_array(self.state[r].unpack().map(|var| lane(var, l))))
    }

    /// (theta, dtheta) of lane `l` of a record: what a pose needs, without unpacking
    /// the neurons.
    fn joint_of(vars: &Vars, l: usize) -> (f64, f64) {
        let Two([theta, dtheta]) = vars.joint;
        (lane(theta, l), lane(dtheta, l))
    }

    fn read_joint(&self, ch: usize, ctrl: usize) -> Result<(f64, f64)> {
        self.check(ch, ctrl)?;
        let (r, l) = self.record(ch, ctrl);
        Ok(Self::joint_of(&self.state[r], l))
    }

    /// (theta, dtheta) of every controller of character `ch`, into `out` (shape (n,)).
    fn read_joints(&self, ch: usize, out: &mut [(f64, f64)]) -> Result<()> {
        self.check(ch, 0)?;
        let (first, c) = self.block_of(ch);
        for (ctrl, o) in out.iter_mut().enumerate().take(self.n()) {
            let (r, l) = self.layout.place(c, ctrl);
            *o = Self::joint_of(&self.state[first + r], l);
        }
        Ok(())
    }

    /// Scales the neurons' states (x1, x2, a1, a2) of every controller of character `ch`
    /// by `factor`, or refuses (changing nothing) a factor or result out of range.
    fn scale_neurons(&mut self, ch: usize, factor: f64) -> Result<()> {
        self.check(ch, 0)?;
        if !(factor.is_finite() && factor > 0.0) {
            return Err(Error::InvalidParameter {
                name: "neuron scale".into(),
                value: factor,
                expected: "must be finite and positive".into(),
            });
        }
        let (first, c) = self.block_of(ch);
        let too_large = (0..self.n()).any(|ctrl| {
            let (r, l) = self.layout.place(c, ctrl);
            let v = &self.state[first + r];
            [v.x.0[0], v.x.0[1], v.a.0[0], v.a.0[1]].iter().any(|&var| {
                let scaled = lane(var, l) * factor;
                !scaled.is_finite() || scaled.abs() > MAX_STATE
            })
        });
        if too_large {
            return Err(Error::Invalid(format!(
                "scaling character {ch}'s neurons by {factor} takes a state beyond {MAX_STATE}"
            )));
        }
        // Lane l times the factor, every other lane times exactly 1 (bit for bit): one
        // vector product per neuron variable, and the record's other characters (or
        // controllers) keep their bits.
        for ctrl in 0..self.n() {
            let (r, l) = self.layout.place(c, ctrl);
            let by = with_lane(V::splat(1.0), l, factor);
            let v = &mut self.state[first + r];
            v.x = Two([v.x.0[0] * by, v.x.0[1] * by]);
            v.a = Two([v.a.0[0] * by, v.a.0[1] * by]);
        }
        Ok(())
    }

    fn write_state(&mut self, ch: usize, ctrl: usize, st: ControllerState) {
        let (r, l) = self.record(ch, ctrl);
        let mut vars = self.state[r].unpack();
        for (var, value) in vars.iter_mut().zip(st.as_array()) {
            *var = with_lane(*var, l, value);
        }
        self.state[r] = Vars::pack(vars);
    }

    fn set_state(&mut self, ch: usize, ctrl: usize, st: ControllerState) -> Result<()> {
        self.check_state(ch, ctrl, &st)?;
        self.write_state(ch, ctrl, st);
        Ok(())
    }

    fn check_state(&self, ch: usize, ctrl: usize, st: &ControllerState) -> Result<()> {
        self.check(ch, ctrl)?;
        let name = &self.params.controllers[ctrl].name;
        for (label, v) in ["x1", "x2", "a1", "a2", "theta", "dtheta"].iter().zip(st.as_array()) {
            if !(v.is_finite() && v.abs() <= MAX_STATE) {
                return Err(Error::InvalidParameter {
                    name: format!("state {label} of controller {name}"),
                    value: v,
                    expected: format!("must be finite with magnitude <= {MAX_STATE}"),
                });
            }
        }
        Ok(())
    }

    fn control(&self, ch: usize, ctrl: usize, control: Control) -> Result<f64> {
        self.check(ch, ctrl)?;
        let (r, l) = self.record(ch, ctrl);
        let mut c = self.controls[r];
        Ok(lane(*Self::control_lanes(&mut c, control), l))
    }

    fn set_control(&mut self, ch: usize, ctrl: usize, control: Control, value: f64) -> Result<()> {
        self.check(ch, ctrl)?;
        let spread = self.params.damping_spread(ctrl);
        validate_control(&self.params.controllers[ctrl].name, control, value, self.params.dt, spread)?;
        self.write_control(ch, ctrl, control, value);
        Ok(())
    }

    /// Integrates `steps` fixed steps for every character. Allocation-free.
    fn integrate(&mut self, steps: u64) {
        let records = self.layout.block_records(self.n());
        let h = self.params.dt;
        let blocks = self.state.chunks_exact_mut(records).zip(self.controls.chunks_exact(records));
        // Block-outer: a block's working set stays in L1 across all its steps.
        match &self.layout {
            AnyLayout::Characters(layout) => {
                blocks.for_each(|(state, controls)| rk4_steps(layout, controls, state, &mut self.scratch, h, steps))
            }
            AnyLayout::Controllers { layout, .. } => {
                blocks.for_each(|(state, controls)| rk4_steps(layout, controls, state, &mut self.scratch, h, steps))
            }
        }
    }

    fn step(&mut self, steps: u64) {
        self.integrate(steps);
        self.clock.add_steps(steps);
    }

    fn advance(&mut self, frame_time: f64) -> Result<u64> {
        let due = self.clock.advance(frame_time)?;
        self.integrate(due);
        Ok(due)
    }
}

macro_rules! common_accessors {
    () => {
        /// The parameters the network was built from (initial control values).
        pub fn params(&self) -> &NetworkParams {
            &self.inner.params
        }

        /// Number of controllers.
        pub fn n_controllers(&self) -> usize {
            self.inner.n()
        }

        /// Simulated time, s.
        pub fn time(&self) -> f64 {
            self.inner.clock.time()
        }

        /// Fixed steps taken.
        pub fn steps(&self) -> u64 {
            self.inner.clock.steps()
        }

        /// Takes `steps` fixed steps of `params().dt`.
        pub fn step(&mut self, steps: u64) {
            self.inner.step(steps)
        }

        /// Advances by a frame time of the caller's choosing: takes the whole fixed steps
        /// now due (the remainder carries to the next call) and returns how many.
        pub fn advance(&mut self, frame_time: f64) -> Result<u64> {
            self.inner.advance(frame_time)
        }
    };
}

/// [`ControllerLanes`] with `characters` per block where the network fits in a
/// record, [`CharacterLanes`] otherwise.
fn controller_lanes(params: &NetworkParams, characters: usize) -> AnyLayout {
    match ControllerLanes::new(params) {
        Some(layout) => AnyLayout::Controllers { layout, characters },
        None => AnyLayout::Characters(CharacterLanes::new(params)),
    }
}

/// The faster layout for `n_characters`: below one full vector of characters, lanes
/// of [`CharacterLanes`] would go unused, so each character gets its own record (all
/// of them in one block, which lets the processor overlap their steps).
fn batch_layout(params: &NetworkParams, n_characters: usize) -> AnyLayout {
    if n_characters < WIDTH {
        controller_lanes(params, n_characters)
    } else {
        AnyLayout::Characters(CharacterLanes::new(params))
    }
}

// The fronts keep networks in memory of their own (a Python object is aligned to 16
// bytes), so no lane vector (64) may sit inline in one: they live in Vecs and Boxes.
const _: () = assert!(std::mem::align_of::<Network>() <= 16 && std::mem::align_of::<NetworkBatch>() <= 16);

/// One character's network.
#[derive(Debug, Clone)]
pub struct Network {
    inner: Engine,
}

impl Network {
    /// Builds a network at its start state ([`NetworkParams::start_state`]).
    pub fn new(params: &NetworkParams) -> Result<Self> {
        Ok(Network { inner: Engine::new(params, 1, |p| controller_lanes(p, 1))? })
    }

    common_accessors!();

    /// State of controller `ctrl`.
    pub fn state(&self, ctrl: usize) -> Result<ControllerState> {
        self.inner.read_state(0, ctrl)
    }

    /// Replaces the state of controller `ctrl` (finite values only).
    pub fn set_state(&mut self, ctrl: usize, state: ControllerState) -> Result<()> {
        self.inner.set_state(0, ctrl, state)
    }

    /// Replaces the state of every controller, or of none if any value is invalid.
    pub fn set_states(&mut self, states: &[ControllerState]) -> Result<()> {
        let n = self.inner.n();
        if states.len() != n {
            return Err(Error::Invalid(format!("state has {} controllers, the network {n}", states.len())));
        }
        for (i, s) in states.iter().enumerate() {
            self.inner.check_state(0, i, s)?;
        }
        for (i, s) in states.iter().enumerate() {
            self.inner.write_state(0, i, *s);
        }
        Ok(())
    }

    /// Current value of a runtime control.
    pub fn control(&self, ctrl: usize, control: Control) -> Result<f64> {
        self.inner.control(0, ctrl, control)
    }

    /// Changes a runtime control; takes effect from the next step.
    pub fn set_control(&mut self, ctrl: usize, control: Control, value: f64) -> Result<()> {
        self.inner.set_control(0, ctrl, control, value)
    }
}

/// Many independent characters of one network model, stepped together.
#[derive(Debug, Clone)]
pub struct NetworkBatch {
    inner: Engine,
}

impl NetworkBatch {
    /// `n_characters` copies of the network, each at the start state.
    pub fn new(params: &NetworkParams, n_characters: usize) -> Result<Self> {
        Ok(NetworkBatch { inner: Engine::new(params, n_characters, |p| batch_layout(p, n_characters))? })
    }

    common_accessors!();

    /// Number of characters.
    pub fn n_characters(&self) -> usize {
        self.inner.n_chars
    }

    /// State of controller `ctrl` of character `ch`.
    pub fn state(&self, ch: usize, ctrl: usize) -> Result<ControllerState> {
        self.inner.read_state(ch, ctrl)
    }

    /// Replaces the state of one controller of one character.
    pub fn set_state(&mut self, ch: usize, ctrl: usize, state: ControllerState) -> Result<()> {
        self.inner.set_state(ch, ctrl, state)
    }

    /// Scales the neurons' states (x1, x2, a1, a2) of every controller of character `ch`
    /// by `factor` (> 0). By the network's positive homogeneity the limit cycle at every
    /// tonic scaled by s has s times the states: this moves the neurons with such a
    /// scaling at once instead of over their adaptation time.
    pub fn scale_neurons(&mut self, ch: usize, factor: f64) -> Result<()> {
        self.inner.scale_neurons(ch, factor)
    }

    /// (theta, dtheta) of controller `ctrl` of character `ch`.
    pub fn joint_state(&self, ch: usize, ctrl: usize) -> Result<(f64, f64)> {
        self.inner.read_joint(ch, ctrl)
    }

    /// (theta, dtheta) of every controller of character `ch`, written into `out`
    /// (shape (n_controllers,); a longer `out` keeps its tail).
    pub fn joint_states(&self, ch: usize, out: &mut [(f64, f64)]) -> Result<()> {
        self.inner.read_joints(ch, out)
    }

    /// Current value of a runtime control of one character.
    pub fn control(&self, ch: usize, ctrl: usize, control: Control) -> Result<f64> {
        self.inner.control(ch, ctrl, control)
    }

    /// Changes a runtime control of one character.
    pub fn set_control(&mut self, ch: usize, ctrl: usize, control: Control, value: f64) -> Result<()> {
        self.inner.set_control(ch, ctrl, control, value)
    }

    /// Sets every runtime control of one controller of one character, `values` in the
    /// order of [`Control::ALL`] (stiffness, damping, tonic 1, tonic 2), each checked as
    /// [`set_control`](Self::set_control) checks it, while the motion's time scale changes
    /// at `warp` = d ln(omega)/dt, 1/s: the PD's velocity then grows with the time scale
    /// (d dtheta/dt gains `warp x dtheta`), i.e. it integrates with damping
    /// `damping - warp`, which may be negative while the motion speeds up. One check of
    /// the indices and one record for all four: the player writes every moving
    /// character's controls each tick. Nothing changes if any value is refused.
    pub fn set_controls_with_warp(&mut self, ch: usize, ctrl: usize, values: [f64; 4], warp: f64) -> Result<()> {
        let inner = &mut self.inner;
        inner.check(ch, ctrl)?;
        let limits = &inner.control_limits[ctrl];
        let (params, name) = (&inner.params, &inner.params.controllers[ctrl].name);
        // validate_control accepts exactly (0, limit]: it runs only to word the error.
        if !values.iter().zip(limits).all(|(&v, &limit)| v > 0.0 && v <= limit) {
            for (control, value) in Control::ALL.into_iter().zip(values) {
                validate_control(name, control, value, params.dt, params.damping_spread(ctrl))?;
            }
        }
        let effective = values[1] - warp;
        if effective.is_nan() || effective.abs() > limits[1] {
            return Err(Error::InvalidParameter {
                name: format!("time warp of controller {name}"),
                value: warp,
                expected: format!("|damping - warp| must be at most {}", limits[1]),
            });
        }
        let (r, l) = inner.record(ch, ctrl);
        let record = &mut inner.controls[r];
        for (control, value) in Control::ALL.into_iter().zip([values[0], effective, values[2], values[3]]) {
            set_lane(Engine::control_lanes(record, control), l, value);
        }
        Ok(())
    }
}
