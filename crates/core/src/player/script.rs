//! The control script's file format (docs/control-script.md): a TOML timeline of events
//! that steer a playing model. The controls themselves, their limits and rules are
//! [`super::controls`]; this module only reads them from a file.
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
//!
//! [[event]]
//! time = 6.0
//! path = [[0, 0], [100, 0], [100, 100]]   # ground points x, z in file units
//! loop = true                              # optional: the last point joins the first
//! ```
//!
//! [`Script::parse`] reads and validates a whole script for a model's network (its
//! controller and group names); every error is an [`Error::Parse`] with the 1-based line
//! of the offending key (or of the event's `[[event]]` header when something is
//! missing), and a one-line message. The front that knows the file name prints
//! `FILE:LINE: message`.

use super::controls::{
    check_blend_time_constant, check_blend_weight, check_controller, check_heading, check_noise, check_path_point,
    check_push_component, check_push_nonzero, check_ramp, check_speed, check_time, check_tonic_input, check_turn_rate,
    group_list, parse_target, path_points, quoted, Action, Event, Noise, Target, TargetKind, MAX_BLEND_TIME_CONSTANT,
    MAX_NOISE, MAX_PATH_POINTS, MAX_TONIC,
};
use crate::cpg::NetworkParams;
use crate::error::{Error, Result};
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

// ---------------------------------------------------------------------------------------
// The script

/// A parsed and validated control script: events in time order (equal times keep the
/// file's order).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Script {
    /// The events, in time order.
    pub events: Vec<Event>,
}

impl Script {
    /// Parses and validates a control script (format in `docs/control-script.md`) for a
    /// model whose network is `network` (controller and group names are its own). An
    /// empty script (or one of comments only) is valid and has no events. Every error is
    /// an [`Error::Parse`] with the 1-based line of the offending key or event.
    pub fn parse(text: &str, network: &NetworkParams) -> Result<Script> {
        if text.len() > MAX_SCRIPT_BYTES {
            let message =
                format!("control script is {} bytes, more than the limit of {MAX_SCRIPT_BYTES} (1 MiB)", text.len());
            return Err(Error::Parse { line: 1, message });
        }
        let lines = Lines::new(text);
        let root = DeTable::parse(text).map_err(|e| syntax_error(&lines, &e))?.into_inner();
        Parser { lines: &lines, network }.script(&root)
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
// The parser: a walk over toml's spanned document tree

/// Keys of an event, in the order they are listed in messages.
const EVENT_KEYS: [&str; 11] =
    ["time", "speed", "tonic", "push", "blend", "noise", "heading", "turn_rate", "path", "ramp", "loop"];
/// The keys of an event that are actions.
const ACTIONS: [&str; 8] = ["speed", "tonic", "push", "blend", "noise", "heading", "turn_rate", "path"];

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
    /// The model's network, whose controllers and groups the names must be.
    network: &'a NetworkParams,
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
        let mut looped = None;
        let mut action: Option<(&Key<'_>, &Value<'_>)> = None;
        for (key, value) in in_file_order(table) {
            let name = key.get_ref().as_ref();
            match name {
                "time" => time = Some((self.number("time", value)?, value.span().start)),
                "ramp" => ramp = Some((self.number("ramp", value)?, key.span().start)),
                "loop" => looped = Some((self.boolean("loop", value)?, key.span().start)),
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
        // Only a path can loop.
        let looped = match looped {
            Some((_, offset)) if name != "path" => {
                return Err(self.error(offset, format!("`loop` is not allowed on `{name}` (only on `path`)")));
            }
            Some((looped, _)) => looped,
            None => false,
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
            "heading" => {
                let degrees = self.number("heading", value)?;
                self.at(value.span().start, check_heading(degrees))?;
                Action::Heading { degrees }
            }
            "turn_rate" => {
                let degrees_per_second = self.number("turn_rate", value)?;
                self.at(value.span().start, check_turn_rate(degrees_per_second))?;
                Action::TurnRate { degrees_per_second }
            }
            "path" => Action::Path { points: self.path(value)?, looped },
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
                    let kind = if field == "group" { TargetKind::Group } else { TargetKind::Controller };
                    let parsed = parse_target(name, kind, self.network);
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
                group_list(self.network),
                self.network.names().join(", ")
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
                    self.at(v.span().start, check_controller(name, self.network).map(drop))?;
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
            let message = format!("`push` needs a `controller` ({})", self.network.names().join(", "));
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

    /// A path: an array of [x, z] pairs of numbers, each pair's errors on its line; the
    /// rules ([`path_points`]) on the line of the array.
    fn path(&self, value: &Value<'_>) -> Result<Vec<[f64; 2]>> {
        let offset = value.span().start;
        let DeValue::Array(array) = value.get_ref() else {
            let message =
                format!("`path` must be an array of [x, z] points like {PATH_EXAMPLE}, not {}", type_of(value));
            return Err(self.error(offset, message));
        };
        if array.len() > MAX_PATH_POINTS {
            let message = format!("a path of {} points (at most {MAX_PATH_POINTS})", array.len());
            return Err(self.error(offset, message));
        }
        let mut points = Vec::with_capacity(array.len());
        for point in array.iter() {
            let pair = match point.get_ref() {
                DeValue::Array(pair) if pair.len() == 2 => pair,
                _ => {
                    let message =
                        format!("each `path` point must be an array of two numbers [x, z], not {}", shape(point));
                    return Err(self.error(point.span().start, message));
                }
            };
            let p = [self.number("path x", &pair[0])?, self.number("path z", &pair[1])?];
            self.at(point.span().start, check_path_point(points.len(), &p))?;
            points.push(p);
        }
        self.at(offset, path_points(&points).map(drop))?;
        Ok(points)
    }

    fn boolean(&self, name: &str, value: &Value<'_>) -> Result<bool> {
        match value.get_ref() {
            DeValue::Boolean(b) => Ok(*b),
            _ => Err(self.error(value.span().start, format!("`{name}` must be true or false, not {}", type_of(value)))),
        }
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
const PATH_EXAMPLE: &str = "[[0, 0], [100, 0], [100, 100]]";

/// What a path point was, as said in messages: its type, or an array's length.
fn shape(value: &Value<'_>) -> String {
    match value.get_ref() {
        DeValue::Array(a) => format!("an array of {}", a.len()),
        _ => type_of(value).to_string(),
    }
}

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
