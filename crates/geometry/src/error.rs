//! The error type of the geometry layer.

use std::path::PathBuf;
use thiserror::Error;

/// Where in a file a problem was found.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Location {
    /// A 1-based line of a text file.
    Line(usize),
    /// A 0-based byte offset of a binary file.
    Byte(usize),
    /// No finer position is known.
    File,
}

impl std::fmt::Display for Location {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
            Location::File => Ok(()),
        }
    }
}

/// `"line 12: "` before a located message, nothing before one about the whole file (so that an
/// error reads `a.off: empty file`, not `a.off: : empty file`).
fn location_prefix(location: &Location) -> String {
    match location {
        Location::File => String::new(),
        l => format!("{l}: "),
    }
}

/// Everything that can go wrong on user input in this crate.
#[derive(Debug, Error)]
#[non_exhaustive]
pub enum GeometryError {
    /// The file could not be opened or read.
    #[error("{path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The file's contents are malformed.
    #[error("{}: {}{}", .path.display(), location_prefix(.location), .message)]
    Parse {
        /// The file (or a name given to an in-memory buffer).
        path: PathBuf,
        /// Line or byte where the problem is.
        location: Location,
        /// What is wrong.
        message: String,
    },
    /// The file's extension names no format tofu reads.
    #[error("{path}: unknown mesh format (expected .off, .ply or .obj)")]
    UnknownFormat {
        /// The file.
        path: PathBuf,
    },
    /// A mesh is unusable for the requested operation (empty, out-of-range face index, non-finite
    /// coordinate, ...).
    #[error("invalid mesh: {0}")]
    InvalidMesh(String),
    /// An argument is outside its domain (a vector of the wrong length, k larger than n, ...).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
    /// A numerical method failed (factorisation of a singular matrix, no convergence, ...).
    #[error("numerical failure: {0}")]
    Numerical(String),
}
