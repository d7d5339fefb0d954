//! The OFF format (Geomview's Object File Format), ASCII flavour.
//!
//! ```text
//! OFF                      # or COFF, NOFF, CNOFF, STOFF, ...: extra per-vertex values are ignored
//! nv nf ne                 # on the header line or the next; ne (the edge count) is ignored
//! x y z [extra values]     # nv vertex lines
//! n i_1 ... i_n [colour]   # nf face lines, 0-based; n > 3 is fan-triangulated
//! ```
//! `#` starts a comment to the end of the line; blank lines are skipped. One vertex or face per
//! line. Binary OFF and the `4OFF` / `nOFF` dimension variants are rejected with a `Parse` error.

use super::{
    capped_capacity, finish, parse_count, parse_error, parse_f64, parse_i64, push_fan, show,
    tokens, write_atomically, ContentLines,
};
use crate::error::Location;
use crate::{GeometryError, TriMesh};
use std::fmt::Write as _;
use std::path::Path;

/// Parse an OFF file held in `bytes`; `name` is the file named in errors.
///
/// Output: `n` vertices and the triangles of the `nf` declared faces (each `k`-gon gives `k - 2`).
/// Cost `O(len(bytes))`.
///
/// # Errors
/// [`GeometryError::Parse`] naming `name` and the 1-based line: a missing or unsupported header,
/// counts that are missing, negative, overflowing or not integers, a file that ends before the
/// declared vertices and faces, a vertex with fewer than three numbers or a non-finite coordinate,
/// a face with fewer than three vertices, fewer indices than it declares, a negative or
/// out-of-range index, or content after the last face. An empty mesh (no vertices) is a `Parse`
/// error on the whole file.
pub fn read_off(bytes: &[u8], name: &Path) -> Result<TriMesh, GeometryError> {
    let err = |line: usize, msg: String| parse_error(name, Location::Line(line), msg);
    let mut lines = ContentLines::new(bytes);
    let (header_line, header) = lines
        .next()
        .ok_or_else(|| parse_error(name, Location::File, "empty file: no OFF header"))?;
    let mut header_tokens = tokens(header);
    let keyword = header_tokens.next().unwrap_or_default();
    check_keyword(keyword).map_err(|m| err(header_line, m))?;
    let rest: Vec<&[u8]> = header_tokens.collect();
    let (count_line, count_tokens) = if rest.is_empty() {
        let (l, t) = lines.next().ok_or_else(|| {
            err(
                lines.line() + 1,
                "file ends before the vertex and face counts".into(),
            )
        })?;
        (l, tokens(t).collect::<Vec<_>>())
    } else {
        if rest[0].eq_ignore_ascii_case(b"BINARY") {
            return Err(err(header_line, "binary OFF is not supported".into()));
        }
        (header_line, rest)
    };
    if count_tokens.len() < 2 || count_tokens.len() > 3 {
        return Err(err(
            count_line,
            format!(
                "expected the counts 'vertices faces [edges]', found {} values",
                count_tokens.len()
            ),
        ));
    }
    let nv = parse_count(count_tokens[0]).map_err(|m| err(count_line, format!("vertices: {m}")))?;
    let nf = parse_count(count_tokens[1]).map_err(|m| err(count_line, format!("faces: {m}")))?;
    if let Some(ne) = count_tokens.get(2) {
        parse_count(ne).map_err(|m| err(count_line, format!("edges: {m}")))?;
    }

    // "0 0 0" is the shortest vertex line, "3 0 0 0" the shortest face line.
    let mut vertices = Vec::with_capacity(capped_capacity(nv, lines.remaining(), 5));
    for i in 0..nv {
        let (line, content) = lines.next().ok_or_else(|| {
            err(
                lines.line() + 1,
                format!("file ends after {i} of {nv} vertices"),
            )
        })?;
        let mut t = tokens(content);
        let mut v = [0.0; 3];
        for (d, c) in v.iter_mut().enumerate() {
            let tok = t
                .next()
                .ok_or_else(|| err(line, format!("vertex {i} has {d} coordinates, expected 3")))?;
            *c = parse_f64(tok)
                .ok_or_else(|| err(line, format!("vertex {i}: '{}' is not a number", show(tok))))?;
            if !c.is_finite() {
                return Err(err(
                    line,
                    format!("vertex {i} has a non-finite coordinate {c}"),
                ));
            }
        }
        vertices.push(v);
    }

    let mut faces = Vec::with_capacity(capped_capacity(nf, lines.remaining(), 7));
    let mut poly = Vec::new();
    for j in 0..nf {
        let (line, content) = lines.next().ok_or_else(|| {
            err(
                lines.line() + 1,
                format!("file ends after {j} of {nf} faces"),
            )
        })?;
        let mut t = tokens(content);
        let first = t.next().unwrap_or_default();
        let k =
            parse_count(first).map_err(|m| err(line, format!("face {j}: vertex count: {m}")))?;
        if k < 3 {
            return Err(err(
                line,
                format!("face {j} has {k} vertices; a face needs at least 3"),
            ));
        }
        poly.clear();
        for _ in 0..k {
            let tok = t.next().ok_or_else(|| {
                err(
                    line,
                    format!(
                        "face {j} declares {k} vertices but lists only {}",
                        poly.len()
                    ),
                )
            })?;
            let idx = parse_i64(tok).ok_or_else(|| {
                err(
                    line,
                    format!("face {j}: '{}' is not a vertex index", show(tok)),
                )
            })?;
            if idx < 0 {
                return Err(err(line, format!("face {j} has a negative index {idx}")));
            }
            let idx = usize::try_from(idx).unwrap_or(usize::MAX);
            if idx >= nv {
                return Err(err(
                    line,
                    format!("face {j} refers to vertex {idx}, but there are only {nv} vertices"),
                ));
            }
            poly.push(idx);
        }
        push_fan(&mut faces, &poly);
    }
    if let Some((line, content)) = lines.next() {
        return Err(err(
            line,
            format!(
                "unexpected content after the last of {nf} faces: '{}'",
                show(content.trim_ascii())
            ),
        ));
    }
    finish(name, vertices, faces)
}

/// Accept `[ST][C][N]OFF` (each prefix optional); reject the 4-D and n-D variants.
fn check_keyword(keyword: &[u8]) -> Result<(), String> {
    let Some(prefix) = keyword.strip_suffix(b"OFF") else {
        return Err(format!(
            "expected an OFF header (OFF, COFF, NOFF, ...), found '{}'",
            show(keyword)
        ));
    };
    let mut p = prefix;
    for part in [&b"ST"[..], b"C", b"N"] {
        if let Some(r) = p.strip_prefix(part) {
            p = r;
        }
    }
    match p {
        b"" => Ok(()),
        b"4" | b"n" | b"4n" => Err(format!("'{}': only 3-D OFF is supported", show(keyword))),
        _ => Err(format!("unknown OFF header '{}'", show(keyword))),
    }
}

/// Write `mesh` as an ASCII OFF file (`OFF`, `n m 0`, the vertices with the shortest decimal that
/// reads back to the same `f64`, then `3 a b c` per face), atomically (see the module
/// documentation). Cost `O(n + m)`.
///
/// # Errors
/// [`GeometryError::Io`] if the file cannot be written; `path` is then unchanged.
pub fn write_off(path: &Path, mesh: &TriMesh) -> Result<(), GeometryError> {
    let mut s = String::with_capacity(32 * mesh.n_vertices() + 16 * mesh.n_faces() + 32);
    s.push_str("OFF\n");
    let _ = writeln!(s, "{} {} 0", mesh.n_vertices(), mesh.n_faces());
    for v in mesh.vertices() {
        let _ = writeln!(s, "{} {} {}", v[0], v[1], v[2]);
    }
    for f in mesh.faces() {
        let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
    }
    write_atomically(path, s.as_bytes())
}
