//! The sparse Wasserstein solver (candidate graph, shortest augmenting paths, dual certificate and
//! re-solves) on diagrams large enough to take the sparse path (`n m > 40 000`), held to the dense
//! Hungarian reference on the full augmented matrix, with the returned matching checked for
//! validity and for realising the returned cost.
//!
//! Two kinds of inputs, as in `bench/distance.py`: "noisy" diagrams (most points within a small
//! band of the diagonal, a few persistent ones) and "uniform" ones (points uniform in the unit
//! square, sorted so birth <= death), which make the first candidate graph fail the certificate on
//! many rows and so exercise the re-solves.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_persistence::distance::reference::wasserstein_cost_dense;
use tofu_persistence::distance::wasserstein;

/// `n` points: ~97 % noise pairs of persistence below 0.1 near a random birth in `[0, 10]`, the
/// rest persistent (persistence in `[1, 3]`).
fn noisy(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let b: f64 = rng.random_range(0.0..10.0);
            let pers: f64 = if rng.random_range(0.0..1.0) < 0.03 {
                rng.random_range(1.0..3.0)
            } else {
                rng.random_range(0.0..0.1)
            };
            [b, b + pers]
        })
        .collect()
}

/// `n` points uniform in `[0, 1]^2`, each sorted so that birth <= death.
fn uniform(n: usize, seed: u64) -> Vec<[f64; 2]> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let (x, y): (f64, f64) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            [x.min(y), x.max(y)]
        })
        .collect()
}

fn lq(a: [f64; 2], b: [f64; 2], q: f64) -> f64 {
    let (dx, dy) = ((a[0] - b[0]).abs(), (a[1] - b[1]).abs());
    if q == f64::INFINITY {
        dx.max(dy)
    } else {
        (dx.powf(q) + dy.powf(q)).powf(1.0 / q)
    }
}

fn diag(a: [f64; 2], q: f64) -> f64 {
    let h = 0.5 * (a[0] - a[1]).abs();
    if q == f64::INFINITY {
        h
    } else {
        h * 2f64.powf(1.0 / q)
    }
}

/// The fast solver equals the dense Hungarian, its matching is valid, every pair's cost is the
/// ground distance of its points, and the pairs' costs raised to `p` sum to the returned cost.
fn check(a: &[[f64; 2]], b: &[[f64; 2]], order: f64, q: f64) {
    let fast = wasserstein(a, b, order, q).unwrap();
    let dense = wasserstein_cost_dense(a, b, order, q).unwrap();
    let rel = 1e-9 * (1.0 + dense.abs());
    assert!(
        (fast.cost - dense).abs() <= rel,
        "order {order} q {q}: sparse {} vs dense {dense}",
        fast.cost
    );
    assert!(fast.matching.is_valid(a.len(), b.len()));
    let mut sum = 0.0;
    for p in &fast.matching.pairs {
        let expected = match (p.a, p.b) {
            (Some(i), Some(j)) => lq(a[i], b[j], q),
            (Some(i), None) => diag(a[i], q),
            (None, Some(j)) => diag(b[j], q),
            (None, None) => unreachable!("is_valid rejects diagonal-diagonal pairs"),
        };
        assert!((p.cost - expected).abs() <= 1e-12 * (1.0 + expected));
        sum += p.cost.powf(order);
    }
    assert!(
        (sum - fast.cost).abs() <= rel,
        "matching sums to {sum}, result says {}",
        fast.cost
    );
    assert!((fast.distance - fast.cost.powf(1.0 / order)).abs() <= 1e-12 * (1.0 + fast.distance));
}

#[test]
fn noisy_w2_and_w1_equal_dense_hungarian() {
    let (a, b) = (noisy(480, 1), noisy(450, 2));
    check(&a, &b, 2.0, 2.0);
    check(&a, &b, 1.0, f64::INFINITY);
}

#[test]
fn uniform_w2_and_w1_equal_dense_hungarian() {
    let (a, b) = (uniform(420, 3), uniform(450, 4));
    check(&a, &b, 2.0, 2.0);
    check(&a, &b, 1.0, f64::INFINITY);
}

#[test]
fn uniform_other_order_and_metric_equal_dense_hungarian() {
    let (a, b) = (uniform(300, 5), uniform(280, 6));
    check(&a, &b, 1.5, 1.0);
}

/// Many seeds just above the dense threshold (`n m > 40 000`), mixing the two kinds and several
/// orders and metrics, so that the warm-started re-solves (rows freed, re-augmented, columns
/// repaired) run on many different certificate failures.
#[test]
fn many_seeds_just_above_the_dense_threshold_equal_dense_hungarian() {
    let params = [(2.0, 2.0), (1.0, f64::INFINITY), (1.0, 1.0), (3.0, 2.0)];
    for seed in 0..16u64 {
        let (order, q) = params[seed as usize % params.len()];
        let (a, b) = if seed % 2 == 0 {
            (uniform(205, 100 + seed), uniform(215, 200 + seed))
        } else {
            let mut a = noisy(180, 100 + seed);
            a.extend(uniform(30, 300 + seed));
            (a, noisy(220, 200 + seed))
        };
        check(&a, &b, order, q);
    }
}
