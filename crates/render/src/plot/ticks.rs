//! Axis ticks that cannot overflow or loop: round values in any finite range, with their labels
//! and their positions along the axis.
//!
//! plotters computes its own key points from `hi - lo`; when that difference overflows (the range
//! `[-1e308, 1e308]`) its loop never ends. The colour bar therefore draws on the unit interval and
//! takes its ticks from [`linear_ticks`], which works in a scale where nothing overflows.
//!
//! **Algorithm.** With `w = hi - lo` (its decimal exponent taken as `log10(hi/2 - lo/2) + log10 2`
//! when `w` itself overflows), candidate steps `s = c 10^e` with `c` in `{5, 2, 1}` are tried from
//! `10^floor(log10 w)` downwards; the first (largest) step giving at least `min_ticks` multiples
//! `k s` in `[lo, hi]` is taken (with `min_ticks <= 5`, at most 14 of them). A tick is `k s` for integer `k` from `ceil(lo / s)` to `floor(hi / s)`
//! (each factor finite, so the product is never a sum of overflowing terms), and its position is
//! [`crate::colormap::unit_position`]. When no step gives three distinct, distinctly labelled
//! ticks (a range a few units in the last place wide, or subnormal), the ticks are the two ends with
//! their shortest exact decimal forms. Cost `O(1)`: at most 63 candidate steps, at most
//! [`MAX_TICKS`] ticks.

use crate::colormap::unit_position;
use crate::RenderError;

/// Ticks of an axis over `[lo, hi]`: values in increasing order, their labels, and their positions
/// `(v - lo) / (hi - lo)` in `[0, 1]` along the axis. All three have the same length (at least 2).
#[derive(Debug, Clone, PartialEq)]
pub struct AxisTicks {
    /// Tick values, increasing, each in `[lo, hi]`.
    pub values: Vec<f64>,
    /// Positions in `[0, 1]`, increasing.
    pub positions: Vec<f64>,
    /// Labels, pairwise different.
    pub labels: Vec<String>,
}

/// Most ticks [`linear_ticks`] returns.
pub const MAX_TICKS: usize = 16;

/// Round ticks for a linear axis over `[lo, hi]` (see the module docs): `min_ticks` (clamped to
/// `2..=5`) to [`MAX_TICKS`] values `k s` with `s` in `{1, 2, 5} x 10^e`, labelled with the digits
/// the step needs; or, for a range too narrow to hold that many distinct round values, its two ends
/// labelled exactly.
///
/// # Errors
/// [`RenderError::InvalidInput`] unless `lo` and `hi` are finite with `lo < hi`.
pub fn linear_ticks(lo: f64, hi: f64, min_ticks: usize) -> Result<AxisTicks, RenderError> {
    let min_ticks = min_ticks.clamp(2, 5);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(RenderError::invalid(format!(
            "axis range [{lo}, {hi}]: needs finite ends with low < high"
        )));
    }
    let width_log10 = {
        let w = hi - lo;
        if w.is_finite() {
            w.log10()
        } else {
            (0.5 * hi - 0.5 * lo).log10() + std::f64::consts::LOG10_2
        }
    };
    let top = width_log10.floor() as i32;
    // From 10^top (at most 10 multiples in the range, at least 1) downwards; at most 20 decades.
    for e in (top - 20..=top).rev() {
        for c in [5.0, 2.0, 1.0] {
            let step = c * pow10(e);
            if !(step.is_finite() && step > 0.0) {
                continue;
            }
            let (k0, k1) = ((lo / step).ceil(), (hi / step).floor());
            if !(k0.is_finite() && k1.is_finite()) {
                continue;
            }
            let count = k1 - k0 + 1.0;
            if count < min_ticks as f64 {
                continue;
            }
            if count > MAX_TICKS as f64 {
                // Finer steps only give more ticks.
                return Ok(ends(lo, hi));
            }
            let values: Vec<f64> = (0..count as usize)
                .map(|i| (k0 + i as f64) * step)
                .filter(|v| v.is_finite() && *v >= lo && *v <= hi)
                .collect();
            let labels: Vec<String> = values.iter().map(|&v| step_label(v, step)).collect();
            let distinct =
                values.windows(2).all(|w| w[0] < w[1]) && labels.windows(2).all(|w| w[0] != w[1]);
            if values.len() >= min_ticks && distinct {
                let positions = values.iter().map(|&v| unit_position(v, lo, hi)).collect();
                return Ok(AxisTicks {
                    values,
                    positions,
                    labels,
                });
            }
            return Ok(ends(lo, hi));
        }
    }
    Ok(ends(lo, hi))
}

/// `10^e` correctly rounded (`powi` rounds at every squaring: `10f64.powi(308)` is not `1e308`).
fn pow10(e: i32) -> f64 {
    format!("1e{e}").parse().unwrap_or(0.0)
}

/// The two ends, labelled with their shortest exact decimal forms.
fn ends(lo: f64, hi: f64) -> AxisTicks {
    AxisTicks {
        values: vec![lo, hi],
        positions: vec![0.0, 1.0],
        labels: vec![exact_label(lo), exact_label(hi)],
    }
}

/// `v` (a multiple of `step`, up to rounding) with the digits `step` needs: fixed notation for
/// `1e-3 <= |v| < 1e5` or 0, else `m.mmme±x` with trailing zeros removed.
fn step_label(v: f64, step: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let step_exp = step.log10().floor() as i32;
    let a = v.abs();
    if (1e-3..1e5).contains(&a) && step_exp >= -9 {
        let decimals = (-step_exp).max(0) as usize;
        return trim_fixed(format!("{v:.decimals$}"));
    }
    let v_exp = a.log10().floor() as i32;
    let digits = (v_exp - step_exp).clamp(0, 16) as usize;
    trim_scientific(format!("{v:.digits$e}"))
}

/// The shortest decimal that reads back as `v`.
fn exact_label(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn trim_fixed(s: String) -> String {
    if s.contains('.') {
        let t = s.trim_end_matches('0').trim_end_matches('.');
        if t == "-0" {
            "0".into()
        } else {
            t.to_string()
        }
    } else {
        s
    }
}

fn trim_scientific(s: String) -> String {
    match s.split_once('e') {
        Some((m, e)) => format!("{}e{e}", trim_fixed(m.to_string())),
        None => s,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_ranges_get_round_ticks() {
        let t = linear_ticks(0.0, 1.0, 3).unwrap();
        assert_eq!(t.labels, ["0", "0.5", "1"]);
        assert_eq!(t.positions, [0.0, 0.5, 1.0]);
        let t = linear_ticks(0.0, 1.0, 4).unwrap();
        assert_eq!(t.labels, ["0", "0.2", "0.4", "0.6", "0.8", "1"]);
        let t = linear_ticks(-1.0, 2.0, 4).unwrap();
        assert_eq!(t.labels, ["-1", "0", "1", "2"]);
        let t = linear_ticks(0.13, 0.61, 3).unwrap();
        assert_eq!(t.labels, ["0.2", "0.4", "0.6"]);
        let t = linear_ticks(1000.0, 1001.0, 3).unwrap();
        assert_eq!(t.labels, ["1000", "1000.5", "1001"]);
        let t = linear_ticks(-1e308, 1e308, 3).unwrap();
        assert_eq!(t.labels, ["-1e308", "0", "1e308"]);
        assert_eq!(t.positions, [0.0, 0.5, 1.0]);
        let t = linear_ticks(-1e308, 1e308, 4).unwrap();
        assert_eq!(t.labels, ["-1e308", "-5e307", "0", "5e307", "1e308"]);
        assert_eq!(t.positions, [0.0, 0.25, 0.5, 0.75, 1.0]);
        let t = linear_ticks(-f64::MAX, f64::MAX, 5).unwrap();
        assert_eq!(
            t.labels,
            ["-1.5e308", "-1e308", "-5e307", "0", "5e307", "1e308", "1.5e308"]
        );
    }

    #[test]
    fn narrow_ranges_are_labelled_by_their_exact_ends() {
        let t = linear_ticks(1.0, 1.0 + f64::EPSILON, 3).unwrap();
        assert_eq!(t.labels, ["1", "1.0000000000000002"]);
        assert_eq!(t.positions, [0.0, 1.0]);
        let t = linear_ticks(0.0, 5e-324, 3).unwrap();
        assert_eq!(t.labels, ["0", "5e-324"]);
        assert!(linear_ticks(1.0, 1.0, 3).is_err());
        assert!(linear_ticks(f64::NAN, 1.0, 3).is_err());
        assert!(linear_ticks(0.0, f64::INFINITY, 3).is_err());
    }
}
