//! Piecewise smooth and non-smooth energies: the energy must decrease strictly at every iteration,
//! the property the paper's section 5.2 relies on for persistence energies.

mod common;
use common::*;
use tofu_optim::{minimize, LbfgsOptions, StopReason};

/// `sum_i |x_i - a_i| + 2 max_i x_i + 0.1 ||x||^2`: kinks everywhere along the way.
fn l1_max(x: &[f64], g: &mut [f64]) -> f64 {
    let mut f = 0.0;
    for (i, xi) in x.iter().enumerate() {
        let a = (i as f64) * 0.3 - 1.0;
        f += (xi - a).abs() + 0.1 * xi * xi;
        g[i] += (xi - a).signum() + 0.2 * xi;
    }
    let (imax, xmax) = x
        .iter()
        .enumerate()
        .fold((0, f64::NEG_INFINITY), |(bi, bv), (i, &v)| {
            if v > bv {
                (i, v)
            } else {
                (bi, bv)
            }
        });
    f += 2.0 * xmax;
    g[imax] += 2.0;
    f
}

/// A persistence-like piecewise quadratic: sorting the values pairs them up, and the energy is the
/// sum of squared gaps between consecutive sorted values except the largest gap,
/// plus a weak pull towards targets. The pairing (which value is next to which) changes across
/// the kinks, exactly as a persistence pairing does.
fn sorted_gaps(x: &[f64], g: &mut [f64]) -> f64 {
    let n = x.len();
    let mut idx: Vec<usize> = (0..n).collect();
    idx.sort_by(|&a, &b| x[a].total_cmp(&x[b]).then(a.cmp(&b)));
    let gaps: Vec<f64> = (0..n - 1).map(|k| x[idx[k + 1]] - x[idx[k]]).collect();
    let kmax = (0..n - 1).fold(0, |b, k| if gaps[k] > gaps[b] { k } else { b });
    let mut f = 0.0;
    for k in 0..n - 1 {
        if k == kmax {
            continue;
        }
        f += gaps[k] * gaps[k];
        g[idx[k + 1]] += 2.0 * gaps[k];
        g[idx[k]] -= 2.0 * gaps[k];
    }
    for i in 0..n {
        let t = (i % 3) as f64;
        f += 0.01 * (x[i] - t).powi(2);
        g[i] += 0.02 * (x[i] - t);
    }
    f
}

#[test]
fn gradients_are_right_at_generic_points() {
    assert_gradient(l1_max, &[0.37, -0.61, 1.23, 0.05], 1e-7);
    assert_gradient(sorted_gaps, &[0.37, -0.61, 1.23, 0.05, 2.71, -1.9], 1e-7);
}

#[test]
fn l1_plus_max_decreases_strictly_every_iteration() {
    let x0: Vec<f64> = (0..12).map(|i| ((i * 7 % 5) as f64) - 2.0).collect();
    let r = minimize(l1_max, &x0, &LbfgsOptions::default()).unwrap();
    assert_strictly_decreasing(&r);
    assert!(r.iterations >= 3);
    // A genuinely non-smooth problem ends by a line-search failure or a tolerance, never by
    // accepting an increase.
    assert!(
        r.energy < 0.5 * r.initial_energy,
        "{} -> {}",
        r.initial_energy,
        r.energy
    );
}

#[test]
fn one_dimensional_abs_reaches_the_kink() {
    let f = |x: &[f64], g: &mut [f64]| {
        g[0] = (x[0] - 0.7).signum();
        (x[0] - 0.7).abs()
    };
    let r = minimize(f, &[3.0], &LbfgsOptions::default()).unwrap();
    assert_strictly_decreasing(&r);
    assert!((r.x[0] - 0.7).abs() < 1e-6, "{:?} {:?}", r.x, r.stop);
    assert_ne!(r.stop, StopReason::MaxIterations);
}

#[test]
fn sorted_gap_energy_decreases_strictly_from_many_starts() {
    for seed in 0..20u64 {
        let x0: Vec<f64> = (0..15)
            .map(|i| (((i as u64 * 2654435761 + seed * 97) % 1000) as f64) / 100.0 - 5.0)
            .collect();
        let r = minimize(sorted_gaps, &x0, &LbfgsOptions::default()).unwrap();
        assert_strictly_decreasing(&r);
        assert!(r.energy < r.initial_energy);
        assert!(r.x.iter().all(|v| v.is_finite()));
    }
}

mod random_max_affine {
    use super::*;
    use proptest::prelude::*;
    use rand::{Rng, SeedableRng};
    use tofu_optim::LineSearchCondition;

    /// `E(x) = max_j (a_j . x + b_j) + |x|^2 / 2`, a convex piecewise quadratic.
    fn energy(a: &[Vec<f64>], b: &[f64], x: &[f64], g: &mut [f64]) -> f64 {
        let (jmax, vmax) = a
            .iter()
            .zip(b)
            .map(|(aj, bj)| aj.iter().zip(x).map(|(p, q)| p * q).sum::<f64>() + bj)
            .enumerate()
            .fold((0, f64::NEG_INFINITY), |(bj, bv), (j, v)| {
                if v > bv {
                    (j, v)
                } else {
                    (bj, bv)
                }
            });
        for i in 0..x.len() {
            g[i] = a[jmax][i] + x[i];
        }
        vmax + 0.5 * x.iter().map(|v| v * v).sum::<f64>()
    }

    /// Brute-force minimum over a 601 x 601 grid of [-3, 3]^2 (the minimiser has
    /// |x| <= max_j |a_j| <= 2 sqrt(2)); within about 1e-4 of the true minimum.
    fn grid_minimum(a: &[Vec<f64>], b: &[f64]) -> f64 {
        let mut best = f64::INFINITY;
        let mut g = [0.0; 2];
        let m = 600;
        for i in 0..=m {
            for j in 0..=m {
                let p = [
                    -3.0 + 6.0 * i as f64 / m as f64,
                    -3.0 + 6.0 * j as f64 / m as f64,
                ];
                best = best.min(energy(a, b, &p, &mut g));
            }
        }
        best
    }

    fn options(kind: LineSearchCondition) -> LbfgsOptions {
        LbfgsOptions {
            line_search: kind,
            ..LbfgsOptions::default()
        }
    }

    /// Strong against weak Wolfe on 60 random 2-D max-of-4-affine energies: how far above the
    /// brute-force minimum each ends. The weak form must do at least as well overall.
    #[test]
    fn weak_wolfe_copes_better_with_kinks() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2013);
        let (mut gap_strong, mut gap_weak) = (0.0, 0.0);
        let (mut close_strong, mut close_weak) = (0, 0);
        let cases = 60;
        for _ in 0..cases {
            let a: Vec<Vec<f64>> = (0..4)
                .map(|_| vec![rng.random_range(-2.0..2.0), rng.random_range(-2.0..2.0)])
                .collect();
            let b: Vec<f64> = (0..4).map(|_| rng.random_range(-2.0..2.0)).collect();
            let x0 = [rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0)];
            let best = grid_minimum(&a, &b);
            for (kind, gap, close) in [
                (
                    LineSearchCondition::StrongWolfe,
                    &mut gap_strong,
                    &mut close_strong,
                ),
                (
                    LineSearchCondition::WeakWolfe,
                    &mut gap_weak,
                    &mut close_weak,
                ),
            ] {
                let r = minimize(
                    |x: &[f64], g: &mut [f64]| energy(&a, &b, x, g),
                    &x0,
                    &options(kind),
                )
                .unwrap();
                assert_strictly_decreasing(&r);
                let d = (r.energy - best).max(0.0);
                *gap += d / cases as f64;
                *close += usize::from(d < 1e-3);
            }
        }
        println!("mean gap above the grid minimum: strong {gap_strong:.3e}, weak {gap_weak:.3e}; within 1e-3: strong {close_strong}/{cases}, weak {close_weak}/{cases}");
        assert!(gap_weak <= gap_strong && close_weak >= close_strong);
        assert!(
            close_weak * 10 >= cases * 9,
            "weak Wolfe within 1e-3 in only {close_weak}/{cases}"
        );
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(32))]

        /// Whatever the line-search condition, the history is strictly decreasing on random
        /// max-of-affine energies and the result never exceeds the start.
        #[test]
        fn strictly_decreasing_for_both_conditions(
            coeffs in proptest::collection::vec(-2.0f64..2.0, 12),
            x0 in proptest::collection::vec(-3.0f64..3.0, 2),
            weak in any::<bool>(),
        ) {
            let a: Vec<Vec<f64>> = coeffs.chunks(3).map(|c| vec![c[0], c[1]]).collect();
            let b: Vec<f64> = coeffs.chunks(3).map(|c| c[2]).collect();
            let kind = if weak { LineSearchCondition::WeakWolfe } else { LineSearchCondition::StrongWolfe };
            let r = minimize(|x: &[f64], g: &mut [f64]| energy(&a, &b, x, g), &x0, &options(kind)).unwrap();
            for w in r.history.windows(2) {
                prop_assert!(w[1].energy < w[0].energy);
            }
            prop_assert!(r.energy <= r.initial_energy);
        }
    }
}
