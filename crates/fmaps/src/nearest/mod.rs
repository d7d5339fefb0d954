//! Exact nearest neighbours between two point sets in `R^k` (spectral embeddings, `k` up to a few
//! hundred): a dense blocked search ([`nearest_rows`]) and a cluster-pruned one
//! ([`nearest_rows_pruned`], much faster on embeddings of surfaces), both equal to the brute force
//! [`nearest_rows_brute`].
//!
//! # Reference distance
//! All three rank points by [`squared_distance`], `sum_i (q_i - p_i)^2` evaluated directly in `f64`
//! in one fixed order (8 lanes, then a fixed pairwise combination), ties to the smallest index.
//!
//! # Dense method
//! For a query `q` and a point `p`, `||q - p||^2 = ||q||^2 + s(p)`, `s(p) = ||p||^2 - 2 q.p`, so the
//! nearest point minimises `s(p)`. For a tile of [`POINT_TILE`] points and [`QUERY_TILE`] queries
//! `s` is one faer matrix product of `[P, ||p||^2]` (`POINT_TILE x (k+1)`) with `[-2 Q, 1]^T`
//! (sequential inside a tile); tiles of queries run in parallel with rayon, each owning its output
//! rows, so the result does not depend on the thread count.
//!
//! # Exactness guard
//! The product trick loses precision by cancellation. With `u` the unit roundoff and
//! `gamma = (k + 2) u / (1 - (k + 2) u)`, the computed `s~(p)` satisfies
//! `|s~(p) - s(p)| <= gamma (||p||^2 + 2 ||q|| ||p||) <= gamma (||q|| + P)^2 =: B_q` for any
//! summation order (with or without FMA), `P = max_p ||p||`. The reference distance `r~(p)` has
//! relative error at most `gamma`. Every point with `s~(p) <= min_p s~(p) + M_q`, `M_q = 4 B_q`
//! (which covers `2 B_q + 2 gamma (||q|| + P)^2`), is kept as a candidate and re-ranked by `r~`.
//!
//! **Guarantee**: the returned index for each query minimises [`squared_distance`], exactly as the
//! brute force [`nearest_rows_brute`] does; ties go to the smallest point index. The candidate set
//! is almost always a single point (the margin is about `k u` times the squared norms).
//!
//! # Cost
//! Dense: `2 n m (k + 1)` flops in the products (`n` points, `m` queries) plus `O(n m)` comparisons
//! (vectorised column minima) and `O(c m k)` for the `c` candidates per query; memory `O((n + m) k)`
//! plus one `POINT_TILE x QUERY_TILE` buffer per thread. Pruned: see [`nearest_rows_pruned`].
//! Timings of both on FAUST are in `docs/experiments/2026-12-18-from-rustdoc.md`.
//!
//! # Why hand-written
//! kd-trees (kiddo, sklearn's, scipy's cKDTree) degrade to near brute force for `k >= 30` and are
//! single-query loops; blocked products run at the matrix-product speed of the machine, and no crate
//! offers an exact product-based search with a rounding guard. The only `unsafe` calls the
//! AVX-512F / AVX2 builds of the pruned searches' inner loops after checking the CPU supports them.
//!
//! # Pruned methods
//! [`nearest_rows_pruned`] / [`nearest_rows_clustered`] group the points into clusters and skip
//! clusters and members by the triangle inequality; [`nearest_rows_dual`] groups the queries too, so
//! the distances of queries to all centres are replaced by those of query groups (ZoomOut and ICP
//! use it, with both groupings made once per refinement); [`nearest_rows_clustered_rows`] is the
//! same on row-major inputs without copies. All return exactly [`nearest_rows_brute`]'s indices.

mod clusters;
mod pruned;

pub use clusters::{PointClusters, CLUSTER_SIZE, LLOYD_ROUNDS, QUERY_GROUP};
pub(crate) use pruned::{group_centres, nearest_rows_checked};
pub use pruned::{
    nearest_rows_clustered, nearest_rows_clustered_rows, nearest_rows_dual, nearest_rows_pruned,
    Rows,
};

use crate::FmapError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// Queries per tile (the unit of parallel work).
pub const QUERY_TILE: usize = 256;

/// Points per tile (rows of one matrix product).
pub const POINT_TILE: usize = 2048;

/// The shape checks shared by every search: `n` points and `m` queries in `R^kp` and `R^kq`.
fn check_shapes(n: usize, m: usize, kp: usize, kq: usize) -> Result<(), FmapError> {
    if kp != kq {
        return Err(FmapError::Dimension(format!(
            "nearest neighbours: points live in R^{kp} but queries in R^{kq}"
        )));
    }
    if n == 0 && m > 0 {
        return Err(FmapError::InvalidArgument(
            "nearest neighbours: no points to search".into(),
        ));
    }
    Ok(())
}

fn check_inputs(points: MatRef<'_, f64>, queries: MatRef<'_, f64>) -> Result<(), FmapError> {
    check_shapes(
        points.nrows(),
        queries.nrows(),
        points.ncols(),
        queries.ncols(),
    )?;
    for (name, m) in [("points", points), ("queries", queries)] {
        for j in 0..m.ncols() {
            for i in 0..m.nrows() {
                if !m[(i, j)].is_finite() {
                    return Err(FmapError::InvalidArgument(format!(
                        "nearest neighbours: {name}[{i}, {j}] = {} is not finite",
                        m[(i, j)]
                    )));
                }
            }
        }
    }
    Ok(())
}

/// The mean of the rows `row(x)` (`k` entries each) of the points `x` in `members`: summed in the
/// order given, then divided by the count (the origin for no members). Every grouping of this
/// module (clusters, query groups, super-clusters, bisection) centres itself with it.
pub(super) fn mean_row<'a>(
    members: &[usize],
    row: impl Fn(usize) -> &'a [f64],
    k: usize,
) -> Vec<f64> {
    let mut mean = vec![0.0; k];
    for &x in members {
        for (m, &v) in mean.iter_mut().zip(row(x)) {
            *m += v;
        }
    }
    let cnt = members.len().max(1) as f64;
    for m in &mut mean {
        *m /= cnt;
    }
    mean
}

/// Rows of `m` as a contiguous row-major array (`nrows * ncols`).
pub(crate) fn row_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let mut out = vec![0.0; m.nrows() * m.ncols()];
    row_major_into(m, &mut out);
    out
}

/// `m` (`n x k`) stored row by row into `out` (`n k` values), by blocks of rows that stay in cache,
/// in parallel (each block written by one task).
pub(crate) fn row_major_into(m: MatRef<'_, f64>, out: &mut [f64]) {
    const BLOCK: usize = 64;
    let k = m.ncols();
    if k == 0 {
        return;
    }
    out.par_chunks_mut(BLOCK * k)
        .enumerate()
        .for_each(|(b, block)| {
            let i0 = b * BLOCK;
            for j in 0..k {
                let col = m.col(j);
                for (t, row) in block.chunks_exact_mut(k).enumerate() {
                    row[j] = col[i0 + t];
                }
            }
        });
}

/// Lanes of [`squared_distance`].
const LANES: usize = 8;

/// `sum_i (a_i - b_i)^2`, the reference distance of this module, evaluated in a fixed order: entry
/// `i` goes to lane `i mod 8` within the leading multiple of 8, lanes are summed pairwise
/// (`((l0 + l4) + (l2 + l6)) + ((l1 + l5) + (l3 + l7))`), then the remaining entries are added in
/// index order. Relative error at most `gamma_k`; the same value whatever the caller.
#[inline]
pub fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    squared_distance_bounded(a, b, f64::INFINITY)
}

/// The sum of the 8 lanes in [`squared_distance`]'s fixed order.
///
/// The lanes pass through [`std::hint::black_box`] first, an optimisation barrier that costs a
/// store and a load of eight values: without it LLVM vectorises the loops that fill the lanes with
/// 128-bit registers, to match this sum's pairing (packed arithmetic in the AVX2 build of the
/// dual search's tile: 25 256-bit and 245 128-bit operations; AVX-512 build: 25 512-bit); with it
/// 97 256-bit and 112 128-bit (61 512-bit). Same value either way, and no measurable speed-up
/// (`docs/experiments/2026-12-18-from-rustdoc.md`): the barrier buys only what the module doc
/// promises, full-width inner loops.
#[inline(always)]
fn combine(l: &[f64; LANES]) -> f64 {
    let l = std::hint::black_box(*l);
    ((l[0] + l[4]) + (l[2] + l[6])) + ((l[1] + l[5]) + (l[3] + l[7]))
}

/// [`squared_distance`], or an early partial value `> limit` (never smaller than a value that
/// would exceed it: every partial sum is a lower bound of the final one, as all terms are
/// non-negative and rounding is monotone).
#[inline(always)]
fn squared_distance_bounded(a: &[f64], b: &[f64], limit: f64) -> f64 {
    let n = a.len().min(b.len());
    let (a, b) = (&a[..n], &b[..n]);
    let mut l = [0.0f64; LANES];
    let mut count = 0usize;
    let (ca, cb) = (a.chunks_exact(LANES), b.chunks_exact(LANES));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    let n_chunks = n / LANES;
    for (x, y) in ca.zip(cb) {
        for t in 0..LANES {
            let d = x[t] - y[t];
            l[t] += d * d;
        }
        count += 1;
        if count.is_multiple_of(4) && count < n_chunks && combine(&l) > limit {
            return combine(&l);
        }
    }
    let mut s = combine(&l);
    for (x, y) in ra.iter().zip(rb) {
        let d = x - y;
        s += d * d;
    }
    s
}

/// Reference brute force: for each row `y` of `queries` (`m x k`), the index of the row of
/// `points` (`n x k`) minimising [`squared_distance`], ties to the smallest index. Cost `3 n m k`
/// flops, sequential.
///
/// # Errors
/// [`FmapError::Dimension`] if the column counts differ; [`FmapError::InvalidArgument`] if
/// `points` is empty while `queries` is not, or a value is not finite.
pub fn nearest_rows_brute(
    points: MatRef<'_, f64>,
    queries: MatRef<'_, f64>,
) -> Result<Vec<usize>, FmapError> {
    check_inputs(points, queries)?;
    let k = points.ncols();
    let p = row_major(points);
    let q = row_major(queries);
    Ok((0..queries.nrows())
        .map(|y| {
            let qy = &q[y * k..(y + 1) * k];
            let mut best = (f64::INFINITY, 0usize);
            for x in 0..points.nrows() {
                let d = squared_distance(qy, &p[x * k..(x + 1) * k]);
                if d < best.0 {
                    best = (d, x);
                }
            }
            best.1
        })
        .collect())
}

fn gamma(k: usize) -> f64 {
    let ku = (k as f64 + 2.0) * (f64::EPSILON / 2.0);
    ku / (1.0 - ku)
}

/// Exact nearest neighbours by dense blocked products: for each row `y` of `queries` (`m x k`),
/// the index `x` of the row of `points` (`n x k`) minimising [`squared_distance`] (the module's
/// guarantee: the same answer as [`nearest_rows_brute`]), ties to the smallest index. Returns `m`
/// indices. Cost `2 n m (k + 1)` flops in products of `[P, ||p||^2]` (`n x (k+1)`) with
/// `[-2 Q, 1]^T`, parallel over tiles of [`QUERY_TILE`] queries; deterministic for any thread
/// count. Predictable for any data; for spectral embeddings of surfaces
/// [`nearest_rows_pruned`] is usually much faster.
///
/// # Errors
/// [`FmapError::Dimension`] if the column counts differ; [`FmapError::InvalidArgument`] if
/// `points` is empty while `queries` is not, or a value is not finite.
pub fn nearest_rows(
    points: MatRef<'_, f64>,
    queries: MatRef<'_, f64>,
) -> Result<Vec<usize>, FmapError> {
    check_inputs(points, queries)?;
    let (n, m, k) = (points.nrows(), queries.nrows(), points.ncols());
    if m == 0 {
        return Ok(Vec::new());
    }
    if k == 0 {
        // Every point is at distance 0 of every query: the smallest index wins.
        return Ok(vec![0; m]);
    }
    if n > u32::MAX as usize {
        return Err(FmapError::InvalidArgument(format!(
            "nearest neighbours: {n} points exceed the supported 2^32 - 1"
        )));
    }
    let p_rm = row_major(points);
    let q_rm = row_major(queries);
    let p_norm2: Vec<f64> = p_rm
        .chunks_exact(k)
        .map(|r| r.iter().map(|v| v * v).sum())
        .collect();
    let p_max = p_norm2.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt();
    let gamma = gamma(k);
    // Augmented copies: [P, ||p||^2] and [-2 Q, 1], so one product gives s(p) = ||p||^2 - 2 q.p.
    let points_aug = Mat::from_fn(
        n,
        k + 1,
        |i, j| if j < k { points[(i, j)] } else { p_norm2[i] },
    );
    let queries_aug = Mat::from_fn(
        m,
        k + 1,
        |i, j| if j < k { -2.0 * queries[(i, j)] } else { 1.0 },
    );

    let mut out = vec![0usize; m];
    out.par_chunks_mut(QUERY_TILE)
        .enumerate()
        .for_each(|(t, out_tile)| {
            let q0 = t * QUERY_TILE;
            let nq = out_tile.len();
            let q_tile = queries_aug.as_ref().subrows(q0, nq);
            let margin: Vec<f64> = (0..nq)
                .map(|j| {
                    let qnorm: f64 = q_rm[(q0 + j) * k..(q0 + j + 1) * k]
                        .iter()
                        .map(|v| v * v)
                        .sum::<f64>()
                        .sqrt();
                    4.0 * gamma * (qnorm + p_max) * (qnorm + p_max)
                })
                .collect();
            let mut best = vec![f64::INFINITY; nq];
            let mut cands: Vec<Vec<(f64, u32)>> = vec![Vec::new(); nq];
            let mut g = Mat::<f64>::zeros(POINT_TILE.min(n), nq);
            let mut p0 = 0;
            while p0 < n {
                let np = POINT_TILE.min(n - p0);
                matmul(
                    g.as_mut().subrows_mut(0, np),
                    Accum::Replace,
                    points_aug.as_ref().subrows(p0, np),
                    q_tile.transpose(),
                    1.0,
                    Par::Seq,
                );
                for j in 0..nq {
                    let col = &g.col_as_slice(j)[..np];
                    // Pass 1 (vectorisable): the column minimum.
                    let mut lanes = [f64::INFINITY; LANES];
                    let chunks = col.chunks_exact(LANES);
                    let rest = chunks.remainder();
                    for c in chunks {
                        for l in 0..LANES {
                            lanes[l] = if c[l] < lanes[l] { c[l] } else { lanes[l] };
                        }
                    }
                    let mut cmin = lanes.iter().fold(f64::INFINITY, |a, &b| a.min(b));
                    for &v in rest {
                        cmin = cmin.min(v);
                    }
                    let mg = margin[j];
                    if cmin > best[j] + mg {
                        continue;
                    }
                    // Pass 2 (rare): collect the candidates of this tile.
                    let b = best[j].min(cmin);
                    best[j] = b;
                    let cj = &mut cands[j];
                    cj.retain(|&(v, _)| v <= b + mg);
                    for (i, &v) in col.iter().enumerate() {
                        if v <= b + mg {
                            cj.push((v, (p0 + i) as u32));
                        }
                    }
                }
                p0 += np;
            }
            for j in 0..nq {
                let qy = &q_rm[(q0 + j) * k..(q0 + j + 1) * k];
                let limit = best[j] + margin[j];
                let mut win = (f64::INFINITY, usize::MAX);
                for &(v, x) in &cands[j] {
                    if v <= limit {
                        let x = x as usize;
                        let d = squared_distance(qy, &p_rm[x * k..(x + 1) * k]);
                        if d < win.0 || (d == win.0 && x < win.1) {
                            win = (d, x);
                        }
                    }
                }
                out_tile[j] = win.1;
            }
        });
    Ok(out)
}
