//! Reading and writing the plain files the command line exchanges: vertex functions and matrices
//! (`.txt` or `.npy`), persistence diagrams (`.csv`), all written atomically.
//!
//! A `.txt` vector holds one value per line (blank lines and `#` comments are skipped); a `.txt`
//! matrix holds one whitespace-separated row per line. A `.npy` file holds a 1-D vector or a 2-D
//! matrix of any numeric dtype, C or Fortran order. Every writer writes to a temporary file beside the
//! destination and renames it into place, so an error never leaves a half-written file.

use crate::error::CliError;
use std::path::Path;
use tofu_persistence::Diagram;

/// A dense row-major matrix read from or written to a file.
#[derive(Debug, Clone, PartialEq)]
pub struct Matrix {
    /// Number of rows.
    pub rows: usize,
    /// Number of columns.
    pub cols: usize,
    /// `rows * cols` values, row-major.
    pub data: Vec<f64>,
}

fn ext(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|e| CliError::new(format!("{}: {e}", path.display())))
}

/// Read a matrix from `.npy` (1-D arrays are a single column) or whitespace `.txt`.
pub fn read_matrix(path: &Path) -> Result<Matrix, CliError> {
    let bytes = read_bytes(path)?;
    if ext(path) == "npy" {
        return read_npy(&bytes, path);
    }
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| CliError::new(format!("{}: not UTF-8 text ({e})", path.display())))?;
    let mut data = Vec::new();
    let mut cols = None;
    let mut rows = 0;
    for (i, line) in text.lines().enumerate() {
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let before = data.len();
        for tok in line.split(|c: char| c.is_whitespace() || c == ',') {
            if tok.is_empty() {
                continue;
            }
            let v: f64 = tok.parse().map_err(|_| {
                CliError::new(format!(
                    "{}: line {}: '{tok}' is not a number",
                    path.display(),
                    i + 1
                ))
            })?;
            if !v.is_finite() {
                return Err(CliError::new(format!(
                    "{}: line {}: value '{tok}' is not finite",
                    path.display(),
                    i + 1
                )));
            }
            data.push(v);
        }
        let c = data.len() - before;
        match cols {
            None => cols = Some(c),
            Some(c0) if c0 != c => {
                return Err(CliError::new(format!(
                    "{}: line {}: {c} values where the first row has {c0}",
                    path.display(),
                    i + 1
                )))
            }
            _ => {}
        }
        rows += 1;
    }
    Ok(Matrix {
        rows,
        cols: cols.unwrap_or(0),
        data,
    })
}

fn read_npy(bytes: &[u8], path: &Path) -> Result<Matrix, CliError> {
    let bad = |m: String| CliError::new(format!("{}: {m}", path.display()));
    let mut cursor = std::io::Cursor::new(bytes);
    let header = npyz::NpyHeader::from_reader(&mut cursor)
        .map_err(|e| bad(format!("not a valid .npy file ({e})")))?;
    let data_bytes = &bytes[cursor.position() as usize..];
    let npy = npyz::NpyFile::with_header(header, data_bytes);
    let shape = npy.shape().to_vec();
    let order = npy.order();
    let (rows, cols) = match shape.as_slice() {
        [n] => (*n as usize, 1usize),
        [r, c] => (*r as usize, *c as usize),
        s => {
            return Err(bad(format!(
                "expected a 1-D or 2-D array, found shape {s:?}"
            )))
        }
    };
    let total = rows
        .checked_mul(cols)
        .ok_or_else(|| bad("the declared shape overflows".into()))?;
    // The data must hold what the header declares: a truncated file or a lying header is refused
    // before anything is allocated from the declared shape.
    if let Some(size) = match npy.dtype() {
        npyz::DType::Plain(ts) => ts.num_bytes(),
        _ => None,
    } {
        let need = total.checked_mul(size);
        if need.is_none_or(|need| need > data_bytes.len()) {
            return Err(bad(format!(
                "the header declares {rows} x {cols} values of {size} bytes, but the file holds \
                 only {} bytes of data",
                data_bytes.len()
            )));
        }
    }
    let values = npy_values(npy).map_err(bad)?;
    if values.len() != total {
        return Err(bad(format!(
            "expected {total} values, read {}",
            values.len()
        )));
    }
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        return Err(bad(format!("value {i} is not finite ({})", values[i])));
    }
    let data = match order {
        npyz::Order::C => values,
        npyz::Order::Fortran => {
            let mut d = vec![0.0; total];
            for c in 0..cols {
                for r in 0..rows {
                    d[r * cols + c] = values[c * rows + r];
                }
            }
            d
        }
    };
    Ok(Matrix { rows, cols, data })
}

/// The values of a `.npy` array as f64, in file order, whatever its numeric dtype: floats of 2, 4
/// or 8 bytes, signed and unsigned integers of 1, 2, 4 or 8 bytes (integers above 2^53 lose their
/// last bits, as in numpy's own `astype(float)`), booleans as 0 / 1; either byte order. Complex,
/// dates, strings, objects and structured dtypes are refused, naming the dtype.
fn npy_values(npy: npyz::NpyFile<&[u8]>) -> Result<Vec<f64>, String> {
    use npyz::{DType, TypeChar};
    let dtype = npy.dtype();
    let DType::Plain(ts) = &dtype else {
        return Err(format!(
            "unsupported dtype {} (a structured or array dtype; expected numbers)",
            dtype.descr()
        ));
    };
    fn conv<T: npyz::Deserialize>(
        npy: npyz::NpyFile<&[u8]>,
        f: impl Fn(T) -> f64,
    ) -> Result<Vec<f64>, String> {
        npy.into_vec::<T>()
            .map(|v| v.into_iter().map(f).collect())
            .map_err(|e| format!("cannot read the array data ({e})"))
    }
    match (ts.type_char(), ts.size_field()) {
        (TypeChar::Float, 8) => conv::<f64>(npy, |x| x),
        (TypeChar::Float, 4) => conv::<f32>(npy, f64::from),
        (TypeChar::Float, 2) => conv::<half::f16>(npy, f64::from),
        (TypeChar::Int, 8) => conv::<i64>(npy, |x| x as f64),
        (TypeChar::Int, 4) => conv::<i32>(npy, f64::from),
        (TypeChar::Int, 2) => conv::<i16>(npy, f64::from),
        (TypeChar::Int, 1) => conv::<i8>(npy, f64::from),
        (TypeChar::Uint, 8) => conv::<u64>(npy, |x| x as f64),
        (TypeChar::Uint, 4) => conv::<u32>(npy, f64::from),
        (TypeChar::Uint, 2) => conv::<u16>(npy, f64::from),
        (TypeChar::Uint, 1) => conv::<u8>(npy, f64::from),
        (TypeChar::Bool, 1) => conv::<bool>(npy, |b| if b { 1.0 } else { 0.0 }),
        _ => Err(format!(
            "unsupported dtype '{ts}' (expected a float, integer or bool array)"
        )),
    }
}

/// Read a vertex function: a `.txt` with one value per line or a 1-D (or `n x 1`) `.npy`.
/// If `expected` is given, the number of values must match (it is the number of mesh vertices).
pub fn read_vector(path: &Path, expected: Option<usize>) -> Result<Vec<f64>, CliError> {
    let m = read_matrix(path)?;
    if m.cols > 1 && m.rows > 1 {
        return Err(CliError::new(format!(
            "{}: expected one value per line, found a {} x {} matrix",
            path.display(),
            m.rows,
            m.cols
        )));
    }
    if let Some(n) = expected {
        if m.data.len() != n {
            return Err(CliError::new(format!(
                "{}: {} values, but the mesh has {n} vertices",
                path.display(),
                m.data.len()
            )));
        }
    }
    Ok(m.data)
}

/// Write `bytes` to `path` atomically: a temporary file in the same directory, then a rename
/// ([`tofu_render::io::write_atomic`], one implementation for the pictures and every other output).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    tofu_render::io::write_atomic(path, bytes).map_err(|e| CliError::new(e.to_string()))
}

/// Encode a row-major `rows x cols` f64 matrix (a vector if `cols` is `None`) as `.npy` bytes.
pub fn npy_bytes(data: &[f64], rows: usize, cols: Option<usize>) -> Vec<u8> {
    use npyz::WriterBuilder;
    let shape: Vec<u64> = match cols {
        Some(c) => vec![rows as u64, c as u64],
        None => vec![rows as u64],
    };
    let mut out = Vec::new();
    {
        let mut w = npyz::WriteOptions::new()
            .default_dtype()
            .shape(&shape)
            .writer(&mut out)
            .begin_nd()
            .expect("writing to memory cannot fail");
        w.extend(data.iter().copied())
            .expect("writing to memory cannot fail");
        w.finish().expect("writing to memory cannot fail");
    }
    out
}

/// Write a matrix (`cols = Some(c)`) or vector (`None`) to `.npy` or `.txt` (by extension).
pub fn write_matrix(
    path: &Path,
    data: &[f64],
    rows: usize,
    cols: Option<usize>,
) -> Result<(), CliError> {
    if ext(path) == "npy" {
        return write_atomic(path, &npy_bytes(data, rows, cols));
    }
    let c = cols.unwrap_or(1);
    let mut s = String::with_capacity(data.len() * 24);
    for r in 0..rows {
        let row = &data[r * c..(r + 1) * c];
        let line: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
        s.push_str(&line.join(" "));
        s.push('\n');
    }
    write_atomic(path, s.as_bytes())
}

/// The CSV text of a diagram: header `birth,death,birth_vertex,death_vertex`, then one point per
/// line in the diagram's order (most persistent first).
pub fn diagram_csv(d: &Diagram) -> String {
    let mut s = String::from("birth,death,birth_vertex,death_vertex\n");
    for p in &d.points {
        s.push_str(&format!(
            "{},{},{},{}\n",
            p.birth, p.death, p.birth_vertex, p.death_vertex
        ));
    }
    s
}

/// Read a diagram from CSV: a header naming at least `birth` and `death` columns (any order, other
/// columns ignored), or no header and the first two columns. A header alone is an empty diagram.
/// `inf` and `-inf` are accepted as deaths.
pub fn read_diagram_csv(path: &Path) -> Result<Vec<[f64; 2]>, CliError> {
    let bytes = read_bytes(path)?;
    let text = std::str::from_utf8(&bytes)
        .map_err(|e| CliError::new(format!("{}: not UTF-8 text ({e})", path.display())))?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .peekable();
    let (mut bi, mut di) = (0usize, 1usize);
    if let Some((_, first)) = lines.peek() {
        let cells: Vec<&str> = first.split(',').map(str::trim).collect();
        if cells.iter().any(|c| c.parse::<f64>().is_err()) {
            let find = |name: &str| cells.iter().position(|c| c.eq_ignore_ascii_case(name));
            match (find("birth"), find("death")) {
                (Some(b), Some(d)) => {
                    bi = b;
                    di = d;
                }
                _ => {
                    return Err(CliError::new(format!(
                        "{}: line 1: the header must name 'birth' and 'death' columns",
                        path.display()
                    )))
                }
            }
            lines.next();
        }
    }
    let mut out = Vec::new();
    for (i, line) in lines {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |j: usize| -> Result<f64, CliError> {
            let c = cells.get(j).ok_or_else(|| {
                CliError::new(format!(
                    "{}: line {}: missing column {}",
                    path.display(),
                    i + 1,
                    j + 1
                ))
            })?;
            let v: f64 = c.parse().map_err(|_| {
                CliError::new(format!(
                    "{}: line {}: '{c}' is not a number",
                    path.display(),
                    i + 1
                ))
            })?;
            if v.is_nan() {
                return Err(CliError::new(format!(
                    "{}: line {}: NaN in a diagram",
                    path.display(),
                    i + 1
                )));
            }
            Ok(v)
        };
        out.push([get(bi)?, get(di)?]);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    //! The `.npy` reader on files numpy itself wrote (`tests/fixtures/npy`, made by
    //! `make_fixtures.py` there) and on the round trip through [`npy_bytes`].
    use super::*;
    use std::path::PathBuf;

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
            "le_f8", "be_f8", "le_f4", "be_f4", "le_f2", "le_i8", "be_i8", "le_i4", "be_i4",
        ]
        .iter()
        .chain(&["le_i2", "i1"])
        {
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
}
