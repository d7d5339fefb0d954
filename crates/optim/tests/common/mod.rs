//! Test problems shared by the integration tests, with their gradients checked by central
//! differences, and a dense reference solver (faer) for quadratics.
#![allow(dead_code)]

use faer::linalg::solvers::Solve;
use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Extended (chained) Rosenbrock `sum_i 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2`, minimum 0 at 1.
pub fn rosenbrock(x: &[f64], g: &mut [f64]) -> f64 {
    let mut f = 0.0;
    for i in 0..x.len() - 1 {
        let a = x[i + 1] - x[i] * x[i];
        let b = 1.0 - x[i];
        f += 100.0 * a * a + b * b;
        g[i] += -400.0 * a * x[i] - 2.0 * b;
        g[i + 1] += 200.0 * a;
    }
    f
}

/// `E(x) = 1/2 x^T A x + b^T x` for a dense symmetric `A` (row-major `n x n`).
#[derive(Clone, Debug)]
pub struct Quadratic {
    pub n: usize,
    pub a: Vec<f64>,
    pub b: Vec<f64>,
}

impl Quadratic {
    pub fn eval(&self, x: &[f64], g: &mut [f64]) -> f64 {
        let n = self.n;
        let mut f = 0.0;
        for i in 0..n {
            let ax: f64 = (0..n).map(|j| self.a[i * n + j] * x[j]).sum();
            g[i] = ax + self.b[i];
            f += x[i] * (0.5 * ax + self.b[i]);
        }
        f
    }

    /// Random SPD `A = M M^T / n + shift I` and `b`, deterministic in `seed`.
    pub fn random(n: usize, shift: f64, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let m: Vec<f64> = (0..n * n).map(|_| rng.random_range(-1.0..1.0)).collect();
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            for j in 0..n {
                a[i * n + j] = (0..n).map(|k| m[i * n + k] * m[j * n + k]).sum::<f64>() / n as f64
                    + if i == j { shift } else { 0.0 };
            }
        }
        let b = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        Self { n, a, b }
    }

    /// `A = Q diag(lambda) Q^T` with a random orthogonal `Q` (Householder product) and
    /// eigenvalues spaced geometrically in `[1, condition]`.
    pub fn conditioned(n: usize, condition: f64, seed: u64) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let lambda: Vec<f64> = (0..n)
            .map(|i| condition.powf(i as f64 / (n - 1) as f64))
            .collect();
        // Start from diag(lambda), apply three random reflections H = I - 2 v v^T on both sides.
        let mut a = vec![0.0; n * n];
        for i in 0..n {
            a[i * n + i] = lambda[i];
        }
        for _ in 0..3 {
            let mut v: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            let nv = v.iter().map(|t| t * t).sum::<f64>().sqrt();
            v.iter_mut().for_each(|t| *t /= nv);
            // A <- H A H
            let av: Vec<f64> = (0..n)
                .map(|i| (0..n).map(|j| a[i * n + j] * v[j]).sum())
                .collect();
            let vav: f64 = (0..n).map(|i| v[i] * av[i]).sum();
            for i in 0..n {
                for j in 0..n {
                    a[i * n + j] +=
                        -2.0 * v[i] * av[j] - 2.0 * av[i] * v[j] + 4.0 * vav * v[i] * v[j];
                }
            }
        }
        let b = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
        Self { n, a, b }
    }

    /// The minimiser `-A^{-1} b` by a dense LU solve (faer).
    pub fn minimiser(&self) -> Vec<f64> {
        let n = self.n;
        let a = Mat::from_fn(n, n, |i, j| self.a[i * n + j]);
        let rhs = Mat::from_fn(n, 1, |i, _| -self.b[i]);
        let x = a.full_piv_lu().solve(&rhs);
        (0..n).map(|i| x[(i, 0)]).collect()
    }

    /// The KKT solution of `min E(x)` s.t. `B x = c`: `[A B^T; B 0] [x; l] = [-b; c]`.
    pub fn constrained_minimiser(&self, rows: &[Vec<f64>], rhs: &[f64]) -> Vec<f64> {
        let n = self.n;
        let r = rows.len();
        let k = Mat::from_fn(n + r, n + r, |i, j| match (i < n, j < n) {
            (true, true) => self.a[i * n + j],
            (true, false) => rows[j - n][i],
            (false, true) => rows[i - n][j],
            (false, false) => 0.0,
        });
        let v = Mat::from_fn(n + r, 1, |i, _| if i < n { -self.b[i] } else { rhs[i - n] });
        let x = k.full_piv_lu().solve(&v);
        (0..n).map(|i| x[(i, 0)]).collect()
    }
}

/// `max_i |a_i - b_i|`.
pub fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// Asserts that the energies of the history strictly decrease.
pub fn assert_strictly_decreasing(report: &tofu_optim::LbfgsReport) {
    for w in report.history.windows(2) {
        assert!(
            w[1].energy < w[0].energy,
            "energy increased or stalled at iteration {}: {} -> {}",
            w[1].iteration,
            w[0].energy,
            w[1].energy
        );
    }
    assert_eq!(report.history.len(), report.iterations + 1);
    assert_eq!(report.history.last().unwrap().energy, report.energy);
    assert!(report.energy <= report.initial_energy);
}

/// Central-difference check of an objective at `x`, asserting relative error below `tol`.
pub fn assert_gradient<F: FnMut(&[f64], &mut [f64]) -> f64>(f: F, x: &[f64], tol: f64) {
    let check = tofu_optim::check_gradient(f, x, 1e-6).unwrap();
    assert!(
        check.relative_error < tol,
        "gradient check failed: {check:?}"
    );
}
