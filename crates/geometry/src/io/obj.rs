//! The Wavefront OBJ format, geometry only.
//!
//! Read: `v x y z [w | r g b]` (the first three numbers are the position) and
//! `f a b c ...` whose references are `i`, `i/t`, `i/t/n` or `i//n`, 1-based, or negative for
//! "relative to the last vertex so far" (`-1` is the latest); polygons are fan-triangulated. Every
//! other statement (`vt`, `vn`, `vp`, `o`, `g`, `s`, `usemtl`, `mtllib`, `l`, `p`, curves and
//! surfaces, ...) is ignored; `#` starts a comment. A line whose keyword is not an identifier
//! (letters, digits, `_`) is an error, so binary garbage is not silently read as an empty mesh.
//! Line continuations (a `\` at the end of a line) are not supported: the `\` is reported as a bad
//! reference.

use super::{
    finish, parse_error, parse_f64, parse_i64, push_fan, show, tokens, write_atomically,
    ContentLines,
};
use crate::error::Location;
use crate::{GeometryError, TriMesh};
use std::fmt::Write as _;
use std::path::Path;

/// Parse an OBJ file held in `bytes`; `name` is the file named in errors.
///
/// Output: the `v` positions in file order and the fan triangulations of the `f` polygons, with
/// indices made 0-based. Cost `O(len(bytes))`.
///
/// # Errors
/// [`GeometryError::Parse`] naming `name` and the 1-based line: a `v` with fewer than three numbers
/// or a non-finite coordinate, an `f` with fewer than three references, a reference that is not an
/// integer, is 0, reaches before the first vertex (negative) or past the last vertex of the file,
/// or a statement whose keyword is not an identifier. A file without vertices is a `Parse` error on
/// the whole file.
pub fn read_obj(bytes: &[u8], name: &Path) -> Result<TriMesh, GeometryError> {
    let err = |line: usize, msg: String| parse_error(name, Location::Line(line), msg);
    let mut vertices: Vec<[f64; 3]> = Vec::new();
    let mut faces: Vec<[usize; 3]> = Vec::new();
    let mut poly: Vec<usize> = Vec::new();
    // The largest positive (absolute) reference and its line: checked once all vertices are known.
    let mut max_ref: Option<(usize, usize)> = None;
    for (line, content) in ContentLines::new(bytes) {
        let mut t = tokens(content);
        let keyword = t.next().unwrap_or_default();
        match keyword {
            b"v" => {
                let mut v = [0.0; 3];
                for (d, c) in v.iter_mut().enumerate() {
                    let tok = t.next().ok_or_else(|| {
                        err(line, format!("vertex has {d} coordinates, expected 3"))
                    })?;
                    *c = parse_f64(tok).ok_or_else(|| {
                        err(line, format!("vertex: '{}' is not a number", show(tok)))
                    })?;
                    if !c.is_finite() {
                        return Err(err(
                            line,
                            format!(
                                "vertex {} has a non-finite coordinate {c}",
                                vertices.len() + 1
                            ),
                        ));
                    }
                }
                vertices.push(v);
            }
            b"f" => {
                poly.clear();
                for tok in t {
                    let first = tok.split(|&b| b == b'/').next().unwrap_or_default();
                    let r = parse_i64(first).ok_or_else(|| {
                        err(
                            line,
                            format!("face: '{}' is not a vertex reference", show(tok)),
                        )
                    })?;
                    let idx = if r > 0 {
                        let i = usize::try_from(r - 1).unwrap_or(usize::MAX);
                        if max_ref.is_none_or(|(m, _)| i > m) {
                            max_ref = Some((i, line));
                        }
                        i
                    } else if r < 0 {
                        let back = r.unsigned_abs();
                        let n = vertices.len() as u64;
                        if back > n {
                            return Err(err(
                                line,
                                format!(
                                    "face: relative reference {r} reaches before the first vertex \
                                     ({n} vertices so far)"
                                ),
                            ));
                        }
                        (n - back) as usize
                    } else {
                        return Err(err(
                            line,
                            "face: vertex reference 0 (OBJ references start at 1)".into(),
                        ));
                    };
                    poly.push(idx);
                }
                if poly.len() < 3 {
                    return Err(err(
                        line,
                        format!("face has {} vertices; a face needs at least 3", poly.len()),
                    ));
                }
                push_fan(&mut faces, &poly);
            }
            k if k.iter().all(|b| b.is_ascii_alphanumeric() || *b == b'_') => {}
            k => return Err(err(line, format!("unrecognised statement '{}'", show(k)))),
        }
    }
    if let Some((i, line)) = max_ref {
        if i >= vertices.len() {
            return Err(err(
                line,
                format!(
                    "face refers to vertex {}, but the file has only {} vertices",
                    i as u64 + 1,
                    vertices.len()
                ),
            ));
        }
    }
    finish(name, vertices, faces)
}

/// Write `mesh` as an OBJ file (`v x y z` with the shortest decimal that reads back to the same
/// `f64`, then `f a b c` with 1-based indices), atomically (see the module documentation).
/// Cost `O(n + m)`.
///
/// # Errors
/// [`GeometryError::Io`] if the file cannot be written; `path` is then unchanged.
pub fn write_obj(path: &Path, mesh: &TriMesh) -> Result<(), GeometryError> {
    let mut s = String::with_capacity(32 * mesh.n_vertices() + 16 * mesh.n_faces() + 64);
    let _ = writeln!(
        s,
        "# written by tofu: {} vertices, {} faces",
        mesh.n_vertices(),
        mesh.n_faces()
    );
    for v in mesh.vertices() {
        let _ = writeln!(s, "v {} {} {}", v[0], v[1], v[2]);
    }
    for f in mesh.faces() {
        let _ = writeln!(s, "f {} {} {}", f[0] + 1, f[1] + 1, f[2] + 1);
    }
    write_atomically(path, s.as_bytes())
}
