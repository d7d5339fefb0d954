//! `tofu_shapes._native`: the Python bindings of tofu's library crates (PyO3).
//!
//! Every function takes and returns numpy arrays (see [`convert`] for when an input is borrowed
//! and when it is converted), releases the GIL around its computation, and turns every library
//! error into a `ValueError` (an `OSError` for files) with the message the `tofu` CLI prints. The
//! Python package `tofu_shapes` re-exports these names; its `.pyi` stubs document their types.
#![deny(missing_docs)]

pub mod convert;
pub mod descriptors;
pub mod distance;
pub mod mesh;
pub mod persistence;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `{function: {parameter: value}}` for the defaults that come from library constants (they show
/// as `...` in `inspect.signature`): what the stubs' defaults are checked against.
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let wks = PyDict::new(py);
    wks.set_item("sigma_factor", descriptors::WKS_SIGMA_FACTOR)?;
    d.set_item("wks", wks)?;
    Ok(d)
}

/// The extension module.
#[pymodule]
#[pyo3(name = "_native")]
fn tofu_shapes_native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(mesh::read_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::write_mesh, m)?)?;
    m.add_function(wrap_pyfunction!(mesh::laplace_beltrami, m)?)?;
    m.add_function(wrap_pyfunction!(descriptors::hks, m)?)?;
    m.add_function(wrap_pyfunction!(descriptors::wks, m)?)?;
    m.add_function(wrap_pyfunction!(persistence::persistence, m)?)?;
    m.add_function(wrap_pyfunction!(distance::bottleneck_distance, m)?)?;
    m.add_function(wrap_pyfunction!(distance::wasserstein_distance, m)?)?;
    m.add("_DEFAULTS", defaults(m.py())?)?;
    Ok(())
}
