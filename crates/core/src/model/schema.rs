//! The model file: versioned JSON (docs/model.md documents every field).
//!
//! The file format is a set of plain records kept apart from the core's types, so the
//! types can change without breaking saved models: a change of format bumps
//! [`VERSION`]. Loading checks the format and version first, then parses strictly
//! (unknown fields are errors, with their line), then validates what JSON cannot say
//! (lengths, names, ranges).

use super::{Channel, ChannelReport, FitReport, Model, Source, Unit};
use crate::conversion::{Conversion, MAX_HARMONICS};
use crate::cpg::{Controller, ControllerState, Coupling, NetworkParams, Oscillator};
use crate::error::{Error, Result, Short};
use crate::mocap::motion::joint_name_problem;
use crate::mocap::roles::{Role, RoleMap};
use crate::mocap::{Channel as MocapChannel, Joint, Limits, Skeleton};
use glam::DQuat;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// The `format` field of every model file.
pub const FORMAT: &str = "cpgmotion-model";
/// The schema version this build writes and reads.
pub const VERSION: u64 = 4;

/// Physical range of every timing field of a model, so no file can make a command run
/// for hours: the engine's step `network.dt`, s.
pub const DT_RANGE: (f64, f64) = (5e-4, 0.01);
/// Range of the oscillators' time constants `tau_x` and `tau_a`, s.
pub const TIME_CONSTANT_RANGE: (f64, f64) = (1e-3, 100.0);
/// Range of the periods (`cycle.period`, `cycle.network_period` and the report's), s:
/// beyond the 0.3 to 4 s a fit finds; a player's calibration simulates a few periods at
/// `dt`, so these two ranges bound its work (about 4 s at the ends).
pub const PERIOD_RANGE: (f64, f64) = (0.1, 10.0);
/// Range of `source.fps`, frames per second (the BVH reader's frame times).
pub const FPS_RANGE: (f64, f64) =
    (1.0 / crate::mocap::bvh::read::MAX_FRAME_TIME, 1.0 / crate::mocap::bvh::read::MIN_FRAME_TIME);

/// The oldest version this build reads (version 1 had no `angle_weight`, versions 1
/// and 2 no `damping_weight`, versions 1 to 3 no `root.joint` and `held_positions`:
/// their travel joint is the root and they hold no positions).
pub const OLDEST_VERSION: u64 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    format: String,
    version: u64,
    source: SourceRecord,
    skeleton: Vec<JointRecord>,
    roles: BTreeMap<String, String>,
    network: NetworkRecord,
    cycle: CycleRecord,
    mean_rotations: Vec<[f64; 4]>,
    root: RootRecord,
    /// Absent before version 4.
    #[serde(default)]
    held_positions: BTreeMap<String, [f64; 3]>,
    channels: Vec<ChannelRecord>,
    report: ReportRecord,
}

#[derive(Deserialize)]
struct Header {
    format: Option<serde_json::Value>,
    version: Option<serde_json::Value>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct SourceRecord {
    file: String,
    fps: f64,
    frames: usize,
    dropped_t_pose: bool,
    segment: [f64; 2],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct JointRecord {
    name: String,
    parent: Option<String>,
    offset: [f64; 3],
    channels: Vec<String>,
    end_site: Option<[f64; 3]>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct NetworkRecord {
    dt: f64,
    controllers: Vec<ControllerRecord>,
    couplings: Vec<CouplingRecord>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ControllerRecord {
    name: String,
    tau_x: f64,
    tau_a: f64,
    beta: f64,
    mutual_inhibition: f64,
    feedback_gain: f64,
    stiffness: f64,
    damping: f64,
    tonic: [f64; 2],
    start_bias: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CouplingRecord {
    from: String,
    to: String,
    weight: f64,
    /// Absent in version 1 files (which had no angle coupling).
    #[serde(default)]
    angle_weight: f64,
    /// Absent in version 1 and 2 files (which had no dampers).
    #[serde(default)]
    damping_weight: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct CycleRecord {
    period: f64,
    network_period: f64,
    phase_samples: usize,
    /// Per controller: x1, x2, a1, a2, theta, dtheta.
    start_state: Vec<[f64; 6]>,
    /// Per controller, the angle over the cycle.
    theta: Vec<Vec<f64>>,
    dtheta: Vec<Vec<f64>>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct RootRecord {
    /// The travel joint's name; absent before version 4 (the root).
    #[serde(default)]
    joint: Option<String>,
    start_yaw: f64,
    travel_yaw: f64,
    start: [f64; 3],
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChannelRecord {
    name: String,
    unit: String,
    controller: String,
    omega: f64,
    scale: f64,
    phases: Vec<f64>,
    coefficients: Vec<f64>,
    mean_cycle: Vec<f64>,
    variability: f64,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ReportRecord {
    method: String,
    harmonics: String,
    period: f64,
    network_period: f64,
    stiffness: f64,
    calibration_runs: usize,
    setup_time: Option<f64>,
    fit_time: Option<f64>,
    channels: Vec<ChannelReportRecord>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct ChannelReportRecord {
    name: String,
    unit: String,
    controller: String,
    harmonics: usize,
    rms_error: f64,
    fourier_rms_error: f64,
    variability: f64,
    fit_time: Option<f64>,
}

fn unit_name(unit: Unit) -> &'static str {
    match unit {
        Unit::Angle => "rad",
        Unit::Length => "length",
        Unit::Speed => "length/s",
        Unit::AngularSpeed => "rad/s",
    }
}

fn parse_unit(name: &str, field: &str) -> Result<Unit> {
    Ok(match name {
        "rad" => Unit::Angle,
        "length" => Unit::Length,
        "length/s" => Unit::Speed,
        "rad/s" => Unit::AngularSpeed,
        _ => {
            return Err(invalid(
                field,
                format!("unknown unit `{}` (expected rad, length, length/s or rad/s)", name.escape_debug()),
            ))
        }
    })
}

fn invalid(field: &str, message: impl std::fmt::Display) -> Error {
    Error::Invalid(format!("invalid model: {field}: {message}"))
}

/// The report as a JSON object (what `--report` writes).
pub fn report_json(report: &FitReport) -> String {
    serde_json::to_string_pretty(&report_record(report)).expect("plain records serialise")
}

fn report_record(r: &FitReport) -> ReportRecord {
    ReportRecord {
        method: r.method.clone(),
        harmonics: r.harmonics.clone(),
        period: r.period,
        network_period: r.network_period,
        stiffness: r.stiffness,
        calibration_runs: r.calibration_runs,
        setup_time: r.setup_time,
        fit_time: r.fit_time,
        channels: r
            .channels
            .iter()
            .map(|c| ChannelReportRecord {
                name: c.name.clone(),
                unit: c.unit.clone(),
                controller: c.controller.clone(),
                harmonics: c.harmonics,
                rms_error: c.rms_error,
                fourier_rms_error: c.fourier_rms_error,
                variability: c.variability,
                fit_time: c.fit_time,
            })
            .collect(),
    }
}

/// Serialises `model` (pretty-printed; floats written to round-trip exactly).
pub fn to_json(model: &Model) -> String {
    let names: Vec<&str> = model.network.controllers.iter().map(|c| c.name.as_str()).collect();
    let n = names.len();
    let column = |values: &[f64], i: usize| values.iter().skip(i).step_by(n.max(1)).copied().collect::<Vec<f64>>();
    let file = File {
        format: FORMAT.into(),
        version: VERSION,
        source: SourceRecord {
            file: model.source.file.clone(),
            fps: model.source.fps,
            frames: model.source.frames,
            dropped_t_pose: model.source.dropped_t_pose,
            segment: [model.source.segment.0, model.source.segment.1],
        },
        skeleton: model
            .skeleton
            .joints
            .iter()
            .map(|j| JointRecord {
                name: j.name.clone(),
                parent: j.parent.map(|p| model.skeleton.joints[p].name.clone()),
                offset: j.offset,
                channels: j.channels.iter().map(|c| c.bvh_name()).collect(),
                end_site: j.end_site,
            })
            .collect(),
        roles: model
            .roles
            .named(&model.skeleton)
            .into_iter()
            .map(|(r, j)| (r.name().to_string(), j.to_string()))
            .collect(),
        network: NetworkRecord {
            dt: model.network.dt,
            controllers: model
                .network
                .controllers
                .iter()
                .map(|c| ControllerRecord {
                    name: c.name.clone(),
                    tau_x: c.oscillator.tau_x,
                    tau_a: c.oscillator.tau_a,
                    beta: c.oscillator.beta,
                    mutual_inhibition: c.oscillator.mutual_inhibition,
                    feedback_gain: c.oscillator.feedback_gain,
                    stiffness: c.stiffness,
                    damping: c.damping,
                    tonic: c.tonic,
                    start_bias: c.start_bias,
                })
                .collect(),
            couplings: model
                .network
                .couplings
                .iter()
                .map(|c| CouplingRecord {
                    from: names[c.from].into(),
                    to: names[c.to].into(),
                    weight: c.weight,
                    angle_weight: c.angle_weight,
                    damping_weight: c.damping_weight,
                })
                .collect(),
        },
        cycle: CycleRecord {
            period: model.period,
            network_period: model.network_period,
            phase_samples: model.phase_samples(),
            start_state: model.start_state.iter().map(|s| [s.x1, s.x2, s.a1, s.a2, s.theta, s.dtheta]).collect(),
            theta: (0..n).map(|i| column(&model.cycle_theta, i)).collect(),
            dtheta: (0..n).map(|i| column(&model.cycle_dtheta, i)).collect(),
        },
        mean_rotations: model.mean_rotations.iter().map(|q| q.to_array()).collect(),
        root: RootRecord {
            joint: Some(model.skeleton.joints[model.travel_joint].name.clone()),
            start_yaw: model.root_frame.start_yaw,
            travel_yaw: model.root_frame.travel_yaw,
            start: model.root_frame.start,
        },
        held_positions: model
            .held_translations
            .iter()
            .zip(&model.skeleton.joints)
            .filter_map(|(t, j)| t.map(|t| (j.name.clone(), t)))
            .collect(),
        channels: model
            .channels
            .iter()
            .map(|c| ChannelRecord {
                name: c.name.clone(),
                unit: unit_name(c.unit).into(),
                controller: names[c.conversion.controller].into(),
                omega: c.conversion.omega,
                scale: c.conversion.scale,
                phases: c.conversion.phases.clone(),
                coefficients: c.conversion.coefficients.clone(),
                mean_cycle: c.mean_cycle.clone(),
                variability: c.variability,
            })
            .collect(),
        report: report_record(&model.report),
    };
    serde_json::to_string_pretty(&file).expect("plain records serialise")
}

fn parse_error(e: serde_json::Error) -> Error {
    // serde_json's message ends with " at line L column C"; the line goes in front.
    let message = e.to_string();
    let message = message.rsplit_once(" at line ").map_or(message.as_str(), |(m, _)| m);
    // The message quotes the file's own text (an unknown field's name): keep it one line.
    let message: String = message
        .chars()
        .flat_map(|c| if c.is_control() { c.escape_debug().collect::<Vec<_>>() } else { vec![c] })
        .collect();
    Error::Parse { line: e.line().max(1), message: format!("{message} (column {})", e.column()) }
}

/// Parses and validates a model file's text. Every refusal is of kind
/// [`ErrorKind::File`](crate::error::ErrorKind::File): [`Error::Parse`] with the line
/// of a JSON error, [`Error::Format`] naming the field of an invalid value.
pub fn from_json(text: &str) -> Result<Model> {
    parse_and_validate(text).map_err(Error::in_file)
}

fn parse_and_validate(text: &str) -> Result<Model> {
    let start = text.trim_start_matches(|c: char| c.is_whitespace() || c == '\u{feff}');
    if !start.is_empty() && !start.starts_with('{') {
        let line = 1 + text[..text.len() - start.len()].matches('\n').count();
        return Err(Error::Parse { line, message: "not a cpgmotion model: expected a JSON object".into() });
    }
    let header: Header = serde_json::from_str(text).map_err(parse_error)?;
    match header.format.as_ref().and_then(|f| f.as_str()) {
        Some(FORMAT) => {}
        Some(other) => return Err(invalid("format", format!("`{}` is not `{FORMAT}`", other.escape_debug()))),
        None => {
            return Err(invalid(
                "format",
                format!("missing: not a cpgmotion model (expected \"format\": \"{FORMAT}\")"),
            ))
        }
    }
    match header.version.as_ref().and_then(|v| v.as_u64()) {
        Some(v) if (OLDEST_VERSION..=VERSION).contains(&v) => {}
        Some(v) => {
            return Err(invalid(
                "version",
                format!("unsupported version {v} (this cpgmotion reads versions {OLDEST_VERSION} to {VERSION})"),
            ))
        }
        None => return Err(invalid("version", format!("missing or not a whole number (expected {VERSION})"))),
    }
    let file: File = serde_json::from_str(text).map_err(parse_error)?;
    let model = from_file(file)?;
    model.validate()?;
    Ok(model)
}

fn from_file(f: File) -> Result<Model> {
    let limits = Limits::default();
    if f.skeleton.is_empty() || f.skeleton.len() > limits.max_joints {
        return Err(invalid("skeleton", format!("{} joints (expected 1 to {})", f.skeleton.len(), limits.max_joints)));
    }
    let mut joints: Vec<Joint> = Vec::with_capacity(f.skeleton.len());
    for (i, j) in f.skeleton.iter().enumerate() {
        let field = format!("skeleton[{i}] ({})", j.name.escape_debug());
        if let Some(problem) = joint_name_problem(&j.name) {
            return Err(invalid(&field, problem));
        }
        if joints.iter().any(|k| k.name == j.name) {
            return Err(invalid(&field, "joint names must be unique"));
        }
        let parent =
            match (&j.parent, i) {
                (None, 0) => None,
                (None, _) => return Err(invalid(&field, "only the first joint may be the root")),
                (Some(_), 0) => return Err(invalid(&field, "the first joint is the root and has no parent")),
                (Some(p), _) => Some(joints.iter().position(|k| &k.name == p).ok_or_else(|| {
                    invalid(&field, format!("parent `{}` is not an earlier joint", p.escape_debug()))
                })?),
            };
        let channels = j
            .channels
            .iter()
            .map(|c| {
                MocapChannel::parse_bvh(c)
                    .ok_or_else(|| invalid(&field, format!("unknown channel `{}`", c.escape_debug())))
            })
            .collect::<Result<Vec<_>>>()?;
        joints.push(Joint { name: j.name.clone(), parent, offset: j.offset, channels, end_site: j.end_site });
    }
    let skeleton = Skeleton { joints };
    let travel_joint = match &f.root.joint {
        None => 0,
        Some(name) => skeleton
            .index_of(name)
            .ok_or_else(|| invalid("root.joint", format!("no joint `{}`", name.escape_debug())))?,
    };
    let mut held_translations = vec![None; skeleton.joints.len()];
    for (name, &t) in &f.held_positions {
        let j = skeleton
            .index_of(name)
            .ok_or_else(|| invalid("held_positions", format!("no joint `{}`", name.escape_debug())))?;
        held_translations[j] = Some(t);
    }
    let mut roles = RoleMap::new();
    for (role, joint) in &f.roles {
        let r = Role::parse(role).ok_or_else(|| invalid("roles", format!("unknown role `{}`", role.escape_debug())))?;
        let j = skeleton
            .index_of(joint)
            .ok_or_else(|| invalid("roles", format!("{role}: no joint `{}`", joint.escape_debug())))?;
        roles.set(r, Some(j));
    }
    let controllers: Vec<Controller> = f
        .network
        .controllers
        .iter()
        .map(|c| Controller {
            name: c.name.clone(),
            oscillator: Oscillator {
                tau_x: c.tau_x,
                tau_a: c.tau_a,
                beta: c.beta,
                mutual_inhibition: c.mutual_inhibition,
                feedback_gain: c.feedback_gain,
            },
            stiffness: c.stiffness,
            damping: c.damping,
            tonic: c.tonic,
            start_bias: c.start_bias,
        })
        .collect();
    let names: Vec<String> = controllers.iter().map(|c| c.name.clone()).collect();
    let index = |name: &str, field: &str| {
        names
            .iter()
            .position(|c| c == name)
            .ok_or_else(|| invalid(field, format!("no controller `{}`", name.escape_debug())))
    };
    let couplings = f
        .network
        .couplings
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let field = format!("network.couplings[{i}]");
            Ok(Coupling {
                from: index(&c.from, &field)?,
                to: index(&c.to, &field)?,
                weight: c.weight,
                angle_weight: c.angle_weight,
                damping_weight: c.damping_weight,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let network = NetworkParams { controllers, couplings, dt: f.network.dt };
    network.validate().map_err(|e| invalid("network", e))?;
    let n = network.controllers.len();
    let p = f.cycle.phase_samples;
    if !(8..=10_000).contains(&p) {
        return Err(invalid("cycle.phase_samples", format!("{p} (expected 8 to 10000)")));
    }
    let matrix = |columns: &[Vec<f64>], field: &str| -> Result<Vec<f64>> {
        if columns.len() != n || columns.iter().any(|c| c.len() != p) {
            return Err(invalid(field, format!("expected {n} controllers x {p} phase samples")));
        }
        Ok((0..p).flat_map(|s| columns.iter().map(move |c| c[s])).collect())
    };
    let cycle_theta = matrix(&f.cycle.theta, "cycle.theta")?;
    let cycle_dtheta = matrix(&f.cycle.dtheta, "cycle.dtheta")?;
    if f.cycle.start_state.len() != n {
        return Err(invalid("cycle.start_state", format!("{} states for {n} controllers", f.cycle.start_state.len())));
    }
    let start_state = f
        .cycle
        .start_state
        .iter()
        .map(|&[x1, x2, a1, a2, theta, dtheta]| ControllerState { x1, x2, a1, a2, theta, dtheta })
        .collect();
    let channels = f
        .channels
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let field = format!("channels[{i}] ({})", c.name.escape_debug());
            Ok(Channel {
                name: c.name.clone(),
                unit: parse_unit(&c.unit, &field)?,
                conversion: Conversion {
                    controller: index(&c.controller, &field)?,
                    omega: c.omega,
                    scale: c.scale,
                    phases: c.phases.clone(),
                    coefficients: c.coefficients.clone(),
                },
                mean_cycle: c.mean_cycle.clone(),
                variability: c.variability,
            })
        })
        .collect::<Result<Vec<_>>>()?;
    let r = f.report;
    let report = FitReport {
        method: r.method,
        harmonics: r.harmonics,
        period: r.period,
        network_period: r.network_period,
        stiffness: r.stiffness,
        calibration_runs: r.calibration_runs,
        setup_time: r.setup_time,
        fit_time: r.fit_time,
        channels: r
            .channels
            .into_iter()
            .map(|c| ChannelReport {
                name: c.name,
                unit: c.unit,
                controller: c.controller,
                harmonics: c.harmonics,
                rms_error: c.rms_error,
                fourier_rms_error: c.fourier_rms_error,
                variability: c.variability,
                fit_time: c.fit_time,
            })
            .collect(),
    };
    let s = f.source;
    Ok(Model {
        source: Source {
            file: s.file,
            fps: s.fps,
            frames: s.frames,
            dropped_t_pose: s.dropped_t_pose,
            segment: (s.segment[0], s.segment[1]),
        },
        skeleton,
        roles,
        network,
        start_state,
        period: f.cycle.period,
        network_period: f.cycle.network_period,
        mean_rotations: f.mean_rotations.iter().map(|&q| DQuat::from_array(q)).collect(),
        root_frame: crate::signals::RootFrame {
            start_yaw: f.root.start_yaw,
            travel_yaw: f.root.travel_yaw,
            start: f.root.start,
        },
        travel_joint,
        held_translations,
        cycle_theta,
        cycle_dtheta,
        channels,
        report,
    })
}

fn finite(field: &str, value: f64) -> Result<()> {
    if value.is_finite() && value.abs() <= crate::error::MAX_MAGNITUDE {
        Ok(())
    } else {
        Err(invalid(field, format!("{value:e} is not a finite number within +/-{:e}", crate::error::MAX_MAGNITUDE)))
    }
}

/// Fails unless `value` (a timing field, `unit` its unit) is within `range`.
fn timing(field: &str, value: f64, range: (f64, f64), unit: &str) -> Result<()> {
    if (range.0..=range.1).contains(&value) {
        Ok(())
    } else {
        Err(invalid(
            field,
            format!("{} {unit} is outside the range {} to {} {unit}", Short(value), Short(range.0), Short(range.1)),
        ))
    }
}

/// Every timing field of `m` within its physical range.
fn check_timing(m: &Model) -> Result<()> {
    timing("network.dt", m.network.dt, DT_RANGE, "s")?;
    for c in &m.network.controllers {
        let field = |name: &str| format!("network.controllers ({}).{name}", c.name.escape_debug());
        timing(&field("tau_x"), c.oscillator.tau_x, TIME_CONSTANT_RANGE, "s")?;
        timing(&field("tau_a"), c.oscillator.tau_a, TIME_CONSTANT_RANGE, "s")?;
    }
    timing("source.fps", m.source.fps, FPS_RANGE, "frames/s")?;
    timing("cycle.period", m.period, PERIOD_RANGE, "s")?;
    timing("cycle.network_period", m.network_period, PERIOD_RANGE, "s")?;
    timing("report.period", m.report.period, PERIOD_RANGE, "s")?;
    timing("report.network_period", m.report.network_period, PERIOD_RANGE, "s")?;
    let tau = std::f64::consts::TAU;
    let omega = (tau / PERIOD_RANGE.1, tau / PERIOD_RANGE.0);
    for (i, c) in m.channels.iter().enumerate() {
        timing(&format!("channels[{i}] ({}).omega", c.name.escape_debug()), c.conversion.omega, omega, "rad/s")?;
    }
    Ok(())
}

fn positive(field: &str, value: f64) -> Result<()> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("{} must be > 0", Short(value))))
    }
}

/// The travel joint is a joint, and what the others hold is finite and theirs.
fn validate_positions(m: &Model) -> Result<()> {
    let joints = &m.skeleton.joints;
    if m.travel_joint >= joints.len() {
        return Err(invalid("root.joint", format!("joint {} of {}", m.travel_joint, joints.len())));
    }
    if m.held_translations.len() != joints.len() {
        let n = m.held_translations.len();
        return Err(invalid("held_positions", format!("{n} entries for {} joints", joints.len())));
    }
    for (j, t) in m.held_translations.iter().enumerate() {
        let Some(t) = t else { continue };
        let field = format!("held_positions ({})", joints[j].name.escape_debug());
        if j == m.travel_joint {
            return Err(invalid(&field, "the travel joint's position is played, not held"));
        }
        if !joints[j].channels.iter().any(|c| matches!(c, MocapChannel::Position(_))) {
            return Err(invalid(&field, "the joint has no position channels to hold"));
        }
        t.iter().try_for_each(|&v| finite(&field, v))?;
    }
    Ok(())
}

/// The consistency a model must have: the channels are the skeleton's (three per joint,
/// then the root's four) with valid conversions, the arrays have their shapes, and every
/// number is finite.
pub fn validate(m: &Model) -> Result<()> {
    m.network.validate().map_err(|e| invalid("network", e))?;
    let n = m.network.controllers.len();
    let joints = m.skeleton.joints.len();
    positive("source.fps", m.source.fps)?;
    positive("cycle.period", m.period)?;
    positive("cycle.network_period", m.network_period)?;
    check_timing(m)?;
    if m.start_state.len() != n {
        return Err(invalid("cycle.start_state", format!("{} states for {n} controllers", m.start_state.len())));
    }
    for (i, s) in m.start_state.iter().enumerate() {
        for v in [s.x1, s.x2, s.a1, s.a2, s.theta, s.dtheta] {
            finite(&format!("cycle.start_state[{i}]"), v)?;
        }
    }
    if m.mean_rotations.len() != joints {
        return Err(invalid("mean_rotations", format!("{} rotations for {joints} joints", m.mean_rotations.len())));
    }
    for (i, q) in m.mean_rotations.iter().enumerate() {
        let field = format!("mean_rotations[{i}]");
        q.to_array().iter().try_for_each(|&v| finite(&field, v))?;
        if (q.length() - 1.0).abs() > 1e-6 {
            return Err(invalid(&field, format!("not a unit quaternion (length {})", q.length())));
        }
    }
    let r = &m.root_frame;
    [r.start_yaw, r.travel_yaw].into_iter().chain(r.start).try_for_each(|v| finite("root", v))?;
    validate_positions(m)?;
    let p = m.phase_samples();
    for (field, values) in [("cycle.theta", &m.cycle_theta), ("cycle.dtheta", &m.cycle_dtheta)] {
        if values.len() != p * n || p == 0 {
            return Err(invalid(field, format!("expected {n} controllers x {p} phase samples")));
        }
        values.iter().try_for_each(|&v| finite(field, v))?;
    }
    let root = ["root.height", "root.sway", "root.forward_speed", "root.heading_rate"];
    let expected: Vec<String> = m
        .skeleton
        .joints
        .iter()
        .flat_map(|j| ["x", "y", "z"].map(|a| format!("{}.r{a}", j.name)))
        .chain(root.iter().map(|s| s.to_string()))
        .collect();
    if m.channels.len() != expected.len() {
        return Err(invalid("channels", format!("{} channels, the skeleton has {}", m.channels.len(), expected.len())));
    }
    for (i, (c, want)) in m.channels.iter().zip(&expected).enumerate() {
        let field = format!("channels[{i}] ({})", c.name.escape_debug());
        if &c.name != want {
            return Err(invalid(&field, format!("expected channel `{want}` here")));
        }
        let conv = &c.conversion;
        if conv.controller >= n {
            return Err(invalid(&field, format!("controller {} of {n}", conv.controller)));
        }
        positive(&format!("{field}.omega"), conv.omega)?;
        positive(&format!("{field}.scale"), conv.scale)?;
        if conv.phases.len() > MAX_HARMONICS || conv.coefficients.len() != conv.phases.len() + 1 {
            return Err(invalid(
                &field,
                format!(
                    "{} phases and {} coefficients (expected at most {MAX_HARMONICS} phases and one coefficient more)",
                    conv.phases.len(),
                    conv.coefficients.len()
                ),
            ));
        }
        conv.phases.iter().chain(&conv.coefficients).try_for_each(|&v| finite(&field, v))?;
        if c.mean_cycle.len() != p {
            return Err(invalid(&field, format!("mean cycle of {} samples, expected {p}", c.mean_cycle.len())));
        }
        c.mean_cycle.iter().try_for_each(|&v| finite(&field, v))?;
        finite(&field, c.variability)?;
    }
    Ok(())
}
