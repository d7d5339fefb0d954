//! Fuzz the landmark readers of `tofu_formats::dataset`: landmark files (`NAME V1 [V2 ...]`,
//! checked against a mesh by `check_landmarks`) and landmark pairs (`VERTEX1 VERTEX2`).
//!
//! Input: one mode byte, the vertex counts `n1` and `n2` (one byte each), then the file. Bit 0 of
//! the mode picks the reader (0 landmark file, 1 landmark pairs).
//!
//! Checked: no panic, no allocation above the cap; an error is a one-line `Parse` error naming
//! the file at a line of the input. A landmark file read has at least one shape, at most one per
//! line, names without whitespace, and the same non-zero number of landmarks for every shape;
//! `check_landmarks` accepts a shape's landmarks exactly when they are all below `n1`. Landmark
//! pairs read come as two lists of one length, below `n1` and `n2`.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tofu_formats::dataset::{check_landmarks, parse_landmark_file, parse_landmark_pairs};
use tofu_formats_fuzz::{check_error, check_message, line_count};

fuzz_target!(|data: &[u8]| {
    let [mode, n1, n2, bytes @ ..] = data else {
        return;
    };
    let (n1, n2) = (usize::from(*n1), usize::from(*n2));
    if mode & 1 == 0 {
        let name = Path::new("fuzz-landmarks.txt");
        let file = match parse_landmark_file(bytes, name) {
            Ok(f) => f,
            Err(e) => return check_error(&e, name, bytes),
        };
        assert!(!file.is_empty() && file.len() <= line_count(bytes));
        let count = file.values().next().map(Vec::len).unwrap_or(0);
        assert!(count > 0);
        for (shape, landmarks) in &file {
            assert!(
                !shape.is_empty() && !shape.contains(char::is_whitespace),
                "{shape:?}"
            );
            assert_eq!(landmarks.len(), count, "shape {shape:?}");
            let in_range = landmarks.iter().all(|&v| v < n1);
            match check_landmarks(name, &file, shape, n1) {
                Ok(l) => {
                    assert!(in_range, "accepted {l:?} on {n1} vertices");
                    assert_eq!(l, landmarks.as_slice());
                }
                Err(e) => {
                    assert!(!in_range, "refused {landmarks:?} on {n1} vertices: {e}");
                    check_error(&e, name, bytes);
                }
            }
        }
        if let Err(e) = check_landmarks(name, &file, "", n1) {
            check_message(&e.to_string(), "fuzz-landmarks.txt");
        } else {
            panic!("an empty shape name has landmarks");
        }
    } else {
        let name = Path::new("fuzz-pairs.txt");
        match parse_landmark_pairs(bytes, name, n1, n2) {
            Ok((l1, l2)) => {
                assert_eq!(l1.len(), l2.len());
                assert!(l1.len() <= line_count(bytes));
                assert!(l1.iter().all(|&v| v < n1) && l2.iter().all(|&v| v < n2));
            }
            Err(e) => check_error(&e, name, bytes),
        }
    }
});
