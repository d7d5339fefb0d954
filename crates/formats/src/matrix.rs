//! Vertex functions and dense matrices as `.txt` or `.npy`.
//!
//! A `.txt` vector holds one value per line; a `.txt` matrix one row per line, values separated by
//! whitespace or commas. Blank lines and `#` comments are skipped; every value must be finite.
//! A `.npy` file holds a 1-D array (read as one column) or a 2-D array of any numeric dtype —
//! floats of 2, 4 or 8 bytes, signed and unsigned integers of 1 to 8 bytes (above 2^53 they lose
//! their last bits, as numpy's `astype(float)` does), booleans as 0 / 1 — in either byte order and
//! C or Fortran order. Matrices are returned row-major. Reading costs O(file size).

use crate::error::{ext, one_line, read_bytes, show, text};
use crate::FormatError;
use std::path::Path;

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

/// How a file's bytes are to be read.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MatrixFormat {
    /// Whitespace- or comma-separated text, one row per line.
    Text,
    /// numpy's `.npy`.
    Npy,
}

impl MatrixFormat {
    /// `.npy` for a path ending in `.npy` (any case), text otherwise.
    pub fn of(path: &Path) -> Self {
        if ext(path) == "npy" {
            MatrixFormat::Npy
        } else {
            MatrixFormat::Text
        }
    }
}

/// Read a matrix from `path`, `.npy` or text by its extension.
///
/// # Errors
/// [`FormatError::Io`] if the file cannot be read, [`FormatError::Parse`] naming the file (and the
/// line, for text) if its content is not a finite numeric matrix.
pub fn read_matrix(path: &Path) -> Result<Matrix, FormatError> {
    parse_matrix(&read_bytes(path)?, path, MatrixFormat::of(path))
}

/// Parse a matrix from `bytes`; `name` is the file named in errors.
///
/// # Errors
/// [`FormatError::Parse`] if the bytes are not a finite numeric matrix in `format`.
pub fn parse_matrix(
    bytes: &[u8],
    name: &Path,
    format: MatrixFormat,
) -> Result<Matrix, FormatError> {
    match format {
        MatrixFormat::Npy => parse_npy(bytes, name),
        MatrixFormat::Text => parse_text(bytes, name),
    }
}

fn parse_text(bytes: &[u8], path: &Path) -> Result<Matrix, FormatError> {
    let text = text(bytes, path)?;
    let mut data = Vec::new();
    let mut cols = None;
    let mut rows = 0;
    for (i, line) in text.lines().enumerate() {
        let at = |m: String| FormatError::parse(path, Some(i + 1), m);
        let line = line.split('#').next().unwrap_or("").trim();
        if line.is_empty() {
            continue;
        }
        let before = data.len();
        for tok in line.split(|c: char| c.is_whitespace() || c == ',') {
            if tok.is_empty() {
                continue;
            }
            let v: f64 = tok
                .parse()
                .map_err(|_| at(format!("'{}' is not a number", show(tok))))?;
            if !v.is_finite() {
                return Err(at(format!("value '{}' is not finite", show(tok))));
            }
            data.push(v);
        }
        let c = data.len() - before;
        match cols {
            None => cols = Some(c),
            Some(c0) if c0 != c => {
                return Err(at(format!("{c} values where the first row has {c0}")))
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

fn parse_npy(bytes: &[u8], path: &Path) -> Result<Matrix, FormatError> {
    let bad = |m: String| FormatError::parse(path, None, m);
    // Two things npyz does not check are checked first. It allocates the header length the
    // preamble declares (up to 4 GiB in versions 2 and 3) before reading it; and the
    // Python-literal parser it reads the header with takes time exponential in how deep brackets
    // nest (a 165-byte file with 22 open brackets ran past the fuzzer's 10-second limit).
    if let Some((major, declared, rest)) = npy_preamble(bytes) {
        if major > 1 && declared > rest.len() {
            return Err(bad(format!(
                "the header declares {declared} bytes, but only {} follow the preamble",
                rest.len()
            )));
        }
        let depth = nesting_depth(&rest[..declared.min(rest.len())]);
        if depth > MAX_HEADER_NESTING {
            return Err(bad(format!(
                "not a valid .npy file (its header nests brackets {depth} deep; a numeric array's \
                 needs 2, and more than {MAX_HEADER_NESTING} are not read)"
            )));
        }
    }
    let mut cursor = std::io::Cursor::new(bytes);
    let header = npyz::NpyHeader::from_reader(&mut cursor).map_err(|e| {
        bad(format!(
            "not a valid .npy file ({})",
            one_line(&e.to_string())
        ))
    })?;
    let data_bytes = &bytes[(cursor.position() as usize).min(bytes.len())..];
    let npy = npyz::NpyFile::with_header(header, data_bytes);
    let shape = npy.shape().to_vec();
    let order = npy.order();
    let dim = |d: u64| usize::try_from(d).map_err(|_| bad("the declared shape overflows".into()));
    let (rows, cols) = match shape.as_slice() {
        [n] => (dim(*n)?, 1usize),
        [r, c] => (dim(*r)?, dim(*c)?),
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
    let size = match npy.dtype() {
        npyz::DType::Plain(ts) => ts.num_bytes(),
        _ => None,
    };
    if let Some(size) = size {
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

/// The most brackets a `.npy` header may hold open at once. A numeric array's header holds two
/// (`{'descr': '<f8', 'fortran_order': False, 'shape': (2, 3), }`), a structured dtype a few more;
/// the time of the header parser npyz uses grows geometrically with the depth (it about doubles
/// per level), so a file of a few hundred bytes could hang a reader for hours.
const MAX_HEADER_NESTING: usize = 8;

/// The preamble of a `.npy` file: its major version, the header length it declares and the bytes
/// after it; `None` if `bytes` does not start with a version 1, 2 or 3 preamble.
fn npy_preamble(bytes: &[u8]) -> Option<(u8, usize, &[u8])> {
    match bytes {
        [b'\x93', b'N', b'U', b'M', b'P', b'Y', 1, 0, l0, l1, rest @ ..] => {
            Some((1, usize::from(u16::from_le_bytes([*l0, *l1])), rest))
        }
        [b'\x93', b'N', b'U', b'M', b'P', b'Y', major @ (2 | 3), 0, l0, l1, l2, l3, rest @ ..] => {
            let declared = u32::from_le_bytes([*l0, *l1, *l2, *l3]);
            Some((
                *major,
                usize::try_from(declared).unwrap_or(usize::MAX),
                rest,
            ))
        }
        _ => None,
    }
}

/// The most brackets (`(`, `[`, `{`) open at once in `text`, inside strings or not; a closing
/// bracket closes the innermost of any kind. O(`text.len()`).
fn nesting_depth(text: &[u8]) -> usize {
    let (mut depth, mut deepest) = (0usize, 0usize);
    for &b in text {
        match b {
            b'(' | b'[' | b'{' => {
                depth += 1;
                deepest = deepest.max(depth);
            }
            b')' | b']' | b'}' => depth = depth.saturating_sub(1),
            _ => {}
        }
    }
    deepest
}

/// The values of a `.npy` array as f64, in file order, whatever its numeric dtype. Complex,
/// dates, strings, objects and structured dtypes are refused, naming the dtype.
fn npy_values(npy: npyz::NpyFile<&[u8]>) -> Result<Vec<f64>, String> {
    use npyz::{DType, TypeChar};
    let dtype = npy.dtype();
    let DType::Plain(ts) = &dtype else {
        return Err(format!(
            "unsupported dtype {} (a structured or array dtype; expected numbers)",
            one_line(&dtype.descr())
        ));
    };
    fn conv<T: npyz::Deserialize>(
        npy: npyz::NpyFile<&[u8]>,
        f: impl Fn(T) -> f64,
    ) -> Result<Vec<f64>, String> {
        npy.into_vec::<T>()
            .map(|v| v.into_iter().map(f).collect())
            .map_err(|e| format!("cannot read the array data ({})", one_line(&e.to_string())))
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

/// Read a vertex function: a `.txt` with one value per line or a 1-D (or `n x 1`, or `1 x n`)
/// `.npy`. If `expected` is given, the number of values must match (the mesh's vertex count).
///
/// # Errors
/// As [`read_matrix`], and [`FormatError::Parse`] for a matrix of several rows and columns or a
/// count other than `expected`.
pub fn read_vector(path: &Path, expected: Option<usize>) -> Result<Vec<f64>, FormatError> {
    vector_of(read_matrix(path)?, path, expected)
}

/// [`read_vector`] on bytes; `name` is the file named in errors.
///
/// # Errors
/// As [`read_vector`].
pub fn parse_vector(
    bytes: &[u8],
    name: &Path,
    format: MatrixFormat,
    expected: Option<usize>,
) -> Result<Vec<f64>, FormatError> {
    vector_of(parse_matrix(bytes, name, format)?, name, expected)
}

fn vector_of(m: Matrix, path: &Path, expected: Option<usize>) -> Result<Vec<f64>, FormatError> {
    if m.cols > 1 && m.rows > 1 {
        return Err(FormatError::parse(
            path,
            None,
            format!(
                "expected one value per line, found a {} x {} matrix",
                m.rows, m.cols
            ),
        ));
    }
    if let Some(n) = expected {
        if m.data.len() != n {
            return Err(FormatError::parse(
                path,
                None,
                format!("{} values, but the mesh has {n} vertices", m.data.len()),
            ));
        }
    }
    Ok(m.data)
}

/// Encode a row-major `rows x cols` f64 matrix (a 1-D vector if `cols` is `None`) as `.npy`
/// bytes (`<f8`, C order). `data.len()` must be `rows * cols`.
///
/// # Panics
/// If `data.len()` is not `rows * cols` (a programming error, not an input error).
pub fn npy_bytes(data: &[f64], rows: usize, cols: Option<usize>) -> Vec<u8> {
    use npyz::WriterBuilder;
    assert_eq!(
        data.len(),
        rows * cols.unwrap_or(1),
        "npy_bytes: shape mismatch"
    );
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

/// The text form of a row-major matrix: one row per line, values in `{:.17e}` (exact round trip).
///
/// # Panics
/// If `data.len()` is not a multiple of `cols` (a programming error).
pub fn matrix_text(data: &[f64], cols: usize) -> String {
    let cols = cols.max(1);
    assert_eq!(data.len() % cols, 0, "matrix_text: shape mismatch");
    let mut s = String::with_capacity(data.len() * 24);
    for row in data.chunks(cols) {
        let line: Vec<String> = row.iter().map(|v| format!("{v:.17e}")).collect();
        s.push_str(&line.join(" "));
        s.push('\n');
    }
    s
}

/// The bytes of a matrix (`cols = Some(c)`) or vector (`None`) in `format`.
pub fn matrix_bytes(
    data: &[f64],
    rows: usize,
    cols: Option<usize>,
    format: MatrixFormat,
) -> Vec<u8> {
    match format {
        MatrixFormat::Npy => npy_bytes(data, rows, cols),
        MatrixFormat::Text => matrix_text(data, cols.unwrap_or(1)).into_bytes(),
    }
}
