//! `FunctionalMapping`: pyFM's class of the same name over tofu's pipeline
//! ([`tofu_pipeline`]: prepared shapes, the initial map with given landmarks or the tips, ICP,
//! ZoomOut and the topological refinement with the CLI's settings).

use crate::convert::{fmap_err, lib_err, mat_to_array, value_error, vec_index, F64Matrix};
use crate::fmaps::{
    defaults, descriptor_arg, descriptor_options, fmap_arg, landmark_pairs, landmarks_array,
    map_size, pipeline_err, processed_pair, run_topo, solve_options, topo_settings,
    zoomout_options, Mesh,
};
use crate::mesh::count;
use faer::Mat;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use tofu_fmaps::convert::{p2p_21_from_fmap_12, p2p_21_from_fmap_12_adjoint};
use tofu_fmaps::descriptors::matching_descriptors;
use tofu_fmaps::icp::{icp_refine, IcpOptions};
use tofu_fmaps::solve::{fmap_12_from_shapes, Descriptors};
use tofu_fmaps::zoomout::zoomout_refine;
use tofu_pipeline::{initial_map, Landmarks, PipelineOptions};

/// A functional map between two meshes, shaped like pyFM's FunctionalMapping.
///
///     model = FunctionalMapping(mesh1, mesh2)      # TriMesh objects (shared, not copied)
///     model.preprocess(landmarks=[4661])           # bases and descriptors
///     model.fit()                                  # sets model.FM_12
///     p2p_21 = model.get_p2p()
///     p2p_zo = model.get_p2p(model.zoomout_refine())
///     p2p_topo = model.get_p2p(model.topo_refine(rounds=5, pick="orient"))
///
/// Directions are pyFM's: FM_12 is (k2, k1) and carries functions on mesh1 to mesh2; p2p_21 has
/// one entry per vertex of mesh2, its vertex on mesh1. For `tofu match SOURCE TARGET`, mesh1 is
/// the TARGET and mesh2 the SOURCE. Every default is `tofu match`'s (pyFM's FAUST protocol with
/// the orientation term and the bandwidth factor 8 chosen on FAUST validation pairs); the solve
/// is exact (dense normal equations) instead of pyFM's L-BFGS-B, so `optinit`, `factr` and
/// `pgtol` are accepted and ignored. The refinements return a new map and leave FM_12 as it is;
/// get_p2p of a map a refinement just returned costs nothing (its point map is kept).
#[pyclass(module = "tofu_shapes")]
pub struct FunctionalMapping {
    mesh1: Py<Mesh>,
    mesh2: Py<Mesh>,
    options: PipelineOptions,
    k: Option<(usize, usize)>,
    descriptors: Option<Descriptors>,
    landmarks: (Vec<usize>, Vec<usize>),
    fmap: Option<Mat<f64>>,
    last: Option<(Mat<f64>, Vec<usize>)>,
}

impl FunctionalMapping {
    fn meshes<'py>(
        &self,
        py: Python<'py>,
        k1: usize,
        k2: usize,
    ) -> PyResult<(PyRef<'py, Mesh>, PyRef<'py, Mesh>)> {
        processed_pair(py, self.mesh1.bind(py), self.mesh2.bind(py), k1, k2)
    }

    /// The basis size every step needs.
    fn need(&self) -> usize {
        let (k1, k2) = self.k.unwrap_or((self.options.k, self.options.k));
        self.options.basis_size().max(k1).max(k2)
    }

    /// `FM`, or `FM_12` when `FM` is None.
    fn map_or_fitted(&self, fm: Option<&Bound<'_, PyAny>>) -> PyResult<Mat<f64>> {
        match fm {
            Some(f) if !f.is_none() => fmap_arg(f, "FM"),
            _ => self
                .fmap
                .clone()
                .ok_or_else(|| value_error("No FM available: run fit() first or pass an FM")),
        }
    }

    fn remember<'py>(
        &mut self,
        py: Python<'py>,
        fmap: Mat<f64>,
        p2p: Vec<usize>,
    ) -> PyResult<F64Matrix<'py>> {
        let out = mat_to_array(py, &fmap)?;
        self.last = Some((fmap, p2p));
        Ok(out)
    }

    fn descriptors_or_empty(&self, n1: usize, n2: usize) -> Descriptors {
        self.descriptors.clone().unwrap_or_else(|| Descriptors {
            d1: Mat::zeros(n1, 0),
            d2: Mat::zeros(n2, 0),
        })
    }
}

#[pymethods]
impl FunctionalMapping {
    #[new]
    fn py_new(mesh1: Py<Mesh>, mesh2: Py<Mesh>) -> Self {
        FunctionalMapping {
            mesh1,
            mesh2,
            options: defaults(),
            k: None,
            descriptors: None,
            landmarks: (Vec::new(), Vec::new()),
            fmap: None,
            last: None,
        }
    }

    /// Compute both bases and the matching descriptors (pyFM's preprocess, with `tofu match`'s
    /// protocol as the defaults).
    ///
    /// Args:
    ///     n_ev: the map's size for fit(), int or (k1, k2) (pyFM's older argument); default 50.
    ///     n_descr: energies of the WKS grid, which set its bandwidth (pyFM's n_descr).
    ///     descr_type: "WKS" (the WKS and the wave kernel maps of the landmarks), or None (no
    ///         descriptors: give them with add_descriptors).
    ///     landmarks: None (no landmark), vertex indices (p,) (the same on both meshes) or (p, 2)
    ///         (column 0 on mesh1, column 1 on mesh2), or "auto": the shapes' tips, matched and
    ///         judged by the orientation score (`tofu match --landmarks auto`; chosen with the
    ///         solve's default weights).
    ///     subsample_step: keep every subsample_step-th energy (ceil(n_descr / step) columns per
    ///         block).
    ///     k_process: eigenpairs per basis; None: enough for fit, ZoomOut to 100 and k_descr.
    ///     k_descr: eigenpairs the descriptors are computed from.
    ///     sigma_factor: WKS bandwidth factor (pyFM: 7).
    ///     verbose: accepted for pyFM compatibility.
    ///
    /// Returns:
    ///     self.
    #[pyo3(signature = (n_ev = None, n_descr = defaults().descriptors.n_energies as i64, descr_type = Some("WKS"), landmarks = None, subsample_step = defaults().descriptors.step as i64, k_process = None, k_descr = defaults().descriptors.k as i64, sigma_factor = defaults().descriptors.sigma_factor, verbose = false))]
    #[allow(clippy::too_many_arguments)]
    fn preprocess<'py>(
        mut slf: PyRefMut<'py, Self>,
        py: Python<'py>,
        n_ev: Option<&Bound<'py, PyAny>>,
        n_descr: i64,
        descr_type: Option<&str>,
        landmarks: Option<&Bound<'py, PyAny>>,
        subsample_step: i64,
        k_process: Option<i64>,
        k_descr: i64,
        sigma_factor: f64,
        verbose: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let _ = verbose;
        slf.options.descriptors =
            descriptor_options(k_descr, n_descr, subsample_step, sigma_factor)?;
        if let Some(k) = n_ev {
            slf.k = Some(map_size(k)?);
        }
        let need = match k_process {
            Some(k) => count(k, "k_process")?.max(slf.options.descriptors.k),
            None => slf.need(),
        };
        match descr_type {
            None => return Ok(slf),
            Some("WKS") => {}
            Some(other) => {
                return Err(value_error(format!(
                    "descr_type must be \"WKS\" or None, not \"{other}\" (tofu's matching \
                     descriptors are the WKS and the wave kernel maps of the landmarks; give \
                     others with add_descriptors)"
                )))
            }
        }
        let (m1, m2) = slf.meshes(py, need, need)?;
        let (s1, s2) = (m1.shape()?, m2.shape()?);
        let auto = landmarks
            .map(|l| l.extract::<String>().is_ok_and(|s| s == "auto"))
            .unwrap_or(false);
        let options = slf.options.clone();
        let (l1, l2, d) = if auto {
            py.detach(|| initial_map(s1, s2, Landmarks::Tips, &options))
                .map(|p| (p.landmarks1, p.landmarks2, p.descriptors))
                .map_err(pipeline_err)?
        } else {
            let (l1, l2) = landmark_pairs(landmarks, s1.mesh.n_vertices(), s2.mesh.n_vertices())?;
            let d = py
                .detach(|| -> Result<Descriptors, tofu_pipeline::PipelineError> {
                    let on = tofu_pipeline::PipelineError::on;
                    Ok(Descriptors {
                        d1: matching_descriptors(&s1.basis, &l1, &options.descriptors)
                            .map_err(|e| on(&s1.name, e))?,
                        d2: matching_descriptors(&s2.basis, &l2, &options.descriptors)
                            .map_err(|e| on(&s2.name, e))?,
                    })
                })
                .map_err(pipeline_err)?;
            (l1, l2, d)
        };
        drop((m1, m2));
        slf.descriptors = Some(d);
        slf.landmarks = (l1, l2);
        Ok(slf)
    }

    /// Append descriptors (n1, p) and (n2, p) (pyFM's add_descriptors); normalize=True scales
    /// each column to unit norm in the unit-area mass (as the matching descriptors are).
    /// Returns self.
    #[pyo3(signature = (descr1, descr2, normalize = true))]
    fn add_descriptors<'py>(
        mut slf: PyRefMut<'py, Self>,
        py: Python<'py>,
        descr1: &Bound<'py, PyAny>,
        descr2: &Bound<'py, PyAny>,
        normalize: bool,
    ) -> PyResult<PyRefMut<'py, Self>> {
        let need = slf.need();
        let (m1, m2) = slf.meshes(py, need, need)?;
        let (s1, s2) = (m1.shape()?, m2.shape()?);
        let mut d1 = descriptor_arg(descr1, "descr1", s1.mesh.n_vertices())?;
        let mut d2 = descriptor_arg(descr2, "descr2", s2.mesh.n_vertices())?;
        if d1.ncols() != d2.ncols() {
            return Err(value_error(format!(
                "descr1 and descr2 must have the same number of columns, got {} and {}",
                d1.ncols(),
                d2.ncols()
            )));
        }
        if normalize {
            tofu_geometry::descriptors::normalize_columns(&mut d1, &s1.basis.mass)
                .map_err(lib_err)?;
            tofu_geometry::descriptors::normalize_columns(&mut d2, &s2.basis.mass)
                .map_err(lib_err)?;
        }
        let (n1, n2) = (s1.mesh.n_vertices(), s2.mesh.n_vertices());
        drop((m1, m2));
        let old = slf.descriptors_or_empty(n1, n2);
        let cat = |a: &Mat<f64>, b: &Mat<f64>| {
            Mat::from_fn(a.nrows(), a.ncols() + b.ncols(), |i, j| {
                if j < a.ncols() {
                    a[(i, j)]
                } else {
                    b[(i, j - a.ncols())]
                }
            })
        };
        slf.descriptors = Some(Descriptors {
            d1: cat(&old.d1, &d1),
            d2: cat(&old.d2, &d2),
        });
        Ok(slf)
    }

    /// Solve for FM_12 (pyFM's fit), the Nogneng-Ovsjanikov energy with the orientation term,
    /// exactly (see solve_fmap_12 for the energy). Calls preprocess() first if there are no
    /// descriptors.
    ///
    /// Args:
    ///     K: k1 = k2 (int) or (k1, k2); None: preprocess's n_ev, else 50.
    ///     w_descr, w_lap, w_dcomm, w_orient: the weights (`tofu match`'s defaults).
    ///     optinit, verbose: accepted for pyFM compatibility (the solve is exact).
    #[pyo3(signature = (K = None, w_descr = defaults().solve.w_desc, w_lap = defaults().solve.w_lap, w_dcomm = defaults().solve.w_comm, w_orient = defaults().solve.w_orient, optinit = "zeros", verbose = false))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn fit<'py>(
        mut slf: PyRefMut<'py, Self>,
        py: Python<'py>,
        K: Option<&Bound<'py, PyAny>>,
        w_descr: f64,
        w_lap: f64,
        w_dcomm: f64,
        w_orient: f64,
        optinit: &str,
        verbose: bool,
    ) -> PyResult<()> {
        let _ = verbose;
        if !["zeros", "identity", "random"].contains(&optinit) {
            return Err(value_error(format!(
                "optinit must be \"zeros\", \"identity\" or \"random\", got \"{optinit}\""
            )));
        }
        if let Some(k) = K {
            slf.k = Some(map_size(k)?);
        }
        let k = slf.k.unwrap_or((slf.options.k, slf.options.k));
        let solve = solve_options(k, w_descr, w_lap, w_dcomm, w_orient)?;
        if slf.descriptors.is_none() {
            slf = FunctionalMapping::preprocess(
                slf,
                py,
                None,
                defaults().descriptors.n_energies as i64,
                Some("WKS"),
                None,
                defaults().descriptors.step as i64,
                None,
                defaults().descriptors.k as i64,
                defaults().descriptors.sigma_factor,
                false,
            )?;
        }
        let need = slf.need();
        let (m1, m2) = slf.meshes(py, need, need)?;
        let (s1, s2) = (m1.shape()?, m2.shape()?);
        let d = slf.descriptors.as_ref().expect("computed above");
        let c = py
            .detach(|| fmap_12_from_shapes(&s1.mesh, &s1.basis, &s2.mesh, &s2.basis, d, &solve))
            .map_err(fmap_err)?;
        drop((m1, m2));
        slf.options.solve = solve;
        slf.fmap = Some(c);
        Ok(())
    }

    /// The point map p2p_21 (n2,) int64 of FM (default FM_12): for each vertex of mesh2 its
    /// nearest vertex of mesh1 in the spectral embedding (use_adj=True: the adjoint conversion).
    /// n_jobs is accepted for pyFM compatibility (the search uses every core).
    #[pyo3(signature = (FM = None, use_adj = false, n_jobs = None))]
    #[allow(non_snake_case)]
    fn get_p2p<'py>(
        &self,
        py: Python<'py>,
        FM: Option<&Bound<'py, PyAny>>,
        use_adj: bool,
        n_jobs: Option<i64>,
    ) -> PyResult<Bound<'py, PyArray1<i64>>> {
        let _ = n_jobs;
        let c = self.map_or_fitted(FM)?;
        if !use_adj {
            if let Some((f, p)) = &self.last {
                if *f == c {
                    return Ok(vec_index(py, p));
                }
            }
        }
        let need = self.need();
        let (m1, m2) = self.meshes(py, need, need)?;
        let (s1, s2) = (m1.shape()?, m2.shape()?);
        let p = py
            .detach(|| {
                if use_adj {
                    p2p_21_from_fmap_12_adjoint(c.as_ref(), &s1.basis, &s2.basis)
                } else {
                    p2p_21_from_fmap_12(c.as_ref(), &s1.basis, &s2.basis)
                }
            })
            .map_err(fmap_err)?;
        Ok(vec_index(py, &p))
    }

    /// ICP refinement of FM (default FM_12), `tofu match --refine icp`: at most nit iterations,
    /// stopping when the point map no longer changes. tol and n_jobs are accepted for pyFM
    /// compatibility; use_adj=True is refused (tofu's ICP uses the direct conversion).
    ///
    /// Returns:
    ///     the refined map, float64 (k2, k1).
    #[pyo3(signature = (FM = None, nit = IcpOptions::default().max_iter as i64, tol = None, use_adj = false, n_jobs = None, verbose = false))]
    #[allow(non_snake_case, clippy::too_many_arguments)]
    fn icp_refine<'py>(
        &mut self,
        py: Python<'py>,
        FM: Option<&Bound<'py, PyAny>>,
        nit: i64,
        tol: Option<f64>,
        use_adj: bool,
        n_jobs: Option<i64>,
        verbose: bool,
    ) -> PyResult<F64Matrix<'py>> {
        let _ = (tol, n_jobs, verbose);
        if use_adj {
            return Err(value_error(
                "use_adj=True is not supported: tofu's ICP converts with the direct nearest \
                 neighbours",
            ));
        }
        let c = self.map_or_fitted(FM)?;
        let options = IcpOptions {
            max_iter: count(nit, "nit")?,
        };
        let need = self.need();
        let (m1, m2) = self.meshes(py, need, need)?;
        let (s1, s2) = (m1.shape()?, m2.shape()?);
        let r = py
            .detach(|| icp_refine(c.as_ref(), &s1.basis, &s2.basis, &options))
            .map_err(fmap_err)?;
        drop((m1, m2));
        self.remember(py, r.fmap_12, r.p2p_21)
    }

    /// ZoomOut refinement of FM (default FM_12), pyFM's zoomout_refine: nit iterations of step;
    /// nit=None grows the map to 100 (`tofu match --refine zoomout`). subsample (pyFM's
    /// farthest-point subsampling) is refused: tofu searches all vertices (pruned exact search).
    ///
    /// Returns:
    ///     the refined map, float64 (k2 + nit step, k1 + nit step).
    #[pyo3(signature = (FM = None, nit = None, step = 1, subsample = None, verbose = false))]
    #[allow(non_snake_case)]
    fn zoomout_refine<'py>(
        &mut self,
        py: Python<'py>,
        FM: Option<&Bound<'py, PyAny>>,
        nit: Option<i64>,
        step: i64,
        subsample: Option<&Bound<'py, PyAny>>,
        verbose: bool,
    ) -> PyResult<F64Matrix<'py>> {
        let _ = verbose;
        if subsample.is_some_and(|s| !s.is_none()) {
            return Err(value_error(
                "subsample is not supported: tofu's ZoomOut uses every vertex",
            ));
        }
        let c = self.map_or_fitted(FM)?;
        let options = zoomout_options(c.nrows().max(c.ncols()), nit, step)?;
        let need = self.need();
        let (m1, m2) = self.meshes(py, need, need)?;
        let (s1, s2) = (m1.shape()?, m2.shape()?);
        let r = py
            .detach(|| zoomout_refine(c.as_ref(), &s1.basis, &s2.basis, &options))
            .map_err(fmap_err)?;
        drop((m1, m2));
        self.remember(py, r.fmap_12, r.p2p_21)
    }

    /// The paper's topological refinement of FM (default FM_12), `tofu match --refine
    /// METHOD:KEY=VALUE...`, with the settings as keyword arguments (see the module function
    /// topo_refine for the methods and settings). The descriptors of preprocess() serve the data
    /// term and the picks.
    ///
    /// Returns:
    ///     the refined map, float64.
    #[pyo3(signature = (FM = None, method = "topo", **settings))]
    #[allow(non_snake_case)]
    fn topo_refine<'py>(
        &mut self,
        py: Python<'py>,
        FM: Option<&Bound<'py, PyAny>>,
        method: &str,
        settings: Option<&Bound<'py, PyDict>>,
    ) -> PyResult<F64Matrix<'py>> {
        let t = topo_settings(method, settings)?;
        let c = self.map_or_fitted(FM)?;
        let need = self.need();
        for m in [&self.mesh1, &self.mesh2] {
            let mut r = m.bind(py).try_borrow_mut().map_err(lib_err)?;
            r.ensure_basis(py, need)?;
            r.ensure_geodesics(py)?;
        }
        let (m1, m2) = self.meshes(py, need, need)?;
        let (s1, s2) = (m1.shape()?, m2.shape()?);
        let d = self.descriptors_or_empty(s1.mesh.n_vertices(), s2.mesh.n_vertices());
        let (landmarks, options) = (self.landmarks.clone(), self.options.clone());
        let (f, p) = py
            .detach(|| run_topo(method, t, s1, s2, c, d, landmarks, &options))
            .map_err(pipeline_err)?;
        drop((m1, m2));
        self.remember(py, f, p)
    }

    /// The functional map set by fit() (float64 (k2, k1)), or None; may be set.
    #[getter(FM_12)]
    fn get_fm_12<'py>(&self, py: Python<'py>) -> PyResult<Option<F64Matrix<'py>>> {
        self.fmap.as_ref().map(|c| mat_to_array(py, c)).transpose()
    }

    #[setter(FM_12)]
    fn set_fm_12(&mut self, value: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        self.fmap = match value {
            Some(v) if !v.is_none() => Some(fmap_arg(v, "FM_12")?),
            _ => None,
        };
        Ok(())
    }

    /// The first mesh (shape 1).
    #[getter]
    fn mesh1(&self, py: Python<'_>) -> Py<Mesh> {
        self.mesh1.clone_ref(py)
    }

    /// The second mesh (shape 2).
    #[getter]
    fn mesh2(&self, py: Python<'_>) -> Py<Mesh> {
        self.mesh2.clone_ref(py)
    }

    /// The descriptors of mesh1, float64 (n1, p), or None.
    #[getter]
    fn descr1<'py>(&self, py: Python<'py>) -> PyResult<Option<F64Matrix<'py>>> {
        self.descriptors
            .as_ref()
            .map(|d| mat_to_array(py, &d.d1))
            .transpose()
    }

    /// The descriptors of mesh2, float64 (n2, p), or None.
    #[getter]
    fn descr2<'py>(&self, py: Python<'py>) -> PyResult<Option<F64Matrix<'py>>> {
        self.descriptors
            .as_ref()
            .map(|d| mat_to_array(py, &d.d2))
            .transpose()
    }

    /// The landmark pairs of the descriptors, int64 (L, 2) [on mesh1, on mesh2].
    #[getter]
    fn landmarks<'py>(&self, py: Python<'py>) -> PyResult<crate::convert::I64Matrix<'py>> {
        landmarks_array(py, &self.landmarks.0, &self.landmarks.1)
    }

    /// Columns of FM_12 (the basis size on mesh1).
    #[getter]
    fn k1(&self) -> usize {
        self.fmap
            .as_ref()
            .map_or(self.k.map_or(self.options.k, |k| k.0), |c| c.ncols())
    }

    /// Rows of FM_12 (the basis size on mesh2).
    #[getter]
    fn k2(&self) -> usize {
        self.fmap
            .as_ref()
            .map_or(self.k.map_or(self.options.k, |k| k.1), |c| c.nrows())
    }

    /// Whether fit() has set FM_12.
    #[getter]
    fn fitted(&self) -> bool {
        self.fmap.is_some()
    }

    /// Whether both meshes have a basis.
    #[getter]
    fn has_spectral(&self, py: Python<'_>) -> bool {
        self.mesh1.bind(py).borrow().prepared.is_some()
            && self.mesh2.bind(py).borrow().prepared.is_some()
    }
}
