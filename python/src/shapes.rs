//! Procedural shapes for tests and demos (`tofu_shapes.shapes`): spheres, bumpy spheres, noise,
//! and pairs of posed bodies with their ground-truth correspondence.

use crate::convert::{geometry_err, vec_index, MeshArrays};
use crate::mesh::{count, mesh_from_arrays, mesh_to_arrays};
use numpy::PyArray1;
use pyo3::prelude::*;
use tofu_geometry::body::{body_pair as body_pair_lib, BodyPairOptions, Resolution};
use tofu_geometry::shapes;

/// The unit icosphere: an icosahedron subdivided `subdivisions` times, 10 * 4^s + 2 vertices.
///
/// Returns:
///     (V, F): float64 (n, 3), int64 (m, 3).
#[pyfunction]
#[pyo3(signature = (subdivisions))]
pub fn icosphere(py: Python<'_>, subdivisions: i64) -> PyResult<MeshArrays<'_>> {
    let s = count(subdivisions, "subdivisions")?;
    if s > 8 {
        return Err(crate::convert::value_error(format!(
            "subdivisions must be at most 8 (655,362 vertices), got {s}"
        )));
    }
    mesh_to_arrays(py, &shapes::icosphere(s))
}

/// A unit icosphere with n_bumps smooth radial bumps of distinct heights (directions drawn from
/// seed): its HKS at small times has one prominent maximum per bump.
///
/// Returns:
///     (V, F): float64 (n, 3), int64 (m, 3).
#[pyfunction]
#[pyo3(signature = (subdivisions, n_bumps, seed = 0))]
pub fn bumpy_sphere(
    py: Python<'_>,
    subdivisions: i64,
    n_bumps: i64,
    seed: u64,
) -> PyResult<MeshArrays<'_>> {
    let s = count(subdivisions, "subdivisions")?;
    if s > 8 {
        return Err(crate::convert::value_error(format!(
            "subdivisions must be at most 8 (655,362 vertices), got {s}"
        )));
    }
    let b = count(n_bumps, "n_bumps")?;
    let mesh = py.detach(|| shapes::bumpy_sphere(s, b, seed));
    mesh_to_arrays(py, &mesh)
}

/// A copy of the mesh with every vertex moved by an independent uniform offset in [-a, a]^3,
/// a = amplitude * (mean edge length); the vertex order (hence the identity correspondence) is
/// kept.
///
/// Returns:
///     (V, F): float64 (n, 3), int64 (m, 3).
#[pyfunction]
#[pyo3(signature = (V, F, amplitude, seed = 0))]
#[allow(non_snake_case)]
pub fn perturbed<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
    amplitude: f64,
    seed: u64,
) -> PyResult<MeshArrays<'py>> {
    let mesh = mesh_from_arrays(V, F)?;
    let out = shapes::perturbed(&mesh, amplitude, seed).map_err(geometry_err)?;
    mesh_to_arrays(py, &out)
}

/// Two posed, mirror-symmetric bodies with their ground-truth correspondence (near-isometric, as
/// two FAUST scans of one person).
///
/// Args:
///     seed: seed of the poses (random_poses=True) and of the shuffle of shape 2's vertices.
///     resolution: "low" (1,682 vertices), "medium" (6,722) or "high" (26,882).
///     random_poses: both poses drawn from seed; otherwise rest pose and walking pose.
///     shuffle: shuffle shape 2's vertex order (the ground truth is then not the identity).
///
/// Returns:
///     (V1, F1, V2, F2, gt_21): the two meshes and, for each vertex of shape 2, its vertex on
///     shape 1 (int64 (n2,), a bijection): pyFM's p2p_21 direction.
#[pyfunction]
#[pyo3(signature = (seed = 0, resolution = "low", random_poses = true, shuffle = true))]
#[allow(clippy::type_complexity)]
pub fn body_pair<'py>(
    py: Python<'py>,
    seed: u64,
    resolution: &str,
    random_poses: bool,
    shuffle: bool,
) -> PyResult<(
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyAny>,
    Bound<'py, PyArray1<i64>>,
)> {
    let resolution = match resolution {
        "low" => Resolution::Low,
        "medium" => Resolution::Medium,
        "high" => Resolution::High,
        r => {
            return Err(crate::convert::value_error(format!(
                "resolution must be 'low', 'medium' or 'high', not '{r}'"
            )))
        }
    };
    let base = if random_poses {
        BodyPairOptions::random_poses(seed)
    } else {
        BodyPairOptions {
            seed,
            ..BodyPairOptions::default()
        }
    };
    let options = BodyPairOptions {
        resolution,
        shuffle,
        ..base
    };
    let pair = py
        .detach(|| body_pair_lib(&options))
        .map_err(geometry_err)?;
    let (v1, f1) = mesh_to_arrays(py, &pair.shape1)?;
    let (v2, f2) = mesh_to_arrays(py, &pair.shape2)?;
    Ok((
        v1.into_any(),
        f1.into_any(),
        v2.into_any(),
        f2.into_any(),
        vec_index(py, &pair.gt_21),
    ))
}
