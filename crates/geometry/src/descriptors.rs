//! Spectral point descriptors computed from a Laplace-Beltrami [`Eigenbasis`]: the heat kernel
//! signature (Sun, Ovsjanikov, Guibas 2009), the wave kernel signature (Aubry, Schlickewei,
//! Cremers 2011) and the wave kernel map of a landmark (as used by Nogneng and Ovsjanikov 2017).
//!
//! Every function validates its arguments and returns [`GeometryError::InvalidArgument`] instead of
//! panicking, so all of them return `Result`. Outputs are `n x T` matrices (one row per vertex, one
//! column per time or energy). The "nonzero" eigenvalues are those above `1e-9 lambda_max` (the
//! constant functions of each connected component are excluded from the WKS sums).
// Negated comparisons are deliberate: they treat NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::eigen::Eigenbasis;
use crate::GeometryError;
use faer::Mat;
use rayon::prelude::*;

/// How a descriptor depends on the size of the shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Scaling {
    /// The descriptor of the shape as it is.
    #[default]
    AsIs,
    /// The descriptor of the shape scaled to unit total area, computed without rescaling the mesh:
    /// with `S` the total area (sum of the mass), scaling by `1 / sqrt(S)` turns eigenvalues into
    /// `lambda S` and mass-normalised eigenvectors into `phi sqrt(S)`. The customary HKS time
    /// `t = 0.01` (and the usual times in the literature) refer to unit-area shapes.
    UnitArea,
}

fn invalid(msg: String) -> GeometryError {
    GeometryError::InvalidArgument(msg)
}

/// `1e-9 lambda_max`: eigenvalues at or below it are zero up to rounding (the constant mode).
fn zero_threshold(basis: &Eigenbasis) -> f64 {
    1e-9 * basis
        .eigenvalues
        .iter()
        .fold(0.0f64, |m, &l| m.max(l.abs()))
}

/// Index of the first eigenvalue above `1e-9 lambda_max`.
fn first_nonzero(basis: &Eigenbasis) -> Result<usize, GeometryError> {
    let zero = zero_threshold(basis);
    basis
        .eigenvalues
        .iter()
        .position(|&l| l > zero)
        .ok_or_else(|| invalid("the basis has no nonzero eigenvalue".into()))
}

/// The most values (`n x` energies) a WKS may have: 2^28 f64, 2 GiB.
pub const MAX_SIGNATURE_VALUES: usize = 1 << 28;

/// The range of the WKS bandwidth `sigma`: within it `2 sigma^2` and the squared distances
/// `(e - log lambda)^2` of the grid's energies (which lie within `2 sigma` of the log-spectrum)
/// are finite, normal numbers, so every Gaussian weight is a number, not NaN.
pub const WKS_SIGMA_RANGE: (f64, f64) = (1e-150, 1e150);

/// The heat kernel signature `HKS(x, t) = sum_i exp(-lambda_i t) phi_i(x)^2` over the `k` basis
/// functions, `n x times.len()`; with [`Scaling::UnitArea`] `lambda_i -> lambda_i S` and
/// `phi_i -> phi_i sqrt(S)`. Eigenvalues below `1e-9 lambda_max` (the constant mode, zero up to
/// rounding) count as exactly zero, so that at large `t` the HKS tends to `phi_0(x)^2` (1 on unit
/// area) whatever the sign of the rounding. Cost `O(n k T)`.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `times` is empty or a time is not positive and finite.
pub fn hks(basis: &Eigenbasis, times: &[f64], scaling: Scaling) -> Result<Mat<f64>, GeometryError> {
    if times.is_empty() {
        return Err(invalid("hks: no times given".into()));
    }
    if let Some((i, t)) = times
        .iter()
        .enumerate()
        .find(|(_, t)| !(**t > 0.0 && t.is_finite()))
    {
        return Err(invalid(format!(
            "hks: time {i} is {t}, times must be positive and finite"
        )));
    }
    let (ls, ps) = match scaling {
        Scaling::AsIs => (1.0, 1.0),
        Scaling::UnitArea => {
            let s = basis.area();
            (s, s)
        }
    };
    // weights[t][i] = exp(-lambda_i ls t)
    let zero = zero_threshold(basis);
    let weights: Vec<Vec<f64>> = times
        .iter()
        .map(|&t| {
            basis
                .eigenvalues
                .iter()
                // The constant mode's eigenvalue is zero up to rounding (about +-1e-15): a
                // negative one would grow like exp(|l| t) at large t and a positive one decay,
                // so those at or below the zero threshold count as exactly zero.
                .map(|&l| {
                    let l = if l <= zero { 0.0 } else { l };
                    (-l * ls * t).exp()
                })
                .collect()
        })
        .collect();
    Ok(kernel_signature(basis, &weights, ps))
}

/// `out[x, t] = scale * sum_i weights[t][i] phi_i(x)^2`, rows in parallel (deterministic).
fn kernel_signature(basis: &Eigenbasis, weights: &[Vec<f64>], scale: f64) -> Mat<f64> {
    let n = basis.n();
    let phi = basis.vectors.as_ref();
    let rows: Vec<Vec<f64>> = (0..n)
        .into_par_iter()
        .map(|x| {
            let sq: Vec<f64> = (0..basis.k()).map(|i| phi[(x, i)] * phi[(x, i)]).collect();
            weights
                .iter()
                .map(|w| scale * w.iter().zip(&sq).map(|(a, b)| a * b).sum::<f64>())
                .collect()
        })
        .collect();
    Mat::from_fn(n, weights.len(), |x, t| rows[x][t])
}

/// `count` times log-spaced from `4 ln 10 / lambda_max` to `4 ln 10 / lambda_1` (`lambda_1` the
/// first nonzero eigenvalue), ascending, for [`Scaling::AsIs`]; the equivalent times for
/// [`Scaling::UnitArea`] are these divided by the area `S`. `count == 1` gives the smallest time.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `count == 0` or the basis has fewer than two distinct
/// nonzero eigenvalues.
pub fn hks_log_times(basis: &Eigenbasis, count: usize) -> Result<Vec<f64>, GeometryError> {
    if count == 0 {
        return Err(invalid("hks_log_times: count must be >= 1".into()));
    }
    let first = first_nonzero(basis)?;
    let l1 = basis.eigenvalues[first];
    let lmax = *basis.eigenvalues.last().expect("a basis has k >= 1");
    if !(lmax > l1) {
        return Err(invalid(
            "hks_log_times: need two distinct nonzero eigenvalues".into(),
        ));
    }
    let (t0, t1) = ((4.0 * 10f64.ln() / lmax).ln(), (4.0 * 10f64.ln() / l1).ln());
    Ok((0..count)
        .map(|i| {
            let a = if count == 1 {
                0.0
            } else {
                i as f64 / (count - 1) as f64
            };
            (t0 + a * (t1 - t0)).exp()
        })
        .collect())
}

/// The energies and bandwidth of a wave kernel signature.
///
/// With `e_min = log lambda_1`, `e_max = log lambda_{k-1}` (over the nonzero eigenvalues) and
/// `sigma = sigma_factor (e_max - e_min) / n_energies`, the grid is `n_energies` values linearly
/// spaced from `lo` to `hi`, where
/// * [`WksGrid::full`]: `lo = e_min`, `hi = e_max` (one energy: the midpoint);
/// * [`WksGrid::shrunk`]: `lo = e_min + 2 sigma`, `hi = e_max - 2 sigma`, the grid of Aubry et al.'s
///   code and of pyFM's `auto_WKS`. With `sigma_factor = 7` and 20 energies, `4 sigma` exceeds the
///   range, so the bounds cross and the grid runs *downwards* over the middle 40% of the
///   log-spectrum — pyFM does exactly this, and its descriptors (and maps) are matched that way.
#[derive(Debug, Clone, PartialEq)]
pub struct WksGrid {
    /// The energies `e`.
    pub energies: Vec<f64>,
    /// The Gaussian bandwidth `sigma`.
    pub sigma: f64,
    first: usize,
}

impl WksGrid {
    /// The grid over the whole log-spectrum.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `n_energies == 0`, `sigma_factor` is not positive and
    /// finite, the basis has fewer than two distinct nonzero eigenvalues, or `sigma` falls outside
    /// [`WKS_SIGMA_RANGE`].
    pub fn full(
        basis: &Eigenbasis,
        n_energies: usize,
        sigma_factor: f64,
    ) -> Result<Self, GeometryError> {
        Self::new(basis, n_energies, sigma_factor, false)
    }

    /// The grid shrunk by `2 sigma` at each end (see the type's docs).
    ///
    /// # Errors
    /// As [`WksGrid::full`].
    pub fn shrunk(
        basis: &Eigenbasis,
        n_energies: usize,
        sigma_factor: f64,
    ) -> Result<Self, GeometryError> {
        Self::new(basis, n_energies, sigma_factor, true)
    }

    fn new(
        basis: &Eigenbasis,
        n_energies: usize,
        sigma_factor: f64,
        shrink: bool,
    ) -> Result<Self, GeometryError> {
        if n_energies == 0 {
            return Err(invalid("wks: n_energies must be >= 1".into()));
        }
        // The signature is an n x n_energies matrix: refuse what could not be allocated rather
        // than run out of memory on it.
        if n_energies.saturating_mul(basis.n()) > MAX_SIGNATURE_VALUES {
            return Err(invalid(format!(
                "wks: {n_energies} energies on {} vertices make more than {MAX_SIGNATURE_VALUES} \
                 values (2 GiB); ask for fewer energies",
                basis.n()
            )));
        }
        if !(sigma_factor > 0.0 && sigma_factor.is_finite()) {
            return Err(invalid(format!(
                "wks: sigma_factor must be positive and finite, got {sigma_factor}"
            )));
        }
        let first = first_nonzero(basis)?;
        let e_min = basis.eigenvalues[first].ln();
        let e_max = basis.eigenvalues.last().expect("k >= 1").ln();
        if !(e_max > e_min) {
            return Err(invalid("wks: need two distinct nonzero eigenvalues".into()));
        }
        let sigma = sigma_factor * (e_max - e_min) / n_energies as f64;
        let (s_lo, s_hi) = WKS_SIGMA_RANGE;
        if !(sigma >= s_lo && sigma <= s_hi) {
            return Err(invalid(format!(
                "wks: the bandwidth sigma = sigma_factor {sigma_factor:e} x log-spectrum width \
                 {:.3} / {n_energies} energies = {sigma:e} is outside [{s_lo:e}, {s_hi:e}], \
                 where its Gaussian can be evaluated; choose another sigma factor",
                e_max - e_min
            )));
        }
        let (lo, hi) = if shrink {
            (e_min + 2.0 * sigma, e_max - 2.0 * sigma)
        } else {
            (e_min, e_max)
        };
        let energies = (0..n_energies)
            .map(|i| {
                if n_energies == 1 {
                    0.5 * (lo + hi)
                } else {
                    lo + (hi - lo) * i as f64 / (n_energies - 1) as f64
                }
            })
            .collect();
        Ok(WksGrid {
            energies,
            sigma,
            first,
        })
    }
}

/// The WKS on a given grid (see [`WksGrid`]), `n x grid.energies.len()`. Cost `O(n k E)`.
pub fn wks_on_grid(basis: &Eigenbasis, grid: &WksGrid) -> Mat<f64> {
    let w = wks_weights(basis, &grid.energies, grid.sigma, grid.first);
    kernel_signature(basis, &w, 1.0)
}

/// The wave kernel map of `landmark` on a given grid (see [`WksGrid`] and [`wave_kernel_map`]).
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `landmark >= n`.
pub fn wave_kernel_map_on_grid(
    basis: &Eigenbasis,
    landmark: usize,
    grid: &WksGrid,
) -> Result<Mat<f64>, GeometryError> {
    wave_kernel_map_weights(basis, landmark, &grid.energies, grid.sigma, grid.first)
}

/// Normalised Gaussian weights `C_e exp(-(e - log lambda_i)^2 / (2 sigma^2))` over the nonzero
/// eigenvalues (0 for the others), one row per energy. When every exponential underflows (a
/// `sigma` far below the spacing of the log-eigenvalues), the same weights are computed as
/// `exp(-(d_i^2 - d_min^2) / (2 sigma^2))` normalised, `d_i = e - log lambda_i`, which is equal in
/// exact arithmetic and keeps the nearest eigenvalues' weights at 1 instead of dividing 0 by 0.
/// `sigma` is within [`WKS_SIGMA_RANGE`].
fn wks_weights(basis: &Eigenbasis, energies: &[f64], sigma: f64, first: usize) -> Vec<Vec<f64>> {
    let two_s2 = 2.0 * sigma * sigma;
    energies
        .iter()
        .map(|&e| {
            let d2: Vec<f64> = basis
                .eigenvalues
                .iter()
                .map(|&l| (e - l.ln()).powi(2))
                .collect();
            let weights = |shift: f64| -> Vec<f64> {
                d2.iter()
                    .enumerate()
                    .map(|(i, &d)| {
                        if i < first {
                            0.0
                        } else {
                            (-(d - shift) / two_s2).exp()
                        }
                    })
                    .collect()
            };
            let mut w = weights(0.0);
            let mut c: f64 = w.iter().sum();
            if !(c > 0.0 && c.is_finite()) {
                let nearest = d2[first..].iter().copied().fold(f64::INFINITY, f64::min);
                w = weights(nearest);
                c = w.iter().sum();
            }
            for x in &mut w {
                *x /= c;
            }
            w
        })
        .collect()
}

/// The wave kernel signature `WKS(x, e) = C_e sum_{i >= 1} phi_i(x)^2 exp(-(e - log lambda_i)^2 /
/// (2 sigma^2))`, `C_e = 1 / sum_{i >= 1} exp(-(e - log lambda_i)^2 / (2 sigma^2))`, `n x n_energies`.
/// The energies are `n_energies` values linearly spaced in `[log lambda_1, log lambda_{k-1}]` (not
/// shrunk at the ends; one energy is the midpoint), `sigma = sigma_factor (e_max - e_min) /
/// n_energies` (Aubry et al. use `sigma_factor = 7`), and `i` runs over the nonzero eigenvalues.
/// Cost `O(n k E)`.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `n_energies == 0`, `sigma_factor` is not positive and
/// finite, the basis has fewer than two distinct nonzero eigenvalues, or `sigma` falls outside
/// [`WKS_SIGMA_RANGE`].
pub fn wks(
    basis: &Eigenbasis,
    n_energies: usize,
    sigma_factor: f64,
) -> Result<Mat<f64>, GeometryError> {
    Ok(wks_on_grid(
        basis,
        &WksGrid::full(basis, n_energies, sigma_factor)?,
    ))
}

/// The wave kernel map of vertex `landmark`: `WKM(x, e) = C_e sum_{i >= 1} phi_i(x) phi_i(l)
/// exp(-(e - log lambda_i)^2 / (2 sigma^2))` with the energies and `sigma` of [`wks`],
/// `n x n_energies`. Cost `O(n k E)`.
///
/// # Errors
/// As [`wks`], and [`GeometryError::InvalidArgument`] if `landmark >= n`.
pub fn wave_kernel_map(
    basis: &Eigenbasis,
    landmark: usize,
    n_energies: usize,
    sigma_factor: f64,
) -> Result<Mat<f64>, GeometryError> {
    let grid = WksGrid::full(basis, n_energies, sigma_factor)?;
    wave_kernel_map_on_grid(basis, landmark, &grid)
}

fn wave_kernel_map_weights(
    basis: &Eigenbasis,
    landmark: usize,
    energies: &[f64],
    sigma: f64,
    first: usize,
) -> Result<Mat<f64>, GeometryError> {
    if landmark >= basis.n() {
        return Err(invalid(format!(
            "wave_kernel_map: landmark {landmark} is not a vertex (n = {})",
            basis.n()
        )));
    }
    let w = wks_weights(basis, energies, sigma, first);
    let phi = basis.vectors.as_ref();
    let at_l: Vec<f64> = (0..basis.k()).map(|i| phi[(landmark, i)]).collect();
    let n = basis.n();
    let rows: Vec<Vec<f64>> = (0..n)
        .into_par_iter()
        .map(|x| {
            let prod: Vec<f64> = (0..basis.k()).map(|i| phi[(x, i)] * at_l[i]).collect();
            w.iter()
                .map(|we| we.iter().zip(&prod).map(|(a, b)| a * b).sum::<f64>())
                .collect()
        })
        .collect();
    Ok(Mat::from_fn(n, energies.len(), |x, e| rows[x][e]))
}

/// Scales every column `d` of `desc` (`n x T`) to unit A-norm, `d / sqrt(sum_x mass_x d_x^2)`;
/// an all-zero column is left as it is. Cost `O(n T)`.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `mass.len() != desc.nrows()`.
pub fn normalize_columns(desc: &mut Mat<f64>, mass: &[f64]) -> Result<(), GeometryError> {
    if mass.len() != desc.nrows() {
        return Err(invalid(format!(
            "normalize_columns: {} masses for {} rows",
            mass.len(),
            desc.nrows()
        )));
    }
    for c in 0..desc.ncols() {
        let norm: f64 = (0..desc.nrows())
            .map(|x| mass[x] * desc[(x, c)] * desc[(x, c)])
            .sum::<f64>()
            .sqrt();
        if norm > 0.0 {
            for x in 0..desc.nrows() {
                desc[(x, c)] /= norm;
            }
        }
    }
    Ok(())
}
