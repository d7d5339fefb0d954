//! Central finite-difference check of an objective's gradient.

use crate::error::OptimError;

/// Analytic against numerical gradient at one point (see [`check_gradient`]).
#[derive(Clone, Debug)]
pub struct GradientCheck {
    /// The gradient written by the objective at `x`.
    pub analytic: Vec<f64>,
    /// Central differences `(E(x + h_i e_i) - E(x - h_i e_i)) / (2 h_i)`.
    pub numeric: Vec<f64>,
    /// `||analytic - numeric||_inf`.
    pub max_abs_error: f64,
    /// `||analytic - numeric||_inf / max(||analytic||_inf, ||numeric||_inf, f64::MIN_POSITIVE)`.
    pub relative_error: f64,
    /// Coordinate where `|analytic_i - numeric_i|` is largest.
    pub worst_index: usize,
}

/// Compares the gradient the objective writes at `x` with central differences of step
/// `h_i = step * max(1, |x_i|)`.
///
/// The objective has the calling convention of [`minimize`](crate::minimize) (gradient buffer
/// zeroed before each call, energy returned). The truncation error is `O(h^2)` for smooth
/// objectives; `step = 1e-6` is a good default in double precision. At a kink of a piecewise
/// smooth energy the check is meaningless — test at generic points. Non-finite energies give NaN
/// entries in `numeric` and NaN errors.
///
/// Cost: `2 n + 1` evaluations.
///
/// # Errors
/// [`OptimError::EmptyStart`] for an empty `x`, [`OptimError::NonFiniteStart`] for a non-finite
/// coordinate, [`OptimError::InvalidOption`] unless `step` is finite and `> 0`.
pub fn check_gradient<F>(
    mut objective: F,
    x: &[f64],
    step: f64,
) -> Result<GradientCheck, OptimError>
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
{
    if x.is_empty() {
        return Err(OptimError::EmptyStart);
    }
    if let Some((index, &value)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(OptimError::NonFiniteStart { index, value });
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(OptimError::InvalidOption {
            name: "step",
            value: step,
            requirement: "must be finite and > 0",
        });
    }
    let n = x.len();
    let mut analytic = vec![0.0; n];
    objective(x, &mut analytic);
    let mut scratch = vec![0.0; n];
    let mut xp = x.to_vec();
    let mut numeric = vec![0.0; n];
    for i in 0..n {
        let h = step * x[i].abs().max(1.0);
        xp[i] = x[i] + h;
        scratch.fill(0.0);
        let fp = objective(&xp, &mut scratch);
        xp[i] = x[i] - h;
        scratch.fill(0.0);
        let fm = objective(&xp, &mut scratch);
        xp[i] = x[i];
        numeric[i] = (fp - fm) / (2.0 * h);
    }
    let mut max_abs_error = 0.0_f64;
    let mut worst_index = 0;
    let (mut na, mut nn) = (0.0_f64, 0.0_f64);
    for i in 0..n {
        let e = (analytic[i] - numeric[i]).abs();
        if e > max_abs_error || e.is_nan() {
            max_abs_error = if max_abs_error.is_nan() {
                max_abs_error
            } else {
                e
            };
            worst_index = i;
        }
        na = na.max(analytic[i].abs());
        nn = nn.max(numeric[i].abs());
    }
    let relative_error = max_abs_error / na.max(nn).max(f64::MIN_POSITIVE);
    Ok(GradientCheck {
        analytic,
        numeric,
        max_abs_error,
        relative_error,
        worst_index,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detects_right_and_wrong_gradients() {
        let f = |x: &[f64], g: &mut [f64]| {
            g[0] = 2.0 * x[0] * x[1];
            g[1] = x[0] * x[0] + 3.0 * x[1] * x[1];
            x[0] * x[0] * x[1] + x[1].powi(3)
        };
        let ok = check_gradient(f, &[0.7, -1.3], 1e-6).unwrap();
        assert!(ok.relative_error < 1e-8, "{ok:?}");
        let wrong = |x: &[f64], g: &mut [f64]| {
            g[0] = 2.0 * x[0];
            g[1] = 0.0;
            x[0] * x[0] + x[1]
        };
        let bad = check_gradient(wrong, &[0.7, -1.3], 1e-6).unwrap();
        assert_eq!(bad.worst_index, 1);
        assert!((bad.max_abs_error - 1.0).abs() < 1e-6);
        assert!(check_gradient(f, &[], 1e-6).is_err());
        assert!(check_gradient(f, &[f64::NAN], 1e-6).is_err());
        assert!(check_gradient(f, &[1.0, 1.0], 0.0).is_err());
    }
}
