//! The functional map from descriptors (Nogneng & Ovsjanikov 2017), solved exactly, optionally with
//! its first column fixed to the image of the constant function (pyFM's convention, the default).
//!
//! # Energy
//! With descriptors `D1` (`n1 x d`) and `D2` (`n2 x d`), their coefficients `F1 = Phi1^+ D1`
//! (`k1 x d`) and `F2 = Phi2^+ D2` (`k2 x d`), and the multiplicative operators
//! `Xs_j = Phis^T A_s diag(Ds[:, j]) Phis` (`ks x ks`, symmetric), the map `C = fmap_12` (`k2 x k1`)
//! minimises
//!
//! ```text
//! E(C) = a ||C F1 - F2||^2 + b sum_ij M_ij C_ij^2 + c sum_j ||C X1_j - X2_j C||^2
//!      + o sum_j ||C O1_j - O2_j C||^2
//! ```
//!
//! where the last term (Ren et al. 2018, pyFM's `w_orient`; off by default) asks `C` to commute with
//! the orientation operators `O_j` of the descriptors ([`crate::orientation`]), which an
//! orientation-preserving map does and its mirror image does not (it anti-commutes), and
//!
//! `M` (`k2 x k1`) is the Laplacian-commutativity mask: `M_ij = (mu_i - lambda_j)^2` for
//! [`LaplacianMask::Squared`] (this is exactly `||C L1 - L2 C||^2` with `Ls = diag(lambda_s)`), or
//! the bounded resolvent mask of Ren et al. 2019 ([`LaplacianMask::Resolvent`], pyFM 1.3's default)
//! `M_ij = |r(mu_i) - r(lambda_j)|^2`, `r(t) = 1 / (t^gamma - i)`. Both spectra are first divided by
//! the same factor `max(max lambda, max mu)` so the two shapes stay comparable.
//!
//! # Shapes of different sizes
//! The terms compare the two shapes' spectra and descriptor coefficients directly, and the
//! point-map conversions treat `C` as near-orthonormal, so bases of shapes of different areas
//! should first be scaled to unit area ([`Eigenbasis::unit_area`], pyFM's
//! `TriMesh(area_normalize=True)`), as the `tofu` pipeline does (the FAUST pairs that fail on raw
//! bases are in `docs/experiments/2026-12-18-from-rustdoc.md`).
//!
//! # Weights
//! The effective weights are `a = w_desc / (W tau_desc)`, `b = w_lap / (W tau_lap)`,
//! `c = w_comm / (W tau_comm)`, `o = w_orient / (W tau_orient)` with
//! `W = w_desc + w_lap + w_comm + w_orient` (only ratios matter) and, when
//! [`SolveOptions::normalize`] is set, pyFM 1.3's `canonical_taus` (the expected size of each term,
//! so the weights are scale-free): with `m = min(k1, k2)` and `p_eff` the mean over both shapes of
//! `(tr G)^2 / ||G||_F^2`, `G = F[1:]^T F[1:]` (the effective number of independent descriptors,
//! constant mode ignored),
//! `tau_desc = m ||F1[1:]||_F^2 / (k1 p_eff)`, `tau_lap = m sum_ij M_ij / (k1 k2)`,
//! `tau_comm = m sum_j (k2 ||X1_j||^2 + k1 ||X2_j||^2 - 2 tr X1_j tr X2_j) / (k1 k2 p_eff)`,
//! `tau_orient = m sum_j (k2 ||O1_j||^2 + k1 ||O2_j||^2) / (k1 k2 p_eff)`
//! (a term whose tau is not positive gets `tau = 1`). Without normalisation every `tau = 1`.
//! pyFM's energy carries a factor 1/2 on every term, which does not change the minimiser.
//!
//! # The constant column
//! With [`SolveOptions::fix_constant`] (the default) the first column of `C`, the image of the
//! first (constant) basis function of shape 1, is not an unknown but fixed to the coefficients on
//! shape 2 of the constant function of the same value ([`constant_first_column`]:
//! `C[:, 0] = mean_A1(phi1_0) Phi2^T A2 1`, i.e. `(+-sqrt(area2 / area1), 0, ..., 0)` for exact
//! constant eigenvectors), and `E` is minimised over the other `k2 (k1 - 1)` entries. This is what
//! pyFM 1.3's `FunctionalMapping.fit` does (its starting point sets that column and its gradient
//! zeroes it). Fixing it is the default because on FAUST it lowers the maps' errors, by more than
//! pyFM's early stopping does; see `docs/experiments/2026-12-18-from-rustdoc.md`.
//!
//! # Solve
//! `E` is a linear least-squares problem in `v = vec(C)` (column-major, `C_ij` at `i + k2 j`):
//! `C F1 -> (F1^T (x) I_k2) v`, `C X1 - X2 C -> (X1^T (x) I_k2 - I_k1 (x) X2) v`. The normal
//! equations `N v = r` are assembled densely from the Kronecker structure,
//!
//! ```text
//! N = a (F1 F1^T) (x) I + b diag(vec M)
//!   + c [ (sum_j X1_j X1_j^T) (x) I + I (x) (sum_j X2_j^T X2_j) - K - K^T ],   K = sum_j X1_j (x) X2_j,
//! r = a vec(F2 F1^T),
//! ```
//!
//! (the orientation term adds the same blocks with `O` for `X` and weight `o`), where `K` is one
//! matrix product (`k1^2 x d` times `d x k2^2`) of the vectorised operators, then
//! `N` (SPD when `a > 0` and `F1` has full row rank, or `b > 0` and the spectra differ) is factored
//! by dense Cholesky (faer); with the fixed column, the trailing block of `N` (the unknowns
//! `v[k2..]`) is factored and solved with right-hand side `r[k2..] - N[k2.., ..k2] C[:, 0]`. Cost: `2 d n k^2` flops for the operators, `2 d k1^2 k2^2` for `K`,
//! `(k1 k2)^3 / 3` for the factorisation; memory `2 (k1 k2)^2` numbers (100 MB at
//! `k = 50`). Problems with more than [`MAX_UNKNOWNS`] unknowns are refused (`k = 100` would need
//! 1.6 GB and 3e11 flops); solve at `k <= 60` and refine with ZoomOut instead.

use crate::orientation::orientation_operators;
use crate::FmapError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par, Side};
use rayon::prelude::*;
use tofu_geometry::eigen::Eigenbasis;
use tofu_geometry::mesh::TriMesh;

/// Largest `k1 * k2` accepted by the dense normal-equation solve.
pub const MAX_UNKNOWNS: usize = 4096;

/// Descriptors on both shapes, computed and normalised by the caller (e.g. WKS plus wave-kernel
/// maps of landmarks): `d1` is `n1 x d`, `d2` is `n2 x d`, column `j` of both the same descriptor.
#[derive(Clone, Debug)]
pub struct Descriptors {
    /// Descriptors on shape 1, `n1 x d`.
    pub d1: Mat<f64>,
    /// Descriptors on shape 2, `n2 x d`.
    pub d2: Mat<f64>,
}

/// The Laplacian-commutativity mask `M` (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LaplacianMask {
    /// `M_ij = (mu_i - lambda_j)^2`, the plain `||C L1 - L2 C||^2`, on normalised spectra.
    Squared,
    /// The resolvent mask of Ren et al. 2019 with exponent `gamma` in `(0, 1]` (pyFM uses 0.5).
    Resolvent {
        /// The exponent `gamma`.
        gamma: f64,
    },
}

/// Options of [`fmap_12_from_descriptors`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SolveOptions {
    /// Basis size on shape 1 (columns of the map).
    pub k1: usize,
    /// Basis size on shape 2 (rows of the map).
    pub k2: usize,
    /// Weight of descriptor preservation `||C F1 - F2||^2`.
    pub w_desc: f64,
    /// Weight of Laplacian commutativity.
    pub w_lap: f64,
    /// Weight of descriptor-operator commutativity `sum_j ||C X1_j - X2_j C||^2`.
    pub w_comm: f64,
    /// Weight of orientation-operator commutativity `sum_j ||C O1_j - O2_j C||^2` (Ren et al. 2018;
    /// default 0). Needs the meshes: [`FmapProblem::with_meshes`].
    pub w_orient: f64,
    /// The Laplacian mask.
    pub mask: LaplacianMask,
    /// Divide each term by pyFM's canonical scale (module doc). Default `true`.
    pub normalize: bool,
    /// Fix the first column of `C` to [`constant_first_column`] instead of solving for it (module
    /// doc, "The constant column"). Default `true`, as pyFM.
    pub fix_constant: bool,
}

impl Default for SolveOptions {
    /// `k1 = k2 = 50`, `w_desc = 1`, `w_lap = 10`, `w_comm = 1` (the weights that fix most
    /// left-right flips on FAUST), no orientation term, resolvent mask with `gamma = 0.5`,
    /// normalised, constant column fixed.
    fn default() -> Self {
        SolveOptions {
            k1: 50,
            k2: 50,
            w_desc: 1.0,
            w_lap: 10.0,
            w_comm: 1.0,
            w_orient: 0.0,
            mask: LaplacianMask::Resolvent { gamma: 0.5 },
            normalize: true,
            fix_constant: true,
        }
    }
}

/// The assembled quadratic problem (reduced descriptors, operators, mask and effective weights).
#[derive(Clone, Debug)]
pub struct FmapProblem {
    /// `F1 = Phi1^+ D1`, `k1 x d`.
    pub f1: Mat<f64>,
    /// `F2 = Phi2^+ D2`, `k2 x d`.
    pub f2: Mat<f64>,
    /// The Laplacian mask `M`, `k2 x k1`.
    pub mask: Mat<f64>,
    /// `X1_j`, `d` matrices `k1 x k1` (empty when the commutativity weight is 0).
    pub ops1: Vec<Mat<f64>>,
    /// `X2_j`, `d` matrices `k2 x k2`.
    pub ops2: Vec<Mat<f64>>,
    /// The orientation operators `O1_j`, `d` matrices `k1 x k1` (empty when the orientation weight
    /// is 0).
    pub orient1: Vec<Mat<f64>>,
    /// `O2_j`, `d` matrices `k2 x k2`.
    pub orient2: Vec<Mat<f64>>,
    /// Effective weights `(a, b, c, o)` of the four terms.
    pub weights: [f64; 4],
    /// The fixed first column of `C` (`k2` entries) when [`SolveOptions::fix_constant`] is set.
    pub fixed_first_column: Option<Vec<f64>>,
}

fn check_finite(name: &str, m: MatRef<'_, f64>) -> Result<(), FmapError> {
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            if !m[(i, j)].is_finite() {
                return Err(FmapError::InvalidArgument(format!(
                    "{name}[{i}, {j}] = {} is not finite",
                    m[(i, j)]
                )));
            }
        }
    }
    Ok(())
}

/// `Phi[:, :k]^T diag(w) Phi[:, :k] ` (`k x k`), sequential.
fn weighted_gram(phi: MatRef<'_, f64>, w: &[f64]) -> Mat<f64> {
    let (n, k) = (phi.nrows(), phi.ncols());
    let scaled = Mat::from_fn(n, k, |i, j| w[i] * phi[(i, j)]);
    let mut out = Mat::zeros(k, k);
    matmul(
        out.as_mut(),
        Accum::Replace,
        phi.transpose(),
        scaled.as_ref(),
        1.0,
        Par::Seq,
    );
    out
}

/// `Phi[:, :k]^T diag(mass) D` (`k x d`).
fn reduce(phi: MatRef<'_, f64>, mass: &[f64], d: MatRef<'_, f64>) -> Mat<f64> {
    let scaled = Mat::from_fn(d.nrows(), d.ncols(), |i, j| mass[i] * d[(i, j)]);
    let mut out = Mat::zeros(phi.ncols(), d.ncols());
    matmul(
        out.as_mut(),
        Accum::Replace,
        phi.transpose(),
        scaled.as_ref(),
        1.0,
        Par::Seq,
    );
    out
}

fn frob2(m: MatRef<'_, f64>) -> f64 {
    let mut s = 0.0;
    for j in 0..m.ncols() {
        for i in 0..m.nrows() {
            s += m[(i, j)] * m[(i, j)];
        }
    }
    s
}

/// `(tr G)^2 / ||G||_F^2` with `G = F[1:]^T F[1:]`, via `||G||_F = ||F[1:] F[1:]^T||_F`.
fn effective_p(f: MatRef<'_, f64>) -> f64 {
    if f.nrows() < 2 {
        return 1.0;
    }
    let g = f.subrows(1, f.nrows() - 1);
    let mut h = Mat::zeros(g.nrows(), g.nrows());
    matmul(h.as_mut(), Accum::Replace, g, g.transpose(), 1.0, Par::Seq);
    let denom = frob2(h.as_ref());
    if denom > 0.0 {
        frob2(g).powi(2) / denom
    } else {
        1.0
    }
}

/// The Laplacian mask `M` (`k2 x k1`) of the (normalised) spectra, see the module doc.
pub fn laplacian_mask(
    eigenvalues1: &[f64],
    eigenvalues2: &[f64],
    mask: LaplacianMask,
) -> Result<Mat<f64>, FmapError> {
    let scale = eigenvalues1
        .iter()
        .chain(eigenvalues2)
        .fold(0.0f64, |a, &b| a.max(b.abs()));
    if !scale.is_finite() {
        return Err(FmapError::InvalidArgument(
            "laplacian_mask: an eigenvalue is not finite".into(),
        ));
    }
    let scale = if scale > 0.0 { scale } else { 1.0 };
    let (k1, k2) = (eigenvalues1.len(), eigenvalues2.len());
    match mask {
        LaplacianMask::Squared => Ok(Mat::from_fn(k2, k1, |i, j| {
            let d = eigenvalues2[i] / scale - eigenvalues1[j] / scale;
            d * d
        })),
        LaplacianMask::Resolvent { gamma } => {
            if !(gamma > 0.0 && gamma <= 1.0) {
                return Err(FmapError::InvalidArgument(format!(
                    "resolvent mask exponent gamma = {gamma} must be in (0, 1]"
                )));
            }
            let r = |t: f64| {
                let g = (t.abs() / scale).powf(gamma);
                (g / (g * g + 1.0), 1.0 / (g * g + 1.0))
            };
            Ok(Mat::from_fn(k2, k1, |i, j| {
                let (re2, im2) = r(eigenvalues2[i]);
                let (re1, im1) = r(eigenvalues1[j]);
                (re1 - re2).powi(2) + (im1 - im2).powi(2)
            }))
        }
    }
}

/// The coefficients on shape 2 of the constant function whose value is the area-weighted mean of
/// the first basis function of shape 1: `c[r] = m1 sum_x A2_x phi2_r(x)` for `r < k2`, with
/// `m1 = sum_x A1_x phi1_0(x) / sum_x A1_x`. For exact constant first eigenvectors
/// `phis_0 = s_s / sqrt(area_s)` this is `(s1 s2 sqrt(area2 / area1), 0, ..., 0)`, the first
/// column pyFM 1.3 fixes. Cost `O(n1 + n2 k2)`.
///
/// # Errors
/// [`FmapError::InvalidArgument`] if `k2` is 0 or exceeds the basis of shape 2, shape 1's basis is
/// empty, or a total area is not positive and finite; [`FmapError::Dimension`] if a basis does not have as
/// many masses as vertices.
pub fn constant_first_column(
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
    k2: usize,
) -> Result<Vec<f64>, FmapError> {
    if basis1.k() == 0 {
        return Err(FmapError::InvalidArgument(
            "constant_first_column: the basis of shape 1 is empty".into(),
        ));
    }
    if k2 == 0 || k2 > basis2.k() {
        return Err(FmapError::InvalidArgument(format!(
            "constant_first_column: k2 = {k2} must be in 1..={}",
            basis2.k()
        )));
    }
    for (name, b) in [("shape 1", basis1), ("shape 2", basis2)] {
        if b.mass.len() != b.n() {
            return Err(FmapError::Dimension(format!(
                "constant_first_column: {name} has {} masses for {} vertices",
                b.mass.len(),
                b.n()
            )));
        }
    }
    let area1: f64 = basis1.mass.iter().sum();
    let area2: f64 = basis2.mass.iter().sum();
    for (name, a) in [("shape 1", area1), ("shape 2", area2)] {
        if !(a > 0.0 && a.is_finite()) {
            return Err(FmapError::InvalidArgument(format!(
                "constant_first_column: the area of {name} is {a}"
            )));
        }
    }
    let m1 = (0..basis1.n())
        .map(|x| basis1.mass[x] * basis1.vectors[(x, 0)])
        .sum::<f64>()
        / area1;
    Ok((0..k2)
        .map(|r| {
            m1 * (0..basis2.n())
                .map(|x| basis2.mass[x] * basis2.vectors[(x, r)])
                .sum::<f64>()
        })
        .collect())
}

impl FmapProblem {
    /// Reduces the descriptors and builds the operators and the mask for `options` (cost
    /// `2 d (n1 k1^2 + n2 k2^2)` flops for the operators, parallel over descriptors).
    ///
    /// # Errors
    /// [`FmapError::InvalidArgument`] if `k1`/`k2` is 0 or exceeds its basis, a weight is negative or
    /// not finite or all are 0, the orientation weight is positive (it needs the meshes:
    /// [`FmapProblem::with_meshes`]), or a descriptor is not finite;
    /// [`FmapError::Dimension`] if the descriptor matrices do not have `n1` / `n2` rows and the
    /// same number `d >= 1` of columns.
    pub fn new(
        basis1: &Eigenbasis,
        basis2: &Eigenbasis,
        descriptors: &Descriptors,
        options: &SolveOptions,
    ) -> Result<FmapProblem, FmapError> {
        Self::build(None, basis1, basis2, descriptors, options)
    }

    /// As [`FmapProblem::new`], with the meshes the orientation operators need (only built when
    /// [`SolveOptions::w_orient`] is positive; cost `d (9 n_faces k + 2 n k^2)` flops per shape).
    ///
    /// # Errors
    /// Those of [`FmapProblem::new`] (but the orientation weight), and
    /// [`FmapError::Dimension`] if a mesh does not have its basis's vertices.
    pub fn with_meshes(
        mesh1: &TriMesh,
        basis1: &Eigenbasis,
        mesh2: &TriMesh,
        basis2: &Eigenbasis,
        descriptors: &Descriptors,
        options: &SolveOptions,
    ) -> Result<FmapProblem, FmapError> {
        Self::build(Some((mesh1, mesh2)), basis1, basis2, descriptors, options)
    }

    fn build(
        meshes: Option<(&TriMesh, &TriMesh)>,
        basis1: &Eigenbasis,
        basis2: &Eigenbasis,
        descriptors: &Descriptors,
        options: &SolveOptions,
    ) -> Result<FmapProblem, FmapError> {
        let SolveOptions {
            k1,
            k2,
            w_desc,
            w_lap,
            w_comm,
            w_orient,
            mask,
            normalize,
            fix_constant,
        } = *options;
        for (name, k, b) in [("k1", k1, basis1), ("k2", k2, basis2)] {
            if k == 0 || k > b.k() {
                return Err(FmapError::InvalidArgument(format!(
                    "{name} = {k} must be in 1..={} (the size of its basis)",
                    b.k()
                )));
            }
            if b.mass.len() != b.n() || b.eigenvalues.len() != b.k() {
                return Err(FmapError::Dimension(format!(
                    "basis of {name}: {} masses and {} eigenvalues for {} x {} vectors",
                    b.mass.len(),
                    b.eigenvalues.len(),
                    b.n(),
                    b.k()
                )));
            }
        }
        for (name, w) in [
            ("w_desc", w_desc),
            ("w_lap", w_lap),
            ("w_comm", w_comm),
            ("w_orient", w_orient),
        ] {
            if !(w >= 0.0 && w.is_finite()) {
                return Err(FmapError::InvalidArgument(format!(
                    "{name} = {w} must be finite and >= 0"
                )));
            }
        }
        // Only the ratios matter: weights whose sum overflows are first divided by the largest,
        // which leaves the effective weights unchanged instead of making them 0.
        let (w_desc, w_lap, w_comm, w_orient) = {
            let largest = w_desc.max(w_lap).max(w_comm).max(w_orient);
            if (w_desc + w_lap + w_comm + w_orient).is_finite() {
                (w_desc, w_lap, w_comm, w_orient)
            } else {
                (
                    w_desc / largest,
                    w_lap / largest,
                    w_comm / largest,
                    w_orient / largest,
                )
            }
        };
        let w_total = w_desc + w_lap + w_comm + w_orient;
        if w_total <= 0.0 {
            return Err(FmapError::InvalidArgument("all weights are 0".into()));
        }
        if w_orient > 0.0 && meshes.is_none() {
            return Err(FmapError::InvalidArgument(
                "the orientation term (w_orient > 0) needs the meshes: use FmapProblem::with_meshes"
                    .into(),
            ));
        }
        let (d1, d2) = (descriptors.d1.as_ref(), descriptors.d2.as_ref());
        if d1.nrows() != basis1.n() || d2.nrows() != basis2.n() {
            return Err(FmapError::Dimension(format!(
                "descriptors have {} and {} rows for shapes of {} and {} vertices",
                d1.nrows(),
                d2.nrows(),
                basis1.n(),
                basis2.n()
            )));
        }
        if d1.ncols() != d2.ncols() || d1.ncols() == 0 {
            return Err(FmapError::Dimension(format!(
                "descriptors have {} and {} columns; they must be equal and >= 1",
                d1.ncols(),
                d2.ncols()
            )));
        }
        check_finite("descriptors.d1", d1)?;
        check_finite("descriptors.d2", d2)?;
        let phi1 = basis1.vectors.as_ref().subcols(0, k1);
        let phi2 = basis2.vectors.as_ref().subcols(0, k2);
        let f1 = reduce(phi1, &basis1.mass, d1);
        let f2 = reduce(phi2, &basis2.mass, d2);
        let mask = laplacian_mask(&basis1.eigenvalues[..k1], &basis2.eigenvalues[..k2], mask)?;
        let d = d1.ncols();
        let (ops1, ops2) = if w_comm > 0.0 {
            let build =
                |phi: MatRef<'_, f64>, mass: &[f64], dm: MatRef<'_, f64>| -> Vec<Mat<f64>> {
                    (0..d)
                        .into_par_iter()
                        .map(|j| {
                            let w: Vec<f64> =
                                (0..dm.nrows()).map(|i| mass[i] * dm[(i, j)]).collect();
                            weighted_gram(phi, &w)
                        })
                        .collect()
                };
            (build(phi1, &basis1.mass, d1), build(phi2, &basis2.mass, d2))
        } else {
            (Vec::new(), Vec::new())
        };
        let (orient1, orient2) = match meshes {
            Some((m1, m2)) if w_orient > 0.0 => (
                orientation_operators(m1, basis1, k1, d1)?,
                orientation_operators(m2, basis2, k2, d2)?,
            ),
            _ => (Vec::new(), Vec::new()),
        };
        let (mut tau_desc, mut tau_lap, mut tau_comm, mut tau_orient) = (1.0, 1.0, 1.0, 1.0);
        if normalize {
            let m = k1.min(k2) as f64;
            let kk = (k1 * k2) as f64;
            let p_eff = (0.5 * (effective_p(f1.as_ref()) + effective_p(f2.as_ref()))).max(1e-12);
            let guard = |v: f64| if v > 0.0 && v.is_finite() { v } else { 1.0 };
            let f1_tail = if k1 > 1 {
                frob2(f1.as_ref().subrows(1, k1 - 1))
            } else {
                0.0
            };
            tau_desc = guard(m * f1_tail / k1 as f64 / p_eff);
            let mut msum = 0.0;
            for j in 0..k1 {
                for i in 0..k2 {
                    msum += mask[(i, j)];
                }
            }
            tau_lap = guard(m * msum / kk);
            // pyFM's `_oplist_trace`: `skew` drops the trace term.
            let oplist_tau = |o1: &[Mat<f64>], o2: &[Mat<f64>], skew: bool| {
                let (mut total, mut positive) = (0.0, 0.0);
                for (x1, x2) in o1.iter().zip(o2) {
                    let pos = k2 as f64 * frob2(x1.as_ref()) + k1 as f64 * frob2(x2.as_ref());
                    let tr1: f64 = (0..k1).map(|i| x1[(i, i)]).sum();
                    let tr2: f64 = (0..k2).map(|i| x2[(i, i)]).sum();
                    positive += pos;
                    total += if skew { pos } else { pos - 2.0 * tr1 * tr2 };
                }
                let total = f64::max(total, 0.0);
                if total <= 1e-12 * positive || positive == 0.0 {
                    1.0
                } else {
                    total * m / kk / p_eff
                }
            };
            tau_comm = oplist_tau(&ops1, &ops2, false);
            tau_orient = oplist_tau(&orient1, &orient2, true);
        }
        let weights = [
            w_desc / w_total / tau_desc,
            w_lap / w_total / tau_lap,
            w_comm / w_total / tau_comm,
            w_orient / w_total / tau_orient,
        ];
        let fixed_first_column = if fix_constant {
            Some(constant_first_column(basis1, basis2, k2)?)
        } else {
            None
        };
        Ok(FmapProblem {
            f1,
            f2,
            mask,
            ops1,
            ops2,
            orient1,
            orient2,
            weights,
            fixed_first_column,
        })
    }

    /// `(k1, k2)`.
    pub fn dims(&self) -> (usize, usize) {
        (self.f1.nrows(), self.f2.nrows())
    }

    /// The energy `E(C)` of the module doc, evaluated directly. Cost `O(k1 k2 (d + k1 + k2) d)`.
    ///
    /// # Errors
    /// [`FmapError::Dimension`] if `c` is not `k2 x k1`.
    pub fn energy(&self, c: MatRef<'_, f64>) -> Result<f64, FmapError> {
        let (k1, k2) = self.dims();
        if c.nrows() != k2 || c.ncols() != k1 {
            return Err(FmapError::Dimension(format!(
                "energy: C is {} x {}, expected {k2} x {k1}",
                c.nrows(),
                c.ncols()
            )));
        }
        let [a, b, w, o] = self.weights;
        let r = &(c * self.f1.as_ref()) - &self.f2;
        let mut e = a * frob2(r.as_ref());
        for j in 0..k1 {
            for i in 0..k2 {
                e += b * self.mask[(i, j)] * c[(i, j)] * c[(i, j)];
            }
        }
        for (weight, ops1, ops2) in [
            (w, &self.ops1, &self.ops2),
            (o, &self.orient1, &self.orient2),
        ] {
            for (x1, x2) in ops1.iter().zip(ops2) {
                let r = &(c * x1.as_ref()) - &(x2.as_ref() * c);
                e += weight * frob2(r.as_ref());
            }
        }
        Ok(e)
    }

    /// The normal equations `N v = r` of the module doc (`N` is `k1 k2 x k1 k2`, `r` has `k1 k2`
    /// entries, `v = vec(C)` column-major). Cost `2 d k1^2 k2^2 + O((k1 k2)^2)`.
    ///
    /// # Errors
    /// [`FmapError::InvalidArgument`] if `k1 k2 > MAX_UNKNOWNS`.
    pub fn normal_equations(&self) -> Result<(Mat<f64>, Vec<f64>), FmapError> {
        let (k1, k2) = self.dims();
        let kk = k1 * k2;
        if kk > MAX_UNKNOWNS {
            return Err(FmapError::InvalidArgument(format!(
                "the dense solve has k1 k2 = {kk} unknowns, more than {MAX_UNKNOWNS}"
            )));
        }
        let [a, b, w, o] = self.weights;
        let idx = |i: usize, j: usize| i + k2 * j;
        let mut g1 = Mat::zeros(k1, k1);
        matmul(
            g1.as_mut(),
            Accum::Replace,
            self.f1.as_ref(),
            self.f1.transpose(),
            1.0,
            Par::Seq,
        );
        let mut rhs_m = Mat::zeros(k2, k1);
        matmul(
            rhs_m.as_mut(),
            Accum::Replace,
            self.f2.as_ref(),
            self.f1.transpose(),
            1.0,
            Par::Seq,
        );
        let mut n = Mat::<f64>::zeros(kk, kk);
        // Descriptor term (F1 F1^T) (x) I.
        for jp in 0..k1 {
            for j in 0..k1 {
                let v = a * g1[(j, jp)];
                for i in 0..k2 {
                    n[(idx(i, j), idx(i, jp))] += v;
                }
            }
        }
        // Laplacian mask.
        for j in 0..k1 {
            for i in 0..k2 {
                n[(idx(i, j), idx(i, j))] += b * self.mask[(i, j)];
            }
        }
        add_commutativity(&mut n, w, &self.ops1, &self.ops2);
        add_commutativity(&mut n, o, &self.orient1, &self.orient2);
        let mut r = vec![0.0; kk];
        for j in 0..k1 {
            for i in 0..k2 {
                r[idx(i, j)] = a * rhs_m[(i, j)];
            }
        }
        Ok((n, r))
    }

    /// The exact minimiser `C` (`k2 x k1`) of the energy, by Cholesky of the normal equations;
    /// when [`FmapProblem::fixed_first_column`] is set, the minimiser over the maps with that first
    /// column (Cholesky of the trailing `k2 (k1 - 1)` block, module doc).
    ///
    /// # Errors
    /// Those of [`FmapProblem::normal_equations`]; [`FmapError::Numerical`] if `N` (or its trailing
    /// block) is not numerically positive definite (e.g. only the Laplacian term with equal
    /// spectra); [`FmapError::Dimension`] if the fixed column does not have `k2` entries.
    pub fn solve(&self) -> Result<Mat<f64>, FmapError> {
        let (k1, k2) = self.dims();
        let (n, r) = self.normal_equations()?;
        let (n, r, c0) = match &self.fixed_first_column {
            None => (n, r, None),
            Some(c0) => {
                if c0.len() != k2 {
                    return Err(FmapError::Dimension(format!(
                        "the fixed first column has {} entries, expected k2 = {k2}",
                        c0.len()
                    )));
                }
                if k1 == 1 {
                    return Ok(Mat::from_fn(k2, 1, |i, _| c0[i]));
                }
                let m = r.len() - k2;
                let nrr = Mat::from_fn(m, m, |i, j| n[(k2 + i, k2 + j)]);
                let rr: Vec<f64> = (0..m)
                    .map(|i| r[k2 + i] - (0..k2).map(|t| n[(k2 + i, t)] * c0[t]).sum::<f64>())
                    .collect();
                (nrr, rr, Some(c0))
            }
        };
        let llt = n.llt(Side::Lower).map_err(|e| {
            FmapError::Numerical(format!(
                "the normal equations of the functional-map solve are not positive definite ({e:?}); \
                 raise w_desc or use more independent descriptors"
            ))
        })?;
        let rhs = Mat::from_fn(r.len(), 1, |i, _| r[i]);
        let v = faer::linalg::solvers::Solve::solve(&llt, rhs.as_ref());
        let c = match c0 {
            None => Mat::from_fn(k2, k1, |i, j| v[(i + k2 * j, 0)]),
            Some(c0) => Mat::from_fn(k2, k1, |i, j| {
                if j == 0 {
                    c0[i]
                } else {
                    v[(i + k2 * (j - 1), 0)]
                }
            }),
        };
        check_finite("the solved functional map", c.as_ref())
            .map_err(|e| FmapError::Numerical(e.to_string()))?;
        Ok(c)
    }
}

/// Adds `weight` times the normal matrix of `sum_t ||C X1_t - X2_t C||^2` to `n` (`k1 k2` square,
/// `v = vec(C)` column-major): `(sum X1 X1^T) (x) I + I (x) (sum X2^T X2) - K - K^T` with
/// `K = sum_t X1_t (x) X2_t`, one product of the vectorised operators. The operators need not be
/// symmetric. Cost `2 d k1^2 k2^2` flops.
fn add_commutativity(n: &mut Mat<f64>, weight: f64, ops1: &[Mat<f64>], ops2: &[Mat<f64>]) {
    if weight <= 0.0 || ops1.is_empty() {
        return;
    }
    let (k1, k2) = (ops1[0].nrows(), ops2[0].nrows());
    let idx = |i: usize, j: usize| i + k2 * j;
    let d = ops1.len();
    let mut s1 = Mat::<f64>::zeros(k1, k1);
    let mut s2 = Mat::<f64>::zeros(k2, k2);
    let mut u = Mat::<f64>::zeros(k1 * k1, d);
    let mut vm = Mat::<f64>::zeros(k2 * k2, d);
    for (t, (x1, x2)) in ops1.iter().zip(ops2).enumerate() {
        matmul(
            s1.as_mut(),
            Accum::Add,
            x1.as_ref(),
            x1.transpose(),
            1.0,
            Par::Seq,
        );
        matmul(
            s2.as_mut(),
            Accum::Add,
            x2.transpose(),
            x2.as_ref(),
            1.0,
            Par::Seq,
        );
        for p in 0..k1 {
            for q in 0..k1 {
                u[(p * k1 + q, t)] = x1[(p, q)];
            }
        }
        for r in 0..k2 {
            for s in 0..k2 {
                vm[(r * k2 + s, t)] = x2[(r, s)];
            }
        }
    }
    // K[(i, j), (i', j')] = sum_t X1_t[j, j'] X2_t[i, i'] = W[j k1 + j', i k2 + i'].
    let mut wk = Mat::<f64>::zeros(k1 * k1, k2 * k2);
    matmul(
        wk.as_mut(),
        Accum::Replace,
        u.as_ref(),
        vm.transpose(),
        1.0,
        Par::Seq,
    );
    for jp in 0..k1 {
        for ip in 0..k2 {
            let col = idx(ip, jp);
            for j in 0..k1 {
                for i in 0..k2 {
                    let mut v = -wk[(j * k1 + jp, i * k2 + ip)] - wk[(jp * k1 + j, ip * k2 + i)];
                    if i == ip {
                        v += s1[(j, jp)];
                    }
                    if j == jp {
                        v += s2[(i, ip)];
                    }
                    n[(idx(i, j), col)] += weight * v;
                }
            }
        }
    }
}

/// The functional map `fmap_12` (`k2 x k1`) minimising the energy of the module doc for the given
/// descriptors and options: [`FmapProblem::new`] then [`FmapProblem::solve`].
///
/// # Errors
/// Those of [`FmapProblem::new`] and [`FmapProblem::solve`].
pub fn fmap_12_from_descriptors(
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
    descriptors: &Descriptors,
    options: &SolveOptions,
) -> Result<Mat<f64>, FmapError> {
    FmapProblem::new(basis1, basis2, descriptors, options)?.solve()
}

/// As [`fmap_12_from_descriptors`], with the meshes, so that the orientation term can be used
/// ([`FmapProblem::with_meshes`]).
///
/// # Errors
/// Those of [`FmapProblem::with_meshes`] and [`FmapProblem::solve`].
pub fn fmap_12_from_shapes(
    mesh1: &TriMesh,
    basis1: &Eigenbasis,
    mesh2: &TriMesh,
    basis2: &Eigenbasis,
    descriptors: &Descriptors,
    options: &SolveOptions,
) -> Result<Mat<f64>, FmapError> {
    FmapProblem::with_meshes(mesh1, basis1, mesh2, basis2, descriptors, options)?.solve()
}
