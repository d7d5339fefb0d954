//! Reading and writing triangle meshes: OFF, PLY (ascii, binary little- and big-endian) and OBJ.
//!
//! * [`read_mesh`] picks the reader by the file's extension (`.off`, `.ply`, `.obj`, any case);
//!   [`read_off`], [`read_ply`] and [`read_obj`] parse a buffer already in memory, naming it `name`
//!   in their errors.
//! * [`write_off`], [`write_obj`] and [`write_ply`] (with optional per-vertex colours and scalar
//!   functions, see [`VertexAttributes`]) write **atomically**: the whole file goes to a temporary
//!   file in the destination's directory, which is then renamed over the destination, so a failure
//!   never leaves a half-written file behind.
//!
//! Polygons with more than three vertices are fan-triangulated (`v0 v1 v2 v3` becomes `v0 v1 v2`,
//! `v0 v2 v3`). Every reader checks the file itself, reporting a
//! [`GeometryError::Parse`] that names the file and the line (text) or byte (binary) of the first
//! problem: truncation, garbage, counts that are negative, overflow or exceed what the remaining
//! bytes could hold, non-finite coordinates, negative or out-of-range indices, faces with fewer than
//! three vertices. The result then goes through [`TriMesh::new`]. No reader panics on any input, and
//! no reader reserves memory by a declared count without first capping it by what the remaining bytes
//! could possibly hold.
//!
//! The parsers are hand-written rather than taken from `ply-rs` / `tobj`: `ply-rs` builds a
//! string-keyed map per element (an allocation per vertex) and its errors carry no byte offset;
//! `tobj`'s errors carry no line number.
//! Each format is small, and the readers here are tested against a corpus of malformed files and
//! random mutations of valid ones (`tests/malformed_corpus.rs`) and fuzzed (`fuzz/`).

mod obj;
mod off;
mod ply;

pub use obj::{read_obj, write_obj};
pub use off::{read_off, write_off};
pub use ply::{read_ply, write_ply, PlyFormat, VertexAttributes};

use crate::error::Location;
use crate::{GeometryError, TriMesh};
use std::io::Write;
use std::path::{Path, PathBuf};

/// Read a mesh, choosing the format by the extension of `path` (`.off`, `.ply` or `.obj`, compared
/// case-insensitively). Cost: one read of the file plus a linear parse.
///
/// # Errors
/// [`GeometryError::UnknownFormat`] for another extension (checked before the file is opened),
/// [`GeometryError::Io`] if the file cannot be read, [`GeometryError::Parse`] (naming `path` and the
/// line or byte) if it is malformed.
pub fn read_mesh(path: &Path) -> Result<TriMesh, GeometryError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .map(|e| e.to_ascii_lowercase());
    let reader: fn(&[u8], &Path) -> Result<TriMesh, GeometryError> = match ext.as_deref() {
        Some("off") => read_off,
        Some("ply") => read_ply,
        Some("obj") => read_obj,
        _ => {
            return Err(GeometryError::UnknownFormat {
                path: path.to_path_buf(),
            })
        }
    };
    let bytes = std::fs::read(path).map_err(|source| GeometryError::Io {
        path: path.to_path_buf(),
        source,
    })?;
    reader(&bytes, path)
}

/// A [`GeometryError::Parse`] for `name` at `location`.
pub(crate) fn parse_error(
    name: &Path,
    location: Location,
    message: impl Into<String>,
) -> GeometryError {
    GeometryError::Parse {
        path: name.to_path_buf(),
        location,
        message: message.into(),
    }
}

/// Append the fan triangulation `(p0, p_i, p_{i+1})`, `i = 1..k-1`, of the polygon `poly` (`k >= 3`).
pub(crate) fn push_fan(faces: &mut Vec<[usize; 3]>, poly: &[usize]) {
    for i in 1..poly.len().saturating_sub(1) {
        faces.push([poly[0], poly[i], poly[i + 1]]);
    }
}

/// `min(count, remaining / min_bytes_per_item)`: a capacity that a declared `count` cannot inflate
/// beyond what `remaining` bytes could possibly hold.
pub(crate) fn capped_capacity(count: usize, remaining: usize, min_bytes_per_item: usize) -> usize {
    count.min(remaining / min_bytes_per_item.max(1))
}

/// Build the mesh from parsed arrays; [`TriMesh::new`]'s complaints (an empty mesh, mostly: the
/// readers have already checked coordinates and indices with their positions) become `Parse` errors
/// on the whole file.
pub(crate) fn finish(
    name: &Path,
    vertices: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
) -> Result<TriMesh, GeometryError> {
    TriMesh::new(vertices, faces).map_err(|e| match e {
        GeometryError::InvalidMesh(m) => parse_error(name, Location::File, m),
        other => other,
    })
}

/// The outcome of parsing a count: a value or why it is not one.
pub(crate) fn parse_count(token: &[u8]) -> Result<usize, String> {
    let shown = show(token);
    let digits = token.strip_prefix(b"+").unwrap_or(token);
    if let Some(rest) = token.strip_prefix(b"-") {
        if !rest.is_empty() && rest.iter().all(u8::is_ascii_digit) {
            return Err(format!("negative count {shown}"));
        }
    }
    if digits.is_empty() || !digits.iter().all(u8::is_ascii_digit) {
        return Err(format!("'{shown}' is not a count (a non-negative integer)"));
    }
    let mut v: usize = 0;
    for &d in digits {
        v = v
            .checked_mul(10)
            .and_then(|v| v.checked_add(usize::from(d - b'0')))
            .ok_or_else(|| format!("count {shown} overflows"))?;
    }
    Ok(v)
}

/// Parse a decimal integer (optional sign).
pub(crate) fn parse_i64(token: &[u8]) -> Option<i64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

/// Parse a floating-point number (Rust syntax, which also accepts `inf` and `NaN`: callers check
/// finiteness themselves so they can say where).
pub(crate) fn parse_f64(token: &[u8]) -> Option<f64> {
    std::str::from_utf8(token).ok()?.parse().ok()
}

/// A token for an error message: lossy UTF-8, at most 40 characters, control characters escaped.
pub(crate) fn show(token: &[u8]) -> String {
    // At most 40 characters, control characters (a carriage return, NUL, escape, a line
    // separator) escaped, so that the message stays one readable line.
    let mut out = String::new();
    for (i, c) in String::from_utf8_lossy(token).chars().enumerate() {
        if i == 40 {
            out.push_str("...");
            break;
        }
        if c.is_control() || c == '\u{2028}' || c == '\u{2029}' {
            out.extend(c.escape_debug());
        } else {
            out.push(c);
        }
    }
    out
}

/// Split a line into ASCII-whitespace-separated tokens.
pub(crate) fn tokens(line: &[u8]) -> impl Iterator<Item = &[u8]> {
    line.split(|b| b.is_ascii_whitespace())
        .filter(|t| !t.is_empty())
}

/// The lines of a text file with their 1-based numbers; the part from `#` on is dropped and lines
/// left blank are skipped.
pub(crate) struct ContentLines<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> ContentLines<'a> {
    pub(crate) fn new(data: &'a [u8]) -> Self {
        ContentLines {
            data,
            pos: 0,
            line: 0,
        }
    }

    /// The number of the last line returned (or, after the end, the number of lines in the file).
    pub(crate) fn line(&self) -> usize {
        self.line
    }

    /// Bytes not yet consumed.
    pub(crate) fn remaining(&self) -> usize {
        self.data.len() - self.pos
    }
}

impl<'a> Iterator for ContentLines<'a> {
    type Item = (usize, &'a [u8]);

    fn next(&mut self) -> Option<(usize, &'a [u8])> {
        while self.pos < self.data.len() {
            let rest = &self.data[self.pos..];
            let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
            self.pos += (end + 1).min(rest.len());
            self.line += 1;
            let mut line = &rest[..end];
            if let Some(hash) = line.iter().position(|&b| b == b'#') {
                line = &line[..hash];
            }
            if line.iter().any(|b| !b.is_ascii_whitespace()) {
                return Some((self.line, line));
            }
        }
        None
    }
}

/// Write `bytes` to `path` atomically: into a new temporary file in the same directory, flushed to
/// disk, then renamed over `path`. On any failure the temporary file is removed and `path` is left
/// as it was.
///
/// The temporary file is created with the ordinary permissions of a new file (`0666` less the
/// umask), so the result has the permissions any other writer would give it.
pub(crate) fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), GeometryError> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let io_err = |source| GeometryError::Io {
        path: path.to_path_buf(),
        source,
    };
    let file_name = path.file_name().ok_or_else(|| {
        io_err(std::io::Error::new(
            std::io::ErrorKind::InvalidInput,
            "the path names no file",
        ))
    })?;
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let (tmp_path, mut file) = {
        let mut attempt = 0;
        loop {
            let mut tmp_name = std::ffi::OsString::from(".");
            tmp_name.push(file_name);
            tmp_name.push(format!(
                ".tofu-tmp-{}-{}",
                std::process::id(),
                COUNTER.fetch_add(1, Ordering::Relaxed)
            ));
            let tmp = dir.join(tmp_name);
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&tmp)
            {
                Ok(f) => break (tmp, f),
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists && attempt < 100 => {
                    attempt += 1;
                }
                Err(e) => return Err(io_err(e)),
            }
        }
    };
    let result = file
        .write_all(bytes)
        .and_then(|()| file.sync_all())
        .and_then(|()| {
            drop(file);
            std::fs::rename(&tmp_path, path)
        });
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp_path);
        return Err(io_err(e));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts() {
        assert_eq!(parse_count(b"12"), Ok(12));
        assert_eq!(parse_count(b"+7"), Ok(7));
        assert!(parse_count(b"-3").unwrap_err().contains("negative"));
        assert!(parse_count(b"99999999999999999999999")
            .unwrap_err()
            .contains("overflows"));
        assert!(parse_count(b"1.5").unwrap_err().contains("not a count"));
        assert!(parse_count(b"").is_err());
    }

    #[test]
    fn fan() {
        let mut f = Vec::new();
        push_fan(&mut f, &[0, 1, 2, 3, 4]);
        assert_eq!(f, vec![[0, 1, 2], [0, 2, 3], [0, 3, 4]]);
    }

    #[test]
    fn content_lines_skip_comments_and_blanks() {
        let text = b"a # c\n\n  # only\r\nb\r\nc";
        let v: Vec<_> = ContentLines::new(text).collect();
        assert_eq!(v.len(), 3);
        assert_eq!(v[0].0, 1);
        assert_eq!(v[1].0, 4);
        assert_eq!(v[2], (5, &b"c"[..]));
    }
}
