//! Write-then-read round trips for every format, hand-written files exercising what the readers
//! accept (both PLY endiannesses, every scalar type, extra properties and elements, polygons, OBJ
//! reference forms, OFF variants), atomic writes, and the FAUST file when it is present.

mod shared;
use shared::shared_data;

use std::path::{Path, PathBuf};
use tofu_geometry::io::{
    read_mesh, read_obj, read_off, read_ply, write_obj, write_off, write_ply, PlyFormat,
    VertexAttributes,
};
use tofu_geometry::{GeometryError, TriMesh};

fn tmpdir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("tofu-io-{}-{tag}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An octahedron with awkward coordinates (not exactly representable in decimal or in f32).
fn octahedron() -> TriMesh {
    let s = 1.0 / 3.0;
    TriMesh::new(
        vec![
            [1.0 + s, 0.0, 0.0],
            [-1.0, 0.1, 0.0],
            [0.0, std::f64::consts::PI, 0.0],
            [0.0, -1.0, 1e-300],
            [0.0, 0.0, 1.0 / 7.0],
            [0.0, 0.0, -123456.789],
        ],
        vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ],
    )
    .unwrap()
}

fn name() -> &'static Path {
    Path::new("test.mesh")
}

#[test]
fn ply_round_trips_exactly_in_every_encoding() {
    let d = tmpdir("ply");
    let m = octahedron();
    let colors: Vec<[u8; 3]> = (0..6).map(|i| [i as u8, 255 - i as u8, 7]).collect();
    let f: Vec<f64> = (0..6).map(|i| i as f64 * 0.1).collect();
    let g: Vec<f64> = (0..6).map(|i| -(i as f64) - 1.0).collect();
    let attrs = VertexAttributes {
        colors: Some(&colors),
        scalars: vec![("f", &f), ("g", &g)],
    };
    for format in [
        PlyFormat::Ascii,
        PlyFormat::BinaryLittleEndian,
        PlyFormat::BinaryBigEndian,
    ] {
        for a in [&VertexAttributes::default(), &attrs] {
            let p = d.join(format!("m-{format:?}-{}.ply", a.scalars.len()));
            write_ply(&p, &m, a, format).unwrap();
            let back = read_mesh(&p).unwrap();
            assert_eq!(back, m, "{format:?}");
        }
    }
    // The attributes are really in the file, with the values given.
    let p = d.join("ascii-attrs.ply");
    write_ply(&p, &m, &attrs, PlyFormat::Ascii).unwrap();
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains("property uchar red\n"));
    assert!(text.contains("property double f\nproperty double g\n"));
    let first_vertex = text
        .split("end_header\n")
        .nth(1)
        .unwrap()
        .lines()
        .next()
        .unwrap();
    assert_eq!(
        first_vertex,
        format!("{} 0 0 0 255 7 0 -1", 1.0 + 1.0 / 3.0)
    );
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn off_and_obj_round_trip_exactly() {
    let d = tmpdir("offobj");
    let m = octahedron();
    let p = d.join("m.off");
    write_off(&p, &m).unwrap();
    assert_eq!(read_mesh(&p).unwrap(), m);
    let p = d.join("M.OBJ");
    write_obj(&p, &m).unwrap();
    assert_eq!(read_mesh(&p).unwrap(), m);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn writers_reject_bad_attributes_before_writing() {
    let d = tmpdir("badattr");
    let m = octahedron();
    let p = d.join("x.ply");
    let short = [1.0; 5];
    let nan = [0.0, 1.0, f64::NAN, 0.0, 0.0, 0.0];
    let ok = [0.0; 6];
    let colors = [[0u8; 3]; 4];
    let cases: Vec<VertexAttributes> = vec![
        VertexAttributes {
            colors: None,
            scalars: vec![("f", &short)],
        },
        VertexAttributes {
            colors: None,
            scalars: vec![("f", &nan)],
        },
        VertexAttributes {
            colors: None,
            scalars: vec![("has space", &ok)],
        },
        VertexAttributes {
            colors: None,
            scalars: vec![("x", &ok)],
        },
        VertexAttributes {
            colors: None,
            scalars: vec![("f", &ok), ("f", &ok)],
        },
        VertexAttributes {
            colors: Some(&colors),
            scalars: vec![],
        },
    ];
    for a in &cases {
        let e = write_ply(&p, &m, a, PlyFormat::BinaryLittleEndian).unwrap_err();
        assert!(matches!(e, GeometryError::InvalidArgument(_)), "{e}");
        assert!(!p.exists());
    }
    // Nothing else (no temporary file) was left in the directory either.
    assert_eq!(std::fs::read_dir(&d).unwrap().count(), 0);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn failed_write_leaves_the_old_file_and_no_temporary() {
    let d = tmpdir("atomic");
    let m = octahedron();
    // The destination is a directory: the final rename fails, nothing half-written remains.
    let target = d.join("occupied.off");
    std::fs::create_dir(&target).unwrap();
    std::fs::write(target.join("keep"), b"x").unwrap();
    let e = write_off(&target, &m).unwrap_err();
    assert!(matches!(e, GeometryError::Io { .. }), "{e}");
    let names: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, vec![std::ffi::OsString::from("occupied.off")]);
    // A directory that does not exist: an Io error naming the path.
    let missing = d.join("no/such/dir/m.ply");
    let e = write_ply(&missing, &m, &VertexAttributes::default(), PlyFormat::Ascii).unwrap_err();
    assert!(e.to_string().contains("no/such/dir/m.ply"), "{e}");
    // Overwriting an existing file replaces it whole.
    let p = d.join("m.obj");
    std::fs::write(&p, b"old contents").unwrap();
    write_obj(&p, &m).unwrap();
    assert_eq!(read_mesh(&p).unwrap(), m);
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn read_mesh_dispatches_by_extension() {
    let e = read_mesh(Path::new("/nonexistent/a.stl")).unwrap_err();
    assert!(matches!(e, GeometryError::UnknownFormat { .. }), "{e}");
    let e = read_mesh(Path::new("/nonexistent/noext")).unwrap_err();
    assert!(matches!(e, GeometryError::UnknownFormat { .. }), "{e}");
    let e = read_mesh(Path::new("/nonexistent/a.Ply")).unwrap_err();
    assert!(matches!(e, GeometryError::Io { .. }), "{e}");
    assert!(e.to_string().contains("/nonexistent/a.Ply"));
}

/// Append a value of PLY type `ty` in the given endianness.
fn put(out: &mut Vec<u8>, ty: &str, v: f64, big: bool) {
    macro_rules! b {
        ($x:expr) => {
            if big {
                out.extend_from_slice(&$x.to_be_bytes())
            } else {
                out.extend_from_slice(&$x.to_le_bytes())
            }
        };
    }
    match ty {
        "char" | "int8" => b!(v as i8),
        "uchar" | "uint8" => b!(v as u8),
        "short" | "int16" => b!(v as i16),
        "ushort" | "uint16" => b!(v as u16),
        "int" | "int32" => b!(v as i32),
        "uint" | "uint32" => b!(v as u32),
        "float" | "float32" => b!(v as f32),
        "double" | "float64" => b!(v),
        _ => panic!("bad type {ty}"),
    }
}

/// A quad-and-triangle mesh (a square pyramid without its base... plus the base as a quad) written
/// by hand with extra vertex properties before, between and after x, y, z, an extra element before
/// and after the faces, an extra face list and scalar, in a given encoding and with given types.
fn pyramid_ply(format: &str, coord: &str, count: &str, index: &str) -> Vec<u8> {
    let big = format == "binary_big_endian";
    let ascii = format == "ascii";
    let verts: [[f64; 3]; 5] = [
        [0.0, 0.0, 0.0],
        [2.0, 0.0, 0.0],
        [2.0, 2.0, 0.0],
        [0.0, 2.0, 0.0],
        [1.0, 1.0, 3.0],
    ];
    let polys: Vec<Vec<usize>> = vec![
        vec![3, 2, 1, 0],
        vec![0, 1, 4],
        vec![1, 2, 4],
        vec![2, 3, 4],
        vec![3, 0, 4],
    ];
    let mut h = String::new();
    h.push_str("ply\r\n");
    h.push_str(&format!("format {format} 1.0\n"));
    h.push_str("comment made by hand\nobj_info nothing\n");
    h.push_str(
        "element material 2\nproperty uchar ambient_red\nproperty list uchar float coeffs\n",
    );
    h.push_str("element vertex 5\n");
    h.push_str("property float quality\n");
    h.push_str(&format!("property {coord} z\n"));
    h.push_str("property uchar red\nproperty list uint8 int16 neighbours\n");
    h.push_str(&format!("property {coord} x\n"));
    h.push_str("property double nx\n");
    h.push_str(&format!("property {coord} y\n"));
    h.push_str("property ushort tag\n");
    h.push_str("element face 5\nproperty int flags\n");
    h.push_str(&format!("property list {count} {index} vertex_indices\n"));
    h.push_str("property list uchar float texcoord\nproperty short after\n");
    h.push_str("element edge 3\nproperty int vertex1\nproperty int vertex2\n");
    h.push_str("end_header\n");
    let mut out = h.into_bytes();
    let mut text = String::new();
    // materials
    for k in 0..2 {
        if ascii {
            text.push_str(&format!("{k} 2 0.5 0.25\n"));
        } else {
            put(&mut out, "uchar", k as f64, big);
            put(&mut out, "uchar", 2.0, big);
            put(&mut out, "float", 0.5, big);
            put(&mut out, "float", 0.25, big);
        }
    }
    for (i, v) in verts.iter().enumerate() {
        let nb: Vec<f64> = (0..i).map(|j| j as f64).collect();
        if ascii {
            text.push_str(&format!(
                "0.5 {} 200 {} {} {} 1e-3 {} 7\n",
                v[2],
                nb.len(),
                nb.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(" "),
                v[0],
                v[1]
            ));
        } else {
            put(&mut out, "float", 0.5, big);
            put(&mut out, coord, v[2], big);
            put(&mut out, "uchar", 200.0, big);
            put(&mut out, "uint8", nb.len() as f64, big);
            for x in &nb {
                put(&mut out, "int16", *x, big);
            }
            put(&mut out, coord, v[0], big);
            put(&mut out, "double", 1e-3, big);
            put(&mut out, coord, v[1], big);
            put(&mut out, "ushort", 7.0, big);
        }
    }
    for p in &polys {
        if ascii {
            text.push_str(&format!(
                "-5 {} {} 2 0.1 0.2 -3\n",
                p.len(),
                p.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            ));
        } else {
            put(&mut out, "int", -5.0, big);
            put(&mut out, count, p.len() as f64, big);
            for &x in p {
                put(&mut out, index, x as f64, big);
            }
            put(&mut out, "uchar", 2.0, big);
            put(&mut out, "float", 0.1, big);
            put(&mut out, "float", 0.2, big);
            put(&mut out, "short", -3.0, big);
        }
    }
    for e in 0..3 {
        if ascii {
            text.push_str(&format!("{e} {}\n", e + 1));
        } else {
            put(&mut out, "int", e as f64, big);
            put(&mut out, "int", e as f64 + 1.0, big);
        }
    }
    out.extend_from_slice(text.as_bytes());
    out
}

fn expected_pyramid() -> TriMesh {
    TriMesh::new(
        vec![
            [0.0, 0.0, 0.0],
            [2.0, 0.0, 0.0],
            [2.0, 2.0, 0.0],
            [0.0, 2.0, 0.0],
            [1.0, 1.0, 3.0],
        ],
        vec![
            [3, 2, 1],
            [3, 1, 0],
            [0, 1, 4],
            [1, 2, 4],
            [2, 3, 4],
            [3, 0, 4],
        ],
    )
    .unwrap()
}

#[test]
fn ply_reads_any_types_extra_properties_and_elements_in_every_encoding() {
    let coords = [
        "char", "uchar", "short", "ushort", "int", "uint", "float", "double", "int8", "uint8",
        "int16", "uint16", "int32", "uint32", "float32", "float64",
    ];
    let counts = ["uchar", "char", "ushort", "int", "uint32"];
    let indices = ["int", "uint", "short", "ushort", "uchar", "int8", "int32"];
    let mut n = 0;
    for format in ["ascii", "binary_little_endian", "binary_big_endian"] {
        for (k, coord) in coords.iter().enumerate() {
            let count = counts[k % counts.len()];
            let index = indices[k % indices.len()];
            let bytes = pyramid_ply(format, coord, count, index);
            let m = read_ply(&bytes, name())
                .unwrap_or_else(|e| panic!("{format} {coord} {count} {index}: {e}"));
            assert_eq!(m, expected_pyramid(), "{format} {coord} {count} {index}");
            n += 1;
        }
    }
    assert_eq!(n, 48);
}

#[test]
fn ply_vertex_index_alias_and_point_clouds() {
    let t = b"ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uchar uint vertex_index\nend_header\n\
0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    let m = read_ply(t, name()).unwrap();
    assert_eq!(m.faces(), &[[0, 1, 2]]);
    let t = b"ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty double x\n\
property double y\nproperty double z\nend_header\n";
    let mut b = t.to_vec();
    for x in [1.5f64, -2.0, 3.25] {
        b.extend_from_slice(&x.to_le_bytes());
    }
    let m = read_ply(&b, name()).unwrap();
    assert_eq!(m.vertices(), &[[1.5, -2.0, 3.25]]);
    assert_eq!(m.n_faces(), 0);
}

#[test]
fn off_variants() {
    let plain = b"OFF\n4 2 5\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n3 0 2 3\n";
    let m = read_off(plain, name()).unwrap();
    assert_eq!(m.faces(), &[[0, 1, 2], [0, 2, 3], [0, 2, 3]]);
    let counts_on_header = b"OFF 3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    assert_eq!(read_off(counts_on_header, name()).unwrap().n_faces(), 1);
    let coff = b"# a comment first\nCOFF\r\n# counts follow\r\n3 1 3\r\n\r\n0 0 0 255 0 0 255\r\n\
1 0 0 0 255 0 255 # trailing comment\r\n0 1 0 0 0 255 255\r\n3 0 1 2 0.5 0.5 0.5\r\n\n# end\n";
    let m = read_off(coff, name()).unwrap();
    assert_eq!(m.vertices()[1], [1.0, 0.0, 0.0]);
    assert_eq!(m.faces(), &[[0, 1, 2]]);
    let noff = b"NOFF\n3 1\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 2 1 0\n";
    assert_eq!(read_off(noff, name()).unwrap().faces(), &[[2, 1, 0]]);
    for kw in ["CNOFF", "STCNOFF", "STOFF"] {
        let t = format!("{kw}\n3 1 0\n0 0 0 1 2 3 4 5 6 7 8 9\n1 0 0\n0 1 0\n3 0 1 2\n");
        assert_eq!(read_off(t.as_bytes(), name()).unwrap().n_faces(), 1, "{kw}");
    }
}

#[test]
fn obj_reference_forms_and_ignored_statements() {
    let t = b"# comment\nmtllib a.mtl\no thing\ng group\ns 1\n\
v 0 0 0\nv 1 0 0 1.0\nv 1 1 0 0.5 0.5 0.5\nv 0 1 0\n\
vt 0 0\nvt 1 0\nvn 0 0 1\nvp 0.5\nusemtl red\nl 1 2\n\
f 1 2 3\nf 1/1 3/2 4/1\nf 1/1/1 2/2/1 3/1/1\nf 1//1 3//1 4//1\n\
f -4 -3 -2 -1\ncstype bezier\n";
    let m = read_obj(t, name()).unwrap();
    assert_eq!(m.n_vertices(), 4);
    assert_eq!(
        m.faces(),
        &[
            [0, 1, 2],
            [0, 2, 3],
            [0, 1, 2],
            [0, 2, 3],
            [0, 1, 2],
            [0, 2, 3]
        ]
    );
    // Relative references are relative to the vertices defined so far.
    let t = b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf -3 -2 -1\nv 5 5 5\nf -4 -3 -1\n";
    let m = read_obj(t, name()).unwrap();
    assert_eq!(m.faces(), &[[0, 1, 2], [0, 1, 3]]);
    // Forward references (to a vertex defined later) are accepted.
    let t = b"f 1 2 3\nv 0 0 0\nv 1 0 0\nv 0 1 0\n";
    assert_eq!(read_obj(t, name()).unwrap().n_faces(), 1);
}

#[test]
fn faust_file_reads_fast_and_round_trips() {
    let path = &shared_data("faust/tr_reg_000.ply");
    if !path.exists() {
        eprintln!("FAUST file {} absent: skipping", path.display());
        return;
    }
    let bytes = std::fs::read(path).unwrap();
    let m = read_ply(&bytes, path).unwrap();
    assert_eq!(m.n_vertices(), 6890);
    assert_eq!(m.n_faces(), 13776);
    let area = m.area();
    assert!(area > 0.5 && area < 3.0, "area {area}");
    let t = std::time::Instant::now();
    let reps = 20;
    for _ in 0..reps {
        std::hint::black_box(read_ply(&bytes, path).unwrap());
    }
    eprintln!(
        "read_ply(tr_reg_000.ply, {} bytes): {:.3} ms per read",
        bytes.len(),
        t.elapsed().as_secs_f64() * 1e3 / reps as f64
    );
    let d = tmpdir("faust");
    for (file, format) in [
        ("a.ply", Some(PlyFormat::BinaryLittleEndian)),
        ("b.ply", Some(PlyFormat::Ascii)),
        ("c.off", None),
        ("d.obj", None),
    ] {
        let p = d.join(file);
        match format {
            Some(f) => write_ply(&p, &m, &VertexAttributes::default(), f).unwrap(),
            None if file.ends_with(".off") => write_off(&p, &m).unwrap(),
            None => write_obj(&p, &m).unwrap(),
        }
        assert_eq!(read_mesh(&p).unwrap(), m, "{file}");
    }
    std::fs::remove_dir_all(&d).unwrap();
}

#[test]
fn faust_5k_off_reads() {
    let path = &shared_data("faust_5k/tr_reg_000.off");
    if !path.exists() {
        eprintln!("FAUST 5k file {} absent: skipping", path.display());
        return;
    }
    let m = read_mesh(path).unwrap();
    assert!(m.n_vertices() > 4000 && m.n_faces() > 8000);
}

mod random_round_trips {
    use super::*;
    use proptest::prelude::*;

    fn any_finite() -> impl Strategy<Value = f64> {
        prop_oneof![
            proptest::num::f64::NORMAL | proptest::num::f64::SUBNORMAL | proptest::num::f64::ZERO,
            (-1000i32..1000).prop_map(|i| i as f64 / 8.0),
        ]
    }

    fn random_mesh() -> impl Strategy<Value = TriMesh> {
        (1usize..12).prop_flat_map(|n| {
            (
                proptest::collection::vec([any_finite(), any_finite(), any_finite()], n),
                proptest::collection::vec([0..n, 0..n, 0..n], 0..20),
            )
                .prop_map(|(v, f)| TriMesh::new(v, f).unwrap())
        })
    }

    fn bits(m: &TriMesh) -> Vec<[u64; 3]> {
        m.vertices().iter().map(|v| v.map(f64::to_bits)).collect()
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Every writer followed by `read_mesh` gives back the same faces and bit-identical
        /// coordinates (including subnormals, extremes and signed zeros).
        #[test]
        fn write_then_read_is_the_identity(m in random_mesh()) {
            let d = tmpdir("prop");
            let scalar: Vec<f64> = (0..m.n_vertices()).map(|i| i as f64).collect();
            let attrs = VertexAttributes { colors: None, scalars: vec![("s", &scalar)] };
            for (file, format) in [
                ("a.ply", Some(PlyFormat::Ascii)),
                ("l.ply", Some(PlyFormat::BinaryLittleEndian)),
                ("b.ply", Some(PlyFormat::BinaryBigEndian)),
                ("m.off", None),
                ("m.obj", None),
            ] {
                let p = d.join(file);
                match format {
                    Some(f) => write_ply(&p, &m, &attrs, f).unwrap(),
                    None if file.ends_with(".off") => write_off(&p, &m).unwrap(),
                    None => write_obj(&p, &m).unwrap(),
                }
                let back = read_mesh(&p).unwrap();
                prop_assert_eq!(back.faces(), m.faces(), "{}", file);
                prop_assert_eq!(bits(&back), bits(&m), "{}", file);
            }
            std::fs::remove_dir_all(&d).unwrap();
        }
    }
}
