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

pub use tofu_formats::output::Outputs;

/// The outputs of a command, checked before any work: no output is one of `inputs` (through any
/// path or link), none is given twice, each lies in an existing folder. Outputs are then written
/// with [`Outputs::put`] (or [`put_matrix`]) and appear only at [`Outputs::commit`].
pub fn outputs<'a>(
    inputs: impl IntoIterator<Item = &'a Path>,
    outputs: impl IntoIterator<Item = &'a Path>,
) -> Result<Outputs, CliError> {
    let mut out = Outputs::new();
    for i in inputs {
        out.input(i);
    }
    for o in outputs {
        out.declare(o)?;
    }
    Ok(out)
}

/// Stage a matrix (`cols = Some(c)`) or vector (`None`) as `.npy` or `.txt` (by extension).
pub fn put_matrix(
    out: &mut Outputs,
    path: &Path,
    data: &[f64],
    rows: usize,
    cols: Option<usize>,
) -> Result<(), CliError> {
    Ok(out.put(path, matrix_bytes(data, rows, cols, MatrixFormat::of(path)))?)
}
