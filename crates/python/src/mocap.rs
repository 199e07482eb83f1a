//! Motion capture: the `Motion` class and the BVH and ASF/AMC readers.

use crate::{error, invalid};
use cpgmotion_core::{Error, ErrorKind, RoleMap, MAX_FILE_BYTES};
use numpy::ndarray::{Array2, Array3};
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::fs::File;
use std::io::Read;

/// Fails unless `meta` is a regular file of at most [`MAX_FILE_BYTES`].
fn check_regular(path: &str, meta: &std::fs::Metadata) -> PyResult<()> {
    if !meta.is_file() {
        let kind = if meta.is_dir() { "is a directory" } else { "not a regular file (a device, FIFO or socket)" };
        return Err(error(ErrorKind::Io, format!("{path}: {kind}: only regular files are read")));
    }
    if meta.len() > MAX_FILE_BYTES {
        return Err(error(
            ErrorKind::Io,
            format!(
                "{path}: {} bytes is larger than the limit of {MAX_FILE_BYTES} bytes ({} MiB)",
                meta.len(),
                MAX_FILE_BYTES >> 20
            ),
        ));
    }
    Ok(())
}

/// Opens `path` for reading if it is a regular file (symlinks followed) within
/// [`MAX_FILE_BYTES`]; errors name the file. The path is examined before it is opened,
/// so a FIFO or a device is refused without blocking or reading, and the open file again.
pub fn open_file(path: &str) -> PyResult<File> {
    let io = |e: std::io::Error| error(ErrorKind::Io, format!("{path}: {e}"));
    check_regular(path, &std::fs::metadata(path).map_err(io)?)?;
    let file = File::open(path).map_err(io)?;
    check_regular(path, &file.metadata().map_err(io)?)?;
    Ok(file)
}

/// Reads a whole regular file of at most [`MAX_FILE_BYTES`] (also if it grows while it
/// is read); errors name the file.
pub fn read_file(path: &str) -> PyResult<Vec<u8>> {
    let io = |e: std::io::Error| error(ErrorKind::Io, format!("{path}: {e}"));
    let file = open_file(path)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1).read_to_end(&mut bytes).map_err(io)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(error(
            ErrorKind::Io,
            format!("{path}: grew beyond the limit of {MAX_FILE_BYTES} bytes while read"),
        ));
    }
    Ok(bytes)
}

/// A core error about a file's content, as `FILE:LINE: message` (its kind unchanged).
pub fn file_err(path: &str, e: Error) -> PyErr {
    error(e.kind(), cpgmotion_core::file_error(path, &e))
}

/// A captured motion: skeleton and channel values (file units, degrees).
#[pyclass(frozen, module = "cpgmotion._native")]
pub struct Motion {
    pub inner: cpgmotion_core::Motion,
    /// The file read, which the analysis's errors name.
    pub path: Option<String>,
}

impl Motion {
    /// A motion not read from a file.
    pub fn new(inner: cpgmotion_core::Motion) -> Motion {
        Motion { inner, path: None }
    }

    /// A core error about the motion, naming its file if it has one.
    fn err(&self, e: Error) -> PyErr {
        match &self.path {
            Some(path) => error(e.kind(), format!("{path}: {e}")),
            None => crate::py_err(e),
        }
    }

    /// The roles found, with the TOML `overrides` (file `overrides_path`) applied.
    pub fn role_map(&self, overrides: Option<&str>, overrides_path: &str) -> PyResult<RoleMap> {
        let mut map = cpgmotion_core::assign_roles(&self.inner);
        if let Some(text) = overrides {
            map.apply_toml(text, &self.inner.skeleton).map_err(|e| file_err(overrides_path, e))?;
        }
        Ok(map)
    }
}

#[pymethods]
impl Motion {
    #[getter]
    fn joint_names(&self) -> Vec<String> {
        self.inner.skeleton.joints.iter().map(|j| j.name.clone()).collect()
    }

    #[getter]
    fn parents(&self) -> Vec<i64> {
        self.inner.skeleton.joints.iter().map(|j| j.parent.map_or(-1, |p| p as i64)).collect()
    }

    #[getter]
    fn offsets<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let flat: Vec<f64> = self.inner.skeleton.joints.iter().flat_map(|j| j.offset).collect();
        Array2::from_shape_vec((self.inner.skeleton.joints.len(), 3), flat).expect("shape").into_pyarray(py)
    }

    #[getter]
    fn channels(&self) -> Vec<Vec<String>> {
        self.inner.skeleton.joints.iter().map(|j| j.channels.iter().map(|c| c.bvh_name()).collect()).collect()
    }

    #[getter]
    fn frame_time(&self) -> f64 {
        self.inner.frame_time
    }

    #[getter]
    fn fps(&self) -> f64 {
        self.inner.fps()
    }

    #[getter]
    fn frames(&self) -> usize {
        self.inner.frames()
    }

    #[getter]
    fn values<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let shape = (self.inner.frames(), self.inner.skeleton.n_channels());
        Array2::from_shape_vec(shape, self.inner.values.clone()).expect("shape").into_pyarray(py)
    }

    fn world_positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        let flat: Vec<f64> =
            py.detach(|| cpgmotion_core::all_world_positions(&self.inner)).into_iter().flatten().collect();
        let shape = (self.inner.frames(), self.inner.skeleton.joints.len(), 3);
        Array3::from_shape_vec(shape, flat).expect("shape").into_pyarray(py)
    }

    /// Role name -> joint name for every role found; `overrides` is the text of a TOML
    /// file (`[roles]` table, `knee_l = "LeftLeg"`), `overrides_path` its name for errors.
    #[pyo3(signature = (overrides = None, overrides_path = "roles.toml"))]
    fn roles(&self, overrides: Option<&str>, overrides_path: &str) -> PyResult<Vec<(String, String)>> {
        let map = self.role_map(overrides, overrides_path)?;
        Ok(map.named(&self.inner.skeleton).into_iter().map(|(r, j)| (r.name().to_string(), j.to_string())).collect())
    }

    /// The length unit guessed from the legs (``{name, metres, leg}``, leg in file units),
    /// or None; without the cycle analysis ``inspect`` runs.
    fn length_unit<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        let roles = cpgmotion_core::assign_roles(&self.inner);
        cpgmotion_core::guess_length_unit(&self.inner.skeleton, &roles).map(|u| unit_dict(py, &u)).transpose()
    }

    /// The clip's summary: size, roles, T-pose, steady segment, period, cycles, verdict,
    /// the joint that carries the travel, whether the clip travels at all, and the length
    /// unit guessed from the legs (``{name, metres, leg}``, leg in file units, or None).
    #[pyo3(signature = (overrides = None, overrides_path = "roles.toml"))]
    fn inspect<'py>(
        &self,
        py: Python<'py>,
        overrides: Option<&str>,
        overrides_path: &str,
    ) -> PyResult<Bound<'py, PyDict>> {
        let map = self.role_map(overrides, overrides_path)?;
        let summary = py.detach(|| cpgmotion_core::Summary::of(&self.inner, &map)).map_err(|e| self.err(e))?;
        let i = summary.inspection;
        let d = PyDict::new(py);
        let pairs = |pairs: Vec<(String, String)>| -> PyResult<Bound<'py, PyDict>> {
            let dict = PyDict::new(py);
            for (role, joint) in pairs {
                dict.set_item(role, joint)?;
            }
            Ok(dict)
        };
        let role_dict = pairs(summary.roles)?;
        d.set_item("fps", i.fps)?;
        d.set_item("frames", i.frames)?;
        d.set_item("duration", i.duration)?;
        d.set_item("joints", summary.joints)?;
        d.set_item("roles", role_dict)?;
        d.set_item("t_pose", i.dropped_t_pose)?;
        d.set_item("segment", (i.segment.0, i.segment.1))?;
        d.set_item("period", i.period)?;
        d.set_item("cycles", i.cycles)?;
        d.set_item("periodicity", i.periodicity)?;
        d.set_item("cyclic", i.cyclic)?;
        d.set_item("reason", i.reason)?;
        d.set_item("travel_joint", i.travel_joint)?;
        d.set_item("in_place", i.in_place)?;
        d.set_item("length_unit", summary.length_unit.map(|u| unit_dict(py, &u)).transpose()?)?;
        d.set_item("side_conflicts", pairs(summary.side_conflicts)?)?;
        Ok(d)
    }

    /// Signals and cycles: channel names, values (frames, channels), the frames used
    /// (start, end) of the file, period s, segment (start, end) frames of the values,
    /// cycle starts (fractional frames of the values), mean_cycle (100, channels),
    /// variability (channels,), periodicity, cyclic, reason.
    fn analyse<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let a = py.detach(|| cpgmotion_core::analyse_motion(&self.inner)).map_err(|e| self.err(e))?;
        let width = a.channel_names.len();
        let frames = a.signals.len();
        let samples = a.cycles.mean_cycle.len().checked_div(width).unwrap_or(0);
        let d = PyDict::new(py);
        d.set_item("channel_names", a.channel_names)?;
        d.set_item("values", Array2::from_shape_vec((frames, width), a.values).expect("shape").into_pyarray(py))?;
        d.set_item("frames", (a.signals.frames.start, a.signals.frames.end))?;
        d.set_item("period", a.cycles.period)?;
        d.set_item("segment", (a.cycles.segment.start, a.cycles.segment.end))?;
        d.set_item("starts", PyArray1::from_vec(py, a.cycles.starts))?;
        d.set_item(
            "mean_cycle",
            Array2::from_shape_vec((samples, width), a.cycles.mean_cycle).expect("shape").into_pyarray(py),
        )?;
        d.set_item("variability", PyArray1::from_vec(py, a.cycles.variability))?;
        d.set_item("periodicity", a.cycles.periodicity)?;
        d.set_item("cyclic", a.cycles.cyclic)?;
        d.set_item("reason", a.cycles.reason)?;
        Ok(d)
    }

    /// Frames `start` to `end` (exclusive) as a motion of their own; at least 2 frames.
    fn slice(&self, start: usize, end: usize) -> PyResult<Motion> {
        let frames = self.inner.frames();
        if !(start < end && end <= frames && end - start >= 2) {
            return Err(invalid(format!(
                "invalid frames {start} to {end} of a {frames}-frame motion (need 0 <= start, start + 2 <= end <= {frames})"
            )));
        }
        Ok(Motion::new(self.inner.slice(start..end)))
    }

    /// The same skeleton and frame time with other channel values, shape (frames,
    /// n_channels) in file units and degrees (e.g. a clip resampled by a baseline).
    fn with_values(&self, values: numpy::PyReadonlyArray2<'_, f64>) -> PyResult<Motion> {
        let (width, values) = (self.inner.skeleton.n_channels(), values.as_array());
        if values.ncols() != width {
            return Err(invalid(format!("values have {} channels, the skeleton {width}", values.ncols())));
        }
        let values = values.iter().copied().collect();
        let inner = cpgmotion_core::Motion::new(self.inner.skeleton.clone(), self.inner.frame_time, values)
            .map_err(crate::py_err)?;
        Ok(Motion::new(inner))
    }

    fn to_bvh(&self) -> String {
        cpgmotion_core::write_bvh(&self.inner)
    }

    fn __repr__(&self) -> String {
        format!(
            "Motion({} joints, {} frames at {:.4} fps)",
            self.inner.skeleton.joints.len(),
            self.inner.frames(),
            self.inner.fps()
        )
    }
}

#[pyfunction]
pub fn read_bvh(py: Python<'_>, path: &str) -> PyResult<Motion> {
    let file = open_file(path)?;
    // Streamed: the clip's memory is its values, not its text.
    let reader = std::io::BufReader::with_capacity(1 << 16, file.take(MAX_FILE_BYTES));
    let inner = py
        .detach(|| cpgmotion_core::read_bvh_from(reader, &cpgmotion_core::Limits::default()))
        .map_err(|e| file_err(path, e))?;
    Ok(Motion { inner, path: Some(path.to_string()) })
}

#[pyfunction]
pub fn read_asf_amc(py: Python<'_>, asf_path: &str, amc_path: &str) -> PyResult<Motion> {
    let (asf, amc) = (read_file(asf_path)?, read_file(amc_path)?);
    let inner = py.detach(|| cpgmotion_core::read_asf_amc(&asf, &amc)).map_err(|e| match e {
        // The reader's messages start with the file they are about.
        Error::Parse { line, message } => {
            let (path, rest) = match message.split_once(": ") {
                Some(("asf", rest)) => (asf_path, rest.to_string()),
                Some(("amc", rest)) => (amc_path, rest.to_string()),
                _ => (amc_path, message.clone()),
            };
            error(ErrorKind::File, format!("{path}:{line}: {rest}"))
        }
        other => file_err(amc_path, other),
    })?;
    Ok(Motion { inner, path: Some(amc_path.to_string()) })
}

/// The project's own demo clip: a seeded walk of `cycles` strides of `period` s at `fps`
/// on a CMU-style skeleton (metres, degrees), with relative cycle-to-cycle `variation`.
#[pyfunction]
#[pyo3(signature = (seed = 1, cycles = 6, period = 1.1, fps = 120.0, variation = 0.04))]
pub fn synthetic_walk(
    py: Python<'_>,
    seed: u64,
    cycles: usize,
    period: f64,
    fps: f64,
    variation: f64,
) -> PyResult<Motion> {
    let options = cpgmotion_core::WalkOptions { seed, cycles, period, fps, variation };
    let inner = py.detach(|| cpgmotion_core::synthetic_walk(&options)).map_err(crate::py_err)?;
    Ok(Motion::new(inner))
}

/// Metres per file unit from `text`: a unit's name (m, ft, cmu, in, cm, mm) or a number
/// of metres (> 0).
#[pyfunction]
pub fn parse_length_unit(text: &str) -> PyResult<f64> {
    cpgmotion_core::parse_length_unit(text).map_err(crate::py_err)
}

/// A length unit as Python sees it: `{name, metres, leg}`.
fn unit_dict<'py>(py: Python<'py>, unit: &cpgmotion_core::LengthUnit) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("name", unit.name)?;
    d.set_item("metres", unit.metres)?;
    d.set_item("leg", unit.leg)?;
    Ok(d)
}
