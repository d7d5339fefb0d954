//! ZoomOut refinement (Melzi et al. 2019).
//!
//! From `C = fmap_12` of size `k2 x k1`, each iteration computes `p2p_21` from `C`
//! ([`crate::convert::p2p_21_from_fmap_12`]) and then the map one step larger,
//! `C = Phi2[:, :k2 + s]^+ Pi_21 Phi1[:, :k1 + s]`, until `n_iter` iterations are done; the final
//! point map is that of the final `C`. This is pyFM's `zoomout_refine` (same order of operations;
//! pyFM uses the pseudo-inverse `Phi2^T A2` when `A2` is given, as here). No orthogonalisation, no
//! energy.
//!
//! # Cost
//! Iteration `t` (sizes `k1_t, k2_t`) costs `2 n1 k1_t k2_t` (embedding) + `2 n1 n2 k2_t` (exact
//! nearest neighbours, [`crate::nearest`], the dominant term) + `2 n2 k1_{t+1} k2_{t+1}`
//! (conversion) flops. Buffers (embedding, gather, maps) are allocated once and reused.

use crate::convert::{fmap_from_p2p_into, p2p_from_fmap_into, Embedding, SearchPlan};
use crate::FmapError;
use faer::{Mat, MatRef};
use tofu_geometry::eigen::Eigenbasis;

/// Options of [`zoomout_refine`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ZoomOutOptions {
    /// Number of iterations (default 10): the final map is `(k2 + n_iter s2) x (k1 + n_iter s1)`.
    pub n_iter: usize,
    /// Size increase on shape 1 per iteration (default 1).
    pub step1: usize,
    /// Size increase on shape 2 per iteration (default 1).
    pub step2: usize,
}

impl Default for ZoomOutOptions {
    fn default() -> Self {
        ZoomOutOptions {
            n_iter: 10,
            step1: 1,
            step2: 1,
        }
    }
}

impl ZoomOutOptions {
    /// Options that grow a square map from `k0` to `k_final` one function at a time.
    pub fn from_to(k0: usize, k_final: usize) -> ZoomOutOptions {
        ZoomOutOptions {
            n_iter: k_final.saturating_sub(k0),
            step1: 1,
            step2: 1,
        }
    }
}

/// The result of [`zoomout_refine`].
#[derive(Clone, Debug)]
pub struct ZoomOutResult {
    /// The final map `fmap_12`, `(k2 + n_iter step2) x (k1 + n_iter step1)`.
    pub fmap_12: Mat<f64>,
    /// The point map `p2p_21` (length `n2`) of the final `fmap_12`.
    pub p2p_21: Vec<usize>,
}

/// ZoomOut from `fmap_12` (`k2 x k1`) between `basis1` and `basis2` (module doc).
///
/// # Errors
/// [`FmapError::Dimension`] if `fmap_12` is empty or the final size exceeds a basis; those of the
/// conversions (non-finite entries).
pub fn zoomout_refine(
    fmap_12: MatRef<'_, f64>,
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
    options: &ZoomOutOptions,
) -> Result<ZoomOutResult, FmapError> {
    let (k2, k1) = (fmap_12.nrows(), fmap_12.ncols());
    let k1_end = k1.checked_add(options.n_iter.saturating_mul(options.step1));
    let k2_end = k2.checked_add(options.n_iter.saturating_mul(options.step2));
    let ok =
        |k: usize, end: Option<usize>, b: &Eigenbasis| k >= 1 && end.is_some_and(|e| e <= b.k());
    if !ok(k1, k1_end, basis1) || !ok(k2, k2_end, basis2) {
        return Err(FmapError::Dimension(format!(
            "zoomout: fmap_12 is {k2} x {k1}; {} iterations of steps ({}, {}) need {} x {} \
             functions but the bases have {} and {}",
            options.n_iter,
            options.step1,
            options.step2,
            k2_end.map_or("overflow".to_string(), |k| k.to_string()),
            k1_end.map_or("overflow".to_string(), |k| k.to_string()),
            basis2.k(),
            basis1.k()
        )));
    }
    if basis2.mass.len() != basis2.n() {
        return Err(FmapError::Dimension(format!(
            "zoomout: basis2 has {} masses for {} vertices",
            basis2.mass.len(),
            basis2.n()
        )));
    }
    let v1 = basis1.vectors.as_ref();
    let v2 = basis2.vectors.as_ref();
    let (mut emb, mut gather) = (Embedding::default(), Mat::zeros(0, 0));
    let mut c = fmap_12.to_owned();
    let mut next = Mat::zeros(0, 0);
    let (mut a1, mut a2) = (k1, k2);
    let plan = SearchPlan::new(
        v1.subcols(0, k1 + options.n_iter * options.step1),
        v2.subcols(0, k2 + options.n_iter * options.step2),
    )?;
    // Each search starts from the previous answer (same result, less work).
    let mut prev: Option<Vec<usize>> = None;
    for _ in 0..options.n_iter {
        let p2p = p2p_from_fmap_into(
            c.as_ref(),
            v1.subcols(0, a1),
            v2.subcols(0, a2),
            &mut emb,
            Some(&plan),
            prev.as_deref(),
        )?;
        a1 += options.step1;
        a2 += options.step2;
        fmap_from_p2p_into(
            &p2p,
            v1.subcols(0, a1),
            v2.subcols(0, a2),
            &basis2.mass,
            &mut gather,
            &mut next,
        );
        std::mem::swap(&mut c, &mut next);
        prev = Some(p2p);
    }
    let p2p_21 = p2p_from_fmap_into(
        c.as_ref(),
        v1.subcols(0, a1),
        v2.subcols(0, a2),
        &mut emb,
        Some(&plan),
        prev.as_deref(),
    )?;
    Ok(ZoomOutResult { fmap_12: c, p2p_21 })
}
