//! The paper's function experiments: `simplify` (section 7.1) and `align` (section 7.2).

use crate::convert::{expect_vector, f64_array, value_error, vec_f64};
use crate::mesh::{count, mesh_from_arrays};
use crate::persistence::diagram_to_arrays;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::TriMesh;
use tofu_persistence::distance::bottleneck;
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::Graph;
use tofu_topo::align::{align as align_lib, target_diagram, AlignDistance, AlignOptions};
use tofu_topo::optimize::BasisOptimization;
use tofu_topo::simplify::{simplify as simplify_lib, SimplifyOptions};

/// The edge graph and `k` eigenpairs of `mesh` (the mesh's own scale, as the CLI's `Shape`).
fn graph_and_basis(mesh: &TriMesh, k: usize) -> Result<(Graph, Eigenbasis), String> {
    let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges()).map_err(|e| e.to_string())?;
    let basis =
        laplace_beltrami_basis(mesh, k, &EigenOptions::default()).map_err(|e| e.to_string())?;
    Ok((graph, basis))
}

/// A vertex function argument of `n` values.
fn function(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Vec<f64>> {
    let a = f64_array(obj, name)?;
    let len = expect_vector(&a, name)?;
    if len != n {
        return Err(value_error(format!(
            "{name} has {len} values but the mesh has {n} vertices"
        )));
    }
    Ok(a.as_slice().to_vec())
}

/// The result dict shared by `simplify` and `align`.
fn result<'py>(py: Python<'py>, r: BasisOptimization) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let rep = &r.report;
    d.set_item("function", vec_f64(py, r.function.clone()))?;
    d.set_item("function_before", vec_f64(py, r.function_before.clone()))?;
    d.set_item("coefficients", vec_f64(py, r.coefficients.clone()))?;
    d.set_item(
        "diagram_before",
        diagram_to_arrays(py, &r.diagram_before)?.0,
    )?;
    d.set_item("diagram_after", diagram_to_arrays(py, &r.diagram_after)?.0)?;
    d.set_item("initial_energy", rep.initial_energy)?;
    d.set_item("energy", rep.energy)?;
    d.set_item(
        "energy_history",
        vec_f64(py, rep.history.iter().map(|h| h.energy).collect()),
    )?;
    d.set_item("iterations", rep.iterations)?;
    d.set_item("evaluations", rep.evaluations)?;
    d.set_item("stop", format!("{:?}", rep.stop))?;
    d.set_item("seconds", rep.seconds)?;
    Ok(d)
}

/// The default L-BFGS iteration cap of `simplify` and `align` (`tofu simplify --max-iter`).
pub fn default_max_iter() -> usize {
    SimplifyOptions::default().lbfgs.max_iterations
}

/// Topological simplification (the paper's section 7.1), as `tofu simplify`.
///
/// Writes f in the first k eigenfunctions of the mesh (a0 = Phi^T A f) and minimises, by L-BFGS
/// over the coefficients, Pers_keep: the sum of the squared distances to the diagonal of all but
/// the keep most persistent points of the super-level diagram of Phi a. The result keeps keep
/// prominent maxima; where they end up is not imposed.
///
/// Args:
///     V: vertex positions, real (n, 3).
///     F: faces, integer (m, 3).
///     f: the function, real (n,) (e.g. an HKS column).
///     keep: number of most prominent maxima left free.
///     k: number of eigenfunctions the function is optimised in.
///     max_iter: maximum number of L-BFGS iterations.
///
/// Returns:
///     dict with "function" (n,) the simplified function Phi a, "function_before" (n,) the
///     projection Phi a0, "coefficients" (k,), "diagram_before" and "diagram_after" (p, 2)
///     [birth, death] (super-level, essential class paired with the minimum), "initial_energy",
///     "energy", "energy_history" (one value per iteration), "iterations", "evaluations",
///     "stop" (the stopping reason), "seconds".
///
/// Raises:
///     ValueError: bad arrays, f of the wrong length or not finite, k out of range.
///
/// The GIL is released.
#[pyfunction]
#[pyo3(signature = (V, F, f, keep = SimplifyOptions::default().keep as i64, k = SimplifyOptions::default().k as i64, max_iter = default_max_iter() as i64))]
#[allow(non_snake_case)]
pub fn simplify<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
    f: &Bound<'py, PyAny>,
    keep: i64,
    k: i64,
    max_iter: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let mesh = mesh_from_arrays(V, F)?;
    let f = function(f, "f", mesh.n_vertices())?;
    let mut options = SimplifyOptions {
        keep: count(keep, "keep")?,
        k: count(k, "k")?,
        ..SimplifyOptions::default()
    };
    options.lbfgs.max_iterations = count(max_iter, "max_iter")?;
    let r = py
        .detach(|| {
            let (graph, basis) = graph_and_basis(&mesh, options.k)?;
            simplify_lib(&graph, &basis, &f, &options, |_| true).map_err(|e| e.to_string())
        })
        .map_err(value_error)?;
    result(py, r)
}

/// Topological function alignment (the paper's section 7.2), as `tofu align`.
///
/// Deforms f2 on shape 2, written in the first k eigenfunctions of shape 2, until its super-level
/// diagram matches the diagram of f1 on shape 1 (no correspondence between the shapes is used),
/// minimising the bottleneck distance (the paper's choice) or the squared 2-Wasserstein distance.
/// The target is the diagram of f1 projected on the first k eigenfunctions of shape 1, so that
/// both functions have the same smoothness; raw_target=True aligns to the diagram of f1 as given.
///
/// Args:
///     V1, F1, f1: shape 1 and its function (n1,), whose diagram is the fixed target.
///     V2, F2, f2: shape 2 and the function (n2,) that is optimised.
///     distance: "bottleneck" or "w2".
///     k: number of eigenfunctions (both shapes).
///     raw_target: align to the diagram of f1 itself, not of its projection.
///     max_iter: maximum number of L-BFGS iterations.
///
/// Returns:
///     dict with the keys of simplify's result ("function" is the aligned f2), plus "target"
///     (p, 2), and "bottleneck_before", "bottleneck_after": the bottleneck distance of the diagram
///     of f2 to the target before and after.
///
/// Raises:
///     ValueError: bad arrays, functions of the wrong length or not finite, k out of range, an
///         unknown distance.
///
/// The GIL is released.
#[pyfunction]
#[pyo3(signature = (V1, F1, f1, V2, F2, f2, distance = "bottleneck", k = AlignOptions::default().k as i64, raw_target = false, max_iter = default_max_iter() as i64))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn align<'py>(
    py: Python<'py>,
    V1: &Bound<'py, PyAny>,
    F1: &Bound<'py, PyAny>,
    f1: &Bound<'py, PyAny>,
    V2: &Bound<'py, PyAny>,
    F2: &Bound<'py, PyAny>,
    f2: &Bound<'py, PyAny>,
    distance: &str,
    k: i64,
    raw_target: bool,
    max_iter: i64,
) -> PyResult<Bound<'py, PyDict>> {
    let distance = match distance {
        "bottleneck" => AlignDistance::Bottleneck,
        "w2" => AlignDistance::Wasserstein2,
        d => {
            return Err(value_error(format!(
                "distance must be 'bottleneck' or 'w2', not '{d}'"
            )))
        }
    };
    let m1 = mesh_from_arrays(V1, F1)?;
    let m2 = mesh_from_arrays(V2, F2)?;
    let f1 = function(f1, "f1", m1.n_vertices())?;
    let f2 = function(f2, "f2", m2.n_vertices())?;
    let mut options = AlignOptions {
        distance,
        k: count(k, "k")?,
        ..AlignOptions::default()
    };
    options.lbfgs.max_iterations = count(max_iter, "max_iter")?;
    let popts = PersistenceOptions::default();
    let (r, target, before, after) = py
        .detach(|| -> Result<_, String> {
            let s = |e: &dyn std::fmt::Display| e.to_string();
            let target = if raw_target {
                let g1 = Graph::from_edges(m1.n_vertices(), &m1.edges()).map_err(|e| s(&e))?;
                persistence(&g1, &f1, popts).map_err(|e| s(&e))?
            } else {
                let (g1, b1) = graph_and_basis(&m1, options.k)?;
                target_diagram(&g1, &b1, &f1, options.k, popts).map_err(|e| s(&e))?
            };
            let xy = target.coordinates();
            let (g2, b2) = graph_and_basis(&m2, options.k)?;
            let r = align_lib(&g2, &b2, &f2, &xy, &options, |_| true).map_err(|e| s(&e))?;
            let before = bottleneck(&r.diagram_before.coordinates(), &xy).map_err(|e| s(&e))?;
            let after = bottleneck(&r.diagram_after.coordinates(), &xy).map_err(|e| s(&e))?;
            Ok((r, target, before.distance, after.distance))
        })
        .map_err(value_error)?;
    let d = result(py, r)?;
    d.set_item("target", diagram_to_arrays(py, &target)?.0)?;
    d.set_item("bottleneck_before", before)?;
    d.set_item("bottleneck_after", after)?;
    Ok(d)
}
