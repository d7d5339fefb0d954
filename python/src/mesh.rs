//! Meshes and their Laplace-Beltrami basis: `read_mesh`, `write_mesh`, `laplace_beltrami`.

use crate::convert::{
    expect_columns, f64_array, geometry_err, index_array, mat_to_array, rows_to_array, value_error,
    vec_f64,
};
use crate::convert::{BasisArrays, MeshArrays};
use pyo3::prelude::*;
use std::path::PathBuf;
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::laplacian::MassKind;
use tofu_geometry::TriMesh;

/// A non-negative count argument (`k`, `keep`, ...) as `usize`, or a `ValueError` naming it.
pub fn count(value: i64, name: &str) -> PyResult<usize> {
    usize::try_from(value).map_err(|_| value_error(format!("{name} must be >= 0, got {value}")))
}

/// The mesh of `V` (`(n, 3)` real) and `F` (`(m, 3)` integer), checked by [`TriMesh::new`] (a
/// vertex, finite coordinates, face indices below `n`); negative indices are refused here.
pub fn mesh_from_arrays(v: &Bound<'_, PyAny>, f: &Bound<'_, PyAny>) -> PyResult<TriMesh> {
    let va = f64_array(v, "V")?;
    let n = expect_columns(&va, "V", 3)?;
    let fa = index_array(f, "F")?;
    let m = expect_columns(&fa, "F", 3)?;
    let vs = va.as_slice();
    let vertices: Vec<[f64; 3]> = (0..n)
        .map(|i| [vs[3 * i], vs[3 * i + 1], vs[3 * i + 2]])
        .collect();
    let fs = fa.as_slice();
    if let Some(i) = fs.iter().position(|&x| x < 0) {
        return Err(value_error(format!(
            "F[{}, {}] = {} is negative (vertex indices are 0-based)",
            i / 3,
            i % 3,
            fs[i]
        )));
    }
    let faces: Vec<[usize; 3]> = (0..m)
        .map(|i| {
            [
                fs[3 * i] as usize,
                fs[3 * i + 1] as usize,
                fs[3 * i + 2] as usize,
            ]
        })
        .collect();
    TriMesh::new(vertices, faces).map_err(geometry_err)
}

/// `(V, F)` of a mesh as numpy arrays: `(n, 3)` float64 and `(m, 3)` int64.
pub fn mesh_to_arrays<'py>(py: Python<'py>, mesh: &TriMesh) -> PyResult<MeshArrays<'py>> {
    let v: Vec<f64> = mesh.vertices().iter().flatten().copied().collect();
    let f: Vec<i64> = mesh.faces().iter().flatten().map(|&i| i as i64).collect();
    Ok((
        rows_to_array(py, v, mesh.n_vertices(), 3)?,
        rows_to_array(py, f, mesh.n_faces(), 3)?,
    ))
}

/// The mass kind named `mass` (`"barycentric"` or `"voronoi"`, as `tofu basis --mass`).
pub fn mass_kind(mass: &str) -> PyResult<MassKind> {
    match mass {
        "barycentric" => Ok(MassKind::Barycentric),
        "voronoi" => Ok(MassKind::VoronoiMixed),
        m => Err(value_error(format!(
            "mass must be 'barycentric' or 'voronoi', not '{m}'"
        ))),
    }
}

/// The basis as `(evals (k,), evecs (n, k), mass (n,))`.
pub fn basis_to_arrays<'py>(py: Python<'py>, basis: &Eigenbasis) -> PyResult<BasisArrays<'py>> {
    Ok((
        vec_f64(py, basis.eigenvalues.clone()),
        mat_to_array(py, &basis.vectors)?,
        vec_f64(py, basis.mass.clone()),
    ))
}

/// Read a triangle mesh from a PLY (ascii or binary), OFF or OBJ file, chosen by the extension.
///
/// Polygons with more than three vertices are fan-triangulated.
///
/// Returns:
///     (V, F): vertex positions, float64 of shape (n, 3), and faces, int64 of shape (m, 3) with
///     0-based vertex indices.
///
/// Raises:
///     OSError: the file cannot be read (FileNotFoundError when it does not exist).
///     ValueError: unknown extension, or a malformed file (the message names the file and the
///         line or byte of the first problem, as `tofu` prints it).
#[pyfunction]
#[pyo3(signature = (path))]
pub fn read_mesh<'py>(py: Python<'py>, path: PathBuf) -> PyResult<MeshArrays<'py>> {
    let mesh = py
        .detach(|| tofu_geometry::io::read_mesh(&path))
        .map_err(geometry_err)?;
    mesh_to_arrays(py, &mesh)
}

/// Write a triangle mesh as PLY (binary little-endian), OFF or OBJ, chosen by the extension.
///
/// The file is written atomically (to a temporary file in the same folder, then renamed), so a
/// failure never leaves a partial file.
///
/// Args:
///     path: destination ending in .ply, .off or .obj.
///     V: vertex positions, real array of shape (n, 3).
///     F: faces, integer array of shape (m, 3), 0-based.
///
/// Raises:
///     OSError: the file cannot be written.
///     ValueError: unknown extension, or an invalid mesh (non-finite coordinate, face index out
///         of range, no vertex).
#[pyfunction]
#[pyo3(signature = (path, V, F))]
#[allow(non_snake_case)]
pub fn write_mesh(
    py: Python<'_>,
    path: PathBuf,
    V: &Bound<'_, PyAny>,
    F: &Bound<'_, PyAny>,
) -> PyResult<()> {
    let mesh = mesh_from_arrays(V, F)?;
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    py.detach(|| match ext.as_deref() {
        Some("off") => tofu_geometry::io::write_off(&path, &mesh),
        Some("obj") => tofu_geometry::io::write_obj(&path, &mesh),
        Some("ply") => tofu_geometry::io::write_ply(
            &path,
            &mesh,
            &tofu_geometry::io::VertexAttributes::default(),
            tofu_geometry::io::PlyFormat::BinaryLittleEndian,
        ),
        _ => Err(tofu_geometry::GeometryError::UnknownFormat { path: path.clone() }),
    })
    .map_err(geometry_err)
}

/// The k smallest eigenpairs of the Laplace-Beltrami operator of a triangle mesh.
///
/// Solves the generalized problem W phi = lambda A phi with W the cotangent stiffness matrix and
/// A the lumped mass (shift-invert block Lanczos over a sparse Cholesky factorisation; dense for
/// small meshes), as `tofu basis`. The mesh keeps its own scale (eigenvalues scale as 1/area).
///
/// Args:
///     V: vertex positions, real array of shape (n, 3).
///     F: faces, integer array of shape (m, 3), 0-based.
///     k: number of eigenpairs, 1 <= k < n.
///     mass: lumped mass, "barycentric" (a third of the adjacent areas) or "voronoi" (mixed
///         Voronoi areas).
///
/// Returns:
///     (evals, evecs, mass): eigenvalues ascending, float64 (k,) (the first ~0); eigenvectors as
///     columns, float64 (n, k), mass-orthonormal (evecs.T @ (mass[:, None] * evecs) = I), each
///     with its first entry of magnitude at least half its largest positive; the lumped mass
///     diag(A), float64 (n,).
///
/// Raises:
///     ValueError: bad arrays, k out of range, a vertex in no face (zero mass), or no
///         convergence.
///
/// The GIL is released during the computation.
#[pyfunction]
#[pyo3(signature = (V, F, k, mass = "barycentric"))]
#[allow(non_snake_case)]
pub fn laplace_beltrami<'py>(
    py: Python<'py>,
    V: &Bound<'py, PyAny>,
    F: &Bound<'py, PyAny>,
    k: i64,
    mass: &str,
) -> PyResult<BasisArrays<'py>> {
    let mesh = mesh_from_arrays(V, F)?;
    let k = count(k, "k")?;
    let options = EigenOptions {
        mass: mass_kind(mass)?,
        ..EigenOptions::default()
    };
    let basis = py
        .detach(|| laplace_beltrami_basis(&mesh, k, &options))
        .map_err(geometry_err)?;
    basis_to_arrays(py, &basis)
}

/// An [`Eigenbasis`] from `(evals (k,), evecs (n, k), mass (n,))` arrays, checked: matching
/// sizes, finite values, ascending eigenvalues, positive masses.
pub fn basis_from_arrays(
    evals: &Bound<'_, PyAny>,
    evecs: &Bound<'_, PyAny>,
    mass: Option<&Bound<'_, PyAny>>,
) -> PyResult<Eigenbasis> {
    let ev = f64_array(evals, "evals")?;
    let k = crate::convert::expect_vector(&ev, "evals")?;
    let vecs = f64_array(evecs, "evecs")?;
    let (n, kk) = crate::convert::expect_matrix(&vecs, "evecs")?;
    if kk != k {
        return Err(value_error(format!(
            "evecs has {kk} columns but evals has {k} values"
        )));
    }
    if k == 0 || n == 0 {
        return Err(value_error(format!(
            "the basis is empty: evecs has shape ({n}, {k})"
        )));
    }
    crate::convert::check_finite(ev.as_slice(), "evals", 1)?;
    crate::convert::check_finite(vecs.as_slice(), "evecs", k)?;
    let e = ev.as_slice();
    if let Some(i) = (1..k).find(|&i| e[i] < e[i - 1]) {
        return Err(value_error(format!(
            "evals must be ascending: evals[{}] = {} > evals[{i}] = {}",
            i - 1,
            e[i - 1],
            e[i]
        )));
    }
    let mass = match mass {
        Some(m) => {
            let ma = f64_array(m, "mass")?;
            let nm = crate::convert::expect_vector(&ma, "mass")?;
            if nm != n {
                return Err(value_error(format!(
                    "mass has {nm} values but evecs has {n} rows"
                )));
            }
            if let Some(i) = ma
                .as_slice()
                .iter()
                .position(|m| !(*m > 0.0 && m.is_finite()))
            {
                return Err(value_error(format!(
                    "mass[{i}] = {} is not positive and finite",
                    ma.as_slice()[i]
                )));
            }
            ma.as_slice().to_vec()
        }
        // Only for the functions that never read the mass (the WKS).
        None => vec![1.0; n],
    };
    Ok(Eigenbasis {
        eigenvalues: e.to_vec(),
        vectors: crate::convert::slice_to_mat(vecs.as_slice(), n, k),
        mass,
    })
}
