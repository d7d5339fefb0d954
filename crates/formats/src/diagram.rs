//! Persistence diagrams as CSV.
//!
//! Written with the header `birth,death,birth_vertex,death_vertex`, one point per line in the
//! diagram's order (most persistent first). Read with a header naming at least `birth` and
//! `death` (any order, other columns ignored), or without a header as the first two columns. `inf`
//! and `-inf` are accepted (essential classes); NaN is refused. `#` lines and blank lines are
//! skipped.

use crate::error::{read_bytes, show, text};
use crate::FormatError;
use std::path::Path;
use tofu_persistence::Diagram;

/// The CSV text of a diagram.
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

/// A diagram read from CSV: its `[birth, death]` points and the 1-based line of each.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DiagramFile {
    /// The points, in file order.
    pub points: Vec<[f64; 2]>,
    /// The 1-based line of each point, for messages about a point.
    pub lines: Vec<usize>,
}

/// Read a diagram from a CSV file.
///
/// # Errors
/// [`FormatError::Io`] if it cannot be read; [`FormatError::Parse`] with the line for a header
/// without `birth` and `death`, a missing column, a cell that is not a number, or NaN.
pub fn read_diagram_csv(path: &Path) -> Result<DiagramFile, FormatError> {
    parse_diagram_csv(&read_bytes(path)?, path)
}

/// [`read_diagram_csv`] on bytes; `name` is the file named in errors.
///
/// # Errors
/// As [`read_diagram_csv`].
pub fn parse_diagram_csv(bytes: &[u8], name: &Path) -> Result<DiagramFile, FormatError> {
    let text = text(bytes, name)?;
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .peekable();
    let (mut bi, mut di) = (0usize, 1usize);
    if let Some(&(i, first)) = lines.peek() {
        let cells: Vec<&str> = first.split(',').map(str::trim).collect();
        if cells.iter().any(|c| c.parse::<f64>().is_err()) {
            let find = |n: &str| cells.iter().position(|c| c.eq_ignore_ascii_case(n));
            match (find("birth"), find("death")) {
                (Some(b), Some(d)) => {
                    bi = b;
                    di = d;
                }
                _ => {
                    return Err(FormatError::parse(
                        name,
                        Some(i + 1),
                        "the header must name 'birth' and 'death' columns",
                    ))
                }
            }
            lines.next();
        }
    }
    let mut out = DiagramFile::default();
    for (i, line) in lines {
        let at = |m: String| FormatError::parse(name, Some(i + 1), m);
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        let get = |j: usize| -> Result<f64, FormatError> {
            let c = cells
                .get(j)
                .ok_or_else(|| at(format!("missing column {}", j + 1)))?;
            let v: f64 = c
                .parse()
                .map_err(|_| at(format!("'{}' is not a number", show(c))))?;
            if v.is_nan() {
                return Err(at("NaN in a diagram".into()));
            }
            Ok(v)
        };
        out.points.push([get(bi)?, get(di)?]);
        out.lines.push(i + 1);
    }
    Ok(out)
}
