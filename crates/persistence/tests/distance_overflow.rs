//! Diagram distances at the edges of floating point: large orders `p` (where `d^p` overflows or
//! underflows), large ground exponents `q` (where `|x|^q` does), huge and tiny coordinates (near
//! `1e308` and `1e-300`), held to exact hand computations, to the brute-force references (which
//! value every bijection by an overflow-free `(Σ d^p)^{1/p}`), to homogeneity (scaling both
//! diagrams by `c` scales every distance by `c`) and to the monotonicity of `W_{p,q}` in `p` and
//! `q` with its limits `p → ∞` (the `L_q` bottleneck distance) and `q → ∞` (the L-infinity ground).

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_persistence::distance::reference::{
    bottleneck_brute, bottleneck_brute_lq, wasserstein_cost_dense, wasserstein_exhaustive,
};
use tofu_persistence::distance::{
    bottleneck, bottleneck_lq, validate_diagram, wasserstein, MatchPair,
};
use tofu_persistence::PersistenceError;

const SQRT_2: f64 = std::f64::consts::SQRT_2;

/// `|x - y| <= rel · max(|x|, |y|)`, or both equal (infinities, zeros).
fn rel_close(x: f64, y: f64, rel: f64) -> bool {
    x == y || (x - y).abs() <= rel * x.abs().max(y.abs())
}

fn w(a: &[[f64; 2]], b: &[[f64; 2]], p: f64, q: f64) -> f64 {
    wasserstein(a, b, p, q).unwrap().distance
}

fn scale(d: &[[f64; 2]], c: f64) -> Vec<[f64; 2]> {
    d.iter().map(|p| [p[0] * c, p[1] * c]).collect()
}

/// The distance a matching realises: `(Σ cost^p)^{1/p}` of its pair costs, without overflow.
fn realised(pairs: &[MatchPair], p: f64) -> f64 {
    let big = pairs.iter().fold(0.0f64, |m, x| m.max(x.cost));
    if big == 0.0 || p == f64::INFINITY {
        return big;
    }
    let s: f64 = pairs.iter().map(|x| (x.cost / big).powf(p)).sum();
    big * s.powf(1.0 / p)
}

// ---------------------------------------------------------------------------------------------
// Exact hand computations (each of these gave 0, inf or a wrong value before the distances were
// computed in a scale that cannot overflow).
// ---------------------------------------------------------------------------------------------

#[test]
fn one_point_against_the_empty_diagram_at_every_order() {
    // (0, 0.5) is 0.25 from the diagonal in L-infinity, 0.25 sqrt 2 = 0.3536 in L2: the issue's
    // value. W_p of one pair is that distance for every p; 0.3536^1000 underflows to 0.
    let a = [[0.0, 0.5]];
    for p in [1.0, 2.0, 50.0, 200.0, 1000.0, 1e6, 1e300] {
        let r = wasserstein(&a, &[], p, 2.0).unwrap();
        assert!(
            rel_close(r.distance, 0.25 * SQRT_2, 1e-15),
            "p = {p}: {}",
            r.distance
        );
        assert_eq!(r.matching.pairs.len(), 1);
    }
    // A persistent point: (100 sqrt 2 / 2)^200 overflows.
    let a = [[0.0, 100.0]];
    for p in [200.0, 1000.0, 1e6] {
        assert!(
            rel_close(w(&a, &[], p, 2.0), 50.0 * SQRT_2, 1e-15),
            "p = {p}"
        );
    }
}

#[test]
fn two_points_at_large_orders() {
    // Distances 50 sqrt 2 and 100 sqrt 2 to the diagonal: W_p = 100 sqrt 2 (1 + 2^-p)^{1/p}.
    let a = [[0.0, 100.0], [0.0, 200.0]];
    for p in [1.0, 2.0, 50.0, 200.0, 1000.0, 1e6] {
        let want = 100.0 * SQRT_2 * (1.0 + 0.5f64.powf(p)).powf(1.0 / p);
        assert!(rel_close(w(&a, &[], p, 2.0), want, 1e-14), "p = {p}");
    }
    // Two persistent points matched to each other, 0.5 apart on the death axis, and a small
    // point far below them in cost: W_p = (0.5^p + (0.05 sqrt 2)^p)^{1/p}. The diagonal costs of
    // the persistent points (70^p) overflow for p >= 170 and the small term underflows.
    let a = [[0.0, 100.0], [3.0, 3.1]];
    let b = [[0.0, 100.5]];
    for p in [1.0, 2.0, 50.0, 200.0, 1000.0, 1e6] {
        let want = 0.5 * (1.0 + (0.1 * SQRT_2).powf(p)).powf(1.0 / p);
        let r = wasserstein(&a, &b, p, 2.0).unwrap();
        assert!(
            rel_close(r.distance, want, 1e-14),
            "p = {p}: {}",
            r.distance
        );
        assert!(r.matching.pairs.contains(&MatchPair {
            a: Some(0),
            b: Some(0),
            cost: 0.5
        }));
    }
}

#[test]
fn large_ground_exponents() {
    // Offset (10, 10): L_q distance 10 · 2^{1/q}; 10^q overflows from q = 309.
    let a = [[0.0, 100.0]];
    let b = [[10.0, 110.0]];
    for q in [1.0, 2.0, 3.0, 50.0, 500.0, 1e6, 1e300] {
        let want = 10.0 * 2f64.powf(1.0 / q);
        for p in [1.0, 2.0, 1000.0] {
            assert!(rel_close(w(&a, &b, p, q), want, 1e-14), "p = {p}, q = {q}");
        }
        assert!(rel_close(
            bottleneck_lq(&a, &b, q).unwrap().distance,
            want,
            1e-15
        ));
    }
    // Offset (1e-200, 0.5e-200): L_q = 1e-200 (1 + 2^-q)^{1/q}, whose q-th powers underflow.
    let a = [[0.0, 1e-199]];
    let b = [[1e-200, 1e-199 + 0.5e-200]];
    for q in [2.0, 3.0, 7.5] {
        let want = 1e-200 * (1.0 + 0.5f64.powf(q)).powf(1.0 / q);
        assert!(rel_close(w(&a, &b, 1.0, q), want, 1e-14), "q = {q}");
    }
}

#[test]
fn huge_and_tiny_coordinates() {
    // Offset (c, c) between two persistent points at scale c: W_{2,2} = sqrt 2 · c, whose square
    // overflows at c = 1e300 and underflows at c = 1e-300.
    for c in [1e300, 1e150, 1.0, 1e-150, 1e-300] {
        let a = [[0.0, 10.0 * c]];
        let b = [[c, 11.0 * c]];
        let want = SQRT_2 * c;
        assert!(rel_close(w(&a, &b, 2.0, 2.0), want, 1e-14), "c = {c}");
        assert!(rel_close(w(&a, &b, 1.0, 2.0), want, 1e-14), "c = {c}");
        assert!(rel_close(
            w(&a, &b, 3.0, 3.0),
            2f64.powf(1.0 / 3.0) * c,
            1e-14
        ));
        assert!(rel_close(bottleneck(&a, &b).unwrap().distance, c, 1e-15));
        assert!(rel_close(
            bottleneck_lq(&a, &b, 2.0).unwrap().distance,
            want,
            1e-15
        ));
    }
}

#[test]
fn coordinates_near_the_largest_float() {
    // death - birth = 2e308 overflows; half of it is 1e308.
    let a = [[-1e308, 1e308]];
    let r = bottleneck(&a, &[]).unwrap();
    assert_eq!(r.distance, 1e308);
    assert_eq!(r.critical.unwrap().cost, 1e308);
    assert!(rel_close(w(&a, &[], 2.0, f64::INFINITY), 1e308, 1e-15));
    assert!(rel_close(w(&a, &[], 1.0, 2.0), SQRT_2 * 1e308, 1e-15));
    assert!(rel_close(w(&a, &[], 1000.0, 2.0), SQRT_2 * 1e308, 1e-15));
    let r = wasserstein(&a, &[], 2.0, 2.0).unwrap();
    assert!(rel_close(r.distance, SQRT_2 * 1e308, 1e-15));
    assert!(rel_close(r.matching.pairs[0].cost, SQRT_2 * 1e308, 1e-15));
    // Two such points against each other, 1e307 apart on both axes.
    let b = [[-1e308 + 1e307, 1e308 + 1e307]];
    assert!(rel_close(
        bottleneck(&a, &b).unwrap().distance,
        1e307,
        1e-15
    ));
    assert!(rel_close(w(&a, &b, 2.0, 2.0), SQRT_2 * 1e307, 1e-15));
    assert!(rel_close(w(&a, &b, 1e6, 2.0), SQRT_2 * 1e307, 1e-15));
    // The same with a tiny pair next to them: still exact.
    let a2 = [a[0], [0.0, 1e-300]];
    let b2 = [b[0], [0.0, 1.5e-300]];
    assert!(rel_close(
        bottleneck(&a2, &b2).unwrap().distance,
        1e307,
        1e-15
    ));
    // Infinite points whose births are 1.6e308 apart: representable.
    let x = [[-8e307, f64::INFINITY]];
    let y = [[8e307, f64::INFINITY]];
    assert!(rel_close(
        bottleneck(&x, &y).unwrap().distance,
        1.6e308,
        1e-15
    ));
    assert!(rel_close(w(&x, &y, 3.0, 2.0), 1.6e308, 1e-15));
}

#[test]
fn a_distance_beyond_the_largest_float_is_an_error() {
    // The L1 distance of (-1e308, 1e308) to the diagonal is 2e308; so is the bottleneck distance
    // of two infinite points with births -1e308 and 1e308.
    let a = [[-1e308, 1e308]];
    for (p, q) in [(1.0, 1.0), (2.0, 1.0), (1e6, 1.0)] {
        match wasserstein(&a, &[], p, q) {
            Err(PersistenceError::InvalidArgument(m)) => {
                assert!(
                    m.contains("2.000e308") && m.contains("largest finite"),
                    "{m}"
                )
            }
            other => panic!("p = {p}: {other:?}"),
        }
    }
    let x = [[-1e308, f64::INFINITY]];
    let y = [[1e308, f64::INFINITY]];
    match bottleneck(&x, &y) {
        Err(PersistenceError::InvalidArgument(m)) => assert!(m.contains("bottleneck"), "{m}"),
        other => panic!("{other:?}"),
    }
    assert!(bottleneck_lq(&x, &y, 2.0).is_err());
    // Different numbers of infinite points: +inf, not an error.
    assert_eq!(
        bottleneck(&x, &[[0.0, 1.0]]).unwrap().distance,
        f64::INFINITY
    );
    assert_eq!(w(&x, &[], 1e6, 2.0), f64::INFINITY);
}

#[test]
fn orders_and_grounds_are_validated() {
    let a = [[0.0, 1.0]];
    for p in [f64::NAN, 0.5, 0.0, -1.0, f64::INFINITY, f64::NEG_INFINITY] {
        match wasserstein(&a, &a, p, 2.0) {
            Err(PersistenceError::InvalidArgument(m)) => assert!(m.contains("order"), "{m}"),
            other => panic!("p = {p}: {other:?}"),
        }
    }
    for q in [f64::NAN, 0.5, 0.0, -1.0, f64::NEG_INFINITY] {
        match wasserstein(&a, &a, 2.0, q) {
            Err(PersistenceError::InvalidArgument(m)) => assert!(m.contains("internal_p"), "{m}"),
            other => panic!("q = {q}: {other:?}"),
        }
        assert!(matches!(
            bottleneck_lq(&a, &a, q),
            Err(PersistenceError::InvalidArgument(_))
        ));
    }
    assert_eq!(w(&a, &a, 1.0, 1.0), 0.0);
    assert_eq!(w(&a, &a, f64::MAX, f64::INFINITY), 0.0);
}

#[test]
fn validate_diagram_names_the_first_bad_point() {
    assert_eq!(validate_diagram(&[]), Ok(()));
    let ok = [
        [0.0, 1.0],
        [1.0, 0.0],
        [2.0, f64::INFINITY],
        [2.0, f64::NEG_INFINITY],
        [-1e308, 1e308],
    ];
    assert_eq!(validate_diagram(&ok), Ok(()));
    for bad in [
        [f64::NAN, 1.0],
        [0.0, f64::NAN],
        [f64::INFINITY, 1.0],
        [f64::NEG_INFINITY, f64::NEG_INFINITY],
    ] {
        let d = [ok[0], ok[1], bad, [f64::NAN, f64::NAN]];
        match validate_diagram(&d) {
            Err(PersistenceError::InvalidPoint { index, birth, .. }) => {
                assert_eq!(index, 2);
                assert!(birth.is_nan() == bad[0].is_nan());
            }
            other => panic!("{other:?}"),
        }
        let e = bottleneck(&ok, &d).unwrap_err();
        assert!(matches!(e, PersistenceError::InvalidPoint { index: 2, .. }));
    }
}

// ---------------------------------------------------------------------------------------------
// Against the brute-force references, at large orders and grounds and at every scale.
// ---------------------------------------------------------------------------------------------

/// A point on a coarse grid (ties), either orientation, sometimes on the diagonal.
fn grid_point() -> impl Strategy<Value = [f64; 2]> {
    (0i32..7, 0i32..7, 0u8..8).prop_map(|(x, y, kind)| {
        let (x, y) = (x as f64 * 0.5, y as f64 * 0.5);
        if kind == 0 {
            [x, x]
        } else {
            [x, y]
        }
    })
}

/// A point in generic position, either orientation.
fn generic_point() -> impl Strategy<Value = [f64; 2]> {
    (-5.0f64..5.0, -5.0f64..5.0).prop_map(|(x, y)| [x, y])
}

fn point() -> impl Strategy<Value = [f64; 2]> {
    prop_oneof![grid_point(), generic_point()]
}

fn diagram(max: usize) -> impl Strategy<Value = Vec<[f64; 2]>> {
    prop::collection::vec(point(), 0..=max)
}

const ORDERS: [f64; 7] = [1.0, 2.0, 3.5, 50.0, 200.0, 1000.0, 1e6];
const GROUNDS: [f64; 6] = [1.0, 2.0, 3.0, 50.0, 1e6, f64::INFINITY];
const SCALES: [f64; 5] = [1.0, 1e300, 1e-300, 3e150, 7e-151];

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn wasserstein_equals_exhaustive_at_every_order_and_scale(
        a in diagram(4),
        b in diagram(3),
        p in prop::sample::select(ORDERS.to_vec()),
        q in prop::sample::select(GROUNDS.to_vec()),
        c in prop::sample::select(SCALES.to_vec()),
    ) {
        let (a, b) = (scale(&a, c), scale(&b, c));
        let fast = wasserstein(&a, &b, p, q).unwrap();
        let slow = wasserstein_exhaustive(&a, &b, p, q).unwrap();
        prop_assert!(
            rel_close(fast.distance, slow, 1e-10),
            "p {} q {} c {}: fast {} exhaustive {}", p, q, c, fast.distance, slow
        );
        prop_assert!(fast.matching.is_valid(a.len(), b.len()));
        prop_assert!(rel_close(realised(&fast.matching.pairs, p), fast.distance, 1e-12));
    }

    #[test]
    fn lq_bottleneck_equals_brute_force(
        a in diagram(4),
        b in diagram(4),
        q in prop::sample::select(GROUNDS.to_vec()),
        c in prop::sample::select(SCALES.to_vec()),
    ) {
        let (a, b) = (scale(&a, c), scale(&b, c));
        let fast = bottleneck_lq(&a, &b, q).unwrap();
        let slow = bottleneck_brute_lq(&a, &b, q).unwrap();
        prop_assert!(rel_close(fast.distance, slow, 1e-15), "q {}: {} vs {}", q, fast.distance, slow);
        prop_assert!(fast.matching.is_valid(a.len(), b.len()));
        let max = fast.matching.pairs.iter().fold(0.0f64, |m, x| m.max(x.cost));
        prop_assert_eq!(max, fast.distance);
        prop_assert_eq!(fast.critical.map(|x| x.cost), (a.len() + b.len() > 0).then_some(max));
        if q == f64::INFINITY {
            prop_assert_eq!(fast.distance, bottleneck_brute(&a, &b).unwrap());
        }
    }

    #[test]
    fn distances_are_homogeneous(
        a in diagram(10),
        b in diagram(10),
        p in prop::sample::select(ORDERS.to_vec()),
        q in prop::sample::select(GROUNDS.to_vec()),
        c in prop::sample::select(SCALES[1..].to_vec()),
    ) {
        // Scaling the coordinates rounds them (c is not a power of two), which moves a distance
        // by at most a few ulps of the coordinates: the tolerance is relative to c.
        let (ac, bc) = (scale(&a, c), scale(&b, c));
        let tol = 1e-12 * c;
        let (w1, wc) = (w(&a, &b, p, q), w(&ac, &bc, p, q));
        prop_assert!((wc - c * w1).abs() <= tol * (1.0 + w1), "W: {} vs {} * {}", wc, c, w1);
        let (b1, bcc) = (bottleneck(&a, &b).unwrap().distance, bottleneck(&ac, &bc).unwrap().distance);
        prop_assert!((bcc - c * b1).abs() <= tol * (1.0 + b1), "bottleneck: {} vs {} * {}", bcc, c, b1);
        let (l1, lc) = (bottleneck_lq(&a, &b, q).unwrap().distance, bottleneck_lq(&ac, &bc, q).unwrap().distance);
        prop_assert!((lc - c * l1).abs() <= tol * (1.0 + l1), "L_q bottleneck: {} vs {} * {}", lc, c, l1);
    }

    #[test]
    fn monotone_in_the_order_and_the_ground_with_their_limits(
        a in diagram(10),
        b in diagram(10),
        q in prop::sample::select(GROUNDS.to_vec()),
    ) {
        let n = (a.len() + b.len()).max(1) as f64;
        let limit = bottleneck_lq(&a, &b, q).unwrap().distance;
        let mut prev = f64::INFINITY;
        for p in ORDERS {
            let wp = w(&a, &b, p, q);
            // ||x||_p is non-increasing in p, so is its minimum over matchings; and
            // d_Bq <= W_p <= n^{1/p} d_Bq.
            prop_assert!(wp <= prev * (1.0 + 1e-12), "p {}: {} after {}", p, wp, prev);
            prop_assert!(wp >= limit * (1.0 - 1e-12), "p {}: {} below the limit {}", p, wp, limit);
            prop_assert!(wp <= limit * n.powf(1.0 / p) * (1.0 + 1e-12));
            prev = wp;
        }
        prop_assert!(rel_close(w(&a, &b, 1e12, q), limit, 1e-11));
        // ||x||_q is non-increasing in q, and ||x||_∞ <= ||x||_q <= 2^{1/q} ||x||_∞.
        for p in [1.0, 2.0, 1000.0] {
            let linf = w(&a, &b, p, f64::INFINITY);
            let mut prev = f64::INFINITY;
            for q in GROUNDS {
                let wq = w(&a, &b, p, q);
                prop_assert!(wq <= prev * (1.0 + 1e-12), "q {}: {} after {}", q, wq, prev);
                prop_assert!(wq >= linf * (1.0 - 1e-12));
                prop_assert!(wq <= linf * 2f64.powf(1.0 / q) * (1.0 + 1e-12));
                prev = wq;
            }
        }
    }
}

// ---------------------------------------------------------------------------------------------
// Medium and large diagrams (the sparse solver) at large orders.
// ---------------------------------------------------------------------------------------------

/// Most points near the diagonal, one in ten persistent, in `[0, 10]`.
fn noisy(rng: &mut ChaCha8Rng, n: usize) -> Vec<[f64; 2]> {
    (0..n)
        .map(|k| {
            let b: f64 = rng.random_range(0.0..10.0);
            let pers: f64 = if k % 10 == 0 {
                rng.random_range(0.5..5.0)
            } else {
                rng.random_range(0.0..0.3f64).powi(2)
            };
            [b, b + pers]
        })
        .collect()
}

#[test]
fn medium_close_diagrams_match_the_dense_hungarian() {
    // Two diagrams a few thousandths apart: their optimum is below 2^-20 in the scale of the
    // largest distance to the diagonal (checked), so what is compared is the second solve, in the
    // scale of the L_q bottleneck distance. At these orders every cost is representable, so the
    // dense reference on the raw costs holds (to its own rounding, which grows with the ratio of
    // its largest cost to the optimum).
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let a = noisy(&mut rng, 120);
    let b: Vec<[f64; 2]> = a
        .iter()
        .map(|x| {
            let (u, v): (f64, f64) = (rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0));
            [x[0] + 0.004 * u, x[1] + 0.004 * v]
        })
        .collect();
    for (p, q) in [(3.0, 2.0), (4.0, f64::INFINITY), (3.0, 1.0), (6.0, 3.0)] {
        let fast = wasserstein(&a, &b, p, q).unwrap();
        let dense = wasserstein_cost_dense(&a, &b, p, q).unwrap().powf(1.0 / p);
        assert!(
            rel_close(fast.distance, dense, 1e-9),
            "p {p} q {q}: {} vs {dense}",
            fast.distance
        );
        assert!(fast.matching.is_valid(a.len(), b.len()));
        let largest = a.iter().chain(b.iter()).fold(0.0f64, |m, x| {
            let h = 0.5 * (x[1] - x[0]);
            m.max(if q == f64::INFINITY {
                h
            } else {
                h * 2f64.powf(1.0 / q)
            })
        });
        assert!(
            (fast.distance / largest).powf(p) < 0.5f64.powi(20),
            "p {p} q {q}"
        );
    }
}

#[test]
fn large_diagrams_at_large_orders() {
    // n m > 40 000: the sparse solver with its certificate, in the second solve's scale.
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let a = noisy(&mut rng, 260);
    let b = noisy(&mut rng, 240);
    let n = (a.len() + b.len()) as f64;
    for q in [2.0, f64::INFINITY] {
        let limit = bottleneck_lq(&a, &b, q).unwrap().distance;
        let mut prev = f64::INFINITY;
        for p in [2.0, 50.0, 1000.0, 1e6] {
            let r = wasserstein(&a, &b, p, q).unwrap();
            assert!(r.matching.is_valid(a.len(), b.len()));
            assert!(rel_close(realised(&r.matching.pairs, p), r.distance, 1e-12));
            assert!(r.distance <= prev * (1.0 + 1e-12));
            assert!(r.distance >= limit * (1.0 - 1e-12));
            assert!(r.distance <= limit * n.powf(1.0 / p) * (1.0 + 1e-12));
            prev = r.distance;
            // Homogeneous at the extremes of the range.
            for c in [1e300, 1e-300] {
                let rc = wasserstein(&scale(&a, c), &scale(&b, c), p, q).unwrap();
                assert!(
                    rel_close(rc.distance, c * r.distance, 1e-9),
                    "p {p} q {q} c {c}"
                );
            }
        }
    }
}
