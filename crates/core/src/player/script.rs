//! The control script of the player: a TOML timeline of events that steer a playing
//! model (docs/control-script.md): speed, tonic, a push, a style blend, natural variation.
//!
//! ```toml
//! version = 1                      # optional; any other version is refused
//!
//! [[event]]
//! time = 2.0                       # s from the start of the take
//! speed = 1.5                      # speed factor
//! ramp = 1.0                       # optional, s: a linear ramp instead of a step
//!
//! [[event]]
//! time = 4.0
//! tonic = { group = "hips", c1 = 1.2, c2 = 0.8 }
//! ```
//!
//! [`Script::parse`] reads and validates a whole script; every error is an
//! [`Error::Parse`] with the 1-based line of the offending key (or of the event's
//! `[[event]]` header when something is missing), and a one-line message. The front
//! that knows the file name prints `FILE:LINE: message`. The format is documented in
//! `docs/control-script.md`.
//!
//! Controls given programmatically (the CLI's `--speed`, the Python API) go through the
//! same rules: [`check_speed`], [`check_tonic`], [`check_push`], [`check_blend`],
//! [`check_noise`], [`check_ramp`], [`check_time`], [`check_controller`] and
//! [`Action::check`]. Each rule is written once, below, and the parser calls it.

use crate::cpg::HUMANOID_CONTROLLERS;
use crate::error::{Error, Result};
use std::fmt;
use toml::de::{DeTable, DeValue};
use toml::Spanned;

// ---------------------------------------------------------------------------------------
// Limits

/// Largest script accepted, bytes (1 MiB). A script is a hand-written or generated
/// timeline; the bound keeps a wrong file (a capture, a log) from being parsed at all.
pub const MAX_SCRIPT_BYTES: usize = 1 << 20;
/// Most events accepted in one script.
pub const MAX_EVENTS: usize = 100_000;
/// The one version of the format this core reads (`version = 1`, optional).
pub const SCRIPT_VERSION: i64 = 1;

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

// ---------------------------------------------------------------------------------------
// Groups and targets

/// A named group of the humanoid network's controllers.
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
    /// `all`: every controller.
    All,
}

/// Every group, in the order they are listed in messages and documentation.
pub const GROUPS: [Group; 5] = [Group::Hips, Group::Knees, Group::Arms, Group::Pelvis, Group::All];

impl Group {
    /// The group called `name` (`hips`, `knees`, `arms`, `pelvis`, `all`; exact).
    pub fn parse(name: &str) -> Option<Group> {
        GROUPS.into_iter().find(|g| g.name() == name)
    }

    /// The controllers of the group, names of [`HUMANOID_CONTROLLERS`], in state order.
    pub fn controllers(self) -> &'static [&'static str] {
        match self {
            Group::Hips => &["hip_l", "hip_r"],
            Group::Knees => &["knee_l", "knee_r"],
            Group::Arms => &["shoulder_l", "shoulder_r"],
            Group::Pelvis => &["pelvis"],
            Group::All => &HUMANOID_CONTROLLERS,
        }
    }

    /// The group's name in scripts.
    pub fn name(self) -> &'static str {
        match self {
            Group::Hips => "hips",
            Group::Knees => "knees",
            Group::Arms => "arms",
            Group::Pelvis => "pelvis",
            Group::All => "all",
        }
    }
}

impl fmt::Display for Group {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What a tonic change applies to.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub enum Target {
    /// One controller, a name of [`HUMANOID_CONTROLLERS`] (validated by the parser and
    /// by [`Target::controller`]).
    Controller(String),
    /// A group of controllers.
    Group(Group),
}

impl Target {
    /// One controller, validated by [`check_controller`].
    pub fn controller(name: &str) -> Result<Target> {
        check_controller(name)?;
        Ok(Target::Controller(name.to_string()))
    }

    /// The controllers targeted, names of [`HUMANOID_CONTROLLERS`]; empty for a
    /// controller name that is not one of them (only possible if built by hand).
    pub fn controllers(&self) -> &'static [&'static str] {
        match self {
            Target::Controller(name) => match HUMANOID_CONTROLLERS.iter().position(|c| c == name) {
                Some(i) => std::slice::from_ref(&HUMANOID_CONTROLLERS[i]),
                None => &[],
            },
            Target::Group(group) => group.controllers(),
        }
    }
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
        /// The controller pushed, a name of [`HUMANOID_CONTROLLERS`].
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
}

impl Action {
    /// The action's keyword in scripts (`speed`, `tonic`, `push`, `blend`, `noise`).
    pub fn name(&self) -> &'static str {
        match self {
            Action::Speed { .. } => "speed",
            Action::Tonic { .. } => "tonic",
            Action::Push { .. } => "push",
            Action::Blend { .. } => "blend",
            Action::Noise(_) => "noise",
        }
    }

    /// Checks every parameter with the same rules as the parser (for actions built by
    /// hand, e.g. from the Python API).
    pub fn check(&self) -> Result<()> {
        match self {
            Action::Speed { factor, ramp } => {
                check_speed(*factor)?;
                check_ramp(*ramp)
            }
            Action::Tonic { target, c1, c2, ramp } => {
                if let Target::Controller(name) = target {
                    check_controller(name)?;
                }
                check_tonic(*c1, *c2)?;
                check_ramp(*ramp)
            }
            Action::Push { controller, theta, dtheta } => {
                check_controller(controller)?;
                check_push(*theta, *dtheta)
            }
            Action::Blend { weight, time_constant } => check_blend(*weight, *time_constant),
            Action::Noise(noise) => check_noise(*noise),
        }
    }
}

/// One event of a script.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// When the action starts, s from the start of the take (>= 0).
    pub time: f64,
    /// What changes.
    pub action: Action,
    /// 1-based line of the event's `[[event]]` header (or inline table), for errors
    /// found later (e.g. by the player).
    pub line: usize,
}

/// A parsed and validated control script: events in time order (equal times keep the
/// file's order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Script {
    /// The events, in time order.
    pub events: Vec<Event>,
}

impl Script {
    /// Parses and validates a control script (format in `docs/control-script.md`). An
    /// empty script (or one of comments only) is valid and has no events. Every error is
    /// an [`Error::Parse`] with the 1-based line of the offending key or event.
    pub fn parse(text: &str) -> Result<Script> {
        if text.len() > MAX_SCRIPT_BYTES {
            let message =
                format!("control script is {} bytes, more than the limit of {MAX_SCRIPT_BYTES} (1 MiB)", text.len());
            return Err(Error::Parse { line: 1, message });
        }
        let lines = Lines::new(text);
        let root = DeTable::parse(text).map_err(|e| syntax_error(&lines, &e))?.into_inner();
        Parser { lines: &lines }.script(&root)
    }

    /// Fails with an [`Error::Parse`] naming the line of the first event after the end of
    /// a take of `duration` s (an event exactly at the end is accepted).
    pub fn validate_duration(&self, duration: f64) -> Result<()> {
        if !(duration.is_finite() && duration >= 0.0) {
            return Err(Error::InvalidParameter {
                name: "take duration".into(),
                value: duration,
                expected: "must be finite and >= 0 s".into(),
            });
        }
        match self.events.iter().find(|e| e.time > duration) {
            Some(e) => Err(Error::Parse {
                line: e.line,
                message: format!("event at {} s is after the end of the take at {duration} s", e.time),
            }),
            None => Ok(()),
        }
    }
}

// ---------------------------------------------------------------------------------------
// The rules, once each (public for controls given programmatically)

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

fn check_tonic_input(name: &str, value: f64) -> Result<()> {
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

fn check_push_component(name: &str, value: f64) -> Result<()> {
    if value.abs() <= MAX_PUSH {
        Ok(())
    } else {
        Err(invalid(name, value, format!("must be finite, from -{MAX_PUSH} to {MAX_PUSH}")))
    }
}

fn check_push_nonzero(theta: f64, dtheta: f64) -> Result<()> {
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

fn check_blend_weight(weight: f64) -> Result<()> {
    if (0.0..=1.0).contains(&weight) {
        Ok(())
    } else {
        Err(invalid("blend weight", weight, "must be from 0 (the first model) to 1 (the second)"))
    }
}

fn check_blend_time_constant(time_constant: f64) -> Result<()> {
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

/// A controller name: one of [`HUMANOID_CONTROLLERS`] (exact).
pub fn check_controller(name: &str) -> Result<()> {
    if HUMANOID_CONTROLLERS.contains(&name) {
        Ok(())
    } else {
        Err(Error::Invalid(format!(
            "unknown controller {} (controllers: {})",
            quoted(name),
            HUMANOID_CONTROLLERS.join(", ")
        )))
    }
}

fn group_by_name(name: &str) -> Result<Group> {
    Group::parse(name).ok_or_else(|| {
        let names: Vec<_> = GROUPS.iter().map(|g| g.name()).collect();
        Error::Invalid(format!("unknown group {} (groups: {})", quoted(name), names.join(", ")))
    })
}

// ---------------------------------------------------------------------------------------
// The parser: a walk over toml's spanned document tree

/// Keys of an event, in the order they are listed in messages.
const EVENT_KEYS: [&str; 7] = ["time", "speed", "tonic", "push", "blend", "noise", "ramp"];
/// The keys of an event that are actions.
const ACTIONS: [&str; 5] = ["speed", "tonic", "push", "blend", "noise"];

type Key<'i> = Spanned<std::borrow::Cow<'i, str>>;
type Value<'i> = Spanned<DeValue<'i>>;

/// Byte offsets of the line starts, so that each offset's line is a binary search (a
/// linear count per event would be quadratic in the size of the script).
struct Lines(Vec<usize>);

impl Lines {
    /// A final line terminator ends the last line rather than starting one, so an error
    /// at the end of the text (an unclosed table) names the last line an editor shows.
    fn new(text: &str) -> Lines {
        let starts =
            std::iter::once(0).chain(text.match_indices('\n').map(|(i, _)| i + 1).filter(|&start| start < text.len()));
        Lines(starts.collect())
    }

    /// 1-based line of byte `offset`.
    fn at(&self, offset: usize) -> usize {
        self.0.partition_point(|&start| start <= offset)
    }
}

fn syntax_error(lines: &Lines, e: &toml::de::Error) -> Error {
    let line = e.span().map_or(1, |s| lines.at(s.start));
    // toml's messages can span lines; ours are one line.
    let message = e.message().split_whitespace().collect::<Vec<_>>().join(" ");
    Error::Parse { line, message: format!("invalid TOML: {message}") }
}

/// `name` in backquotes, escaped and cut short, for messages about text from the file.
fn quoted(name: &str) -> String {
    const MAX_CHARS: usize = 40;
    let mut shown: String = name.chars().take(MAX_CHARS).collect::<String>().escape_debug().to_string();
    if name.chars().nth(MAX_CHARS).is_some() {
        shown.push_str("...");
    }
    format!("`{shown}`")
}

/// `names` as "`a`, `b`, `c`".
fn listed(names: &[&str]) -> String {
    names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ")
}

/// The entries of `table` in file order (toml's map is sorted by key).
fn in_file_order<'t, 'i>(table: &'t DeTable<'i>) -> Vec<(&'t Key<'i>, &'t Value<'i>)> {
    let mut entries: Vec<_> = table.iter().collect();
    entries.sort_by_key(|(key, _)| key.span().start);
    entries
}

struct Parser<'a> {
    lines: &'a Lines,
}

impl Parser<'_> {
    fn error(&self, offset: usize, message: impl Into<String>) -> Error {
        Error::Parse { line: self.lines.at(offset), message: message.into() }
    }

    /// Turns a rule's error ([`Error::InvalidParameter`] or [`Error::Invalid`]) into a
    /// parse error on the line of `offset`.
    fn at(&self, offset: usize, result: Result<()>) -> Result<()> {
        result.map_err(|e| match e {
            Error::Parse { .. } => e,
            other => self.error(offset, other.to_string()),
        })
    }

    fn script(&self, root: &DeTable<'_>) -> Result<Script> {
        // The version first: a script of another version is refused before anything
        // else is said about it.
        let entries = in_file_order(root);
        if let Some((_, value)) = entries.iter().find(|(k, _)| k.get_ref() == "version") {
            self.version(value)?;
        }
        let mut events = None;
        for (key, value) in entries {
            match key.get_ref().as_ref() {
                "version" => {}
                "event" => events = Some(value),
                other => {
                    let message =
                        format!("unknown key {} at the top level (allowed: `version`, `event`)", quoted(other));
                    return Err(self.error(key.span().start, message));
                }
            }
        }
        let Some(events) = events else { return Ok(Script::default()) };
        let DeValue::Array(array) = events.get_ref() else {
            let message = format!("`event` must be an array of tables (write [[event]]), not {}", type_of(events));
            return Err(self.error(events.span().start, message));
        };
        if array.len() > MAX_EVENTS {
            let message = format!("more than {MAX_EVENTS} events ({}); split the script", array.len());
            return Err(self.error(array[MAX_EVENTS].span().start, message));
        }
        let mut script = Script { events: Vec::with_capacity(array.len()) };
        for value in array.iter() {
            let event = self.event(value)?;
            if let Some(previous) = script.events.last() {
                // Equal times are allowed: the events then apply in file order.
                if event.time < previous.time {
                    return Err(Error::Parse {
                        line: event.line,
                        message: format!(
                            "event at {} s comes before the previous event at {} s (events must be in time order)",
                            event.time, previous.time
                        ),
                    });
                }
            }
            script.events.push(event);
        }
        Ok(script)
    }

    fn version(&self, value: &Value<'_>) -> Result<()> {
        let offset = value.span().start;
        match value.get_ref() {
            DeValue::Integer(_) => {
                let v = self.number("version", value)?;
                if v == SCRIPT_VERSION as f64 {
                    Ok(())
                } else {
                    let message = format!("unsupported version {v} (this cpgmotion reads version {SCRIPT_VERSION})");
                    Err(self.error(offset, message))
                }
            }
            _ => {
                Err(self
                    .error(offset, format!("`version` must be the integer {SCRIPT_VERSION}, not {}", type_of(value))))
            }
        }
    }

    fn event(&self, value: &Value<'_>) -> Result<Event> {
        let start = value.span().start;
        let line = self.lines.at(start);
        let DeValue::Table(table) = value.get_ref() else {
            return Err(self.error(start, format!("each event must be a table, not {}", type_of(value))));
        };
        let mut time = None;
        let mut ramp = None;
        let mut action: Option<(&Key<'_>, &Value<'_>)> = None;
        for (key, value) in in_file_order(table) {
            let name = key.get_ref().as_ref();
            match name {
                "time" => time = Some((self.number("time", value)?, value.span().start)),
                "ramp" => ramp = Some((self.number("ramp", value)?, key.span().start)),
                _ if ACTIONS.contains(&name) => {
                    if let Some((first, _)) = action {
                        let message = format!(
                            "event has two actions, `{}` and `{name}`; give each its own event",
                            first.get_ref()
                        );
                        return Err(self.error(key.span().start, message));
                    }
                    action = Some((key, value));
                }
                _ => {
                    let message = format!("unknown key {} in event (allowed: {})", quoted(name), listed(&EVENT_KEYS));
                    return Err(self.error(key.span().start, message));
                }
            }
        }
        let Some((time, time_offset)) = time else {
            return Err(self.error(start, "event has no `time` (s from the start of the take)"));
        };
        self.at(time_offset, check_time(time))?;
        let Some((key, value)) = action else {
            let message = format!("event at {time} s has no action (one of {})", listed(&ACTIONS));
            return Err(self.error(start, message));
        };
        let name = key.get_ref().as_ref();
        // Only the actions that move a value continuously can ramp; a push is an impulse,
        // a blend has its own time constant, noise is a setting.
        let ramp = match ramp {
            Some((_, offset)) if !matches!(name, "speed" | "tonic") => {
                let message = format!("`ramp` is not allowed on `{name}` (only on `speed` and `tonic`)");
                return Err(self.error(offset, message));
            }
            Some((ramp, offset)) => {
                self.at(offset, check_ramp(ramp))?;
                ramp
            }
            None => 0.0,
        };
        let action = match name {
            "speed" => {
                let factor = self.number("speed", value)?;
                self.at(value.span().start, check_speed(factor))?;
                Action::Speed { factor, ramp }
            }
            "tonic" => self.tonic(key, value, ramp)?,
            "push" => self.push(key, value)?,
            "blend" => self.blend(key, value)?,
            _ => Action::Noise(self.noise(value)?),
        };
        Ok(Event { time, action, line })
    }

    /// The entries of the inline table (or sub-table) of action `action`, each checked
    /// against `allowed`, in file order.
    fn fields<'t, 'i>(
        &self,
        action: &str,
        value: &'t Value<'i>,
        allowed: &[&str],
        example: &str,
    ) -> Result<Vec<(&'t Key<'i>, &'t Value<'i>)>> {
        let DeValue::Table(table) = value.get_ref() else {
            let message = format!("`{action}` must be a table like {example}, not {}", type_of(value));
            return Err(self.error(value.span().start, message));
        };
        let entries = in_file_order(table);
        for (key, _) in &entries {
            if !allowed.contains(&key.get_ref().as_ref()) {
                let message =
                    format!("unknown key {} in `{action}` (allowed: {})", quoted(key.get_ref()), listed(allowed));
                return Err(self.error(key.span().start, message));
            }
        }
        Ok(entries)
    }

    fn tonic(&self, key: &Key<'_>, value: &Value<'_>, ramp: f64) -> Result<Action> {
        let fields = self.fields("tonic", value, &["group", "controller", "c1", "c2"], TONIC_EXAMPLE)?;
        let mut target: Option<Target> = None;
        let (mut c1, mut c2) = (None, None);
        for (k, v) in fields {
            let field = k.get_ref().as_ref();
            match field {
                "group" | "controller" => {
                    if target.is_some() {
                        let message = "`tonic` has both `group` and `controller`; give one";
                        return Err(self.error(k.span().start, message));
                    }
                    let name = self.string(&format!("tonic.{field}"), v)?;
                    let parsed = if field == "group" {
                        group_by_name(name).map(Target::Group)
                    } else {
                        Target::controller(name)
                    };
                    target = Some(parsed.map_err(|e| self.error(v.span().start, e.to_string()))?);
                }
                _ => {
                    let c = self.number(&format!("tonic.{field}"), v)?;
                    self.at(v.span().start, check_tonic_input(&format!("tonic {field}"), c))?;
                    if field == "c1" {
                        c1 = Some(c);
                    } else {
                        c2 = Some(c);
                    }
                }
            }
        }
        let offset = key.span().start;
        let Some(target) = target else {
            let message = format!(
                "`tonic` needs a `group` ({}) or a `controller` ({})",
                GROUPS.map(Group::name).join(", "),
                HUMANOID_CONTROLLERS.join(", ")
            );
            return Err(self.error(offset, message));
        };
        let (Some(c1), Some(c2)) = (c1, c2) else {
            let missing = if c1.is_none() { "c1" } else { "c2" };
            let message = format!(
                "`tonic` needs `{missing}` (the tonic input of neuron {}, > 0 and <= {MAX_TONIC})",
                &missing[1..]
            );
            return Err(self.error(offset, message));
        };
        Ok(Action::Tonic { target, c1, c2, ramp })
    }

    fn push(&self, key: &Key<'_>, value: &Value<'_>) -> Result<Action> {
        let fields = self.fields("push", value, &["controller", "theta", "dtheta"], PUSH_EXAMPLE)?;
        let mut controller = None;
        // Either component may be left out: a push of the angle alone or the velocity alone.
        let (mut theta, mut dtheta) = (0.0, 0.0);
        for (k, v) in fields {
            let field = k.get_ref().as_ref();
            match field {
                "controller" => {
                    let name = self.string("push.controller", v)?;
                    self.at(v.span().start, check_controller(name))?;
                    controller = Some(name.to_string());
                }
                _ => {
                    let x = self.number(&format!("push.{field}"), v)?;
                    self.at(v.span().start, check_push_component(&format!("push {field}"), x))?;
                    if field == "theta" {
                        theta = x;
                    } else {
                        dtheta = x;
                    }
                }
            }
        }
        let offset = key.span().start;
        let Some(controller) = controller else {
            let message = format!("`push` needs a `controller` ({})", HUMANOID_CONTROLLERS.join(", "));
            return Err(self.error(offset, message));
        };
        self.at(offset, check_push_nonzero(theta, dtheta))?;
        Ok(Action::Push { controller, theta, dtheta })
    }

    fn blend(&self, key: &Key<'_>, value: &Value<'_>) -> Result<Action> {
        let fields = self.fields("blend", value, &["weight", "time_constant"], BLEND_EXAMPLE)?;
        let (mut weight, mut time_constant) = (None, None);
        for (k, v) in fields {
            if k.get_ref() == "weight" {
                let w = self.number("blend.weight", v)?;
                self.at(v.span().start, check_blend_weight(w))?;
                weight = Some(w);
            } else {
                let tc = self.number("blend.time_constant", v)?;
                self.at(v.span().start, check_blend_time_constant(tc))?;
                time_constant = Some(tc);
            }
        }
        let offset = key.span().start;
        let Some(weight) = weight else {
            return Err(self.error(offset, "`blend` needs `weight` (of the second model, 0 to 1)"));
        };
        let Some(time_constant) = time_constant else {
            let message = format!("`blend` needs `time_constant` (s, > 0 and <= {MAX_BLEND_TIME_CONSTANT})");
            return Err(self.error(offset, message));
        };
        Ok(Action::Blend { weight, time_constant })
    }

    fn noise(&self, value: &Value<'_>) -> Result<Noise> {
        let offset = value.span().start;
        match value.get_ref() {
            DeValue::String(s) if s == "calibrated" => Ok(Noise::Calibrated),
            DeValue::Integer(_) | DeValue::Float(_) => {
                let scale = self.number("noise", value)?;
                self.at(offset, check_noise(Noise::Scale(scale)))?;
                // One representation for "off", whichever way it was written.
                Ok(if scale == 0.0 { Noise::Off } else { Noise::Scale(scale) })
            }
            DeValue::String(s) => Err(self.error(
                offset,
                format!("`noise` must be \"calibrated\" or a number from 0 (off) to {MAX_NOISE}, not {}", quoted(s)),
            )),
            _ => Err(self.error(
                offset,
                format!(
                    "`noise` must be \"calibrated\" or a number from 0 (off) to {MAX_NOISE}, not {}",
                    type_of(value)
                ),
            )),
        }
    }

    /// The value of `name` as a number: TOML integers (`time = 2`) and floats alike,
    /// `nan` and `inf` included (the rules reject them with their own message).
    fn number(&self, name: &str, value: &Value<'_>) -> Result<f64> {
        let offset = value.span().start;
        let parsed = match value.get_ref() {
            // Decimal integers parse as f64 directly, also beyond the range of i64.
            DeValue::Integer(i) if i.radix() == 10 => i.as_str().parse::<f64>().ok(),
            DeValue::Integer(i) => u64::from_str_radix(i.as_str(), i.radix()).ok().map(|u| u as f64),
            // toml gives floats in Rust's syntax, underscores removed; `nan`, `+inf`, `-inf` included.
            DeValue::Float(f) => f.as_str().parse::<f64>().ok(),
            _ => return Err(self.error(offset, format!("`{name}` must be a number, not {}", type_of(value)))),
        };
        parsed.ok_or_else(|| self.error(offset, format!("`{name}` is not a number toml can represent")))
    }

    fn string<'v>(&self, name: &str, value: &'v Value<'_>) -> Result<&'v str> {
        match value.get_ref() {
            DeValue::String(s) => Ok(s),
            _ => Err(self.error(value.span().start, format!("`{name}` must be a string, not {}", type_of(value)))),
        }
    }
}

const TONIC_EXAMPLE: &str = "{ group = \"hips\", c1 = 1.2, c2 = 0.8 }";
const PUSH_EXAMPLE: &str = "{ controller = \"hip_l\", theta = 0.5, dtheta = 0.0 }";
const BLEND_EXAMPLE: &str = "{ weight = 1.0, time_constant = 0.5 }";

/// The TOML type of `value`, as said in messages ("a string", "an integer").
fn type_of(value: &Value<'_>) -> &'static str {
    match value.get_ref() {
        DeValue::String(_) => "a string",
        DeValue::Integer(_) => "an integer",
        DeValue::Float(_) => "a float",
        DeValue::Boolean(_) => "a boolean",
        DeValue::Datetime(_) => "a datetime",
        DeValue::Array(_) => "an array",
        DeValue::Table(_) => "a table",
    }
}
