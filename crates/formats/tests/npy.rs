//! The `.npy` reader on files numpy itself wrote (`tests/fixtures/npy`, made by
//! `make_fixtures.py` there) and on the round trip through `npy_bytes`.
use std::path::PathBuf;
use tofu_formats::matrix::{npy_bytes, read_matrix, read_vector, Matrix};
use tofu_formats::output::write_atomic;

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/fixtures/npy")
        .join(name)
}

fn read(name: &str) -> Result<Matrix, String> {
    read_matrix(&fixture(name)).map_err(|e| e.to_string())
}

#[test]
fn every_numeric_dtype_and_byte_order_reads() {
    let signed = [-2.0, -1.0, 0.0, 1.0, 2.0];
    for t in [
        "le_f8", "be_f8", "le_f4", "be_f4", "le_f2", "le_i8", "be_i8", "le_i4", "be_i4", "le_i2",
        "i1",
    ] {
        let m = read(&format!("vec_{t}.npy")).unwrap();
        assert_eq!((m.rows, m.cols), (5, 1), "{t}");
        assert_eq!(m.data, signed, "{t}");
    }
    for t in ["le_u8", "be_u4", "le_u2", "u1"] {
        let m = read(&format!("vec_{t}.npy")).unwrap();
        assert_eq!(m.data, [0.0, 1.0, 2.0, 3.0, 250.0], "{t}");
    }
    assert_eq!(read("vec_bool.npy").unwrap().data, [1.0, 0.0, 1.0]);
    let col = read("col_le_f8.npy").unwrap();
    assert_eq!((col.rows, col.cols, col.data), (5, 1, signed.to_vec()));
}

#[test]
fn c_and_fortran_order_give_the_same_row_major_matrix() {
    for name in ["mat_c_le_f8", "mat_f_le_f8", "mat_f_be_i4", "mat_c_f4"] {
        let m = read(&format!("{name}.npy")).unwrap();
        assert_eq!((m.rows, m.cols), (3, 2), "{name}");
        assert_eq!(m.data, [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], "{name}");
    }
}

#[test]
fn vectors_accept_n_and_n_by_1_and_refuse_wider_matrices() {
    assert_eq!(
        read_vector(&fixture("col_le_f8.npy"), Some(5))
            .unwrap()
            .len(),
        5
    );
    assert_eq!(
        read_vector(&fixture("vec_le_i8.npy"), None).unwrap().len(),
        5
    );
    let e = read_vector(&fixture("mat_c_le_f8.npy"), None)
        .unwrap_err()
        .to_string();
    assert!(e.contains("3 x 2"), "{e}");
    let e = read_vector(&fixture("vec_le_f8.npy"), Some(6))
        .unwrap_err()
        .to_string();
    assert!(e.contains("5 values") && e.contains("6 vertices"), "{e}");
}

#[test]
fn refusals_are_one_line_naming_the_file() {
    for (name, what) in [
        ("bad_complex.npy", "unsupported dtype"),
        ("bad_string.npy", "unsupported dtype"),
        ("bad_scalar.npy", "1-D or 2-D"),
        ("bad_3d.npy", "1-D or 2-D"),
        ("bad_truncated_data.npy", "only 32 bytes of data"),
        ("bad_truncated_header.npy", "not a valid .npy file"),
        ("bad_lying_shape.npy", "1000000000000 x 1 values"),
    ] {
        let e = read(name).unwrap_err();
        assert!(e.contains(name) && e.contains(what), "{name}: {e}");
        assert!(!e.contains('\n'), "{name}: {e}");
    }
}

#[test]
fn what_tofu_writes_it_reads() {
    let dir = tempfile::tempdir().unwrap();
    let data = [0.25, -3.5, 1e-300, 7.0, 8.0, 9.0];
    for (rows, cols) in [(6, None), (3, Some(2)), (6, Some(1))] {
        let p = dir.path().join("x.npy");
        write_atomic(&p, &npy_bytes(&data, rows, cols)).unwrap();
        let m = read_matrix(&p).unwrap();
        assert_eq!((m.rows, m.cols), (rows, cols.unwrap_or(1)));
        assert_eq!(m.data, data);
    }
}
