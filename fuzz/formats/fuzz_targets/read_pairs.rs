//! Fuzz `tofu_formats::dataset::parse_pairs`.
//!
//! Checked: no panic, no allocation above the cap; an error is a one-line `Parse` error naming
//! the file at a line of the input; a pairs file read has at least one pair and at most one per
//! line, and every name is non-empty with no whitespace or `#` in it.
#![no_main]

use libfuzzer_sys::fuzz_target;
use std::path::Path;
use tofu_formats::dataset::parse_pairs;
use tofu_formats_fuzz::{check_error, line_count};

fuzz_target!(|data: &[u8]| {
    let name = Path::new("fuzz.txt");
    match parse_pairs(data, name) {
        Ok(pairs) => {
            assert!(!pairs.is_empty());
            assert!(pairs.len() <= line_count(data));
            for p in &pairs {
                for field in [&p.source, &p.target, &p.category] {
                    assert!(
                        !field.is_empty()
                            && !field.contains(|c: char| c.is_whitespace() || c == '#'),
                        "{p:?}"
                    );
                }
            }
        }
        Err(e) => check_error(&e, name, data),
    }
});
