//! The text readers: values, one-line errors with file and line, and no panic on any bytes.
use proptest::prelude::*;
use std::path::Path;
use tofu_formats::dataset::{
    check_landmarks, parse_landmark_file, parse_landmark_pairs, parse_pairs, parse_vts,
};
use tofu_formats::diagram::parse_diagram_csv;
use tofu_formats::matrix::{matrix_text, parse_matrix, parse_vector, MatrixFormat};

fn name() -> &'static Path {
    Path::new("f.txt")
}

#[test]
fn text_matrices_round_trip_exactly() {
    let data = [1.0, -2.5, 1e-300, 3.0e300, 0.1, 7.0];
    let m = parse_matrix(matrix_text(&data, 2).as_bytes(), name(), MatrixFormat::Text).unwrap();
    assert_eq!((m.rows, m.cols, m.data), (3, 2, data.to_vec()));
    let v = parse_vector(
        b"# c\n1\n\n2 # two\n3\n",
        name(),
        MatrixFormat::Text,
        Some(3),
    )
    .unwrap();
    assert_eq!(v, [1.0, 2.0, 3.0]);
}

#[test]
fn text_errors_name_file_and_line() {
    let cases: [(&[u8], &str); 4] = [
        (b"1\nx\n", "f.txt: line 2: 'x' is not a number"),
        (
            b"1 2\n3\n",
            "f.txt: line 2: 1 values where the first row has 2",
        ),
        (b"1\ninf\n", "f.txt: line 2: value 'inf' is not finite"),
        (b"\xff\n", "f.txt: not UTF-8 text"),
    ];
    for (bytes, want) in cases {
        let e = parse_matrix(bytes, name(), MatrixFormat::Text)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with(want), "{e}");
    }
}

#[test]
fn diagrams_read_headers_infinities_and_lines() {
    let d = parse_diagram_csv(b"death,x,birth\n# c\n0.5,9,1\n-inf,9,2\n", name()).unwrap();
    assert_eq!(d.points, [[1.0, 0.5], [2.0, f64::NEG_INFINITY]]);
    assert_eq!(d.lines, [3, 4]);
    let d = parse_diagram_csv(b"1,0\n", name()).unwrap();
    assert_eq!(d.points, [[1.0, 0.0]]);
    assert!(parse_diagram_csv(b"birth,death\n", name())
        .unwrap()
        .points
        .is_empty());
    for (bytes, want) in [
        (&b"a,b\n1,2\n"[..], "f.txt: line 1: the header must name"),
        (b"birth,death\n1\n", "f.txt: line 2: missing column 2"),
        (b"1,nan\n", "f.txt: line 1: NaN in a diagram"),
    ] {
        let e = parse_diagram_csv(bytes, name()).unwrap_err().to_string();
        assert!(e.starts_with(want), "{e}");
    }
}

#[test]
fn datasets_parse_and_check_ranges() {
    let p = parse_pairs(b"a b\n# x\nc d cat\n", name()).unwrap();
    assert_eq!(p.len(), 2);
    assert_eq!(
        (p[0].category.as_str(), p[1].category.as_str()),
        ("all", "cat")
    );
    let e = parse_pairs(b"a\n", name()).unwrap_err().to_string();
    assert!(
        e.starts_with("f.txt: line 1: expected 'SOURCE TARGET"),
        "{e}"
    );
    assert!(parse_pairs(b"# none\n", name())
        .unwrap_err()
        .to_string()
        .contains("no pairs"));

    assert_eq!(parse_vts(b"1\n3\n", name(), 3).unwrap(), [0, 2]);
    for bad in [&b"0\n"[..], b"4\n", b"-1\n", b"x\n"] {
        let e = parse_vts(bad, name(), 3).unwrap_err().to_string();
        assert!(
            e.starts_with("f.txt: line 1:") && e.contains("3-vertex mesh"),
            "{e}"
        );
    }

    let l = parse_landmark_file(b"a 1 2\nb 3 4\n", name()).unwrap();
    assert_eq!(check_landmarks(name(), &l, "a", 3).unwrap(), [1, 2]);
    let e = check_landmarks(name(), &l, "b", 4).unwrap_err().to_string();
    assert!(e.contains("vertex 4 is out of range"), "{e}");
    assert!(check_landmarks(name(), &l, "c", 9).is_err());
    for (bad, want) in [
        (
            &b"a 1\nb 1 2\n"[..],
            "line 2: 2 landmarks, but the first line has 1",
        ),
        (b"a 1\na 2\n", "line 2: shape 'a' is listed twice"),
        (b"a\n", "line 1: expected 'NAME V1"),
        (b"a x\n", "line 1: 'x' is not a 0-based vertex index"),
    ] {
        let e = parse_landmark_file(bad, name()).unwrap_err().to_string();
        assert!(e.contains(want), "{e}");
    }

    let (a, b) = parse_landmark_pairs(b"0 1\n2 0\n", name(), 3, 2).unwrap();
    assert_eq!((a, b), (vec![0, 2], vec![1, 0]));
    for (bad, want) in [
        (
            &b"0 2\n"[..],
            "line 1: vertex 2 is out of range (the mesh has 2 vertices)",
        ),
        (
            b"0\n",
            "line 1: expected two vertex indices, found 1 fields",
        ),
        (b"0 1 2\n", "found 3 fields"),
        (b"a 1\n", "'a' is not a vertex index"),
    ] {
        let e = parse_landmark_pairs(bad, name(), 3, 2)
            .unwrap_err()
            .to_string();
        assert!(e.contains(want), "{e}");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Any bytes give a value or a one-line error naming the file; never a panic.
    #[test]
    fn no_reader_panics_on_any_bytes(bytes in proptest::collection::vec(any::<u8>(), 0..256)) {
        let one_line = |e: String| { assert!(!e.contains('\n') && e.starts_with("f.txt"), "{e}"); };
        for f in [MatrixFormat::Text, MatrixFormat::Npy] {
            if let Err(e) = parse_matrix(&bytes, name(), f) { one_line(e.to_string()); }
        }
        if let Err(e) = parse_diagram_csv(&bytes, name()) { one_line(e.to_string()); }
        if let Err(e) = parse_pairs(&bytes, name()) { one_line(e.to_string()); }
        if let Err(e) = parse_vts(&bytes, name(), 10) { one_line(e.to_string()); }
        if let Err(e) = parse_landmark_file(&bytes, name()) { one_line(e.to_string()); }
        if let Err(e) = parse_landmark_pairs(&bytes, name(), 5, 5) { one_line(e.to_string()); }
    }
}

#[test]
fn records_round_trip_exactly_and_ignore_a_cut_last_line() {
    use tofu_formats::records::{header, line, parse_records, PairRecord};
    let r = PairRecord {
        index: 7,
        source: "a".into(),
        target: "b".into(),
        category: "all".into(),
        method: "topo:seed=1".into(),
        mean_error: 0.1 + 0.2,
        seconds: f64::INFINITY,
        curve: vec![0.0, 1.0 / 3.0, 1.0],
    };
    let mut text = header("{\"x\":1}", Some("1/4")) + &line(&r) + &line(&r);
    let full = parse_records(text.as_bytes(), name()).unwrap();
    assert_eq!(full.settings, "{\"x\":1}");
    assert_eq!(full.shard.as_deref(), Some("1/4"));
    assert_eq!(full.records, [r.clone(), r.clone()]);
    text.truncate(text.len() - 5);
    assert_eq!(parse_records(text.as_bytes(), name()).unwrap().records, [r]);
    let e = parse_records(b"index,source\n", name())
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 1") && e.contains("records file"), "{e}");
    let bad = header("s", None) + "1,a,b,all,init,x,1,\n";
    let e = parse_records(bad.as_bytes(), name())
        .unwrap_err()
        .to_string();
    assert!(e.contains("line 5: mean error 'x'"), "{e}");
}
