//! Spectral descriptors from a basis: `hks`, `wks`.

use crate::convert::{check_finite, f64_array, geometry_err, mat_to_array, value_error};
use crate::mesh::basis_from_arrays;
use numpy::PyArray2;
use pyo3::prelude::*;
use tofu_geometry::descriptors::{hks as hks_lib, wks as wks_lib, Scaling};

/// The bandwidth factor of `tofu descriptor --wks N` (Aubry, Schlickewei and Cremers 2011).
pub const WKS_SIGMA_FACTOR: f64 = 7.0;

/// Heat kernel signature HKS(x, t) = sum_i exp(-lambda_i t) phi_i(x)^2 over the given basis.
///
/// With unit_area=True (the default, as `tofu descriptor --hks`), the signature of the shape
/// scaled to unit area, computed without rescaling: lambda_i -> lambda_i S, phi_i -> phi_i sqrt(S)
/// with S = sum(mass); the customary t = 0.01 refers to unit-area shapes. Eigenvalues below
/// 1e-9 max|lambda| (the constant mode) count as exactly zero.
///
/// Args:
///     evals: eigenvalues, ascending, shape (k,).
///     evecs: mass-orthonormal eigenvectors as columns, shape (n, k).
///     mass: lumped mass, shape (n,) (its sum is the area).
///     times: positive times, shape (T,) (a single number is one time).
///     unit_area: scale the shape to unit area first (False: the shape as it is).
///
/// Returns:
///     float64 array of shape (n, T).
///
/// Raises:
///     ValueError: mismatched shapes, non-finite values, descending eigenvalues, a time that is
///         not positive and finite.
#[pyfunction]
#[pyo3(signature = (evals, evecs, mass, times, unit_area = true))]
pub fn hks<'py>(
    py: Python<'py>,
    evals: &Bound<'py, PyAny>,
    evecs: &Bound<'py, PyAny>,
    mass: &Bound<'py, PyAny>,
    times: &Bound<'py, PyAny>,
    unit_area: bool,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let basis = basis_from_arrays(evals, evecs, Some(mass))?;
    let t = f64_array(times, "times")?;
    if t.shape().len() > 1 {
        return Err(value_error(format!(
            "times: expected a number or an array of shape (T,), got shape {}",
            crate::convert::shape_str(t.shape())
        )));
    }
    let times = t.as_slice().to_vec();
    check_finite(&times, "times", 1)?;
    let scaling = if unit_area {
        Scaling::UnitArea
    } else {
        Scaling::AsIs
    };
    let m = py
        .detach(|| hks_lib(&basis, &times, scaling))
        .map_err(geometry_err)?;
    mat_to_array(py, &m)
}

/// Wave kernel signature (Aubry, Schlickewei and Cremers 2011) over the given basis.
///
/// WKS(x, e) = C_e sum_{i >= 1} phi_i(x)^2 exp(-(e - log lambda_i)^2 / (2 sigma^2)), with
/// C_e = 1 / sum_{i >= 1} exp(-(e - log lambda_i)^2 / (2 sigma^2)), i over the nonzero eigenvalues
/// (above 1e-9 max|lambda|). The n_energies energies are spread linearly over
/// [log lambda_1, log lambda_{k-1}] and sigma = sigma_factor (e_max - e_min) / n_energies, as
/// `tofu descriptor --wks N` (sigma_factor 7). The mass is not needed.
///
/// Args:
///     evals: eigenvalues, ascending, shape (k,).
///     evecs: eigenvectors as columns, shape (n, k).
///     n_energies: number of energies, >= 1.
///     sigma_factor: bandwidth factor, positive.
///
/// Returns:
///     float64 array of shape (n, n_energies).
///
/// Raises:
///     ValueError: mismatched shapes, non-finite values, n_energies < 1, sigma_factor not
///         positive, fewer than two distinct nonzero eigenvalues.
#[pyfunction]
#[pyo3(signature = (evals, evecs, n_energies, sigma_factor = WKS_SIGMA_FACTOR))]
pub fn wks<'py>(
    py: Python<'py>,
    evals: &Bound<'py, PyAny>,
    evecs: &Bound<'py, PyAny>,
    n_energies: i64,
    sigma_factor: f64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let basis = basis_from_arrays(evals, evecs, None)?;
    let e = crate::mesh::count(n_energies, "n_energies")?;
    let m = py
        .detach(|| wks_lib(&basis, e, sigma_factor))
        .map_err(geometry_err)?;
    mat_to_array(py, &m)
}
