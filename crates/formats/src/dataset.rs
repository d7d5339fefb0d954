//! Benchmark datasets: which pairs to match, the ground truth, and landmarks.
//!
//! - A **pairs file** lists one pair per line, `SOURCE TARGET [CATEGORY]` (shape names without
//!   extension; category `all` when absent); `#` starts a comment.
//! - A **`.vts` file** (FAUST, SHREC, the remeshed sets) lists 1-based vertex indices, one per
//!   line: line k is the vertex of ground-truth point k.
//! - A **landmark file** lists `NAME V1 [V2 ...]` (0-based vertices), the same number on every line.
//! - **Landmark pairs** (`tofu match --landmarks FILE`) list `VERTEX1 VERTEX2` (0-based) per line.
//!
//! Indices are checked against the vertex counts given; every error names the file and the line.

use crate::error::{read_bytes, show, text};
use crate::FormatError;
use std::collections::HashMap;
use std::path::Path;

/// One line of a pairs file.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PairSpec {
    /// Source shape name.
    pub source: String,
    /// Target shape name.
    pub target: String,
    /// Category (`all` when the line has none).
    pub category: String,
}

/// The lines of a text file without comments, with their 1-based numbers; blank lines skipped.
fn content_lines(text: &str) -> impl Iterator<Item = (usize, &str)> {
    text.lines().enumerate().filter_map(|(i, l)| {
        let l = l.split('#').next().unwrap_or("").trim();
        (!l.is_empty()).then_some((i + 1, l))
    })
}

/// Read a pairs file.
///
/// # Errors
/// [`FormatError::Io`] if it cannot be read; [`FormatError::Parse`] for a line of other than two
/// or three fields, or a file without pairs.
pub fn read_pairs(path: &Path) -> Result<Vec<PairSpec>, FormatError> {
    parse_pairs(&read_bytes(path)?, path)
}

/// [`read_pairs`] on bytes; `name` is the file named in errors.
///
/// # Errors
/// As [`read_pairs`].
pub fn parse_pairs(bytes: &[u8], name: &Path) -> Result<Vec<PairSpec>, FormatError> {
    let mut out = Vec::new();
    for (line, l) in content_lines(text(bytes, name)?) {
        let cells: Vec<&str> = l.split_whitespace().collect();
        if cells.len() < 2 || cells.len() > 3 {
            return Err(FormatError::parse(
                name,
                Some(line),
                format!(
                    "expected 'SOURCE TARGET [CATEGORY]', found {} fields",
                    cells.len()
                ),
            ));
        }
        out.push(PairSpec {
            source: cells[0].to_string(),
            target: cells[1].to_string(),
            category: cells.get(2).unwrap_or(&"all").to_string(),
        });
    }
    if out.is_empty() {
        return Err(FormatError::parse(name, None, "no pairs"));
    }
    Ok(out)
}

/// Read a `.vts` file of 1-based vertices of an `n`-vertex mesh, returned 0-based.
///
/// # Errors
/// [`FormatError::Io`] if it cannot be read; [`FormatError::Parse`] naming the line of a value
/// that is not an integer in `1..=n`.
pub fn read_vts(path: &Path, n: usize) -> Result<Vec<usize>, FormatError> {
    parse_vts(&read_bytes(path)?, path, n)
}

/// [`read_vts`] on bytes; `name` is the file named in errors.
///
/// # Errors
/// As [`read_vts`].
pub fn parse_vts(bytes: &[u8], name: &Path, n: usize) -> Result<Vec<usize>, FormatError> {
    let mut out = Vec::new();
    for (line, t) in content_lines(text(bytes, name)?) {
        let v = t
            .parse::<usize>()
            .ok()
            .filter(|&v| v >= 1 && v <= n)
            .ok_or_else(|| {
                FormatError::parse(
                    name,
                    Some(line),
                    format!("'{}' is not a 1-based vertex of a {n}-vertex mesh", show(t)),
                )
            })?;
        out.push(v - 1);
    }
    Ok(out)
}

/// Read a landmark file: per shape name, its landmark vertices (0-based). Vertex ranges are checked
/// against the meshes by the caller, which knows them ([`check_landmarks`]).
///
/// # Errors
/// [`FormatError::Io`] if it cannot be read; [`FormatError::Parse`] naming the line of a name
/// without vertices, a value that is not an index, a count that differs from the first line's, or a
/// shape listed twice; and for a file without landmarks.
pub fn read_landmark_file(path: &Path) -> Result<HashMap<String, Vec<usize>>, FormatError> {
    parse_landmark_file(&read_bytes(path)?, path)
}

/// [`read_landmark_file`] on bytes; `name` is the file named in errors.
///
/// # Errors
/// As [`read_landmark_file`].
pub fn parse_landmark_file(
    bytes: &[u8],
    name: &Path,
) -> Result<HashMap<String, Vec<usize>>, FormatError> {
    let mut out: HashMap<String, Vec<usize>> = HashMap::new();
    let mut count = None;
    for (line, l) in content_lines(text(bytes, name)?) {
        let at = |m: String| FormatError::parse(name, Some(line), m);
        let mut cells = l.split_whitespace();
        let shape = cells.next().unwrap_or_default().to_string();
        let vertices: Vec<usize> = cells
            .map(|c| {
                c.parse()
                    .map_err(|_| at(format!("'{}' is not a 0-based vertex index", show(c))))
            })
            .collect::<Result<_, _>>()?;
        if vertices.is_empty() {
            return Err(at(format!(
                "expected 'NAME V1 [V2 ...]', found only '{}'",
                show(&shape)
            )));
        }
        match count {
            None => count = Some(vertices.len()),
            Some(c) if c != vertices.len() => {
                return Err(at(format!(
                    "{} landmarks, but the first line has {c}: every shape needs the same number",
                    vertices.len()
                )))
            }
            _ => {}
        }
        if out.insert(shape.clone(), vertices).is_some() {
            return Err(at(format!("shape '{}' is listed twice", show(&shape))));
        }
    }
    if out.is_empty() {
        return Err(FormatError::parse(name, None, "no landmarks"));
    }
    Ok(out)
}

/// Check that `shape`'s landmarks in a landmark file read from `path` exist and are vertices of
/// its `n`-vertex mesh; returns them.
///
/// # Errors
/// [`FormatError::Parse`] naming the file and the shape.
pub fn check_landmarks<'a>(
    path: &Path,
    file: &'a HashMap<String, Vec<usize>>,
    shape: &str,
    n: usize,
) -> Result<&'a [usize], FormatError> {
    let l = file.get(shape).ok_or_else(|| {
        FormatError::parse(
            path,
            None,
            format!("no landmarks for shape '{}'", show(shape)),
        )
    })?;
    if let Some(v) = l.iter().find(|&&v| v >= n) {
        return Err(FormatError::parse(
            path,
            None,
            format!(
                "shape '{}': landmark vertex {v} is out of range (the mesh has {n} vertices)",
                show(shape)
            ),
        ));
    }
    Ok(l)
}

/// Read landmark pairs `VERTEX1 VERTEX2` (0-based), checked against the vertex counts `n1`, `n2`.
///
/// # Errors
/// [`FormatError::Io`] if it cannot be read; [`FormatError::Parse`] naming the line of a missing
/// or non-integer index or an index out of range.
pub fn read_landmark_pairs(
    path: &Path,
    n1: usize,
    n2: usize,
) -> Result<(Vec<usize>, Vec<usize>), FormatError> {
    parse_landmark_pairs(&read_bytes(path)?, path, n1, n2)
}

/// [`read_landmark_pairs`] on bytes; `name` is the file named in errors.
///
/// # Errors
/// As [`read_landmark_pairs`].
pub fn parse_landmark_pairs(
    bytes: &[u8],
    name: &Path,
    n1: usize,
    n2: usize,
) -> Result<(Vec<usize>, Vec<usize>), FormatError> {
    let (mut l1, mut l2) = (Vec::new(), Vec::new());
    for (line, l) in content_lines(text(bytes, name)?) {
        let at = |m: String| FormatError::parse(name, Some(line), m);
        let cells: Vec<&str> = l.split_whitespace().collect();
        if cells.len() != 2 {
            return Err(at(format!(
                "expected two vertex indices, found {} fields",
                cells.len()
            )));
        }
        let parse = |c: &str, n: usize| -> Result<usize, FormatError> {
            let v: usize = c
                .parse()
                .map_err(|_| at(format!("'{}' is not a vertex index", show(c))))?;
            if v >= n {
                return Err(at(format!(
                    "vertex {v} is out of range (the mesh has {n} vertices)"
                )));
            }
            Ok(v)
        };
        l1.push(parse(cells[0], n1)?);
        l2.push(parse(cells[1], n2)?);
    }
    Ok((l1, l2))
}
