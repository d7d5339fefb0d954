//! The pipeline's error.

/// Why a step of the pipeline failed. `Display` is one line; errors about one shape or pair name it.
#[derive(Debug, thiserror::Error)]
pub enum PipelineError {
    /// A setting or an input the pipeline cannot use (names the setting).
    #[error("{0}")]
    Invalid(String),
    /// A step failed on one shape or pair (`context` names it, e.g. the shape's file stem).
    #[error("{context}: {message}")]
    On {
        /// The shape or pair.
        context: String,
        /// The underlying error.
        message: String,
    },
    /// A functional-map step failed.
    #[error(transparent)]
    Fmap(#[from] tofu_fmaps::FmapError),
    /// A topological step failed.
    #[error(transparent)]
    Topo(#[from] tofu_topo::TopoError),
    /// A geometric step (basis, geodesics) failed.
    #[error(transparent)]
    Geometry(#[from] tofu_geometry::GeometryError),
    /// A persistence step failed.
    #[error(transparent)]
    Persistence(#[from] tofu_persistence::PersistenceError),
    /// A file could not be read or written.
    #[error(transparent)]
    Format(#[from] tofu_formats::FormatError),
}

impl PipelineError {
    /// `e` on the shape or pair named `context`.
    pub fn on(context: impl Into<String>, e: impl std::fmt::Display) -> Self {
        PipelineError::On {
            context: context.into(),
            message: e.to_string(),
        }
    }
}
