//! What every tofu fuzz target shares.
//!
//! - [`CappedAlloc`], the global allocator of every target that links this crate: a single
//!   allocation larger than [`MAX_ALLOC`] bytes fails, which aborts the process with Rust's
//!   "memory allocation of N bytes failed" and makes libFuzzer save the input. Fuzz inputs are a
//!   few KB (`-max_len`), so a larger block can only come from a count the input declares. This
//!   works with or without AddressSanitizer (libFuzzer's own `-malloc_limit_mb` needs a
//!   sanitizer's malloc hooks, which a build without ASan does not have).
//! - [`check_message`]: an error's `Display` is one line that starts with the name of the input
//!   ([`check_message_no_line_feed`]: a weaker rule, for the mesh readers).
//! - [`line_count`]: the number of lines of an input, to bound the line numbers errors name.
#![deny(missing_docs)]

use std::alloc::{GlobalAlloc, Layout, System};

/// The largest single allocation a target may make: 64 MiB, sixteen thousand times the largest
/// input `ci.sh` feeds (`-max_len=4096`).
pub const MAX_ALLOC: usize = 64 << 20;

/// The system allocator, refusing any single block above [`MAX_ALLOC`] bytes.
pub struct CappedAlloc;

// SAFETY: every call is forwarded unchanged to `System`, or answered with null, which the
// `GlobalAlloc` contract allows for any request.
unsafe impl GlobalAlloc for CappedAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if layout.size() > MAX_ALLOC {
            return std::ptr::null_mut();
        }
        // SAFETY: the caller's layout is passed on as received.
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if layout.size() > MAX_ALLOC {
            return std::ptr::null_mut();
        }
        // SAFETY: as in `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` through this allocator, with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if new_size > MAX_ALLOC {
            return std::ptr::null_mut();
        }
        // SAFETY: as in `dealloc`; `new_size` is the caller's.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: CappedAlloc = CappedAlloc;

/// Whether `c` would break a line of a terminal or log: a control character other than tab
/// (line feed, carriage return, vertical tab, form feed, escape, NUL, NEL, ...) or the Unicode
/// line and paragraph separators.
pub fn breaks_line(c: char) -> bool {
    (c.is_control() && c != '\t') || c == '\u{2028}' || c == '\u{2029}'
}

/// Require `message` (an error's `Display`) to be one line: it starts with `name` followed by
/// `": "`, says something after that, and holds no character for which [`breaks_line`] holds.
///
/// # Panics
/// When it is not, naming the rule broken and quoting the message escaped, which libFuzzer
/// reports as a crash with the input saved.
pub fn check_message(message: &str, name: &str) {
    check_message_by(message, name, breaks_line);
}

/// [`check_message`] with a weaker rule: only a line feed breaks the line. The mesh readers of
/// `tofu-geometry` quote pieces of the file in their errors as they are (carriage return, NUL,
/// escape and vertical tab included), and are held to this rule until they escape them.
///
/// # Panics
/// As [`check_message`].
pub fn check_message_no_line_feed(message: &str, name: &str) {
    check_message_by(message, name, |c| c == '\n');
}

fn check_message_by(message: &str, name: &str, breaks_line: fn(char) -> bool) {
    let Some(rest) = message
        .strip_prefix(name)
        .and_then(|r| r.strip_prefix(": "))
    else {
        panic!("the error does not start with '{name}: ': {message:?}");
    };
    assert!(
        !rest.trim().is_empty(),
        "the error says nothing after the name: {message:?}"
    );
    if let Some(c) = message.chars().find(|&c| breaks_line(c)) {
        panic!("the error holds {c:?}, so it is not one line: {message:?}");
    }
}

/// The number of lines of `bytes` as a text reader numbers them: one more than the line feeds
/// (a last line without a line feed counts), so any 1-based line an error names is at most this.
pub fn line_count(bytes: &[u8]) -> usize {
    bytes.iter().filter(|&&b| b == b'\n').count() + 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_line_messages_pass() {
        check_message("f.txt: line 3: 'x' is not a number", "f.txt");
        check_message("f.txt: a\ttab is fine", "f.txt");
    }

    #[test]
    #[should_panic(expected = "not one line")]
    fn a_carriage_return_is_a_second_line() {
        check_message("f.txt: line 1: '1\r2' is not a number", "f.txt");
    }

    #[test]
    #[should_panic(expected = "not one line")]
    fn an_escape_sequence_is_refused() {
        check_message("f.txt: '\u{1b}[2K' is not a number", "f.txt");
    }

    #[test]
    fn the_weaker_rule_only_refuses_line_feeds() {
        check_message_no_line_feed("f.off: line 2: '\r\u{b}0\u{1b}' is not a count", "f.off");
    }

    #[test]
    #[should_panic(expected = "not one line")]
    fn the_weaker_rule_refuses_a_line_feed() {
        check_message_no_line_feed("f.off: line 2: '0\n1' is not a count", "f.off");
    }

    #[test]
    #[should_panic(expected = "does not start with")]
    fn the_name_comes_first() {
        check_message("line 3: bad", "f.txt");
    }

    #[test]
    #[should_panic(expected = "says nothing")]
    fn an_empty_message_is_refused() {
        check_message("f.txt: ", "f.txt");
    }

    #[test]
    fn lines_are_counted_like_a_reader() {
        assert_eq!(line_count(b""), 1);
        assert_eq!(line_count(b"a\nb"), 2);
        assert_eq!(line_count(b"a\nb\n"), 3);
    }

    #[test]
    fn allocations_under_the_cap_succeed_and_above_it_fail() {
        let small = Layout::from_size_align(1024, 8).unwrap();
        let big = Layout::from_size_align(MAX_ALLOC + 1, 8).unwrap();
        // SAFETY: the layouts are valid and non-zero; the small block is freed with its layout.
        unsafe {
            let p = CappedAlloc.alloc(small);
            assert!(!p.is_null());
            CappedAlloc.dealloc(p, small);
            assert!(CappedAlloc.alloc(big).is_null());
            assert!(CappedAlloc.alloc_zeroed(big).is_null());
        }
        assert!(Vec::<u8>::new().try_reserve_exact(MAX_ALLOC + 1).is_err());
    }
}
