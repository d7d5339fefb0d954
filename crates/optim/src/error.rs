//! The error type of the optimisation layer.

use thiserror::Error;

/// Everything that can go wrong on user input in this crate.
///
/// Errors are reserved for inputs that make the problem ill-posed (a start point of the wrong length
/// or with NaN entries, malformed or inconsistent constraints, options outside their domain). What
/// happens *during* a run (a line search that cannot decrease the energy, a non-finite energy at the
/// start point, an exhausted budget) is not an error: it is the [`StopReason`](crate::StopReason) of
/// the returned [`LbfgsReport`](crate::LbfgsReport), which always carries the best point found.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum OptimError {
    /// The start point has no coordinates.
    #[error("the start point x0 is empty: there is nothing to optimise")]
    EmptyStart,
    /// A vector has the wrong number of entries.
    #[error("{what} has {found} entries but {expected} were expected")]
    DimensionMismatch {
        /// Which vector (e.g. `"x0"`, `"constraint row 3"`).
        what: String,
        /// The length required.
        expected: usize,
        /// The length given.
        found: usize,
    },
    /// A start-point coordinate is NaN or infinite.
    #[error("x0[{index}] is not finite ({value})")]
    NonFiniteStart {
        /// Index of the coordinate.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A constraint coefficient or right-hand side is NaN or infinite.
    #[error("constraint row {row}, {position} is not finite ({value})")]
    NonFiniteConstraint {
        /// Row of the constraint matrix `B` (0-based).
        row: usize,
        /// `"column j"` for a coefficient of `B`, `"right-hand side"` for `c`.
        position: String,
        /// The offending value.
        value: f64,
    },
    /// No constraint rows were given, so the dimension cannot be inferred.
    #[error("no constraint rows were given; use EqualityConstraints::none(dim) for an unconstrained problem")]
    NoConstraintRows,
    /// A constraint row is (numerically) a linear combination of the previous rows but its
    /// right-hand side is not the same combination of theirs: `{x : B x = c}` is empty.
    #[error(
        "constraint row {row} is a linear combination of the previous rows but its right-hand side \
         disagrees with theirs by {discrepancy:e} (allowed {allowed:e}): the constraints are inconsistent"
    )]
    InconsistentConstraints {
        /// Row of `B` at fault (0-based, in the order given).
        row: usize,
        /// `|c_row - (the value the previous rows force on b_row . x)|`.
        discrepancy: f64,
        /// The tolerance that was exceeded.
        allowed: f64,
    },
    /// An option is outside its domain.
    #[error("option {name} = {value} is invalid: {requirement}")]
    InvalidOption {
        /// Field of [`LbfgsOptions`](crate::LbfgsOptions) (or argument) at fault.
        name: &'static str,
        /// The value given (as `f64`; integers are converted).
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
}
