//! The error type of the functional-maps layer.

use thiserror::Error;

/// What can go wrong on user input in this crate.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum FmapError {
    /// A geometry operation failed (basis, descriptors, geodesics).
    #[error(transparent)]
    Geometry(#[from] tofu_geometry::GeometryError),
    /// Shapes of inputs disagree (a map of the wrong length, a matrix of the wrong size...).
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// An argument is outside its domain (an index out of range, k larger than the basis...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A numerical method failed.
    #[error("numerical failure: {0}")]
    Numerical(String),
}
