//! Brute-force distances on tiny diagrams, obviously correct, for testing the fast ones.
//!
//! All three build the explicit `(n + m) x (n + m)` diagonal-augmented cost matrix of the textbook
//! reduction: rows are the points of `a` then one diagonal copy per point of `b`, columns the points of
//! `b` then one diagonal copy per point of `a`; point-point entries are ground distances, a point to
//! *any* diagonal copy of the other side costs its distance to the diagonal, diagonal-diagonal costs 0.
//! Infinite deaths are handled by the ground metric itself: the coordinate difference of two equal
//! infinities is 0, of anything else with an infinity `+∞`, and an infinite point is at distance `+∞`
//! from the diagonal.
//!
//! The `L_q` norm is computed as `M (1 + (m / M)^q)^{1/q}` (`M`, `m` the larger and smaller
//! coordinate difference), which neither overflows nor underflows; the `*_cost_*` functions raise
//! entries to the power `p` plainly and so need `d^p` within the range of `f64`, while
//! [`wasserstein_exhaustive`] compares bijections by `(Σ d^p)^{1/p}` computed as
//! `M (Σ (d / M)^p)^{1/p}` and holds for every order. Coordinates must stay below about `1e307`
//! in magnitude (their differences must be finite).

use super::{lp_norm, split};
use crate::PersistenceError;

/// `|x - y|`, with `|∞ - ∞| = 0` for equal infinities.
fn coord_diff(x: f64, y: f64) -> f64 {
    if x == y {
        0.0
    } else {
        (x - y).abs()
    }
}

fn lq(dx: f64, dy: f64, q: f64) -> f64 {
    let (big, small) = (dx.max(dy), dx.min(dy));
    if q == f64::INFINITY || big == 0.0 || big == f64::INFINITY {
        big
    } else if q == 1.0 {
        dx + dy
    } else {
        big * (1.0 + (small / big).powf(q)).powf(1.0 / q)
    }
}

/// The augmented matrix of ground distances (not raised to any power) for the `L_q` metric, with
/// distance to the diagonal `|b - d| / 2 · 2^{1/q}`.
fn augmented(a: &[[f64; 2]], b: &[[f64; 2]], q: f64) -> Vec<Vec<f64>> {
    let (n, m) = (a.len(), b.len());
    let diag = |p: [f64; 2]| {
        let h = 0.5 * (p[0] - p[1]).abs();
        if q == f64::INFINITY {
            h
        } else {
            h * 2f64.powf(1.0 / q)
        }
    };
    let mut c = vec![vec![0.0; n + m]; n + m];
    for i in 0..n {
        for j in 0..m {
            c[i][j] = lq(
                coord_diff(a[i][0], b[j][0]),
                coord_diff(a[i][1], b[j][1]),
                q,
            );
        }
        for k in 0..n {
            c[i][m + k] = diag(a[i]);
        }
    }
    for l in 0..m {
        for j in 0..m {
            c[n + l][j] = diag(b[j]);
        }
    }
    c
}

/// Whether the bipartite graph `{(l, r) : c[l][r] <= t}` has a perfect matching (Kuhn's simple
/// augmenting paths).
fn has_perfect_matching(c: &[Vec<f64>], t: f64) -> bool {
    let n = c.len();
    let mut mate_r = vec![usize::MAX; n];
    fn augment(l: usize, c: &[Vec<f64>], t: f64, seen: &mut [bool], mate_r: &mut [usize]) -> bool {
        for r in 0..c.len() {
            if c[l][r] <= t && !seen[r] {
                seen[r] = true;
                if mate_r[r] == usize::MAX || augment(mate_r[r], c, t, seen, mate_r) {
                    mate_r[r] = l;
                    return true;
                }
            }
        }
        false
    }
    for l in 0..n {
        let mut seen = vec![false; n];
        if !augment(l, c, t, &mut seen, &mut mate_r) {
            return false;
        }
    }
    true
}

/// Bottleneck distance by enumeration: the smallest entry `t` of the augmented L-infinity matrix such
/// that the entries `<= t` hold a perfect matching (`+∞` if no finite one does; `0` for two empty
/// diagrams). Cost `O(N^2)` thresholds x `O(N^3)`: only for `n + m` up to a dozen or so.
///
/// # Errors
/// [`PersistenceError::InvalidPoint`] for a NaN coordinate or an infinite birth.
pub fn bottleneck_brute(a: &[[f64; 2]], b: &[[f64; 2]]) -> Result<f64, PersistenceError> {
    bottleneck_brute_lq(a, b, f64::INFINITY)
}

/// Bottleneck distance with ground metric `L_q` (`W_{∞,q}`) by enumeration, as
/// [`bottleneck_brute`] on the augmented `L_q` matrix (distance to the diagonal
/// `|b - d| / 2 · 2^{1/q}`).
///
/// # Errors
/// [`PersistenceError::InvalidArgument`] for `internal_p < 1` or NaN;
/// [`PersistenceError::InvalidPoint`] for a NaN coordinate or an infinite birth.
pub fn bottleneck_brute_lq(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    internal_p: f64,
) -> Result<f64, PersistenceError> {
    if internal_p.is_nan() || internal_p < 1.0 {
        return Err(PersistenceError::InvalidArgument(format!(
            "need internal_p >= 1, got {internal_p}"
        )));
    }
    split(a)?;
    split(b)?;
    let c = augmented(a, b, internal_p);
    if c.is_empty() {
        return Ok(0.0);
    }
    let mut ts: Vec<f64> = c
        .iter()
        .flatten()
        .copied()
        .filter(|x| x.is_finite())
        .collect();
    ts.sort_by(f64::total_cmp);
    ts.dedup();
    for t in ts {
        if has_perfect_matching(&c, t) {
            return Ok(t);
        }
    }
    Ok(f64::INFINITY)
}

fn check_args(order: f64, internal_p: f64) -> Result<(), PersistenceError> {
    let ok = order >= 1.0 && order.is_finite() && internal_p >= 1.0;
    if !ok {
        return Err(PersistenceError::InvalidArgument(format!(
            "need finite order >= 1 and internal_p >= 1, got {order}, {internal_p}"
        )));
    }
    Ok(())
}

/// Wasserstein *cost* `min_μ Σ ||x - μ(x)||_q^p` by exhaustive search over all `(n + m)!`
/// bijections of the augmented diagrams (`+∞` if every bijection uses an infinite entry). Only for
/// `n + m <= 8`.
///
/// # Errors
/// [`PersistenceError::InvalidArgument`] for `order < 1`, infinite order or `internal_p < 1`, or
/// `n + m > 8`; [`PersistenceError::InvalidPoint`] for a NaN coordinate or an infinite birth.
pub fn wasserstein_cost_exhaustive(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    order: f64,
    internal_p: f64,
) -> Result<f64, PersistenceError> {
    check_args(order, internal_p)?;
    split(a)?;
    split(b)?;
    let n = a.len() + b.len();
    if n > 8 {
        return Err(PersistenceError::InvalidArgument(format!(
            "exhaustive search needs n + m <= 8, got {n}"
        )));
    }
    let c: Vec<Vec<f64>> = augmented(a, b, internal_p)
        .into_iter()
        .map(|row| row.into_iter().map(|x| x.powf(order)).collect())
        .collect();
    fn search(row: usize, used: &mut [bool], acc: f64, c: &[Vec<f64>], best: &mut f64) {
        if row == c.len() {
            if acc < *best {
                *best = acc;
            }
            return;
        }
        for r in 0..c.len() {
            if !used[r] {
                used[r] = true;
                search(row + 1, used, acc + c[row][r], c, best);
                used[r] = false;
            }
        }
    }
    let mut best = f64::INFINITY;
    search(0, &mut vec![false; n], 0.0, &c, &mut best);
    Ok(if n == 0 { 0.0 } else { best })
}

/// Wasserstein *distance* `min_μ (Σ ||x - μ(x)||_q^p)^{1/p}` by exhaustive search over all
/// `(n + m)!` bijections of the augmented diagrams, each valued by its `(Σ d^p)^{1/p}` computed
/// as `M (Σ (d / M)^p)^{1/p}` with `M` its largest entry, so that no order overflows or
/// underflows (`+∞` if every bijection uses an infinite entry). Only for `n + m <= 8`.
///
/// # Errors
/// As [`wasserstein_cost_exhaustive`].
pub fn wasserstein_exhaustive(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    order: f64,
    internal_p: f64,
) -> Result<f64, PersistenceError> {
    check_args(order, internal_p)?;
    split(a)?;
    split(b)?;
    let n = a.len() + b.len();
    if n > 8 {
        return Err(PersistenceError::InvalidArgument(format!(
            "exhaustive search needs n + m <= 8, got {n}"
        )));
    }
    let c = augmented(a, b, internal_p);
    fn search(
        row: usize,
        used: &mut [bool],
        picked: &mut Vec<f64>,
        c: &[Vec<f64>],
        p: f64,
        best: &mut f64,
    ) {
        if row == c.len() {
            let (big, factor) = lp_norm(picked, p);
            let value = if big == f64::INFINITY {
                big
            } else {
                big * factor
            };
            if value < *best {
                *best = value;
            }
            return;
        }
        for r in 0..c.len() {
            if !used[r] {
                used[r] = true;
                picked.push(c[row][r]);
                search(row + 1, used, picked, c, p, best);
                picked.pop();
                used[r] = false;
            }
        }
    }
    let mut best = f64::INFINITY;
    search(
        0,
        &mut vec![false; n],
        &mut Vec::with_capacity(n),
        &c,
        order,
        &mut best,
    );
    Ok(if n == 0 { 0.0 } else { best })
}

/// Wasserstein *cost* `min_μ Σ ||x - μ(x)||_q^p` of two finite diagrams by the dense Hungarian
/// algorithm (shortest augmenting paths with potentials, `O(N^3)`, `N = n + m`) on the augmented
/// matrix. For medium sizes (a few hundred points).
///
/// # Errors
/// As [`wasserstein_cost_exhaustive`] (without the size limit), and
/// [`PersistenceError::InvalidArgument`] if a point has an infinite death.
pub fn wasserstein_cost_dense(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    order: f64,
    internal_p: f64,
) -> Result<f64, PersistenceError> {
    check_args(order, internal_p)?;
    let (sa, sb) = (split(a)?, split(b)?);
    if !(sa.pos_inf.is_empty()
        && sa.neg_inf.is_empty()
        && sb.pos_inf.is_empty()
        && sb.neg_inf.is_empty())
    {
        return Err(PersistenceError::InvalidArgument(
            "wasserstein_cost_dense takes finite diagrams only".into(),
        ));
    }
    let c: Vec<Vec<f64>> = augmented(a, b, internal_p)
        .into_iter()
        .map(|row| row.into_iter().map(|x| x.powf(order)).collect())
        .collect();
    let n = c.len();
    if n == 0 {
        return Ok(0.0);
    }
    // Classic O(n^3) Hungarian with 1-based potentials (row 0 / column 0 are virtual).
    let mut u = vec![0.0f64; n + 1];
    let mut v = vec![0.0f64; n + 1];
    let mut p = vec![0usize; n + 1];
    let mut way = vec![0usize; n + 1];
    for i in 1..=n {
        p[0] = i;
        let mut j0 = 0usize;
        let mut minv = vec![f64::INFINITY; n + 1];
        let mut used = vec![false; n + 1];
        loop {
            used[j0] = true;
            let i0 = p[j0];
            let mut delta = f64::INFINITY;
            let mut j1 = 0;
            for j in 1..=n {
                if !used[j] {
                    let cur = c[i0 - 1][j - 1] - u[i0] - v[j];
                    if cur < minv[j] {
                        minv[j] = cur;
                        way[j] = j0;
                    }
                    if minv[j] < delta {
                        delta = minv[j];
                        j1 = j;
                    }
                }
            }
            for j in 0..=n {
                if used[j] {
                    u[p[j]] += delta;
                    v[j] -= delta;
                } else {
                    minv[j] -= delta;
                }
            }
            j0 = j1;
            if p[j0] == 0 {
                break;
            }
        }
        loop {
            let j1 = way[j0];
            p[j0] = p[j1];
            j0 = j1;
            if j0 == 0 {
                break;
            }
        }
    }
    let mut total = 0.0;
    for j in 1..=n {
        total += c[p[j] - 1][j - 1];
    }
    Ok(total)
}
