//! A corpus of malformed OFF, PLY and OBJ files generated here, each of which must give a typed
//! `Parse` error naming the file and the exact line or byte of the problem; and a property test
//! feeding random mutations and truncations of valid files of every format to every reader, which
//! must never panic.

use proptest::prelude::*;
use std::path::Path;
use tofu_geometry::error::Location;
use tofu_geometry::io::{read_mesh, read_obj, read_off, read_ply};
use tofu_geometry::{GeometryError, TriMesh};

struct Case {
    name: &'static str,
    bytes: Vec<u8>,
    at: Location,
    says: &'static str,
}

fn case(name: &'static str, bytes: impl Into<Vec<u8>>, at: Location, says: &'static str) -> Case {
    Case {
        name,
        bytes: bytes.into(),
        at,
        says,
    }
}

fn read_by_name(bytes: &[u8], name: &str) -> Result<TriMesh, GeometryError> {
    let p = Path::new(name);
    match p.extension().and_then(|e| e.to_str()) {
        Some("off") => read_off(bytes, p),
        Some("ply") => read_ply(bytes, p),
        Some("obj") => read_obj(bytes, p),
        _ => panic!("test case {name} has no known extension"),
    }
}

const BIN_HEADER: &str = "ply\nformat binary_little_endian 1.0\nelement vertex 3\n\
property float x\nproperty float y\nproperty float z\nelement face 1\n\
property list uchar int vertex_indices\nend_header\n";

const ASCII_HEADER: &str = "ply\nformat ascii 1.0\nelement vertex 3\n\
property float x\nproperty float y\nproperty float z\nelement face 1\n\
property list uchar int vertex_indices\nend_header\n";

/// The body of a binary triangle: three float vertices then one face `count i j k`.
fn tri_body(coords: [[f32; 3]; 3], count: u8, idx: [i32; 3]) -> Vec<u8> {
    let mut b = Vec::new();
    for v in coords {
        for c in v {
            b.extend_from_slice(&c.to_le_bytes());
        }
    }
    b.push(count);
    for i in idx {
        b.extend_from_slice(&i.to_le_bytes());
    }
    b
}

const TRI: [[f32; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

fn bin(header: &str, body: &[u8]) -> Vec<u8> {
    let mut v = header.as_bytes().to_vec();
    v.extend_from_slice(body);
    v
}

fn corpus() -> Vec<Case> {
    use Location::{Byte, File, Line};
    let h = BIN_HEADER.len();
    let good_body = tri_body(TRI, 3, [0, 1, 2]);
    let mut v = vec![
        // ---------------- OFF ----------------
        case("empty.off", "", File, "empty file"),
        case("comments_only.off", "# nothing\n\n", File, "empty file"),
        case("bad_header.off", "OFFX\n3 1 0\n", Line(1), "expected an OFF header"),
        case("no_header.off", "3 1 0\n0 0 0\n", Line(1), "expected an OFF header"),
        case("binary.off", "OFF BINARY\n", Line(1), "binary OFF"),
        case("four_d.off", "4OFF\n1 0 0\n0 0 0 0\n", Line(1), "only 3-D"),
        case("no_counts.off", "OFF\n", Line(2), "before the vertex and face counts"),
        case("one_count.off", "OFF\n3\n", Line(2), "found 1 values"),
        case(
            "huge_count.off",
            "OFF\n4000000000 1 0\n0 0 0\n",
            Line(4),
            "after 1 of 4000000000 vertices",
        ),
        case("negative_count.off", "OFF\n-3 1 0\n", Line(2), "negative count"),
        case(
            "overflow_count.off",
            "OFF\n3 99999999999999999999999 0\n",
            Line(2),
            "overflows",
        ),
        case("float_count.off", "OFF\n3.5 1 0\n", Line(2), "not a count"),
        case(
            "truncated_vertices.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n",
            Line(5),
            "after 2 of 3 vertices",
        ),
        case(
            "truncated_faces.off",
            "OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            Line(7),
            "after 1 of 2 faces",
        ),
        case(
            "short_vertex.off",
            "OFF\n3 1 0\n0 0 0\n1 0\n0 1 0\n3 0 1 2\n",
            Line(4),
            "2 coordinates",
        ),
        case(
            "garbage_coordinate.off",
            "OFF\n3 1 0\n0 0 0\n1 zz 0\n0 1 0\n3 0 1 2\n",
            Line(4),
            "'zz' is not a number",
        ),
        case(
            "nan.off",
            "OFF\n3 1 0\n0 0 0\nNaN 0 0\n0 1 0\n3 0 1 2\n",
            Line(4),
            "non-finite",
        ),
        case(
            "inf.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 -inf 0\n3 0 1 2\n",
            Line(5),
            "non-finite",
        ),
        case(
            "invalid_utf8.off",
            &b"OFF\n3 1 0\n0 0 0\n\xff\xfe 0 0\n0 1 0\n3 0 1 2\n"[..],
            Line(4),
            "not a number",
        ),
        case(
            "out_of_range.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 7\n",
            Line(6),
            "refers to vertex 7",
        ),
        case(
            "negative_index.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 -1 2\n",
            Line(6),
            "negative index -1",
        ),
        case(
            "two_vertex_face.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n2 0 1\n",
            Line(6),
            "has 2 vertices",
        ),
        case(
            "short_face.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n255 0 1 2\n",
            Line(6),
            "declares 255 vertices but lists only 3",
        ),
        case(
            "trailing.off",
            "OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n",
            Line(7),
            "after the last of 1 faces",
        ),
        case(
            "garbage.off",
            &b"\x7fELF\x02\x01\x01\x00\x00\x00\x00\x00\x03\x00>\x00\x01"[..],
            Line(1),
            "expected an OFF header",
        ),
        case(
            "no_vertices.off",
            "OFF\n0 0 0\n",
            File,
            "no vertices",
        ),
        // ---------------- PLY ----------------
        case("empty.ply", "", Line(1), "inside the header"),
        case("not_ply.ply", "plx\nformat ascii 1.0\n", Line(1), "not a PLY file"),
        case(
            "no_end_header.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\n",
            Line(3),
            "no 'end_header'",
        ),
        case(
            "invalid_utf8_header.ply",
            &b"ply\nformat ascii 1.0\ncomment caf\xe9\nend_header\n"[..],
            Line(3),
            "not valid UTF-8",
        ),
        case(
            "unknown_format.ply",
            "ply\nformat binary_middle_endian 1.0\nend_header\n",
            Line(2),
            "unknown PLY format",
        ),
        case(
            "no_format.ply",
            "ply\nelement vertex 0\nproperty float x\nend_header\n",
            Line(4),
            "no 'format' line",
        ),
        case(
            "unknown_type.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty flot x\nend_header\n",
            Line(4),
            "unknown property type 'flot'",
        ),
        case(
            "unknown_keyword.ply",
            "ply\nformat ascii 1.0\nelemnt vertex 1\nend_header\n",
            Line(3),
            "unknown header keyword",
        ),
        case(
            "property_first.ply",
            "ply\nformat ascii 1.0\nproperty float x\nend_header\n",
            Line(3),
            "before any element",
        ),
        case(
            "duplicate_element.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nelement vertex 2\nend_header\n",
            Line(4),
            "declared twice",
        ),
        case(
            "negative_count.ply",
            "ply\nformat ascii 1.0\nelement vertex -5\nend_header\n",
            Line(3),
            "negative count -5",
        ),
        case(
            "overflow_count.ply",
            "ply\nformat ascii 1.0\nelement vertex 184467440737095516160\nend_header\n",
            Line(3),
            "overflows",
        ),
        case(
            "no_vertex_element.ply",
            "ply\nformat ascii 1.0\nelement face 0\nproperty list uchar int vertex_indices\nend_header\n",
            Line(5),
            "no 'vertex' element",
        ),
        case(
            "no_z.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nend_header\n0 0\n",
            Line(6),
            "no 'z' property",
        ),
        case(
            "float_indices.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
property float z\nelement face 0\nproperty list uchar float vertex_indices\nend_header\n",
            Line(9),
            "list of integers",
        ),
        case(
            "no_vertex_indices.ply",
            "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n\
property float z\nelement face 0\nproperty int flags\nend_header\n",
            Line(9),
            "no 'vertex_indices'",
        ),
        case(
            "huge_count_ascii.ply",
            format!(
                "{}0 0 0\n1 0 0\n",
                ASCII_HEADER.replace("vertex 3", "vertex 4000000000")
            ),
            Line(12),
            "file ends inside vertex 2 of 4000000000",
        ),
        case(
            "truncated_vertices_binary.ply",
            bin(BIN_HEADER, &good_body[..20]),
            Byte(h + 20),
            "file ends inside vertex 1 of 3",
        ),
        case(
            "truncated_face_binary.ply",
            bin(BIN_HEADER, &good_body[..good_body.len() - 2]),
            Byte(h + 36),
            "declares 3 items but only 10 bytes remain",
        ),
        case(
            "truncated_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 0 0\n0 1"),
            Line(12),
            "file ends inside vertex 2 of 3",
        ),
        case(
            "list_255_binary.ply",
            bin(BIN_HEADER, &tri_body(TRI, 255, [0, 1, 2])),
            Byte(h + 36),
            "declares 255 items",
        ),
        case(
            "list_255_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 0 0\n0 1 0\n255 0 1 2\n"),
            Line(14),
            "file ends inside face 0 of 1",
        ),
        case(
            "nan_binary.ply",
            bin(
                BIN_HEADER,
                &tri_body([[0.0; 3], [1.0, f32::NAN, 0.0], [0.0, 1.0, 0.0]], 3, [0, 1, 2]),
            ),
            Byte(h + 16),
            "vertex 1 has a non-finite coordinate",
        ),
        case(
            "inf_binary.ply",
            bin(
                BIN_HEADER,
                &tri_body(
                    [[0.0; 3], [1.0, 0.0, 0.0], [0.0, 1.0, f32::INFINITY]],
                    3,
                    [0, 1, 2],
                ),
            ),
            Byte(h + 32),
            "vertex 2 has a non-finite coordinate",
        ),
        case(
            "inf_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 inf 0\n0 1 0\n3 0 1 2\n"),
            Line(11),
            "non-finite",
        ),
        case(
            "garbage_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 0 0\n0 zz 0\n3 0 1 2\n"),
            Line(12),
            "'zz' is not a number",
        ),
        case(
            "out_of_range_binary.ply",
            bin(BIN_HEADER, &tri_body(TRI, 3, [0, 1, 7])),
            Byte(h + 36 + 1 + 8),
            "refers to vertex 7",
        ),
        case(
            "out_of_range_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 3 1\n"),
            Line(13),
            "refers to vertex 3",
        ),
        case(
            "negative_index_binary.ply",
            bin(BIN_HEADER, &tri_body(TRI, 3, [0, -1, 2])),
            Byte(h + 36 + 1 + 4),
            "negative index -1",
        ),
        case(
            "two_vertex_face_binary.ply",
            bin(BIN_HEADER, &tri_body(TRI, 2, [0, 1, 2])[..36 + 1 + 8]),
            Byte(h + 36),
            "has 2 vertices",
        ),
        case(
            "two_vertex_face_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 0 0\n0 1 0\n2 0 1\n"),
            Line(13),
            "has 2 vertices",
        ),
        case(
            "negative_list_count_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 0 0\n0 1 0\n-3 0 1 2\n"),
            Line(13),
            "negative count -3",
        ),
        case(
            "trailing_binary.ply",
            bin(BIN_HEADER, &[&good_body[..], b"abc"].concat()),
            Byte(h + 49),
            "3 bytes after the last element",
        ),
        case(
            "trailing_ascii.ply",
            format!("{ASCII_HEADER}0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n3 0 1 2\n"),
            Line(14),
            "after the last element",
        ),
        case(
            "garbage_body_binary_as_ascii.ply",
            bin(ASCII_HEADER, &good_body),
            Line(10),
            "is not a number",
        ),
        // ---------------- OBJ ----------------
        case("empty.obj", "", File, "no vertices"),
        case(
            "garbage.obj",
            &b"\x89PNG\r\n\x1a\n\x00\x00\x00\rIHDR"[..],
            Line(1),
            "unrecognised statement",
        ),
        case("short_vertex.obj", "v 0 0 0\nv 1 0\n", Line(2), "2 coordinates"),
        case("garbage_vertex.obj", "v 0 x 0\n", Line(1), "'x' is not a number"),
        case(
            "invalid_utf8.obj",
            &b"v 0 0 0\nv \xc3\x28 0 0\n"[..],
            Line(2),
            "not a number",
        ),
        case("nan.obj", "v 0 0 0\nv 0 nan 0\n", Line(2), "non-finite"),
        case("inf.obj", "v 0 0 0\nv 0 0 -infinity\n", Line(2), "non-finite"),
        case(
            "two_vertex_face.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n",
            Line(4),
            "has 2 vertices",
        ),
        case(
            "zero_index.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 0 1 2\n",
            Line(4),
            "reference 0",
        ),
        case(
            "out_of_range.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n# fine so far\nf 1/1 2/2 9/1\nf 1 2 3\n",
            Line(6),
            "refers to vertex 9, but the file has only 3",
        ),
        case(
            "relative_before_first.obj",
            "v 0 0 0\nv 1 0 0\nf -1 -2 -3\n",
            Line(3),
            "reaches before the first vertex",
        ),
        case(
            "huge_index.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 99999999999999999999999\n",
            Line(4),
            "is not a vertex reference",
        ),
        case(
            "garbage_face.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf a/b 2 3\n",
            Line(4),
            "'a/b' is not a vertex reference",
        ),
        case(
            "empty_reference.obj",
            "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 //2 3\n",
            Line(4),
            "is not a vertex reference",
        ),
    ];
    // Cases whose header is edited, so the body starts elsewhere.
    let huge = BIN_HEADER.replace("vertex 3", "vertex 4000000000");
    v.push(case(
        "huge_count_binary.ply",
        bin(&huge, &[0u8; 100]),
        Byte(huge.len() + 100),
        "file ends inside vertex 8 of 4000000000",
    ));
    let signed = BIN_HEADER.replace("list uchar int", "list char int");
    v.push(case(
        "negative_list_count_binary.ply",
        bin(&signed, &tri_body(TRI, 0xff, [0, 1, 2])),
        Byte(signed.len() + 36),
        "negative length -1",
    ));
    let extra = BIN_HEADER.replace(
        "element vertex 3",
        "element edge 4000000000\nproperty int a\nproperty int b\nelement vertex 3",
    );
    v.push(case(
        "huge_extra_element.ply",
        bin(&extra, &good_body),
        Byte(extra.len() + 49),
        "file ends inside edge 6 of 4000000000",
    ));
    v
}

#[test]
fn every_malformed_file_is_a_located_parse_error() {
    let cases = corpus();
    let per_format = |ext: &str| cases.iter().filter(|c| c.name.ends_with(ext)).count();
    assert!(cases.len() >= 30, "{} cases", cases.len());
    assert!(per_format(".off") >= 10 && per_format(".ply") >= 10 && per_format(".obj") >= 10);
    let mut names: Vec<_> = cases.iter().map(|c| c.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), cases.len(), "case names must be distinct");

    let dir = std::env::temp_dir().join(format!("tofu-malformed-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for c in &cases {
        let got = read_by_name(&c.bytes, c.name);
        match &got {
            Err(GeometryError::Parse {
                path,
                location,
                message,
            }) => {
                assert_eq!(path, Path::new(c.name), "{}", c.name);
                assert_eq!(location, &c.at, "{}: {message}", c.name);
                assert!(
                    message.contains(c.says),
                    "{}: message '{message}' does not say '{}'",
                    c.name,
                    c.says
                );
                let shown = got.as_ref().unwrap_err().to_string();
                assert!(shown.starts_with(c.name), "{shown}");
                match location {
                    Location::Line(l) => assert!(shown.contains(&format!("line {l}")), "{shown}"),
                    Location::Byte(b) => assert!(shown.contains(&format!("byte {b}")), "{shown}"),
                    // `empty.off: empty file`, not `empty.off: : empty file`.
                    Location::File => {
                        assert_eq!(shown, format!("{}: {message}", c.name), "{shown}")
                    }
                }
            }
            other => panic!("{}: expected a Parse error, got {other:?}", c.name),
        }
        // The same through the file system, with the real path in the error.
        let p = dir.join(c.name);
        std::fs::write(&p, &c.bytes).unwrap();
        match read_mesh(&p) {
            Err(GeometryError::Parse { path, location, .. }) => {
                assert_eq!(path, p);
                assert_eq!(location, c.at, "{}", c.name);
            }
            other => panic!("{}: expected a Parse error, got {other:?}", c.name),
        }
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn unreadable_and_unknown_files_are_io_and_unknown_format_errors() {
    let dir = std::env::temp_dir().join(format!("tofu-malformed-io-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let missing = dir.join("missing.off");
    assert!(matches!(
        read_mesh(&missing),
        Err(GeometryError::Io { path, .. }) if path == missing
    ));
    // A directory named like a mesh.
    let d = dir.join("dir.ply");
    std::fs::create_dir_all(&d).unwrap();
    assert!(matches!(read_mesh(&d), Err(GeometryError::Io { .. })));
    let stl = dir.join("mesh.stl");
    std::fs::write(&stl, b"solid x\nendsolid x\n").unwrap();
    assert!(matches!(
        read_mesh(&stl),
        Err(GeometryError::UnknownFormat { path }) if path == stl
    ));
    std::fs::remove_dir_all(&dir).unwrap();
}

// ------------------------------------------------------------------------------------------
// Random mutations of valid files.

fn valid_files() -> Vec<(&'static str, Vec<u8>)> {
    let ascii_ply = "ply\nformat ascii 1.0\ncomment c\nelement vertex 4\nproperty float x\nproperty uchar red\n\
property double y\nproperty float z\nelement face 2\nproperty list uchar int vertex_indices\n\
property list uchar float tex\nelement edge 1\nproperty int a\nend_header\n\
0 1 0 0\n1 2 0 0\n1 3 1 0\n0 4 1 0.5\n4 0 1 2 3 2 0.5 0.5\n3 0 1 3 0\n7\n"
        .to_string();
    let header = |format: &str| {
        format!(
            "ply\nformat {format} 1.0\nelement vertex 4\nproperty double x\n\
property double y\nproperty double z\nproperty uchar q\nelement face 2\n\
property list uchar uint vertex_indices\nend_header\n"
        )
        .into_bytes()
    };
    let mut le = header("binary_little_endian");
    let mut be = header("binary_big_endian");
    let verts = [
        [0.0f64, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [1.0, 1.0, 0.0],
        [0.0, 1.0, 0.5],
    ];
    for v in verts {
        for c in v {
            le.extend_from_slice(&c.to_le_bytes());
            be.extend_from_slice(&c.to_be_bytes());
        }
        le.push(9);
        be.push(9);
    }
    for f in [&[0u32, 1, 2, 3][..], &[0, 1, 3]] {
        le.push(f.len() as u8);
        be.push(f.len() as u8);
        for i in f {
            le.extend_from_slice(&i.to_le_bytes());
            be.extend_from_slice(&i.to_be_bytes());
        }
    }
    let off = b"COFF\n# c\n4 2 0\n0 0 0 1 1 1 1\n1 0 0 1 1 1 1\n1 1 0 1 1 1 1\n0 1 0.5 1 1 1 1\n\
4 0 1 2 3\n3 0 1 3\n"
        .to_vec();
    let obj = b"# c\nv 0 0 0\nv 1 0 0\nvt 0 0\nv 1 1 0\nv 0 1 0.5\nvn 0 0 1\ng g\n\
f 1/1/1 2/1/1 3/1/1 4/1/1\nf -4//1 -3//1 -1//1\n"
        .to_vec();
    vec![
        ("a.ply", ascii_ply.into_bytes()),
        ("le.ply", le),
        ("be.ply", be),
        ("a.off", off),
        ("a.obj", obj),
    ]
}

#[test]
fn the_mutation_seeds_are_valid() {
    for (name, bytes) in valid_files() {
        let m = read_by_name(&bytes, name).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(m.n_vertices(), 4, "{name}");
        assert_eq!(m.n_faces(), 3, "{name}");
    }
}

#[derive(Debug, Clone)]
enum Edit {
    Set(usize, u8),
    Insert(usize, u8),
    Remove(usize),
    /// Overwrite with an interesting byte string (digits, signs, huge numbers, newlines).
    Splice(usize, &'static [u8]),
}

fn edit() -> impl Strategy<Value = Edit> {
    let interesting: &'static [&'static [u8]] = &[
        b"4000000000",
        b"-1",
        b"255",
        b"\n",
        b" ",
        b"nan",
        b"inf",
        b"\xff",
        b"\x00",
        b"99999999999999999999999",
        b"/",
        b"#",
        b"end_header\n",
        b"property list uchar int vertex_indices\n",
        b"element vertex 4000000000\n",
    ];
    prop_oneof![
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Set(i, b)),
        (any::<usize>(), any::<u8>()).prop_map(|(i, b)| Edit::Insert(i, b)),
        any::<usize>().prop_map(Edit::Remove),
        (any::<usize>(), proptest::sample::select(interesting))
            .prop_map(|(i, s)| Edit::Splice(i, s)),
    ]
}

fn apply(mut bytes: Vec<u8>, edits: &[Edit], truncate: Option<usize>) -> Vec<u8> {
    for e in edits {
        let n = bytes.len();
        match *e {
            Edit::Set(i, b) if n > 0 => bytes[i % n] = b,
            Edit::Insert(i, b) => bytes.insert(i % (n + 1), b),
            Edit::Remove(i) if n > 0 => {
                bytes.remove(i % n);
            }
            Edit::Splice(i, s) => {
                let at = i % (n + 1);
                let end = (at + s.len()).min(n);
                bytes.splice(at..end, s.iter().copied());
            }
            _ => {}
        }
    }
    if let Some(t) = truncate {
        let n = bytes.len();
        bytes.truncate(t % (n + 1));
    }
    bytes
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]

    /// Every reader survives every mutation of every valid file: an `Ok` mesh or an error, never a
    /// panic; a `Parse` error always names the file given.
    #[test]
    fn mutated_files_never_panic(
        which in 0usize..5,
        edits in proptest::collection::vec(edit(), 0..6),
        truncate in proptest::option::of(any::<usize>()),
    ) {
        let (_, seed) = valid_files().swap_remove(which);
        let bytes = apply(seed, &edits, truncate);
        for name in ["m.ply", "m.off", "m.obj"] {
            match read_by_name(&bytes, name) {
                Ok(m) => prop_assert!(m.n_vertices() > 0),
                Err(GeometryError::Parse { path, .. }) => prop_assert_eq!(path, Path::new(name)),
                Err(e) => prop_assert!(false, "unexpected error kind {:?}", e),
            }
        }
    }

    /// Arbitrary bytes after a valid PLY header of each encoding.
    #[test]
    fn random_bodies_never_panic(
        which in 0usize..3,
        body in proptest::collection::vec(any::<u8>(), 0..200),
    ) {
        let (_, seed) = valid_files().swap_remove(which);
        let end = seed.windows(11).position(|w| w == b"end_header\n").unwrap() + 11;
        let mut bytes = seed[..end].to_vec();
        bytes.extend_from_slice(&body);
        let _ = read_ply(&bytes, Path::new("r.ply"));
    }
}

/// A control character in a bad token is escaped in the message, which stays one line (found by
/// the fuzz target read_off: `\u{5}0` and a carriage return came back raw).
#[test]
fn control_characters_in_tokens_are_escaped() {
    for bytes in [&b"OFF\n3 1 \x050\n"[..], b"OFF\n3 1 0\r\n0 0 x\r\n"] {
        let e = tofu_geometry::io::read_off(bytes, std::path::Path::new("c.off"))
            .unwrap_err()
            .to_string();
        assert!(!e.chars().any(|c| c.is_control()), "{e:?}");
        assert!(e.starts_with("c.off: line "), "{e}");
    }
}
