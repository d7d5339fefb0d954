//! The Laplace-Beltrami basis: the `k` smallest eigenpairs of `W phi = lambda A phi` with `W` the
//! cotangent stiffness and `A` the lumped mass of [`crate::laplacian`].
//!
//! # Method
//! With `D = A^{1/2}` the problem is the standard symmetric one `C y = lambda y`,
//! `C = D^{-1} W D^{-1}`, `phi = D^{-1} y`, so orthonormal `y` give mass-orthonormal `phi`
//! (`Phi^T A Phi = I`). Its smallest eigenvalues are the largest of the shift-invert operator
//! `(C - sigma I)^{-1} = D (W - sigma A)^{-1} D` (`sigma < 0`, so `W - sigma A` is positive definite),
//! applied with one sparse Cholesky factorisation (faer's supernodal `LL^T`, ordered by the graph
//! nested dissection of [`ordering::nested_dissection`] or by faer's AMD, whichever symbolic factor
//! stores fewer entries: nested dissection on large closed meshes, AMD on some small or thin ones).
//!
//! Meshes with at most [`DENSE_LIMIT`] vertices (or when the requested Krylov space would be a
//! third of the whole space) use the dense solver [`dense_eigenpairs`]; the others the block
//! thick-restart Lanczos of [`lanczos_eigenpairs`]:
//!
//! * block size [`BLOCK`] (8): a single-vector Krylov method cannot see an exact multiple eigenvalue
//!   more than once (symmetric meshes have them: the icosphere's are 3- and 5-fold, a uv sphere's,
//!   a torus's and a square grid's 2-fold); a block of 8 finds multiplicities up to 8, and solving 8
//!   right-hand sides at once is cheaper per vector than one;
//! * full reorthogonalisation (classical Gram-Schmidt applied twice) as blocked matrix products,
//!   the first pass's update fused with the second pass's Gram product so that the basis is streamed
//!   from memory three times per block instead of four;
//! * Krylov dimension `m = max(2k + 2 BLOCK, k + 4 BLOCK)` (fewer if `n m` would exceed
//!   [`MEMORY_BUDGET`] numbers, never below `k + 3 BLOCK`), so memory is `O(n m)`; when the space is full it is restarted
//!   thickly (Wu and Simon 2000 / Stewart's Krylov-Schur, which coincide for symmetric matrices)
//!   with the `k + (m - k) / 2` best Ritz vectors and the residual block;
//! * convergence: the Ritz residual of the original problem is known exactly from the Lanczos
//!   relation, `||(C - mu) y|| = ||(C - sigma) R z|| / theta` with `R z` the residual of
//!   `(C - sigma)^{-1} y = theta y + R z`, which costs one sparse product with the residual block
//!   per restart. When every wanted estimate is below the target, the true residuals
//!   [`relative_residuals`] are computed — the same happens when the estimates stall or come within
//!   `1e3` of the target — after up to 3 steps of *refinement* (one inverse subspace iteration
//!   `(W - sigma A)^{-1} A Phi` followed by Rayleigh-Ritz for `(W, A)`). The refinement matters:
//!   the Krylov arithmetic leaves unstructured rounding noise of relative size `eps` in the Ritz
//!   vectors, which `W` amplifies by `max_i W_ii / A_ii` (about `1e7` on FAUST meshes, whose
//!   slivers have tiny masses), so raw Ritz vectors stall near `1e-8`; one refinement, whose
//!   errors come from a backward-stable solve, brings them to about `1e-10`. If a residual is
//!   still above the target the iteration goes on with a tighter internal target.
//!
//! # Guarantees
//! Eigenvalues ascending (Rayleigh quotients `phi^T W phi`), `Phi^T A Phi = I` to rounding. With
//! `floor = 64 eps (|| |W| |phi| || + |lambda| ||A phi||) / ||A phi||`, the rounding level of
//! evaluating the residual itself, every returned pair has relative residual
//! `||W phi - lambda A phi|| / ||A phi||` at most `max(tolerance, floor)`, except when the
//! iteration stagnates (the true residuals stop improving) or exhausts `max_restarts` with every
//! pair still below `max(HARD_LIMIT = 1e-8, floor)`; anything worse is [`GeometryError::Numerical`],
//! never unconverged pairs. (The measure is not scale-invariant: it scales like an eigenvalue, and
//! `floor` is about `1e-13 max_i W_ii / A_ii`, which exceeds `1e-8` for, e.g., a 500k-vertex mesh of
//! unit area; 7k-vertex FAUST shapes in metres have `floor ~ 1e-11`.) Each eigenvector's
//! sign is fixed: its first entry of magnitude at least half its largest is positive (so the first,
//! constant, vector is positive). The output is the same for any number of threads: the sparse
//! factorisation and solves run sequentially (solves of fixed column groups run in parallel: half a
//! block in the Lanczos steps, 8 columns in the refinement — one supernodal solve streams the whole
//! factor whatever its number of right-hand sides, so wide groups are cheaper per column), and
//! every parallel dense product splits rows into fixed chunks of [`CHUNK`] rows, each computed
//! sequentially and summed in chunk order.
//!
//! # Memory
//! Peak `8 (n (m + BLOCK) + 2 n k + nnz(L)) bytes` plus `O(nnz(W))`: the Krylov basis `n x (m + BLOCK)`,
//! during a convergence check the Ritz vectors and one refined candidate (`n x k` each; the
//! refinement builds `W X` by blocks of 8 columns and the sort, the restart and the recombinations
//! work in place by row chunks), and the factor's stored entries `nnz(L)` (with nested dissection
//! `O(n log n)` on mesh graphs). Nothing is `n x n` or grows faster than `n log n` in `n`.
//!
//! # Why hand-written
//! faer 0.24's `partial_self_adjoint_eigen` (matrix-free Krylov-Schur) was slower over the same
//! Cholesky (timings in `docs/experiments/2026-12-18-from-rustdoc.md`); it is single-vector (so
//! blind to exact multiplicities) and its thread-dependent parallel kernels make the output depend on
//! the thread count. No maintained Rust crate offers a shift-invert generalized sparse eigensolver
//! (ARPACK bindings need Fortran). The method here is the textbook one ARPACK / scipy `eigsh`
//! implement, written over faer's Cholesky and matrix products.
// Negated comparisons are deliberate: they treat NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

mod lanczos;
pub mod ordering;

use crate::laplacian::{cotangent_stiffness, lumped_mass, MassKind};
use crate::{GeometryError, TriMesh};
use faer::sparse::SparseColMat;
use faer::{Mat, MatRef};
use rayon::prelude::*;

pub use lanczos::lanczos_eigenpairs;

/// Meshes with at most this many vertices are solved densely.
pub const DENSE_LIMIT: usize = 500;

/// Block size of the Lanczos iteration (the largest eigenvalue multiplicity it resolves).
pub const BLOCK: usize = 8;

/// Rows per chunk of the deterministic parallel dense products.
pub const CHUNK: usize = 4096;

/// Upper bound on the number of `f64` in the Krylov basis (`n x m`): 2^28, i.e. 2 GiB.
pub const MEMORY_BUDGET: usize = 1 << 28;

/// Options of [`laplace_beltrami_basis`] and [`smallest_generalized_eigenpairs`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EigenOptions {
    /// Lumped mass kind (only used by [`laplace_beltrami_basis`]).
    pub mass: MassKind,
    /// The shift `sigma < 0` of the shift-invert operator. `None` (the default) picks
    /// `sigma = -1e-2 * 4 pi / S` with `S` the total area (`sum(mass)`): `4 pi / S` is half the first
    /// nonzero eigenvalue of a round sphere of area `S`, so the shift is 1 % of the scale of the low
    /// spectrum for any scale of the mesh (for a unit sphere `sigma = -0.01`, like the customary
    /// `scipy.sparse.linalg.eigsh(.., sigma=-0.01)` on unit-size shapes). A shift tied to the
    /// diagonal `W_ii / A_ii` would be set by the *high* frequencies (`~ 1 / h^2`) and compress the
    /// wanted end of the spectrum, slowing convergence.
    pub shift: Option<f64>,
    /// Target relative residual `||W phi - lambda A phi|| / ||A phi||` (default `1e-10`); must be in
    /// `(0, 1e-8]`.
    pub tolerance: f64,
    /// Maximum number of thick restarts of the Lanczos iteration (default 100).
    pub max_restarts: usize,
}

impl Default for EigenOptions {
    fn default() -> Self {
        EigenOptions {
            mass: MassKind::Barycentric,
            shift: None,
            tolerance: 1e-10,
            max_restarts: 100,
        }
    }
}

/// A mass-orthonormal Laplace-Beltrami basis.
#[derive(Clone, Debug, PartialEq)]
pub struct Eigenbasis {
    /// The `k` eigenvalues, ascending (the first ~0 on a closed or open connected surface).
    pub eigenvalues: Vec<f64>,
    /// The eigenvectors as columns, `n x k`, with `Phi^T A Phi = I`.
    pub vectors: Mat<f64>,
    /// The lumped mass `diag(A)`, length `n`.
    pub mass: Vec<f64>,
}

impl Eigenbasis {
    /// Number of vertices `n`.
    pub fn n(&self) -> usize {
        self.vectors.nrows()
    }

    /// Number of basis functions `k`.
    pub fn k(&self) -> usize {
        self.vectors.ncols()
    }

    /// Total area `sum(mass)`.
    pub fn area(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// The coefficients `a = Phi^T A f` (length `k`) of a vertex function `f` (length `n`). Cost
    /// `O(n k)`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `f.len() != n`.
    pub fn project(&self, f: &[f64]) -> Result<Vec<f64>, GeometryError> {
        if f.len() != self.n() {
            return Err(GeometryError::InvalidArgument(format!(
                "project: function has {} values for a basis on {} vertices",
                f.len(),
                self.n()
            )));
        }
        let af: Vec<f64> = f.iter().zip(&self.mass).map(|(x, m)| x * m).collect();
        Ok((0..self.k())
            .into_par_iter()
            .map(|i| {
                self.vectors
                    .col(i)
                    .iter()
                    .zip(&af)
                    .map(|(p, x)| p * x)
                    .sum()
            })
            .collect())
    }

    /// The vertex function `f = Phi a` (length `n`) of coefficients `a` (length `k`). Cost `O(n k)`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `a.len() != k`.
    pub fn reconstruct(&self, a: &[f64]) -> Result<Vec<f64>, GeometryError> {
        if a.len() != self.k() {
            return Err(GeometryError::InvalidArgument(format!(
                "reconstruct: {} coefficients for a basis of {} functions",
                a.len(),
                self.k()
            )));
        }
        let phi = self.vectors.as_ref();
        Ok((0..self.n())
            .into_par_iter()
            .map(|v| (0..a.len()).map(|i| phi[(v, i)] * a[i]).sum())
            .collect())
    }

    /// The basis of the same surface scaled to unit area, computed without rescaling the mesh: with
    /// `S` the area, eigenvalues `lambda S`, masses `A / S` and vectors `Phi sqrt(S)` (still
    /// mass-orthonormal). pyFM's `TriMesh(area_normalize=True)`; functional maps between shapes of
    /// different sizes are computed between such bases. Cost `O(n k)`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if the area is not positive and finite.
    pub fn unit_area(&self) -> Result<Eigenbasis, GeometryError> {
        let s = self.area();
        if !(s > 0.0 && s.is_finite()) {
            return Err(GeometryError::InvalidArgument(format!(
                "unit_area: the basis's area is {s}, not positive and finite"
            )));
        }
        let r = s.sqrt();
        Ok(Eigenbasis {
            eigenvalues: self.eigenvalues.iter().map(|l| l * s).collect(),
            vectors: Mat::from_fn(self.n(), self.k(), |i, j| self.vectors[(i, j)] * r),
            mass: self.mass.iter().map(|m| m / s).collect(),
        })
    }

    /// The basis of the first `k` functions.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `k` is 0 or larger than [`Eigenbasis::k`].
    pub fn truncated(&self, k: usize) -> Result<Eigenbasis, GeometryError> {
        if k == 0 || k > self.k() {
            return Err(GeometryError::InvalidArgument(format!(
                "truncated: asked for {k} functions of a basis of {}",
                self.k()
            )));
        }
        Ok(Eigenbasis {
            eigenvalues: self.eigenvalues[..k].to_vec(),
            vectors: self.vectors.subcols(0, k).to_owned(),
            mass: self.mass.clone(),
        })
    }
}

/// The first `k` Laplace-Beltrami eigenpairs of `mesh`: builds [`cotangent_stiffness`] and
/// [`lumped_mass`] (`options.mass`) and calls [`smallest_generalized_eigenpairs`]. Cost: the
/// factorisation plus several hundred sparse solves (block Lanczos).
///
/// # Errors
/// [`GeometryError::InvalidMesh`] if a vertex has zero mass (it is in no non-degenerate face: the
/// mass matrix must be positive definite); those of [`smallest_generalized_eigenpairs`].
pub fn laplace_beltrami_basis(
    mesh: &TriMesh,
    k: usize,
    options: &EigenOptions,
) -> Result<Eigenbasis, GeometryError> {
    let mass = lumped_mass(mesh, options.mass);
    if let Some(i) = mass.iter().position(|&m| !(m > 0.0)) {
        return Err(GeometryError::InvalidMesh(format!(
            "vertex {i} is not part of any non-degenerate face (zero mass); remove unreferenced \
             vertices first"
        )));
    }
    let w = cotangent_stiffness(mesh);
    let (eigenvalues, vectors) = smallest_generalized_eigenpairs(&w, &mass, k, options)?;
    Ok(Eigenbasis {
        eigenvalues,
        vectors,
        mass,
    })
}

/// Checks shared by the solvers; returns `n`.
fn validate(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    k: usize,
    options: &EigenOptions,
) -> Result<usize, GeometryError> {
    let n = w.nrows();
    if w.ncols() != n {
        return Err(GeometryError::InvalidArgument(format!(
            "stiffness matrix is {} x {}, not square",
            n,
            w.ncols()
        )));
    }
    if mass.len() != n {
        return Err(GeometryError::InvalidArgument(format!(
            "mass has {} entries for a {n} x {n} stiffness matrix",
            mass.len()
        )));
    }
    if let Some(i) = mass.iter().position(|&m| !(m > 0.0 && m.is_finite())) {
        return Err(GeometryError::InvalidArgument(format!(
            "mass[{i}] = {} is not positive and finite",
            mass[i]
        )));
    }
    if w.val().iter().any(|v| !v.is_finite()) {
        return Err(GeometryError::InvalidArgument(
            "stiffness matrix has a non-finite entry".into(),
        ));
    }
    if k == 0 || k >= n {
        return Err(GeometryError::InvalidArgument(format!(
            "asked for k = {k} eigenpairs of a problem of size n = {n}: need 1 <= k < n"
        )));
    }
    if !(options.tolerance > 0.0 && options.tolerance <= 1e-8) {
        return Err(GeometryError::InvalidArgument(format!(
            "tolerance {} is not in (0, 1e-8]",
            options.tolerance
        )));
    }
    if let Some(s) = options.shift {
        if !(s < 0.0 && s.is_finite()) {
            return Err(GeometryError::InvalidArgument(format!(
                "shift {s} must be negative and finite (W - shift A must be positive definite)"
            )));
        }
    }
    Ok(n)
}

/// The `k` smallest eigenpairs of `W phi = lambda A phi`, `A = diag(mass)`: `(eigenvalues ascending,
/// eigenvectors n x k with Phi^T A Phi = I)`. `w` must be symmetric (both triangles stored) and
/// positive semi-definite. Dispatches to [`dense_eigenpairs`] when `n <= DENSE_LIMIT` or
/// `3 (2k + 2 BLOCK) > n`, else to [`lanczos_eigenpairs`]. See the module documentation for the
/// guarantees.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] for mismatched sizes, non-positive mass, `k == 0` or `k >= n`,
/// a tolerance outside `(0, 1e-8]` or a non-negative shift; [`GeometryError::Numerical`] if
/// `W - sigma A` is not positive definite or the residual target is not met.
pub fn smallest_generalized_eigenpairs(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    k: usize,
    options: &EigenOptions,
) -> Result<(Vec<f64>, Mat<f64>), GeometryError> {
    let n = validate(w, mass, k, options)?;
    if n <= DENSE_LIMIT || 3 * (2 * k + 2 * BLOCK) > n {
        dense_eigenpairs(w, mass, k, options)
    } else {
        lanczos_eigenpairs(w, mass, k, options)
    }
}

/// The dense reference solver: the full eigendecomposition of `C = A^{-1/2} W A^{-1/2}` (faer's
/// dense self-adjoint eigensolver, run sequentially), `phi = A^{-1/2} y` for the `k` smallest.
/// Cost `O(n^3)` time, `O(n^2)` memory: meant for `n` up to a few thousand.
///
/// # Errors
/// As [`smallest_generalized_eigenpairs`].
pub fn dense_eigenpairs(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    k: usize,
    options: &EigenOptions,
) -> Result<(Vec<f64>, Mat<f64>), GeometryError> {
    let n = validate(w, mass, k, options)?;
    let dinv: Vec<f64> = mass.iter().map(|m| 1.0 / m.sqrt()).collect();
    let mut c = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        for (i, v) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter()) {
            c[(i, j)] += v * dinv[i] * dinv[j];
        }
    }
    // Exact symmetry (the solver reads the lower triangle only, but be explicit).
    for j in 0..n {
        for i in 0..j {
            let s = 0.5 * (c[(i, j)] + c[(j, i)]);
            c[(i, j)] = s;
            c[(j, i)] = s;
        }
    }
    let (_theta, y) = dense_symmetric_eigen(c.as_ref())?;
    let mut phi = Mat::<f64>::zeros(n, k);
    for i in 0..k {
        for v in 0..n {
            phi[(v, i)] = y[(v, i)] * dinv[v];
        }
    }
    finalize(w, mass, phi, options.tolerance, "dense solver")
}

/// Sequential dense symmetric eigendecomposition (ascending), deterministic.
pub(crate) fn dense_symmetric_eigen(
    a: MatRef<'_, f64>,
) -> Result<(Vec<f64>, Mat<f64>), GeometryError> {
    use faer::dyn_stack::{MemBuffer, MemStack};
    use faer::linalg::evd;
    let n = a.nrows();
    let mut s = faer::diag::Diag::<f64>::zeros(n);
    let mut u = Mat::<f64>::zeros(n, n);
    let par = faer::Par::Seq;
    let mut buf = MemBuffer::new(evd::self_adjoint_evd_scratch::<f64>(
        n,
        evd::ComputeEigenvectors::Yes,
        par,
        Default::default(),
    ));
    evd::self_adjoint_evd(
        a,
        s.as_mut(),
        Some(u.as_mut()),
        par,
        MemStack::new(&mut buf),
        Default::default(),
    )
    .map_err(|e| GeometryError::Numerical(format!("dense eigensolver failed: {e:?}")))?;
    Ok(((0..n).map(|i| s[i]).collect(), u))
}

/// `y = W x` for a symmetric CSC `W` (gather over the columns), sequential.
pub(crate) fn sym_matvec(w: &SparseColMat<usize, f64>, x: &[f64], y: &mut [f64]) {
    for (j, yj) in y.iter_mut().enumerate() {
        *yj = w
            .row_idx_of_col(j)
            .zip(w.val_of_col(j).iter())
            .map(|(i, v)| v * x[i])
            .sum();
    }
}

/// The rounding floor of the relative residual of `(lambda, phi)` (see the module documentation).
fn residual_floor(w: &SparseColMat<usize, f64>, mass: &[f64], lambda: f64, phi: &[f64]) -> f64 {
    let n = phi.len();
    let mut wabs = 0.0;
    let mut aphi = 0.0;
    for j in 0..n {
        let s: f64 = w
            .row_idx_of_col(j)
            .zip(w.val_of_col(j).iter())
            .map(|(i, v)| (v * phi[i]).abs())
            .sum();
        wabs += s * s;
        aphi += (mass[j] * phi[j]).powi(2);
    }
    let (wabs, aphi) = (wabs.sqrt(), aphi.sqrt());
    64.0 * f64::EPSILON * (wabs + lambda.abs() * aphi) / aphi
}

/// The relative residual `||W phi_i - lambda_i A phi_i|| / ||A phi_i||` (Euclidean norms, `A =
/// diag(mass)`) of every column of `vectors` (`n x k`) with `eigenvalues` (length `k`). Columns
/// are processed in parallel, each sequentially (deterministic). Cost `O(k nnz(W))`.
///
/// Mismatched sizes give `NaN` for the affected columns (never a panic).
pub fn relative_residuals(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    eigenvalues: &[f64],
    vectors: &Mat<f64>,
) -> Vec<f64> {
    let n = vectors.nrows();
    let ok = w.nrows() == n && w.ncols() == n && mass.len() == n;
    (0..vectors.ncols())
        .into_par_iter()
        .map(|i| {
            if !ok || i >= eigenvalues.len() {
                return f64::NAN;
            }
            let phi: Vec<f64> = vectors.col(i).iter().copied().collect();
            let mut wphi = vec![0.0; n];
            sym_matvec(w, &phi, &mut wphi);
            let lambda = eigenvalues[i];
            let (mut r, mut a) = (0.0, 0.0);
            for v in 0..n {
                let ap = mass[v] * phi[v];
                r += (wphi[v] - lambda * ap).powi(2);
                a += ap * ap;
            }
            (r / a).sqrt()
        })
        .collect()
}

/// Outcome of [`check_pairs`].
pub(crate) struct Checked {
    pub eigenvalues: Vec<f64>,
    pub vectors: Mat<f64>,
    /// For each pair, `residual / max(tolerance, floor)` (<= 1: the target is met).
    pub ratios: Vec<f64>,
    /// For each pair, `residual / max(HARD_LIMIT, floor)` (<= 1: acceptable at all).
    pub hard: Vec<f64>,
}

/// No pair with a relative residual above `max(HARD_LIMIT, floor)` is ever returned.
pub const HARD_LIMIT: f64 = 1e-8;

/// Rayleigh quotients, ascending sort, sign fix and residual check of candidate eigenvectors
/// (`n x k`, assumed mass-orthonormal).
pub(crate) fn check_pairs(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    phi: Mat<f64>,
    tolerance: f64,
) -> Checked {
    let n = phi.nrows();
    let k = phi.ncols();
    let rq: Vec<f64> = (0..k)
        .into_par_iter()
        .map(|i| {
            let p: Vec<f64> = phi.col(i).iter().copied().collect();
            let mut wp = vec![0.0; n];
            sym_matvec(w, &p, &mut wp);
            let num: f64 = p.iter().zip(&wp).map(|(a, b)| a * b).sum();
            let den: f64 = p.iter().zip(mass).map(|(a, m)| a * a * m).sum();
            num / den
        })
        .collect();
    let mut order: Vec<usize> = (0..k).collect();
    order.sort_by(|&a, &b| rq[a].total_cmp(&rq[b]).then(a.cmp(&b)));
    let eigenvalues: Vec<f64> = order.iter().map(|&src| rq[src]).collect();
    // Reorder the columns in place (column `dst` receives column `order[dst]`), following the
    // cycles of the permutation with one column of scratch: no second n x k matrix.
    use faer::reborrow::IntoConst;
    let mut vectors = phi;
    let mut done = vec![false; k];
    let mut tmp = vec![0.0; n];
    for start in 0..k {
        if done[start] || order[start] == start {
            done[start] = true;
            continue;
        }
        for (t, x) in tmp.iter_mut().zip(vectors.col(start).iter()) {
            *t = *x;
        }
        let mut dst = start;
        loop {
            done[dst] = true;
            let src = order[dst];
            if src == start {
                for (x, t) in vectors.col_mut(dst).iter_mut().zip(&tmp) {
                    *x = *t;
                }
                break;
            }
            let (mut d, s) = if dst < src {
                let (a, b) = vectors.as_mut().split_at_col_mut(src);
                (a.col_mut(dst), b.into_const().col(0))
            } else {
                let (a, b) = vectors.as_mut().split_at_col_mut(dst);
                (b.col_mut(0), a.into_const().col(src))
            };
            d.copy_from(s);
            dst = src;
        }
    }
    vectors.par_col_chunks_mut(1).for_each(|c| {
        let col = c.col_mut(0);
        let big = col.as_ref().iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let first = col
            .as_ref()
            .iter()
            .position(|x| x.abs() >= 0.5 * big)
            .unwrap_or(0);
        if col[first] < 0.0 {
            for x in col.iter_mut() {
                *x = -*x;
            }
        }
    });
    let res = relative_residuals(w, mass, &eigenvalues, &vectors);
    let floors: Vec<f64> = (0..k)
        .into_par_iter()
        .map(|i| {
            let p: Vec<f64> = vectors.col(i).iter().copied().collect();
            residual_floor(w, mass, eigenvalues[i], &p)
        })
        .collect();
    let ratios = (0..k).map(|i| res[i] / tolerance.max(floors[i])).collect();
    let hard = (0..k).map(|i| res[i] / HARD_LIMIT.max(floors[i])).collect();
    Checked {
        eigenvalues,
        vectors,
        ratios,
        hard,
    }
}

/// [`check_pairs`], then an error if a pair misses the target.
fn finalize(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    phi: Mat<f64>,
    tolerance: f64,
    what: &str,
) -> Result<(Vec<f64>, Mat<f64>), GeometryError> {
    let c = check_pairs(w, mass, phi, tolerance);
    if let Some((i, r)) = c.hard.iter().enumerate().find(|(_, r)| !(**r <= 1.0)) {
        return Err(GeometryError::Numerical(format!(
            "{what}: eigenpair {i} (lambda = {}) has a relative residual {r} times the limit {HARD_LIMIT:e}",
            c.eigenvalues[i]
        )));
    }
    Ok((c.eigenvalues, c.vectors))
}

/// The default or given shift for a problem of total area `area`.
pub(crate) fn shift_for(options: &EigenOptions, area: f64) -> f64 {
    options
        .shift
        .unwrap_or(-1e-2 * 4.0 * std::f64::consts::PI / area)
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::sparse::Triplet;

    #[test]
    fn check_pairs_sorts_in_place_and_fixes_signs() {
        // W = diag(1..=n), A = I: the unit vector e_i is an eigenvector of eigenvalue i + 1.
        let n = 10;
        let t: Vec<Triplet<usize, usize, f64>> =
            (0..n).map(|i| Triplet::new(i, i, (i + 1) as f64)).collect();
        let w = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).unwrap();
        let mass = vec![1.0; n];
        // Columns in an order of several cycles (and a fixed point), some with negative signs.
        let perm = [3usize, 7, 1, 0, 9, 4, 2, 8, 6];
        let phi = Mat::from_fn(n, perm.len(), |i, c| {
            if i == perm[c] {
                if c % 2 == 0 {
                    -1.0
                } else {
                    1.0
                }
            } else {
                0.0
            }
        });
        let checked = check_pairs(&w, &mass, phi, 1e-10);
        let mut sorted = perm.to_vec();
        sorted.sort_unstable();
        for (dst, &i) in sorted.iter().enumerate() {
            assert_eq!(checked.eigenvalues[dst], (i + 1) as f64);
            for v in 0..n {
                let want = if v == i { 1.0 } else { 0.0 };
                assert_eq!(checked.vectors[(v, dst)], want, "column {dst}, row {v}");
            }
        }
        assert!(checked.ratios.iter().all(|&r| r <= 1.0));
    }
}
