//! Fitting and models: `fit`, the `Model` class, and `FitProblem` (the per-channel
//! objectives other optimisers minimise).

use crate::mocap::{file_err, Motion};
use crate::{error, invalid, py_err};
use cpgmotion_core::{
    ErrorKind, FitOptions, Harmonics, ModelView, Observer, Problem, Projection, Role, FLEXION_ROLES, MAX_HARMONICS,
};
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;
use pyo3::types::{IntoPyDict, PyDict, PyTuple};
use std::time::Instant;

/// Times the fit and forwards progress to an optional Python callable(done, total).
struct Progress<'a> {
    start: Instant,
    callback: Option<&'a Py<PyAny>>,
    error: Option<PyErr>,
}

impl Observer for Progress<'_> {
    fn now(&mut self) -> Option<f64> {
        Some(self.start.elapsed().as_secs_f64())
    }

    fn progress(&mut self, done: usize, total: usize) {
        if let (Some(cb), None) = (self.callback, &self.error) {
            if let Err(e) = Python::attach(|py| cb.call1(py, (done, total))) {
                self.error = Some(e);
            }
        }
    }
}

/// A fitted model (see docs/model.md for its file).
#[pyclass(frozen, module = "cpgmotion._native")]
pub struct Model {
    pub inner: cpgmotion_core::Model,
}

fn matrix<'py>(py: Python<'py>, rows: usize, cols: usize, values: Vec<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_vec((rows, cols), values).expect("shape").into_pyarray(py)
}

#[pymethods]
impl Model {
    /// Parses a model file's text; `path` names it in errors (`PATH:LINE: message`).
    #[staticmethod]
    #[pyo3(signature = (text, path = "model.json"))]
    fn from_json(py: Python<'_>, text: &str, path: &str) -> PyResult<Model> {
        let inner = py.detach(|| cpgmotion_core::Model::from_json(text)).map_err(|e| file_err(path, e))?;
        Ok(Model { inner })
    }

    /// Reads the model file `path` (a regular file within the size limit, UTF-8 text);
    /// errors name the file (and line).
    #[staticmethod]
    fn load(py: Python<'_>, path: &str) -> PyResult<Model> {
        let bytes = crate::mocap::read_file(path)?;
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            error(
                ErrorKind::File,
                format!("{path}: not a cpgmotion model: not UTF-8 text (invalid byte at offset {at})"),
            )
        })?;
        Model::from_json(py, &text, path)
    }

    /// The model file's text (JSON, current schema version).
    fn to_json(&self, py: Python<'_>) -> String {
        py.detach(|| self.inner.to_json())
    }

    /// The fit report as JSON text.
    fn report_json(&self) -> String {
        cpgmotion_core::report_json(&self.inner.report)
    }

    /// A copy whose source file name is `file`.
    fn with_source_file(&self, file: &str) -> Model {
        let mut inner = self.inner.clone();
        inner.source.file = file.to_string();
        Model { inner }
    }

    /// Name of the clip the model was fitted to (as given by the front).
    #[getter]
    fn source_file(&self) -> String {
        self.inner.source.file.clone()
    }

    /// Channel names: `JOINT.rx|ry|rz` for each joint, then `root.height`, `root.sway`,
    /// `root.forward_speed`, `root.heading_rate`.
    #[getter]
    fn channel_names(&self) -> Vec<String> {
        self.inner.channels.iter().map(|c| c.name.clone()).collect()
    }

    /// Report unit of each channel: `deg`, `length`, `length/s` or `deg/s`.
    #[getter]
    fn units(&self) -> Vec<&'static str> {
        self.inner.channels.iter().map(|c| c.unit.report_name()).collect()
    }

    /// Factor from each channel's model units (rad, rad/s, file lengths) to report units.
    #[getter]
    fn unit_factors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.channels.iter().map(|c| c.unit.to_report()).collect())
    }

    /// Driving controller of each channel.
    #[getter]
    fn drivers(&self) -> Vec<String> {
        self.inner
            .channels
            .iter()
            .map(|c| self.inner.network.controllers[c.conversion.controller].name.clone())
            .collect()
    }

    /// Modes of each channel's conversion.
    #[getter]
    fn harmonics(&self) -> Vec<usize> {
        self.inner.channels.iter().map(|c| c.conversion.harmonics()).collect()
    }

    /// Controller names, in state order.
    #[getter]
    fn controller_names(&self) -> Vec<String> {
        self.inner.network.controllers.iter().map(|c| c.name.clone()).collect()
    }

    /// The fitted tonic inputs (c1, c2) of each controller.
    #[getter]
    fn tonics(&self) -> Vec<(f64, f64)> {
        self.inner.network.controllers.iter().map(|c| (c.tonic[0], c.tonic[1])).collect()
    }

    /// The clip's period, s.
    #[getter]
    fn period(&self) -> f64 {
        self.inner.period
    }

    /// The calibrated network's period, s.
    #[getter]
    fn network_period(&self) -> f64 {
        self.inner.network_period
    }

    /// The calibrated stiffness, 1/s^2.
    #[getter]
    fn stiffness(&self) -> f64 {
        self.inner.report.stiffness
    }

    /// The clip's mean cycle of every channel, shape (P, channels), model units.
    #[getter]
    fn mean_cycles<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let (p, c) = (self.inner.phase_samples(), self.inner.channels.len());
        let values = (0..p).flat_map(|s| self.inner.channels.iter().map(move |ch| ch.mean_cycle[s])).collect();
        matrix(py, p, c, values)
    }

    /// The clip's cycle-to-cycle variability of every channel, shape (channels,).
    #[getter]
    fn variability<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.channels.iter().map(|c| c.variability).collect())
    }

    /// The model's output over its steady cycle, shape (P, channels), model units.
    fn cycle_outputs<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let (p, c) = (self.inner.phase_samples(), self.inner.channels.len());
        matrix(py, p, c, self.inner.cycle_outputs())
    }

    /// Controller angles over the steady cycle, shape (P, controllers), rad.
    #[getter]
    fn cycle_theta<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let n = self.inner.network.controllers.len();
        matrix(py, self.inner.phase_samples(), n, self.inner.cycle_theta.clone())
    }

    /// Role name -> joint name.
    #[getter]
    fn roles(&self) -> Vec<(String, String)> {
        self.inner
            .roles
            .named(&self.inner.skeleton)
            .into_iter()
            .map(|(r, j)| (r.name().to_string(), j.to_string()))
            .collect()
    }

    /// Index of the channel of the joint with `role` that moves most (its hinge axis),
    /// or None if no joint has the role.
    fn role_channel(&self, role: &str) -> PyResult<Option<usize>> {
        let role: Role = role.parse().map_err(py_err)?;
        Ok(self.inner.role_channel(role))
    }

    /// What the fronts show of the model, the core's view (the browser's
    /// `model.view()`): roles {role: joint}, controllers [{name, tonic: (c1, c2)}],
    /// channels [{name, unit, factor}] (factor: model units to the report unit),
    /// main_channels {role: channel index} (the channel the fit report names for the
    /// role), flexion_roles [role] (the roles the fronts list, found or not).
    fn view<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let view = ModelView::of(&self.inner);
        let out = PyDict::new(py);
        out.set_item("roles", view.roles.into_py_dict(py)?)?;
        let controllers = view
            .controllers
            .into_iter()
            .map(|c| {
                let d = PyDict::new(py);
                d.set_item("name", c.name)?;
                d.set_item("tonic", (c.tonic[0], c.tonic[1]))?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        out.set_item("controllers", controllers)?;
        let channels = view
            .channels
            .into_iter()
            .map(|c| {
                let d = PyDict::new(py);
                d.set_item("name", c.name)?;
                d.set_item("unit", c.unit)?;
                d.set_item("factor", c.factor)?;
                Ok(d)
            })
            .collect::<PyResult<Vec<_>>>()?;
        out.set_item("channels", channels)?;
        out.set_item("main_channels", view.main_channels.into_py_dict(py)?)?;
        out.set_item("flexion_roles", view.flexion_roles)?;
        out.set_item("clip_speed", view.clip_speed)?;
        Ok(out)
    }

    fn __repr__(&self) -> String {
        format!(
            "Model({} channels, {} controllers, period {:.4} s, harmonics {})",
            self.inner.channels.len(),
            self.inner.network.controllers.len(),
            self.inner.period,
            self.inner.report.harmonics
        )
    }
}

/// Fits a model to `motion` by variable projection. `harmonics` is `auto` or 1..8;
/// `paper` fits the paper's seven hinge joints with two modes; `roles` is the text of a
/// roles TOML file (named `roles_path` in errors); `progress(done, total)` is called
/// after each channel.
#[pyfunction]
#[pyo3(signature = (motion, harmonics = "auto", paper = false, roles = None, roles_path = "roles.toml", progress = None))]
fn fit_motion(
    py: Python<'_>,
    motion: &Motion,
    harmonics: &str,
    paper: bool,
    roles: Option<&str>,
    roles_path: &str,
    progress: Option<Py<PyAny>>,
) -> PyResult<Model> {
    let options = FitOptions { harmonics: Harmonics::parse(harmonics).map_err(py_err)?, paper, ..Default::default() };
    let role_map = motion.role_map(roles, roles_path)?;
    let mut observer = Progress { start: Instant::now(), callback: progress.as_ref(), error: None };
    let result = py.detach(|| cpgmotion_core::fit(&motion.inner, role_map, &options, &mut observer));
    if let Some(e) = observer.error {
        return Err(e);
    }
    Ok(Model { inner: result.map_err(py_err)? })
}

/// The per-channel objectives of a clip, for other optimisers: the analysis and the
/// calibrated network are done once; each channel's conversion is then a vector
/// `(phi_1..phi_N, a_0..a_N)` whose mean squared error against the mean cycle
/// `objective` gives, many vectors per call.
#[pyclass(frozen, module = "cpgmotion._native")]
pub struct FitProblem {
    motion: cpgmotion_core::Motion,
    problem: Problem,
    setup_time: f64,
}

#[pymethods]
impl FitProblem {
    #[new]
    #[pyo3(signature = (motion, roles = None, roles_path = "roles.toml"))]
    fn new(py: Python<'_>, motion: &Motion, roles: Option<&str>, roles_path: &str) -> PyResult<Self> {
        let role_map = motion.role_map(roles, roles_path)?;
        let network = FitOptions::default().network;
        let start = Instant::now();
        let problem = py.detach(|| Problem::new(&motion.inner, role_map, &network)).map_err(py_err)?;
        Ok(FitProblem { motion: motion.inner.clone(), problem, setup_time: start.elapsed().as_secs_f64() })
    }

    /// Channel names.
    #[getter]
    fn channel_names(&self) -> Vec<String> {
        self.problem.targets.iter().map(|t| t.name.clone()).collect()
    }

    /// Index of the channel of the joint with `role` that moves most, or None.
    fn role_channel(&self, role: &str) -> PyResult<Option<usize>> {
        let role: Role = role.parse().map_err(py_err)?;
        Ok(self.problem.roles.get(role).map(|j| self.problem.main_channel(j)))
    }

    /// Mean cycle of channel `c`, shape (P,), model units.
    fn target<'py>(&self, py: Python<'py>, c: usize) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(PyArray1::from_vec(py, self.problem.target(c).map_err(py_err)?.cycle.clone()))
    }

    /// Factor from channel `c`'s units to report units (degrees for angles).
    fn unit_factor(&self, c: usize) -> PyResult<f64> {
        Ok(self.problem.target(c).map_err(py_err)?.unit.to_report())
    }

    /// How `fit` would fit each channel: its number of modes (for `auto`, the number
    /// variable projection chooses), or None to hold its mean.
    #[pyo3(signature = (harmonics = "auto", paper = false))]
    fn plan(&self, py: Python<'_>, harmonics: &str, paper: bool) -> PyResult<Vec<Option<usize>>> {
        let options =
            FitOptions { harmonics: Harmonics::parse(harmonics).map_err(py_err)?, paper, ..Default::default() };
        let samples = self.problem.targets.first().map_or(0, |t| t.cycle.len());
        Ok(py.detach(|| {
            let mut projection = Projection::new(samples);
            self.problem
                .plan(&options)
                .into_iter()
                .enumerate()
                .map(|(c, plan)| match plan {
                    Some(Harmonics::Fixed(n)) => Some(n),
                    Some(Harmonics::Auto) => {
                        Some(self.problem.fit_channel(c, Harmonics::Auto, &mut projection).phases.len())
                    }
                    None => None,
                })
                .collect()
        }))
    }

    /// Mean squared error of each row of `params`, shape (S, 2N + 1): phases
    /// phi_1..phi_N (rad) then coefficients a_0..a_N; returns shape (S,).
    fn objective<'py>(
        &self,
        py: Python<'py>,
        c: usize,
        params: PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        self.problem.target(c).map_err(py_err)?;
        let a = params.as_array();
        let width = a.ncols();
        if width % 2 == 0 || width > 2 * MAX_HARMONICS + 1 {
            return Err(invalid(format!("params has {width} columns; expected 2 N + 1 for N from 0 to 8")));
        }
        let n = width / 2;
        let rows: Vec<Vec<f64>> = a.rows().into_iter().map(|r| r.to_vec()).collect();
        let costs = py.detach(|| {
            rows.iter()
                .map(|r| {
                    if r.iter().all(|v| v.is_finite()) {
                        self.problem.objective(c, &r[..n], &r[n..])
                    } else {
                        f64::INFINITY
                    }
                })
                .collect::<Vec<f64>>()
        });
        Ok(PyArray1::from_vec(py, costs))
    }

    /// Variable projection's fit of channel `c` with `harmonics` modes (`auto` or 1..8):
    /// (phases, coefficients, rms error in model units).
    fn fit_vp(&self, py: Python<'_>, c: usize, harmonics: &str) -> PyResult<(Vec<f64>, Vec<f64>, f64)> {
        let samples = self.problem.target(c).map_err(py_err)?.cycle.len();
        let h = Harmonics::parse(harmonics).map_err(py_err)?;
        let f = py.detach(|| self.problem.fit_channel(c, h, &mut Projection::new(samples)));
        Ok((f.phases, f.coefficients, f.rms_error))
    }

    /// RMS error of the best Fourier series of `n` harmonics of channel `c`, model units.
    fn fourier_rms(&self, c: usize, n: usize) -> PyResult<f64> {
        let t = self.problem.target(c).map_err(py_err)?;
        Ok(cpgmotion_core::fourier_rms_error(&t.cycle, n.min(t.cycle.len() / 2 - 1)))
    }

    /// The model of one conversion per channel, `conversions[c] = (phases,
    /// coefficients)`, fitted by `method` in `times[c]` seconds.
    fn assemble(
        &self,
        conversions: Vec<(Vec<f64>, Vec<f64>)>,
        method: &str,
        harmonics: &str,
        times: Vec<Option<f64>>,
        fit_time: Option<f64>,
    ) -> PyResult<Model> {
        let n = self.problem.targets.len();
        if conversions.len() != n || times.len() != n {
            return Err(invalid(format!(
                "{} conversions and {} times for {n} channels",
                conversions.len(),
                times.len()
            )));
        }
        let fits = conversions
            .iter()
            .enumerate()
            .map(|(c, (phases, coefficients))| self.problem.channel_fit(c, phases, coefficients))
            .collect::<cpgmotion_core::Result<Vec<_>>>()
            .map_err(py_err)?;
        let total = fit_time.map(|t| t + self.setup_time);
        let report = self.problem.report(&fits, &times, method, harmonics, Some(self.setup_time), total);
        let inner = self.problem.model(&self.motion, &fits, report).map_err(py_err)?;
        Ok(Model { inner })
    }
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Model>()?;
    m.add_class::<FitProblem>()?;
    m.add_function(wrap_pyfunction!(fit_motion, m)?)?;
    m.add("FLEXION_ROLES", PyTuple::new(m.py(), FLEXION_ROLES.map(|r| r.name()))?)?;
    Ok(())
}
