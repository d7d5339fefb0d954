//! Conversions between point-to-point maps and functional maps.
//!
//! Direction conventions (pyFM's, see the crate doc): `fmap_12` is `k2 x k1` and carries the
//! coefficients of a function on shape 1 to shape 2; `p2p_21` has one entry per vertex of shape 2,
//! the vertex of shape 1 it maps to. A function `f1` on shape 1 is *pulled back* by `p2p_21` to the
//! function `f2[y] = f1[p2p_21[y]]` on shape 2, i.e. `f2 = Pi_21 f1` with `Pi_21` the `n2 x n1`
//! selection matrix, and in the reduced bases `fmap_12 = Phi2^+ Pi_21 Phi1`, `Phi^+ = Phi^T A`.
//! The point map goes 2 -> 1 while the functional map goes 1 -> 2: functions travel against points.
//!
//! Converting back, [`p2p_21_from_fmap_12`] asks that the image `C a` of every delta-like function
//! match: vertex `y` of shape 2 is sent to the vertex `x` of shape 1 whose spectral embedding
//! `(Phi1 C^T)[x, :]` is nearest to `Phi2[y, :]` (Ovsjanikov et al. 2012); the *adjoint* variant
//! [`p2p_21_from_fmap_12_adjoint`] compares `Phi1[x, :]` with `(Phi2 C)[y, :]` instead (exact when
//! `C` is orthonormal, and the better-posed one when `k2 > k1`).

use crate::nearest::{
    group_centres, nearest_rows, nearest_rows_checked, nearest_rows_dual, nearest_rows_pruned,
    row_major, PointClusters, Rows, QUERY_GROUP,
};
use crate::FmapError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatMut, MatRef, Par};
use rayon::prelude::*;
use tofu_geometry::eigen::Eigenbasis;

fn check_k(name: &str, k: usize, basis: &Eigenbasis) -> Result<(), FmapError> {
    if k == 0 || k > basis.k() {
        return Err(FmapError::InvalidArgument(format!(
            "{name} = {k} must be in 1..={} (the size of its basis)",
            basis.k()
        )));
    }
    Ok(())
}

fn check_p2p(name: &str, p2p: &[usize], n_out: usize, n_target: usize) -> Result<(), FmapError> {
    if p2p.len() != n_out {
        return Err(FmapError::Dimension(format!(
            "{name} has {} entries, expected {n_out} (one per vertex of its source shape)",
            p2p.len()
        )));
    }
    if let Some((i, &x)) = p2p.iter().enumerate().find(|(_, &x)| x >= n_target) {
        return Err(FmapError::InvalidArgument(format!(
            "{name}[{i}] = {x} is not a vertex of a shape with {n_target} vertices"
        )));
    }
    Ok(())
}

/// Low-level [`fmap_12_from_p2p_21`] on raw matrices: `Phi2^T diag(mass2) Phi1[p2p_21, :]` with
/// `phi1` (`n1 x k1`), `phi2` (`n2 x k2`), `mass2` (`n2`) already truncated and checked. Writes the
/// `k2 x k1` result into `out`, using `gather` (`n2 x k1`) as scratch. Cost `2 n2 k1 k2` flops.
pub(crate) fn fmap_from_p2p_into(
    p2p_21: &[usize],
    phi1: MatRef<'_, f64>,
    phi2: MatRef<'_, f64>,
    mass2: &[f64],
    gather: &mut Mat<f64>,
    out: &mut Mat<f64>,
) {
    let (n2, k1, k2) = (phi2.nrows(), phi1.ncols(), phi2.ncols());
    gather.resize_with(n2, k1, |_, _| 0.0);
    // Columns in parallel (each written by one task: the same values for any thread count).
    gather
        .as_mut()
        .par_col_chunks_mut(1)
        .enumerate()
        .for_each(|(j, mut dst)| {
            let src = phi1.col(j);
            for y in 0..n2 {
                dst[(y, 0)] = mass2[y] * src[p2p_21[y]];
            }
        });
    out.resize_with(k2, k1, |_, _| 0.0);
    product_in_blocks(out.as_mut(), phi2.transpose(), gather.as_ref(), false);
}

/// The functional map `fmap_12 = Phi2[:, :k2]^T A2 Phi1[p2p_21, :k1]` (`k2 x k1`) of a point map
/// `p2p_21` (length `n2`, entries in `0..n1`). Cost `2 n2 k1 k2` flops plus a gather of `n2 k1`
/// values.
///
/// # Errors
/// [`FmapError::Dimension`] if `p2p_21.len() != n2`; [`FmapError::InvalidArgument`] if an entry is
/// not a vertex of shape 1, or `k1` / `k2` is 0 or exceeds its basis.
pub fn fmap_12_from_p2p_21(
    p2p_21: &[usize],
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
    k1: usize,
    k2: usize,
) -> Result<Mat<f64>, FmapError> {
    check_k("k1", k1, basis1)?;
    check_k("k2", k2, basis2)?;
    check_p2p("p2p_21", p2p_21, basis2.n(), basis1.n())?;
    if basis2.mass.len() != basis2.n() {
        return Err(FmapError::Dimension(format!(
            "basis2 has {} masses for {} vertices",
            basis2.mass.len(),
            basis2.n()
        )));
    }
    let mut gather = Mat::zeros(0, 0);
    let mut out = Mat::zeros(0, 0);
    fmap_from_p2p_into(
        p2p_21,
        basis1.vectors.as_ref().subcols(0, k1),
        basis2.vectors.as_ref().subcols(0, k2),
        &basis2.mass,
        &mut gather,
        &mut out,
    );
    Ok(out)
}

fn check_fmap(
    fmap_12: MatRef<'_, f64>,
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
) -> Result<(usize, usize), FmapError> {
    let (k2, k1) = (fmap_12.nrows(), fmap_12.ncols());
    if k1 == 0 || k1 > basis1.k() || k2 == 0 || k2 > basis2.k() {
        return Err(FmapError::Dimension(format!(
            "fmap_12 is {k2} x {k1} but must be k2 x k1 with 1 <= k1 <= {} and 1 <= k2 <= {}",
            basis1.k(),
            basis2.k()
        )));
    }
    Ok((k1, k2))
}

/// Scratch buffer of [`p2p_from_fmap_into`], reused across the iterations of a refinement.
#[derive(Default)]
pub(crate) struct Embedding {
    /// `Phi1 C^T`, `n1 x k2`, row-major (the layout the searches read).
    rows: Vec<f64>,
}

/// The search plan of an iterative refinement (ZoomOut, ICP): groupings of both shapes' vertices
/// by their final-size spectral embeddings, made once and reused by every conversion (the
/// embeddings `Phi1 C^T` are near-isometric images of `Phi1`, and the queries `Phi2` only grow),
/// `Phi2` stored row by row, and the centres of its query groups (a prefix of the columns has the
/// prefix of the centres); none of it below [`PRUNE_MIN_POINTS`] vertices (dense search).
pub(crate) struct SearchPlan {
    groups: Option<(PointClusters, PointClusters)>,
    /// `Phi2` (all `stride` columns given), row-major.
    phi2_rows: Vec<f64>,
    /// Centres of the query groups, row-major with `stride` columns.
    group_centres: Vec<f64>,
    stride: usize,
}

impl SearchPlan {
    /// The plan for searches between `phi1` (`n1 x K1`) and `phi2` (`n2 x K2`) at any sizes up to
    /// these.
    pub(crate) fn new(
        phi1: MatRef<'_, f64>,
        phi2: MatRef<'_, f64>,
    ) -> Result<SearchPlan, FmapError> {
        let groups = if phi1.nrows() >= PRUNE_MIN_POINTS {
            let points = PointClusters::from_points(phi1)?;
            let queries = PointClusters::from_points(phi2)?.split(phi2, QUERY_GROUP)?;
            Some((points, queries))
        } else {
            None
        };
        let stride = phi2.ncols();
        // Only the grouped search reads Phi2 row by row; it checks the queries here once, not at
        // every search (the dense one checks them itself).
        let phi2_rows = if groups.is_some() {
            row_major(phi2)
        } else {
            Vec::new()
        };
        let mut centres = Vec::new();
        if let Some((_, queries)) = &groups {
            let rows = Rows::new(&phi2_rows, phi2.nrows(), stride, stride)?;
            if let Some((i, j, v)) = rows.first_non_finite() {
                return Err(FmapError::InvalidArgument(format!(
                    "basis of shape 2: entry [{i}, {j}] = {v} is not finite"
                )));
            }
            centres = group_centres(rows, queries);
        }
        Ok(SearchPlan {
            groups,
            phi2_rows,
            group_centres: centres,
            stride,
        })
    }
}

/// Low-level [`p2p_21_from_fmap_12`] on raw truncated matrices `phi1` (`n1 x k1`), `phi2`
/// (`n2 x k2`, the first `k2` columns of the plan's `Phi2` when a `plan` is given), with `scratch`
/// for the embedding. With a plan the embedding is searched row by row with
/// [`crate::nearest::nearest_rows_dual`]'s method; without, as [`p2p_21_from_fmap_12`].
pub(crate) fn p2p_from_fmap_into(
    fmap_12: MatRef<'_, f64>,
    phi1: MatRef<'_, f64>,
    phi2: MatRef<'_, f64>,
    scratch: &mut Embedding,
    plan: Option<&SearchPlan>,
    hint: Option<&[usize]>,
) -> Result<Vec<usize>, FmapError> {
    let (n1, k2) = (phi1.nrows(), fmap_12.nrows());
    // Phi1 C^T (n1 x k2), written row by row (the layout every search reads) by one product.
    let rows = &mut scratch.rows;
    rows.resize(n1 * k2, 0.0);
    product_in_blocks(
        MatMut::from_row_major_slice_mut(rows, n1, k2),
        phi1,
        fmap_12.transpose(),
        true,
    );
    match plan {
        Some(SearchPlan {
            groups: Some((points, queries)),
            phi2_rows,
            group_centres,
            stride,
        }) => {
            let n_g = queries.n_groups();
            nearest_rows_checked(
                Rows::new(rows, n1, k2, k2)?,
                Rows::new(phi2_rows, phi2.nrows(), k2, *stride)?,
                points,
                Some(queries),
                false,
                hint,
                Some(Rows::new(group_centres, n_g, k2, *stride)?),
            )
        }
        _ => nearest_spectral(MatRef::from_row_major_slice(rows, n1, k2), phi2),
    }
}

/// `dst = lhs rhs`, split into 4 fixed blocks of rows (`by_rows`) or columns computed in parallel
/// (sequential products inside a block): the split depends only on the sizes, so the result does
/// not depend on the thread count.
fn product_in_blocks(
    dst: MatMut<'_, f64>,
    lhs: MatRef<'_, f64>,
    rhs: MatRef<'_, f64>,
    by_rows: bool,
) {
    fn go(
        dst: MatMut<'_, f64>,
        lhs: MatRef<'_, f64>,
        rhs: MatRef<'_, f64>,
        by_rows: bool,
        depth: u32,
    ) {
        let len = if by_rows { dst.nrows() } else { dst.ncols() };
        if depth == 0 || len < 64 {
            matmul(dst, Accum::Replace, lhs, rhs, 1.0, Par::Seq);
            return;
        }
        let h = len / 2;
        if by_rows {
            let (top, bottom) = dst.split_at_row_mut(h);
            let (l0, l1) = lhs.split_at_row(h);
            rayon::join(
                || go(top, l0, rhs, by_rows, depth - 1),
                || go(bottom, l1, rhs, by_rows, depth - 1),
            );
        } else {
            let (left, right) = dst.split_at_col_mut(h);
            let (r0, r1) = rhs.split_at_col(h);
            rayon::join(
                || go(left, lhs, r0, by_rows, depth - 1),
                || go(right, lhs, r1, by_rows, depth - 1),
            );
        }
    }
    go(dst, lhs, rhs, by_rows, 2)
}

/// Point sets of at least this many rows are searched with [`nearest_rows_pruned`] (spectral
/// embeddings of surfaces prune well), smaller ones with the dense [`nearest_rows`]; both return the
/// same indices.
pub const PRUNE_MIN_POINTS: usize = 2048;

/// Point sets of at least this many rows are searched with the queries grouped too
/// ([`nearest_rows_dual`], with super-clusters): the cost per query then stops growing with the
/// number of points.
pub const DUAL_MIN_POINTS: usize = 24 * 1024;

fn nearest_spectral(
    points: MatRef<'_, f64>,
    queries: MatRef<'_, f64>,
) -> Result<Vec<usize>, FmapError> {
    if points.nrows() >= DUAL_MIN_POINTS && queries.nrows() > 0 {
        let pc = PointClusters::from_points(points)?;
        let qc = PointClusters::from_points(queries)?.split(queries, QUERY_GROUP)?;
        nearest_rows_dual(points, queries, &pc, &qc)
    } else if points.nrows() >= PRUNE_MIN_POINTS {
        nearest_rows_pruned(points, queries)
    } else {
        nearest_rows(points, queries)
    }
}

/// The point map `p2p_21` (length `n2`) of a functional map `fmap_12` (`k2 x k1`): for each vertex
/// `y` of shape 2, `p2p_21[y] = argmin_x || Phi2[y, :k2] - (Phi1[:, :k1] C^T)[x, :] ||` with `C =
/// fmap_12`, an exact nearest neighbour (ties to the smallest index, see [`crate::nearest`]). Cost
/// `2 n1 k1 k2` flops for the embedding plus the search: dense (`2 n1 n2 k2` flops) below
/// [`PRUNE_MIN_POINTS`] points, cluster-pruned above (typically a few percent of that).
///
/// # Errors
/// [`FmapError::Dimension`] if `fmap_12` is empty or larger than the bases; those of
/// [`nearest_rows`] (non-finite entries).
pub fn p2p_21_from_fmap_12(
    fmap_12: MatRef<'_, f64>,
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
) -> Result<Vec<usize>, FmapError> {
    let (k1, k2) = check_fmap(fmap_12, basis1, basis2)?;
    p2p_from_fmap_into(
        fmap_12,
        basis1.vectors.as_ref().subcols(0, k1),
        basis2.vectors.as_ref().subcols(0, k2),
        &mut Embedding::default(),
        None,
        None,
    )
}

/// The adjoint conversion: `p2p_21[y] = argmin_x || (Phi2[:, :k2] C)[y, :] - Phi1[x, :k1] ||`
/// (pyFM's `use_adj=True`), `C = fmap_12` (`k2 x k1`). Cost `2 n2 k1 k2 + 2 n1 n2 k1` flops.
///
/// # Errors
/// As [`p2p_21_from_fmap_12`].
pub fn p2p_21_from_fmap_12_adjoint(
    fmap_12: MatRef<'_, f64>,
    basis1: &Eigenbasis,
    basis2: &Eigenbasis,
) -> Result<Vec<usize>, FmapError> {
    let (k1, k2) = check_fmap(fmap_12, basis1, basis2)?;
    let phi2 = basis2.vectors.as_ref().subcols(0, k2);
    let mut emb = Mat::zeros(phi2.nrows(), k1);
    matmul(emb.as_mut(), Accum::Replace, phi2, fmap_12, 1.0, Par::Seq);
    nearest_spectral(basis1.vectors.as_ref().subcols(0, k1), emb.as_ref())
}

/// Composition of point maps: `p2p_31[z] = p2p_21[p2p_32[z]]` (vertex `z` of shape 3 goes to shape
/// 2, then to shape 1). `n1` is the vertex count of shape 1 (for the range check). Cost `O(n3)`.
///
/// # Errors
/// [`FmapError::InvalidArgument`] if an entry of `p2p_32` is not an index of `p2p_21`, or an entry
/// of `p2p_21` is not below `n1`.
pub fn compose_p2p(p2p_21: &[usize], p2p_32: &[usize], n1: usize) -> Result<Vec<usize>, FmapError> {
    check_p2p("p2p_21", p2p_21, p2p_21.len(), n1)?;
    check_p2p("p2p_32", p2p_32, p2p_32.len(), p2p_21.len())?;
    Ok(p2p_32.iter().map(|&y| p2p_21[y]).collect())
}

/// The inverse `p2p_12` of a point map `p2p_21` that is a bijection (a permutation of `0..n`, as
/// between a mesh and a re-ordered copy): `p2p_12[p2p_21[y]] = y`. Cost `O(n)`.
///
/// # Errors
/// [`FmapError::InvalidArgument`] if `p2p_21` is not a permutation of `0..p2p_21.len()`.
pub fn invert_permutation_p2p(p2p_21: &[usize]) -> Result<Vec<usize>, FmapError> {
    let n = p2p_21.len();
    let mut inv = vec![usize::MAX; n];
    for (y, &x) in p2p_21.iter().enumerate() {
        if x >= n || inv[x] != usize::MAX {
            return Err(FmapError::InvalidArgument(format!(
                "p2p_21[{y}] = {x} makes the map not a permutation of 0..{n}"
            )));
        }
        inv[x] = y;
    }
    Ok(inv)
}

/// Pull a function `f1` on shape 1 (length `n1`) back to shape 2 through `p2p_21`:
/// `f2[y] = f1[p2p_21[y]]` (length `n2`). Cost `O(n2)`.
///
/// # Errors
/// [`FmapError::InvalidArgument`] if an entry of `p2p_21` is not an index of `f1`.
pub fn pull_back_p2p_21(p2p_21: &[usize], f1: &[f64]) -> Result<Vec<f64>, FmapError> {
    check_p2p("p2p_21", p2p_21, p2p_21.len(), f1.len())?;
    Ok(p2p_21.iter().map(|&x| f1[x]).collect())
}
