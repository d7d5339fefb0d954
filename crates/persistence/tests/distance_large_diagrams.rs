//! The distances on diagrams shaped like the H0 diagrams of i.i.d. random vertex functions (most
//! points far from the diagonal relative to their spacing, so that the bottleneck distance is set
//! by one isolated point and the Wasserstein problem's useful pairs `E+` are dense), held to the
//! brute-force and dense references:
//!
//! * the bottleneck search's lower bound (`max_x min(dist(x, Δ), dist(x, other diagram))`) and
//!   its greedy start of every Hopcroft-Karp matching, against `bottleneck_brute` (L-infinity
//!   and `L_q` grounds), including diagrams where the bound is not the distance;
//! * the Wasserstein certificate's branch and bound for the most violated pairs of a row, on
//!   problems just above the dense threshold (`n m > 40 000`) where the first candidate graph
//!   fails it on most rows, against the dense Hungarian.

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_persistence::distance::reference::{
    bottleneck_brute, bottleneck_brute_lq, wasserstein_cost_dense,
};
use tofu_persistence::distance::{bottleneck, bottleneck_lq, wasserstein};

/// `n` super-level points `(birth, death)`, `death < birth`, uniform in the triangle of `[0, 1]^2`
/// below the diagonal; on a grid of step `1 / grid` if `grid > 0` (ties and repeated points).
fn h0_like(rng: &mut ChaCha8Rng, n: usize, grid: u32) -> Vec<[f64; 2]> {
    (0..n)
        .map(|_| {
            let (x, y): (f64, f64) = (rng.random_range(0.0..1.0), rng.random_range(0.0..1.0));
            let (mut b, mut d) = (x.max(y), x.min(y));
            if grid > 0 {
                let s = f64::from(grid);
                b = (b * s).round() / s;
                d = (d * s).round() / s;
            }
            [b, d]
        })
        .collect()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    #[test]
    fn bottleneck_equals_brute_force_on_h0_like(
        seed in any::<u64>(), n in 1usize..40, m in 1usize..40, grid in prop_oneof![Just(0u32), Just(8), Just(32)],
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let a = h0_like(&mut rng, n, grid);
        let b = h0_like(&mut rng, m, grid);
        let fast = bottleneck(&a, &b).unwrap();
        prop_assert_eq!(fast.distance, bottleneck_brute(&a, &b).unwrap());
        prop_assert!(fast.matching.is_valid(n, m));
        prop_assert!(fast.matching.pairs.iter().all(|p| p.cost <= fast.distance));
    }

    #[test]
    fn bottleneck_lq_equals_brute_force_on_h0_like(
        seed in any::<u64>(), n in 1usize..25, m in 1usize..25, q in prop_oneof![Just(1.0f64), Just(2.0), Just(3.5)],
    ) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let a = h0_like(&mut rng, n, 16);
        let b = h0_like(&mut rng, m, 0);
        let fast = bottleneck_lq(&a, &b, q).unwrap();
        prop_assert_eq!(fast.distance, bottleneck_brute_lq(&a, &b, q).unwrap());
        prop_assert!(fast.matching.is_valid(n, m));
    }
}

/// The lower bound is 0.1 (every point has a partner within 0.1), but one of the two points of
/// `b` must go to the diagonal: the distance is 5, found by the search after the bound fails.
#[test]
fn bottleneck_above_its_lower_bound() {
    let a = [[0.0, 10.0]];
    let b = [[0.0, 10.0], [0.1, 10.1]];
    let r = bottleneck(&a, &b).unwrap();
    assert_eq!(r.distance, 5.0);
    assert_eq!(r.distance, bottleneck_brute(&a, &b).unwrap());
    assert!(r.matching.is_valid(1, 2));
}

/// Above the dense threshold, every seed's first candidate graph fails the certificate on many
/// rows; the result must still be the dense optimum.
#[test]
fn wasserstein_on_h0_like_equals_dense_hungarian() {
    let params = [(2.0, 2.0), (1.0, f64::INFINITY), (2.0, 1.0), (3.0, 2.0)];
    for seed in 0..8u64 {
        let mut rng = ChaCha8Rng::seed_from_u64(1000 + seed);
        let grid = if seed % 3 == 2 { 64 } else { 0 };
        let a = h0_like(&mut rng, 205 + seed as usize, grid);
        let b = h0_like(&mut rng, 215, grid);
        let (order, q) = params[seed as usize % params.len()];
        let fast = wasserstein(&a, &b, order, q).unwrap();
        let dense = wasserstein_cost_dense(&a, &b, order, q).unwrap();
        assert!(
            (fast.cost - dense).abs() <= 1e-9 * (1.0 + dense),
            "seed {seed} p={order} q={q}: sparse {} dense {dense}",
            fast.cost
        );
        assert!(fast.matching.is_valid(a.len(), b.len()));
    }
}
