//! Evaluation of point maps against ground truth: `geodesic_errors`.

use crate::convert::{expect_vector, fmap_err, geometry_err, index_array, value_error, vec_f64};
use crate::mesh::mesh_from_arrays;
use numpy::PyArray1;
use pyo3::prelude::*;
use tofu_fmaps::eval::geodesic_errors as geodesic_errors_lib;
use tofu_geometry::geodesic::{ExactGeodesics, HeatGeodesics};
use tofu_pipeline::Geodesics;

/// A map argument: one non-negative index per entry, as `usize` (the range is checked by the
/// library against the target's vertices).
pub fn vertex_map(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<usize>> {
    let a = index_array(obj, name)?;
    expect_vector(&a, name)?;
    a.as_slice()
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            usize::try_from(v).map_err(|_| {
                value_error(format!(
                    "{name}[{i}] = {v} is negative (vertex indices are 0-based)"
                ))
            })
        })
        .collect()
}

/// Per-vertex geodesic errors of a point map against the ground truth, as `tofu eval` (the
/// protocol of Kim, Lipman and Funkhouser 2011).
///
/// V, F is the TARGET shape (shape 1); p2p and gt have one entry per vertex x of the SOURCE
/// (shape 2): the target vertex x is sent to and the one it should go to (pyFM's p2p_21). The
/// error of x is d_T(p2p[x], gt[x]) / sqrt(area(T)), d_T the geodesic distance on the target;
/// 0 when p2p[x] == gt[x], inf when they lie on different connected components. Each distinct
/// target vertex needed is a source of one distance computation (in parallel); the exact
/// geodesics stop as soon as their targets are reached.
///
/// Args:
///     V: target vertex positions, real (n, 3).
///     F: target faces, integer (m, 3).
///     p2p: the map, integer (s,), entries in 0..n.
///     gt: the ground truth, integer (s,), entries in 0..n.
///     geodesics: "exact" (polyhedral distances, the protocol's; the default) or "heat" (the
///         heat method: faster for maps with many large errors, about 3% low).
///
/// Returns:
///     float64 (s,): the errors (their mean is `tofu eval`'s "mean error").
///
/// Raises:
///     ValueError: bad arrays, maps of different lengths, an entry outside the target.
///
/// The GIL is released.
#[pyfunction]
#[pyo3(signature = (V, F, p2p, gt, geodesics = "exact"))]
#[allow(non_snake_case)]
pub fn geodesic_errors<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
    p2p: &Bound<'py, PyAny>,
    gt: &Bound<'py, PyAny>,
    geodesics: &str,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let kind: Geodesics = geodesics.parse().map_err(crate::convert::lib_err)?;
    let mesh = mesh_from_arrays(V, F)?;
    let map = vertex_map(p2p, "p2p")?;
    let truth = vertex_map(gt, "gt")?;
    let errors = py.detach(|| -> PyResult<Vec<f64>> {
        let area = mesh.area();
        match kind {
            Geodesics::Exact => {
                let g = ExactGeodesics::new(&mesh).map_err(geometry_err)?;
                geodesic_errors_lib(&g, area, &map, &truth).map_err(fmap_err)
            }
            Geodesics::Heat => {
                let g = HeatGeodesics::new(&mesh).map_err(geometry_err)?;
                geodesic_errors_lib(&g, area, &map, &truth).map_err(fmap_err)
            }
        }
    })?;
    Ok(vec_f64(py, errors))
}
