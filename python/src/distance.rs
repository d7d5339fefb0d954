//! Distances between persistence diagrams with gudhi's values and conventions:
//! `bottleneck_distance`, `wasserstein_distance`.
//!
//! # Points with infinite coordinates
//! gudhi assumes `birth <= death` and sorts the points with an infinite coordinate into kinds that
//! are matched only among themselves: `(-inf, y)` by the 1-d optimal matching of their `y`,
//! `(x, +inf)` by that of their `x`, `(-inf, +inf)` at cost 0; `(-inf, -inf)` and `(+inf, +inf)`
//! lie on the diagonal (matched to it at cost 0). A kind with different counts in the two diagrams
//! makes the distance infinite. The same here, with the mirror kinds of super-level diagrams
//! (`birth >= death`, tofu's default orientation) treated alike: `(x, -inf)` (tofu's
//! `essential="inf"` points), `(+inf, y)` and `(+inf, -inf)`, which gudhi silently drops.
//!
//! The kinds with a finite birth (finite points and infinite deaths) go to
//! [`tofu_persistence::distance`], which matches infinite deaths per sign exactly so; the kinds
//! with an infinite birth are matched here (the library refuses an infinite birth).

use crate::convert::{f64_array, lib_err, rows_to_array, shape_str, value_error};
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use tofu_persistence::distance::{bottleneck, wasserstein, MatchPair};
use tofu_persistence::PersistenceError;

/// A diagram split by kind (module doc), with the original index of every point.
#[derive(Debug, Default, PartialEq)]
pub struct Split {
    /// Points with a finite birth (finite, or death `±inf`): the library's input.
    pub lib: Vec<[f64; 2]>,
    /// Original index of each point of `lib`.
    pub lib_index: Vec<usize>,
    /// `(-inf, y)` points as `(y, index)`.
    pub neg_birth: Vec<(f64, usize)>,
    /// `(+inf, y)` points as `(y, index)`.
    pub pos_birth: Vec<(f64, usize)>,
    /// `(-inf, +inf)` points.
    pub neg_pos: Vec<usize>,
    /// `(+inf, -inf)` points.
    pub pos_neg: Vec<usize>,
    /// `(-inf, -inf)` and `(+inf, +inf)` points (on the diagonal).
    pub diagonal: Vec<usize>,
}

/// Split the points `[birth, death]` of a diagram by kind; `keep_essential = false` drops every
/// point with an infinite coordinate (gudhi's `keep_essential_parts=False`).
///
/// # Errors
/// The library's [`PersistenceError::InvalidPoint`] message, prefixed by `name`, for a NaN.
pub fn split(points: &[[f64; 2]], name: &str, keep_essential: bool) -> Result<Split, String> {
    let mut s = Split::default();
    for (i, &[b, d]) in points.iter().enumerate() {
        if b.is_nan() || d.is_nan() {
            let e = PersistenceError::InvalidPoint {
                index: i,
                birth: b,
                death: d,
            };
            return Err(format!("{name}: {e}"));
        }
        let finite = b.is_finite() && d.is_finite();
        if !finite && !keep_essential {
            continue;
        }
        if b.is_finite() {
            s.lib.push([b, d]);
            s.lib_index.push(i);
        } else if d.is_finite() {
            if b < 0.0 {
                s.neg_birth.push((d, i));
            } else {
                s.pos_birth.push((d, i));
            }
        } else if (b < 0.0) != (d < 0.0) {
            if b < 0.0 {
                s.neg_pos.push(i);
            } else {
                s.pos_neg.push(i);
            }
        } else {
            s.diagonal.push(i);
        }
    }
    Ok(s)
}

/// The parts of two split diagrams the library does not see, matched: the pairs (costs are
/// `|y - y'|` or 0, diagonal points to `None`), or `None` when a kind's counts differ (infinite
/// distance).
pub fn match_infinite_births(a: &Split, b: &Split) -> Option<Vec<MatchPair>> {
    let mut pairs = Vec::new();
    for (pa, pb) in [(&a.neg_birth, &b.neg_birth), (&a.pos_birth, &b.pos_birth)] {
        if pa.len() != pb.len() {
            return None;
        }
        let sorted = |v: &Vec<(f64, usize)>| {
            let mut v = v.clone();
            v.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            v
        };
        for (x, y) in sorted(pa).into_iter().zip(sorted(pb)) {
            pairs.push(MatchPair {
                a: Some(x.1),
                b: Some(y.1),
                cost: (x.0 - y.0).abs(),
            });
        }
    }
    for (pa, pb) in [(&a.neg_pos, &b.neg_pos), (&a.pos_neg, &b.pos_neg)] {
        if pa.len() != pb.len() {
            return None;
        }
        for (&i, &j) in pa.iter().zip(pb) {
            pairs.push(MatchPair {
                a: Some(i),
                b: Some(j),
                cost: 0.0,
            });
        }
    }
    for &i in &a.diagonal {
        pairs.push(MatchPair {
            a: Some(i),
            b: None,
            cost: 0.0,
        });
    }
    for &j in &b.diagonal {
        pairs.push(MatchPair {
            a: None,
            b: Some(j),
            cost: 0.0,
        });
    }
    Some(pairs)
}

/// The library's pairs with the original indices, and the other pairs, in the library's order:
/// the points of `a` by index, then the unmatched points of `b` by index.
pub fn merge_pairs(
    lib: &[MatchPair],
    a: &Split,
    b: &Split,
    other: Vec<MatchPair>,
) -> Vec<MatchPair> {
    let mut all: Vec<MatchPair> = lib
        .iter()
        .map(|p| MatchPair {
            a: p.a.map(|i| a.lib_index[i]),
            b: p.b.map(|j| b.lib_index[j]),
            cost: p.cost,
        })
        .chain(other)
        .collect();
    all.sort_by_key(|p| (p.a.is_none(), p.a, p.b));
    all
}

/// A diagram argument as `[birth, death]` rows: `(p, 2)`, or an empty `(0,)` array or list.
fn diagram_points(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<[f64; 2]>> {
    let a = f64_array(obj, name)?;
    match a.shape() {
        [_, 2] => Ok(a.as_slice().as_chunks::<2>().0.to_vec()),
        [0] | [0, _] => Ok(Vec::new()),
        s => Err(value_error(format!(
            "{name}: expected a diagram of shape (p, 2), got shape {}",
            shape_str(s)
        ))),
    }
}

/// The matching as gudhi returns it: `(k, 2)` int64 rows `[i, j]`, `-1` for the diagonal.
fn matching_array<'py>(
    py: Python<'py>,
    pairs: &[MatchPair],
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let idx = |i: Option<usize>| i.map_or(-1, |v| v as i64);
    let v = pairs.iter().flat_map(|p| [idx(p.a), idx(p.b)]).collect();
    rows_to_array(py, v, pairs.len(), 2)
}

/// `distance`, or `(distance, matching)` when the matching is asked for (`None` when infinite).
fn result<'py>(
    py: Python<'py>,
    distance: f64,
    pairs: Option<Vec<MatchPair>>,
    matching: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if !matching {
        return Ok(distance.into_pyobject(py)?.into_any());
    }
    let m = match pairs {
        Some(p) if distance.is_finite() => matching_array(py, &p)?.into_any(),
        _ => py.None().into_bound(py),
    };
    Ok(PyTuple::new(py, [distance.into_pyobject(py)?.into_any(), m])?.into_any())
}

/// Bottleneck distance between two persistence diagrams, exact: gudhi's
/// `bottleneck_distance(X, Y, 0)`.
///
/// d_B(X, Y) = min over matchings mu of max_x ||x - mu(x)||_inf, every point may be matched to the
/// diagonal at distance |death - birth| / 2. Points with an infinite coordinate are matched only
/// with points of the same kind ((-inf, y) with (-inf, y') at |y - y'|, (x, +inf) with (x', +inf)
/// at |x - x'|, and their mirror images (x, -inf), (+inf, y) of super-level diagrams); if a kind
/// has different counts in X and Y the distance is inf. Either orientation of the points is
/// measured by its true distance (gudhi drops points below the diagonal; on diagrams above it the
/// values are gudhi's).
///
/// Args:
///     X, Y: diagrams, real arrays of shape (p, 2) of [birth, death] rows (an empty list or array
///         is an empty diagram).
///     e: gudhi's approximation tolerance, accepted for compatibility; the distance returned is
///         exact, which meets every tolerance e >= 0.
///     matching: also return an optimal matching.
///
/// Returns:
///     The distance (float), or (distance, matching) with matching an int64 array of shape
///     (k, 2): rows [i, j] pair X[i] with Y[j], -1 standing for the diagonal; every point of X and
///     of Y appears once (rows ordered by i, then the Y points matched to the diagonal). The
///     matching is None when the distance is infinite.
///
/// Raises:
///     ValueError: a diagram of the wrong shape or dtype, a NaN coordinate, a negative e.
///
/// Exact (a search over the candidate distances with Hopcroft-Karp matchings on a 2-d tree);
/// the GIL is released.
#[pyfunction]
#[pyo3(signature = (X, Y, e = None, matching = false))]
#[allow(non_snake_case)]
pub fn bottleneck_distance<'py>(
    py: Python<'py>,
    X: &Bound<'py, PyAny>,
    Y: &Bound<'py, PyAny>,
    e: Option<f64>,
    matching: bool,
) -> PyResult<Bound<'py, PyAny>> {
    if let Some(e) = e {
        if e.is_nan() || e < 0.0 {
            return Err(value_error(format!("e must be >= 0, got {e}")));
        }
    }
    let (x, y) = (diagram_points(X, "X")?, diagram_points(Y, "Y")?);
    let sx = split(&x, "X", true).map_err(value_error)?;
    let sy = split(&y, "Y", true).map_err(value_error)?;
    let r = py
        .detach(|| bottleneck(&sx.lib, &sy.lib))
        .map_err(lib_err)?;
    let Some(other) = match_infinite_births(&sx, &sy) else {
        return result(py, f64::INFINITY, None, matching);
    };
    let distance = other.iter().map(|p| p.cost).fold(r.distance, f64::max);
    let pairs = merge_pairs(&r.matching.pairs, &sx, &sy, other);
    result(py, distance, Some(pairs), matching)
}

/// p-Wasserstein distance between two persistence diagrams with ground metric L_q: the values and
/// conventions of gudhi's `gudhi.wasserstein.wasserstein_distance` (note its defaults differ:
/// order=1, internal_p=inf there, order=2, internal_p=2 here as in the paper's Eq. 8).
///
/// W_{p,q}(X, Y) = (min over matchings mu of sum_x ||x - mu(x)||_q^p)^(1/p), every point may be
/// matched to its orthogonal projection on the diagonal, at L_q distance
/// |death - birth| / 2 * 2^(1/q). Points with an infinite coordinate are matched only with points
/// of the same kind, at cost |difference of the finite coordinates|^p, as gudhi does for
/// (-inf, y), (x, +inf), (-inf, +inf); (-inf, -inf) and (+inf, +inf) belong to the diagonal; the
/// mirror kinds of super-level diagrams ((x, -inf), (+inf, y), (+inf, -inf)), which gudhi drops,
/// are matched the same way. A kind with different counts makes the distance inf.
///
/// Args:
///     X, Y: diagrams, real arrays of shape (p, 2) of [birth, death] rows (an empty list or array
///         is an empty diagram).
///     order: p, in [1, inf).
///     internal_p: q, in [1, inf] (float("inf") for the L-infinity ground metric).
///     matching: also return an optimal matching.
///     keep_essential_parts: False ignores every point with an infinite coordinate (gudhi's
///         option of the same name).
///
/// Returns:
///     The distance (float), or (distance, matching) with matching an int64 array of shape
///     (k, 2): rows [i, j] pair X[i] with Y[j], -1 standing for the diagonal, as gudhi's (whose
///     indices count only the finite points of a diagram with infinite ones; here they are always
///     indices into X and Y); every point appears once. None when the distance is infinite, as
///     gudhi.
///
/// Raises:
///     ValueError: a diagram of the wrong shape or dtype, a NaN coordinate, order < 1 or not
///         finite, internal_p < 1.
///
/// Exact up to rounding (sparse min-cost assignment with a dual certificate on the full
/// problem); the GIL is released.
#[pyfunction]
#[pyo3(signature = (X, Y, order = 2.0, internal_p = 2.0, matching = false, keep_essential_parts = true))]
#[allow(non_snake_case)]
pub fn wasserstein_distance<'py>(
    py: Python<'py>,
    X: &Bound<'py, PyAny>,
    Y: &Bound<'py, PyAny>,
    order: f64,
    internal_p: f64,
    matching: bool,
    keep_essential_parts: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let (x, y) = (diagram_points(X, "X")?, diagram_points(Y, "Y")?);
    let sx = split(&x, "X", keep_essential_parts).map_err(value_error)?;
    let sy = split(&y, "Y", keep_essential_parts).map_err(value_error)?;
    let r = py
        .detach(|| wasserstein(&sx.lib, &sy.lib, order, internal_p))
        .map_err(lib_err)?;
    let Some(other) = match_infinite_births(&sx, &sy) else {
        return result(py, f64::INFINITY, None, matching);
    };
    let distance = if other.iter().all(|p| p.cost == 0.0) {
        r.distance
    } else {
        let cost = r.cost + other.iter().map(|p| p.cost.powf(order)).sum::<f64>();
        cost.powf(1.0 / order)
    };
    let pairs = merge_pairs(&r.matching.pairs, &sx, &sy, other);
    result(py, distance, Some(pairs), matching)
}

#[cfg(test)]
mod tests {
    use super::*;

    const INF: f64 = f64::INFINITY;

    #[test]
    fn split_sorts_points_by_kind() {
        let pts = [
            [0.0, 1.0],
            [2.0, INF],
            [-INF, 3.0],
            [INF, 4.0],
            [-INF, INF],
            [INF, -INF],
            [-INF, -INF],
            [INF, INF],
            [5.0, -INF],
        ];
        let s = split(&pts, "X", true).unwrap();
        assert_eq!(s.lib, vec![[0.0, 1.0], [2.0, INF], [5.0, -INF]]);
        assert_eq!(s.lib_index, vec![0, 1, 8]);
        assert_eq!(s.neg_birth, vec![(3.0, 2)]);
        assert_eq!(s.pos_birth, vec![(4.0, 3)]);
        assert_eq!(s.neg_pos, vec![4]);
        assert_eq!(s.pos_neg, vec![5]);
        assert_eq!(s.diagonal, vec![6, 7]);
        let finite_only = split(&pts, "X", false).unwrap();
        assert_eq!(finite_only.lib_index, vec![0]);
        assert!(finite_only.diagonal.is_empty() && finite_only.neg_birth.is_empty());
    }

    #[test]
    fn nan_is_refused_with_the_library_message() {
        let e = split(&[[0.0, 1.0], [f64::NAN, 2.0]], "Y", true).unwrap_err();
        assert_eq!(e, "Y: diagram point 1 is invalid: (NaN, 2)");
    }

    #[test]
    fn infinite_births_match_by_sorted_finite_coordinate() {
        let a = split(&[[-INF, 5.0], [-INF, 1.0], [INF, INF]], "X", true).unwrap();
        let b = split(&[[-INF, 2.0], [-INF, 7.0]], "Y", true).unwrap();
        let pairs = match_infinite_births(&a, &b).unwrap();
        // 1 <-> 2 and 5 <-> 7, the diagonal point to the diagonal.
        assert_eq!(pairs.len(), 3);
        assert_eq!(
            (pairs[0].a, pairs[0].b, pairs[0].cost),
            (Some(1), Some(0), 1.0)
        );
        assert_eq!(
            (pairs[1].a, pairs[1].b, pairs[1].cost),
            (Some(0), Some(1), 2.0)
        );
        assert_eq!((pairs[2].a, pairs[2].b), (Some(2), None));
        let c = split(&[[-INF, 2.0]], "Y", true).unwrap();
        assert!(match_infinite_births(&a, &c).is_none());
        let d = split(&[[-INF, 2.0], [-INF, 7.0], [-INF, INF]], "Y", true).unwrap();
        assert!(match_infinite_births(&a, &d).is_none());
    }

    #[test]
    fn merged_pairs_use_original_indices_in_library_order() {
        let a = split(&[[-INF, 1.0], [0.0, 1.0]], "X", true).unwrap();
        let b = split(&[[0.0, 2.0], [-INF, 3.0]], "Y", true).unwrap();
        let lib = [
            MatchPair {
                a: Some(0),
                b: None,
                cost: 0.5,
            },
            MatchPair {
                a: None,
                b: Some(0),
                cost: 1.0,
            },
        ];
        let other = match_infinite_births(&a, &b).unwrap();
        let m = merge_pairs(&lib, &a, &b, other);
        let got: Vec<_> = m.iter().map(|p| (p.a, p.b)).collect();
        assert_eq!(
            got,
            vec![(Some(0), Some(1)), (Some(1), None), (None, Some(0))]
        );
    }
}
