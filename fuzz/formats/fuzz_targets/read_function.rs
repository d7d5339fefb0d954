//! Fuzz the vertex-function and matrix readers of `tofu_formats::matrix` on `.txt` and `.npy`.
//!
//! Input: one mode byte, then the file. Bit 0 of the mode picks the format (0 text, 1 `.npy`);
//! if bit 1 is set, `parse_vector` is also told to expect `mode >> 2` values (0 to 63).
//!
//! Checked: no panic, no allocation above the cap of `tofu-fuzz-common`; an error is a one-line
//! `Parse` error naming the file; a matrix has `rows * cols == data.len()` finite values; the
//! vector reader agrees with the matrix reader (same values, refused exactly for a matrix of
//! several rows and columns or a count other than the one expected); and a matrix written back
//! with `matrix_bytes` in the same format reads back equal.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tofu_formats::matrix::{matrix_bytes, parse_matrix, parse_vector, MatrixFormat};
use tofu_formats_fuzz::check_error;

fuzz_target!(|data: &[u8]| {
    let Some((&mode, bytes)) = data.split_first() else {
        return;
    };
    let (format, name) = if mode & 1 == 0 {
        (MatrixFormat::Text, Path::new("fuzz.txt"))
    } else {
        (MatrixFormat::Npy, Path::new("fuzz.npy"))
    };
    let expected = (mode & 2 != 0).then_some(usize::from(mode >> 2));

    let matrix = parse_matrix(bytes, name, format);
    let vector = parse_vector(bytes, name, format, expected);
    match &matrix {
        Ok(m) => {
            assert_eq!(m.rows.checked_mul(m.cols), Some(m.data.len()), "{m:?}");
            assert!(m.data.iter().all(|v| v.is_finite()), "{m:?}");
        }
        Err(e) => check_error(e, name, bytes),
    }
    match (&matrix, &vector) {
        (Ok(m), Ok(v)) => {
            assert_eq!(v, &m.data);
            assert!(
                m.rows <= 1 || m.cols <= 1,
                "a {} x {} vector",
                m.rows,
                m.cols
            );
            if let Some(n) = expected {
                assert_eq!(v.len(), n);
            }
        }
        (Ok(m), Err(e)) => {
            check_error(e, name, bytes);
            let wrong_count = expected.is_some_and(|n| n != m.data.len());
            assert!(
                (m.rows > 1 && m.cols > 1) || wrong_count,
                "a {} x {} matrix was refused as a vector: {e}",
                m.rows,
                m.cols
            );
        }
        (Err(_), Ok(v)) => panic!("read as a vector ({} values) but not as a matrix", v.len()),
        (Err(_), Err(e)) => check_error(e, name, bytes),
    }

    // Written back, it reads back equal. (A text file of lines without values, such as ",",
    // reads as rows x 0 and writes as nothing: the text form has no way to say rows x 0.)
    if let Ok(m) = &matrix {
        if format == MatrixFormat::Npy || !m.data.is_empty() {
            let again = parse_matrix(
                &matrix_bytes(&m.data, m.rows, Some(m.cols), format),
                name,
                format,
            )
            .unwrap_or_else(|e| panic!("a matrix written back does not read: {e}"));
            assert_eq!(&again, m);
        }
    }
});
