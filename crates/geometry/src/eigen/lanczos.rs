//! Block thick-restart Lanczos for the shift-invert operator (see the parent module for the method,
//! its guarantees and why it is hand-written), with its deterministic building blocks: the sparse
//! Cholesky of `W - sigma A` and chunked parallel dense products.

use super::{
    check_pairs, dense_symmetric_eigen, shift_for, sym_matvec, validate, EigenOptions, BLOCK,
    CHUNK, MEMORY_BUDGET,
};
use crate::shapes::SplitMix64;
use crate::GeometryError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::linalg::matmul::matmul;
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Accum, Conj, Mat, MatMut, MatRef, Par, Side};
use rayon::prelude::*;

/// Columns of a Lanczos block solved together by one task: a fixed grouping, so results do not
/// depend on the number of threads. One supernodal solve streams the whole factor once (twice:
/// forward and backward) whatever its number of right-hand sides, so wider groups cost less per
/// column; two groups of a block of [`BLOCK`] keep two threads busy.
const SOLVE_GROUP: usize = BLOCK / 2;

/// Columns solved together by one task in [`refine`] (`k` right-hand sides at once).
const REFINE_GROUP: usize = 8;

/// Rows per sub-chunk of the fused Gram-Schmidt pass ([`reorthogonalize`]): a sub-chunk of the
/// basis is read from memory once for its update and its second Gram product.
const SUB_CHUNK: usize = 256;

/// Maximum number of refinement steps ([`refine`]) per convergence check.
const REFINE_STEPS: usize = 3;

/// `W - sigma A` with the diagonal always present (only the lower triangle is used).
fn shifted_matrix(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    sigma: f64,
) -> SparseColMat<usize, f64> {
    let n = w.nrows();
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::new();
    let mut val = Vec::new();
    col_ptr.push(0);
    for (j, &mj) in mass.iter().enumerate() {
        let mut diag_done = false;
        for (i, &v) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter()) {
            if i < j {
                continue;
            }
            if i == j {
                row_idx.push(j);
                val.push(v - sigma * mj);
                diag_done = true;
            } else {
                if !diag_done {
                    row_idx.push(j);
                    val.push(-sigma * mj);
                    diag_done = true;
                }
                row_idx.push(i);
                val.push(v);
            }
        }
        if !diag_done {
            row_idx.push(j);
            val.push(-sigma * mj);
        }
        col_ptr.push(row_idx.len());
    }
    // Rows of a faer CSC column are sorted, so the lower part built above is sorted too.
    SparseColMat::new(
        SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx),
        val,
    )
}

/// A sequential sparse `LL^T` factorisation, ordered by [`super::ordering::nested_dissection`] or
/// by faer's AMD, whichever symbolic factor stores fewer entries (ties: nested dissection). The two
/// symbolic analyses cost `O(nnz(W) log n)` and `O(nnz(L))`, little beside the numeric factorisation.
struct Factor {
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl Factor {
    fn new(m: &SparseColMat<usize, f64>, sigma: f64) -> Result<Factor, GeometryError> {
        let n = m.nrows();
        let fwd = super::ordering::nested_dissection(m.symbolic());
        let inv = super::ordering::inverse_permutation(&fwd);
        let analyse = |ordering| {
            factorize_symbolic_cholesky(m.symbolic(), Side::Lower, ordering, Default::default())
                .map_err(|e| GeometryError::Numerical(format!("symbolic Cholesky failed: {e:?}")))
        };
        let nd = analyse(SymmetricOrdering::Custom(faer::perm::PermRef::new_checked(
            &fwd, &inv, n,
        )))?;
        let amd = analyse(SymmetricOrdering::Amd)?;
        let symbolic = if amd.len_val() < nd.len_val() {
            amd
        } else {
            nd
        };
        let values =
            crate::cholesky::numeric_llt(&symbolic, m.as_ref(), Par::Seq).map_err(|e| {
                GeometryError::Numerical(format!(
                    "W - sigma A (sigma = {sigma:e}) is not positive definite ({e}): W is not \
                 positive semi-definite or the shift is not below its smallest eigenvalue"
                ))
            })?;
        Ok(Factor { symbolic, values })
    }

    /// `x <- (W - sigma A)^{-1} x`, groups of `group` columns in parallel, each sequential.
    fn solve_in_place(&self, x: MatMut<'_, f64>, group: usize) {
        x.par_col_chunks_mut(group).for_each(|c| {
            let mut buf = MemBuffer::new(
                self.symbolic
                    .solve_in_place_scratch::<f64>(c.ncols(), Par::Seq),
            );
            LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
                Conj::No,
                c,
                Par::Seq,
                MemStack::new(&mut buf),
            );
        });
    }
}

/// The sum of the `p x q` partial results of the row chunks, in chunk order (so that the result
/// does not depend on the thread count).
fn sum_in_order(parts: &[Mat<f64>], p: usize, q: usize) -> Mat<f64> {
    let mut out = Mat::<f64>::zeros(p, q);
    for g in parts {
        for c in 0..q {
            for r in 0..p {
                out[(r, c)] += g[(r, c)];
            }
        }
    }
    out
}

/// `a^T b` (`a` is `n x p`, `b` is `n x q`), row chunks in parallel, summed in chunk order.
fn gram(a: MatRef<'_, f64>, b: MatRef<'_, f64>) -> Mat<f64> {
    let (p, q) = (a.ncols(), b.ncols());
    let parts: Vec<Mat<f64>> = a
        .par_row_chunks(CHUNK)
        .zip(b.par_row_chunks(CHUNK))
        .map(|(ac, bc)| {
            let mut g = Mat::<f64>::zeros(p, q);
            matmul(
                g.as_mut(),
                Accum::Replace,
                ac.transpose(),
                bc,
                1.0,
                Par::Seq,
            );
            g
        })
        .collect();
    sum_in_order(&parts, p, q)
}

/// `x <- x + alpha v s` (`Accum::Add`) or `x <- alpha v s` (`Accum::Replace`), row chunks in
/// parallel.
fn chunked_mul(
    x: MatMut<'_, f64>,
    accum: Accum,
    v: MatRef<'_, f64>,
    s: MatRef<'_, f64>,
    alpha: f64,
) {
    x.par_row_chunks_mut(CHUNK)
        .zip(v.par_row_chunks(CHUNK))
        .for_each(|(xc, vc)| matmul(xc, accum, vc, s, alpha, Par::Seq));
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Two passes of classical Gram-Schmidt of `x` against the orthonormal `basis`; returns the
/// accumulated coefficients `basis^T x_original`.
///
/// The first pass's update and the second pass's Gram product are fused by row sub-chunks of
/// [`SUB_CHUNK`] rows (the sub-chunk of `basis` is still in cache for the product), so `basis` is
/// streamed from memory three times instead of four; partial sums are per [`CHUNK`] rows, summed in
/// chunk order, as in [`gram`].
fn reorthogonalize(mut x: MatMut<'_, f64>, basis: MatRef<'_, f64>) -> Mat<f64> {
    let mut coef = gram(basis, x.rb());
    let c2 = update_and_gram(x.rb_mut(), basis, coef.as_ref());
    x.rb_mut()
        .par_row_chunks_mut(CHUNK)
        .zip(basis.par_row_chunks(CHUNK))
        .for_each(|(xc, bc)| subtract_product(xc, bc, c2.as_ref()));
    for c in 0..coef.ncols() {
        for r in 0..coef.nrows() {
            coef[(r, c)] += c2[(r, c)];
        }
    }
    coef
}

/// `x <- x - basis coef`, then returns `basis^T x` (the new `x`), by [`CHUNK`] rows in parallel,
/// each chunk processed by [`SUB_CHUNK`] rows and summed in chunk order.
fn update_and_gram(x: MatMut<'_, f64>, basis: MatRef<'_, f64>, coef: MatRef<'_, f64>) -> Mat<f64> {
    let (p, q) = (basis.ncols(), x.ncols());
    let parts: Vec<Mat<f64>> = x
        .par_row_chunks_mut(CHUNK)
        .zip(basis.par_row_chunks(CHUNK))
        .map(|(mut xc, bc)| {
            let mut g = Mat::<f64>::zeros(p, q);
            let rows = xc.nrows();
            let mut r0 = 0;
            while r0 < rows {
                let len = SUB_CHUNK.min(rows - r0);
                let bs = bc.subrows(r0, len);
                let mut xs = xc.rb_mut().subrows_mut(r0, len);
                subtract_product(xs.rb_mut(), bs, coef);
                matmul(
                    g.as_mut(),
                    Accum::Add,
                    bs.transpose(),
                    xs.rb(),
                    1.0,
                    Par::Seq,
                );
                r0 += len;
            }
            g
        })
        .collect();
    sum_in_order(&parts, p, q)
}

/// `x <- x - v s` for one row chunk, sequential. For `x` of [`BLOCK`] columns (the Lanczos
/// block) a hand-written kernel: `x` is copied to a row-major buffer and updated by four columns of
/// `v` at a time, so `v` is read once, as contiguous column streams (faer's general kernel is
/// slower for this tall-skinny shape); other widths use faer's `matmul`.
fn subtract_product(mut x: MatMut<'_, f64>, v: MatRef<'_, f64>, s: MatRef<'_, f64>) {
    const Q: usize = BLOCK;
    let (rows, p) = (x.nrows(), v.ncols());
    if x.ncols() != Q || v.row_stride() != 1 {
        matmul(x, Accum::Add, v, s, -1.0, Par::Seq);
        return;
    }
    let mut xr = vec![0.0f64; rows * Q];
    for c in 0..Q {
        for (i, xi) in x.rb().col(c).iter().enumerate() {
            xr[i * Q + c] = *xi;
        }
    }
    let col = |r: usize| -> &[f64] {
        v.col(r)
            .try_as_col_major()
            .expect("unit row stride")
            .as_slice()
    };
    let mut r = 0;
    while r + 4 <= p {
        let (c0, c1, c2, c3) = (col(r), col(r + 1), col(r + 2), col(r + 3));
        let sr: [[f64; Q]; 4] = std::array::from_fn(|q| std::array::from_fn(|c| s[(r + q, c)]));
        for (i, xi) in xr.chunks_exact_mut(Q).enumerate() {
            let (a0, a1, a2, a3) = (c0[i], c1[i], c2[i], c3[i]);
            for c in 0..Q {
                xi[c] -= a0 * sr[0][c] + a1 * sr[1][c] + a2 * sr[2][c] + a3 * sr[3][c];
            }
        }
        r += 4;
    }
    while r < p {
        let c0 = col(r);
        let sr: [f64; Q] = std::array::from_fn(|c| s[(r, c)]);
        for (i, xi) in xr.chunks_exact_mut(Q).enumerate() {
            for c in 0..Q {
                xi[c] -= c0[i] * sr[c];
            }
        }
        r += 1;
    }
    for c in 0..Q {
        for (i, xi) in x.rb_mut().col_mut(c).iter_mut().enumerate() {
            *xi = xr[i * Q + c];
        }
    }
}

/// `x <- x s` in place (`x` is `n x p`, `s` is `p x q` with `q <= p`; the first `q` columns of `x`
/// receive the product, the others are left as they are), by [`CHUNK`] rows in parallel with one
/// chunk-sized temporary per task: no `n x q` allocation. The arithmetic is that of
/// [`chunked_mul`] into a new matrix.
fn transform_in_place(x: MatMut<'_, f64>, s: MatRef<'_, f64>) {
    let q = s.ncols();
    x.par_row_chunks_mut(CHUNK).for_each(|xc| {
        let mut t = Mat::<f64>::zeros(xc.nrows(), q);
        matmul(
            t.as_mut(),
            Accum::Replace,
            xc.rb().subcols(0, s.nrows()),
            s,
            1.0,
            Par::Seq,
        );
        xc.subcols_mut(0, q).copy_from(&t);
    });
}

/// `a^T diag(scale) b`, row chunks in parallel (one scaled chunk of `a` at a time), summed in
/// chunk order.
fn gram_scaled(a: MatRef<'_, f64>, b: MatRef<'_, f64>, scale: &[f64]) -> Mat<f64> {
    let (p, q) = (a.ncols(), b.ncols());
    let parts: Vec<Mat<f64>> = a
        .par_row_chunks(CHUNK)
        .zip(b.par_row_chunks(CHUNK))
        .zip(scale.par_chunks(CHUNK))
        .map(|((ac, bc), sc)| {
            let sa = Mat::from_fn(ac.nrows(), p, |i, c| sc[i] * ac[(i, c)]);
            let mut g = Mat::<f64>::zeros(p, q);
            matmul(
                g.as_mut(),
                Accum::Replace,
                sa.transpose(),
                bc,
                1.0,
                Par::Seq,
            );
            g
        })
        .collect();
    sum_in_order(&parts, p, q)
}

/// Orthonormalises the columns of `x` (already orthogonal to `basis`) in place and returns the
/// upper-triangular `B` with `x_in = x_out B`. A column whose remaining norm is below `1e-8` times
/// `reference[c]` is numerically in the span of the others: it is replaced by a random unit vector
/// orthogonal to `basis` and the previous columns, and `B[c, c] = 0`.
fn orthonormalize_block(
    mut x: MatMut<'_, f64>,
    basis: MatRef<'_, f64>,
    reference: &[f64],
    rng: &mut SplitMix64,
) -> Mat<f64> {
    let (n, b) = (x.nrows(), x.ncols());
    let mut bm = Mat::<f64>::zeros(b, b);
    for c in 0..b {
        let mut col: Vec<f64> = x.rb().col(c).iter().copied().collect();
        for _ in 0..2 {
            for p in 0..c {
                let prev: Vec<f64> = x.rb().col(p).iter().copied().collect();
                let r = dot(&prev, &col);
                for (v, q) in col.iter_mut().zip(&prev) {
                    *v -= r * q;
                }
                bm[(p, c)] += r;
            }
        }
        let nrm = dot(&col, &col).sqrt();
        if nrm > 1e-8 * reference[c] && nrm > 0.0 {
            bm[(c, c)] = nrm;
            for v in &mut col {
                *v /= nrm;
            }
        } else {
            // Replace by a random direction orthogonal to everything so far.
            let mut r = Mat::<f64>::zeros(n, 1);
            for i in 0..n {
                r[(i, 0)] = rng.symmetric();
            }
            if basis.ncols() > 0 {
                reorthogonalize(r.as_mut(), basis);
            }
            col = r.col(0).iter().copied().collect();
            for _ in 0..2 {
                for p in 0..c {
                    let prev: Vec<f64> = x.rb().col(p).iter().copied().collect();
                    let s = dot(&prev, &col);
                    for (v, q) in col.iter_mut().zip(&prev) {
                        *v -= s * q;
                    }
                }
            }
            let l = dot(&col, &col).sqrt();
            for v in &mut col {
                *v /= l;
            }
        }
        for (i, v) in col.into_iter().enumerate() {
            x[(i, c)] = v;
        }
    }
    bm
}

/// One step of inverse subspace iteration followed by Rayleigh-Ritz for the pencil `(W, A)`:
/// `X = (W - sigma A)^{-1} A Phi`, columns scaled to unit A-norm, then the `k x k` problem
/// `X^T W X c = lambda X^T A X c` solved through `G^{-1/2}` (`G = X^T A X ~ I`). Besides one more
/// step of convergence, this removes the unstructured rounding noise that the Krylov arithmetic
/// leaves in the Ritz vectors (noise that `W` amplifies by `max W_ii / A_ii`): the new vectors come
/// out of a backward-stable solve and an almost diagonal recombination. Cost: `k` solves (in groups
/// of [`REFINE_GROUP`]), `O(n k^2)`; memory: the `n x k` result and one `n x REFINE_GROUP` block
/// of `W X` at a time.
fn refine(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    factor: &Factor,
    phi: MatRef<'_, f64>,
) -> Result<Mat<f64>, GeometryError> {
    let (n, k) = (phi.nrows(), phi.ncols());
    let mut x = Mat::from_fn(n, k, |i, c| mass[i] * phi[(i, c)]);
    factor.solve_in_place(x.as_mut(), REFINE_GROUP);
    x.par_col_chunks_mut(1).for_each(|mut c| {
        let nrm = (0..n)
            .map(|i| mass[i] * c[(i, 0)] * c[(i, 0)])
            .sum::<f64>()
            .sqrt();
        for i in 0..n {
            c[(i, 0)] /= nrm;
        }
    });
    let g = gram_scaled(x.as_ref(), x.as_ref(), mass);
    // X^T W X by blocks of columns of W X.
    let mut kk = Mat::<f64>::zeros(k, k);
    let mut wx = Mat::<f64>::zeros(n, REFINE_GROUP.min(k));
    let mut c0 = 0;
    while c0 < k {
        let len = REFINE_GROUP.min(k - c0);
        let xb = x.as_ref().subcols(c0, len);
        let mut wb = wx.as_mut().subcols_mut(0, len);
        wb.rb_mut()
            .par_col_chunks_mut(1)
            .enumerate()
            .for_each(|(c, mut out)| {
                let xc: Vec<f64> = xb.col(c).iter().copied().collect();
                let mut y = vec![0.0; n];
                sym_matvec(w, &xc, &mut y);
                for (i, v) in y.into_iter().enumerate() {
                    out[(i, 0)] = v;
                }
            });
        let part = gram(x.as_ref(), wb.rb());
        kk.subcols_mut(c0, len).copy_from(&part);
        c0 += len;
    }
    drop(wx);
    let sym = |m: Mat<f64>| Mat::from_fn(k, k, |i, j| 0.5 * (m[(i, j)] + m[(j, i)]));
    let g = sym(g);
    let kk = sym(kk);
    let (gd, gq) = dense_symmetric_eigen(g.as_ref())?;
    if !(gd[0] > 1e-8) {
        return Err(GeometryError::Numerical(format!(
            "refinement: the iterated basis is numerically dependent (smallest Gram eigenvalue {:e})",
            gd[0]
        )));
    }
    let ginv_half = Mat::from_fn(k, k, |i, j| {
        (0..k)
            .map(|l| gq[(i, l)] * gq[(j, l)] / gd[l].sqrt())
            .sum::<f64>()
    });
    let t = sym(&ginv_half * &kk * &ginv_half);
    let (_, u) = dense_symmetric_eigen(t.as_ref())?;
    let coef = &ginv_half * &u;
    transform_in_place(x.as_mut(), coef.as_ref());
    Ok(x)
}

/// The `k` smallest eigenpairs of `W phi = lambda A phi` by block thick-restart Lanczos on the
/// shift-invert operator, whatever `n` (the parent module describes the method and guarantees).
/// Memory `O(n m)` with `m = max(2k + 2 BLOCK, k + 4 BLOCK)` (capped by `MEMORY_BUDGET`; the parent
/// module itemises it); time: one sparse
/// factorisation, about `m + restarts (m - k) / 2` solves and `O(n m^2)` per restart cycle.
///
/// # Errors
/// As [`super::smallest_generalized_eigenpairs`], and [`GeometryError::InvalidArgument`] if `n` is
/// too small for the Krylov space (`k + 4 BLOCK > n`): use [`super::dense_eigenpairs`] then.
pub fn lanczos_eigenpairs(
    w: &SparseColMat<usize, f64>,
    mass: &[f64],
    k: usize,
    options: &EigenOptions,
) -> Result<(Vec<f64>, Mat<f64>), GeometryError> {
    let n = validate(w, mass, k, options)?;
    let b = BLOCK;
    let mut m = (2 * k + 2 * b).max(k + 4 * b);
    if n.saturating_mul(m + b) > MEMORY_BUDGET {
        m = (MEMORY_BUDGET / n).saturating_sub(b).max(k + 3 * b);
    }
    m = m.min(n.saturating_sub(b));
    if m < k + 3 * b {
        return Err(GeometryError::InvalidArgument(format!(
            "n = {n} is too small for a Lanczos space of {} vectors for k = {k}: use the dense solver",
            k + 4 * b
        )));
    }
    let keep = k + (m - k) / 2;
    let area: f64 = mass.iter().sum();
    let sigma = shift_for(options, area);
    let d: Vec<f64> = mass.iter().map(|x| x.sqrt()).collect();
    let dinv: Vec<f64> = d.iter().map(|x| 1.0 / x).collect();
    let factor = Factor::new(&shifted_matrix(w, mass, sigma), sigma)?;

    let op = |q: MatRef<'_, f64>| -> Mat<f64> {
        let mut x = Mat::<f64>::zeros(n, q.ncols());
        for c in 0..q.ncols() {
            for i in 0..n {
                x[(i, c)] = d[i] * q[(i, c)];
            }
        }
        factor.solve_in_place(x.as_mut(), SOLVE_GROUP);
        for c in 0..q.ncols() {
            for i in 0..n {
                x[(i, c)] *= d[i];
            }
        }
        x
    };
    // (C - sigma) q, column by column in parallel.
    let shifted_c = |q: MatRef<'_, f64>| -> Mat<f64> {
        let cols: Vec<Vec<f64>> = (0..q.ncols())
            .into_par_iter()
            .map(|c| {
                let x: Vec<f64> = (0..n).map(|i| dinv[i] * q[(i, c)]).collect();
                let mut y = vec![0.0; n];
                sym_matvec(w, &x, &mut y);
                (0..n).map(|i| dinv[i] * y[i] - sigma * q[(i, c)]).collect()
            })
            .collect();
        Mat::from_fn(n, q.ncols(), |i, c| cols[c][i])
    };

    let mut rng = SplitMix64(0x746f_6675_6c61_6e63);
    let mut v = Mat::<f64>::zeros(n, m + b);
    let mut h = Mat::<f64>::zeros(m + b, m + b);
    {
        let mut start = Mat::<f64>::zeros(n, b);
        for c in 0..b {
            for i in 0..n {
                start[(i, c)] = rng.symmetric();
            }
        }
        let reference: Vec<f64> = (0..b).map(|c| start.col(c).norm_l2()).collect();
        orthonormalize_block(start.as_mut(), v.subcols(0, 0), &reference, &mut rng);
        v.subcols_mut(0, b).copy_from(&start);
    }
    let mut j = 0usize;
    let mut last_b = Mat::<f64>::zeros(b, b);
    let mut target = options.tolerance;
    let mut previous_worst = f64::INFINITY;
    let mut previous_est = f64::INFINITY;
    let mut restart = 0usize;
    loop {
        // Expand the basis until it holds (about) m vectors.
        while j + b <= m {
            let mut x = op(v.subcols(j, b));
            let reference: Vec<f64> = (0..b).map(|c| x.col(c).norm_l2()).collect();
            let basis = v.subcols(0, j + b);
            let coef = reorthogonalize(x.as_mut(), basis);
            for c in 0..b {
                for r in 0..j + b {
                    h[(r, j + c)] = coef[(r, c)];
                    h[(j + c, r)] = coef[(r, c)];
                }
            }
            for c in 0..b {
                for c2 in 0..c {
                    let s = 0.5 * (coef[(j + c2, c)] + coef[(j + c, c2)]);
                    h[(j + c2, j + c)] = s;
                    h[(j + c, j + c2)] = s;
                }
            }
            let bm = orthonormalize_block(x.as_mut(), basis, &reference, &mut rng);
            v.subcols_mut(j + b, b).copy_from(&x);
            for r in 0..b {
                for c in 0..b {
                    h[(j + b + r, j + c)] = bm[(r, c)];
                    h[(j + c, j + b + r)] = bm[(r, c)];
                }
            }
            last_b = bm;
            j += b;
        }

        // Rayleigh-Ritz; Ritz values theta descending = eigenvalues ascending.
        let (theta_asc, s) = dense_symmetric_eigen(h.submatrix(0, 0, j, j))?;
        let desc: Vec<usize> = (0..j).rev().collect();
        let coupling = |i: usize| -> Vec<f64> {
            (0..b)
                .map(|r| (0..b).map(|c| last_b[(r, c)] * s[(j - b + c, i)]).sum())
                .collect()
        };
        let z_res = shifted_c(v.subcols(j, b));
        let g = gram(z_res.as_ref(), z_res.as_ref());
        // Worst ratio of the wanted Ritz residual estimates to the internal target.
        let est_worst = desc[..k]
            .iter()
            .map(|&i| {
                let z = coupling(i);
                let mut q = 0.0;
                for r in 0..b {
                    for c in 0..b {
                        q += z[r] * g[(r, c)] * z[c];
                    }
                }
                q.max(0.0).sqrt() / theta_asc[i] / target
            })
            .fold(
                0.0f64,
                |a, x| if x.is_nan() { f64::INFINITY } else { a.max(x) },
            );
        let converged = est_worst <= 1.0;
        // The estimates stopped improving (rounding in the Krylov relation): look at the truth.
        let est_stalled = est_worst >= 0.5 * previous_est;
        previous_est = est_worst;

        // Check the true residuals when the estimates say converged, stall, or are within 1e3 of
        // the target (refinement typically gains 10-100x), and at the last restart.
        if converged || est_stalled || est_worst <= 1e3 || restart >= options.max_restarts {
            let sk = Mat::from_fn(j, k, |r, c| s[(r, desc[c])]);
            let mut y = Mat::<f64>::zeros(n, k);
            chunked_mul(
                y.as_mut(),
                Accum::Replace,
                v.subcols(0, j),
                sk.as_ref(),
                1.0,
            );
            // phi = D^{-1} y, in place.
            y.par_col_chunks_mut(1).for_each(|mut c| {
                for (i, di) in dinv.iter().enumerate() {
                    c[(i, 0)] *= di;
                }
            });
            let phi = y;
            let worst_of = |r: &[f64]| {
                r.iter().fold(
                    0.0f64,
                    |a, &x| if x.is_nan() { f64::INFINITY } else { a.max(x) },
                )
            };
            // Up to REFINE_STEPS refinements while they keep halving the worst residual.
            // A failed refinement (dependent iterated basis) falls back to the Ritz vectors.
            // At most two n x k matrices (the current and the next candidates) live at once.
            let phi = refine(w, mass, &factor, phi.as_ref()).unwrap_or(phi);
            let mut checked = check_pairs(w, mass, phi, options.tolerance);
            let mut worst = worst_of(&checked.ratios);
            for _ in 1..REFINE_STEPS {
                if worst <= 1.0 {
                    break;
                }
                let Ok(next) = refine(w, mass, &factor, checked.vectors.as_ref()) else {
                    break;
                };
                let next_checked = check_pairs(w, mass, next, options.tolerance);
                let next_worst = worst_of(&next_checked.ratios);
                let better = next_worst < worst;
                let halved = next_worst <= 0.5 * worst;
                if better {
                    checked = next_checked;
                    worst = next_worst;
                }
                if !halved {
                    break;
                }
            }
            let hard_ok = worst_of(&checked.hard) <= 1.0;
            // Stagnation: the true residuals stopped improving since the previous check.
            let stagnated = worst >= 0.9 * previous_worst;
            if worst <= 1.0 || (hard_ok && (stagnated || restart >= options.max_restarts)) {
                return Ok((checked.eigenvalues, checked.vectors));
            }
            if restart >= options.max_restarts {
                return Err(GeometryError::Numerical(format!(
                    "Lanczos did not converge in {} restarts: the worst relative residual is \
                     {worst:.3e} times the target {:e} (and above the limit {:e})",
                    options.max_restarts,
                    options.tolerance,
                    super::HARD_LIMIT
                )));
            }
            if converged {
                target /= 2.0 * worst;
            }
            previous_worst = worst;
        }

        // Thick restart with the `keep` best Ritz vectors and the residual block.
        // In place, by row chunks (V[:, ..keep] = V[:, ..j] S): no n x keep copy.
        let sp = Mat::from_fn(j, keep, |r, c| s[(r, desc[c])]);
        transform_in_place(v.subcols_mut(0, j), sp.as_ref());
        let residual_block = v.subcols(j, b).to_owned();
        v.subcols_mut(keep, b).copy_from(&residual_block);
        let couplings: Vec<Vec<f64>> = desc[..keep].iter().map(|&i| coupling(i)).collect();
        h.fill(0.0);
        for (c, &i) in desc[..keep].iter().enumerate() {
            h[(c, c)] = theta_asc[i];
            for r in 0..b {
                h[(keep + r, c)] = couplings[c][r];
                h[(c, keep + r)] = couplings[c][r];
            }
        }
        j = keep;
        restart += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chunked_products_match_plain_ones() {
        let n = 2 * CHUNK + 17;
        let a = Mat::from_fn(n, 5, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        let b = Mat::from_fn(n, 3, |i, j| ((i * 5 + j) % 13) as f64 * 0.1);
        let g = gram(a.as_ref(), b.as_ref());
        let plain = a.transpose() * &b;
        assert!((&g - &plain).norm_max() <= 1e-9 * plain.norm_max());
        let s = Mat::from_fn(5, 3, |i, j| (i + 2 * j) as f64);
        let mut x = b.clone();
        chunked_mul(x.as_mut(), Accum::Add, a.as_ref(), s.as_ref(), -1.0);
        let plain = &b - &a * &s;
        assert!((&x - &plain).norm_max() <= 1e-12 * plain.norm_max());
    }

    #[test]
    fn fused_and_hand_written_kernels_match_plain_products() {
        let n = CHUNK + 3 * SUB_CHUNK + 5;
        let v = Mat::from_fn(n, 13, |i, j| ((i * 3 + j * 7) % 17) as f64 * 0.1 - 0.8);
        for q in [BLOCK, 3] {
            let x = Mat::from_fn(n, q, |i, j| ((i * 5 + j * 11) % 19) as f64 * 0.1);
            let s = Mat::from_fn(13, q, |i, j| (i as f64 - 2.0 * j as f64) * 0.01);
            let plain = &x - &v * &s;
            let mut y = x.clone();
            subtract_product(y.as_mut(), v.as_ref(), s.as_ref());
            assert!(
                (&y - &plain).norm_max() <= 1e-12 * plain.norm_max(),
                "q = {q}"
            );
            let mut z = x.clone();
            let g = update_and_gram(z.as_mut(), v.as_ref(), s.as_ref());
            assert!((&z - &plain).norm_max() <= 1e-12 * plain.norm_max());
            let gp = v.transpose() * &plain;
            assert!((&g - &gp).norm_max() <= 1e-10 * gp.norm_max());
        }
        // Reorthogonalisation leaves x orthogonal to an orthonormal basis.
        let mut basis = v.clone();
        let reference: Vec<f64> = (0..13).map(|c| v.col(c).norm_l2()).collect();
        let empty = Mat::<f64>::zeros(n, 0);
        orthonormalize_block(
            basis.as_mut(),
            empty.as_ref(),
            &reference,
            &mut SplitMix64(2),
        );
        let mut x = Mat::from_fn(n, BLOCK, |i, j| ((i * 5 + j * 11) % 19) as f64 * 0.1);
        let x0 = x.clone();
        let coef = reorthogonalize(x.as_mut(), basis.as_ref());
        assert!((basis.transpose() * &x).norm_max() <= 1e-12 * x0.norm_max());
        assert!((&x + &basis * &coef - &x0).norm_max() <= 1e-12 * x0.norm_max());
        // In-place transform and the scaled Gram product.
        let s = Mat::from_fn(13, 9, |i, j| ((i + 3 * j) % 5) as f64 - 2.0);
        let mut t = v.clone();
        transform_in_place(t.as_mut(), s.as_ref());
        let plain = &v * &s;
        assert!((t.subcols(0, 9) - &plain).norm_max() <= 1e-12 * plain.norm_max());
        assert_eq!(t.subcols(9, 4), v.subcols(9, 4));
        let scale: Vec<f64> = (0..n).map(|i| 1.0 + (i % 7) as f64).collect();
        let sv = Mat::from_fn(n, 13, |i, j| scale[i] * v[(i, j)]);
        let plain = v.transpose() * &sv;
        let g = gram_scaled(v.as_ref(), v.as_ref(), &scale);
        assert!((&g - &plain).norm_max() <= 1e-10 * plain.norm_max());
    }

    #[test]
    fn block_orthonormalisation_handles_dependent_columns() {
        let n = 50;
        let mut rng = SplitMix64(1);
        let mut x = Mat::from_fn(n, 4, |i, _| i as f64);
        x[(3, 1)] += 1.0;
        let x0 = x.clone();
        let reference: Vec<f64> = (0..4).map(|c| x.col(c).norm_l2()).collect();
        let empty = Mat::<f64>::zeros(n, 0);
        let bm = orthonormalize_block(x.as_mut(), empty.as_ref(), &reference, &mut rng);
        let qtq = x.transpose() * &x;
        assert!((&qtq - Mat::<f64>::identity(4, 4)).norm_max() < 1e-12);
        assert!((&x * &bm - &x0).norm_max() < 1e-9 * x0.norm_max());
        assert_eq!(bm[(2, 2)], 0.0);
    }
}
