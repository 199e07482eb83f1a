//! glTF output: a motion written as `.glb` or `.gltf` by the core's writer.

use crate::mocap::Motion;
use crate::py_err;
use cpgmotion_core::{metres_per_unit, write_gltf, GltfFormat};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// Writes `motion` as glTF 2.0 into `out` (a binary file object: one `write(bytes)`
/// call), binary glTF (`.glb`) if `binary`, else JSON with the buffer embedded
/// (`.gltf`). Lengths are scaled by `metres` (metres per file unit), or by the unit
/// guessed from the legs when None. Returns the metres per unit used.
#[pyfunction]
#[pyo3(name = "write_gltf", signature = (out, motion, binary = true, metres = None))]
fn write_gltf_take(
    py: Python<'_>,
    out: &Bound<'_, PyAny>,
    motion: &Motion,
    binary: bool,
    metres: Option<f64>,
) -> PyResult<f64> {
    let format = if binary { GltfFormat::Binary } else { GltfFormat::Embedded };
    let (bytes, metres) = py
        .detach(|| {
            let metres = metres_per_unit(&motion.inner, metres)?;
            Ok::<_, cpgmotion_core::Error>((write_gltf(&motion.inner, metres, format)?, metres))
        })
        .map_err(py_err)?;
    out.call_method1("write", (PyBytes::new(py, &bytes),))?;
    Ok(metres)
}

pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(write_gltf_take, m)?)?;
    Ok(())
}
