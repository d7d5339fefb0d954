//! The crate's error type: what went wrong and where.

use std::path::PathBuf;

/// Everything that can go wrong while drawing, encoding or writing a picture.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum RenderError {
    /// Input that cannot be drawn: a value array of the wrong length, a non-finite value, an image size
    /// out of range, an unknown view name, a map index out of range, ... The message says what and where.
    #[error("{0}")]
    InvalidInput(String),
    /// Reading or writing a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating system's error.
        source: std::io::Error,
    },
    /// Encoding a PNG failed (should not happen for a well-formed buffer).
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    /// The plotting backend reported an error.
    #[error("plot drawing failed: {0}")]
    Plot(String),
}

impl RenderError {
    pub(crate) fn invalid(msg: impl Into<String>) -> Self {
        RenderError::InvalidInput(msg.into())
    }
}
