//! Rosenbrock in 2 and 10 dimensions: convergence to (1, ..., 1) within textbook iteration counts.

mod common;
use common::*;
use tofu_optim::{minimize, LbfgsOptions, LineSearchCondition, StopReason};

#[test]
fn rosenbrock_gradient_is_right() {
    assert_gradient(rosenbrock, &[-1.2, 1.0], 1e-7);
    assert_gradient(rosenbrock, &[0.3, -0.7, 1.1, 0.2, 2.0], 1e-7);
}

#[test]
fn rosenbrock_2d_from_the_classical_start() {
    for line_search in [
        LineSearchCondition::WeakWolfe,
        LineSearchCondition::StrongWolfe,
    ] {
        rosenbrock_2d(line_search);
    }
}

fn rosenbrock_2d(line_search: LineSearchCondition) {
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-10,
        energy_tolerance: 0.0,
        line_search,
        ..LbfgsOptions::default()
    };
    let r = minimize(rosenbrock, &[-1.2, 1.0], &opts).unwrap();
    assert_eq!(
        r.stop,
        StopReason::GradientTolerance,
        "{} iterations, x {:?}",
        r.iterations,
        r.x
    );
    assert!(max_diff(&r.x, &[1.0, 1.0]) < 1e-8, "{:?}", r.x);
    // Nocedal & Wright report 34 iterations for BFGS from (-1.2, 1) (section 6.1 discussion);
    // scipy's L-BFGS-B (m = 10) takes 35-40. Hold ours to the same range, loosely.
    assert!(
        r.iterations >= 20 && r.iterations <= 60,
        "{} iterations",
        r.iterations
    );
    assert!(
        r.evaluations <= 2 * r.iterations + 10,
        "{} evaluations",
        r.evaluations
    );
    assert_strictly_decreasing(&r);
}

#[test]
fn rosenbrock_10d_chained() {
    let mut x0 = vec![-1.2; 10];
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
    let r = minimize(rosenbrock, &x0, &opts).unwrap();
    assert_eq!(
        r.stop,
        StopReason::GradientTolerance,
        "{} iterations, x {:?}",
        r.iterations,
        r.x
    );
    assert!(max_diff(&r.x, &[1.0; 10]) < 1e-7, "{:?}", r.x);
    // Chained Rosenbrock in 10-D: L-BFGS typically needs 40-100 iterations.
    assert!(r.iterations <= 150, "{} iterations", r.iterations);
    assert_strictly_decreasing(&r);
}
