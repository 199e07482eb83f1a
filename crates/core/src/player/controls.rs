//! The player's controls (docs/control-script.md): what can change while a model plays
//! (speed, tonic, a push, a style blend, natural variation, the direction: heading, turn
//! rate, path), their limits, and the rules that check them, each written once. The
//! control script ([`super::script`]) and every front (the CLI's `--speed`, the Python
//! API, the browser) go through these rules: [`check_speed`], [`check_tonic`],
//! [`check_push`], [`check_blend`], [`check_noise`], [`check_heading`],
//! [`check_turn_rate`], [`check_path`], [`check_ramp`], [`check_time`],
//! [`check_controller`] and [`Action::check`].
//!
//! Names are checked against the model's own network, since any graph is allowed: a
//! controller is one of its controllers, a [`Group`] the controllers of the network it
//! lists (a group none of whose controllers the network has is refused), and
//! [`parse_target`] is the one parser of a name into a [`Target`].

use crate::cpg::NetworkParams;
use crate::error::{Error, Result};
use std::fmt;

// ---------------------------------------------------------------------------------------
// Limits

/// Slowest speed factor: the player measures its stiffness and tonic compensation from
/// half to twice the fitted speed (the range the network keeps a clean limit cycle over).
pub const MIN_SPEED: f64 = 0.5;
/// Fastest speed factor (stiffness about x4).
pub const MAX_SPEED: f64 = 2.0;
/// Largest tonic input c1 or c2 (the humanoid default is 1).
pub const MAX_TONIC: f64 = 10.0;
/// Largest push component, in units of the controller's amplitude (theta) or of
/// amplitude x angular frequency (dtheta): five amplitudes is already a fall.
pub const MAX_PUSH: f64 = 5.0;
/// Longest blend time constant, s.
pub const MAX_BLEND_TIME_CONSTANT: f64 = 60.0;
/// Largest relative noise scale.
pub const MAX_NOISE: f64 = 1.0;
/// Fastest turn, deg/s: the largest commanded turn rate, and the rate a heading or a path
/// turns at most (a walker turns about 90 degrees a second at a brisk pace).
pub const MAX_TURN_RATE: f64 = 120.0;
/// Largest magnitude of a heading, deg (any heading is one within a turn of 0).
pub const MAX_HEADING: f64 = 360.0;
/// Most points of a path (after consecutive duplicates are dropped).
pub const MAX_PATH_POINTS: usize = 100_000;
/// Largest magnitude of a path coordinate, file units (a kilometre-scale path in
/// millimetres still fits; beyond it a coordinate is a mistake, and arc lengths would lose
/// the precision the follower needs).
pub const MAX_PATH_COORDINATE: f64 = 1e9;

// ---------------------------------------------------------------------------------------
// Groups and targets

/// A named group of controllers, by the humanoid network's names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Group {
    /// `hips`: hip_l, hip_r.
    Hips,
    /// `knees`: knee_l, knee_r.
    Knees,
    /// `arms`: shoulder_l, shoulder_r.
    Arms,
    /// `pelvis`: pelvis.
    Pelvis,
    /// `all`: every controller of the network.
    All,
}

/// Every group, in the order they are listed in messages and documentation.
pub const GROUPS: [Group; 5] = [Group::Hips, Group::Knees, Group::Arms, Group::Pelvis, Group::All];

impl Group {
    /// The group's name in scripts and fronts.
    pub fn name(self) -> &'static str {
        match self {
            Group::Hips => "hips",
            Group::Knees => "knees",
            Group::Arms => "arms",
            Group::Pelvis => "pelvis",
            Group::All => "all",
        }
    }

    /// The controller names the group lists (`None` for `all`: every controller).
    pub fn members(self) -> Option<&'static [&'static str]> {
        match self {
            Group::Hips => Some(&["hip_l", "hip_r"]),
            Group::Knees => Some(&["knee_l", "knee_r"]),
            Group::Arms => Some(&["shoulder_l", "shoulder_r"]),
            Group::Pelvis => Some(&["pelvis"]),
            Group::All => None,
        }
    }

    /// The controllers of `network` in the group, indices in state order; empty when the
    /// network has none of them.
    pub fn controllers(self, network: &NetworkParams) -> Vec<usize> {
        let all = network.controllers.iter().enumerate();
        match self.members() {
            None => all.map(|(i, _)| i).collect(),
            Some(names) => all.filter(|(_, c)| names.contains(&c.name.as_str())).map(|(i, _)| i).collect(),
        }
    }

    /// Whether `network` has any controller of the group.
    pub fn is_in(self, network: &NetworkParams) -> bool {
        !self.controllers(network).is_empty()
    }

    /// The group called `name` (exact), whether or not a network has it.
    fn named(name: &str) -> Option<Group> {
        GROUPS.into_iter().find(|g| g.name() == name)
    }
}

impl fmt::Display for Group {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// The groups `network` has (see [`Group::is_in`]), in the order of [`GROUPS`].
pub fn groups_of(network: &NetworkParams) -> Vec<Group> {
    GROUPS.into_iter().filter(|g| g.is_in(network)).collect()
}

/// What a tonic change applies to.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Target {
    /// One controller, by name (checked against the model's network by
    /// [`parse_target`] and [`Target::controllers`]).
    Controller(String),
    /// A group of controllers.
    Group(Group),
}

impl Target {
    /// The controllers of `network` targeted, indices in state order. Fails, naming
    /// what the network has, for a controller it lacks or a group of none of its
    /// controllers.
    pub fn controllers(&self, network: &NetworkParams) -> Result<Vec<usize>> {
        match self {
            Target::Controller(name) => Ok(vec![check_controller(name, network)?]),
            Target::Group(group) => {
                let found = group.controllers(network);
                if found.is_empty() {
                    Err(absent_group(*group, network))
                } else {
                    Ok(found)
                }
            }
        }
    }
}

/// What a name given for a [`Target`] may be.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum TargetKind {
    /// A group only (a script's `tonic.group`).
    Group,
    /// A controller only (a script's `tonic.controller`).
    Controller,
    /// A group or, failing that, a controller (the fronts' one name).
    Any,
}

/// The target called `name` (exact) in the model's `network`, as `kind` allows: the one
/// parser of names into targets, for scripts and fronts. A group must have a controller
/// in the network; its name wins over a controller of the same name. Errors are one line
/// listing the network's controllers or groups.
pub fn parse_target(name: &str, kind: TargetKind, network: &NetworkParams) -> Result<Target> {
    let group = Group::named(name);
    if kind != TargetKind::Controller {
        if let Some(g) = group.filter(|g| g.is_in(network)) {
            return Ok(Target::Group(g));
        }
    }
    if kind != TargetKind::Group && controller_index(name, network).is_some() {
        return Ok(Target::Controller(name.to_string()));
    }
    match (kind, group) {
        (TargetKind::Controller, _) => Err(unknown_controller(name, network)),
        (_, Some(g)) => Err(absent_group(g, network)),
        (TargetKind::Group, None) => {
            Err(Error::Invalid(format!("unknown group {} (groups: {})", quoted(name), group_list(network))))
        }
        (TargetKind::Any, None) => Err(Error::Invalid(format!(
            "unknown controller or group {} (controllers: {}; groups: {})",
            quoted(name),
            network.names().join(", "),
            group_list(network)
        ))),
    }
}

/// A controller name: one of the controllers of `network` (exact). Returns its index.
pub fn check_controller(name: &str, network: &NetworkParams) -> Result<usize> {
    controller_index(name, network).ok_or_else(|| unknown_controller(name, network))
}

fn controller_index(name: &str, network: &NetworkParams) -> Option<usize> {
    network.controllers.iter().position(|c| c.name == name)
}

fn unknown_controller(name: &str, network: &NetworkParams) -> Error {
    Error::Invalid(format!("unknown controller {} (controllers: {})", quoted(name), network.names().join(", ")))
}

fn absent_group(group: Group, network: &NetworkParams) -> Error {
    let members = group.members().unwrap_or_default().join(", ");
    Error::Invalid(format!(
        "group `{group}` ({members}) has none of this model's controllers (groups: {}; controllers: {})",
        group_list(network),
        network.names().join(", ")
    ))
}

/// The groups of `network` as "hips, knees, ...".
pub fn group_list(network: &NetworkParams) -> String {
    groups_of(network).into_iter().map(Group::name).collect::<Vec<_>>().join(", ")
}

/// `name` in backquotes, escaped and cut short, for messages about text a user gave.
pub(super) fn quoted(name: &str) -> String {
    const MAX_CHARS: usize = 40;
    let mut shown: String = name.chars().take(MAX_CHARS).collect::<String>().escape_debug().to_string();
    if name.chars().nth(MAX_CHARS).is_some() {
        shown.push_str("...");
    }
    format!("`{shown}`")
}

// ---------------------------------------------------------------------------------------
// Actions and events

/// Natural variation: stochastic fluctuation of stiffness and tonic.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Noise {
    /// No fluctuation (`noise = 0`).
    Off,
    /// Relative size of the fluctuation, in (0, 1] (the parser turns 0 into [`Noise::Off`];
    /// `Scale(0.0)` built by hand is valid and means the same).
    Scale(f64),
    /// Sizes calibrated to the captured clip's cycle-to-cycle variability
    /// (`noise = "calibrated"`).
    Calibrated,
}

/// One change of the controls.
#[derive(Debug, Clone, PartialEq)]
pub enum Action {
    /// Play at `factor` times the captured speed ([`MIN_SPEED`] to [`MAX_SPEED`]),
    /// reached linearly over `ramp` s (0: a step).
    Speed {
        /// Speed factor, 1 plays as captured.
        factor: f64,
        /// Duration of the linear ramp, s (>= 0).
        ramp: f64,
    },
    /// Set the tonic inputs (c1, c2) of the two neurons of the targeted controllers
    /// (amplitude and style; paper figures 2b and 5), reached linearly over `ramp` s.
    Tonic {
        /// The controllers changed.
        target: Target,
        /// Tonic input of the first neuron, in (0, [`MAX_TONIC`]].
        c1: f64,
        /// Tonic input of the second neuron, in (0, [`MAX_TONIC`]].
        c2: f64,
        /// Duration of the linear ramp, s (>= 0).
        ramp: f64,
    },
    /// An impulse on one controller's state, added at once; the limit cycle recovers by
    /// itself.
    Push {
        /// The controller pushed, a controller of the model's network.
        controller: String,
        /// Change of the angle, in units of the controller's amplitude (|.| <= [`MAX_PUSH`]).
        theta: f64,
        /// Change of the angular velocity, in units of amplitude x angular frequency
        /// (|.| <= [`MAX_PUSH`]).
        dtheta: f64,
    },
    /// Move every controller variable toward the blend `weight` of the two models
    /// (0: the first, 1: the second), first order with `time_constant` s.
    Blend {
        /// Target weight of the second model, in [0, 1].
        weight: f64,
        /// Time constant of the approach, s, in (0, [`MAX_BLEND_TIME_CONSTANT`]].
        time_constant: f64,
    },
    /// Set the natural variation.
    Noise(Noise),
    /// Turn toward a world heading (the direction of travel in the ground plane, from +Z
    /// toward +X: x += d sin(heading), z += d cos(heading)), at most [`MAX_TURN_RATE`].
    /// Replaces the current heading, turn rate or path.
    Heading {
        /// Target heading, deg, within [`MAX_HEADING`] of 0.
        degrees: f64,
    },
    /// Turn at a yaw rate (positive: the heading grows, from +Z toward +X). Replaces the
    /// current heading, turn rate or path.
    TurnRate {
        /// Yaw rate, deg/s, within [`MAX_TURN_RATE`] of 0.
        degrees_per_second: f64,
    },
    /// Follow a polyline of ground points at the current speed, slowing where it bends
    /// tighter than the character can turn. Replaces the current heading, turn rate or path.
    Path {
        /// Ground points (x, z), file units: at least 2 distinct, at most
        /// [`MAX_PATH_POINTS`]; consecutive duplicates are dropped ([`path_points`]).
        points: Vec<[f64; 2]>,
        /// Whether the last point joins the first (a loop); an open path ends on a
        /// straight line along its last segment.
        looped: bool,
    },
}

impl Action {
    /// The action's keyword in scripts (`speed`, `tonic`, `push`, `blend`, `noise`,
    /// `heading`, `turn_rate`, `path`).
    pub fn name(&self) -> &'static str {
        match self {
            Action::Speed { .. } => "speed",
            Action::Tonic { .. } => "tonic",
            Action::Push { .. } => "push",
            Action::Blend { .. } => "blend",
            Action::Noise(_) => "noise",
            Action::Heading { .. } => "heading",
            Action::TurnRate { .. } => "turn_rate",
            Action::Path { .. } => "path",
        }
    }

    /// Checks every parameter with the same rules as the parser, names against the
    /// model's `network` (for actions built by hand, e.g. from the Python API).
    pub fn check(&self, network: &NetworkParams) -> Result<()> {
        match self {
            Action::Speed { factor, ramp } => {
                check_speed(*factor)?;
                check_ramp(*ramp)
            }
            Action::Tonic { target, c1, c2, ramp } => {
                target.controllers(network)?;
                check_tonic(*c1, *c2)?;
                check_ramp(*ramp)
            }
            Action::Push { controller, theta, dtheta } => {
                check_controller(controller, network)?;
                check_push(*theta, *dtheta)
            }
            Action::Blend { weight, time_constant } => check_blend(*weight, *time_constant),
            Action::Noise(noise) => check_noise(*noise),
            Action::Heading { degrees } => check_heading(*degrees),
            Action::TurnRate { degrees_per_second } => check_turn_rate(*degrees_per_second),
            Action::Path { points, .. } => check_path(points),
        }
    }
}

/// One timed change of the controls (an event of a control script).
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// When the action starts, s from the start of the take (>= 0).
    pub time: f64,
    /// What changes.
    pub action: Action,
    /// 1-based line of the event in its script (the `[[event]]` header or inline table),
    /// for errors found later (e.g. by the player).
    pub line: usize,
}

// ---------------------------------------------------------------------------------------
// The rules, once each

fn invalid(name: &str, value: f64, expected: impl Into<String>) -> Error {
    Error::InvalidParameter { name: name.into(), value, expected: expected.into() }
}

/// A speed factor: finite, from [`MIN_SPEED`] to [`MAX_SPEED`] (1 plays as captured).
pub fn check_speed(factor: f64) -> Result<()> {
    // The comparisons are false for NaN, so NaN fails here too.
    if (MIN_SPEED..=MAX_SPEED).contains(&factor) {
        Ok(())
    } else {
        Err(invalid("speed", factor, format!("must be a factor from {MIN_SPEED} to {MAX_SPEED}; 1 plays as captured")))
    }
}

/// A ramp duration, s: finite and >= 0 (0 is a step).
pub fn check_ramp(ramp: f64) -> Result<()> {
    if ramp.is_finite() && ramp >= 0.0 {
        Ok(())
    } else {
        Err(invalid("ramp", ramp, "must be a finite duration >= 0 s; 0 is a step"))
    }
}

/// An event time, s from the start of the take: finite and >= 0.
pub fn check_time(time: f64) -> Result<()> {
    if time.is_finite() && time >= 0.0 {
        Ok(())
    } else {
        Err(invalid("time", time, "must be finite and >= 0 s from the start of the take"))
    }
}

/// Tonic inputs c1 and c2: each > 0 and <= [`MAX_TONIC`].
pub fn check_tonic(c1: f64, c2: f64) -> Result<()> {
    check_tonic_input("tonic c1", c1)?;
    check_tonic_input("tonic c2", c2)
}

/// One tonic input, called `name` in the message.
pub(super) fn check_tonic_input(name: &str, value: f64) -> Result<()> {
    if value > 0.0 && value <= MAX_TONIC {
        Ok(())
    } else {
        Err(invalid(name, value, format!("must be > 0 and <= {MAX_TONIC}")))
    }
}

/// A push: `theta` (units of the controller's amplitude) and `dtheta` (units of
/// amplitude x angular frequency), each with magnitude <= [`MAX_PUSH`], not both zero.
pub fn check_push(theta: f64, dtheta: f64) -> Result<()> {
    check_push_component("push theta", theta)?;
    check_push_component("push dtheta", dtheta)?;
    check_push_nonzero(theta, dtheta)
}

/// One push component, called `name` in the message.
pub(super) fn check_push_component(name: &str, value: f64) -> Result<()> {
    if value.abs() <= MAX_PUSH {
        Ok(())
    } else {
        Err(invalid(name, value, format!("must be finite, from -{MAX_PUSH} to {MAX_PUSH}")))
    }
}

/// A push's components, not both zero.
pub(super) fn check_push_nonzero(theta: f64, dtheta: f64) -> Result<()> {
    if theta != 0.0 || dtheta != 0.0 {
        Ok(())
    } else {
        // A push of nothing is almost certainly a mistake in the script.
        Err(invalid("push", 0.0, "theta and dtheta are both 0; at least one must be non-zero"))
    }
}

/// A blend: `weight` of the second model in [0, 1], `time_constant` in
/// (0, [`MAX_BLEND_TIME_CONSTANT`]] s.
pub fn check_blend(weight: f64, time_constant: f64) -> Result<()> {
    check_blend_weight(weight)?;
    check_blend_time_constant(time_constant)
}

/// A blend's weight of the second model.
pub(super) fn check_blend_weight(weight: f64) -> Result<()> {
    if (0.0..=1.0).contains(&weight) {
        Ok(())
    } else {
        Err(invalid("blend weight", weight, "must be from 0 (the first model) to 1 (the second)"))
    }
}

/// A blend's time constant, s.
pub(super) fn check_blend_time_constant(time_constant: f64) -> Result<()> {
    if time_constant > 0.0 && time_constant <= MAX_BLEND_TIME_CONSTANT {
        Ok(())
    } else {
        Err(invalid("blend time_constant", time_constant, format!("must be > 0 and <= {MAX_BLEND_TIME_CONSTANT} s")))
    }
}

/// Natural variation: a [`Noise::Scale`] must be finite, from 0 (off) to [`MAX_NOISE`].
pub fn check_noise(noise: Noise) -> Result<()> {
    match noise {
        Noise::Scale(scale) if !(0.0..=MAX_NOISE).contains(&scale) => {
            Err(invalid("noise", scale, format!("must be \"calibrated\" or a number from 0 (off) to {MAX_NOISE}")))
        }
        _ => Ok(()),
    }
}

/// A heading, deg: finite, within [`MAX_HEADING`] of 0.
pub fn check_heading(degrees: f64) -> Result<()> {
    if degrees.abs() <= MAX_HEADING {
        Ok(())
    } else {
        Err(invalid("heading", degrees, format!("must be finite, from -{MAX_HEADING} to {MAX_HEADING} degrees")))
    }
}

/// A turn rate, deg/s: finite, within [`MAX_TURN_RATE`] of 0.
pub fn check_turn_rate(degrees_per_second: f64) -> Result<()> {
    if degrees_per_second.abs() <= MAX_TURN_RATE {
        Ok(())
    } else {
        Err(invalid(
            "turn_rate",
            degrees_per_second,
            format!("must be finite, from -{MAX_TURN_RATE} to {MAX_TURN_RATE} degrees per second"),
        ))
    }
}

/// A path's points: every coordinate finite and within [`MAX_PATH_COORDINATE`], at most
/// [`MAX_PATH_POINTS`] and at least 2 distinct once consecutive duplicates are dropped.
pub fn check_path(points: &[[f64; 2]]) -> Result<()> {
    path_points(points).map(drop)
}

/// Point `index` (0-based; messages count from 1) of a path: both coordinates finite and
/// within [`MAX_PATH_COORDINATE`].
pub(super) fn check_path_point(index: usize, point: &[f64; 2]) -> Result<()> {
    match point.iter().find(|c| !(c.abs() <= MAX_PATH_COORDINATE)) {
        Some(&c) => Err(Error::Invalid(format!(
            "path point {} has coordinate {c:e} (each must be finite, from -{MAX_PATH_COORDINATE:e} to \
             {MAX_PATH_COORDINATE:e} file units)",
            index + 1
        ))),
        None => Ok(()),
    }
}

/// The points of a path as followed: checked ([`check_path`]), consecutive duplicates
/// dropped (exports often repeat a point; a segment of length 0 has no direction).
pub fn path_points(points: &[[f64; 2]]) -> Result<Vec<[f64; 2]>> {
    if points.len() > MAX_PATH_POINTS {
        return Err(Error::Invalid(format!("a path of {} points (at most {MAX_PATH_POINTS})", points.len())));
    }
    let mut kept: Vec<[f64; 2]> = Vec::with_capacity(points.len());
    for (i, p) in points.iter().enumerate() {
        check_path_point(i, p)?;
        if kept.last() != Some(p) {
            kept.push(*p);
        }
    }
    if kept.len() < 2 {
        return Err(Error::Invalid(format!(
            "a path needs at least 2 distinct points (x, z), got {}",
            if points.is_empty() { "none".to_string() } else { format!("{} distinct", kept.len()) }
        )));
    }
    Ok(kept)
}
