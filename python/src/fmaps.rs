//! Functional maps between prepared shapes: the `TriMesh` class (a mesh with its unit-area basis,
//! [`tofu_pipeline::PreparedShape`]) and one plain function per step of the pipeline.
//!
//! Map direction (pyFM's, the pipeline's): `fmap_12` is `k2 x k1` and carries coefficients of
//! functions on shape 1 to shape 2; `p2p_21` has one entry per vertex of shape 2, the vertex of
//! shape 1 it goes to. In `tofu match SOURCE TARGET` shape 1 is the TARGET and shape 2 the SOURCE.

use crate::convert::MeshArrays;
use crate::convert::{
    expect_matrix, f64_array, fmap_err, geometry_err, lib_err, mat_to_array, slice_to_mat,
    value_error, vec_f64, vec_index, F64Matrix, I64Matrix,
};
use crate::mesh::{count, mesh_from_arrays, mesh_to_arrays};
use faer::Mat;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;
use std::time::Instant;
use tofu_fmaps::convert::{
    fmap_12_from_p2p_21 as fmap_from_p2p, p2p_21_from_fmap_12 as p2p_from_fmap,
    p2p_21_from_fmap_12_adjoint,
};
use tofu_fmaps::descriptors::{matching_descriptors as descriptors_lib, DescriptorOptions};
use tofu_fmaps::icp::{icp_refine as icp_lib, IcpOptions};
use tofu_fmaps::solve::{fmap_12_from_shapes, Descriptors, SolveOptions};
use tofu_fmaps::zoomout::{zoomout_refine as zoomout_lib, ZoomOutOptions};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions};
use tofu_geometry::geodesic::HeatGeodesics;
use tofu_persistence::Graph;
use tofu_pipeline::{
    MethodSpec, PairInput, Pick, PipelineError, PipelineOptions, PreparedShape, TopoSettings,
};

/// The pipeline's defaults (`tofu match`'s).
pub fn defaults() -> PipelineOptions {
    PipelineOptions::default()
}

/// A triangle mesh and, once processed, its Laplace-Beltrami basis on the unit-area shape.
///
/// TriMesh(V, F, name=None) from arrays (V real (n, 3), F integer (m, 3), 0-based), or
/// TriMesh(path) / TriMesh.load(path) from a PLY, OFF or OBJ file (name: the file stem).
///
/// process(k) computes the first k eigenpairs of the shape scaled to unit area (pyFM's
/// area_normalize=True; the coordinates are not changed): eigenvalues lambda S, eigenvectors
/// phi sqrt(S), masses A / S with S the area, mass-orthonormal. Every functional map of tofu is
/// between such bases. The functions and FunctionalMapping process a mesh that has no basis yet
/// with the pipeline's size (100, `tofu match`'s).
#[pyclass(name = "TriMesh", module = "tofu_shapes")]
pub struct Mesh {
    /// Name for messages (file stem, or given).
    pub name: String,
    /// The mesh.
    pub mesh: tofu_geometry::TriMesh,
    /// The prepared shape, once processed.
    pub prepared: Option<PreparedShape>,
}

impl Mesh {
    /// The prepared shape, or an error naming the mesh.
    pub fn shape(&self) -> PyResult<&PreparedShape> {
        self.prepared.as_ref().ok_or_else(|| {
            value_error(format!(
                "{}: no basis yet: call process(k) first",
                self.name
            ))
        })
    }
}

/// [`PreparedShape::new`] with a basis size chosen by the caller: the first `k` eigenpairs on
/// the unit-area shape and the edge graph.
fn prepare(
    name: &str,
    mesh: &tofu_geometry::TriMesh,
    k: usize,
) -> Result<PreparedShape, PipelineError> {
    let start = Instant::now();
    let basis = laplace_beltrami_basis(mesh, k, &EigenOptions::default())
        .and_then(|b| b.unit_area())
        .map_err(|e| PipelineError::on(name, e))?;
    let basis_seconds = start.elapsed().as_secs_f64();
    let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges())
        .map_err(|e| PipelineError::on(name, e))?;
    Ok(PreparedShape {
        name: name.to_string(),
        mesh: mesh.clone(),
        graph,
        basis,
        geodesics: None,
        exact: None,
        basis_seconds,
    })
}

/// A pipeline error: `OSError` for files, `ValueError` otherwise.
pub fn pipeline_err(e: PipelineError) -> PyErr {
    match e {
        PipelineError::Geometry(g) => geometry_err(g),
        PipelineError::Fmap(f) => fmap_err(f),
        other => lib_err(other),
    }
}

#[pymethods]
impl Mesh {
    #[new]
    #[pyo3(signature = (V, F = None, name = None))]
    #[allow(non_snake_case)]
    fn py_new(
        py: Python<'_>,
        V: &Bound<'_, PyAny>,
        F: Option<&Bound<'_, PyAny>>,
        name: Option<String>,
    ) -> PyResult<Self> {
        match F {
            None => {
                let path: PathBuf = V.extract().map_err(|_| {
                    value_error("TriMesh(V, F) needs faces F, or TriMesh(path) a file path")
                })?;
                Self::read(py, path, name)
            }
            Some(f) => Ok(Mesh {
                name: name.unwrap_or_else(|| "mesh".into()),
                mesh: mesh_from_arrays(V, f)?,
                prepared: None,
            }),
        }
    }

    /// Read a mesh from a PLY, OFF or OBJ file (name: the file stem unless given).
    #[staticmethod]
    #[pyo3(signature = (path, name = None))]
    fn load(py: Python<'_>, path: PathBuf, name: Option<String>) -> PyResult<Self> {
        Self::read(py, path, name)
    }

    /// Compute the first k eigenpairs of the unit-area shape (see the class docs) and the edge
    /// graph; k=None: the pipeline's 100. Recomputed only when more pairs are asked for than the
    /// mesh has. Returns self. Raises ValueError when k >= n or the mesh has a vertex in no
    /// face. The GIL is released.
    #[pyo3(signature = (k = None))]
    fn process(mut slf: PyRefMut<'_, Self>, py: Python<'_>, k: Option<i64>) -> PyResult<Py<Self>> {
        let k = match k {
            Some(k) => count(k, "k")?,
            None => defaults().basis_size(),
        };
        slf.ensure_basis(py, k)?;
        Ok(slf.into())
    }

    /// The vertex positions, float64 (n, 3) (a new array).
    #[getter]
    fn vertices<'py>(&self, py: Python<'py>) -> PyResult<F64Matrix<'py>> {
        Ok(mesh_to_arrays(py, &self.mesh)?.0)
    }

    /// The faces, int64 (m, 3) (a new array).
    #[getter]
    fn faces<'py>(&self, py: Python<'py>) -> PyResult<I64Matrix<'py>> {
        Ok(mesh_to_arrays(py, &self.mesh)?.1)
    }

    /// pyFM's name of vertices.
    #[getter]
    fn vertlist<'py>(&self, py: Python<'py>) -> PyResult<F64Matrix<'py>> {
        self.vertices(py)
    }

    /// pyFM's name of faces.
    #[getter]
    fn facelist<'py>(&self, py: Python<'py>) -> PyResult<I64Matrix<'py>> {
        self.faces(py)
    }

    /// Number of vertices n.
    #[getter]
    fn n_vertices(&self) -> usize {
        self.mesh.n_vertices()
    }

    /// Number of faces m.
    #[getter]
    fn n_faces(&self) -> usize {
        self.mesh.n_faces()
    }

    /// Total surface area (of the mesh as given).
    #[getter]
    fn area(&self) -> f64 {
        self.mesh.area()
    }

    /// The name used in messages.
    #[getter]
    fn name(&self) -> String {
        self.name.clone()
    }

    /// Eigenvalues of the unit-area basis, float64 (k,), or None before process().
    #[getter]
    fn eigenvalues<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.prepared
            .as_ref()
            .map(|s| vec_f64(py, s.basis.eigenvalues.clone()))
    }

    /// Eigenvectors of the unit-area basis as columns, float64 (n, k), or None before process().
    #[getter]
    fn eigenvectors<'py>(&self, py: Python<'py>) -> PyResult<Option<F64Matrix<'py>>> {
        self.prepared
            .as_ref()
            .map(|s| mat_to_array(py, &s.basis.vectors))
            .transpose()
    }

    /// Lumped masses of the unit-area shape (sum 1), float64 (n,), or None before process().
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        self.prepared
            .as_ref()
            .map(|s| vec_f64(py, s.basis.mass.clone()))
    }

    /// (V, F) as arrays.
    fn arrays<'py>(&self, py: Python<'py>) -> PyResult<MeshArrays<'py>> {
        mesh_to_arrays(py, &self.mesh)
    }

    fn __repr__(&self) -> String {
        format!(
            "TriMesh('{}', {} vertices, {} faces{})",
            self.name,
            self.mesh.n_vertices(),
            self.mesh.n_faces(),
            self.prepared
                .as_ref()
                .map_or(String::new(), |s| format!(", basis of {}", s.basis.k()))
        )
    }
}

impl Mesh {
    fn read(py: Python<'_>, path: PathBuf, name: Option<String>) -> PyResult<Self> {
        let mesh = py
            .detach(|| tofu_geometry::io::read_mesh(&path))
            .map_err(geometry_err)?;
        let name = name.unwrap_or_else(|| {
            path.file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_else(|| "mesh".into())
        });
        Ok(Mesh {
            name,
            mesh,
            prepared: None,
        })
    }

    /// Make sure the basis has at least `k` eigenpairs.
    pub fn ensure_basis(&mut self, py: Python<'_>, k: usize) -> PyResult<()> {
        if self.prepared.as_ref().is_some_and(|s| s.basis.k() >= k) {
            return Ok(());
        }
        let (name, mesh) = (&self.name, &self.mesh);
        let s = py.detach(|| prepare(name, mesh, k)).map_err(pipeline_err)?;
        self.prepared = Some(s);
        Ok(())
    }

    /// Make sure the heat-method geodesics (Voronoi regions of the refinement) are prepared.
    pub fn ensure_geodesics(&mut self, py: Python<'_>) -> PyResult<()> {
        let name = self.name.clone();
        let s = self
            .prepared
            .as_mut()
            .ok_or_else(|| value_error(format!("{name}: no basis yet: call process(k) first")))?;
        if s.geodesics.is_none() {
            let mesh = &s.mesh;
            let g = py
                .detach(|| HeatGeodesics::new(mesh))
                .map_err(|e| pipeline_err(PipelineError::on(&name, e)))?;
            s.geodesics = Some(g);
        }
        Ok(())
    }
}

/// The mesh argument `obj` (a `TriMesh`), processed with at least `k` eigenpairs.
pub fn processed<'py>(
    py: Python<'py>,
    obj: &Bound<'py, Mesh>,
    k: usize,
) -> PyResult<PyRef<'py, Mesh>> {
    obj.try_borrow_mut().map_err(lib_err)?.ensure_basis(py, k)?;
    obj.try_borrow().map_err(lib_err)
}

/// Both mesh arguments (possibly the same object), processed with at least `k1` / `k2`
/// eigenpairs, borrowed for reading.
pub fn processed_pair<'py>(
    py: Python<'py>,
    a: &Bound<'py, Mesh>,
    b: &Bound<'py, Mesh>,
    k1: usize,
    k2: usize,
) -> PyResult<(PyRef<'py, Mesh>, PyRef<'py, Mesh>)> {
    a.try_borrow_mut().map_err(lib_err)?.ensure_basis(py, k1)?;
    b.try_borrow_mut().map_err(lib_err)?.ensure_basis(py, k2)?;
    Ok((
        a.try_borrow().map_err(lib_err)?,
        b.try_borrow().map_err(lib_err)?,
    ))
}

/// A functional map argument: real `(k2, k1)`, finite, as a faer matrix.
pub fn fmap_arg(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Mat<f64>> {
    let a = f64_array(obj, name)?;
    let (r, c) = expect_matrix(&a, name)?;
    if r == 0 || c == 0 {
        return Err(value_error(format!(
            "{name}: the functional map is empty ({r} x {c})"
        )));
    }
    crate::convert::check_finite(a.as_slice(), name, c)?;
    Ok(slice_to_mat(a.as_slice(), r, c))
}

/// A descriptor matrix argument for a shape of `n` vertices: real `(n, d)` (or `(n,)`), finite.
pub fn descriptor_arg(obj: &Bound<'_, PyAny>, name: &str, n: usize) -> PyResult<Mat<f64>> {
    let a = f64_array(obj, name)?;
    let (r, c) = match a.shape() {
        [r] => (*r, 1),
        [r, c] => (*r, *c),
        s => {
            return Err(value_error(format!(
                "{name}: expected an array of shape (n, d), got shape {}",
                crate::convert::shape_str(s)
            )))
        }
    };
    if r != n {
        return Err(value_error(format!(
            "{name} has {r} rows but the mesh has {n} vertices"
        )));
    }
    crate::convert::check_finite(a.as_slice(), name, c)?;
    Ok(slice_to_mat(a.as_slice(), r, c))
}

/// Landmark arguments: `None` (no landmark), `(p,)` (the same vertices on both shapes) or
/// `(p, 2)` (column 0 on shape 1, column 1 on shape 2), checked against `n1`, `n2`.
pub fn landmark_pairs(
    obj: Option<&Bound<'_, PyAny>>,
    n1: usize,
    n2: usize,
) -> PyResult<(Vec<usize>, Vec<usize>)> {
    let Some(obj) = obj else {
        return Ok((Vec::new(), Vec::new()));
    };
    let a = crate::convert::index_array(obj, "landmarks")?;
    let v = a.as_slice();
    let (l1, l2): (Vec<i64>, Vec<i64>) = match a.shape() {
        [_] => (v.to_vec(), v.to_vec()),
        [_, 2] => (
            v.iter().step_by(2).copied().collect(),
            v.iter().skip(1).step_by(2).copied().collect(),
        ),
        s => {
            return Err(value_error(format!(
                "landmarks: expected shape (p,) or (p, 2), got shape {}",
                crate::convert::shape_str(s)
            )))
        }
    };
    Ok((
        crate::convert::to_indices(&l1, "landmarks (shape 1)", n1, "shape 1")?,
        crate::convert::to_indices(&l2, "landmarks (shape 2)", n2, "shape 2")?,
    ))
}

/// `(L, 2)` landmark pairs as an int64 array.
pub fn landmarks_array<'py>(
    py: Python<'py>,
    l1: &[usize],
    l2: &[usize],
) -> PyResult<I64Matrix<'py>> {
    let pairs: Vec<[usize; 2]> = l1.iter().zip(l2).map(|(&a, &b)| [a, b]).collect();
    crate::convert::pairs_to_array(py, &pairs)
}

/// The descriptor protocol with `tofu match`'s checks (`--descriptor-k`, `--energies`,
/// `--energy-step`, `--sigma-factor`), named by the Python arguments.
pub fn descriptor_options(
    k_descr: i64,
    n_descr: i64,
    subsample_step: i64,
    sigma_factor: f64,
) -> PyResult<DescriptorOptions> {
    let k = count(k_descr, "k_descr")?;
    if k < 2 {
        return Err(value_error(format!("k_descr must be at least 2, got {k}")));
    }
    let n = count(n_descr, "n_descr")?;
    if n == 0 {
        return Err(value_error("n_descr must be at least 1"));
    }
    let step = count(subsample_step, "subsample_step")?;
    if step == 0 {
        return Err(value_error("subsample_step must be at least 1"));
    }
    if !(sigma_factor.is_finite() && sigma_factor > 0.0) {
        return Err(value_error(format!(
            "sigma_factor must be positive and finite, got {sigma_factor}"
        )));
    }
    Ok(DescriptorOptions {
        k,
        n_energies: n,
        step,
        sigma_factor,
        ..DescriptorOptions::default()
    })
}

/// The solve's weights with `tofu match`'s checks (`--w-desc`, `--w-lap`, `--w-comm`,
/// `--w-orient`), named by the Python (pyFM) arguments.
pub fn solve_options(
    k: (usize, usize),
    w_descr: f64,
    w_lap: f64,
    w_dcomm: f64,
    w_orient: f64,
) -> PyResult<SolveOptions> {
    for (name, w) in [
        ("w_descr", w_descr),
        ("w_lap", w_lap),
        ("w_dcomm", w_dcomm),
        ("w_orient", w_orient),
    ] {
        if !(w.is_finite() && w >= 0.0) {
            return Err(value_error(format!(
                "{name} must be non-negative and finite, got {w}"
            )));
        }
    }
    if w_descr + w_lap + w_dcomm + w_orient <= 0.0 {
        return Err(value_error(
            "w_descr, w_lap, w_dcomm, w_orient: at least one weight must be positive",
        ));
    }
    for (name, v) in [("k1", k.0), ("k2", k.1)] {
        if v < 2 {
            return Err(value_error(format!("{name} must be at least 2, got {v}")));
        }
    }
    Ok(SolveOptions {
        k1: k.0,
        k2: k.1,
        w_desc: w_descr,
        w_lap,
        w_comm: w_dcomm,
        w_orient,
        ..defaults().solve
    })
}

/// `K` as pyFM takes it: an int (k1 = k2) or a pair `(k1, k2)`.
pub fn map_size(obj: &Bound<'_, PyAny>) -> PyResult<(usize, usize)> {
    if let Ok(k) = obj.extract::<i64>() {
        let k = count(k, "K")?;
        return Ok((k, k));
    }
    let (a, b): (i64, i64) = obj
        .extract()
        .map_err(|_| value_error("K must be an int or a pair (k1, k2)"))?;
    Ok((count(a, "K[0]")?, count(b, "K[1]")?))
}

/// The topological refinement's settings from `method` (`topo`, `proj`, `topo+zoomout`,
/// `proj+zoomout`) and keyword arguments named as `tofu match --refine topo:KEY=VALUE`.
pub fn topo_settings(method: &str, settings: Option<&Bound<'_, PyDict>>) -> PyResult<TopoSettings> {
    // One vocabulary with the command line: each keyword is set from its text by
    // `TopoSettings::set`, so names, domains and messages are the CLI's.
    let mut t = TopoSettings::for_method(method).map_err(|e| value_error(e.to_string()))?;
    let Some(settings) = settings else {
        return Ok(t);
    };
    for (k, v) in settings.iter() {
        let key: String = k.extract()?;
        let text = if v.is_instance_of::<pyo3::types::PyBool>() {
            None
        } else if let Ok(i) = v.extract::<i64>() {
            Some(i.to_string())
        } else if let Ok(x) = v.extract::<f64>() {
            Some(x.to_string())
        } else {
            v.extract::<String>().ok()
        };
        let text = text.ok_or_else(|| {
            let shown = v.repr().map(|r| r.to_string()).unwrap_or_default();
            value_error(format!(
                "method '{method}': {key}={shown}: not a number or a name"
            ))
        })?;
        t.set(&key, &text)
            .map_err(|e| value_error(format!("method '{method}': {e}")))?;
    }
    Ok(t)
}

/// Run the topological refinement `t` from `fmap` between prepared shapes (geodesics included),
/// with the pair's `descriptors` (`n x 0` when there are none) and `landmarks`.
#[allow(clippy::too_many_arguments)]
pub fn run_topo(
    method: &str,
    t: TopoSettings,
    s1: &PreparedShape,
    s2: &PreparedShape,
    fmap: Mat<f64>,
    descriptors: Descriptors,
    landmarks: (Vec<usize>, Vec<usize>),
    options: &PipelineOptions,
) -> Result<(Mat<f64>, Vec<usize>), PipelineError> {
    let uses_descriptors =
        t.data > 0.0 || matches!(t.pick, Pick::Residual | Pick::Flip | Pick::Orient);
    if uses_descriptors && descriptors.d1.ncols() == 0 {
        return Err(PipelineError::Invalid(format!(
            "method '{method}': data > 0 and pick=1, flip or orient need the matching descriptors \
             (descr1, descr2; FunctionalMapping.preprocess computes them)"
        )));
    }
    let m = MethodSpec::Topo(t).build(method)?;
    let p2p = p2p_from_fmap(fmap.as_ref(), &s1.basis, &s2.basis)?;
    let pair = PairInput {
        shape1: s1,
        shape2: s2,
        init_fmap_12: fmap,
        init_p2p_21: p2p,
        landmarks1: landmarks.0,
        landmarks2: landmarks.1,
        descriptors,
        init_seconds: 0.0,
        options,
    };
    let out = m.run(&pair)?;
    Ok((out.fmap_12, out.p2p_21))
}

/// `(fmap_12, p2p_21)` as numpy arrays.
pub fn map_pair<'py>(
    py: Python<'py>,
    fmap: &Mat<f64>,
    p2p: &[usize],
) -> PyResult<(F64Matrix<'py>, Bound<'py, PyArray1<i64>>)> {
    Ok((mat_to_array(py, fmap)?, vec_index(py, p2p)))
}

/// The matching descriptors of a mesh: [WKS | WKM(l_1) | ... | WKM(l_L)] on pyFM's energy grid,
/// as `tofu match` computes them (Nogneng and Ovsjanikov 2017).
///
/// From the first k_descr eigenpairs of the unit-area basis: n_descr energies spread over the
/// log-spectrum shrunk by 2 sigma at both ends (pyFM's auto_WKS), sigma = sigma_factor
/// (e_max - e_min) / n_descr, every subsample_step-th energy kept (ceil(n_descr / step) columns
/// per block), the WKS then the wave kernel map of each landmark; every column scaled to unit
/// area-weighted norm on the unit-area shape (pyFM's add_descriptors normalisation).
///
/// Args:
///     mesh: a TriMesh (processed with the pipeline's basis size if it has no basis).
///     landmarks: vertex indices (p,), or None.
///     k_descr, n_descr, subsample_step, sigma_factor: the protocol (`tofu match`'s defaults:
///         pyFM's FAUST protocol with bandwidth factor 8 instead of its 7).
///
/// Returns:
///     float64 (n, c (1 + p)).
///
/// Raises:
///     ValueError: a landmark outside the mesh, bad settings.
#[pyfunction]
#[pyo3(signature = (mesh, landmarks = None, k_descr = defaults().descriptors.k as i64, n_descr = defaults().descriptors.n_energies as i64, subsample_step = defaults().descriptors.step as i64, sigma_factor = defaults().descriptors.sigma_factor))]
pub fn matching_descriptors<'py>(
    py: Python<'py>,
    mesh: &Bound<'py, Mesh>,
    landmarks: Option<&Bound<'py, PyAny>>,
    k_descr: i64,
    n_descr: i64,
    subsample_step: i64,
    sigma_factor: f64,
) -> PyResult<F64Matrix<'py>> {
    let options = descriptor_options(k_descr, n_descr, subsample_step, sigma_factor)?;
    let m = processed(py, mesh, defaults().basis_size().max(options.k))?;
    let n = m.mesh.n_vertices();
    let (l, _) = landmark_pairs(landmarks, n, n)?;
    let s = m.shape()?;
    let d = py
        .detach(|| descriptors_lib(&s.basis, &l, &options))
        .map_err(|e| pipeline_err(PipelineError::on(&s.name, e)))?;
    mat_to_array(py, &d)
}

/// The functional map fmap_12 (k2, k1) from descriptors (Nogneng and Ovsjanikov 2017, with the
/// orientation term of Ren et al. 2018), as `tofu match` solves it:
///
///     w_descr ||C F1 - F2||^2 + w_lap sum M_ij C_ij^2 + w_dcomm sum_j ||C X1_j - X2_j C||^2
///     + w_orient sum_j ||C O1_j - O2_j C||^2
///
/// with F1, F2 the reduced descriptors, M pyFM's resolvent Laplacian mask, X the descriptors'
/// multiplication operators and O their orientation operators; each term divided by pyFM's
/// canonical scale, the first column fixed to the constant's; solved exactly (dense normal
/// equations), not by L-BFGS-B as pyFM.
///
/// Args:
///     mesh1, mesh2: TriMesh objects (shape 1, shape 2).
///     descr1, descr2: descriptors (n1, d) and (n2, d), column j the same descriptor on both.
///     K: k1 = k2 (int) or (k1, k2).
///     w_descr, w_lap, w_dcomm, w_orient: the weights (`tofu match`'s defaults).
///
/// Returns:
///     float64 (k2, k1).
#[pyfunction]
#[pyo3(signature = (mesh1, mesh2, descr1, descr2, K = None, w_descr = defaults().solve.w_desc, w_lap = defaults().solve.w_lap, w_dcomm = defaults().solve.w_comm, w_orient = defaults().solve.w_orient))]
#[allow(non_snake_case, clippy::too_many_arguments)]
pub fn solve_fmap_12<'py>(
    py: Python<'py>,
    mesh1: &Bound<'py, Mesh>,
    mesh2: &Bound<'py, Mesh>,
    descr1: &Bound<'py, PyAny>,
    descr2: &Bound<'py, PyAny>,
    K: Option<&Bound<'py, PyAny>>,
    w_descr: f64,
    w_lap: f64,
    w_dcomm: f64,
    w_orient: f64,
) -> PyResult<F64Matrix<'py>> {
    let k = match K {
        Some(k) => map_size(k)?,
        None => (defaults().k, defaults().k),
    };
    let solve = solve_options(k, w_descr, w_lap, w_dcomm, w_orient)?;
    let need = defaults().basis_size();
    let (m1, m2) = processed_pair(py, mesh1, mesh2, need.max(k.0), need.max(k.1))?;
    let (s1, s2) = (m1.shape()?, m2.shape()?);
    let d = Descriptors {
        d1: descriptor_arg(descr1, "descr1", s1.mesh.n_vertices())?,
        d2: descriptor_arg(descr2, "descr2", s2.mesh.n_vertices())?,
    };
    let c = py
        .detach(|| fmap_12_from_shapes(&s1.mesh, &s1.basis, &s2.mesh, &s2.basis, &d, &solve))
        .map_err(fmap_err)?;
    mat_to_array(py, &c)
}

/// The initial map of `tofu match`: the matching descriptors with the given landmarks, or with
/// the shapes' tips (landmarks="auto", `tofu match --landmarks auto`, the default: the most
/// persistent maxima of the HKS, matched, the mirror ambiguity judged by the orientation score),
/// then the solve, all with `tofu match`'s defaults.
///
/// Args:
///     mesh1, mesh2: TriMesh objects (shape 1 = TARGET, shape 2 = SOURCE).
///     landmarks: "auto", None (no landmark), (p,) or (p, 2) vertex indices.
///
/// Returns:
///     (fmap_12 float64 (50, 50), p2p_21 int64 (n2,), landmarks int64 (L, 2) [on shape 1,
///     on shape 2]).
#[pyfunction]
#[pyo3(signature = (mesh1, mesh2, landmarks = None))]
#[allow(clippy::type_complexity)]
pub fn initial_map<'py>(
    py: Python<'py>,
    mesh1: &Bound<'py, Mesh>,
    mesh2: &Bound<'py, Mesh>,
    landmarks: Option<&Bound<'py, PyAny>>,
) -> PyResult<(F64Matrix<'py>, Bound<'py, PyArray1<i64>>, I64Matrix<'py>)> {
    let options = defaults();
    let need = options.basis_size();
    let (m1, m2) = processed_pair(py, mesh1, mesh2, need, need)?;
    let (s1, s2) = (m1.shape()?, m2.shape()?);
    let auto = landmarks
        .map(|l| l.extract::<String>().is_ok_and(|s| s == "auto"))
        .unwrap_or(false);
    let given = if auto {
        None
    } else {
        Some(landmark_pairs(
            landmarks,
            s1.mesh.n_vertices(),
            s2.mesh.n_vertices(),
        )?)
    };
    let pair = py
        .detach(|| {
            let lm = match &given {
                Some((a, b)) => tofu_pipeline::Landmarks::Given(a, b),
                None => tofu_pipeline::Landmarks::Tips,
            };
            tofu_pipeline::initial_map(s1, s2, lm, &options)
                .map(|p| (p.init_fmap_12, p.init_p2p_21, p.landmarks1, p.landmarks2))
        })
        .map_err(pipeline_err)?;
    let (f, p) = map_pair(py, &pair.0, &pair.1)?;
    Ok((f, p, landmarks_array(py, &pair.2, &pair.3)?))
}

/// The point map p2p_21 (n2,) of a functional map fmap_12 (k2, k1): for each vertex y of shape 2,
/// the vertex x of shape 1 minimising ||Phi2[y, :k2] - (Phi1[:, :k1] C^T)[x]|| (exact nearest
/// neighbour, ties to the smallest index); use_adj=True: minimising ||(Phi2 C)[y] - Phi1[x, :k1]||
/// (pyFM's adjoint conversion).
///
/// Returns:
///     int64 (n2,).
#[pyfunction]
#[pyo3(signature = (fmap_12, mesh1, mesh2, use_adj = false))]
pub fn p2p_21_from_fmap_12<'py>(
    py: Python<'py>,
    fmap_12: &Bound<'py, PyAny>,
    mesh1: &Bound<'py, Mesh>,
    mesh2: &Bound<'py, Mesh>,
    use_adj: bool,
) -> PyResult<Bound<'py, PyArray1<i64>>> {
    let c = fmap_arg(fmap_12, "fmap_12")?;
    let need = defaults().basis_size();
    let (m1, m2) = processed_pair(py, mesh1, mesh2, need, need)?;
    let (s1, s2) = (m1.shape()?, m2.shape()?);
    let p = py
        .detach(|| {
            if use_adj {
                p2p_21_from_fmap_12_adjoint(c.as_ref(), &s1.basis, &s2.basis)
            } else {
                p2p_from_fmap(c.as_ref(), &s1.basis, &s2.basis)
            }
        })
        .map_err(fmap_err)?;
    Ok(vec_index(py, &p))
}

/// The functional map fmap_12 = Phi2[:, :k2]^T A2 Phi1[p2p_21, :k1] (k2, k1) of a point map
/// p2p_21 (n2,) (entries in 0..n1).
///
/// Returns:
///     float64 (k2, k1).
#[pyfunction]
#[pyo3(signature = (p2p_21, mesh1, mesh2, k1 = defaults().k as i64, k2 = defaults().k as i64))]
pub fn fmap_12_from_p2p_21<'py>(
    py: Python<'py>,
    p2p_21: &Bound<'py, PyAny>,
    mesh1: &Bound<'py, Mesh>,
    mesh2: &Bound<'py, Mesh>,
    k1: i64,
    k2: i64,
) -> PyResult<F64Matrix<'py>> {
    let p = crate::eval::vertex_map(p2p_21, "p2p_21")?;
    let (k1, k2) = (count(k1, "k1")?, count(k2, "k2")?);
    let need = defaults().basis_size();
    let (m1, m2) = processed_pair(py, mesh1, mesh2, need, need)?;
    let (s1, s2) = (m1.shape()?, m2.shape()?);
    let c = py
        .detach(|| fmap_from_p2p(&p, &s1.basis, &s2.basis, k1, k2))
        .map_err(fmap_err)?;
    mat_to_array(py, &c)
}

/// ICP refinement of fmap_12 (Ovsjanikov et al. 2012), as `tofu match --refine icp`: nit times
/// p2p_21 from C, C from p2p_21, C replaced by the nearest matrix with orthonormal columns;
/// stops early when the point map no longer changes.
///
/// Returns:
///     (fmap_12 float64 (k2, k1), p2p_21 int64 (n2,)).
#[pyfunction]
#[pyo3(signature = (fmap_12, mesh1, mesh2, nit = IcpOptions::default().max_iter as i64))]
pub fn icp_refine<'py>(
    py: Python<'py>,
    fmap_12: &Bound<'py, PyAny>,
    mesh1: &Bound<'py, Mesh>,
    mesh2: &Bound<'py, Mesh>,
    nit: i64,
) -> PyResult<(F64Matrix<'py>, Bound<'py, PyArray1<i64>>)> {
    let c = fmap_arg(fmap_12, "fmap_12")?;
    let options = IcpOptions {
        max_iter: count(nit, "nit")?,
    };
    let need = defaults().basis_size();
    let (m1, m2) = processed_pair(py, mesh1, mesh2, need, need)?;
    let (s1, s2) = (m1.shape()?, m2.shape()?);
    let r = py
        .detach(|| icp_lib(c.as_ref(), &s1.basis, &s2.basis, &options))
        .map_err(fmap_err)?;
    map_pair(py, &r.fmap_12, &r.p2p_21)
}

/// The ZoomOut options: `nit` iterations of `step` (pyFM's), or with `nit=None` from the map's
/// size to the pipeline's `zoomout_to` (100, `tofu match --refine zoomout`).
pub fn zoomout_options(k1: usize, nit: Option<i64>, step: i64) -> PyResult<ZoomOutOptions> {
    let step = count(step, "step")?;
    if step == 0 {
        return Err(value_error("step must be at least 1"));
    }
    Ok(match nit {
        Some(n) => ZoomOutOptions {
            n_iter: count(n, "nit")?,
            step1: step,
            step2: step,
        },
        None => {
            let to = defaults().zoomout_to;
            let n_iter = to.saturating_sub(k1) / step;
            if n_iter == 0 {
                return Err(value_error(format!(
                    "ZoomOut from k = {k1} to zoomout_to = {to} would not change the map: give nit"
                )));
            }
            ZoomOutOptions {
                n_iter,
                step1: step,
                step2: step,
            }
        }
    })
}

/// ZoomOut refinement of fmap_12 (Melzi et al. 2019), pyFM's zoomout_refine: nit iterations,
/// each p2p_21 from C then C one step larger; nit=None grows the map to 100 x 100 (`tofu match
/// --refine zoomout`). The bases must hold the final size.
///
/// Returns:
///     (fmap_12 float64 (k2 + nit step, k1 + nit step), p2p_21 int64 (n2,)).
#[pyfunction]
#[pyo3(signature = (fmap_12, mesh1, mesh2, nit = None, step = 1))]
pub fn zoomout_refine<'py>(
    py: Python<'py>,
    fmap_12: &Bound<'py, PyAny>,
    mesh1: &Bound<'py, Mesh>,
    mesh2: &Bound<'py, Mesh>,
    nit: Option<i64>,
    step: i64,
) -> PyResult<(F64Matrix<'py>, Bound<'py, PyArray1<i64>>)> {
    let c = fmap_arg(fmap_12, "fmap_12")?;
    let options = zoomout_options(c.nrows().max(c.ncols()), nit, step)?;
    let need = defaults().basis_size();
    let (m1, m2) = processed_pair(py, mesh1, mesh2, need, need)?;
    let (s1, s2) = (m1.shape()?, m2.shape()?);
    let r = py
        .detach(|| zoomout_lib(c.as_ref(), &s1.basis, &s2.basis, &options))
        .map_err(fmap_err)?;
    map_pair(py, &r.fmap_12, &r.p2p_21)
}

/// The paper's topological refinement of fmap_12 (Poulenard, Skraba and Ovsjanikov 2018,
/// section 7.4) and its variants, as `tofu match --refine METHOD:KEY=VALUE...`.
///
/// method "topo": rounds of random geodesic Voronoi regions on shape 1 (the TARGET), L-BFGS on
/// the continuity energy of their images with the constant column fixed, then C -> p2p -> C;
/// "proj": the same rounds without the energy (the ablation); "topo+zoomout", "proj+zoomout":
/// followed by ZoomOut to 100. The settings are the CLI's, as keyword arguments: seed, rounds
/// (5), regions (5), iters (12), data, lap, prox (weights, 0), cw (1), energy ("persist", "cont",
/// "cont_w2"), carrier ("target", "source", "both"), sampling ("random", "fps"), conversion
/// ("nearest", "adjoint"), pick (0, 1, "class", "flip", "orient", "energy"), draws (1).
/// data > 0 and pick=1, "flip" or "orient" need the matching descriptors descr1, descr2.
///
/// Returns:
///     (fmap_12 float64, p2p_21 int64 (n2,)).
#[pyfunction]
#[pyo3(signature = (fmap_12, mesh1, mesh2, descr1 = None, descr2 = None, method = "topo", **settings))]
#[allow(clippy::too_many_arguments)]
pub fn topo_refine<'py>(
    py: Python<'py>,
    fmap_12: &Bound<'py, PyAny>,
    mesh1: &Bound<'py, Mesh>,
    mesh2: &Bound<'py, Mesh>,
    descr1: Option<&Bound<'py, PyAny>>,
    descr2: Option<&Bound<'py, PyAny>>,
    method: &str,
    settings: Option<&Bound<'py, PyDict>>,
) -> PyResult<(F64Matrix<'py>, Bound<'py, PyArray1<i64>>)> {
    let t = topo_settings(method, settings)?;
    let c = fmap_arg(fmap_12, "fmap_12")?;
    let options = defaults();
    let need = options.basis_size();
    for m in [mesh1, mesh2] {
        let mut r = m.try_borrow_mut().map_err(lib_err)?;
        r.ensure_basis(py, need)?;
        r.ensure_geodesics(py)?;
    }
    let (m1, m2) = (
        mesh1.try_borrow().map_err(lib_err)?,
        mesh2.try_borrow().map_err(lib_err)?,
    );
    let (s1, s2) = (m1.shape()?, m2.shape()?);
    let (n1, n2) = (s1.mesh.n_vertices(), s2.mesh.n_vertices());
    let d = match (descr1, descr2) {
        (Some(a), Some(b)) => Descriptors {
            d1: descriptor_arg(a, "descr1", n1)?,
            d2: descriptor_arg(b, "descr2", n2)?,
        },
        (None, None) => Descriptors {
            d1: Mat::zeros(n1, 0),
            d2: Mat::zeros(n2, 0),
        },
        _ => return Err(value_error("give both descr1 and descr2, or neither")),
    };
    let (f, p) = py
        .detach(|| run_topo(method, t, s1, s2, c, d, (Vec::new(), Vec::new()), &options))
        .map_err(pipeline_err)?;
    map_pair(py, &f, &p)
}
