//! Every stop reason is reachable, and reached for the documented reason; errors on bad input.

mod common;
use common::*;
use tofu_optim::{minimize, minimize_with_callback, LbfgsOptions, OptimError, StopReason};

fn quad(x: &[f64], g: &mut [f64]) -> f64 {
    let mut f = 0.0;
    for (i, xi) in x.iter().enumerate() {
        let w = 1.0 + i as f64;
        let r = xi - 2.0;
        g[i] = w * r;
        f += 0.5 * w * r * r + 1.0;
    }
    f
}

#[test]
fn gradient_tolerance() {
    let opts = LbfgsOptions {
        gradient_tolerance: 1e-6,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    let r = minimize(quad, &[0.0; 5], &opts).unwrap();
    assert_eq!(r.stop, StopReason::GradientTolerance);
    let last = r.history.last().unwrap();
    assert!(last.gradient_norm <= 1e-6 * last.energy.abs().max(1.0));
    // The test is also applied at the start: an exact minimiser stops with zero iterations.
    let r = minimize(quad, &[2.0; 5], &opts).unwrap();
    assert_eq!(
        (r.stop, r.iterations, r.evaluations),
        (StopReason::GradientTolerance, 0, 1)
    );
}

#[test]
fn energy_tolerance() {
    let opts = LbfgsOptions {
        gradient_tolerance: 0.0,
        energy_tolerance: 1e-6,
        ..LbfgsOptions::default()
    };
    let r = minimize(rosenbrock, &[-1.2, 1.0], &opts).unwrap();
    assert_eq!(r.stop, StopReason::EnergyTolerance);
    let h = &r.history;
    let (prev, last) = (h[h.len() - 2].energy, h[h.len() - 1].energy);
    assert!(prev - last <= 1e-6 * prev.abs().max(last.abs()).max(1.0));
    // ... and it was not met before.
    for w in h[..h.len() - 1].windows(2) {
        assert!(
            w[0].energy - w[1].energy > 1e-6 * w[0].energy.abs().max(w[1].energy.abs()).max(1.0)
        );
    }
}

#[test]
fn step_tolerance() {
    let opts = LbfgsOptions {
        gradient_tolerance: 0.0,
        energy_tolerance: 0.0,
        step_tolerance: 1e-3,
        ..LbfgsOptions::default()
    };
    let r = minimize(rosenbrock, &[-1.2, 1.0], &opts).unwrap();
    assert_eq!(r.stop, StopReason::StepTolerance);
    assert!(r.history.last().unwrap().step <= 1e-3 * 2f64.sqrt() * 2.0);
}

#[test]
fn max_iterations() {
    let opts = LbfgsOptions::default().with_max_iterations(5);
    assert_eq!(opts.max_evaluations, 50);
    let r = minimize(rosenbrock, &[-1.2, 1.0], &opts).unwrap();
    assert_eq!(
        (r.stop, r.iterations, r.history.len()),
        (StopReason::MaxIterations, 5, 6)
    );
    assert_strictly_decreasing(&r);
}

#[test]
fn max_evaluations() {
    let opts = LbfgsOptions {
        max_evaluations: 7,
        ..LbfgsOptions::default()
    };
    let mut calls = 0;
    let r = minimize(
        |x: &[f64], g: &mut [f64]| {
            calls += 1;
            rosenbrock(x, g)
        },
        &[-1.2, 1.0],
        &opts,
    )
    .unwrap();
    assert_eq!(r.stop, StopReason::MaxEvaluations);
    assert_eq!(r.evaluations, 7);
    assert_eq!(calls, 7);
    assert_strictly_decreasing(&r);
}

#[test]
fn callback_stop_and_callback_sees_every_entry() {
    let mut seen = Vec::new();
    let r = minimize_with_callback(rosenbrock, &[-1.2, 1.0], &LbfgsOptions::default(), |log| {
        seen.push(log.iteration);
        log.iteration < 3
    })
    .unwrap();
    assert_eq!(r.stop, StopReason::Callback);
    assert_eq!(r.iterations, 3);
    assert_eq!(seen, vec![0, 1, 2, 3]);
    // Stopping at the start point.
    let r = minimize_with_callback(rosenbrock, &[-1.2, 1.0], &LbfgsOptions::default(), |_| {
        false
    })
    .unwrap();
    assert_eq!(
        (r.stop, r.iterations, r.x.clone()),
        (StopReason::Callback, 0, vec![-1.2, 1.0])
    );
}

#[test]
fn line_search_failure_returns_the_start_when_the_gradient_lies() {
    // The "gradient" points uphill: every direction believed to descend increases the energy.
    let f = |x: &[f64], g: &mut [f64]| {
        g[0] = -2.0 * x[0];
        g[1] = -2.0 * x[1];
        x[0] * x[0] + x[1] * x[1]
    };
    let r = minimize(f, &[1.0, -2.0], &LbfgsOptions::default()).unwrap();
    assert_eq!(r.stop, StopReason::LineSearchFailed);
    assert_eq!(r.x, vec![1.0, -2.0]);
    assert_eq!(r.energy, r.initial_energy);
    assert_eq!(r.iterations, 0);
    // One line search with the first direction (steepest, since the memory is empty): no retry
    // is possible, so exactly max_line_search trials were spent.
    assert_eq!(r.evaluations, 1 + 20);
}

#[test]
fn line_search_failure_after_progress_keeps_the_best_point() {
    // Honest gradient until the energy drops below 1, then a lying one: the run must stop at a
    // point of energy < 1, never worse than the best seen.
    let f = |x: &[f64], g: &mut [f64]| {
        let e = x[0] * x[0] + 3.0 * x[1] * x[1];
        let s = if e < 1.0 { -1.0 } else { 1.0 };
        g[0] = s * 2.0 * x[0];
        g[1] = s * 6.0 * x[1];
        e
    };
    let r = minimize(f, &[3.0, 2.0], &LbfgsOptions::default()).unwrap();
    assert_eq!(r.stop, StopReason::LineSearchFailed);
    assert!(r.energy < 1.0);
    assert_strictly_decreasing(&r);
}

#[test]
fn errors_on_bad_input() {
    let o = LbfgsOptions::default();
    assert_eq!(minimize(quad, &[], &o).unwrap_err(), OptimError::EmptyStart);
    assert!(matches!(
        minimize(quad, &[1.0, f64::NAN], &o).unwrap_err(),
        OptimError::NonFiniteStart { index: 1, .. }
    ));
    for bad in [
        LbfgsOptions {
            armijo: 0.0,
            ..o.clone()
        },
        LbfgsOptions {
            wolfe: 1e-5,
            ..o.clone()
        },
        LbfgsOptions {
            wolfe: 1.0,
            ..o.clone()
        },
        LbfgsOptions {
            gradient_tolerance: f64::NAN,
            ..o.clone()
        },
        LbfgsOptions {
            energy_tolerance: -1.0,
            ..o.clone()
        },
        LbfgsOptions {
            max_line_search: 0,
            ..o.clone()
        },
        LbfgsOptions {
            max_evaluations: 0,
            ..o.clone()
        },
    ] {
        let e = minimize(quad, &[1.0], &bad).unwrap_err();
        assert!(matches!(e, OptimError::InvalidOption { .. }), "{e}");
        assert!(!e.to_string().is_empty());
    }
}

#[test]
fn memory_zero_is_steepest_descent_and_still_monotone() {
    let opts = LbfgsOptions {
        memory: 0,
        gradient_tolerance: 1e-8,
        energy_tolerance: 0.0,
        ..LbfgsOptions::default()
    };
    let r = minimize(quad, &[0.0; 4], &opts).unwrap();
    assert_eq!(r.stop, StopReason::GradientTolerance);
    assert!(max_diff(&r.x, &[2.0; 4]) < 1e-6, "{:?}", r.x);
    assert_strictly_decreasing(&r);
}

#[test]
fn history_is_serialisable_and_consistent() {
    let r = minimize(rosenbrock, &[-1.2, 1.0], &LbfgsOptions::default()).unwrap();
    let json = serde_json::to_string(&r.history).unwrap();
    assert!(json.contains("\"gradient_norm\""));
    for (k, h) in r.history.iter().enumerate() {
        assert_eq!(h.iteration, k);
    }
    assert!(r
        .history
        .windows(2)
        .all(|w| w[1].evaluations > w[0].evaluations && w[1].seconds >= w[0].seconds));
    assert_eq!(r.history.last().unwrap().evaluations, r.evaluations);
    assert!(r.seconds >= r.history.last().unwrap().seconds);
}
