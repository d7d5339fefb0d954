//! numpy in and out, and library errors as Python exceptions.
//!
//! # Inputs
//! [`f64_array`] borrows a C-contiguous, aligned `float64` array in place (no copy) and converts
//! anything else — another real dtype, the other byte order, a Fortran-ordered or strided view, a
//! list — with one `numpy.ascontiguousarray(x, dtype=float64)`. [`index_array`] does the same for
//! `int64` (the libraries then take `usize` indices, which is one more pass that also checks every
//! index). Booleans, complex numbers, strings and objects are refused with a `ValueError` that
//! names the argument.
//!
//! # Outputs
//! Arrays are built from owned `Vec`s without a copy (numpy takes the `Vec` as its buffer);
//! matrices held by the libraries as column-major faer `Mat`s are written once into row-major
//! (C-ordered) `Vec`s.
//!
//! # Errors
//! Every library error becomes a `ValueError` with the library's message, which is the message the
//! CLI prints after `error: `; an error reading or writing a file becomes an `OSError` (its
//! subclass `FileNotFoundError`, `PermissionError` or `IsADirectoryError` when the operating
//! system says so) with the same message.

use faer::Mat;
use numpy::ndarray::Array2;
use numpy::prelude::*;
use numpy::{Element, PyArray1, PyArray2, PyArrayDyn, PyReadonlyArrayDyn};
use pyo3::exceptions::{
    PyFileNotFoundError, PyIsADirectoryError, PyOSError, PyPermissionError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyModule};
use std::fmt::Display;

/// A `(n, k)` float64 result.
pub type F64Matrix<'py> = Bound<'py, PyArray2<f64>>;
/// A `(n,)` float64 result.
pub type F64Vector<'py> = Bound<'py, PyArray1<f64>>;
/// A `(n, k)` int64 result.
pub type I64Matrix<'py> = Bound<'py, PyArray2<i64>>;
/// `(V (n, 3) float64, F (m, 3) int64)`.
pub type MeshArrays<'py> = (F64Matrix<'py>, I64Matrix<'py>);
/// `(evals (k,), evecs (n, k), mass (n,))`.
pub type BasisArrays<'py> = (F64Vector<'py>, F64Matrix<'py>, F64Vector<'py>);
/// `(diagram (p, 2) float64, vertices (p, 2) int64)`.
pub type DiagramArrays<'py> = (F64Matrix<'py>, I64Matrix<'py>);

/// A `ValueError` with this message.
pub fn value_error(message: impl Into<String>) -> PyErr {
    PyValueError::new_err(message.into())
}

/// Any library error as a `ValueError` with its message (the CLI's, after `error: `).
pub fn lib_err(e: impl Display) -> PyErr {
    value_error(e.to_string())
}

/// An I/O error as the matching `OSError` subclass, with `message`.
pub fn os_error(kind: std::io::ErrorKind, message: String) -> PyErr {
    use std::io::ErrorKind;
    match kind {
        ErrorKind::NotFound => PyFileNotFoundError::new_err(message),
        ErrorKind::PermissionDenied => PyPermissionError::new_err(message),
        ErrorKind::IsADirectory => PyIsADirectoryError::new_err(message),
        _ => PyOSError::new_err(message),
    }
}

/// A geometry error: `OSError` for a file that cannot be read or written, `ValueError` otherwise.
pub fn geometry_err(e: tofu_geometry::GeometryError) -> PyErr {
    match &e {
        tofu_geometry::GeometryError::Io { source, .. } => os_error(source.kind(), e.to_string()),
        _ => lib_err(e),
    }
}

/// A functional-map error (geometry errors inside it keep their kind).
pub fn fmap_err(e: tofu_fmaps::FmapError) -> PyErr {
    match e {
        tofu_fmaps::FmapError::Geometry(g) => geometry_err(g),
        other => lib_err(other),
    }
}

/// The `numpy` module, imported once.
fn numpy_module(py: Python<'_>) -> PyResult<&Bound<'_, PyModule>> {
    static NUMPY: PyOnceLock<Py<PyModule>> = PyOnceLock::new();
    NUMPY
        .get_or_try_init(py, || py.import("numpy").map(Bound::unbind))
        .map(|m| m.bind(py))
}

/// `numpy.asarray(obj)` and its dtype's kind character (`f`, `i`, `u`, `b`, `c`, ...), with
/// numpy's complaint about a ragged or non-numeric input prefixed by the argument's name.
fn as_ndarray<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<(Bound<'py, PyAny>, char)> {
    let py = obj.py();
    let arr = numpy_module(py)?
        .call_method1("asarray", (obj,))
        .map_err(|e| value_error(format!("{name}: not a numeric array ({})", e.value(py))))?;
    let dtype = arr.getattr("dtype")?;
    let kind: String = dtype.getattr("kind")?.extract()?;
    Ok((arr, kind.chars().next().unwrap_or('?')))
}

/// The dtype's name of `arr` (for messages).
fn dtype_name(arr: &Bound<'_, PyAny>) -> String {
    arr.getattr("dtype")
        .and_then(|d| d.str())
        .map(|s| s.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// A C-contiguous array of `T` borrowed for reading: the caller's own array when it already had
/// that dtype and layout, otherwise the one conversion of it.
pub struct Input<'py, T: Element> {
    array: PyReadonlyArrayDyn<'py, T>,
}

impl<'py, T: Element> Input<'py, T> {
    /// The shape.
    pub fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    /// The elements in C order.
    pub fn as_slice(&self) -> &[T] {
        // The constructors only build inputs over C-contiguous aligned arrays.
        self.array
            .as_slice()
            .expect("Input holds a C-contiguous aligned array")
    }
}

/// `obj` as a C-contiguous array of `T` (numpy dtype `dtype`): borrowed when it already is one,
/// otherwise `numpy.ascontiguousarray(obj, dtype=dtype)` (one copy). `kinds` are the numpy dtype
/// kinds accepted for conversion; an empty array is accepted whatever its dtype.
fn contiguous<'py, T: Element>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    dtype: &str,
    kinds: &str,
    what: &str,
) -> PyResult<Input<'py, T>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<T>>() {
        if a.is_c_contiguous() && (a.is_aligned() || a.is_empty()) {
            return Ok(Input {
                array: a.try_readonly().map_err(lib_err)?,
            });
        }
    }
    let py = obj.py();
    let (arr, kind) = as_ndarray(obj, name)?;
    let size: usize = arr.getattr("size")?.extract()?;
    if size > 0 && !kinds.contains(kind) {
        return Err(value_error(format!(
            "{name}: dtype {} is not {what}",
            dtype_name(&arr)
        )));
    }
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", dtype)?;
    let np = numpy_module(py)?;
    let converted = if size == 0 {
        // An empty array of any dtype (an empty list is float64) is an empty array of `dtype`.
        np.getattr("zeros")?
            .call((arr.getattr("shape")?,), Some(&kwargs))?
    } else {
        np.getattr("ascontiguousarray")?
            .call((arr,), Some(&kwargs))?
    };
    let a = converted
        .cast_into::<PyArrayDyn<T>>()
        .map_err(|e| value_error(format!("{name}: could not convert to {dtype} ({e})")))?;
    Ok(Input {
        array: a.try_readonly().map_err(lib_err)?,
    })
}

/// A real-valued array argument as C-contiguous `float64` (module doc: no copy when it already is).
///
/// # Errors
/// `ValueError` naming `name` for a non-numeric, boolean or complex input.
pub fn f64_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Input<'py, f64>> {
    contiguous::<f64>(obj, name, "float64", "fiu", "a real number type")
}

/// An integer array argument as C-contiguous `int64` (module doc).
///
/// # Errors
/// `ValueError` naming `name` for a non-integer input (floats included: convert with
/// `.astype(int)` first).
pub fn index_array<'py>(obj: &Bound<'py, PyAny>, name: &str) -> PyResult<Input<'py, i64>> {
    contiguous::<i64>(
        obj,
        name,
        "int64",
        "iu",
        "an integer type (use .astype(int))",
    )
}

/// The shape of an input, as `(a, b)` in messages.
pub fn shape_str(shape: &[usize]) -> String {
    match shape {
        [a] => format!("({a},)"),
        s => format!(
            "({})",
            s.iter()
                .map(|d| d.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// Check that `input` is `(rows, cols)` with `cols` given (any number of rows); returns `rows`.
pub fn expect_columns<T: Element>(
    input: &Input<'_, T>,
    name: &str,
    cols: usize,
) -> PyResult<usize> {
    match input.shape() {
        [r, c] if *c == cols => Ok(*r),
        s => Err(value_error(format!(
            "{name}: expected an array of shape (n, {cols}), got shape {}",
            shape_str(s)
        ))),
    }
}

/// Check that `input` is a vector (`(n,)`, or `(n, 1)`); returns `n`.
pub fn expect_vector<T: Element>(input: &Input<'_, T>, name: &str) -> PyResult<usize> {
    match input.shape() {
        [n] | [n, 1] => Ok(*n),
        s => Err(value_error(format!(
            "{name}: expected an array of shape (n,), got shape {}",
            shape_str(s)
        ))),
    }
}

/// Check that `input` is a matrix; returns `(rows, cols)`.
pub fn expect_matrix<T: Element>(input: &Input<'_, T>, name: &str) -> PyResult<(usize, usize)> {
    match input.shape() {
        [r, c] => Ok((*r, *c)),
        s => Err(value_error(format!(
            "{name}: expected a 2-d array, got shape {}",
            shape_str(s)
        ))),
    }
}

/// The first non-finite value of a float input, as a `ValueError` naming its index.
pub fn check_finite(values: &[f64], name: &str, cols: usize) -> PyResult<()> {
    if let Some(i) = values.iter().position(|v| !v.is_finite()) {
        let at = if cols > 1 {
            format!("[{}, {}]", i / cols, i % cols)
        } else {
            format!("[{i}]")
        };
        return Err(value_error(format!(
            "{name}{at} is {}, not a finite number",
            values[i]
        )));
    }
    Ok(())
}

/// Integer entries as `usize` indices below `bound`, checked: a negative or out-of-range entry is
/// a `ValueError` naming its position and `what` the indices refer to.
pub fn to_indices(values: &[i64], name: &str, bound: usize, what: &str) -> PyResult<Vec<usize>> {
    values
        .iter()
        .enumerate()
        .map(|(i, &v)| {
            if v < 0 || v as u64 >= bound as u64 {
                Err(value_error(format!(
                    "{name}[{i}] = {v} is out of range ({what} has {bound}; indices are 0-based)"
                )))
            } else {
                Ok(v as usize)
            }
        })
        .collect()
}

/// A 1-d float64 array taking ownership of `v` (no copy).
pub fn vec_f64(py: Python<'_>, v: Vec<f64>) -> Bound<'_, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

/// A 1-d int64 array of indices.
pub fn vec_index<'py>(py: Python<'py>, v: &[usize]) -> Bound<'py, PyArray1<i64>> {
    PyArray1::from_vec(py, v.iter().map(|&x| x as i64).collect())
}

/// A C-ordered `(rows, cols)` array taking ownership of the row-major `v` (no copy).
pub fn rows_to_array<T: Element>(
    py: Python<'_>,
    v: Vec<T>,
    rows: usize,
    cols: usize,
) -> PyResult<Bound<'_, PyArray2<T>>> {
    let a = Array2::from_shape_vec((rows, cols), v).map_err(lib_err)?;
    Ok(a.into_pyarray(py))
}

/// A faer matrix as a C-ordered numpy array (one pass over its entries).
pub fn mat_to_array<'py>(py: Python<'py>, m: &Mat<f64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let (r, c) = (m.nrows(), m.ncols());
    let mut v = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            v.push(m[(i, j)]);
        }
    }
    rows_to_array(py, v, r, c)
}

/// Pairs of indices (`(p, 2)` int64).
pub fn pairs_to_array<'py>(
    py: Python<'py>,
    pairs: &[[usize; 2]],
) -> PyResult<Bound<'py, PyArray2<i64>>> {
    let v = pairs
        .iter()
        .flat_map(|p| [p[0] as i64, p[1] as i64])
        .collect();
    rows_to_array(py, v, pairs.len(), 2)
}

/// A row-major `(rows, cols)` slice as a faer matrix.
pub fn slice_to_mat(values: &[f64], rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| values[i * cols + j])
}
