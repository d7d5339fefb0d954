//! Exact nearest neighbours between two point sets in `R^k` (spectral embeddings, `k` up to a few
//! hundred), by blocked matrix products.
//!
//! # Method
//! For a query `q` and a point `p`, `||q - p||^2 = ||q||^2 + (||p||^2 - 2 q.p)`; the first term does
//! not depend on `p`, so the nearest point minimises `s(p) = ||p||^2 - 2 q.p`. The dot products of a
//! tile of [`POINT_TILE`] points with a tile of [`QUERY_TILE`] queries are one faer matrix product
//! (`POINT_TILE x k` times `k x QUERY_TILE`, sequential inside a tile); tiles of queries run in
//! parallel with rayon, each owning its output rows, so the result does not depend on the thread
//! count.
//!
//! # Exactness guard
//! The product trick loses precision by cancellation. With `u` the unit roundoff and
//! `gamma = (k + 2) u / (1 - (k + 2) u)`, the computed `s~(p)` satisfies
//! `|s~(p) - s(p)| <= gamma (||p||^2 + 2 ||q|| ||p||) <= gamma (||q|| + P)^2 =: B_q` for any
//! summation order (with or without FMA), `P = max_p ||p||`. The directly evaluated distance
//! `r~(p) = fl(sum_i (q_i - p_i)^2)` has relative error at most `gamma`. Every point with
//! `s~(p) <= min_p s~(p) + M_q`, `M_q = 4 B_q` (which covers `2 B_q + 2 gamma (||q|| + P)^2`), is kept
//! as a candidate and re-ranked by `r~`. Hence:
//!
//! **Guarantee**: the returned index for each query minimises `r~(p)`, the distance evaluated
//! directly in `f64` as `sum_i (q_i - p_i)^2` in index order, exactly as the brute force
//! [`nearest_rows_brute`] does; ties go to the smallest point index. The candidate set is almost
//! always a single point (the margin is about `k u` times the squared norms).
//!
//! # Cost
//! `2 n m k` flops in the products (`n` points, `m` queries) plus `O(n m)` comparisons and
//! `O(c m k)` for the `c` candidates per query; memory `O((n + m) k)` plus one
//! `POINT_TILE x QUERY_TILE` buffer per thread.
//!
//! # Why hand-written
//! kd-trees (kiddo, sklearn's, scipy's cKDTree) degrade to near brute force for `k >= 30` and are
//! single-query loops; blocked products run at the matrix-product speed of the machine, and no crate
//! offers an exact product-based search with a rounding guard.

use crate::FmapError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// Queries per tile (the unit of parallel work).
pub const QUERY_TILE: usize = 256;

/// Points per tile (rows of one matrix product).
pub const POINT_TILE: usize = 2048;

fn check_inputs(points: MatRef<'_, f64>, queries: MatRef<'_, f64>) -> Result<(), FmapError> {
    if points.ncols() != queries.ncols() {
        return Err(FmapError::Dimension(format!(
            "nearest neighbours: points live in R^{} but queries in R^{}",
            points.ncols(),
            queries.ncols()
        )));
    }
    if points.nrows() == 0 && queries.nrows() > 0 {
        return Err(FmapError::InvalidArgument(
            "nearest neighbours: no points to search".into(),
        ));
    }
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

/// Rows of `m` as a contiguous row-major array (`nrows * ncols`).
fn row_major(m: MatRef<'_, f64>) -> Vec<f64> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut out = vec![0.0; r * c];
    for j in 0..c {
        let col = m.col(j);
        for i in 0..r {
            out[i * c + j] = col[i];
        }
    }
    out
}

/// `sum_i (a_i - b_i)^2` evaluated in index order (the reference distance of this module).
#[inline]
pub fn squared_distance(a: &[f64], b: &[f64]) -> f64 {
    let mut s = 0.0;
    for (x, y) in a.iter().zip(b) {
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

/// Exact nearest neighbours: for each row `y` of `queries` (`m x k`), the index `x` of the row of
/// `points` (`n x k`) minimising `||queries[y, :] - points[x, :]||^2` (evaluated directly, see the
/// module's guarantee: the same answer as [`nearest_rows_brute`]), ties to the smallest index.
/// Returns `m` indices. Cost `2 n m k` flops in blocked products, parallel over tiles of
/// [`QUERY_TILE`] queries; deterministic for any thread count.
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
    let p_rm = row_major(points);
    let q_rm = row_major(queries);
    let p_norm2: Vec<f64> = p_rm
        .chunks_exact(k.max(1))
        .map(|r| r.iter().map(|v| v * v).sum())
        .collect();
    let p_norm2 = if k == 0 { vec![0.0; n] } else { p_norm2 };
    let p_max = p_norm2.iter().fold(0.0f64, |a, &b| a.max(b)).sqrt();
    let u = f64::EPSILON / 2.0;
    let ku = (k as f64 + 2.0) * u;
    let gamma = ku / (1.0 - ku);
    // Contiguous column-major copies so each tile product reads unit-stride columns.
    let points_cm = points.to_owned();
    let queries_cm = queries.to_owned();

    let mut out = vec![0usize; m];
    out.par_chunks_mut(QUERY_TILE)
        .enumerate()
        .for_each(|(t, out_tile)| {
            let q0 = t * QUERY_TILE;
            let nq = out_tile.len();
            let q_tile = queries_cm.as_ref().subrows(q0, nq);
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
                    points_cm.as_ref().subrows(p0, np),
                    q_tile.transpose(),
                    1.0,
                    Par::Seq,
                );
                let pn = &p_norm2[p0..p0 + np];
                for j in 0..nq {
                    let col = &g.col_as_slice(j)[..np];
                    let mut b = best[j];
                    let mg = margin[j];
                    let cj = &mut cands[j];
                    for (i, (&gij, &pni)) in col.iter().zip(pn).enumerate() {
                        let v = pni - 2.0 * gij;
                        if v <= b + mg {
                            if v < b {
                                b = v;
                            }
                            cj.push((v, (p0 + i) as u32));
                        }
                    }
                    best[j] = b;
                    if cj.len() > 64 {
                        cj.retain(|&(v, _)| v <= b + mg);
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
