//! Fuzz `tofu_formats::dataset::parse_vts`.
//!
//! Input: two bytes, the vertex count `n` (little-endian `u16`), then the file.
//!
//! Checked: no panic, no allocation above the cap; an error is a one-line `Parse` error naming
//! the file at a line of the input; every vertex read is below `n`, and there are at most as many
//! as the input has lines.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tofu_formats::dataset::parse_vts;
use tofu_formats_fuzz::{check_error, line_count};

fuzz_target!(|data: &[u8]| {
    let [a, b, bytes @ ..] = data else {
        return;
    };
    let n = usize::from(u16::from_le_bytes([*a, *b]));
    let name = Path::new("fuzz.vts");
    match parse_vts(bytes, name, n) {
        Ok(v) => {
            assert!(v.iter().all(|&i| i < n), "an index >= {n} in {v:?}");
            assert!(v.len() <= line_count(bytes));
        }
        Err(e) => check_error(&e, name, bytes),
    }
});
