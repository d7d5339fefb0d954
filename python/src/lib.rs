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
pub mod eval;
pub mod fmaps;
pub mod functional;
pub mod mesh;
pub mod persistence;
pub mod shapes;
pub mod topo;

use pyo3::prelude::*;
use pyo3::types::PyDict;

/// `{function: {parameter: value}}` for the defaults that come from library constants (they show
/// as `...` in `inspect.signature`): what the stubs' defaults are checked against.
fn defaults(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    let d = PyDict::new(py);
    let wks = PyDict::new(py);
    wks.set_item("sigma_factor", descriptors::WKS_SIGMA_FACTOR)?;
    d.set_item("wks", wks)?;
    let so = tofu_topo::simplify::SimplifyOptions::default();
    let simplify = PyDict::new(py);
    simplify.set_item("keep", so.keep)?;
    simplify.set_item("k", so.k)?;
    simplify.set_item("max_iter", topo::default_max_iter())?;
    d.set_item("simplify", simplify)?;
    let align = PyDict::new(py);
    align.set_item("k", tofu_topo::align::AlignOptions::default().k)?;
    align.set_item("max_iter", topo::default_max_iter())?;
    d.set_item("align", align)?;
    let p = fmaps::defaults();
    let desc = |f: &Bound<'_, PyDict>| -> PyResult<()> {
        f.set_item("k_descr", p.descriptors.k)?;
        f.set_item("n_descr", p.descriptors.n_energies)?;
        f.set_item("subsample_step", p.descriptors.step)?;
        f.set_item("sigma_factor", p.descriptors.sigma_factor)?;
        Ok(())
    };
    let weights = |f: &Bound<'_, PyDict>| -> PyResult<()> {
        f.set_item("w_descr", p.solve.w_desc)?;
        f.set_item("w_lap", p.solve.w_lap)?;
        f.set_item("w_dcomm", p.solve.w_comm)?;
        f.set_item("w_orient", p.solve.w_orient)?;
        Ok(())
    };
    let md = PyDict::new(py);
    desc(&md)?;
    d.set_item("matching_descriptors", md)?;
    let pre = PyDict::new(py);
    desc(&pre)?;
    pre.set_item("descr_type", "WKS")?;
    d.set_item("FunctionalMapping.preprocess", pre)?;
    let solve = PyDict::new(py);
    weights(&solve)?;
    d.set_item("solve_fmap_12", solve)?;
    let fit = PyDict::new(py);
    weights(&fit)?;
    d.set_item("FunctionalMapping.fit", fit)?;
    let ks = PyDict::new(py);
    ks.set_item("k1", p.k)?;
    ks.set_item("k2", p.k)?;
    d.set_item("fmap_12_from_p2p_21", ks)?;
    let icp = PyDict::new(py);
    icp.set_item("nit", tofu_fmaps::icp::IcpOptions::default().max_iter)?;
    d.set_item("icp_refine", icp.copy()?)?;
    d.set_item("FunctionalMapping.icp_refine", icp)?;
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
    m.add_function(wrap_pyfunction!(topo::simplify, m)?)?;
    m.add_function(wrap_pyfunction!(topo::align, m)?)?;
    m.add_function(wrap_pyfunction!(eval::geodesic_errors, m)?)?;
    m.add_function(wrap_pyfunction!(shapes::icosphere, m)?)?;
    m.add_function(wrap_pyfunction!(shapes::bumpy_sphere, m)?)?;
    m.add_function(wrap_pyfunction!(shapes::perturbed, m)?)?;
    m.add_function(wrap_pyfunction!(shapes::body_pair, m)?)?;
    m.add_class::<fmaps::Mesh>()?;
    m.add_class::<functional::FunctionalMapping>()?;
    m.add_function(wrap_pyfunction!(fmaps::matching_descriptors, m)?)?;
    m.add_function(wrap_pyfunction!(fmaps::solve_fmap_12, m)?)?;
    m.add_function(wrap_pyfunction!(fmaps::initial_map, m)?)?;
    m.add_function(wrap_pyfunction!(fmaps::p2p_21_from_fmap_12, m)?)?;
    m.add_function(wrap_pyfunction!(fmaps::fmap_12_from_p2p_21, m)?)?;
    m.add_function(wrap_pyfunction!(fmaps::icp_refine, m)?)?;
    m.add_function(wrap_pyfunction!(fmaps::zoomout_refine, m)?)?;
    m.add_function(wrap_pyfunction!(fmaps::topo_refine, m)?)?;
    m.add("_DEFAULTS", defaults(m.py())?)?;
    Ok(())
}
