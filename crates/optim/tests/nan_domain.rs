//! Energies undefined (NaN or infinite) in part of the domain: such trial points shrink the step
//! and are never accepted.

mod common;
use common::*;
use tofu_optim::{minimize, LbfgsOptions, StopReason};

/// `sum_i 10 x_i - b_i ln x_i`, `b_i = 1 + i / 10`, minimum at `b_i / 10`, NaN for `x_i < 0`
/// and +inf at 0.
fn log_barrier(x: &[f64], g: &mut [f64]) -> f64 {
    let mut f = 0.0;
    for (i, xi) in x.iter().enumerate() {
        let b = 1.0 + i as f64 * 0.1;
        f += 10.0 * xi - xi.ln() * b;
        g[i] = 10.0 - b / xi;
    }
    f
}

#[test]
fn log_barrier_gradient_is_right() {
    assert_gradient(log_barrier, &[0.5, 1.7, 2.2], 1e-7);
}

#[test]
fn log_barrier_from_near_the_boundary() {
    // The log's curvature grows towards 0, so secant models overshoot into x < 0 (NaN).
    let x0 = vec![3.0, 0.5, 5.0, 2.0];
    let mut saw_nan = false;
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-7,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    let r = minimize(
        |x: &[f64], g: &mut [f64]| {
            let f = log_barrier(x, g);
            saw_nan |= !f.is_finite();
            f
        },
        &x0,
        &opts,
    )
    .unwrap();
    assert!(saw_nan, "the test must actually visit the undefined region");
    assert_strictly_decreasing(&r);
    assert_eq!(r.stop, StopReason::GradientTolerance);
    for (i, xi) in r.x.iter().enumerate() {
        assert!(
            (xi - (1.0 + i as f64 * 0.1) / 10.0).abs() < 1e-8,
            "{:?}",
            r.x
        );
    }
}

#[test]
fn nan_region_beyond_a_wall() {
    // Quadratic with minimiser (3, 3), but the energy is NaN where x_0 > 2: the constrained
    // optimum is on the wall; L-BFGS must stay in the finite region and approach it.
    let f = |x: &[f64], g: &mut [f64]| {
        if x[0] > 2.0 {
            return f64::NAN;
        }
        g[0] = x[0] - 3.0;
        g[1] = x[1] - 3.0;
        0.5 * ((x[0] - 3.0).powi(2) + (x[1] - 3.0).powi(2))
    };
    let r = minimize(f, &[0.0, 0.0], &LbfgsOptions::default()).unwrap();
    assert_strictly_decreasing(&r);
    assert!(r.x[0] <= 2.0 && r.energy.is_finite());
    assert!(r.x[0] > 1.9, "{:?}", r.x);
}

#[test]
fn non_finite_start_energy_is_a_stop_reason() {
    let r = minimize(
        |_x: &[f64], _g: &mut [f64]| f64::NAN,
        &[1.0, 2.0],
        &LbfgsOptions::default(),
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::NonFiniteEnergy);
    assert_eq!(r.x, vec![1.0, 2.0]);
    assert_eq!(r.iterations, 0);
    let r = minimize(
        |_x: &[f64], g: &mut [f64]| {
            g[1] = f64::INFINITY;
            1.0
        },
        &[1.0, 2.0],
        &LbfgsOptions::default(),
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::NonFiniteEnergy);
}
