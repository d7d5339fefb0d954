//! Exact bottleneck and p-Wasserstein distances between persistence diagrams, with their matchings.
//!
//! A diagram is a slice of points `[birth, death]`, in either orientation (`birth > death` for
//! super-level diagrams, `birth < death` for sub-level ones): the ground metrics are symmetric, so
//! both work. Two diagrams `A` (n points) and `B` (m points) are compared through bijections of the
//! *diagonal-augmented* diagrams `A ∪ proj(B)` and `B ∪ proj(A)`, in which every point may be matched
//! to the diagonal Δ (the paper's Eq. 2-3):
//!
//! * [`bottleneck()`] — `d_B(A, B) = min_μ max_x ||x - μ(x)||_∞`, point-to-diagonal distance
//!   `|b - d| / 2`; equal to gudhi's `bottleneck_distance(A, B, 0)` (its exact mode).
//! * [`wasserstein()`] — `W_{p,q}(A, B) = (min_μ Σ_x ||x - μ(x)||_q^p)^{1/p}` with ground metric `L_q`
//!   (`q = internal_p ∈ [1, ∞]`), point-to-diagonal distance `|b - d| / 2 · 2^{1/q}` (the `L_q`
//!   distance to the orthogonal projection `((b+d)/2, (b+d)/2)`, see [`diagonal_projection`]); equal
//!   to gudhi's `wasserstein_distance(A, B, order=p, internal_p=q)`.
//! * [`bottleneck_lq()`] — `W_{∞,q}(A, B) = min_μ max_x ||x - μ(x)||_q`, the bottleneck distance with
//!   ground metric `L_q` (the limit of `W_{p,q}` as `p → ∞`; [`bottleneck()`] for `q = ∞`).
//!
//! ## Infinite points
//! A point with an infinite death (an essential class reported as in
//! [`Essential::Infinite`](crate::Essential::Infinite)) can only be matched to a point with the same
//! infinite death, at ground distance `|birth - birth'|` — gudhi's convention. Those points are matched
//! among themselves, per sign of infinity, by the optimal 1-D matching (sort by birth, pair in order).
//! If the two diagrams have different numbers of points at `+∞` (or at `-∞`), the distance is `+∞`,
//! and the extra points appear in the matching paired with the diagonal at cost `+∞`.
//! A NaN coordinate or an infinite birth is [`PersistenceError::InvalidPoint`] (checked up front by
//! [`validate_diagram`], which callers may run themselves to report the point in their own terms).
//!
//! ## Accepted ranges and scaling
//! * Coordinates: any finite `f64` (deaths also `±∞`). When some finite coordinate exceeds `2^1020`
//!   in magnitude, both diagrams are first scaled by `2^-3` — exact for every normal number — so
//!   that no difference of two coordinates and no `L_q` norm of two differences overflows, and
//!   the results are scaled back by `2^3`. A distance that is finite but beyond `f64::MAX` (e.g.
//!   the `L_1` distance `2e308` of `(-1e308, 1e308)` to the diagonal) is
//!   [`PersistenceError::InvalidArgument`], never `+∞`; `+∞` only means different numbers of
//!   infinite points.
//! * Ground metric: `q` in `[1, ∞]` (NaN refused), computed as `||(x, y)||_q = M (1 + (m/M)^q)^{1/q}`
//!   with `M = max(|x|, |y|)`, `m = min(|x|, |y|)`, which neither overflows nor underflows for any
//!   `q`, is continuous in `q` up to `q = ∞` and is never below `M` in floating point.
//! * Order: `p` in `[1, ∞)` for [`wasserstein()`] (NaN refused); `p = ∞` is the `L_q` bottleneck
//!   distance [`bottleneck_lq()`], the limit of `W_{p,q}` as `p → ∞`, and [`bottleneck()`] for
//!   `q = ∞`. No power `d^p` is ever formed in the input's scale: the assignment runs on costs
//!   `(d / s)^p` at a scale `s` chosen so that no cost overflows and the largest cost compared is
//!   at most `2^21` (first solve) or `2^12 N` (second solve) times the optimum (see
//!   [`wasserstein`](mod@wasserstein)), and the distance is then evaluated on the
//!   optimal matching as `(Σ d_k^p)^{1/p} = M (Σ (d_k / M)^p)^{1/p}`, `M = max d_k`, every term at
//!   most 1 and the sum between 1 and the number of pairs. So `W_{p,q}` is correct for every
//!   `p` and `q`, non-increasing in both, within a factor `N^{1/p}` (`N` pairs) of the `L_q`
//!   bottleneck distance and within `2^{1/q}` of the L-infinity ground.
//!
//! ## Matchings
//! Every result carries a [`Matching`]: each point of `A` and each point of `B` appears in exactly one
//! [`MatchPair`], either with a point of the other diagram or with the diagonal (`None`); pairs of two
//! diagonal copies are not listed. Pairs are listed with the points of `A` in index order, then the
//! unmatched points of `B` in index order.
//!
//! ## Why hand-written
//! No Rust crate computes matchings between persistence diagrams with the diagonal (general assignment
//! crates such as `pathfinding`'s Kuhn-Munkres are dense `O(N^3)` on the augmented `(n+m)²` matrix and
//! know nothing of the geometry). The algorithms follow the standard references: Efrat, Itai, Katz,
//! *Geometry helps in bottleneck matching and related problems* (Algorithmica 2001) and Kerber,
//! Morozov, Nigmetov, *Geometry helps to compare persistence diagrams* (ALENEX 2016, JEA 2017; its Hera
//! library is what gudhi uses), with a static 2-d tree (`kdtree.rs`) for the range and
//! nearest-neighbour queries. The peers do not cover the large exact cases: gudhi's own exact
//! bottleneck distance lists the candidate distances (quadratic memory: it runs out of memory on
//! two diagrams of 90k points), and Hera's Wasserstein distance is an auction whose result is
//! only within a relative error `delta` of the optimum. See [`bottleneck`](mod@bottleneck) and [`wasserstein`](mod@wasserstein)
//! for the algorithms and their guarantees; [`reference`](mod@reference) holds brute-force versions for tests.

pub mod bottleneck;
mod kdtree;
pub mod reference;
pub mod wasserstein;

pub use bottleneck::{bottleneck, bottleneck_lq};
pub use wasserstein::wasserstein;

use crate::PersistenceError;

/// One pair of a matching between diagrams `a` and `b`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MatchPair {
    /// Index of the point of `a`, or `None` for the diagonal.
    pub a: Option<usize>,
    /// Index of the point of `b`, or `None` for the diagonal.
    pub b: Option<usize>,
    /// Ground distance of the pair (L-infinity for the bottleneck, `L_q` for Wasserstein; to the
    /// diagonal: the distance to the diagonal). Not raised to the power `p`.
    pub cost: f64,
}

/// A matching of the diagonal-augmented diagrams: every point of `a` and of `b` appears exactly once.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Matching {
    /// The pairs (see the [module docs](self) for their order).
    pub pairs: Vec<MatchPair>,
}

impl Matching {
    /// Whether every index `0..n_a` of `a` and `0..n_b` of `b` appears exactly once, no pair is
    /// diagonal-diagonal and no index is out of range. `O(n_a + n_b + pairs)`.
    pub fn is_valid(&self, n_a: usize, n_b: usize) -> bool {
        let mut seen_a = vec![false; n_a];
        let mut seen_b = vec![false; n_b];
        for p in &self.pairs {
            if p.a.is_none() && p.b.is_none() {
                return false;
            }
            if let Some(i) = p.a {
                if i >= n_a || seen_a[i] {
                    return false;
                }
                seen_a[i] = true;
            }
            if let Some(j) = p.b {
                if j >= n_b || seen_b[j] {
                    return false;
                }
                seen_b[j] = true;
            }
        }
        seen_a.iter().all(|&s| s) && seen_b.iter().all(|&s| s)
    }
}

/// Result of [`bottleneck()`].
#[derive(Debug, Clone, PartialEq)]
pub struct BottleneckResult {
    /// `d_B(a, b)`.
    pub distance: f64,
    /// An optimal matching: every pair has `cost <= distance`.
    pub matching: Matching,
    /// A pair of the matching realising the distance (`cost == distance`); `None` for two empty
    /// diagrams. Among several, the first in matching order.
    pub critical: Option<MatchPair>,
}

/// Result of [`wasserstein()`].
#[derive(Debug, Clone, PartialEq)]
pub struct WassersteinResult {
    /// `W_{p,q}(a, b) = cost^{1/p}`.
    pub distance: f64,
    /// `Σ_pairs cost^p`, the optimal transport cost.
    pub cost: f64,
    /// An optimal matching.
    pub matching: Matching,
}

/// The orthogonal projection `((b+d)/2, (b+d)/2)` of a point onto the diagonal: its nearest
/// diagonal point in every `L_q` metric.
pub fn diagonal_projection(p: [f64; 2]) -> [f64; 2] {
    let m = 0.5 * (p[0] + p[1]);
    [m, m]
}

/// L-infinity distance of a point to the diagonal, `|b - d| / 2`.
#[inline]
pub(crate) fn diag_linf(p: [f64; 2]) -> f64 {
    0.5 * (p[0] - p[1]).abs()
}

/// L-infinity distance between two finite points.
#[inline]
pub(crate) fn linf(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).abs().max((a[1] - b[1]).abs())
}

/// Check that a diagram is one the distances accept: no coordinate is NaN and every birth is
/// finite (deaths may be `±∞`, the essential classes). `O(n)`.
///
/// Every distance of this module runs this check on both diagrams first, so a caller that wants to
/// report a bad point in its own terms (a file and a line) can run it beforehand.
///
/// # Errors
/// [`PersistenceError::InvalidPoint`] for the first offending point, with its index and
/// coordinates.
pub fn validate_diagram(d: &[[f64; 2]]) -> Result<(), PersistenceError> {
    match d.iter().position(|&p| !point_is_valid(p)) {
        None => Ok(()),
        Some(index) => Err(PersistenceError::InvalidPoint {
            index,
            birth: d[index][0],
            death: d[index][1],
        }),
    }
}

#[inline]
fn point_is_valid(p: [f64; 2]) -> bool {
    !(p[0].is_nan() || p[1].is_nan() || p[0].is_infinite())
}

/// A diagram split into its finite points and its points at `+∞` / `-∞` death (indices).
pub(crate) struct Split {
    pub finite: Vec<usize>,
    pub pos_inf: Vec<usize>,
    pub neg_inf: Vec<usize>,
}

/// Validate a diagram and split it. `InvalidPoint` on NaN or infinite birth.
pub(crate) fn split(d: &[[f64; 2]]) -> Result<Split, PersistenceError> {
    validate_diagram(d)?;
    let mut s = Split {
        finite: Vec::with_capacity(d.len()),
        pos_inf: Vec::new(),
        neg_inf: Vec::new(),
    };
    for (index, p) in d.iter().enumerate() {
        if p[1] == f64::INFINITY {
            s.pos_inf.push(index);
        } else if p[1] == f64::NEG_INFINITY {
            s.neg_inf.push(index);
        } else {
            s.finite.push(index);
        }
    }
    Ok(s)
}

/// Coordinates above this magnitude (`2^1020`) make both diagrams be scaled by
/// [`PRESCALE_DOWN`] before any arithmetic.
const PRESCALE_LIMIT: f64 = 1.123_558_209_288_947_4e307;

/// The factor `2^-3` of the prescaling: after it every finite coordinate is below `2^1021`, so
/// every difference of two coordinates and every `L_q` norm of two such differences (at most
/// `2 · 2^1022`) is finite.
const PRESCALE_DOWN: f64 = 0.125;

/// Two diagrams in the working scale of the distances, and the factor that brings a distance
/// computed on them back to the input's scale.
pub(crate) struct Prescaled<'a> {
    pub a: std::borrow::Cow<'a, [[f64; 2]]>,
    pub b: std::borrow::Cow<'a, [[f64; 2]]>,
    /// `1` or `8`: multiply a distance of `a`, `b` by it (exact unless it overflows).
    pub up: f64,
}

/// Scale both (validated) diagrams by `2^-3` if some finite coordinate exceeds `2^1020`, else
/// borrow them. A power of two scales every normal number exactly, so the distances of the scaled
/// diagrams are exactly `2^-3` times those of the inputs (up to the rounding of subnormal
/// coordinates, below `2^-1019`, which cannot matter next to a coordinate above `2^1020` except
/// when they are matched among themselves at a cost below `2^-1019`).
pub(crate) fn prescale<'a>(a: &'a [[f64; 2]], b: &'a [[f64; 2]]) -> Prescaled<'a> {
    use std::borrow::Cow;
    let big = a
        .iter()
        .chain(b.iter())
        .any(|p| p[0].abs() > PRESCALE_LIMIT || (p[1].is_finite() && p[1].abs() > PRESCALE_LIMIT));
    if !big {
        return Prescaled {
            a: Cow::Borrowed(a),
            b: Cow::Borrowed(b),
            up: 1.0,
        };
    }
    let down = |d: &[[f64; 2]]| -> Vec<[f64; 2]> {
        d.iter()
            .map(|p| [p[0] * PRESCALE_DOWN, p[1] * PRESCALE_DOWN])
            .collect()
    };
    Prescaled {
        a: Cow::Owned(down(a)),
        b: Cow::Owned(down(b)),
        up: 1.0 / PRESCALE_DOWN,
    }
}

/// `(Σ x_i^p)^{1/p}` of non-negative values without overflow or underflow, as a product
/// `(M, f)`: with `M = max x_i`, `f = (Σ (x_i / M)^p)^{1/p}`, where every term is at most 1 and
/// the sum is between 1 and the number of values, so `1 <= f <= n^{1/p}`. `p = ∞` gives `f = 1`;
/// `M = +∞` if some value is `+∞`; `(0, 1)` for no value or all zero. `O(n)`.
pub(crate) fn lp_norm(values: &[f64], p: f64) -> (f64, f64) {
    let big = values.iter().fold(0.0f64, |m, &x| m.max(x));
    if big == 0.0 || big == f64::INFINITY || p == f64::INFINITY {
        return (big, 1.0);
    }
    let terms = values.iter().map(|&x| x / big);
    let factor = if p == 1.0 {
        terms.sum()
    } else if p == 2.0 {
        terms.map(|r| r * r).sum::<f64>().sqrt()
    } else {
        terms.map(|r| r.powf(p)).sum::<f64>().powf(1.0 / p)
    };
    (big, factor)
}

/// A number for a message: plain between `1e-4` and `1e15`, else in scientific notation.
pub(crate) fn short(x: f64) -> String {
    if x == 0.0 || (1e-4..1e15).contains(&x.abs()) || !x.is_finite() {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// Bring a distance `big · factor` computed on [`prescale`]d diagrams back to the input's scale:
/// `big · factor · up`. `big = +∞` (different numbers of infinite points) gives `+∞`; a finite
/// distance that overflows is an error (it is a finite number beyond the largest `f64`).
pub(crate) fn unscale(big: f64, factor: f64, up: f64, what: &str) -> Result<f64, PersistenceError> {
    if big == f64::INFINITY {
        return Ok(big);
    }
    let v = big * factor * up;
    if v.is_finite() {
        return Ok(v);
    }
    let log10 = big.log10() + factor.log10() + up.log10();
    let exp = log10.floor();
    Err(PersistenceError::InvalidArgument(format!(
        "the {what} is about {:.3}e{exp}, beyond the largest finite f64 ({:e})",
        10f64.powf(log10 - exp),
        f64::MAX
    )))
}

/// Optimal 1-D matching of the infinite points `ia` of `a` with `ib` of `b` (same sign of infinity):
/// sort both by birth and pair in order, cost `|birth - birth'|`; extra points go to the diagonal at
/// cost `+∞`. Optimal for every order `p >= 1` and for the bottleneck.
pub(crate) fn match_essential(
    a: &[[f64; 2]],
    ia: &[usize],
    b: &[[f64; 2]],
    ib: &[usize],
    out: &mut Vec<MatchPair>,
) {
    let mut sa = ia.to_vec();
    let mut sb = ib.to_vec();
    sa.sort_by(|&x, &y| a[x][0].total_cmp(&a[y][0]).then(x.cmp(&y)));
    sb.sort_by(|&x, &y| b[x][0].total_cmp(&b[y][0]).then(x.cmp(&y)));
    let k = sa.len().min(sb.len());
    for t in 0..k {
        out.push(MatchPair {
            a: Some(sa[t]),
            b: Some(sb[t]),
            cost: (a[sa[t]][0] - b[sb[t]][0]).abs(),
        });
    }
    for &x in &sa[k..] {
        out.push(MatchPair {
            a: Some(x),
            b: None,
            cost: f64::INFINITY,
        });
    }
    for &y in &sb[k..] {
        out.push(MatchPair {
            a: None,
            b: Some(y),
            cost: f64::INFINITY,
        });
    }
}

/// Put pairs in the documented order: pairs with a point of `a` by that index, then the rest by `b`.
pub(crate) fn sort_pairs(pairs: &mut [MatchPair]) {
    pairs.sort_by_key(|p| match (p.a, p.b) {
        (Some(i), _) => (0usize, i),
        (None, Some(j)) => (1, j),
        (None, None) => (2, 0),
    });
}

/// Deterministic SplitMix64 generator for pivot sampling.
pub(crate) struct SplitMix(pub u64);

impl SplitMix {
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `0..n` (`n > 0`), up to a negligible modulo bias.
    pub fn below(&mut self, n: u64) -> u64 {
        self.next_u64() % n
    }
}
