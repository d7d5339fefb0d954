//! Exact p-Wasserstein distance with ground metric `L_q`: a sparse min-cost assignment with
//! shortest augmenting paths, certified optimal on the full problem through its dual.
//!
//! # The problem
//! For finite diagrams `A` (n points) and `B` (m points), with `c_ij = ||a_i - b_j||_q^p`,
//! `d_i = dist_q(a_i, Δ)^p`, `e_j = dist_q(b_j, Δ)^p`, the diagonal-augmented assignment problem is
//! `min over partial matchings M of A and B of Σ_{(i,j)∈M} c_ij + Σ_{i unmatched} d_i + Σ_{j unmatched} e_j`
//! (the `(n+m)²` augmented matrix of the usual reduction, with all diagonal copies collapsed: a
//! diagonal copy is only ever used by its own point, and diagonal-diagonal pairs cost 0).
//! Subtracting `e_j` from every column turns it into a *rectangular* assignment: every row `i` takes
//! exactly one column, either a point `j` at cost `c'_ij = c_ij - e_j` or its private dummy column at
//! cost `d_i`; columns are used at most once; the optimum plus `Σ_j e_j` is the transport cost.
//! Only pairs with `c_ij < d_i + e_j` can help (otherwise sending both points to the diagonal is no
//! worse), so the problem is restricted to those pairs `E+` without changing its optimum.
//!
//! # The algorithm
//! 1. Candidate edges: for every point, its 16 nearest neighbours in the other diagram (2-d tree,
//!    `L_q` metric), kept if in `E+`. Small problems (`n m <= 40 000`) take all of `E+` instead.
//!    (With 8 neighbours, nearly every row of a diagram of points far from the diagonal failed the
//!    first certificate and the solve was repeated about twice as many times.)
//! 2. Successive shortest augmenting paths (the rectangular Jonker-Volgenant scheme of Crouse, *On
//!    implementing 2D rectangular assignment algorithms*, IEEE TAES 2016, as in scipy's
//!    `linear_sum_assignment`), one Dijkstra per row over the sparse reduced costs with a binary
//!    heap. Rows are augmented in increasing order of their diagonal cost `d_i` (ties by index):
//!    points near the diagonal settle first with short paths, and the persistent points, whose
//!    paths are long anyway, come last (any order gives the same optimum; this one halves the
//!    work on uniform diagrams).
//! 3. Certificate: the solver returns duals `u` (rows), `v` (columns, `v <= 0`, `v = 0` on free
//!    columns) with `c'_ij - u_i - v_j >= 0` on the candidate edges and `= 0` on the matching. The dual
//!    is checked on *every* pair of `E+` with a 2-d tree over `B` whose nodes carry the maxima of
//!    `v_j + e_j` and of `e_j`: a subtree is skipped when the `L_q` distance from `a_i` to its box
//!    already rules out both `c_ij < u_i + v_j + e_j` and `c_ij < d_i + e_j`, and the child on
//!    `a_i`'s side of each split is visited first. A row's search stops at its first 16 violated
//!    pairs, and the (at most 4) most violated of them are added to the candidate set. (A row
//!    whose dual is far off — a persistent point sent to the diagonal by a too sparse graph —
//!    violates with every point around it: enumerating all its violations made one pass
//!    quadratic on diagrams whose points are far from the diagonal, and adding the 4 most
//!    violated of all of them, rather than of the nearest 16, needed more repair rounds there.)
//!    Then the solution is repaired (step 4) until no pair is violated (this terminates: the
//!    candidate set grows every round and is finite).
//! 4. Warm start of the repair, keeping the duals: the rows that received violated edges are
//!    unassigned and re-augmented by step 2 (any starting `u_i` is valid for a row's Dijkstra). Each
//!    column they freed that stays free with `v_j < 0` (the one broken invariant) is repaired by a
//!    *reverse* Dijkstra from it over the columns: column `j` reaches the column of every row `k`
//!    with an edge `(k, j)` at reduced cost `c'_kj - u_k - v_j >= 0`, and a virtual sink at cost
//!    `-v_j >= 0` (the price of freeing `j`). With `D` the sink distance, every scanned column gets
//!    `v_j += D - dist_j` (still `<= 0`, because `D <= dist_j - v_j`), its row `u_k -= D - dist_j`,
//!    which keeps every edge feasible and every matching edge tight; the rows of the path shift one
//!    column towards the repaired column and the column ending the path is left free at `v = 0`.
//!    (Resetting freed columns to `v = 0` instead cascades to nearly every row.) Before returning,
//!    complementary slackness (every row tight, `v <= 0`, `v = 0` on free columns, dummy columns
//!    feasible) is checked in `O(N)`; if rounding ever broke it, the problem is re-solved from
//!    scratch on the final candidate set, which keeps it by construction.
//!
//! # The scale of the costs
//! The costs are never `d^p` in the input's scale, which overflows or underflows as soon as `p`
//! is large (`0.35^1000 = 0`, `100^200 = +∞`), or the coordinates are. A solve at scale `s` with
//! clamp `C` uses `d_i = min((dist_q(a_i, Δ) / s)^p, C)` and
//! `c_ij = min((||a_i - b_j||_q / s)^p, 4C)`; a clamped pair costs at least `d_i + e_j`, so it is
//! never in `E+` (clamping the pairs at `C` instead would put every far pair of a clamped point
//! in `E+`, tied with the diagonal, and stall the certificate).
//! 1. First at `s = max_i dist_q(x_i, Δ)` over both diagrams, `C = 2`: every `d_i, e_j <= 1`, every
//!    useful pair (`c_ij < d_i + e_j`) costs less than 2, so nothing overflows and the clamp never
//!    binds. Kept when its optimal cost is at least `2^-20` (then terms that underflow are below
//!    `2^-1000` of it and every cost compared is at most `2^21` times the optimum).
//! 2. Otherwise (the diagrams are much closer to each other than to the diagonal, relative to
//!    `p`: the optimum `(W / s)^p` is tiny), at the scale of the `L_q` bottleneck distance
//!    `d_Bq <= W <= N^{1/p} d_Bq`. The exact L-infinity bottleneck matching gives
//!    `d_B <= d_Bq <= max_k ||·||_q` of its pairs, a factor at most `2^{1/q}` apart; while the
//!    bounds `lo <= d_Bq <= hi` are more than a factor `2^{10/p}` apart, they are narrowed by
//!    bisection with Hopcroft-Karp on the graph of the pairs within `L_q` distance `r` (down to
//!    adjacent floating-point numbers, where `hi = d_Bq`, for very large `p`). Then `s = lo` (or
//!    `s = hi = d_Bq`): the optimum is at least `(d_Bq / s)^p >= 1`, and a matching with every
//!    pair within `hi` costs `U <= N (hi / s)^p <= 2^10 N`. With `C = 2U` the clamped problem has
//!    the same optimal matchings (one with a clamped entry costs more than `U`, and the optimum
//!    has none), and every cost the solver compares (`d_i`, and `c_ij < d_i + e_j`) is finite and
//!    at most `2^12 N` times the optimum.
//!
//! The distance is then computed from the pair costs of the matching without any power of a
//! distance (see the [module docs](super)), and the `cost` field summed plainly.
//!
//! # What "exact" means
//! When the certificate passes, every pair of the full problem has reduced cost `>= -τ` with
//! `τ = 1e-12 · max(d_i, e_j)`, and the matching is tight up to `τ' = 1e-9 (1 + max d_i)` (checked);
//! by weak duality the returned cost is within `n (τ + τ')` of the true optimum of the problem with
//! the computed (rounded, scaled) costs — i.e. optimal up to floating-point rounding — and the
//! returned matching realises it. Nothing is approximated by a
//! tolerance on the answer (unlike auction algorithms such as Hera's, whose `delta` is a relative error
//! bound).
//!
//! Cost: `O(N K log N)` to build candidates (`N = n + m`, `K = 16`), one Dijkstra per row (in practice
//! a few heap operations each on diagrams whose points are mostly near the diagonal), about
//! `O(N log N)` per certificate pass. Diagrams whose points are mostly far from the diagonal
//! relative to their spacing (the H0 diagrams of i.i.d. random functions) are the hard case: the
//! duals of the first sparse solve fail the certificate on most rows, and the repair rounds —
//! each re-augmenting up to `n` rows by Dijkstra — dominate, over ten rounds at 90k points.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::bottleneck::lq_search;
use super::kdtree::KdTree;
use super::{
    lp_norm, match_essential, prescale, short, sort_pairs, split, unscale, MatchPair, Matching,
    WassersteinResult,
};
use crate::PersistenceError;

const NONE: usize = usize::MAX;
const DENSE_LIMIT: usize = 40_000;
const K_NEIGHBOURS: usize = 16;
const ADD_PER_ROW: usize = 4;
/// The certificate stops searching a row after this many violated pairs (nearest first).
const FOUND_PER_ROW: usize = 16;

/// The first solve (at the scale of the largest distance to the diagonal) is kept when its optimal
/// cost is at least this (`2^-20`) in that scale.
const FIRST_SOLVE_MIN: f64 = 1.0 / 1_048_576.0;

/// Largest `log2` of the ratio `(hi / lo)^p` between the bounds of the `L_q` bottleneck distance
/// that is not narrowed further before the second solve (`2^10`).
const RATIO_LOG2: f64 = 10.0;

/// The clamp of the diagonal costs in the first solve's scale, where they are at most 1 (so it
/// never binds).
const FIRST_CLAMP: f64 = 2.0;

/// Pair costs are clamped at this multiple of the diagonal clamp `C`: above `2C >= d_i + e_j`, so
/// a clamped pair is never useful (never in `E+`, and pruned by the certificate).
const PAIR_CLAMP: f64 = 4.0;

/// p-Wasserstein distance `W_{p,q}(a, b) = (min_μ Σ_x ||x - μ(x)||_q^p)^{1/p}` between two diagrams,
/// with an optimal matching.
///
/// Inputs: `a` (n x 2), `b` (m x 2) points `[birth, death]` (either orientation, deaths may be `±∞`,
/// see the [module docs](super)); `order = p` in `[1, ∞)`; `internal_p = q` in `[1, ∞]`. The distance
/// of a point to the diagonal is `|b - d| / 2 · 2^{1/q}`. Output: `distance = cost^{1/p}` (`+∞`
/// when the numbers of infinite points differ, `0` for two empty diagrams), computed in a scale
/// in which no cost overflows or underflows (see the [module docs](self)), so it is correct for
/// every order and ground and every finite coordinate; `cost = Σ_pairs cost^p`, summed plainly
/// (it overflows to `+∞` or underflows to 0 when `distance^p` is outside the range of `f64`, e.g.
/// at large `p`: use `distance`); and the matching, whose pair costs are `L_q` distances.
///
/// Cost: see the [module docs](self); about `O(N log N)` for diagrams of noisy functions.
///
/// # Errors
/// [`PersistenceError::InvalidArgument`] if `order < 1`, `order` is not finite (use
/// [`bottleneck_lq`](super::bottleneck_lq()) for `p = ∞`), `internal_p < 1`, either is NaN, or the
/// distance is finite but beyond `f64::MAX` (coordinates near `±1e308`);
/// [`PersistenceError::InvalidPoint`] for a NaN coordinate or an infinite birth.
pub fn wasserstein(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    order: f64,
    internal_p: f64,
) -> Result<WassersteinResult, PersistenceError> {
    if !(order >= 1.0 && order.is_finite()) {
        return Err(PersistenceError::InvalidArgument(format!(
            "Wasserstein order must be finite and >= 1, got {order} (the bottleneck distance is \
             the order infinity)"
        )));
    }
    check_ground(internal_p)?;
    let g = Ground::new(order, internal_p);
    let sa = split(a)?;
    let sb = split(b)?;
    let scaled = prescale(a, b);
    let (a, b) = (&scaled.a[..], &scaled.b[..]);
    let mut pairs = Vec::with_capacity(a.len() + b.len());
    match_essential(a, &sa.pos_inf, b, &sb.pos_inf, &mut pairs);
    match_essential(a, &sa.neg_inf, b, &sb.neg_inf, &mut pairs);
    let pa: Vec<[f64; 2]> = sa.finite.iter().map(|&i| a[i]).collect();
    let pb: Vec<[f64; 2]> = sb.finite.iter().map(|&j| b[j]).collect();
    for p in wasserstein_finite(&pa, &pb, g) {
        pairs.push(MatchPair {
            a: p.a.map(|i| sa.finite[i]),
            b: p.b.map(|j| sb.finite[j]),
            cost: p.cost,
        });
    }
    sort_pairs(&mut pairs);
    let costs: Vec<f64> = pairs.iter().map(|p| p.cost).collect();
    let (big, factor) = lp_norm(&costs, order);
    let what = format!("{}-Wasserstein distance", short(order));
    let distance = unscale(big, factor, scaled.up, &what)?;
    for p in &mut pairs {
        // Finite: every pair cost is at most the (finite) distance.
        p.cost *= scaled.up;
    }
    let cost = pairs.iter().map(|p| g.pow(p.cost)).sum();
    Ok(WassersteinResult {
        distance,
        cost,
        matching: Matching { pairs },
    })
}

/// `Ok` for a ground exponent `q` in `[1, ∞]`, else `InvalidArgument` (NaN included).
pub(crate) fn check_ground(internal_p: f64) -> Result<(), PersistenceError> {
    if internal_p >= 1.0 {
        Ok(())
    } else {
        Err(PersistenceError::InvalidArgument(format!(
            "Wasserstein internal_p (the ground metric L_q) must be in [1, inf], got {internal_p}"
        )))
    }
}

/// Ground metric `L_q`, and the costs of a solve at scale `s`: `min((d / s)^p, C)` to the diagonal
/// and `min((d / s)^p, 4 C)` between points, `C = clamp`.
#[derive(Clone, Copy)]
pub(crate) struct Ground {
    /// The order `p` (finite).
    pub p: f64,
    /// The ground exponent `q` (`∞` allowed).
    pub q: f64,
    /// The scale `s > 0` of the costs.
    pub s: f64,
    /// Diagonal costs above this are replaced by it (pair costs above four times it).
    pub clamp: f64,
}

impl Ground {
    /// Order `p`, ground `q`, scale 1, no clamp.
    pub fn new(p: f64, q: f64) -> Ground {
        Ground {
            p,
            q,
            s: 1.0,
            clamp: f64::INFINITY,
        }
    }

    /// The same metric with costs `(d / s)^p` clamped at `clamp` (diagonal) and `4 clamp` (pairs).
    fn scaled(self, s: f64, clamp: f64) -> Ground {
        Ground { s, clamp, ..self }
    }

    /// `||(dx, dy)||_q` for `dx, dy >= 0`, as `M (1 + (m / M)^q)^{1/q}` with `M = max`, `m = min`:
    /// no overflow or underflow for any `q`, and never below `max(dx, dy)` (so an `L_q` ball lies in
    /// the L-infinity square of the same radius, also in floating point).
    #[inline]
    fn norm(&self, dx: f64, dy: f64) -> f64 {
        if self.q == f64::INFINITY {
            return dx.max(dy);
        }
        if self.q == 1.0 {
            return dx + dy;
        }
        let (big, small) = if dx >= dy { (dx, dy) } else { (dy, dx) };
        if big == 0.0 || big == f64::INFINITY {
            return big;
        }
        let r = small / big;
        if self.q == 2.0 {
            big * (1.0 + r * r).sqrt()
        } else {
            big * (1.0 + r.powf(self.q)).powf(1.0 / self.q)
        }
    }

    /// `d^p`, plainly (no scale, no clamp).
    #[inline]
    pub fn pow(&self, d: f64) -> f64 {
        if self.p == 1.0 {
            d
        } else if self.p == 2.0 {
            d * d
        } else {
            d.powf(self.p)
        }
    }

    /// `(d / s)^p`, unclamped.
    #[inline]
    fn scaled_pow(&self, d: f64) -> f64 {
        self.pow(d / self.s)
    }

    /// `min((d / s)^p, 4 C)`, the cost of a pair at distance `d`.
    #[inline]
    fn pair_pow(&self, d: f64) -> f64 {
        self.scaled_pow(d).min(PAIR_CLAMP * self.clamp)
    }

    /// `||a - b||_q`.
    #[inline]
    pub fn dist(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        self.norm((a[0] - b[0]).abs(), (a[1] - b[1]).abs())
    }

    /// `min((||a - b||_q / s)^p, 4 C)`.
    #[inline]
    fn cost(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        if self.p == 2.0 && self.q == 2.0 {
            let (dx, dy) = ((a[0] - b[0]) / self.s, (a[1] - b[1]) / self.s);
            (dx * dx + dy * dy).min(PAIR_CLAMP * self.clamp)
        } else {
            self.pair_pow(self.dist(a, b))
        }
    }

    /// `L_q` distance to the diagonal, `|b - d| / 2 · 2^{1/q}`.
    #[inline]
    pub fn diag_dist(&self, a: [f64; 2]) -> f64 {
        let h = 0.5 * (a[0] - a[1]).abs();
        if self.q == f64::INFINITY {
            h
        } else if self.q == 1.0 {
            2.0 * h
        } else if self.q == 2.0 {
            h * std::f64::consts::SQRT_2
        } else {
            h * 2f64.powf(1.0 / self.q)
        }
    }

    /// `min((dist_q(a, Δ) / s)^p, C)`.
    #[inline]
    fn diag_cost(&self, a: [f64; 2]) -> f64 {
        if self.p == 2.0 && self.q == 2.0 {
            let d = (a[0] - a[1]) / self.s;
            (0.5 * d * d).min(self.clamp)
        } else {
            self.scaled_pow(self.diag_dist(a)).min(self.clamp)
        }
    }

    /// Lower bound of `||c - x||_q` over the box `[lo, hi]`.
    #[inline]
    fn box_dist(&self, c: [f64; 2], lo: [f64; 2], hi: [f64; 2]) -> f64 {
        let dx = (lo[0] - c[0]).max(c[0] - hi[0]).max(0.0);
        let dy = (lo[1] - c[1]).max(c[1] - hi[1]).max(0.0);
        self.norm(dx, dy)
    }
}

/// An optimal matching of two finite diagrams (local indices), pair costs `L_q` distances.
///
/// The scale of the solve (see the module docs): first at `s` = the largest distance to the
/// diagonal, kept if its optimal cost is at least [`FIRST_SOLVE_MIN`]; otherwise at a scale from
/// the `L_q` bottleneck distance, with diagonal costs clamped at twice the cost `U` of a matching
/// within the distance's upper bound (pairs at `8 U`).
fn wasserstein_finite(pa: &[[f64; 2]], pb: &[[f64; 2]], g: Ground) -> Vec<MatchPair> {
    if pa.is_empty() && pb.is_empty() {
        return Vec::new();
    }
    let big = pa
        .iter()
        .chain(pb.iter())
        .fold(0.0f64, |x, &p| x.max(g.diag_dist(p)));
    if big == 0.0 {
        // Every point is on the diagonal: sending all of them there costs 0.
        let to_diag = |a: Option<usize>, b: Option<usize>| MatchPair { a, b, cost: 0.0 };
        return (0..pa.len())
            .map(|i| to_diag(Some(i), None))
            .chain((0..pb.len()).map(|j| to_diag(None, Some(j))))
            .collect();
    }
    let (first, pairs) = assign(pa, pb, g.scaled(big, FIRST_CLAMP));
    if first >= FIRST_SOLVE_MIN {
        return pairs;
    }
    let p = g.p;
    let close_enough = |lo: f64, hi: f64| lo == hi || p * (hi / lo).log2() <= RATIO_LOG2;
    let bounds = lq_search(pa, pb, g, close_enough);
    if bounds.hi == 0.0 {
        // The diagrams coincide up to diagonal points.
        return bounds.pairs;
    }
    // `lo <= d_Bq <= W`, and `hi = d_Bq` when the bounds are not close enough.
    let s = if close_enough(bounds.lo, bounds.hi) {
        bounds.lo
    } else {
        bounds.hi
    };
    let at_s = g.scaled(s, f64::INFINITY);
    let upper: f64 = bounds.pairs.iter().map(|q| at_s.scaled_pow(q.cost)).sum();
    assign(pa, pb, g.scaled(s, 2.0 * upper)).1
}

/// The scaled assignment: its optimal cost `Σ min((d / s)^p, clamp)` and matching (local indices,
/// pair costs `L_q` distances).
fn assign(pa: &[[f64; 2]], pb: &[[f64; 2]], g: Ground) -> (f64, Vec<MatchPair>) {
    if pa.len() > pb.len() {
        let (c, pairs) = assign(pb, pa, g);
        let swapped = pairs
            .into_iter()
            .map(|p| MatchPair {
                a: p.b,
                b: p.a,
                cost: p.cost,
            })
            .collect();
        return (c, swapped);
    }
    let (n, m) = (pa.len(), pb.len());
    let d: Vec<f64> = pa.iter().map(|&x| g.diag_cost(x)).collect();
    let e: Vec<f64> = pb.iter().map(|&x| g.diag_cost(x)).collect();
    let mut edges: Vec<Vec<(u32, f64)>> = vec![Vec::new(); n];
    let dense = n.saturating_mul(m) <= DENSE_LIMIT;
    if dense {
        for i in 0..n {
            for j in 0..m {
                let c = g.cost(pa[i], pb[j]);
                if c < d[i] + e[j] {
                    edges[i].push((j as u32, c - e[j]));
                }
            }
        }
    } else {
        candidate_edges(pa, pb, &d, &e, g, &mut edges);
    }
    // Near-diagonal rows first (see the module docs); deterministic through the index tie-break.
    let mut all_rows: Vec<usize> = (0..n).collect();
    all_rows.sort_by(|&x, &y| d[x].total_cmp(&d[y]).then(x.cmp(&y)));
    let mut sol = Solution::new(n, m);
    sol.solve_rows(&edges, &d, &all_rows);
    if !dense {
        let mut tree = KdTree::new(pb.iter().copied().enumerate().collect());
        let mut warm = true;
        loop {
            let rows = certify(pa, pb, &d, &e, g, &sol, &mut tree, &mut edges);
            if rows.is_empty() {
                if sol.complementary(&edges, &d) {
                    break;
                }
                // Defensive: a warm start that broke complementary slackness through rounding
                // is discarded; from-scratch solves keep it by construction.
                warm = false;
                sol = Solution::new(n, m);
                sol.solve_rows(&edges, &d, &all_rows);
                continue;
            }
            if !warm {
                sol = Solution::new(n, m);
                sol.solve_rows(&edges, &d, &all_rows);
                continue;
            }
            // Warm start (see the module docs): free the rows that received violated edges and
            // re-augment them, then repair every freed column left free with a negative potential
            // by a reverse shortest path.
            let mut freed_cols = Vec::with_capacity(rows.len());
            for &i in &rows {
                let j = sol.col4row[i];
                sol.col4row[i] = NONE;
                sol.row4col[j] = NONE;
                freed_cols.push(j);
            }
            sol.solve_rows(&edges, &d, &rows);
            let cols = transpose(&edges, m);
            for &j in &freed_cols {
                if sol.row4col[j] == NONE && sol.v[j] < 0.0 {
                    sol.repair_column(j, &cols, &d);
                }
            }
        }
    }
    let mut cost = 0.0;
    let mut pairs = Vec::with_capacity(n + m);
    for i in 0..n {
        let j = sol.col4row[i];
        if j < m {
            cost += g.cost(pa[i], pb[j]);
            pairs.push(MatchPair {
                a: Some(i),
                b: Some(j),
                cost: g.dist(pa[i], pb[j]),
            });
        } else {
            cost += d[i];
            pairs.push(MatchPair {
                a: Some(i),
                b: None,
                cost: g.diag_dist(pa[i]),
            });
        }
    }
    for j in 0..m {
        if sol.row4col[j] == NONE {
            cost += e[j];
            pairs.push(MatchPair {
                a: None,
                b: Some(j),
                cost: g.diag_dist(pb[j]),
            });
        }
    }
    (cost, pairs)
}

/// Candidate edges: `K` nearest neighbours in both directions, restricted to `E+`, sorted per row.
fn candidate_edges(
    pa: &[[f64; 2]],
    pb: &[[f64; 2]],
    d: &[f64],
    e: &[f64],
    g: Ground,
    edges: &mut [Vec<(u32, f64)>],
) {
    let dist = |x: [f64; 2], y: [f64; 2]| g.dist(x, y);
    let lb = |c: [f64; 2], lo: [f64; 2], hi: [f64; 2]| g.box_dist(c, lo, hi);
    let mut nn = Vec::new();
    let tb = KdTree::new(pb.iter().copied().enumerate().collect());
    for (i, &x) in pa.iter().enumerate() {
        tb.knn(x, K_NEIGHBOURS, &dist, &lb, &mut nn);
        for &(_, pos) in &nn {
            let j = tb.ids[pos];
            let c = g.cost(x, pb[j]);
            if c < d[i] + e[j] {
                edges[i].push((j as u32, c - e[j]));
            }
        }
    }
    let ta = KdTree::new(pa.iter().copied().enumerate().collect());
    for (j, &y) in pb.iter().enumerate() {
        ta.knn(y, K_NEIGHBOURS, &dist, &lb, &mut nn);
        for &(_, pos) in &nn {
            let i = ta.ids[pos];
            let c = g.cost(pa[i], y);
            if c < d[i] + e[j] {
                edges[i].push((j as u32, c - e[j]));
            }
        }
    }
    for row in edges.iter_mut() {
        row.sort_by_key(|x| x.0);
        row.dedup_by_key(|x| x.0);
    }
}

/// Column-wise adjacency of the point columns: `cols[j]` lists `(row, c')` for every edge `(row, j)`.
fn transpose(edges: &[Vec<(u32, f64)>], m: usize) -> Vec<Vec<(u32, f64)>> {
    let mut cols: Vec<Vec<(u32, f64)>> = vec![Vec::new(); m];
    for (i, row) in edges.iter().enumerate() {
        for &(j, c) in row {
            cols[j as usize].push((i as u32, c));
        }
    }
    cols
}

/// Check the dual on every pair of `E+`; add the most violated pairs of each row to `edges`.
/// Returns the rows that received edges.
#[allow(clippy::too_many_arguments)]
fn certify(
    pa: &[[f64; 2]],
    pb: &[[f64; 2]],
    d: &[f64],
    e: &[f64],
    g: Ground,
    sol: &Solution,
    tree: &mut KdTree,
    edges: &mut [Vec<(u32, f64)>],
) -> Vec<usize> {
    let scale = d.iter().chain(e.iter()).fold(0.0f64, |s, &x| s.max(x));
    let tol = 1e-12 * scale;
    let beta: Vec<f64> = tree.ids.iter().map(|&j| sol.v[j] + e[j]).collect();
    let ee: Vec<f64> = tree.ids.iter().map(|&j| e[j]).collect();
    tree.set_aux(beta, ee);
    let shrink = 1.0 - 1e-12;
    let mut rows = Vec::new();
    let mut found: Vec<(f64, u32)> = Vec::new();
    for (i, &x) in pa.iter().enumerate() {
        let ui = sol.u[i];
        let di = d[i];
        found.clear();
        // The search stops at the first FOUND_PER_ROW violated pairs, nearest first, and only
        // the ADD_PER_ROW most violated of them are added: a row whose dual is far off (a
        // persistent point sent to the diagonal by a too sparse graph) violates with every point
        // around it, and enumerating them all made a pass quadratic.
        let mut enter = |lo: [f64; 2], hi: [f64; 2], max_beta: f64, max_e: f64| {
            let lb = g.pair_pow(g.box_dist(x, lo, hi)) * shrink;
            lb < ui + max_beta - tol && lb < di + max_e
        };
        let mut point = |pos: usize| {
            let j = tree.ids[pos];
            let c = g.cost(x, pb[j]);
            let reduced = c - e[j] - ui - sol.v[j];
            if c < di + e[j] && reduced < -tol {
                found.push((reduced, j as u32));
            }
            found.len() < FOUND_PER_ROW
        };
        tree.visit_from(x, &mut enter, &mut point);
        if found.is_empty() {
            continue;
        }
        if found.len() > ADD_PER_ROW {
            found.select_nth_unstable_by(ADD_PER_ROW, |a, b| {
                a.0.total_cmp(&b.0).then(a.1.cmp(&b.1))
            });
            found.truncate(ADD_PER_ROW);
        }
        let row = &mut edges[i];
        for &(_, j) in &found {
            if let Err(at) = row.binary_search_by_key(&j, |x| x.0) {
                let c = g.cost(x, pb[j as usize]);
                row.insert(at, (j, c - e[j as usize]));
                if rows.last() != Some(&i) {
                    rows.push(i);
                }
            }
        }
    }
    rows
}

/// Primal and dual state of the rectangular assignment, with the Dijkstra scratch buffers.
///
/// Invariants between calls (those of successive shortest paths): every assigned row is dual
/// feasible on all its edges (`c' - u - v >= 0`) and tight on its column; `v <= 0` everywhere and
/// `v = 0` on every free column. Under them, augmenting the unassigned rows one by one along shortest
/// paths ends at an optimal assignment (Crouse 2016, Sec. III).
struct Solution {
    u: Vec<f64>,
    v: Vec<f64>,
    col4row: Vec<usize>,
    row4col: Vec<usize>,
    m: usize,
    dist: Vec<f64>,
    pred: Vec<usize>,
    stamp: Vec<u32>,
    done: Vec<u32>,
    gen: u32,
}

#[derive(Clone, Copy, PartialEq)]
struct Key(f64, usize);

impl Eq for Key {}

impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<std::cmp::Ordering> {
        Some(self.cmp(other))
    }
}

impl Ord for Key {
    fn cmp(&self, other: &Self) -> std::cmp::Ordering {
        self.0.total_cmp(&other.0).then(self.1.cmp(&other.1))
    }
}

impl Solution {
    fn new(n: usize, m: usize) -> Solution {
        let nc = m + n;
        Solution {
            u: vec![0.0; n],
            v: vec![0.0; nc],
            col4row: vec![NONE; n],
            row4col: vec![NONE; nc],
            m,
            dist: vec![f64::INFINITY; nc],
            pred: vec![NONE; nc],
            stamp: vec![0; nc],
            done: vec![0; nc],
            gen: 0,
        }
    }

    /// Augment each row of `rows` (all unassigned) along a shortest path: row `i` takes a column
    /// `j < m` from `edges[i]` (cost `c'`) or its dummy column `m + i` (cost `d[i]`).
    fn solve_rows(&mut self, edges: &[Vec<(u32, f64)>], d: &[f64], rows: &[usize]) {
        let m = self.m;
        let mut scanned: Vec<usize> = Vec::new();
        let mut heap: BinaryHeap<Reverse<Key>> = BinaryHeap::new();
        for &cur in rows {
            self.gen += 1;
            let gen = self.gen;
            scanned.clear();
            heap.clear();
            let Solution {
                u,
                v,
                col4row,
                row4col,
                dist,
                pred,
                stamp,
                done,
                ..
            } = self;
            let mut relax = |k: usize,
                             base: f64,
                             heap: &mut BinaryHeap<Reverse<Key>>,
                             dist: &mut [f64],
                             done: &[u32]| {
                let mut offer = |j: usize, c: f64| {
                    if done[j] == gen {
                        return;
                    }
                    let nd = base + c - u[k] - v[j];
                    if stamp[j] != gen || nd < dist[j] {
                        stamp[j] = gen;
                        dist[j] = nd;
                        pred[j] = k;
                        heap.push(Reverse(Key(nd, j)));
                    }
                };
                for &(j, c) in &edges[k] {
                    offer(j as usize, c);
                }
                offer(m + k, d[k]);
            };
            relax(cur, 0.0, &mut heap, dist, done);
            let mut sink = NONE;
            let mut min_val = 0.0;
            while let Some(Reverse(Key(dj, j))) = heap.pop() {
                if done[j] == gen || dj > dist[j] {
                    continue;
                }
                done[j] = gen;
                let k = row4col[j];
                if k == NONE {
                    sink = j;
                    min_val = dj;
                    break;
                }
                scanned.push(j);
                relax(k, dj, &mut heap, dist, done);
            }
            // The dummy column of `cur` is always reachable, so a sink exists.
            debug_assert!(sink != NONE);
            u[cur] += min_val;
            for &j in &scanned {
                let delta = min_val - dist[j];
                v[j] -= delta;
                u[row4col[j]] += delta;
            }
            let mut j = sink;
            loop {
                let i = pred[j];
                row4col[j] = i;
                let prev = col4row[i];
                col4row[i] = j;
                if i == cur {
                    break;
                }
                j = prev;
            }
        }
    }

    /// Whether the primal-dual pair satisfies complementary slackness up to rounding: every row
    /// assigned and tight on its column, `v <= 0`, `v = 0` on every free column, and every row
    /// feasible on its dummy column (`d_i - u_i - v_{m+i} >= -τ`). Feasibility on the point
    /// columns is what [`certify`] checks. `O(n + m)`.
    fn complementary(&self, edges: &[Vec<(u32, f64)>], d: &[f64]) -> bool {
        let m = self.m;
        let scale = d.iter().fold(0.0f64, |s, &x| s.max(x.abs()));
        let tol = 1e-9 * (1.0 + scale);
        for (i, &j) in self.col4row.iter().enumerate() {
            if j == NONE || self.row4col[j] != i {
                return false;
            }
            let c = if j >= m {
                d[i]
            } else {
                match edges[i].binary_search_by_key(&(j as u32), |x| x.0) {
                    Ok(at) => edges[i][at].1,
                    Err(_) => return false,
                }
            };
            if (c - self.u[i] - self.v[j]).abs() > tol {
                return false;
            }
            if d[i] - self.u[i] - self.v[m + i] < -tol {
                return false;
            }
        }
        self.v
            .iter()
            .zip(&self.row4col)
            .all(|(&v, &r)| v <= tol && (r != NONE || v >= -tol))
    }

    /// Repair a free column `j0` with `v[j0] < 0` (every row assigned): a Dijkstra *backwards* from
    /// `j0` over the columns, column `j` reaching the column of every other row `k` with an edge
    /// `(k, j)` at reduced cost `c'_kj - u_k - v_j >= 0`, and a virtual sink reachable from every
    /// column `j` at cost `-v_j >= 0` (the price of freeing `j`). At the sink distance `D`, every
    /// scanned column gets `v_j += D - dist_j` (staying `<= 0`) and its row `u_k -= D - dist_j`,
    /// which keeps every edge feasible and every matched edge tight; then the rows along the path
    /// shift one column towards `j0`, and the column that ends the path (possibly `j0` itself) is
    /// left free with `v = 0`. Afterwards all invariants hold again.
    fn repair_column(&mut self, j0: usize, cols: &[Vec<(u32, f64)>], d: &[f64]) {
        let m = self.m;
        self.gen += 1;
        let gen = self.gen;
        let Solution {
            u,
            v,
            col4row,
            row4col,
            dist,
            pred,
            stamp,
            done,
            ..
        } = self;
        // Heap keys: (distance, node) with node < nc a column, node >= nc "sink via column node - nc".
        let nc = v.len();
        let mut heap: BinaryHeap<Reverse<Key>> = BinaryHeap::new();
        let mut scanned: Vec<usize> = Vec::new();
        stamp[j0] = gen;
        dist[j0] = 0.0;
        pred[j0] = NONE;
        heap.push(Reverse(Key(0.0, j0)));
        let mut sink = NONE;
        let mut total = 0.0;
        while let Some(Reverse(Key(dj, x))) = heap.pop() {
            if x >= nc {
                sink = x - nc;
                total = dj;
                break;
            }
            let j = x;
            if done[j] == gen || dj > dist[j] {
                continue;
            }
            done[j] = gen;
            scanned.push(j);
            heap.push(Reverse(Key(dj - v[j], nc + j)));
            let owner = row4col[j];
            let mut offer = |k: usize, c: f64| {
                if k == owner {
                    return;
                }
                let jk = col4row[k];
                if done[jk] == gen {
                    return;
                }
                let nd = dj + (c - u[k] - v[j]).max(0.0);
                if stamp[jk] != gen || nd < dist[jk] {
                    stamp[jk] = gen;
                    dist[jk] = nd;
                    pred[jk] = j;
                    heap.push(Reverse(Key(nd, jk)));
                }
            };
            if j < m {
                for &(k, c) in &cols[j] {
                    offer(k as usize, c);
                }
            } else {
                offer(j - m, d[j - m]);
            }
        }
        // The sink via j0 itself is always pushed, so a sink exists.
        debug_assert!(sink != NONE);
        for &j in &scanned {
            let delta = total - dist[j];
            if delta > 0.0 {
                v[j] = (v[j] + delta).min(0.0);
                let k = row4col[j];
                if k != NONE {
                    u[k] -= delta;
                }
            }
        }
        v[sink] = 0.0;
        // Shift the rows along the path: the row holding column x moves to pred[x].
        let mut x = sink;
        let mut holder = row4col[x];
        row4col[x] = NONE;
        while x != j0 {
            let k = holder;
            let to = pred[x];
            holder = row4col[to];
            col4row[k] = to;
            row4col[to] = k;
            x = to;
        }
    }
}
