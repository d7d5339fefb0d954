//! Convex quadratics: L-BFGS against the minimiser from a dense linear solve (faer), including an
//! ill-conditioned case (condition 1e6) and a proptest over random SPD matrices.

mod common;
use common::*;
use proptest::prelude::*;
use tofu_optim::{minimize, LbfgsOptions, StopReason};

#[test]
fn quadratic_gradient_is_right() {
    let q = Quadratic::random(6, 0.5, 1);
    assert_gradient(
        |x: &[f64], g: &mut [f64]| q.eval(x, g),
        &[0.1, -0.2, 0.3, 0.4, -0.5, 0.6],
        1e-8,
    );
}

#[test]
fn well_conditioned_quadratic_reaches_the_dense_solve() {
    let q = Quadratic::random(30, 1.0, 7);
    let xstar = q.minimiser();
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-9,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    let r = minimize(
        |x: &[f64], g: &mut [f64]| q.eval(x, g),
        &vec![0.0; 30],
        &opts,
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::GradientTolerance);
    // ||x - x*|| <= ||g|| / lambda_min, ||g||_inf <= 1e-9 max(1, |E|), lambda_min >= 1.
    assert!(
        max_diff(&r.x, &xstar) < 1e-9 * r.energy.abs().max(1.0) * (30f64).sqrt(),
        "error {}",
        max_diff(&r.x, &xstar)
    );
    assert_strictly_decreasing(&r);
    assert!(r.iterations < 60, "{} iterations", r.iterations);
}

#[test]
fn ill_conditioned_quadratic_condition_1e6() {
    // Eigenvalues geometric in [1, 1e6], rotated by random reflections. Measured here, scipy's
    // L-BFGS-B (m = 10, gtol 1e-11, ftol 0) on the same spectrum: n = 6: 63 iterations,
    // n = 20: 2944 iterations, error 1.2e-5 — L-BFGS with a short memory is slow on such spectra,
    // and at this conditioning the energy's rounding limits the attainable accuracy.
    for (n, max_iter, tol) in [(6, 200, 1e-8), (20, 6000, 1e-4)] {
        let q = Quadratic::conditioned(n, 1e6, 3);
        let xstar = q.minimiser();
        let opts = LbfgsOptions {
            gradient_tolerance: 1e-11,
            energy_tolerance: 0.0,
            ..LbfgsOptions::default().with_max_iterations(max_iter)
        };
        let r = minimize(
            |x: &[f64], g: &mut [f64]| q.eval(x, g),
            &vec![1.0; n],
            &opts,
        )
        .unwrap();
        assert!(
            r.stop.is_converged() || r.stop == StopReason::LineSearchFailed,
            "{:?}",
            r.stop
        );
        let err = max_diff(&r.x, &xstar);
        assert!(
            err < tol,
            "n {n}: error {err} after {} iterations",
            r.iterations
        );
        assert_strictly_decreasing(&r);
    }
}

#[test]
fn diagonal_quadratic_with_huge_spread_of_scales() {
    // E = sum_i 10^(2 i - 6) (x_i - i)^2 / 2: eigenvalues 1e-6 .. 1e6 (condition 1e12 is beyond
    // the brief; the minimiser is still reached to the accuracy the gradient test allows).
    let n = 7;
    let f = |x: &[f64], g: &mut [f64]| {
        let mut e = 0.0;
        for i in 0..n {
            let w = 10f64.powi(2 * i as i32 - 6);
            let r = x[i] - i as f64;
            g[i] = w * r;
            e += 0.5 * w * r * r;
        }
        e
    };
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-14,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    let r = minimize(f, &vec![0.0; n], &opts).unwrap();
    assert_strictly_decreasing(&r);
    for i in 1..n {
        // |x_i - i| <= ||g||_inf / w_i
        assert!((r.x[i] - i as f64).abs() < 1e-6, "{i}: {:?}", r.x);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// On random strictly convex quadratics L-BFGS reaches the exact (dense-solve) minimiser to
    /// 1e-6 and the energy never increases.
    #[test]
    fn random_spd_quadratics(n in 1usize..16, shift in 0.05f64..2.0, seed in 0u64..10_000,
                             x0 in proptest::collection::vec(-5.0f64..5.0, 16)) {
        let q = Quadratic::random(n, shift, seed);
        let xstar = q.minimiser();
        let opts = LbfgsOptions {
            gradient_tolerance: 1e-10,
            energy_tolerance: 0.0,
            ..LbfgsOptions::default()
        };
        let r = minimize(|x: &[f64], g: &mut [f64]| q.eval(x, g), &x0[..n], &opts).unwrap();
        prop_assert!(max_diff(&r.x, &xstar) < 1e-6, "error {} stop {:?}", max_diff(&r.x, &xstar), r.stop);
        for w in r.history.windows(2) {
            prop_assert!(w[1].energy < w[0].energy);
        }
        prop_assert!(r.energy <= r.initial_energy);
    }
}
