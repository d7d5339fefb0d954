//! Inputs the fuzz targets in `fuzz/formats` found (a case's comment names the target that found
//! it), with their neighbours in the same messages, so `cargo test` keeps them fixed without the
//! fuzzer: every error is one line that shows the offending token escaped and cut to 40
//! characters, and no reader allocates from a size the file declares but does not hold.
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::path::Path;
use tofu_formats::dataset::{
    check_landmarks, parse_landmark_file, parse_landmark_pairs, parse_pairs, parse_vts,
};
use tofu_formats::diagram::parse_diagram_csv;
use tofu_formats::matrix::{parse_matrix, parse_vector, MatrixFormat};
use tofu_formats::FormatError;

/// The system allocator, recording the largest block each thread asks for, and refusing any above
/// 1 GiB (which aborts the test binary) so that a runaway request fails whatever the machine.
struct Recording;

thread_local! {
    static LARGEST: Cell<usize> = const { Cell::new(0) };
}

fn record(size: usize) -> bool {
    LARGEST.with(|l| l.set(l.get().max(size)));
    size <= 1 << 30
}

// SAFETY: every call is forwarded to `System` unchanged, or answered with null, which the
// `GlobalAlloc` contract allows.
unsafe impl GlobalAlloc for Recording {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if !record(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: the caller's layout, passed on.
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if !record(layout.size()) {
            return std::ptr::null_mut();
        }
        // SAFETY: as in `alloc`.
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `System` with this layout.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if !record(new_size) {
            return std::ptr::null_mut();
        }
        // SAFETY: as in `dealloc`.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Recording = Recording;

/// The largest single allocation `f` makes on this thread.
fn largest_allocation<T>(f: impl FnOnce() -> T) -> (T, usize) {
    LARGEST.with(|l| l.set(0));
    let out = f();
    (out, LARGEST.with(Cell::get))
}

/// What the fuzz targets require of an error: it names the file first and is one line, with no
/// control character but tab and no Unicode line or paragraph separator.
fn assert_one_line(e: &FormatError, name: &str) -> String {
    let s = e.to_string();
    assert!(s.starts_with(&format!("{name}: ")), "{s:?}");
    assert!(
        !s.chars()
            .any(|c| (c.is_control() && c != '\t') || c == '\u{2028}' || c == '\u{2029}'),
        "not one line: {s:?}"
    );
    s
}

fn txt() -> &'static Path {
    Path::new("f.txt")
}

#[test]
fn control_characters_in_a_text_matrix_are_shown_escaped() {
    // read_function: "4\x0e1" on line 3 came back raw, shift-out included.
    let e = parse_matrix(b"1 2\n3 4\n4\x0e1 5\n", txt(), MatrixFormat::Text).unwrap_err();
    assert_eq!(
        assert_one_line(&e, "f.txt"),
        "f.txt: line 3: '4\\u{e}1' is not a number"
    );
    let e = parse_vector(b"1\n\x1b[2K\n", txt(), MatrixFormat::Text, None).unwrap_err();
    assert_eq!(
        assert_one_line(&e, "f.txt"),
        "f.txt: line 2: '\\u{1b}[2K' is not a number"
    );
}

#[test]
fn a_carriage_return_inside_a_diagram_cell_is_shown_escaped() {
    // read_diagram_csv: a NUL-padded cell, and a lone carriage return that would overwrite the
    // start of the message on a terminal.
    let name = Path::new("d.csv");
    let e = parse_diagram_csv(b"birth,death\n0,01\0\0\0\n", name).unwrap_err();
    assert_eq!(
        assert_one_line(&e, "d.csv"),
        "d.csv: line 2: '01\\0\\0\\0' is not a number"
    );
    let e = parse_diagram_csv(b"1,2\n3,4\r5\n", name).unwrap_err();
    assert_eq!(
        assert_one_line(&e, "d.csv"),
        "d.csv: line 2: '4\\r5' is not a number"
    );
}

#[test]
fn vts_lines_with_control_characters_or_separators_are_shown_escaped() {
    // read_vts: "3 \0" on line 1.
    let name = Path::new("c.vts");
    for (bytes, want) in [
        (
            &b"3 \0\n"[..],
            "c.vts: line 1: '3 \\0' is not a 1-based vertex",
        ),
        (
            b"1\n2\x0b3\n",
            "c.vts: line 2: '2\\u{b}3' is not a 1-based vertex",
        ),
        (
            "1\u{2028}2\n".as_bytes(),
            "c.vts: line 1: '1\\u{2028}2' is not a 1-based vertex",
        ),
        (
            b"1\r\r2\n",
            "c.vts: line 1: '1\\r\\r2' is not a 1-based vertex",
        ),
    ] {
        let e = parse_vts(bytes, name, 5).unwrap_err();
        let s = assert_one_line(&e, "c.vts");
        assert!(s.starts_with(want), "{s:?}");
    }
}

#[test]
fn landmark_tokens_and_shape_names_are_shown_escaped() {
    // read_landmarks: a backspace as a vertex of a landmark pair.
    let e = parse_landmark_pairs(b"0\x08 1\n", txt(), 10, 10).unwrap_err();
    assert_eq!(
        assert_one_line(&e, "f.txt"),
        "f.txt: line 1: '0\\u{8}' is not a vertex index"
    );
    let e = parse_landmark_file(b"a\x7f 1\na\x7f 2\n", txt()).unwrap_err();
    assert_eq!(
        assert_one_line(&e, "f.txt"),
        "f.txt: line 2: shape 'a\\u{7f}' is listed twice"
    );
    let e = parse_landmark_file(b"s\x1b\n", txt()).unwrap_err();
    assert_one_line(&e, "f.txt");
    let file = parse_landmark_file(b"a 1\n", txt()).unwrap();
    let e = check_landmarks(txt(), &file, "b\nc", 5).unwrap_err();
    assert_eq!(
        assert_one_line(&e, "f.txt"),
        "f.txt: no landmarks for shape 'b\\nc'"
    );
}

#[test]
fn long_tokens_are_cut_to_forty_characters() {
    let long = "x".repeat(5000);
    let e = parse_vts(long.as_bytes(), Path::new("c.vts"), 5).unwrap_err();
    let s = assert_one_line(&e, "c.vts");
    assert!(
        s.starts_with(&format!("c.vts: line 1: '{}...'", "x".repeat(40))),
        "{s}"
    );
    assert!(s.len() < 120, "{s}");
}

/// A `.npy` preamble: magic, version, and the header length as the version stores it.
fn npy_preamble(major: u8, header_len: u32) -> Vec<u8> {
    let mut b = b"\x93NUMPY".to_vec();
    b.extend([major, 0]);
    if major == 1 {
        b.extend((header_len as u16).to_le_bytes());
    } else {
        b.extend(header_len.to_le_bytes());
    }
    b
}

#[test]
fn a_npy_header_longer_than_the_file_is_refused_before_allocation() {
    // read_function: a version 2 or 3 preamble declaring a 200 MB header in a 20-byte file made
    // npyz allocate the 200 MB before reading it.
    for major in [2, 3] {
        let mut bytes = npy_preamble(major, 200_000_000);
        bytes.extend(b"{'descr'");
        let (r, largest) =
            largest_allocation(|| parse_matrix(&bytes, Path::new("f.npy"), MatrixFormat::Npy));
        assert!(largest < 1 << 20, "a {largest}-byte allocation");
        let s = assert_one_line(&r.unwrap_err(), "f.npy");
        assert!(s.contains("200000000"), "{s}");
    }
    // A header that fits still reads.
    let header = b"{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }\n";
    let mut bytes = npy_preamble(2, header.len() as u32);
    bytes.extend(header);
    bytes.extend(1.5f64.to_le_bytes());
    bytes.extend((-2.0f64).to_le_bytes());
    let m = parse_matrix(&bytes, Path::new("f.npy"), MatrixFormat::Npy).unwrap();
    assert_eq!((m.rows, m.cols, m.data), (2, 1, vec![1.5, -2.0]));
}

#[test]
fn npyz_messages_spanning_lines_are_put_on_one() {
    // read_function: a header that is not a Python literal gave pest's multi-line report.
    let header = b"{'descr': '<f8', 'shape': (2,) 'x'}\n";
    let mut bytes = npy_preamble(1, header.len() as u32);
    bytes.extend(header);
    let e = parse_matrix(&bytes, Path::new("f.npy"), MatrixFormat::Npy).unwrap_err();
    let s = assert_one_line(&e, "f.npy");
    assert!(s.starts_with("f.npy: not a valid .npy file ("), "{s}");
}

#[test]
fn a_npy_header_nesting_brackets_deep_is_refused_before_it_is_parsed() {
    // Twelve balanced levels: parsed in milliseconds, but past the limit, so refused for it.
    let header = format!("{{'descr': {}'<f8'{}, }}\n", "[".repeat(11), "]".repeat(11));
    let mut bytes = npy_preamble(1, header.len() as u32);
    bytes.extend(header.as_bytes());
    let e = parse_matrix(&bytes, Path::new("f.npy"), MatrixFormat::Npy).unwrap_err();
    assert!(e.to_string().contains("nests brackets 12 deep"), "{e}");
    // read_function: 22 open brackets in a 164-byte file ran past the fuzzer's 10-second limit
    // (npyz's header parser takes time exponential in the depth).
    let found =
        b"\x93NUMPY\x01\x00v\x00{'descr': '<f2', 'fortran_ord\x0ber': False,                     \
[[[[[[[[[[[[[[[[[[[[[[        'shape':\"(5,), }       (  !             \x0d\x0a         \x0a\x00\
\xc0 \xbc\x00\x00\xfe<\x00@";
    let e = parse_matrix(found, Path::new("f.npy"), MatrixFormat::Npy).unwrap_err();
    let s = assert_one_line(&e, "f.npy");
    assert!(s.contains("nests brackets 24 deep"), "{s}");
    // A structured dtype four brackets deep is still parsed, and refused for its dtype.
    let header = b"{'descr': [('a', '<f8', (2,))], 'fortran_order': False, 'shape': (1,), }\n";
    let mut bytes = npy_preamble(1, header.len() as u32);
    bytes.extend(header);
    bytes.extend([0u8; 16]);
    let e = parse_matrix(&bytes, Path::new("f.npy"), MatrixFormat::Npy).unwrap_err();
    assert!(e.to_string().contains("unsupported dtype"), "{e}");
}

#[test]
fn pairs_errors_stay_one_line() {
    let e = parse_pairs(b"a b c d\n", txt()).unwrap_err();
    assert_one_line(&e, "f.txt");
}
