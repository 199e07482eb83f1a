//! PyO3 bindings of cpgmotion-core: thin wrappers, numpy in and out, one exception
//! hierarchy (`CpgmotionError` and a subclass per kind of error). Every check lives in
//! the core; this layer only converts.

use cpgmotion_core::ErrorKind;
use cpgmotion_core::{
    Control, Controller, ControllerState, Coupling, Error, NetworkParams, ParameterChange, DEFAULT_DAMPING_RATIO,
    DEFAULT_DT, DEFAULT_STIFFNESS, HUMANOID_CONTROLLERS,
};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

mod fit;
mod gltf;
mod mocap;
mod player;

create_exception!(
    cpgmotion._native,
    CpgmotionError,
    PyValueError,
    "Every error of cpgmotion: one line naming the parameter, or the file (and line). A subclass says its kind."
);
create_exception!(
    cpgmotion._native,
    FileFormatError,
    CpgmotionError,
    "A file's content is malformed or invalid: 'FILE:LINE: problem', or 'FILE: problem' where no line applies."
);
create_exception!(
    cpgmotion._native,
    InvalidInputError,
    CpgmotionError,
    "An invalid parameter, control or argument: the message names it and what was expected."
);
create_exception!(
    cpgmotion._native,
    NotCyclicError,
    CpgmotionError,
    "The clip has no usable cycle (too short, or not periodic): the message gives the reason."
);

/// `CpgmotionIOError`: a file could not be read (or written), 'FILE: reason'; both a
/// `CpgmotionError` and an `OSError`, made by `type()` since `create_exception!` takes
/// one base.
fn io_error_type(py: Python<'_>) -> PyResult<Bound<'_, PyType>> {
    static TYPE: PyOnceLock<Py<PyType>> = PyOnceLock::new();
    let ty = TYPE.get_or_try_init(py, || -> PyResult<Py<PyType>> {
        let namespace = PyDict::new(py);
        namespace.set_item("__module__", "cpgmotion._native")?;
        namespace.set_item(
            "__doc__",
            "A file could not be read or written: 'FILE: reason'. Also an OSError (errno and filename unset).",
        )?;
        let bases = (py.get_type::<CpgmotionError>(), py.get_type::<PyOSError>());
        Ok(py.get_type::<PyType>().call1(("CpgmotionIOError", bases, namespace))?.cast_into::<PyType>()?.unbind())
    })?;
    Ok(ty.bind(py).clone())
}

/// The one mapping from the core's kinds of error to the exception classes.
pub(crate) fn error(kind: ErrorKind, message: String) -> PyErr {
    match kind {
        ErrorKind::File => FileFormatError::new_err(message),
        ErrorKind::Invalid => InvalidInputError::new_err(message),
        ErrorKind::NotCyclic => NotCyclicError::new_err(message),
        ErrorKind::Io => Python::attach(|py| match io_error_type(py) {
            Ok(ty) => PyErr::from_type(ty, message),
            Err(e) => e,
        }),
    }
}

/// A core error as its exception, message unchanged.
pub(crate) fn py_err(e: Error) -> PyErr {
    error(e.kind(), e.to_string())
}

/// An invalid argument the binding itself refuses (a Python type, a buffer's shape).
pub(crate) fn invalid(msg: String) -> PyErr {
    error(ErrorKind::Invalid, msg)
}

/// Largest number of steps one call may take (keeps a call interruptible in practice).
const MAX_STEPS_PER_CALL: u64 = 100_000_000;

const STATE_VARIABLES: [&str; 6] = ["x1", "x2", "a1", "a2", "theta", "dtheta"];
const CONTROLLER_KEYS: [&str; 11] = [
    "name",
    "stiffness",
    "damping",
    "tonic1",
    "tonic2",
    "tau_x",
    "tau_a",
    "beta",
    "mutual_inhibition",
    "feedback_gain",
    "start_bias",
];

/// Sets parameter `key` (a CONTROLLER_KEYS entry other than name) of a controller.
fn set_parameter(c: &mut Controller, key: &str, value: f64) -> PyResult<()> {
    match key {
        "stiffness" => c.stiffness = value,
        "damping" => c.damping = value,
        "tonic1" => c.tonic[0] = value,
        "tonic2" => c.tonic[1] = value,
        "tau_x" => c.oscillator.tau_x = value,
        "tau_a" => c.oscillator.tau_a = value,
        "beta" => c.oscillator.beta = value,
        "mutual_inhibition" => c.oscillator.mutual_inhibition = value,
        "feedback_gain" => c.oscillator.feedback_gain = value,
        "start_bias" => c.start_bias = value,
        other => {
            return Err(invalid(format!(
                "unknown controller parameter '{other}' (expected one of {})",
                CONTROLLER_KEYS[1..].join(", ")
            )))
        }
    }
    Ok(())
}

fn controller_from_dict(d: &Bound<'_, PyDict>) -> PyResult<Controller> {
    let name: String = d
        .get_item("name")?
        .ok_or_else(|| invalid("a controller needs a 'name'".into()))?
        .extract()
        .map_err(|_| invalid("controller 'name' must be a string".into()))?;
    let stiffness: f64 = d
        .get_item("stiffness")?
        .ok_or_else(|| invalid(format!("controller {name} needs a 'stiffness'")))?
        .extract()
        .map_err(|_| invalid(format!("stiffness of controller {name} must be a number")))?;
    let mut c = Controller::with_defaults(&name, stiffness);
    for (k, v) in d.iter() {
        let key: String = k.extract().map_err(|_| invalid(format!("controller {name}: keys must be strings")))?;
        if key == "name" {
            continue;
        }
        let value: f64 = v.extract().map_err(|_| invalid(format!("{key} of controller {name} must be a number")))?;
        set_parameter(&mut c, &key, value)?;
    }
    Ok(c)
}

fn controller_to_dict<'py>(py: Python<'py>, c: &Controller) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", &c.name)?;
    let o = &c.oscillator;
    for (k, v) in [
        ("stiffness", c.stiffness),
        ("damping", c.damping),
        ("tonic1", c.tonic[0]),
        ("tonic2", c.tonic[1]),
        ("tau_x", o.tau_x),
        ("tau_a", o.tau_a),
        ("beta", o.beta),
        ("mutual_inhibition", o.mutual_inhibition),
        ("feedback_gain", o.feedback_gain),
        ("start_bias", c.start_bias),
    ] {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// Indices addressed by a controller name, `'*'` meaning all.
fn targets(params: &NetworkParams, controller: &str) -> PyResult<Vec<usize>> {
    if controller == "*" {
        Ok((0..params.controllers.len()).collect())
    } else {
        Ok(vec![params.index_of(controller).map_err(py_err)?])
    }
}

fn parse_control(name: &str) -> PyResult<Control> {
    Control::parse(name).map_err(py_err)
}

fn states_from_array(params: &NetworkParams, a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<ControllerState>> {
    let v = a.as_array();
    let n = params.controllers.len();
    if v.shape() != [n, 6] {
        return Err(invalid(format!("state must have shape ({n}, 6), got {:?}", v.shape())));
    }
    Ok((0..n)
        .map(|i| ControllerState {
            x1: v[[i, 0]],
            x2: v[[i, 1]],
            a1: v[[i, 2]],
            a2: v[[i, 3]],
            theta: v[[i, 4]],
            dtheta: v[[i, 5]],
        })
        .collect())
}

fn state_row(s: &ControllerState) -> [f64; 6] {
    [s.x1, s.x2, s.a1, s.a2, s.theta, s.dtheta]
}

fn states_to_array<'py>(py: Python<'py>, states: &[ControllerState]) -> Bound<'py, PyArray2<f64>> {
    let flat: Vec<f64> = states.iter().flat_map(state_row).collect();
    Array2::from_shape_vec((states.len(), 6), flat).expect("shape matches").into_pyarray(py)
}

fn check_steps(n: u64) -> PyResult<()> {
    if n > MAX_STEPS_PER_CALL {
        return Err(invalid(format!("steps: {n} (must be at most {MAX_STEPS_PER_CALL} per call)")));
    }
    Ok(())
}

/// Parameters of a network: controllers, coupling graph and fixed step.
#[pyclass(frozen, module = "cpgmotion._native")]
#[derive(Clone)]
struct NetworkSpec {
    params: NetworkParams,
}

impl NetworkSpec {
    fn checked(params: NetworkParams) -> PyResult<Self> {
        params.validate().map_err(py_err)?;
        Ok(NetworkSpec { params })
    }
}

#[pymethods]
impl NetworkSpec {
    #[new]
    #[pyo3(signature = (controllers, couplings = Vec::new(), dt = DEFAULT_DT))]
    fn new(controllers: Vec<Bound<'_, PyDict>>, couplings: Vec<Bound<'_, PyAny>>, dt: f64) -> PyResult<Self> {
        let controllers = controllers.iter().map(controller_from_dict).collect::<PyResult<Vec<_>>>()?;
        let mut params = NetworkParams { controllers, couplings: Vec::new(), dt };
        for edge in couplings {
            // (from, to, weight), with optionally angle_weight and then damping_weight
            let (from, to, weight, angle_weight, damping_weight) = if let Ok((f, t, w)) = edge.extract() {
                (f, t, w, 0.0, 0.0)
            } else if let Ok((f, t, w, g)) = edge.extract::<(String, String, f64, f64)>() {
                (f, t, w, g, 0.0)
            } else {
                edge.extract::<(String, String, f64, f64, f64)>().map_err(|_| {
                    invalid(
                        "a coupling is (from, to, weight), (from, to, weight, angle_weight) or (from, to, weight, \
                         angle_weight, damping_weight)"
                            .to_string(),
                    )
                })?
            };
            let from = params.index_of(&from).map_err(py_err)?;
            let to = params.index_of(&to).map_err(py_err)?;
            params.couplings.push(Coupling { from, to, weight, angle_weight, damping_weight });
        }
        Self::checked(params)
    }

    #[staticmethod]
    #[pyo3(signature = (stiffness = DEFAULT_STIFFNESS, dt = DEFAULT_DT))]
    fn humanoid(stiffness: f64, dt: f64) -> PyResult<Self> {
        Self::checked(NetworkParams { dt, ..NetworkParams::humanoid(stiffness) })
    }

    #[staticmethod]
    #[pyo3(signature = (name = "joint", stiffness = DEFAULT_STIFFNESS, dt = DEFAULT_DT))]
    fn single(name: &str, stiffness: f64, dt: f64) -> PyResult<Self> {
        Self::checked(NetworkParams { dt, ..NetworkParams::single(name, stiffness) })
    }

    #[getter]
    fn controller_names(&self) -> Vec<String> {
        self.params.controllers.iter().map(|c| c.name.clone()).collect()
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.params.dt
    }

    #[getter]
    fn couplings(&self) -> Vec<(String, String, f64, f64, f64)> {
        let name = |i: usize| self.params.controllers[i].name.clone();
        let edge = |c: &Coupling| (name(c.from), name(c.to), c.weight, c.angle_weight, c.damping_weight);
        self.params.couplings.iter().map(edge).collect()
    }

    fn controllers<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyDict>>> {
        self.params.controllers.iter().map(|c| controller_to_dict(py, c)).collect()
    }

    fn with_parameter(&self, controller: &str, parameter: &str, value: f64) -> PyResult<Self> {
        let mut params = self.params.clone();
        for i in targets(&params, controller)? {
            set_parameter(&mut params.controllers[i], parameter, value)?;
        }
        Self::checked(params)
    }

    fn with_dt(&self, dt: f64) -> PyResult<Self> {
        Self::checked(NetworkParams { dt, ..self.params.clone() })
    }

    fn start_state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        states_to_array(py, &self.params.start_state())
    }

    fn __repr__(&self) -> String {
        format!("NetworkSpec(controllers={:?}, dt={})", self.controller_names(), self.params.dt)
    }
}

#[pyfunction]
#[pyo3(signature = (spec, duration, schedule = Vec::new(), initial = None))]
fn simulate<'py>(
    py: Python<'py>,
    spec: &NetworkSpec,
    duration: f64,
    schedule: Vec<(f64, String, String, f64)>,
    initial: Option<PyReadonlyArray2<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let params = &spec.params;
    let mut changes = Vec::with_capacity(schedule.len());
    for (time, controller, parameter, value) in &schedule {
        let control = parse_control(parameter)?;
        let controller = if controller == "*" { None } else { Some(params.index_of(controller).map_err(py_err)?) };
        changes.push(ParameterChange { time: *time, controller, control, value: *value });
    }
    let initial = initial.map(|a| states_from_array(params, &a)).transpose()?;
    let trace =
        py.detach(|| cpgmotion_core::simulate(params, initial.as_deref(), duration, &changes)).map_err(py_err)?;
    let out = PyDict::new(py);
    let (rows, cols) = (trace.n_samples(), trace.n_controllers);
    out.set_item("time", PyArray1::from_vec(py, trace.time))?;
    for (key, values) in [
        ("theta", trace.theta),
        ("dtheta", trace.dtheta),
        ("y", trace.y),
        ("x1", trace.x1),
        ("x2", trace.x2),
        ("a1", trace.a1),
        ("a2", trace.a2),
    ] {
        out.set_item(key, Array2::from_shape_vec((rows, cols), values).expect("trace shape").into_pyarray(py))?;
    }
    Ok(out)
}

/// A 1-D signal (any stride) as a vector of finite values.
fn signal(a: &PyReadonlyArray1<'_, f64>, what: &str) -> PyResult<Vec<f64>> {
    let s: Vec<f64> = a.as_array().iter().copied().collect();
    if let Some(i) = s.iter().position(|v| !v.is_finite()) {
        return Err(invalid(format!("{what} has a non-finite value at index {i}")));
    }
    Ok(s)
}

#[pyfunction]
fn measure_oscillation(s: PyReadonlyArray1<'_, f64>, dt: f64) -> PyResult<Option<(f64, f64, f64, usize)>> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(invalid(format!("invalid dt: {dt} (must be finite and > 0)")));
    }
    Ok(cpgmotion_core::measure(&signal(&s, "signal")?, dt).map(|o| (o.frequency, o.amplitude, o.mean, o.cycles)))
}

#[pyfunction]
fn phase_lag(reference: PyReadonlyArray1<'_, f64>, other: PyReadonlyArray1<'_, f64>, dt: f64) -> PyResult<Option<f64>> {
    if !(dt.is_finite() && dt > 0.0) {
        return Err(invalid(format!("invalid dt: {dt} (must be finite and > 0)")));
    }
    Ok(cpgmotion_core::phase_lag(&signal(&reference, "reference")?, &signal(&other, "other")?, dt))
}

/// One character's network, stepped in real time.
#[pyclass(module = "cpgmotion._native")]
struct Network {
    inner: cpgmotion_core::Network,
}

#[pymethods]
impl Network {
    #[new]
    fn new(spec: &NetworkSpec) -> PyResult<Self> {
        Ok(Network { inner: cpgmotion_core::Network::new(&spec.params).map_err(py_err)? })
    }

    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    #[getter]
    fn steps(&self) -> u64 {
        self.inner.steps()
    }

    #[getter]
    fn controller_names(&self) -> Vec<String> {
        self.inner.params().controllers.iter().map(|c| c.name.clone()).collect()
    }

    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        check_steps(n)?;
        py.detach(|| self.inner.step(n));
        Ok(())
    }

    fn advance(&mut self, py: Python<'_>, frame_time: f64) -> PyResult<u64> {
        py.detach(|| self.inner.advance(frame_time)).map_err(py_err)
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let states = (0..self.inner.n_controllers()).map(|i| self.inner.state(i)).collect::<Result<Vec<_>, _>>();
        Ok(states_to_array(py, &states.map_err(py_err)?))
    }

    fn set_state(&mut self, state: PyReadonlyArray2<'_, f64>) -> PyResult<()> {
        let states = states_from_array(self.inner.params(), &state)?;
        self.inner.set_states(&states).map_err(py_err)
    }

    fn control(&self, controller: &str, control: &str) -> PyResult<f64> {
        let i = self.inner.params().index_of(controller).map_err(py_err)?;
        self.inner.control(i, parse_control(control)?).map_err(py_err)
    }

    fn set_control(&mut self, controller: &str, control: &str, value: f64) -> PyResult<()> {
        let control = parse_control(control)?;
        for i in targets(self.inner.params(), controller)? {
            self.inner.set_control(i, control, value).map_err(py_err)?;
        }
        Ok(())
    }
}

/// Many independent characters of one network, stepped together.
#[pyclass(module = "cpgmotion._native")]
struct NetworkBatch {
    inner: cpgmotion_core::NetworkBatch,
}

#[pymethods]
impl NetworkBatch {
    #[new]
    fn new(spec: &NetworkSpec, n_characters: usize) -> PyResult<Self> {
        Ok(NetworkBatch { inner: cpgmotion_core::NetworkBatch::new(&spec.params, n_characters).map_err(py_err)? })
    }

    #[getter]
    fn n_characters(&self) -> usize {
        self.inner.n_characters()
    }

    #[getter]
    fn time(&self) -> f64 {
        self.inner.time()
    }

    #[pyo3(signature = (n = 1))]
    fn step(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        check_steps(n)?;
        py.detach(|| self.inner.step(n));
        Ok(())
    }

    fn advance(&mut self, py: Python<'_>, frame_time: f64) -> PyResult<u64> {
        py.detach(|| self.inner.advance(frame_time)).map_err(py_err)
    }

    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<f64>>> {
        let (chars, ctrls) = (self.inner.n_characters(), self.inner.n_controllers());
        let mut flat = Vec::with_capacity(chars * ctrls * 6);
        for ch in 0..chars {
            for i in 0..ctrls {
                flat.extend(state_row(&self.inner.state(ch, i).map_err(py_err)?));
            }
        }
        Ok(Array3::from_shape_vec((chars, ctrls, 6), flat).expect("shape matches").into_pyarray(py))
    }

    fn theta<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        let (chars, ctrls) = (self.inner.n_characters(), self.inner.n_controllers());
        let mut flat = Vec::with_capacity(chars * ctrls);
        for ch in 0..chars {
            for i in 0..ctrls {
                flat.push(self.inner.state(ch, i).map_err(py_err)?.theta);
            }
        }
        Ok(Array2::from_shape_vec((chars, ctrls), flat).expect("shape matches").into_pyarray(py))
    }

    fn set_control(&mut self, character: usize, controller: &str, control: &str, value: f64) -> PyResult<()> {
        let control = parse_control(control)?;
        for i in targets(self.inner.params(), controller)? {
            self.inner.set_control(character, i, control, value).map_err(py_err)?;
        }
        Ok(())
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("CpgmotionError", py.get_type::<CpgmotionError>())?;
    m.add("FileFormatError", py.get_type::<FileFormatError>())?;
    m.add("InvalidInputError", py.get_type::<InvalidInputError>())?;
    m.add("NotCyclicError", py.get_type::<NotCyclicError>())?;
    m.add("CpgmotionIOError", io_error_type(py)?)?;
    m.add("DEFAULT_DT", DEFAULT_DT)?;
    m.add("DEFAULT_STIFFNESS", DEFAULT_STIFFNESS)?;
    m.add("DEFAULT_DAMPING_RATIO", DEFAULT_DAMPING_RATIO)?;
    m.add("HUMANOID_CONTROLLERS", PyTuple::new(py, HUMANOID_CONTROLLERS)?)?;
    m.add("STATE_VARIABLES", PyTuple::new(py, STATE_VARIABLES)?)?;
    m.add("CONTROLLER_KEYS", PyTuple::new(py, CONTROLLER_KEYS)?)?;
    m.add("CONTROLS", PyTuple::new(py, Control::ALL.map(|c| c.name()))?)?;
    m.add_class::<NetworkSpec>()?;
    m.add_class::<Network>()?;
    m.add_class::<NetworkBatch>()?;
    m.add_function(wrap_pyfunction!(simulate, m)?)?;
    m.add_function(wrap_pyfunction!(measure_oscillation, m)?)?;
    m.add_function(wrap_pyfunction!(phase_lag, m)?)?;
    m.add_class::<mocap::Motion>()?;
    m.add_function(wrap_pyfunction!(mocap::read_bvh, m)?)?;
    m.add_function(wrap_pyfunction!(mocap::read_asf_amc, m)?)?;
    m.add_function(wrap_pyfunction!(mocap::synthetic_walk, m)?)?;
    m.add_function(wrap_pyfunction!(mocap::parse_length_unit, m)?)?;
    fit::register(m)?;
    gltf::register(m)?;
    player::register(m)?;
    Ok(())
}
