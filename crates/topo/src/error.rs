//! The error type of the topological-optimisation layer.

use thiserror::Error;

/// What can go wrong in a topological optimisation: the lower layers' errors, or bad arguments.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum TopoError {
    /// A persistence computation or diagram distance rejected its input.
    #[error(transparent)]
    Persistence(#[from] tofu_persistence::PersistenceError),
    /// A mesh or basis operation failed.
    #[error(transparent)]
    Geometry(#[from] tofu_geometry::GeometryError),
    /// The optimiser rejected its input.
    #[error(transparent)]
    Optim(#[from] tofu_optim::OptimError),
    /// An argument is outside its domain (a function of the wrong length, a basis of another mesh...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
}
