//! The error type of the persistence layer.

use thiserror::Error;

/// Everything that can go wrong on user input in this crate.
///
/// Library code never panics on user input: a malformed graph, a function of the wrong length or a
/// non-finite value is one of these variants, with the index that is at fault.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum PersistenceError {
    /// The function has a different number of values than the graph has vertices.
    #[error("function has {got} values but the graph has {expected} vertices")]
    LengthMismatch {
        /// Number of vertices of the graph.
        expected: usize,
        /// Number of values given.
        got: usize,
    },
    /// A function value is NaN or infinite.
    #[error("function value at vertex {index} is not finite ({value})")]
    NonFiniteValue {
        /// Vertex index.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// An edge refers to a vertex that does not exist.
    #[error("edge {edge} refers to vertex {vertex}, but the graph has only {n_vertices} vertices")]
    EdgeOutOfRange {
        /// Index of the edge in the input list.
        edge: usize,
        /// The out-of-range vertex index.
        vertex: usize,
        /// Number of vertices of the graph.
        n_vertices: usize,
    },
    /// A diagram point has a NaN coordinate, or an infinite birth.
    #[error("diagram point {index} is invalid: ({birth}, {death})")]
    InvalidPoint {
        /// Index of the point in its diagram.
        index: usize,
        /// Its birth.
        birth: f64,
        /// Its death.
        death: f64,
    },
    /// An argument outside its domain (e.g. a Wasserstein order p < 1).
    #[error("invalid argument: {0}")]
    InvalidArgument(String),
}
