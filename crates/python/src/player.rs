//! The player: `Player` (many characters playing a fitted model, each with its own
//! controls) and `synth_take` (a controlled take as a `Motion`; `take_outputs`, its
//! channels' outputs), and `parse_script`.
//! Every check is the core's; this layer converts Python values and indices.

use crate::fit::Model;
use crate::mocap::{file_err, Motion};
use crate::{invalid, py_err};
use cpgmotion_core::{
    check_controller, check_work, noise_scale, noise_type_error, parse_noise, parse_path_csv, parse_target,
    play_frames, play_take, record_take, Action, BvhWriter, Error, Model as CoreModel, Noise, Script, Target,
    TargetKind, MAX_CHARACTERS,
};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray2};
use pyo3::exceptions::PyOverflowError;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyString};

/// A whole number given from Python (any int, also beyond 64 bits, or a numpy integer),
/// with its text for messages; a bool or a non-integer is refused, naming `what`.
fn whole(value: &Bound<'_, PyAny>, what: &str) -> PyResult<(Option<i128>, String)> {
    let text = value.str().map(|s| s.to_string()).unwrap_or_default();
    let shown: String = text.chars().take(40).collect();
    if value.is_instance_of::<PyBool>() {
        return Err(invalid(format!("invalid {what}: a boolean (must be a whole number)")));
    }
    match value.extract::<i128>() {
        Ok(v) => Ok((Some(v), shown)),
        Err(e) if e.is_instance_of::<PyOverflowError>(value.py()) => Ok((None, shown)),
        Err(_) => {
            let kind = value.get_type().name().map(|n| n.to_string()).unwrap_or_default();
            Err(invalid(format!("invalid {what}: a {kind} (must be a whole number)")))
        }
    }
}

/// A seed given from Python: any whole number from 0 to 2^64 - 1 (None: 0).
fn seed_value(seed: Option<&Bound<'_, PyAny>>) -> PyResult<u64> {
    let Some(seed) = seed else { return Ok(0) };
    let (value, text) = whole(seed, "seed")?;
    value
        .and_then(|v| u64::try_from(v).ok())
        .ok_or_else(|| invalid(format!("invalid seed: {text} (must be a whole number from 0 to 2^64 - 1)")))
}

/// `"off"`, `"calibrated"` or a number from 0 (off) to 1.
fn noise(value: &Bound<'_, PyAny>) -> PyResult<Noise> {
    if let Ok(s) = value.cast::<PyString>() {
        return parse_noise(s.to_str()?).map_err(py_err);
    }
    if value.is_instance_of::<PyBool>() {
        return Err(py_err(noise_type_error(Some("a boolean"))));
    }
    let scale: f64 = value.extract().map_err(|_| py_err(noise_type_error(None)))?;
    Ok(noise_scale(scale))
}

/// One line on an action, as the CLI prints it (`speed 1.5 over 1 s`).
fn describe(action: &Action) -> String {
    let over = |ramp: f64| if ramp > 0.0 { format!(" over {ramp} s") } else { String::new() };
    match action {
        Action::Speed { factor, ramp } => format!("speed {factor}{}", over(*ramp)),
        Action::Tonic { target, c1, c2, ramp } => {
            let name = match target {
                Target::Controller(c) => c.clone(),
                Target::Group(g) => g.name().to_string(),
            };
            format!("tonic {name} {c1}/{c2}{}", over(*ramp))
        }
        Action::Push { controller, theta, dtheta } => format!("push {controller} theta {theta} dtheta {dtheta}"),
        Action::Blend { weight, time_constant } => {
            format!("blend to weight {weight} (time constant {time_constant} s)")
        }
        Action::Noise(Noise::Off) => "noise off".into(),
        Action::Noise(Noise::Scale(s)) => format!("noise {s}"),
        Action::Noise(Noise::Calibrated) => "noise calibrated".into(),
        Action::Heading { degrees } => format!("heading {degrees} deg"),
        Action::TurnRate { degrees_per_second } => format!("turn rate {degrees_per_second} deg/s"),
        Action::Path { points, looped } => {
            format!("{} path of {} points", if *looped { "looped" } else { "open" }, points.len())
        }
    }
}

/// Ground points (x, z) from Python: anything numpy reads as a float array of shape
/// (n, 2); the core checks the rest.
fn path_points(points: &Bound<'_, PyAny>) -> PyResult<Vec<[f64; 2]>> {
    let shape_error = || invalid("invalid path: points must be an array of shape (n, 2) of x, z".into());
    let array = points.py().import("numpy")?.call_method1("asarray", (points, "float64")).map_err(|_| shape_error())?;
    let array: PyReadonlyArray2<'_, f64> = array.extract().map_err(|_| shape_error())?;
    let view = array.as_array();
    if view.ncols() != 2 {
        return Err(shape_error());
    }
    Ok(view.rows().into_iter().map(|r| [r[0], r[1]]).collect())
}

/// Many characters playing a fitted model (and able to blend toward a second model of
/// the same skeleton), stepped together by any frame time (fixed internal step).
#[pyclass(module = "cpgmotion._native")]
pub struct Player {
    inner: cpgmotion_core::Player,
}

impl Player {
    /// Character index `character` for the core, which checks its range; a whole number
    /// no index can hold (negative, beyond 64 bits) is refused here in the same words.
    fn character(&self, character: &Bound<'_, PyAny>) -> PyResult<usize> {
        let (value, text) = whole(character, "character")?;
        value.and_then(|v| usize::try_from(v).ok()).ok_or_else(|| {
            invalid(format!("character {text} out of range (the player has {})", self.inner.n_characters()))
        })
    }

    /// Applies `action` to `character` now (GIL released: a first calibrated noise
    /// runs the calibration).
    fn apply(&mut self, py: Python<'_>, character: &Bound<'_, PyAny>, action: Action) -> PyResult<()> {
        let ch = self.character(character)?;
        py.detach(|| self.inner.apply(ch, &action)).map_err(py_err)
    }
}

#[pymethods]
impl Player {
    #[new]
    #[pyo3(signature = (model, blend_with = None, n_characters = None, seed = None, foot_lock = false),
           text_signature = "(model, blend_with=None, n_characters=1, seed=0, foot_lock=False)")]
    fn new(
        py: Python<'_>,
        model: &Model,
        blend_with: Option<PyRef<'_, Model>>,
        n_characters: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
        foot_lock: bool,
    ) -> PyResult<Self> {
        let seed = seed_value(seed)?;
        let (value, text) = match n_characters {
            Some(n) => whole(n, "number of characters")?,
            None => (Some(1), "1".into()),
        };
        let n = value
            .and_then(|v| usize::try_from(v).ok())
            .ok_or_else(|| invalid(format!("{text} characters (expected 1 to {})", MAX_CHARACTERS)))?;
        let other = blend_with.as_ref().map(|m| &m.inner);
        let inner = py
            .detach(|| {
                let mut p = cpgmotion_core::Player::new(&model.inner, other, n, seed)?;
                p.set_foot_lock(foot_lock);
                Ok(p)
            })
            .map_err(py_err)?;
        Ok(Player { inner })
    }

    /// Time since the start, s (whole fixed steps).
    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    #[getter]
    fn n_characters(&self) -> usize {
        self.inner.n_characters()
    }

    /// The model's channel names (columns of `outputs()`).
    #[getter]
    fn channel_names(&self) -> Vec<String> {
        self.inner.model().channels.iter().map(|c| c.name.clone()).collect()
    }

    /// The skeleton's joint names (rows of `rotations()`).
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.model().skeleton.joints.iter().map(|j| j.name.clone()).collect()
    }

    /// Advances every character by `frame_time` s and computes their poses (GIL released).
    fn advance(&mut self, py: Python<'_>, frame_time: f64) -> PyResult<()> {
        py.detach(|| self.inner.advance(frame_time)).map_err(py_err)
    }

    /// Speed factor (0.5 to 2) of `character`, reached linearly over `ramp` s.
    #[pyo3(signature = (character, factor, ramp = 0.0))]
    fn set_speed(&mut self, py: Python<'_>, character: &Bound<'_, PyAny>, factor: f64, ramp: f64) -> PyResult<()> {
        self.apply(py, character, Action::Speed { factor, ramp })
    }

    /// Tonic inputs (c1, c2) of a controller or group (hips, knees, arms, pelvis, all).
    #[pyo3(signature = (character, target, c1, c2, ramp = 0.0))]
    fn set_tonic(
        &mut self,
        py: Python<'_>,
        character: &Bound<'_, PyAny>,
        target: &str,
        c1: f64,
        c2: f64,
        ramp: f64,
    ) -> PyResult<()> {
        let target = parse_target(target, TargetKind::Any, &self.inner.model().network).map_err(py_err)?;
        self.apply(py, character, Action::Tonic { target, c1, c2, ramp })
    }

    /// An impulse on `controller`: theta in units of its amplitude, dtheta in units of
    /// amplitude x angular frequency.
    #[pyo3(signature = (character, controller, theta, dtheta = 0.0))]
    fn push(
        &mut self,
        py: Python<'_>,
        character: &Bound<'_, PyAny>,
        controller: &str,
        theta: f64,
        dtheta: f64,
    ) -> PyResult<()> {
        check_controller(controller, &self.inner.model().network).map_err(py_err)?;
        self.apply(py, character, Action::Push { controller: controller.to_string(), theta, dtheta })
    }

    /// Moves toward the blend `weight` (0: the model, 1: `blend_with`), first order with
    /// `time_constant` s.
    fn set_blend(
        &mut self,
        py: Python<'_>,
        character: &Bound<'_, PyAny>,
        weight: f64,
        time_constant: f64,
    ) -> PyResult<()> {
        self.apply(py, character, Action::Blend { weight, time_constant })
    }

    /// Natural variation: `"off"`, `"calibrated"` or a relative size from 0 to 1. The
    /// first `"calibrated"` runs the calibration (a fraction of a second).
    fn set_noise(&mut self, py: Python<'_>, character: &Bound<'_, PyAny>, noise: &Bound<'_, PyAny>) -> PyResult<()> {
        let noise = self::noise(noise)?;
        self.apply(py, character, Action::Noise(noise))
    }

    /// Planted feet on or off for every character (off by default: the network's
    /// pure output). A model without legs among its roles plays without.
    fn set_foot_lock(&mut self, py: Python<'_>, on: bool) {
        py.detach(|| self.inner.set_foot_lock(on))
    }

    /// Whether the feet are planted (False for a model without legs).
    #[getter]
    fn foot_lock(&self) -> bool {
        self.inner.foot_lock()
    }

    /// Whether each character's left and right foot is in its contact window now,
    /// shape (n_characters, 2), bool (all False without the lock).
    fn foot_contacts<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<bool>> {
        let n = self.inner.n_characters();
        let flat: Vec<bool> = (0..n).flat_map(|ch| self.inner.foot_contacts(ch)).collect();
        Array2::from_shape_vec((n, 2), flat).expect("shape").into_pyarray(py)
    }

    /// Each character's phase of its cycle, shape (n_characters,), in [0, 1).
    fn phases<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.inner.n_characters();
        (0..n).map(|ch| self.inner.phase(ch)).collect::<Vec<f64>>().into_pyarray(py)
    }

    /// The contact windows learned (left, right), each (touchdown phase, share of the
    /// cycle); None without the lock.
    fn foot_windows(&self) -> Option<[(f64, f64); 2]> {
        self.inner.foot_windows()
    }

    /// Turn `character` toward world heading `degrees` (-360 to 360; from +Z toward +X:
    /// x += d sin, z += d cos), at most 120 deg/s, the shorter way. Replaces its turn
    /// rate or path.
    fn set_heading(&mut self, py: Python<'_>, character: &Bound<'_, PyAny>, degrees: f64) -> PyResult<()> {
        self.apply(py, character, Action::Heading { degrees })
    }

    /// Turn `character` at `degrees_per_second` (-120 to 120; positive from +Z toward
    /// +X). Replaces its heading or path.
    fn set_turn_rate(&mut self, py: Python<'_>, character: &Bound<'_, PyAny>, degrees_per_second: f64) -> PyResult<()> {
        self.apply(py, character, Action::TurnRate { degrees_per_second })
    }

    /// Follow the ground points `points` (shape (n, 2): x, z in file units; at least 2
    /// distinct) at the current speed, slowing where they bend too tight; `loop` joins
    /// the last to the first. Replaces its heading or turn rate.
    #[pyo3(signature = (character, points, r#loop = false))]
    fn set_path(
        &mut self,
        py: Python<'_>,
        character: &Bound<'_, PyAny>,
        points: &Bound<'_, PyAny>,
        r#loop: bool,
    ) -> PyResult<()> {
        let points = path_points(points)?;
        self.apply(py, character, Action::Path { points, looped: r#loop })
    }

    /// Every character's heading, deg in (-180, 180], shape (n_characters,): the world
    /// direction of travel (steered: the course, its mean).
    fn heading<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.inner.n_characters();
        (0..n).map(|ch| self.inner.heading(ch)).collect::<Vec<f64>>().into_pyarray(py)
    }

    /// Every character's yaw rate, deg/s, shape (n_characters,).
    fn yaw_rate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let n = self.inner.n_characters();
        (0..n).map(|ch| self.inner.yaw_rate(ch)).collect::<Vec<f64>>().into_pyarray(py)
    }

    /// Every joint's local rotation, shape (n_characters, n_joints, 4), quaternions x y z w.
    fn rotations<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let (n, j) = (self.inner.n_characters(), self.inner.model().skeleton.joints.len());
        let flat: Vec<f64> = (0..n).flat_map(|ch| self.inner.rotations(ch).iter().flat_map(|q| q.to_array())).collect();
        Array3::from_shape_vec((n, j, 4), flat).expect("shape").into_pyarray(py)
    }

    /// Every character's root position, shape (n_characters, 3), file units.
    fn root_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.inner.n_characters();
        let flat: Vec<f64> = (0..n).flat_map(|ch| self.inner.root_position(ch).to_array()).collect();
        Array2::from_shape_vec((n, 3), flat).expect("shape").into_pyarray(py)
    }

    /// Every channel's output, shape (n_characters, channels), model units (rad for the
    /// joints' rotation-vector components; root height, sway in file units, forward speed
    /// in units/s, heading rate in rad/s).
    fn outputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let (n, c) = (self.inner.n_characters(), self.inner.model().channels.len());
        let flat: Vec<f64> = (0..n).flat_map(|ch| self.inner.outputs(ch).iter().copied()).collect();
        Array2::from_shape_vec((n, c), flat).expect("shape").into_pyarray(py)
    }

    fn __repr__(&self) -> String {
        format!("Player({} characters, t = {:.4} s)", self.inner.n_characters(), self.inner.time())
    }
}

/// A controlled take of `model`: `duration` s at `fps` under the control `script` (TOML
/// text, named `script_path` in errors), optionally blending toward `blend_with`, with
/// `speed` applied at t = 0 before the script, feet planted if `foot_lock`.
/// Returns a Motion on the model's skeleton.
#[pyfunction]
#[pyo3(
    signature = (model, duration = 10.0, fps = 60.0, script = None, script_path = "script.toml", blend_with = None, seed = None, speed = None, steer = None, foot_lock = false),
    text_signature = "(model, duration=10.0, fps=60.0, script=None, script_path='script.toml', blend_with=None, seed=0, speed=None, steer=None, foot_lock=False)"
)]
#[allow(clippy::too_many_arguments)]
fn synth_take(
    py: Python<'_>,
    model: &Model,
    duration: f64,
    fps: f64,
    script: Option<&str>,
    script_path: &str,
    blend_with: Option<PyRef<'_, Model>>,
    seed: Option<&Bound<'_, PyAny>>,
    speed: Option<f64>,
    steer: Option<&Bound<'_, PyAny>>,
    foot_lock: bool,
) -> PyResult<Motion> {
    let seed = seed_value(seed)?;
    let steer = steering(steer)?;
    let script = take_script(py, script, script_path, &model.inner)?;
    let other = blend_with.as_ref().map(|m| &m.inner);
    let inner = py
        .detach(|| {
            check_work(&model.inner, duration, fps)?;
            let mut p = take_player(&model.inner, other, seed, speed, steer.as_ref(), foot_lock)?;
            record_take(&mut p, &script, duration, fps)
        })
        .map_err(|e| take_err(script_path, e))?;
    Ok(Motion::new(inner))
}

/// The outputs of every frame of the take `synth_take` records with the same arguments,
/// shape (frames, channels), in model units (those of `Player.outputs`): the core's take
/// loop, each event at the first frame at or after its time.
#[pyfunction]
#[pyo3(
    signature = (model, duration = 10.0, fps = 60.0, script = None, script_path = "script.toml", blend_with = None, seed = None, speed = None, steer = None),
    text_signature = "(model, duration=10.0, fps=60.0, script=None, script_path='script.toml', blend_with=None, seed=0, speed=None, steer=None)"
)]
#[allow(clippy::too_many_arguments)]
fn take_outputs<'py>(
    py: Python<'py>,
    model: &Model,
    duration: f64,
    fps: f64,
    script: Option<&str>,
    script_path: &str,
    blend_with: Option<PyRef<'_, Model>>,
    seed: Option<&Bound<'_, PyAny>>,
    speed: Option<f64>,
    steer: Option<&Bound<'_, PyAny>>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let seed = seed_value(seed)?;
    let steer = steering(steer)?;
    let script = take_script(py, script, script_path, &model.inner)?;
    let other = blend_with.as_ref().map(|m| &m.inner);
    let width = model.inner.channels.len();
    let (frames, values) = py
        .detach(|| {
            let frames = check_work(&model.inner, duration, fps)?;
            let mut p = take_player(&model.inner, other, seed, speed, steer.as_ref(), false)?;
            let mut values = Vec::with_capacity(frames * width);
            play_frames(&mut p, &script, duration, fps, |_, p| {
                values.extend_from_slice(p.outputs(0));
                Ok(())
            })?;
            Ok((frames, values))
        })
        .map_err(|e| take_err(script_path, e))?;
    Ok(Array2::from_shape_vec((frames, width), values).expect("one row per frame").into_pyarray(py))
}

/// A take's control script: `script` parsed for `model` (errors name `script_path` and
/// the line), or none.
fn take_script(py: Python<'_>, script: Option<&str>, script_path: &str, model: &CoreModel) -> PyResult<Script> {
    match script {
        Some(text) => py.detach(|| Script::parse(text, &model.network)).map_err(|e| file_err(script_path, e)),
        None => Ok(Script::default()),
    }
}

/// A take's steering from t = 0: `("heading", degrees)`, `("turn_rate", degrees per
/// second)` or `("path", points (n, 2), loop)`, or none.
fn steering(steer: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Action>> {
    let Some(steer) = steer else { return Ok(None) };
    let usage = || {
        invalid("invalid steer: expected (\"heading\", deg), (\"turn_rate\", deg/s) or (\"path\", points, loop)".into())
    };
    let kind: String = steer.get_item(0).and_then(|k| k.extract()).map_err(|_| usage())?;
    let value = steer.get_item(1).map_err(|_| usage())?;
    let number = || value.extract::<f64>().map_err(|_| usage());
    Ok(Some(match kind.as_str() {
        "heading" => Action::Heading { degrees: number()? },
        "turn_rate" => Action::TurnRate { degrees_per_second: number()? },
        "path" => {
            let looped = steer.get_item(2).and_then(|l| l.extract::<bool>()).map_err(|_| usage())?;
            Action::Path { points: path_points(&value)?, looped }
        }
        _ => return Err(usage()),
    }))
}

/// The player of a take: one character, `speed` and `steer` applied at t = 0, feet
/// planted if `foot_lock`.
fn take_player(
    model: &cpgmotion_core::Model,
    other: Option<&cpgmotion_core::Model>,
    seed: u64,
    speed: Option<f64>,
    steer: Option<&Action>,
    foot_lock: bool,
) -> Result<cpgmotion_core::Player, Error> {
    let mut p = cpgmotion_core::Player::new(model, other, 1, seed)?;
    p.set_foot_lock(foot_lock);
    if let Some(factor) = speed {
        p.apply(0, &Action::Speed { factor, ramp: 0.0 })?;
    }
    if let Some(action) = steer {
        p.apply(0, action)?;
    }
    Ok(p)
}

/// A take's error: only the script's events carry lines.
fn take_err(script_path: &str, e: Error) -> PyErr {
    match e {
        e @ Error::Parse { .. } => file_err(script_path, e),
        other => py_err(other),
    }
}

/// Text written to the file per call of `write_take`, bytes (about).
const TAKE_CHUNK_BYTES: usize = 1 << 20;

/// [`synth_take`] written as BVH into `out` (a text file object: its `write(str)` is
/// called with the header, then chunks of about a megabyte of frames) while it plays, so
/// memory does not grow with the take's length. The text is `synth_take(...).to_bvh()`,
/// byte for byte. Returns (frames written, joints of the skeleton).
#[pyfunction]
#[pyo3(
    signature = (out, model, duration = 10.0, fps = 60.0, script = None, script_path = "script.toml", blend_with = None, seed = None, speed = None, steer = None, foot_lock = false),
    text_signature = "(out, model, duration=10.0, fps=60.0, script=None, script_path='script.toml', blend_with=None, seed=0, speed=None, steer=None, foot_lock=False)"
)]
#[allow(clippy::too_many_arguments)]
fn write_take(
    py: Python<'_>,
    out: Py<PyAny>,
    model: &Model,
    duration: f64,
    fps: f64,
    script: Option<&str>,
    script_path: &str,
    blend_with: Option<PyRef<'_, Model>>,
    seed: Option<&Bound<'_, PyAny>>,
    speed: Option<f64>,
    steer: Option<&Bound<'_, PyAny>>,
    foot_lock: bool,
) -> PyResult<(usize, usize)> {
    let seed = seed_value(seed)?;
    let steer = steering(steer)?;
    let script = take_script(py, script, script_path, &model.inner)?;
    let other = blend_with.as_ref().map(|m| &m.inner);
    let skeleton = &model.inner.skeleton;
    let writer = BvhWriter::new(skeleton);
    // Frames per chunk: about TAKE_CHUNK_BYTES of text at 20 bytes a value.
    let chunk = (TAKE_CHUNK_BYTES / (20 * skeleton.n_channels().max(1))).max(1);
    let mut header = true;
    let mut failure: Option<PyErr> = None;
    let played = py.detach(|| {
        let frames = check_work(&model.inner, duration, fps)?;
        let mut p = take_player(&model.inner, other, seed, speed, steer.as_ref(), foot_lock)?;
        play_take(&mut p, &script, duration, fps, chunk, |recorder| {
            let mut text = String::with_capacity(TAKE_CHUNK_BYTES + (TAKE_CHUNK_BYTES >> 2));
            if std::mem::take(&mut header) {
                writer.header(frames, recorder.frame_time(), &mut text);
            }
            writer.frames(recorder.pending(), &mut text);
            recorder.clear();
            // Signals first: Python's handlers (Ctrl-C, SIGTERM) run here, between chunks.
            Python::attach(|py| py.check_signals().and_then(|_| out.call_method1(py, "write", (text,)).map(drop)))
                .map_err(|e| {
                    failure = Some(e);
                    Error::Invalid("the take could not be written".into())
                })
        })
    });
    if let Some(e) = failure {
        return Err(e);
    }
    let recorder = played.map_err(|e| take_err(script_path, e))?;
    Ok((recorder.frames(), skeleton.joints.len()))
}

/// The events of a control script (TOML text, named `path` in errors) for `model`, whose
/// network's controllers and groups its names must be: (time s, action name,
/// description, line) each, in time order.
#[pyfunction]
#[pyo3(signature = (text, model, path = "script.toml"))]
fn parse_script(text: &str, model: &Model, path: &str) -> PyResult<Vec<(f64, &'static str, String, usize)>> {
    let script = Script::parse(text, &model.inner.network).map_err(|e| file_err(path, e))?;
    Ok(script.events.iter().map(|e| (e.time, e.action.name(), describe(&e.action), e.line)).collect())
}

/// The points of a path file (CSV of x,z per line, optional header; `data` its text or
/// bytes, named `path` in errors), shape (n, 2), file units: the core's reader, its
/// errors `PATH:LINE: message` (FileFormatError).
#[pyfunction]
#[pyo3(signature = (data, path = "path.csv"))]
fn read_path_csv<'py>(py: Python<'py>, data: &Bound<'py, PyAny>, path: &str) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let bytes: Vec<u8> = match data.extract::<&str>() {
        Ok(text) => text.as_bytes().to_vec(),
        Err(_) => {
            data.extract::<Vec<u8>>().map_err(|_| invalid("invalid path file data: expected str or bytes".into()))?
        }
    };
    let points = py.detach(|| parse_path_csv(&bytes)).map_err(|e| file_err(path, e))?;
    let flat: Vec<f64> = points.iter().flatten().copied().collect();
    Ok(Array2::from_shape_vec((points.len(), 2), flat).expect("shape").into_pyarray(py))
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(read_path_csv, m)?)?;
    m.add_class::<Player>()?;
    m.add_function(wrap_pyfunction!(synth_take, m)?)?;
    m.add_function(wrap_pyfunction!(write_take, m)?)?;
    m.add_function(wrap_pyfunction!(take_outputs, m)?)?;
    m.add_function(wrap_pyfunction!(parse_script, m)?)?;
    Ok(())
}
