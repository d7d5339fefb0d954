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
//!    already rules out both `c_ij < u_i + v_j + e_j` and `c_ij < d_i + e_j`. The (at most 4) most
//!    violated pairs of each row are added to the candidate set, and the solution is repaired
//!    (step 4) until no pair is violated (this terminates: the candidate set grows every round and
//!    is finite).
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
//! # What "exact" means
//! When the certificate passes, every pair of the full problem has reduced cost `>= -τ` with
//! `τ = 1e-12 · max(d_i, e_j)`, and the matching is tight up to `τ' = 1e-9 (1 + max d_i)` (checked);
//! by weak duality the returned cost is within `n (τ + τ')` of the true optimum of the problem with the computed (rounded) costs — i.e. optimal up to
//! floating-point rounding — and the returned matching realises it. Nothing is approximated by a
//! tolerance on the answer (unlike auction algorithms such as Hera's, whose `delta` is a relative error
//! bound).
//!
//! Cost: `O(N K log N)` to build candidates (`N = n + m`, `K = 16`), one Dijkstra per row (in practice
//! a few heap operations each), `O(N log N)`-ish per certificate pass on diagrams whose points are
//! mostly near the diagonal; worst case (all points far from the diagonal and from each other)
//! degrades towards the dense `O(N^2 log N)` per pass.

use std::cmp::Reverse;
use std::collections::BinaryHeap;

use super::kdtree::KdTree;
use super::{match_essential, sort_pairs, split, MatchPair, Matching, WassersteinResult};
use crate::PersistenceError;

const NONE: usize = usize::MAX;
const DENSE_LIMIT: usize = 40_000;
const K_NEIGHBOURS: usize = 16;
const ADD_PER_ROW: usize = 4;

/// p-Wasserstein distance `W_{p,q}(a, b) = (min_μ Σ_x ||x - μ(x)||_q^p)^{1/p}` between two diagrams,
/// with an optimal matching.
///
/// Inputs: `a` (n x 2), `b` (m x 2) points `[birth, death]` (either orientation, deaths may be `±∞`,
/// see the [module docs](super)); `order = p` in `[1, ∞)`; `internal_p = q` in `[1, ∞]`. The distance
/// of a point to the diagonal is `|b - d| / 2 · 2^{1/q}`. Output: `distance = cost^{1/p}`,
/// `cost = Σ_pairs cost^p` (`+∞` when the numbers of infinite points differ, `0` for two empty
/// diagrams), and the matching, whose pair costs are `L_q` distances.
///
/// Cost: see the [module docs](self); about `O(N log N)` for diagrams of noisy functions.
///
/// # Errors
/// [`PersistenceError::InvalidArgument`] if `order < 1`, `order` is not finite (use
/// [`bottleneck`](super::bottleneck()) for `p = ∞`), or `internal_p < 1` (or NaN);
/// [`PersistenceError::InvalidPoint`] for a NaN coordinate or an infinite birth.
pub fn wasserstein(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    order: f64,
    internal_p: f64,
) -> Result<WassersteinResult, PersistenceError> {
    if !(order >= 1.0 && order.is_finite()) {
        return Err(PersistenceError::InvalidArgument(format!(
            "Wasserstein order must be finite and >= 1, got {order}"
        )));
    }
    if internal_p.is_nan() || internal_p < 1.0 {
        return Err(PersistenceError::InvalidArgument(format!(
            "Wasserstein internal_p must be in [1, inf], got {internal_p}"
        )));
    }
    let g = Ground {
        p: order,
        q: internal_p,
    };
    let sa = split(a)?;
    let sb = split(b)?;
    let mut pairs = Vec::with_capacity(a.len() + b.len());
    match_essential(a, &sa.pos_inf, b, &sb.pos_inf, &mut pairs);
    match_essential(a, &sa.neg_inf, b, &sb.neg_inf, &mut pairs);
    let mut cost: f64 = pairs.iter().map(|p| g.pow(p.cost)).sum();
    let pa: Vec<[f64; 2]> = sa.finite.iter().map(|&i| a[i]).collect();
    let pb: Vec<[f64; 2]> = sb.finite.iter().map(|&j| b[j]).collect();
    let (fcost, fpairs) = wasserstein_finite(&pa, &pb, g);
    cost += fcost;
    for p in fpairs {
        pairs.push(MatchPair {
            a: p.a.map(|i| sa.finite[i]),
            b: p.b.map(|j| sb.finite[j]),
            cost: p.cost,
        });
    }
    sort_pairs(&mut pairs);
    let distance = if order == 1.0 {
        cost
    } else if order == 2.0 {
        cost.sqrt()
    } else {
        cost.powf(1.0 / order)
    };
    Ok(WassersteinResult {
        distance,
        cost,
        matching: Matching { pairs },
    })
}

/// Ground metric `L_q` raised to the power `p`.
#[derive(Clone, Copy)]
pub(crate) struct Ground {
    pub p: f64,
    pub q: f64,
}

impl Ground {
    #[inline]
    fn norm(&self, dx: f64, dy: f64) -> f64 {
        if self.q == f64::INFINITY {
            dx.max(dy)
        } else if self.q == 1.0 {
            dx + dy
        } else if self.q == 2.0 {
            (dx * dx + dy * dy).sqrt()
        } else {
            (dx.powf(self.q) + dy.powf(self.q)).powf(1.0 / self.q)
        }
    }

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

    /// `||a - b||_q`.
    #[inline]
    pub fn dist(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        self.norm((a[0] - b[0]).abs(), (a[1] - b[1]).abs())
    }

    /// `||a - b||_q^p`.
    #[inline]
    pub fn cost(&self, a: [f64; 2], b: [f64; 2]) -> f64 {
        if self.p == 2.0 && self.q == 2.0 {
            let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
            dx * dx + dy * dy
        } else {
            self.pow(self.dist(a, b))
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

    /// `dist_q(a, Δ)^p`.
    #[inline]
    pub fn diag_cost(&self, a: [f64; 2]) -> f64 {
        if self.p == 2.0 && self.q == 2.0 {
            let d = a[0] - a[1];
            0.5 * d * d
        } else {
            self.pow(self.diag_dist(a))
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

/// Optimal transport cost and matching of two finite diagrams (local indices).
fn wasserstein_finite(pa: &[[f64; 2]], pb: &[[f64; 2]], g: Ground) -> (f64, Vec<MatchPair>) {
    if pa.len() > pb.len() {
        let (c, pairs) = wasserstein_finite(pb, pa, g);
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
        let mut enter = |lo: [f64; 2], hi: [f64; 2], max_beta: f64, max_e: f64| {
            let lb = g.pow(g.box_dist(x, lo, hi)) * shrink;
            lb < ui + max_beta - tol && lb < di + max_e
        };
        let mut point = |pos: usize| {
            let j = tree.ids[pos];
            let c = g.cost(x, pb[j]);
            let reduced = c - e[j] - ui - sol.v[j];
            if c < di + e[j] && reduced < -tol {
                found.push((reduced, j as u32));
            }
        };
        tree.visit(&mut enter, &mut point);
        if found.is_empty() {
            continue;
        }
        // Add only the most violated pairs of the row: a row whose dual is far off (a persistent
        // point sent to the diagonal by a too sparse graph) violates with every point around it.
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
