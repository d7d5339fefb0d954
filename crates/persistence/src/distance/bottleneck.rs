//! Exact bottleneck distance: a search over candidate thresholds, each tested by a Hopcroft-Karp
//! maximum matching on the diagonal-augmented bipartite graph with geometric neighbour queries.
//!
//! # The reduction
//! For finite diagrams `A = {a_i}` (n points) and `B = {b_j}` (m points) and a threshold `r`, build the
//! bipartite graph with left vertices `A ∪ B'` and right vertices `B ∪ A'`, where `a'_i` (`b'_j`) is
//! the diagonal copy of `a_i` (`b_j`):
//! `a_i — b_j` if `||a_i - b_j||_∞ <= r`; `a_i — a'_i` if `|b - d|/2 <= r` for `a_i`; `b'_j — b_j`
//! likewise; `b'_j — a'_i` always (two diagonal copies match at cost 0). Then `d_B(A, B) <= r` iff this
//! graph has a perfect matching (Efrat, Itai, Katz 2001; Kerber, Morozov, Nigmetov, *Geometry helps to
//! compare persistence diagrams*, 2017). The distance is the cost of one pair of an optimal matching,
//! so it is one of the *candidates* `|x_{a_i} - x_{b_j}|`, `|y_{a_i} - y_{b_j}|`, `|b - d|/2`.
//!
//! # The search
//! First a lower bound: every point needs a partner within `d_B`, its diagonal or a point of the
//! other diagram, so `L = max_x min(|b - d| / 2, dist_∞(x, other diagram))` (one nearest-neighbour
//! query per point in a 2-d tree, `O(N log N)`) is at most `d_B`, and it is itself a candidate.
//! If the graph at threshold `L` has a perfect matching, `d_B = L` and the search ends after that
//! one test; on diagrams of noisy or random functions it usually does, the distance being set by
//! a single point far from everything. Otherwise `L` is the lower end of the search below.
//!
//! Candidates are never materialised: with the four coordinate arrays sorted, the candidates in an
//! open interval `(lo, hi)` form, for each point, two contiguous runs of the other diagram's sorted
//! coordinates, found by binary search (`O((n + m) log(n + m))` per count). While more than
//! `8 (n + m)` candidates remain, the threshold tested is the median of nine candidates drawn
//! uniformly (a fixed-seed generator, so the result is deterministic), which halves the interval in
//! expectation; then the remaining candidates are enumerated, sorted and binary searched. About
//! `log2(n m)` feasibility tests in all, each warm-started from the previous matching (pairs longer
//! than the new threshold are dropped, the rest kept).
//!
//! # The feasibility test
//! The matching kept from the previous test is first extended greedily to a maximal one (each
//! free point of `A` takes a free point of `B` within `r` found in the 2-d tree, else its own
//! diagonal copy; each free diagonal copy of `B` its point, else any free diagonal copy of `A`;
//! `O(N log N)`), which leaves the phases only the few vertices a greedy choice blocked.
//! Then Hopcroft-Karp: each phase is a BFS from all free left vertices that builds the layered graph up to
//! the first layer holding a free right vertex, then a DFS that extracts a maximal set of
//! vertex-disjoint shortest augmenting paths; `O(sqrt(n + m))` phases. Edges are never listed: the
//! `B` neighbours of `a_i` come from a 2-d tree over `B` supporting "report and delete all alive
//! points in the square of radius `r`" (BFS) and, per layer, "find one alive point" (DFS), as in
//! Efrat-Itai-Katz; the complete diagonal-diagonal block is handled by a list of undiscovered diagonal
//! copies, each discovered once per phase. A phase costs `O((n + m) log(n + m))` plus the output of
//! the range queries.
//!
//! Exactness: every comparison is `computed candidate <= r` with the same floating-point expression
//! (`|x - x'|`, `|b - d| / 2`), so the result is exactly the smallest feasible computed candidate —
//! the value gudhi's exact mode (`e = 0`) returns.

use super::kdtree::KdTree;
use super::wasserstein::{check_ground, Ground};
use super::{
    diag_linf, linf, match_essential, prescale, short, sort_pairs, split, unscale,
    BottleneckResult, MatchPair, Matching, SplitMix,
};
use crate::PersistenceError;

const NONE: usize = usize::MAX;
const INF: u32 = u32::MAX;

/// Bottleneck distance `d_B(a, b) = min_μ max_x ||x - μ(x)||_∞` between two diagrams, with an optimal
/// matching and a critical pair.
///
/// Inputs: `a` (n x 2) and `b` (m x 2) points `[birth, death]`, either orientation; deaths may be
/// `±∞` (matched among themselves, see the [module docs](super)). Output: the distance (`+∞` when the
/// numbers of infinite points differ; `0` for two empty diagrams), a [`Matching`] in which every pair
/// has `cost <= distance`, and a pair with `cost == distance`.
///
/// Cost: about `log2(n m)` Hopcroft-Karp matchings with a 2-d tree, i.e. roughly
/// `O(log(nm) sqrt(N) N log N)` for `N = n + m` (much less in practice thanks to warm starts).
///
/// # Errors
/// [`PersistenceError::InvalidPoint`] for a NaN coordinate or an infinite birth;
/// [`PersistenceError::InvalidArgument`] if the distance is finite but beyond `f64::MAX` (only
/// possible for infinite points whose births are near `-1e308` and `+1e308`).
pub fn bottleneck(a: &[[f64; 2]], b: &[[f64; 2]]) -> Result<BottleneckResult, PersistenceError> {
    with_essential(a, b, "bottleneck distance", bottleneck_finite)
}

/// Bottleneck distance with ground metric `L_q`, `d_{B,q}(a, b) = min_μ max_x ||x - μ(x)||_q`
/// (distance to the diagonal `|b - d| / 2 · 2^{1/q}`): the Wasserstein distance `W_{∞,q}`, the
/// limit of [`wasserstein`](super::wasserstein())`(a, b, p, q)` as `p → ∞`; for `q = ∞` exactly
/// [`bottleneck()`].
///
/// Inputs and output as [`bottleneck()`], with `internal_p = q` in `[1, ∞]`; pair costs are `L_q`
/// distances. Exact: the distance is the smallest computed pair cost for which the
/// diagonal-augmented graph of the pairs at most that far apart has a perfect matching.
///
/// Cost: one [`bottleneck()`] (its L-infinity matching bounds the answer within a factor
/// `2^{1/q}`), then a bisection over the floating-point numbers in between — at most 64
/// Hopcroft-Karp matchings on `L_q` balls, warm-started.
///
/// # Errors
/// As [`bottleneck()`], and [`PersistenceError::InvalidArgument`] if `internal_p < 1` or is NaN.
pub fn bottleneck_lq(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    internal_p: f64,
) -> Result<BottleneckResult, PersistenceError> {
    check_ground(internal_p)?;
    if internal_p == f64::INFINITY {
        return bottleneck(a, b);
    }
    let g = Ground::new(1.0, internal_p);
    let what = format!("bottleneck distance (ground L_{})", short(internal_p));
    with_essential(a, b, &what, |pa, pb| {
        lq_search(pa, pb, g, |lo, hi| lo == hi).pairs
    })
}

/// Validate, prescale, match the infinite points and the finite ones (with `finite`, local
/// indices), and assemble a [`BottleneckResult`] in the input's scale.
fn with_essential<F>(
    a: &[[f64; 2]],
    b: &[[f64; 2]],
    what: &str,
    finite: F,
) -> Result<BottleneckResult, PersistenceError>
where
    F: FnOnce(&[[f64; 2]], &[[f64; 2]]) -> Vec<MatchPair>,
{
    let sa = split(a)?;
    let sb = split(b)?;
    let scaled = prescale(a, b);
    let (a, b) = (&scaled.a[..], &scaled.b[..]);
    let mut pairs = Vec::with_capacity(a.len() + b.len());
    match_essential(a, &sa.pos_inf, b, &sb.pos_inf, &mut pairs);
    match_essential(a, &sa.neg_inf, b, &sb.neg_inf, &mut pairs);
    let pa: Vec<[f64; 2]> = sa.finite.iter().map(|&i| a[i]).collect();
    let pb: Vec<[f64; 2]> = sb.finite.iter().map(|&j| b[j]).collect();
    for p in finite(&pa, &pb) {
        pairs.push(MatchPair {
            a: p.a.map(|i| sa.finite[i]),
            b: p.b.map(|j| sb.finite[j]),
            cost: p.cost,
        });
    }
    sort_pairs(&mut pairs);
    let distance = pairs.iter().fold(0.0f64, |acc, p| acc.max(p.cost));
    let distance = unscale(distance, 1.0, scaled.up, what)?;
    for p in &mut pairs {
        // Finite or +inf: every pair cost is at most the distance.
        p.cost *= scaled.up;
    }
    let critical = pairs.iter().find(|p| p.cost == distance).copied();
    Ok(BottleneckResult {
        distance,
        matching: Matching { pairs },
        critical,
    })
}

/// Bounds of the `L_q` bottleneck distance `d_Bq` of two finite diagrams, from [`lq_search`].
pub(crate) struct LqBounds {
    /// `lo <= d_Bq`.
    pub lo: f64,
    /// `hi >= d_Bq`, and `hi == d_Bq` whenever `close_enough(lo, hi)` is false.
    pub hi: f64,
    /// A matching (local indices) whose pairs all cost at most `hi` in `L_q` (pair costs `L_q`
    /// distances).
    pub pairs: Vec<MatchPair>,
}

/// Bound `d_Bq` of two finite diagrams until `close_enough(lo, hi)` or the bounds are equal or
/// adjacent floating-point numbers (then `hi == d_Bq`).
///
/// Start from the exact L-infinity bottleneck matching: its value `d_B <= d_Bq` and the largest
/// `L_q` cost of its pairs `>= d_Bq` (a factor at most `2^{1/q}` apart, since
/// `||x||_∞ <= ||x||_q <= 2^{1/q} ||x||_∞`). If they are not close enough, test `d_B` itself,
/// then bisect the floating-point numbers in between (halving their count, so at most 64 tests)
/// with Hopcroft-Karp on the graph of the pairs within `L_q` distance `r`.
pub(crate) fn lq_search<F>(pa: &[[f64; 2]], pb: &[[f64; 2]], g: Ground, close_enough: F) -> LqBounds
where
    F: Fn(f64, f64) -> bool,
{
    let cost_q = |p: &MatchPair| match (p.a, p.b) {
        (Some(i), Some(j)) => g.dist(pa[i], pb[j]),
        (Some(i), None) => g.diag_dist(pa[i]),
        (None, Some(j)) => g.diag_dist(pb[j]),
        (None, None) => 0.0,
    };
    let mut pairs = bottleneck_finite(pa, pb);
    let d_b = pairs.iter().fold(0.0f64, |x, p| x.max(p.cost));
    for p in &mut pairs {
        p.cost = cost_q(p);
    }
    let s_hi = pairs.iter().fold(0.0f64, |x, p| x.max(p.cost));
    if d_b == s_hi || close_enough(d_b, s_hi) {
        return LqBounds {
            lo: d_b,
            hi: s_hi,
            pairs,
        };
    }
    let da: Vec<f64> = pa.iter().map(|&p| g.diag_dist(p)).collect();
    let db: Vec<f64> = pb.iter().map(|&p| g.diag_dist(p)).collect();
    let mut matcher = Matcher::new(pa, pb, da, db, Some(g));
    if matcher.run(d_b) {
        return LqBounds {
            lo: d_b,
            hi: d_b,
            pairs: matcher.pairs(&matcher.mate_l),
        };
    }
    let (mut lo, mut hi) = (d_b, s_hi);
    // Both positive: the order of their bit patterns is their order.
    while !close_enough(lo, hi) {
        let mid = f64::from_bits(lo.to_bits() + (hi.to_bits() - lo.to_bits()) / 2);
        if mid <= lo || mid >= hi {
            break;
        }
        if matcher.run(mid) {
            hi = mid;
            pairs = matcher.pairs(&matcher.mate_l);
        } else {
            lo = mid;
        }
    }
    LqBounds { lo, hi, pairs }
}

/// Optimal bottleneck matching of two finite diagrams (local indices).
fn bottleneck_finite(pa: &[[f64; 2]], pb: &[[f64; 2]]) -> Vec<MatchPair> {
    let (n, m) = (pa.len(), pb.len());
    if n + m == 0 {
        return Vec::new();
    }
    let da: Vec<f64> = pa.iter().map(|&p| diag_linf(p)).collect();
    let db: Vec<f64> = pb.iter().map(|&p| diag_linf(p)).collect();
    let hi0 = da.iter().chain(db.iter()).fold(0.0f64, |x, &y| x.max(y));
    let mut matcher = Matcher::new(pa, pb, da, db, None);
    let mut hi = hi0;
    let ok = matcher.run(hi);
    debug_assert!(ok, "matching everything to the diagonal is always feasible");
    let mut best = matcher.mate_l.clone();
    if n > 0 && m > 0 {
        // Every point needs a partner within d_B: the diagonal or its nearest neighbour in the
        // other diagram. The largest such distance is a candidate and a lower bound; if it is
        // feasible it is the distance.
        let lb = lower_bound(pa, pb, &matcher.da, &matcher.db);
        let mut lo = f64::NEG_INFINITY;
        if lb < hi {
            if matcher.run(lb) {
                return matcher.pairs(&matcher.mate_l);
            }
            lo = lb;
        }
        let cands = Candidates::new(pa, pb, &matcher.da, &matcher.db);
        let mut rng = SplitMix(0x005E_EDB0_771E_4EC4);
        let limit = 8 * (n + m) as u64 + 64;
        loop {
            let runs = cands.runs(lo, hi);
            let total = runs.total;
            if total == 0 {
                break;
            }
            if total <= limit {
                let mut vals = cands.enumerate(&runs);
                vals.sort_by(f64::total_cmp);
                vals.dedup();
                let (mut l, mut h) = (0usize, vals.len());
                while l < h {
                    let mid = (l + h) / 2;
                    if matcher.run(vals[mid]) {
                        h = mid;
                        hi = vals[mid];
                        best.clone_from(&matcher.mate_l);
                    } else {
                        l = mid + 1;
                    }
                }
                break;
            }
            let mut sample: Vec<f64> = (0..9)
                .map(|_| cands.pick(&runs, rng.below(total)))
                .collect();
            sample.sort_by(f64::total_cmp);
            let pivot = sample[4];
            if matcher.run(pivot) {
                hi = pivot;
                best.clone_from(&matcher.mate_l);
            } else {
                lo = pivot;
            }
        }
    }
    let _ = hi;
    matcher.pairs(&best)
}

/// `max_x min(dist_∞(x, Δ), dist_∞(x, other diagram))` over the points of both (non-empty)
/// diagrams: no matching has all its pairs below it, and it is one of the candidate values
/// (computed with the same expressions). `O(N log N)` with a 2-d tree per diagram.
fn lower_bound(pa: &[[f64; 2]], pb: &[[f64; 2]], da: &[f64], db: &[f64]) -> f64 {
    let lb_box = |c: [f64; 2], lo: [f64; 2], hi: [f64; 2]| {
        let dx = (lo[0] - c[0]).max(c[0] - hi[0]).max(0.0);
        let dy = (lo[1] - c[1]).max(c[1] - hi[1]).max(0.0);
        dx.max(dy)
    };
    let mut best = 0.0f64;
    let mut nn = Vec::new();
    for (from, diag, to) in [(pa, da, pb), (pb, db, pa)] {
        let tree = KdTree::new(to.iter().copied().enumerate().collect());
        for (&x, &dx) in from.iter().zip(diag) {
            if dx <= best {
                continue;
            }
            tree.knn(x, 1, &linf, &lb_box, &mut nn);
            let near = nn.first().map_or(f64::INFINITY, |&(dist, _)| dist);
            best = best.max(dx.min(near));
        }
    }
    best
}

/// Runs of candidate values inside an open interval.
struct Runs {
    /// `(axis, index into sorted A coords, start, end, right_side)`: the B coords
    /// `sorted_b[start..end]` give candidates `y - x` (right side) or `x - y` (left side).
    runs: Vec<(u8, u32, u32, u32, bool)>,
    /// Prefix sums of run lengths.
    prefix: Vec<u64>,
    /// Diagonal candidates in the interval.
    diag: Vec<f64>,
    total: u64,
}

/// The implicit candidate set: sorted coordinates of both diagrams and the diagonal distances.
struct Candidates {
    a: [Vec<f64>; 2],
    b: [Vec<f64>; 2],
    diag: Vec<f64>,
}

impl Candidates {
    fn new(pa: &[[f64; 2]], pb: &[[f64; 2]], da: &[f64], db: &[f64]) -> Candidates {
        let sorted = |p: &[[f64; 2]], k: usize| {
            let mut v: Vec<f64> = p.iter().map(|x| x[k]).collect();
            v.sort_by(f64::total_cmp);
            v
        };
        Candidates {
            a: [sorted(pa, 0), sorted(pa, 1)],
            b: [sorted(pb, 0), sorted(pb, 1)],
            diag: da.iter().chain(db.iter()).copied().collect(),
        }
    }

    /// All candidates `c` with `lo < c < hi`, as runs.
    fn runs(&self, lo: f64, hi: f64) -> Runs {
        let mut runs = Vec::new();
        let mut prefix = Vec::new();
        let mut total = 0u64;
        for axis in 0..2 {
            let ys = &self.b[axis];
            for (i, &x) in self.a[axis].iter().enumerate() {
                let s = ys.partition_point(|&y| y < x);
                // Right side: y >= x, value y - x non-decreasing.
                let right = &ys[s..];
                let r0 = s + right.partition_point(|&y| y - x <= lo);
                let r1 = s + right.partition_point(|&y| y - x < hi);
                if r1 > r0 {
                    runs.push((axis as u8, i as u32, r0 as u32, r1 as u32, true));
                    total += (r1 - r0) as u64;
                    prefix.push(total);
                }
                // Left side: y < x, value x - y non-increasing.
                let left = &ys[..s];
                let l0 = left.partition_point(|&y| x - y >= hi);
                let l1 = left.partition_point(|&y| x - y > lo);
                if l1 > l0 {
                    runs.push((axis as u8, i as u32, l0 as u32, l1 as u32, false));
                    total += (l1 - l0) as u64;
                    prefix.push(total);
                }
            }
        }
        let diag: Vec<f64> = self
            .diag
            .iter()
            .copied()
            .filter(|&c| c > lo && c < hi)
            .collect();
        total += diag.len() as u64;
        Runs {
            runs,
            prefix,
            diag,
            total,
        }
    }

    fn value(&self, run: &(u8, u32, u32, u32, bool), t: usize) -> f64 {
        let axis = run.0 as usize;
        let x = self.a[axis][run.1 as usize];
        let y = self.b[axis][t];
        if run.4 {
            y - x
        } else {
            x - y
        }
    }

    /// The `k`-th candidate (`k < total`) in run order.
    fn pick(&self, runs: &Runs, k: u64) -> f64 {
        let pair_total = runs.prefix.last().copied().unwrap_or(0);
        if k >= pair_total {
            return runs.diag[(k - pair_total) as usize];
        }
        let r = runs.prefix.partition_point(|&p| p <= k);
        let before = if r == 0 { 0 } else { runs.prefix[r - 1] };
        let run = &runs.runs[r];
        self.value(run, run.2 as usize + (k - before) as usize)
    }

    fn enumerate(&self, runs: &Runs) -> Vec<f64> {
        let mut out = Vec::with_capacity(runs.total as usize);
        for run in &runs.runs {
            for t in run.2..run.3 {
                out.push(self.value(run, t as usize));
            }
        }
        out.extend_from_slice(&runs.diag);
        out
    }
}

/// Hopcroft-Karp on the diagonal-augmented graph. Left `0..n` = A, `n..n+m` = B' (diagonal copies of
/// B); right `0..m` = B, `m..m+n` = A'.
struct Matcher<'a> {
    pa: &'a [[f64; 2]],
    pb: &'a [[f64; 2]],
    da: Vec<f64>,
    db: Vec<f64>,
    n: usize,
    m: usize,
    mate_l: Vec<usize>,
    mate_r: Vec<usize>,
    tree: KdTree,
    pos_global: Vec<usize>,
    pos_layer: Vec<usize>,
    layer_l: Vec<u32>,
    layer_r: Vec<u32>,
    dead_r: Vec<bool>,
    /// `None`: L-infinity pairs (the bottleneck); `Some(g)`: pairs within `L_q` distance
    /// `g.dist` (with `da`, `db` the `L_q` distances to the diagonal).
    metric: Option<Ground>,
}

impl<'a> Matcher<'a> {
    fn new(
        pa: &'a [[f64; 2]],
        pb: &'a [[f64; 2]],
        da: Vec<f64>,
        db: Vec<f64>,
        metric: Option<Ground>,
    ) -> Matcher<'a> {
        let (n, m) = (pa.len(), pb.len());
        let tree = KdTree::new(pb.iter().copied().enumerate().collect());
        let mut pos_global = vec![0; m];
        for (p, &j) in tree.ids.iter().enumerate() {
            pos_global[j] = p;
        }
        Matcher {
            pa,
            pb,
            da,
            db,
            n,
            m,
            mate_l: vec![NONE; n + m],
            mate_r: vec![NONE; n + m],
            tree,
            pos_global,
            pos_layer: vec![0; m],
            layer_l: vec![INF; n + m],
            layer_r: vec![INF; n + m],
            dead_r: vec![false; n + m],
            metric,
        }
    }

    /// The pairs of a perfect matching `mates` (left to right, as `mate_l`), with their costs in
    /// the matcher's metric; pairs of two diagonal copies are dropped.
    fn pairs(&self, mates: &[usize]) -> Vec<MatchPair> {
        let (n, m) = (self.n, self.m);
        let mut out = Vec::with_capacity(n + m);
        for (l, &r) in mates.iter().enumerate() {
            if l < n {
                if r < m {
                    let (x, y) = (self.pa[l], self.pb[r]);
                    out.push(MatchPair {
                        a: Some(l),
                        b: Some(r),
                        cost: self.metric.map_or_else(|| linf(x, y), |g| g.dist(x, y)),
                    });
                } else {
                    out.push(MatchPair {
                        a: Some(l),
                        b: None,
                        cost: self.da[l],
                    });
                }
            } else if r < m {
                out.push(MatchPair {
                    a: None,
                    b: Some(r),
                    cost: self.db[r],
                });
            }
        }
        out
    }

    fn edge(&self, l: usize, r: usize, thr: f64) -> bool {
        let (n, m) = (self.n, self.m);
        match (l < n, r < m) {
            (true, true) => {
                let (x, y) = (self.pa[l], self.pb[r]);
                match self.metric {
                    None => (x[0] - y[0]).abs() <= thr && (x[1] - y[1]).abs() <= thr,
                    Some(g) => g.dist(x, y) <= thr,
                }
            }
            (true, false) => r - m == l && self.da[l] <= thr,
            (false, true) => r == l - n && self.db[r] <= thr,
            (false, false) => true,
        }
    }

    /// Maximum matching at threshold `thr`, warm-started; whether it is perfect.
    fn run(&mut self, thr: f64) -> bool {
        for l in 0..self.n + self.m {
            let r = self.mate_l[l];
            if r != NONE && !self.edge(l, r, thr) {
                self.mate_l[l] = NONE;
                self.mate_r[r] = NONE;
            }
        }
        self.greedy(thr);
        while self.phase(thr) {}
        self.mate_l.iter().all(|&r| r != NONE)
    }

    /// Extend the matching greedily at threshold `thr` (to a maximal one, before the phases): every
    /// free point of `A` takes a free point of `B` within `thr` if there is one, else its own
    /// diagonal copy if it is close enough; every free diagonal copy of `B` takes its point if it
    /// is free and close enough, else any free diagonal copy of `A`. `O(N log N)`.
    fn greedy(&mut self, thr: f64) {
        let (n, m) = (self.n, self.m);
        self.tree.revive_all();
        for j in 0..m {
            if self.mate_r[j] != NONE {
                self.tree.remove(self.pos_global[j]);
            }
        }
        for i in 0..n {
            if self.mate_l[i] != NONE {
                continue;
            }
            let r = match self.metric {
                None => self.tree.find_within_linf(self.pa[i], thr),
                Some(g) => {
                    let c = self.pa[i];
                    self.tree
                        .find_within(c, thr, &|x: [f64; 2]| g.dist(c, x) <= thr)
                }
            };
            let r = match r {
                Some(p) => {
                    self.tree.remove(p);
                    self.tree.ids[p]
                }
                None if self.da[i] <= thr && self.mate_r[m + i] == NONE => m + i,
                None => continue,
            };
            self.mate_l[i] = r;
            self.mate_r[r] = i;
        }
        let free: Vec<usize> = (0..n).filter(|&i| self.mate_r[m + i] == NONE).collect();
        let mut free_diag = free.into_iter();
        for j in 0..m {
            let l = n + j;
            if self.mate_l[l] != NONE {
                continue;
            }
            let r = if self.mate_r[j] == NONE && self.db[j] <= thr {
                j
            } else {
                match free_diag.next() {
                    Some(i) => m + i,
                    None => continue,
                }
            };
            self.mate_l[l] = r;
            self.mate_r[r] = l;
        }
    }

    /// One Hopcroft-Karp phase; whether at least one augmenting path was found.
    fn phase(&mut self, thr: f64) -> bool {
        let (n, m) = (self.n, self.m);
        self.layer_l.fill(INF);
        self.layer_r.fill(INF);
        let mut queue: Vec<usize> = (0..n + m).filter(|&l| self.mate_l[l] == NONE).collect();
        if queue.is_empty() {
            return false;
        }
        let n_roots = queue.len();
        for &l in &queue {
            self.layer_l[l] = 0;
        }
        self.tree.revive_all();
        let mut diag_stack: Vec<usize> = (0..n).rev().collect();
        let mut limit = INF;
        // layers[k] = right vertices at right layer k + 1.
        let mut layers: Vec<Vec<usize>> = Vec::new();
        let mut found_pos = Vec::new();
        let mut buf = Vec::new();
        let mut head = 0;
        while head < queue.len() {
            let l = queue[head];
            head += 1;
            let lay = self.layer_l[l];
            if lay > limit {
                break;
            }
            buf.clear();
            if l < n {
                found_pos.clear();
                let c = self.pa[l];
                match self.metric {
                    None => self.tree.take_within_linf(c, thr, &mut found_pos),
                    Some(g) => {
                        let keep = |x: [f64; 2]| g.dist(c, x) <= thr;
                        self.tree.take_within(c, thr, &keep, &mut found_pos)
                    }
                }
                buf.extend(found_pos.iter().map(|&p| self.tree.ids[p]));
                if self.da[l] <= thr && self.layer_r[m + l] == INF {
                    buf.push(m + l);
                }
            } else {
                let j = l - n;
                if self.db[j] <= thr && self.layer_r[j] == INF {
                    self.tree.remove(self.pos_global[j]);
                    buf.push(j);
                }
                while let Some(i) = diag_stack.pop() {
                    if self.layer_r[m + i] == INF {
                        buf.push(m + i);
                    }
                }
            }
            for &r in &buf {
                if self.layer_r[r] != INF {
                    continue;
                }
                self.layer_r[r] = lay + 1;
                let k = lay as usize;
                if layers.len() <= k {
                    layers.resize_with(k + 1, Vec::new);
                }
                layers[k].push(r);
                let lm = self.mate_r[r];
                if lm == NONE {
                    if limit == INF {
                        limit = lay;
                    }
                } else if self.layer_l[lm] == INF {
                    self.layer_l[lm] = lay + 1;
                    queue.push(lm);
                }
            }
        }
        if limit == INF {
            return false;
        }
        // Per-layer structures for the DFS.
        let n_layers = limit as usize + 1;
        layers.truncate(n_layers);
        let mut trees: Vec<KdTree> = Vec::with_capacity(n_layers);
        let mut diag_lists: Vec<Vec<usize>> = Vec::with_capacity(n_layers);
        for layer in &layers {
            let items: Vec<(usize, [f64; 2])> = layer
                .iter()
                .filter(|&&r| r < m)
                .map(|&j| (j, self.pb[j]))
                .collect();
            let t = KdTree::new(items);
            for (p, &j) in t.ids.iter().enumerate() {
                self.pos_layer[j] = p;
            }
            trees.push(t);
            diag_lists.push(layer.iter().copied().filter(|&r| r >= m).collect());
        }
        let mut cursors = vec![0usize; n_layers];
        self.dead_r.fill(false);
        let mut found = false;
        let mut path_l: Vec<usize> = Vec::new();
        let mut path_r: Vec<usize> = Vec::new();
        for &root in &queue[..n_roots] {
            path_l.clear();
            path_r.clear();
            path_l.push(root);
            while let Some(&l) = path_l.last() {
                let k = self.layer_l[l] as usize;
                let next = if k < n_layers {
                    self.find_next(l, k, thr, &trees[k], &diag_lists[k], &mut cursors[k])
                } else {
                    None
                };
                match next {
                    Some(r) => {
                        self.dead_r[r] = true;
                        if r < m {
                            trees[k].remove(self.pos_layer[r]);
                        }
                        let lm = self.mate_r[r];
                        path_r.push(r);
                        if lm == NONE {
                            for (&pl, &pr) in path_l.iter().zip(path_r.iter()) {
                                self.mate_l[pl] = pr;
                                self.mate_r[pr] = pl;
                            }
                            found = true;
                            break;
                        }
                        path_l.push(lm);
                    }
                    None => {
                        path_l.pop();
                        path_r.pop();
                    }
                }
            }
        }
        found
    }

    /// An alive right vertex of right layer `k + 1` adjacent to left vertex `l`.
    fn find_next(
        &self,
        l: usize,
        k: usize,
        thr: f64,
        tree: &KdTree,
        diag_list: &[usize],
        cursor: &mut usize,
    ) -> Option<usize> {
        let (n, m) = (self.n, self.m);
        let want = k as u32 + 1;
        if l < n {
            let c = self.pa[l];
            let found = match self.metric {
                None => tree.find_within_linf(c, thr),
                Some(g) => tree.find_within(c, thr, &|x: [f64; 2]| g.dist(c, x) <= thr),
            };
            if let Some(p) = found {
                return Some(tree.ids[p]);
            }
            let r = m + l;
            if self.layer_r[r] == want && !self.dead_r[r] && self.da[l] <= thr {
                return Some(r);
            }
            None
        } else {
            let j = l - n;
            if self.layer_r[j] == want && !self.dead_r[j] && self.db[j] <= thr {
                return Some(j);
            }
            while *cursor < diag_list.len() && self.dead_r[diag_list[*cursor]] {
                *cursor += 1;
            }
            diag_list.get(*cursor).copied()
        }
    }
}
