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
