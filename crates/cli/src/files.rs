//! The plain files of the command line, read and written by [`tofu_formats`]: vertex functions and
//! matrices (`.txt` or `.npy`), persistence diagrams (`.csv`). This module only turns the library's
//! errors into the command's.

use crate::error::CliError;
use std::path::Path;
use tofu_formats::matrix::{matrix_bytes, MatrixFormat};

/// Read a vertex function; if `expected` is given, the number of values must match.
pub fn read_vector(path: &Path, expected: Option<usize>) -> Result<Vec<f64>, CliError> {
    Ok(tofu_formats::matrix::read_vector(path, expected)?)
}

/// Write `bytes` to `path` atomically ([`tofu_formats::output::write_atomic`]).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    Ok(tofu_formats::output::write_atomic(path, bytes)?)
}

/// Write a matrix (`cols = Some(c)`) or vector (`None`) to `.npy` or `.txt` (by extension).
pub fn write_matrix(
    path: &Path,
    data: &[f64],
    rows: usize,
    cols: Option<usize>,
) -> Result<(), CliError> {
    write_atomic(
        path,
        &matrix_bytes(data, rows, cols, MatrixFormat::of(path)),
    )
}

pub use tofu_formats::diagram::diagram_csv;

/// Read a diagram's `[birth, death]` points from CSV.
pub fn read_diagram_csv(path: &Path) -> Result<Vec<[f64; 2]>, CliError> {
    Ok(tofu_formats::diagram::read_diagram_csv(path)?.points)
}
