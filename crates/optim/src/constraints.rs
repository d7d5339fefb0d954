//! Linear equality constraints `{x : B x = c}` and the orthogonal projections onto them.
//!
//! `B` is `r x n`, given by its rows. [`EqualityConstraints::new`] orthonormalises the rows by
//! modified Gram-Schmidt with one full reorthogonalisation ("twice is enough", Giraud, Langou,
//! Rozložník 2005), carrying the right-hand side along, so that the affine set becomes
//! `{x : Q x = d}` with `Q` (`k x n`, `k = rank B`) having orthonormal rows. Then
//!
//! * projection of a point: `x <- x - Q^T (Q x - d)`,
//! * projection of a direction onto `null(B)`: `v <- v - Q^T (Q v)`,
//!
//! each applied twice (the second pass removes the rounding left by the first), `4 k n` flops per
//! pass, no allocation beyond `k` scratch floats.
//!
//! A row whose component orthogonal to the previous rows is at most `tolerance * ||b_i||_2` is
//! *dependent*. It is dropped if its right-hand side agrees with the value the previous rows force,
//! `|c_i - sum_j (b_i . q_j) d_j| <= tolerance * (|c_i| + ||b_i||_2 ||d||_2)`
//! (`||d||_2` is the norm of the minimum-norm feasible point), and it makes the constraints
//! inconsistent otherwise. The default tolerance is `1e-10`.

use crate::error::OptimError;
use crate::memory::dot;

/// Default relative tolerance for dependent rows and their consistency.
pub const DEFAULT_CONSTRAINT_TOLERANCE: f64 = 1e-10;

/// The affine set `{x in R^n : B x = c}`, with its orthonormalised description cached.
///
/// Build once with [`EqualityConstraints::new`] (cost `O(r^2 n)`), then project as often as needed
/// (`O(k n)` each). Storage: the original rows (for [`residual`](Self::residual)) and `Q`,
/// `(r + k) n` floats.
#[derive(Clone, Debug)]
pub struct EqualityConstraints {
    dim: usize,
    /// Original rows of `B`, row-major `r x n`.
    rows: Vec<f64>,
    rhs: Vec<f64>,
    /// Orthonormal rows `Q`, row-major `k x n`.
    q: Vec<f64>,
    /// Right-hand side in the orthonormal description, `Q x = d`.
    d: Vec<f64>,
    dropped: Vec<usize>,
}

impl EqualityConstraints {
    /// Builds `{x : B x = c}` from the rows of `B` and `c`, with the default tolerance `1e-10`
    /// for dependent rows (see the module docs).
    ///
    /// # Errors
    /// * [`OptimError::NoConstraintRows`] if `rows` is empty (use [`EqualityConstraints::none`]);
    /// * [`OptimError::DimensionMismatch`] if `rhs.len() != rows.len()`, a row is empty, or the rows
    ///   differ in length;
    /// * [`OptimError::NonFiniteConstraint`] for a NaN or infinite coefficient or right-hand side;
    /// * [`OptimError::InconsistentConstraints`] if a dependent row contradicts the previous ones.
    pub fn new(rows: Vec<Vec<f64>>, rhs: Vec<f64>) -> Result<Self, OptimError> {
        Self::with_tolerance(rows, rhs, DEFAULT_CONSTRAINT_TOLERANCE)
    }

    /// As [`EqualityConstraints::new`], with an explicit relative `tolerance` in `[0, 1)` for
    /// dependent rows and their consistency.
    ///
    /// # Errors
    /// Those of [`new`](Self::new), and [`OptimError::InvalidOption`] for a tolerance outside
    /// `[0, 1)`.
    pub fn with_tolerance(
        rows: Vec<Vec<f64>>,
        rhs: Vec<f64>,
        tolerance: f64,
    ) -> Result<Self, OptimError> {
        if !(tolerance.is_finite() && (0.0..1.0).contains(&tolerance)) {
            return Err(OptimError::InvalidOption {
                name: "tolerance",
                value: tolerance,
                requirement: "must satisfy 0 <= tolerance < 1",
            });
        }
        if rows.is_empty() {
            return Err(OptimError::NoConstraintRows);
        }
        if rhs.len() != rows.len() {
            return Err(OptimError::DimensionMismatch {
                what: "constraint right-hand side c".into(),
                expected: rows.len(),
                found: rhs.len(),
            });
        }
        let n = rows[0].len();
        if n == 0 {
            return Err(OptimError::DimensionMismatch {
                what: "constraint row 0".into(),
                expected: 1,
                found: 0,
            });
        }
        for (i, row) in rows.iter().enumerate() {
            if row.len() != n {
                return Err(OptimError::DimensionMismatch {
                    what: format!("constraint row {i}"),
                    expected: n,
                    found: row.len(),
                });
            }
            if let Some((j, v)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
                return Err(OptimError::NonFiniteConstraint {
                    row: i,
                    position: format!("column {j}"),
                    value: *v,
                });
            }
            if !rhs[i].is_finite() {
                return Err(OptimError::NonFiniteConstraint {
                    row: i,
                    position: "right-hand side".into(),
                    value: rhs[i],
                });
            }
        }

        let mut q: Vec<f64> = Vec::with_capacity(rows.len().min(n) * n);
        let mut d: Vec<f64> = Vec::new();
        let mut dropped = Vec::new();
        let mut w = vec![0.0; n];
        for (i, row) in rows.iter().enumerate() {
            w.copy_from_slice(row);
            let mut ci = rhs[i];
            let norm_b = dot(row, row).sqrt();
            // Two passes of modified Gram-Schmidt against the accepted rows.
            for _ in 0..2 {
                for (qj, dj) in q.chunks_exact(n).zip(&d) {
                    let p = dot(qj, &w);
                    w.iter_mut().zip(qj).for_each(|(wi, qi)| *wi -= p * qi);
                    ci -= p * dj;
                }
            }
            let norm_w = dot(&w, &w).sqrt();
            if norm_w <= tolerance * norm_b || norm_w == 0.0 {
                let d_norm = dot(&d, &d).sqrt();
                let allowed = tolerance * (rhs[i].abs() + norm_b * d_norm);
                if ci.abs() > allowed {
                    return Err(OptimError::InconsistentConstraints {
                        row: i,
                        discrepancy: ci.abs(),
                        allowed,
                    });
                }
                dropped.push(i);
                continue;
            }
            q.extend(w.iter().map(|v| v / norm_w));
            d.push(ci / norm_w);
        }
        Ok(Self {
            dim: n,
            rows: rows.into_iter().flatten().collect(),
            rhs,
            q,
            d,
            dropped,
        })
    }

    /// No constraint at all on `R^dim` (`B` has no rows): every projection is the identity.
    pub fn none(dim: usize) -> Self {
        Self {
            dim,
            rows: Vec::new(),
            rhs: Vec::new(),
            q: Vec::new(),
            d: Vec::new(),
            dropped: Vec::new(),
        }
    }

    /// Dimension `n` of the space.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Number `r` of rows given.
    pub fn num_rows(&self) -> usize {
        self.rhs.len()
    }

    /// Rank `k` of `B` (rows given minus rows dropped as dependent); the affine set has
    /// dimension `n - k`.
    pub fn rank(&self) -> usize {
        self.d.len()
    }

    /// Indices (in the order given) of the rows dropped as consistent linear combinations of the
    /// previous ones.
    pub fn dropped_rows(&self) -> &[usize] {
        &self.dropped
    }

    /// The orthonormal rows `Q` (`rank() x dim()`, row-major) with `{B x = c} = {Q x = d}`.
    pub fn orthonormal_rows(&self) -> &[f64] {
        &self.q
    }

    fn check_len(&self, what: &str, len: usize) -> Result<(), OptimError> {
        if len == self.dim {
            Ok(())
        } else {
            Err(OptimError::DimensionMismatch {
                what: what.into(),
                expected: self.dim,
                found: len,
            })
        }
    }

    /// Orthogonal projection of `x` onto `{B x = c}`: `x <- x - Q^T (Q x - d)`, applied twice.
    /// Cost `8 k n` flops.
    ///
    /// # Panics
    /// If `x.len() != self.dim()` (a programming error, like `copy_from_slice`);
    /// [`try_project_point`](Self::try_project_point) returns an error instead.
    pub fn project_point(&self, x: &mut [f64]) {
        assert_eq!(x.len(), self.dim, "project_point: wrong length");
        self.project_impl(x, true);
    }

    /// As [`project_point`](Self::project_point), with a length check.
    ///
    /// # Errors
    /// [`OptimError::DimensionMismatch`] if `x.len() != self.dim()`.
    pub fn try_project_point(&self, x: &mut [f64]) -> Result<(), OptimError> {
        self.check_len("point", x.len())?;
        self.project_impl(x, true);
        Ok(())
    }

    /// Orthogonal projection of `v` onto the null space of `B`: `v <- v - Q^T (Q v)`, applied
    /// twice. Cost `8 k n` flops.
    ///
    /// # Panics
    /// If `v.len() != self.dim()`; [`try_project_direction`](Self::try_project_direction)
    /// returns an error instead.
    pub fn project_direction(&self, v: &mut [f64]) {
        assert_eq!(v.len(), self.dim, "project_direction: wrong length");
        self.project_impl(v, false);
    }

    /// As [`project_direction`](Self::project_direction), with a length check.
    ///
    /// # Errors
    /// [`OptimError::DimensionMismatch`] if `v.len() != self.dim()`.
    pub fn try_project_direction(&self, v: &mut [f64]) -> Result<(), OptimError> {
        self.check_len("direction", v.len())?;
        self.project_impl(v, false);
        Ok(())
    }

    fn project_impl(&self, x: &mut [f64], affine: bool) {
        let n = self.dim;
        if n == 0 || self.d.is_empty() {
            return;
        }
        for _ in 0..2 {
            for (qj, dj) in self.q.chunks_exact(n).zip(&self.d) {
                // Sequential (modified Gram-Schmidt style) removal, robust to a slightly
                // non-orthonormal Q.
                let p = dot(qj, x) - if affine { *dj } else { 0.0 };
                x.iter_mut().zip(qj).for_each(|(xi, qi)| *xi -= p * qi);
            }
        }
    }

    /// Residual `||B x - c||_inf` with the rows as given (dropped rows included). Cost `2 r n`.
    ///
    /// # Panics
    /// If `x.len() != self.dim()`; [`try_residual`](Self::try_residual) returns an error instead.
    pub fn residual(&self, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.dim, "residual: wrong length");
        self.residual_impl(x, false)
    }

    /// As [`residual`](Self::residual), with a length check.
    ///
    /// # Errors
    /// [`OptimError::DimensionMismatch`] if `x.len() != self.dim()`.
    pub fn try_residual(&self, x: &[f64]) -> Result<f64, OptimError> {
        self.check_len("point", x.len())?;
        Ok(self.residual_impl(x, false))
    }

    /// Scale-free residual `max_i |b_i . x - c_i| / max(1, |c_i| + sum_j |b_ij x_j|)`: the
    /// residual relative to the size of the terms summed, which rounding cannot push below about
    /// `n * 2^-53` whatever the magnitude of the coefficients.
    ///
    /// # Panics
    /// If `x.len() != self.dim()`.
    pub fn scaled_residual(&self, x: &[f64]) -> f64 {
        assert_eq!(x.len(), self.dim, "scaled_residual: wrong length");
        self.residual_impl(x, true)
    }

    fn residual_impl(&self, x: &[f64], scaled: bool) -> f64 {
        let n = self.dim;
        if n == 0 {
            return 0.0;
        }
        self.rows
            .chunks_exact(n)
            .zip(&self.rhs)
            .map(|(b, c)| {
                let r = (dot(b, x) - c).abs();
                if scaled {
                    let size: f64 =
                        c.abs() + b.iter().zip(x).map(|(bi, xi)| (bi * xi).abs()).sum::<f64>();
                    r / size.max(1.0)
                } else {
                    r
                }
            })
            .fold(0.0, f64::max)
    }
}
