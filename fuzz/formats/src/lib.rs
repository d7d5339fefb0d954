//! The checks the fuzz targets of `tofu-formats` share: what a reader's error on bytes must be.
#![deny(missing_docs)]

use std::path::Path;
use tofu_formats::FormatError;
pub use tofu_fuzz_common::{check_message, line_count};

/// Require `e`, returned by a `parse_*` reader given `bytes` under `name`, to be a
/// [`FormatError::Parse`] naming `name` (a reader on bytes never does I/O), at a line of the input
/// if it names one, and to display as one line starting with `name: `.
///
/// # Panics
/// When any of that does not hold; libFuzzer reports the panic as a crash and saves the input.
pub fn check_error(e: &FormatError, name: &Path, bytes: &[u8]) {
    match e {
        FormatError::Parse { path, line, .. } => {
            assert_eq!(path, name, "the error names another file: {e}");
            if let Some(l) = *line {
                assert!(
                    (1..=line_count(bytes)).contains(&l),
                    "the error names line {l} of a {}-line input: {e}",
                    line_count(bytes)
                );
            }
        }
        other => panic!("a reader on bytes returned a non-Parse error: {other:?}"),
    }
    check_message(&e.to_string(), &name.display().to_string());
}
