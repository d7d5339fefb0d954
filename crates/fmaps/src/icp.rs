//! ICP refinement of a functional map (Ovsjanikov et al. 2012, section 6.1).
//!
//! Each iteration: `p2p_21` from `C` ([`crate::convert::p2p_21_from_fmap_12`]), `C' = Phi2^+ Pi_21
//! Phi1` ([`crate::convert::fmap_12_from_p2p_21`]), then `C` is replaced by the nearest matrix with
//! orthonormal rows or columns, `U I_{k2 x k1} V^T` for the SVD `C' = U S V^T` (faer). For a square
//! `C` this is the nearest orthogonal matrix (an isometry preserves the L2 inner product, so its map
//! is orthogonal); for a rectangular one (`k2 != k1`) it keeps the singular vectors and sets the
//! `min(k1, k2)` singular values to 1, the nearest partial isometry. The loop stops after
//! `max_iter` iterations or as soon as the point map is the same as at the previous iteration.
//!
//! Cost per iteration: one conversion (`2 n1 n2 k2` flops of nearest-neighbour search dominate)
//! plus `2 n2 k1 k2` and an SVD of `k2 x k1`.

use crate::convert::{fmap_from_p2p_into, p2p_from_fmap_into, Embedding, SearchPlan};
use crate::FmapError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use tofu_geometry::eigen::Eigenbasis;

/// Options of [`icp_refine`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct IcpOptions {
    /// Maximum number of iterations (default 10).
    pub max_iter: usize,
}

impl Default for IcpOptions {
    fn default() -> Self {
        IcpOptions { max_iter: 10 }
    }
}

/// The result of [`icp_refine`].
#[derive(Clone, Debug)]
pub struct IcpResult {
    /// The refined map `fmap_12`, same size `k2 x k1` as the input, orthonormal rows/columns.
    pub fmap_12: Mat<f64>,
    /// The point map `p2p_21` of the refined `fmap_12` (length `n2`).
    pub p2p_21: Vec<usize>,
    /// Iterations run.
    pub iterations: usize,
    /// Whether the loop stopped because the point map stopped changing.
    pub converged: bool,
}

/// The nearest matrix with orthonormal rows or columns to `c` (`k2 x k1`): `U I V^T` with
/// `c = U S V^T`. Cost `O(k1 k2 min(k1, k2))`.
///
/// # Errors
/// [`FmapError::Numerical`] if the SVD fails to converge (non-finite input).
pub fn nearest_orthonormal(c: MatRef<'_, f64>) -> Result<Mat<f64>, FmapError> {
    let svd = c
        .thin_svd()
        .map_err(|e| FmapError::Numerical(format!("SVD of the functional map failed: {e:?}")))?;
    let mut out = Mat::zeros(c.nrows(), c.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        svd.U(),
        svd.V().transpose(),
        1.0,
        Par::Seq,
    );
    Ok(out)
}

/// ICP refinement of `fmap_12` (`k2 x k1`) between `basis1` and `basis2` (module doc).
///
/// # Errors
/// [`FmapError::Dimension`] if `fmap_12` is empty or larger than the bases; those of the
/// conversions and of [`nearest_orthonormal`].
pub fn icp_refine(
    fmap_12: MatRef<'_, f64>,
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
    options: &IcpOptions,
) -> Result<IcpResult, FmapError> {
    let (k2, k1) = (fmap_12.nrows(), fmap_12.ncols());
    if k1 == 0 || k1 > basis1.k() || k2 == 0 || k2 > basis2.k() {
        return Err(FmapError::Dimension(format!(
            "icp: fmap_12 is {k2} x {k1} but bases have {} and {} functions",
            basis1.k(),
            basis2.k()
        )));
    }
    let phi1 = basis1.vectors.as_ref().subcols(0, k1);
    let phi2 = basis2.vectors.as_ref().subcols(0, k2);
    let (mut emb, mut gather, mut c_new) =
        (Embedding::default(), Mat::zeros(0, 0), Mat::zeros(0, 0));
    let mut c = fmap_12.to_owned();
    let plan = SearchPlan::new(phi1, phi2)?;
    let mut p2p = p2p_from_fmap_into(c.as_ref(), phi1, phi2, &mut emb, Some(&plan), None)?;
    let mut iterations = 0;
    let mut converged = false;
    while iterations < options.max_iter {
        fmap_from_p2p_into(&p2p, phi1, phi2, &basis2.mass, &mut gather, &mut c_new);
        c = nearest_orthonormal(c_new.as_ref())?;
        iterations += 1;
        let next = p2p_from_fmap_into(c.as_ref(), phi1, phi2, &mut emb, Some(&plan), Some(&p2p))?;
        let same = next == p2p;
        p2p = next;
        if same {
            converged = true;
            break;
        }
    }
    Ok(IcpResult {
        fmap_12: c,
        p2p_21: p2p,
        iterations,
        converged,
    })
}
