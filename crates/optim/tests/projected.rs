//! Equality constraints and projected L-BFGS: projections against the dense formula
//! `x - B^T (B B^T)^{-1} (B x - c)`, minimisers against the KKT system solved densely (faer), and
//! feasibility at every point the objective is ever evaluated at.

mod common;
use common::*;
use faer::linalg::solvers::Solve;
use faer::Mat;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_optim::{
    minimize_projected, minimize_projected_with_callback, EqualityConstraints, LbfgsOptions,
    OptimError, StopReason,
};

fn random_rows(r: usize, n: usize, scale: f64, seed: u64) -> (Vec<Vec<f64>>, Vec<f64>) {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rows = (0..r)
        .map(|_| {
            (0..n)
                .map(|_| scale * rng.random_range(-1.0..1.0))
                .collect()
        })
        .collect();
    let rhs = (0..r)
        .map(|_| scale * rng.random_range(-1.0..1.0))
        .collect();
    (rows, rhs)
}

/// Dense reference projection `x - B^T (B B^T)^{-1} (B x - c)` (B of full row rank).
fn dense_projection(rows: &[Vec<f64>], rhs: &[f64], x: &[f64]) -> Vec<f64> {
    let (r, n) = (rows.len(), x.len());
    let bbt = Mat::from_fn(r, r, |i, j| {
        (0..n).map(|k| rows[i][k] * rows[j][k]).sum::<f64>()
    });
    let res = Mat::from_fn(r, 1, |i, _| {
        (0..n).map(|k| rows[i][k] * x[k]).sum::<f64>() - rhs[i]
    });
    let l = bbt.full_piv_lu().solve(&res);
    (0..n)
        .map(|k| x[k] - (0..r).map(|i| rows[i][k] * l[(i, 0)]).sum::<f64>())
        .collect()
}

#[test]
fn projections_match_the_dense_formula() {
    let n = 12;
    let (rows, rhs) = random_rows(4, n, 1.0, 5);
    let c = EqualityConstraints::new(rows.clone(), rhs.clone()).unwrap();
    assert_eq!((c.dim(), c.num_rows(), c.rank()), (n, 4, 4));
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for _ in 0..10 {
        let x: Vec<f64> = (0..n).map(|_| rng.random_range(-10.0..10.0)).collect();
        let want = dense_projection(&rows, &rhs, &x);
        let mut got = x.clone();
        c.project_point(&mut got);
        assert!(max_diff(&got, &want) < 1e-12, "{}", max_diff(&got, &want));
        assert!(c.residual(&got) < 1e-13);
        // Idempotent.
        let mut again = got.clone();
        c.project_point(&mut again);
        assert!(max_diff(&again, &got) < 1e-14);
        // Directions: B v = 0 after projection, and x - P x is orthogonal to null(B).
        let mut v = x.clone();
        c.project_direction(&mut v);
        for row in &rows {
            assert!(row.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>().abs() < 1e-12);
        }
        let w: Vec<f64> = x.iter().zip(&v).map(|(a, b)| a - b).collect();
        assert!(w.iter().zip(&v).map(|(a, b)| a * b).sum::<f64>().abs() < 1e-10);
    }
}

#[test]
fn dependent_consistent_rows_are_dropped() {
    let n = 6;
    let (mut rows, mut rhs) = random_rows(3, n, 1.0, 11);
    // Row 3 = 2 row0 - row2, with the same combination of right-hand sides; row 4 = 0 with 0.
    rows.push((0..n).map(|k| 2.0 * rows[0][k] - rows[2][k]).collect());
    rhs.push(2.0 * rhs[0] - rhs[2]);
    rows.push(vec![0.0; n]);
    rhs.push(0.0);
    // Row 5 duplicates row 1.
    rows.push(rows[1].clone());
    rhs.push(rhs[1]);
    let c = EqualityConstraints::new(rows.clone(), rhs.clone()).unwrap();
    assert_eq!(c.rank(), 3);
    assert_eq!(c.dropped_rows(), &[3, 4, 5]);
    let mut x: Vec<f64> = (0..n).map(|i| i as f64 - 2.5).collect();
    let want = dense_projection(&rows[..3], &rhs[..3], &x);
    c.project_point(&mut x);
    assert!(max_diff(&x, &want) < 1e-12);
    assert!(c.residual(&x) < 1e-13);
}

#[test]
fn inconsistent_and_malformed_constraints_are_errors() {
    let n = 5;
    let (mut rows, mut rhs) = random_rows(2, n, 1.0, 3);
    rows.push((0..n).map(|k| rows[0][k] + rows[1][k]).collect());
    rhs.push(rhs[0] + rhs[1] + 1e-3);
    match EqualityConstraints::new(rows.clone(), rhs.clone()) {
        Err(OptimError::InconsistentConstraints {
            row: 2,
            discrepancy,
            ..
        }) => {
            assert!((discrepancy - 1e-3).abs() < 1e-9)
        }
        other => panic!("{other:?}"),
    }
    assert!(matches!(
        EqualityConstraints::new(vec![vec![0.0, 0.0]], vec![1.0]),
        Err(OptimError::InconsistentConstraints { row: 0, .. })
    ));
    assert!(matches!(
        EqualityConstraints::new(vec![vec![1.0, 0.0], vec![1.0]], vec![1.0, 2.0]),
        Err(OptimError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        EqualityConstraints::new(vec![vec![1.0, 0.0]], vec![1.0, 2.0]),
        Err(OptimError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        EqualityConstraints::new(vec![vec![1.0, f64::NAN]], vec![1.0]),
        Err(OptimError::NonFiniteConstraint { row: 0, .. })
    ));
    assert!(matches!(
        EqualityConstraints::new(vec![vec![1.0, 1.0]], vec![f64::INFINITY]),
        Err(OptimError::NonFiniteConstraint { row: 0, .. })
    ));
    assert_eq!(
        EqualityConstraints::new(vec![], vec![]).unwrap_err(),
        OptimError::NoConstraintRows
    );
    let c = EqualityConstraints::new(vec![vec![1.0, 1.0]], vec![1.0]).unwrap();
    let mut short = vec![1.0];
    assert!(c.try_project_point(&mut short).is_err());
    assert!(c.try_project_direction(&mut short).is_err());
    assert!(c.try_residual(&short).is_err());
    let r = minimize_projected(
        |_x: &[f64], _g: &mut [f64]| 0.0,
        &[1.0, 2.0, 3.0],
        &c,
        &LbfgsOptions::default(),
    );
    assert!(matches!(
        r,
        Err(OptimError::DimensionMismatch {
            expected: 2,
            found: 3,
            ..
        })
    ));
}

#[test]
fn large_coefficients_stay_feasible_to_rounding() {
    let n = 20;
    for (scale, abs_tol) in [(1.0, 1e-13), (100.0, 1e-12)] {
        let (rows, rhs) = random_rows(5, n, scale, 17);
        let c = EqualityConstraints::new(rows, rhs).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..20 {
            let mut x: Vec<f64> = (0..n).map(|_| rng.random_range(-1e3..1e3)).collect();
            c.project_point(&mut x);
            assert!(
                c.residual(&x) < abs_tol * 1e3,
                "scale {scale}: {}",
                c.residual(&x)
            );
            assert!(c.scaled_residual(&x) < 1e-15 * n as f64);
        }
    }
    // Coefficients of 1e6: the absolute residual is bounded by rounding of the terms summed.
    let (rows, rhs) = random_rows(5, n, 1e6, 17);
    let c = EqualityConstraints::new(rows, rhs).unwrap();
    let mut x = vec![0.3; n];
    c.project_point(&mut x);
    assert!(
        c.scaled_residual(&x) < 1e-15 * n as f64,
        "{}",
        c.scaled_residual(&x)
    );
}

#[test]
fn none_is_the_identity() {
    let c = EqualityConstraints::none(3);
    let mut x = vec![1.0, 2.0, 3.0];
    c.project_point(&mut x);
    c.project_direction(&mut x);
    assert_eq!(x, vec![1.0, 2.0, 3.0]);
    assert_eq!((c.rank(), c.residual(&x)), (0, 0.0));
}

/// Runs projected L-BFGS on a quadratic, recording the residual at every evaluated point.
fn solve_recording(
    q: &Quadratic,
    c: &EqualityConstraints,
    x0: &[f64],
    opts: &LbfgsOptions,
) -> (tofu_optim::LbfgsReport, f64) {
    solve_recording_with(q, c, x0, opts, EqualityConstraints::residual)
}

/// As [`solve_recording`], with the worst of `measure(c, x)` over every evaluated point.
fn solve_recording_with(
    q: &Quadratic,
    c: &EqualityConstraints,
    x0: &[f64],
    opts: &LbfgsOptions,
    measure: fn(&EqualityConstraints, &[f64]) -> f64,
) -> (tofu_optim::LbfgsReport, f64) {
    let mut worst = 0.0_f64;
    let r = minimize_projected(
        |x: &[f64], g: &mut [f64]| {
            worst = worst.max(measure(c, x));
            q.eval(x, g)
        },
        x0,
        c,
        opts,
    )
    .unwrap();
    (r, worst)
}

#[test]
fn quadratic_with_simplex_sum_and_dense_constraints_matches_kkt() {
    let n = 25;
    let q = Quadratic::random(n, 0.5, 21);
    let (mut rows, mut rhs) = random_rows(4, n, 1.0, 22);
    rows.insert(0, vec![1.0; n]);
    rhs.insert(0, 1.0);
    let c = EqualityConstraints::new(rows.clone(), rhs.clone()).unwrap();
    let xstar = q.constrained_minimiser(&rows, &rhs);
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-10,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    // x0 far from feasible: it is projected first.
    let x0: Vec<f64> = (0..n).map(|i| (i as f64).sin() * 5.0).collect();
    let (r, worst) = solve_recording(&q, &c, &x0, &opts);
    assert!(worst < 1e-12, "residual {worst} at some evaluated point");
    assert!(c.residual(&r.x) < 1e-12);
    assert!((r.x.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    assert!(
        max_diff(&r.x, &xstar) < 1e-6,
        "error {} stop {:?}",
        max_diff(&r.x, &xstar),
        r.stop
    );
    assert_strictly_decreasing(&r);
}

#[test]
fn large_coefficient_constraints_in_the_solver() {
    let n = 15;
    let q = Quadratic::random(n, 1.0, 31);
    let (rows, rhs) = random_rows(3, n, 100.0, 32);
    let c = EqualityConstraints::new(rows.clone(), rhs.clone()).unwrap();
    let xstar = q.constrained_minimiser(&rows, &rhs);
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-10,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    let (r, worst) = solve_recording(&q, &c, &vec![0.0; n], &opts);
    assert!(worst < 1e-12, "residual {worst}");
    assert!(max_diff(&r.x, &xstar) < 1e-6);
}

#[test]
fn projected_rosenbrock_on_a_hyperplane_through_the_minimiser() {
    // sum(x) = 10 contains (1, ..., 1): the constrained minimiser is the unconstrained one.
    let n = 10;
    let c = EqualityConstraints::new(vec![vec![1.0; n]], vec![10.0]).unwrap();
    let mut x0 = vec![-1.2; n];
    for (i, v) in x0.iter_mut().enumerate() {
        if i % 2 == 1 {
            *v = 1.0;
        }
    }
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-10,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    let mut worst = 0.0_f64;
    let mut iterates = 0;
    let r = minimize_projected_with_callback(
        |x: &[f64], g: &mut [f64]| {
            worst = worst.max(c.residual(x));
            rosenbrock(x, g)
        },
        &x0,
        &c,
        &opts,
        |_| {
            iterates += 1;
            true
        },
    )
    .unwrap();
    assert_eq!(iterates, r.history.len());
    assert!(worst < 1e-12, "{worst}");
    assert!(max_diff(&r.x, &[1.0; 10]) < 1e-6, "{:?} {:?}", r.x, r.stop);
    assert_strictly_decreasing(&r);
}

#[test]
fn full_rank_constraints_pin_the_point() {
    let rows = vec![vec![1.0, 0.0], vec![1.0, 1.0]];
    let c = EqualityConstraints::new(rows, vec![2.0, 5.0]).unwrap();
    let r = minimize_projected(rosenbrock, &[0.0, 0.0], &c, &LbfgsOptions::default()).unwrap();
    assert_eq!((r.stop, r.iterations), (StopReason::GradientTolerance, 0));
    assert!(max_diff(&r.x, &[2.0, 3.0]) < 1e-14);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(48))]

    /// Random strictly convex quadratics under random dense constraints: the KKT solution, feasible
    /// at every evaluated point to 1e-12 relative to the size of the terms of `B x` (the raw residual
    /// scales with |x|: seed 9424 reached 8.9e-12 raw), monotone energies.
    #[test]
    fn random_constrained_quadratics(n in 2usize..14, r_frac in 0.0f64..1.0, seed in 0u64..10_000) {
        let r = 1 + ((n - 1) as f64 * r_frac) as usize;
        let r = r.min(n - 1);
        let q = Quadratic::random(n, 0.2, seed);
        let (rows, rhs) = random_rows(r, n, 1.0, seed + 1);
        let c = EqualityConstraints::new(rows.clone(), rhs.clone()).unwrap();
        let xstar = q.constrained_minimiser(&rows, &rhs);
        let opts = LbfgsOptions {
            gradient_tolerance: 1e-10,
            energy_tolerance: 0.0,
            ..LbfgsOptions::default()
        };
        let (rep, worst) =
            solve_recording_with(&q, &c, &vec![1.0; n], &opts, EqualityConstraints::scaled_residual);
        prop_assert!(worst < 1e-12, "scaled residual {}", worst);
        prop_assert!(max_diff(&rep.x, &xstar) < 1e-6, "error {} stop {:?}", max_diff(&rep.x, &xstar), rep.stop);
        for w in rep.history.windows(2) {
            prop_assert!(w[1].energy < w[0].energy);
        }
    }
}

#[test]
fn no_constraints_reproduce_the_unconstrained_run_exactly() {
    let c = EqualityConstraints::none(2);
    let a = minimize_projected(rosenbrock, &[-1.2, 1.0], &c, &LbfgsOptions::default()).unwrap();
    let b = tofu_optim::minimize(rosenbrock, &[-1.2, 1.0], &LbfgsOptions::default()).unwrap();
    assert_eq!(a.x, b.x);
    assert_eq!(
        (a.iterations, a.evaluations, a.stop),
        (b.iterations, b.evaluations, b.stop)
    );
}
