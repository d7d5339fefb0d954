//! The fast bottleneck and Wasserstein distances held to the brute-force references, plus matching
//! validity and metric properties, on random small diagrams (ties, diagonal points, empty diagrams,
//! both orientations, infinite points), and a medium-size check against the dense Hungarian.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_persistence::distance::reference::{
    bottleneck_brute, wasserstein_cost_dense, wasserstein_cost_exhaustive,
};
use tofu_persistence::distance::{bottleneck, wasserstein, MatchPair};
use tofu_persistence::PersistenceError;

/// A point on a coarse grid (many ties), either orientation, sometimes on the diagonal, sometimes
/// with an infinite death.
fn point() -> impl Strategy<Value = [f64; 2]> {
    (0i32..7, 0i32..7, 0u8..10).prop_map(|(x, y, kind)| {
        let (x, y) = (x as f64 * 0.5, y as f64 * 0.5);
        match kind {
            0 => [x, x],
            1 => [x, f64::INFINITY],
            2 => [x, f64::NEG_INFINITY],
            _ => [x, y],
        }
    })
}

/// A point with continuous coordinates (generic position), either orientation.
fn generic_point() -> impl Strategy<Value = [f64; 2]> {
    (-5.0f64..5.0, -5.0f64..5.0).prop_map(|(x, y)| [x, y])
}

fn diagram(max: usize) -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop::collection::vec(point(), 0..=max)
}

fn finite_diagram(max: usize) -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop::collection::vec(
        prop_oneof![
            point().prop_filter("finite", |p| p[1].is_finite()),
            generic_point()
        ],
        0..=max,
    )
}

fn close(x: f64, y: f64, rel: f64) -> bool {
    if x.is_infinite() || y.is_infinite() {
        return x == y;
    }
    (x - y).abs() <= rel * (1.0 + x.abs().max(y.abs()))
}

fn linf(a: [f64; 2], b: [f64; 2]) -> f64 {
    let d = |x: f64, y: f64| if x == y { 0.0 } else { (x - y).abs() };
    d(a[0], b[0]).max(d(a[1], b[1]))
}

fn lq(a: [f64; 2], b: [f64; 2], q: f64) -> f64 {
    let d = |x: f64, y: f64| if x == y { 0.0 } else { (x - y).abs() };
    let (dx, dy) = (d(a[0], b[0]), d(a[1], b[1]));
    if q == f64::INFINITY {
        dx.max(dy)
    } else {
        (dx.powf(q) + dy.powf(q)).powf(1.0 / q)
    }
}

fn diag_q(p: [f64; 2], q: f64) -> f64 {
    let h = 0.5 * (p[0] - p[1]).abs();
    if q == f64::INFINITY {
        h
    } else {
        h * 2f64.powf(1.0 / q)
    }
}

/// The stated cost of every pair is its ground distance (`q = ∞` for the bottleneck).
fn pair_costs_ok(pairs: &[MatchPair], a: &[[f64; 2]], b: &[[f64; 2]], q: f64) -> bool {
    pairs.iter().all(|p| {
        let want = match (p.a, p.b) {
            (Some(i), Some(j)) => lq(a[i], b[j], q),
            (Some(i), None) => diag_q(a[i], q),
            (None, Some(j)) => diag_q(b[j], q),
            (None, None) => return false,
        };
        close(p.cost, want, 1e-12) || (want.is_infinite() && p.cost.is_infinite())
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn bottleneck_equals_brute_force(a in diagram(5), b in diagram(5)) {
        let fast = bottleneck(&a, &b).unwrap();
        let slow = bottleneck_brute(&a, &b).unwrap();
        prop_assert_eq!(fast.distance, slow);
        prop_assert!(fast.matching.is_valid(a.len(), b.len()));
        prop_assert!(pair_costs_ok(&fast.matching.pairs, &a, &b, f64::INFINITY));
        let max = fast.matching.pairs.iter().fold(0.0f64, |m, p| m.max(p.cost));
        prop_assert_eq!(max, fast.distance);
        match fast.critical {
            Some(c) => prop_assert_eq!(c.cost, fast.distance),
            None => prop_assert!(a.is_empty() && b.is_empty()),
        }
        let _ = linf;
    }

    #[test]
    fn bottleneck_generic_equals_brute_force(a in finite_diagram(6), b in finite_diagram(6)) {
        let fast = bottleneck(&a, &b).unwrap();
        prop_assert_eq!(fast.distance, bottleneck_brute(&a, &b).unwrap());
        prop_assert!(fast.matching.is_valid(a.len(), b.len()));
    }

    #[test]
    fn wasserstein_equals_exhaustive(
        a in diagram(4),
        b in diagram(4),
        order in prop::sample::select(vec![1.0, 2.0, 3.5]),
        q in prop::sample::select(vec![1.0, 2.0, 3.0, f64::INFINITY]),
    ) {
        let fast = wasserstein(&a, &b, order, q).unwrap();
        let slow = wasserstein_cost_exhaustive(&a, &b, order, q).unwrap();
        prop_assert!(close(fast.cost, slow, 1e-9), "fast {} slow {}", fast.cost, slow);
        prop_assert!(close(fast.distance, fast.cost.powf(1.0 / order), 1e-12));
        prop_assert!(fast.matching.is_valid(a.len(), b.len()));
        prop_assert!(pair_costs_ok(&fast.matching.pairs, &a, &b, q));
        let sum: f64 = fast.matching.pairs.iter().map(|p| p.cost.powf(order)).sum();
        prop_assert!(close(sum, fast.cost, 1e-9), "sum {} cost {}", sum, fast.cost);
    }

    #[test]
    fn wasserstein_generic_equals_exhaustive(a in finite_diagram(4), b in finite_diagram(4)) {
        let fast = wasserstein(&a, &b, 2.0, 2.0).unwrap();
        let slow = wasserstein_cost_exhaustive(&a, &b, 2.0, 2.0).unwrap();
        prop_assert!(close(fast.cost, slow, 1e-9), "fast {} slow {}", fast.cost, slow);
    }

    #[test]
    fn wasserstein_equals_dense_hungarian(a in finite_diagram(12), b in finite_diagram(12)) {
        let fast = wasserstein(&a, &b, 2.0, 2.0).unwrap();
        let slow = wasserstein_cost_dense(&a, &b, 2.0, 2.0).unwrap();
        prop_assert!(close(fast.cost, slow, 1e-9), "fast {} slow {}", fast.cost, slow);
        prop_assert!(fast.matching.is_valid(a.len(), b.len()));
    }

    #[test]
    fn metric_properties(a in diagram(6), b in diagram(6), c in diagram(6)) {
        let ab = bottleneck(&a, &b).unwrap().distance;
        prop_assert_eq!(ab, bottleneck(&b, &a).unwrap().distance);
        prop_assert_eq!(bottleneck(&a, &a).unwrap().distance, 0.0);
        let bc = bottleneck(&b, &c).unwrap().distance;
        let ac = bottleneck(&a, &c).unwrap().distance;
        prop_assert!(ac <= ab + bc + 1e-12);
        for (order, q) in [(1.0, 2.0), (2.0, 2.0), (2.0, f64::INFINITY)] {
            let w = |x: &[[f64; 2]], y: &[[f64; 2]]| wasserstein(x, y, order, q).unwrap().distance;
            let (wab, wbc, wac) = (w(&a, &b), w(&b, &c), w(&a, &c));
            prop_assert!(close(wab, w(&b, &a), 1e-12));
            prop_assert_eq!(w(&a, &a), 0.0);
            prop_assert!(wac <= wab + wbc + 1e-9 * (1.0 + wac));
        }
    }
}

/// Points mostly near the diagonal with a few persistent ones, like the diagram of a noisy function.
fn noisy_diagram(rng: &mut ChaCha8Rng, n: usize, flip: bool, grid: bool) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let b: f64 = rng.random_range(0.0..10.0);
            let pers: f64 = if k % 10 == 0 {
                rng.random_range(0.0..5.0)
            } else {
                rng.random_range(0.0..0.3f64).powi(2)
            };
            let (mut b, mut d) = (b, b - pers);
            if grid {
                b = (b * 4.0).round() / 4.0;
                d = (d * 4.0).round() / 4.0;
            }
            if flip {
                [d, b]
            } else {
                [b, d]
            }
        })
        .collect()
}

#[test]
fn medium_wasserstein_matches_dense_hungarian() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for (case, (n, m, grid)) in [(230, 250, false), (260, 240, true), (300, 200, false)]
        .into_iter()
        .enumerate()
    {
        let flip = case == 1;
        let a = noisy_diagram(&mut rng, n, flip, grid);
        let b = noisy_diagram(&mut rng, m, flip, grid);
        for (order, q) in [(2.0, 2.0), (1.0, f64::INFINITY), (1.5, 1.0)] {
            let fast = wasserstein(&a, &b, order, q).unwrap();
            let slow = wasserstein_cost_dense(&a, &b, order, q).unwrap();
            assert!(
                close(fast.cost, slow, 1e-9),
                "case {case} p={order} q={q}: fast {} dense {}",
                fast.cost,
                slow
            );
            assert!(fast.matching.is_valid(n, m));
        }
    }
    // Uniform points far from the diagonal: the candidate graph is dense in E+.
    let a: Vec<[f64; 2]> = (0..220)
        .map(|_| [rng.random_range(0.0..10.0), rng.random_range(0.0..10.0)])
        .collect();
    let b: Vec<[f64; 2]> = (0..210)
        .map(|_| [rng.random_range(0.0..10.0), rng.random_range(0.0..10.0)])
        .collect();
    let fast = wasserstein(&a, &b, 2.0, 2.0).unwrap();
    let slow = wasserstein_cost_dense(&a, &b, 2.0, 2.0).unwrap();
    assert!(
        close(fast.cost, slow, 1e-9),
        "uniform: fast {} dense {}",
        fast.cost,
        slow
    );
}

#[test]
fn medium_bottleneck_is_consistent() {
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    for grid in [false, true] {
        let a = noisy_diagram(&mut rng, 400, false, grid);
        let b = noisy_diagram(&mut rng, 350, false, grid);
        let r = bottleneck(&a, &b).unwrap();
        assert!(r.matching.is_valid(a.len(), b.len()));
        let max = r.matching.pairs.iter().fold(0.0f64, |m, p| m.max(p.cost));
        assert_eq!(max, r.distance);
        assert_eq!(r.distance, bottleneck(&b, &a).unwrap().distance);
        // Stability: moving every point by at most eps moves the distance by at most eps.
        let eps = 1e-3;
        let a2: Vec<[f64; 2]> = a.iter().map(|p| [p[0] + eps, p[1] - eps]).collect();
        let r2 = bottleneck(&a2, &b).unwrap();
        assert!((r2.distance - r.distance).abs() <= eps + 1e-12);
        assert!(bottleneck(&a, &a2).unwrap().distance <= eps + 1e-12);
    }
}

#[test]
fn hand_computed_values() {
    let a = [[0.0, 2.0]];
    let b = [[0.0, 3.0]];
    assert_eq!(bottleneck(&a, &[]).unwrap().distance, 1.0);
    assert_eq!(bottleneck(&a, &b).unwrap().distance, 1.0);
    let w = wasserstein(&a, &[], 2.0, 2.0).unwrap();
    assert!(close(w.cost, 2.0, 1e-15));
    let w = wasserstein(&a, &b, 2.0, 2.0).unwrap();
    assert!(close(w.cost, 1.0, 1e-15));
    let e = bottleneck(&[], &[]).unwrap();
    assert_eq!(e.distance, 0.0);
    assert!(e.critical.is_none() && e.matching.pairs.is_empty());
    // Infinite points: matched by birth; different counts give +inf.
    let x = [[1.0, f64::INFINITY], [5.0, f64::INFINITY], [0.0, 0.5]];
    let y = [[4.0, f64::INFINITY], [1.5, f64::INFINITY]];
    assert_eq!(bottleneck(&x, &y).unwrap().distance, 1.0);
    assert!(close(
        wasserstein(&x, &y, 1.0, 2.0).unwrap().cost,
        0.5 + 1.0 + 0.25 * 2f64.sqrt(),
        1e-12
    ));
    let z = [[4.0, f64::NEG_INFINITY], [1.5, f64::INFINITY]];
    let r = bottleneck(&x, &z).unwrap();
    assert_eq!(r.distance, f64::INFINITY);
    assert!(r.matching.is_valid(3, 2));
    assert_eq!(
        wasserstein(&x, &z, 2.0, 2.0).unwrap().distance,
        f64::INFINITY
    );
}

#[test]
fn invalid_input_is_an_error() {
    let ok = [[0.0, 1.0]];
    for bad in [
        [f64::NAN, 1.0],
        [0.0, f64::NAN],
        [f64::INFINITY, 1.0],
        [f64::NEG_INFINITY, 0.0],
    ] {
        assert!(matches!(
            bottleneck(&ok, &[[0.0, 1.0], bad]),
            Err(PersistenceError::InvalidPoint { index: 1, .. })
        ));
        assert!(matches!(
            wasserstein(&[bad], &ok, 2.0, 2.0),
            Err(PersistenceError::InvalidPoint { index: 0, .. })
        ));
    }
    for (p, q) in [
        (0.5, 2.0),
        (f64::NAN, 2.0),
        (f64::INFINITY, 2.0),
        (2.0, 0.5),
        (2.0, f64::NAN),
    ] {
        assert!(matches!(
            wasserstein(&ok, &ok, p, q),
            Err(PersistenceError::InvalidArgument(_))
        ));
    }
}
