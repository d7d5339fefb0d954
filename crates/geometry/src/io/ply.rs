//! The PLY format (Stanford polygon file): `ascii`, `binary_little_endian` and `binary_big_endian`.
//!
//! Read: the `vertex` element's scalar properties `x`, `y`, `z`, in any position and of any scalar
//! type (`char uchar short ushort int uint float double` and the aliases
//! `int8 uint8 int16 uint16 int32 uint32 float32 float64`); every other vertex property (normals,
//! colours, quality, lists, ...) is skipped. The `face` element's list property `vertex_indices`
//! (or `vertex_index`) with any integer count and index types; polygons are fan-triangulated and
//! other face properties are skipped. Every other element (edges, materials, ...) is skipped, in
//! whatever order the elements come. `comment` and `obj_info` header lines are ignored. A file
//! without a `face` element is a point cloud: a mesh with no faces.
//!
//! Binary bodies are decoded in place from the byte buffer, one pass, without an allocation per
//! element or value; positions of errors are 0-based byte offsets into the file. Ascii bodies are
//! read as a stream of whitespace-separated tokens; positions are 1-based lines. Data after the last
//! element is an error (it usually means the header's types or counts do not match the body).

use super::write_atomically;
use super::{capped_capacity, finish, parse_count, parse_error, parse_f64, parse_i64, show};
use crate::error::Location;
use crate::{GeometryError, TriMesh};
use std::fmt::Write as _;
use std::path::Path;

/// The encoding of a PLY file's body.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PlyFormat {
    /// `format ascii 1.0`: numbers as decimal text.
    Ascii,
    /// `format binary_little_endian 1.0`: the usual binary PLY.
    BinaryLittleEndian,
    /// `format binary_big_endian 1.0`.
    BinaryBigEndian,
}

/// Optional per-vertex data written alongside the positions by [`write_ply`].
///
/// * `colors`: one `[red, green, blue]` per vertex, written as `uchar` properties `red green blue`.
/// * `scalars`: named vertex functions, each one value per vertex, written as `double` properties
///   in the given order. A name must be non-empty, printable ASCII without whitespace, unique, and
///   not one of `x y z red green blue`; values must be finite.
///
/// `VertexAttributes::default()` writes positions only.
#[derive(Debug, Clone, Default)]
pub struct VertexAttributes<'a> {
    /// Per-vertex colours, `n x 3` bytes.
    pub colors: Option<&'a [[u8; 3]]>,
    /// Per-vertex scalar functions: `(property name, n values)`.
    pub scalars: Vec<(&'a str, &'a [f64])>,
}

/// Write `mesh` with `attributes` as a PLY file in `format`, atomically (see the module
/// documentation).
///
/// Layout: `element vertex n` with `double x, y, z` (exact: positions read back bit-identical),
/// then `uchar red, green, blue` if there are colours, then one `double` per scalar; `element face
/// m` with `property list uchar int vertex_indices` (`uint` if `n > 2^31`). Cost `O(n + m)`.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] before anything is written if `colors` or a scalar does not
/// have one entry per vertex, a scalar name is invalid or repeated, or a scalar value is not
/// finite; [`GeometryError::Io`] if the file cannot be written (`path` is then unchanged).
pub fn write_ply(
    path: &Path,
    mesh: &TriMesh,
    attributes: &VertexAttributes,
    format: PlyFormat,
) -> Result<(), GeometryError> {
    let n = mesh.n_vertices();
    let bad = |m: String| Err(GeometryError::InvalidArgument(m));
    if let Some(c) = attributes.colors {
        if c.len() != n {
            return bad(format!("{} colours for {n} vertices", c.len()));
        }
    }
    let mut seen: Vec<&str> = vec!["x", "y", "z", "red", "green", "blue"];
    for (name, values) in &attributes.scalars {
        if name.is_empty() || !name.bytes().all(|b| b.is_ascii_graphic()) {
            return bad(format!(
                "scalar name '{name}' must be non-empty printable ASCII without spaces"
            ));
        }
        if seen.contains(name) {
            return bad(format!(
                "scalar name '{name}' is repeated or clashes with a position or colour property"
            ));
        }
        seen.push(name);
        if values.len() != n {
            return bad(format!(
                "scalar '{name}' has {} values for {n} vertices",
                values.len()
            ));
        }
        if let Some(i) = values.iter().position(|v| !v.is_finite()) {
            return bad(format!(
                "scalar '{name}' has a non-finite value {} at vertex {i}",
                values[i]
            ));
        }
    }
    let index_type = if n <= 1 << 31 {
        "int"
    } else if n as u64 <= 1 << 32 {
        "uint"
    } else {
        return bad(format!(
            "{n} vertices cannot be indexed by a 32-bit PLY index"
        ));
    };

    let mut header = String::new();
    header.push_str("ply\n");
    let _ = writeln!(
        header,
        "format {} 1.0",
        match format {
            PlyFormat::Ascii => "ascii",
            PlyFormat::BinaryLittleEndian => "binary_little_endian",
            PlyFormat::BinaryBigEndian => "binary_big_endian",
        }
    );
    header.push_str("comment written by tofu\n");
    let _ = writeln!(header, "element vertex {n}");
    header.push_str("property double x\nproperty double y\nproperty double z\n");
    if attributes.colors.is_some() {
        header.push_str("property uchar red\nproperty uchar green\nproperty uchar blue\n");
    }
    for (name, _) in &attributes.scalars {
        let _ = writeln!(header, "property double {name}");
    }
    let _ = writeln!(header, "element face {}", mesh.n_faces());
    let _ = writeln!(header, "property list uchar {index_type} vertex_indices");
    header.push_str("end_header\n");

    let mut out = header.into_bytes();
    match format {
        PlyFormat::Ascii => {
            let mut s = String::with_capacity(40 * n + 16 * mesh.n_faces());
            for (i, v) in mesh.vertices().iter().enumerate() {
                let _ = write!(s, "{} {} {}", v[0], v[1], v[2]);
                if let Some(c) = attributes.colors {
                    let _ = write!(s, " {} {} {}", c[i][0], c[i][1], c[i][2]);
                }
                for (_, values) in &attributes.scalars {
                    let _ = write!(s, " {}", values[i]);
                }
                s.push('\n');
            }
            for f in mesh.faces() {
                let _ = writeln!(s, "3 {} {} {}", f[0], f[1], f[2]);
            }
            out.extend_from_slice(s.as_bytes());
        }
        PlyFormat::BinaryLittleEndian | PlyFormat::BinaryBigEndian => {
            let big = format == PlyFormat::BinaryBigEndian;
            let f64b = |x: f64| {
                if big {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                }
            };
            let u32b = |x: u32| {
                if big {
                    x.to_be_bytes()
                } else {
                    x.to_le_bytes()
                }
            };
            let per_vertex =
                24 + if attributes.colors.is_some() { 3 } else { 0 } + 8 * attributes.scalars.len();
            out.reserve(per_vertex * n + 13 * mesh.n_faces());
            for (i, v) in mesh.vertices().iter().enumerate() {
                for c in v {
                    out.extend_from_slice(&f64b(*c));
                }
                if let Some(c) = attributes.colors {
                    out.extend_from_slice(&c[i]);
                }
                for (_, values) in &attributes.scalars {
                    out.extend_from_slice(&f64b(values[i]));
                }
            }
            for f in mesh.faces() {
                out.push(3);
                for &i in f {
                    // n <= 2^32, checked above, so every index fits in 32 bits.
                    out.extend_from_slice(&u32b(i as u32));
                }
            }
        }
    }
    write_atomically(path, &out)
}

/// A PLY scalar type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn from_name(name: &str) -> Option<Scalar> {
        Some(match name {
            "char" | "int8" => Scalar::I8,
            "uchar" | "uint8" => Scalar::U8,
            "short" | "int16" => Scalar::I16,
            "ushort" | "uint16" => Scalar::U16,
            "int" | "int32" => Scalar::I32,
            "uint" | "uint32" => Scalar::U32,
            "float" | "float32" => Scalar::F32,
            "double" | "float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }
}

#[derive(Debug, Clone, Copy)]
enum Kind {
    Scalar(Scalar),
    List { count: Scalar, item: Scalar },
}

#[derive(Debug)]
struct Property {
    name: String,
    kind: Kind,
}

#[derive(Debug)]
struct Element {
    name: String,
    count: usize,
    properties: Vec<Property>,
}

/// What the reader does with an element's properties.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Role {
    /// Coordinate `d` of the vertex.
    Coordinate(usize),
    /// The face's vertex list.
    Indices,
    Skip,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Little,
    Big,
}

struct Header {
    encoding: Encoding,
    elements: Vec<Element>,
    /// Byte offset of the body.
    body: usize,
    /// Number of header lines (the body of an ascii file starts on the next).
    lines: usize,
}

fn parse_header(bytes: &[u8], name: &Path) -> Result<Header, GeometryError> {
    let err = |line: usize, msg: String| parse_error(name, Location::Line(line), msg);
    let mut pos = 0;
    let mut line_no = 0;
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        if pos >= bytes.len() {
            return Err(err(
                line_no.max(1),
                "file ends inside the header (no 'end_header' line)".into(),
            ));
        }
        let rest = &bytes[pos..];
        let end = rest.iter().position(|&b| b == b'\n').unwrap_or(rest.len());
        pos += (end + 1).min(rest.len());
        line_no += 1;
        let raw = &rest[..end];
        let raw = raw.strip_suffix(b"\r").unwrap_or(raw);
        let text = std::str::from_utf8(raw)
            .map_err(|e| err(line_no, format!("header line is not valid UTF-8 ({e})")))?;
        let mut words = text.split_ascii_whitespace();
        let keyword = words.next().unwrap_or("");
        if line_no == 1 {
            if text.trim() != "ply" {
                return Err(err(
                    1,
                    format!(
                        "not a PLY file: the first line is '{}', not 'ply'",
                        show(raw)
                    ),
                ));
            }
            continue;
        }
        match keyword {
            "" | "comment" | "obj_info" => {}
            "format" => {
                if encoding.is_some() {
                    return Err(err(line_no, "a second 'format' line".into()));
                }
                let e = match words.next() {
                    Some("ascii") => Encoding::Ascii,
                    Some("binary_little_endian") => Encoding::Little,
                    Some("binary_big_endian") => Encoding::Big,
                    other => {
                        return Err(err(
                            line_no,
                            format!("unknown PLY format '{}'", other.unwrap_or("")),
                        ))
                    }
                };
                if words.next().is_none() {
                    return Err(err(line_no, "the format line has no version".into()));
                }
                encoding = Some(e);
            }
            "element" => {
                let (Some(el_name), Some(count), None) = (words.next(), words.next(), words.next())
                else {
                    return Err(err(line_no, "expected 'element <name> <count>'".into()));
                };
                let count = parse_count(count.as_bytes())
                    .map_err(|m| err(line_no, format!("element {el_name}: {m}")))?;
                if elements.iter().any(|e| e.name == el_name) {
                    return Err(err(
                        line_no,
                        format!("element '{el_name}' is declared twice"),
                    ));
                }
                elements.push(Element {
                    name: el_name.to_string(),
                    count,
                    properties: Vec::new(),
                });
            }
            "property" => {
                let Some(element) = elements.last_mut() else {
                    return Err(err(line_no, "a property before any element".into()));
                };
                let ty = |w: Option<&str>| -> Result<Scalar, GeometryError> {
                    let w = w.unwrap_or("");
                    Scalar::from_name(w)
                        .ok_or_else(|| err(line_no, format!("unknown property type '{w}'")))
                };
                let first = words.next();
                let (kind, prop_name) = if first == Some("list") {
                    let count = ty(words.next())?;
                    let item = ty(words.next())?;
                    if !count.is_integer() {
                        return Err(err(
                            line_no,
                            "a list's count type must be an integer type".into(),
                        ));
                    }
                    (Kind::List { count, item }, words.next())
                } else {
                    (Kind::Scalar(ty(first)?), words.next())
                };
                let (Some(prop_name), None) = (prop_name, words.next()) else {
                    return Err(err(
                        line_no,
                        "expected 'property <type> <name>' or 'property list <count type> <item type> <name>'"
                            .into(),
                    ));
                };
                if element.properties.iter().any(|p| p.name == prop_name) {
                    return Err(err(
                        line_no,
                        format!(
                            "property '{prop_name}' of element '{}' is declared twice",
                            element.name
                        ),
                    ));
                }
                element.properties.push(Property {
                    name: prop_name.to_string(),
                    kind,
                });
            }
            "end_header" => break,
            other => {
                return Err(err(
                    line_no,
                    format!("unknown header keyword '{}'", show(other.as_bytes())),
                ))
            }
        }
    }
    let encoding =
        encoding.ok_or_else(|| err(line_no, "the header has no 'format' line".into()))?;
    Ok(Header {
        encoding,
        elements,
        body: pos,
        lines: line_no,
    })
}

/// The role of each property of each element, checking that the vertex and face elements have
/// what the reader needs.
fn roles(header: &Header, name: &Path) -> Result<Vec<Vec<Role>>, GeometryError> {
    let err = |msg: String| parse_error(name, Location::Line(header.lines), msg);
    if !header.elements.iter().any(|e| e.name == "vertex") {
        return Err(err("the header declares no 'vertex' element".into()));
    }
    let mut out = Vec::with_capacity(header.elements.len());
    for e in &header.elements {
        let mut r = vec![Role::Skip; e.properties.len()];
        if e.name == "vertex" {
            for (d, axis) in ["x", "y", "z"].into_iter().enumerate() {
                let i = e
                    .properties
                    .iter()
                    .position(|p| p.name == axis)
                    .ok_or_else(|| err(format!("the vertex element has no '{axis}' property")))?;
                if matches!(e.properties[i].kind, Kind::List { .. }) {
                    return Err(err(format!("vertex property '{axis}' is a list")));
                }
                r[i] = Role::Coordinate(d);
            }
        } else if e.name == "face" {
            let i = e
                .properties
                .iter()
                .position(|p| p.name == "vertex_indices")
                .or_else(|| e.properties.iter().position(|p| p.name == "vertex_index"))
                .ok_or_else(|| {
                    err("the face element has no 'vertex_indices' list property".into())
                })?;
            match e.properties[i].kind {
                Kind::List { item, .. } if item.is_integer() => {}
                _ => {
                    return Err(err(
                        "the face property 'vertex_indices' must be a list of integers".into(),
                    ))
                }
            }
            r[i] = Role::Indices;
        }
        out.push(r);
    }
    Ok(out)
}

/// Parse a PLY file held in `bytes`; `name` is the file named in errors.
///
/// Output: the vertex positions (converted to `f64`) and the fan triangulations of the faces.
/// Cost `O(len(bytes))`; binary bodies are decoded without per-element allocation.
///
/// # Errors
/// [`GeometryError::Parse`] naming `name` and the header line, the ascii body line, or the binary
/// body byte: a bad header (first line not `ply`, invalid UTF-8, unknown keyword, format or type,
/// a count that is negative, overflows or is not an integer, no vertex element or no `x`, `y`, `z`,
/// a face element without an integer `vertex_indices` list), a body that ends early, a value that
/// is not a number, a non-finite coordinate, a face with fewer than three vertices, a negative or
/// out-of-range index, or data after the last element.
pub fn read_ply(bytes: &[u8], name: &Path) -> Result<TriMesh, GeometryError> {
    let header = parse_header(bytes, name)?;
    let roles = roles(&header, name)?;
    let nv = header
        .elements
        .iter()
        .find(|e| e.name == "vertex")
        .map_or(0, |e| e.count);
    let body = &bytes[header.body..];
    let mut out = Output {
        vertices: Vec::new(),
        faces: Vec::new(),
        poly: Vec::new(),
        nv,
    };
    match header.encoding {
        Encoding::Ascii => read_ascii_body(&header, &roles, body, name, &mut out)?,
        Encoding::Little => read_binary_body::<false>(&header, &roles, bytes, name, &mut out)?,
        Encoding::Big => read_binary_body::<true>(&header, &roles, bytes, name, &mut out)?,
    }
    finish(name, out.vertices, out.faces)
}

struct Output {
    vertices: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
    poly: Vec<usize>,
    nv: usize,
}

/// The smallest number of bytes one element can take in a binary body.
fn min_binary_size(e: &Element) -> usize {
    e.properties
        .iter()
        .map(|p| match p.kind {
            Kind::Scalar(s) => s.size(),
            Kind::List { count, .. } => count.size(),
        })
        .sum()
}

/// `<$t>` from the first `$n` bytes of `$b`, big-endian if `$big` else little-endian.
macro_rules! get_be_le {
    ($b:expr, $big:expr, $t:ty, $n:expr) => {{
        let mut a = [0u8; $n];
        a.copy_from_slice(&$b[..$n]);
        if $big {
            <$t>::from_be_bytes(a)
        } else {
            <$t>::from_le_bytes(a)
        }
    }};
}

/// Decode one binary scalar at the start of `b` (which holds at least `ty.size()` bytes) as `f64`.
#[inline(always)]
fn decode_f64<const BIG: bool>(ty: Scalar, b: &[u8]) -> f64 {
    match ty {
        Scalar::I8 => f64::from(b[0] as i8),
        Scalar::U8 => f64::from(b[0]),
        Scalar::I16 => f64::from(get_be_le!(b, BIG, i16, 2)),
        Scalar::U16 => f64::from(get_be_le!(b, BIG, u16, 2)),
        Scalar::I32 => f64::from(get_be_le!(b, BIG, i32, 4)),
        Scalar::U32 => f64::from(get_be_le!(b, BIG, u32, 4)),
        Scalar::F32 => f64::from(get_be_le!(b, BIG, f32, 4)),
        Scalar::F64 => get_be_le!(b, BIG, f64, 8),
    }
}

/// Decode one binary integer at the start of `b` (which holds at least `ty.size()` bytes; `ty` is
/// an integer type).
#[inline(always)]
fn decode_int<const BIG: bool>(ty: Scalar, b: &[u8]) -> i64 {
    match ty {
        Scalar::I8 => i64::from(b[0] as i8),
        Scalar::U8 => i64::from(b[0]),
        Scalar::I16 => i64::from(get_be_le!(b, BIG, i16, 2)),
        Scalar::U16 => i64::from(get_be_le!(b, BIG, u16, 2)),
        Scalar::I32 => i64::from(get_be_le!(b, BIG, i32, 4)),
        Scalar::U32 => i64::from(get_be_le!(b, BIG, u32, 4)),
        // Not reached: the header check admits only integer count and index types.
        Scalar::F32 | Scalar::F64 => decode_f64::<BIG>(ty, b) as i64,
    }
}

fn read_binary_body<const BIG: bool>(
    header: &Header,
    roles: &[Vec<Role>],
    bytes: &[u8],
    name: &Path,
    out: &mut Output,
) -> Result<(), GeometryError> {
    let err = |at: usize, msg: String| parse_error(name, Location::Byte(at), msg);
    let len = bytes.len();
    let mut pos = header.body;
    for (e, roles) in header.elements.iter().zip(roles) {
        let remaining = len - pos;
        let fixed = e
            .properties
            .iter()
            .all(|p| matches!(p.kind, Kind::Scalar(_)));
        let stride = min_binary_size(e);
        if fixed {
            // Every element has the same size: check the whole block at once.
            let need = e.count.checked_mul(stride);
            if need.is_none_or(|n| n > remaining) {
                let whole = remaining / stride.max(1);
                return Err(err(
                    len,
                    format!(
                        "file ends inside {} {whole} of {} (the '{}' element needs {} bytes \
                         per item and {} bytes remain)",
                        e.name, e.count, e.name, stride, remaining
                    ),
                ));
            }
            let need = need.unwrap_or(0);
            if e.name == "vertex" {
                let mut axes = [(0usize, Scalar::F32); 3];
                let mut offset = 0;
                for (p, r) in e.properties.iter().zip(roles) {
                    if let (Role::Coordinate(d), Kind::Scalar(s)) = (r, p.kind) {
                        axes[*d] = (offset, s);
                    }
                    if let Kind::Scalar(s) = p.kind {
                        offset += s.size();
                    }
                }
                out.vertices.reserve_exact(e.count);
                let block = &bytes[pos..pos + need];
                for (i, item) in block.chunks_exact(stride).enumerate() {
                    let mut v = [0.0; 3];
                    for d in 0..3 {
                        let (o, s) = axes[d];
                        v[d] = decode_f64::<BIG>(s, &item[o..]);
                        if !v[d].is_finite() {
                            return Err(err(
                                pos + i * stride + o,
                                format!("vertex {i} has a non-finite coordinate {}", v[d]),
                            ));
                        }
                    }
                    out.vertices.push(v);
                }
            }
            pos += need;
            continue;
        }
        // Elements with lists: walk item by item, checking each read against the end of the file.
        let is_vertex = e.name == "vertex";
        if is_vertex {
            out.vertices
                .reserve(capped_capacity(e.count, remaining, stride));
        } else if e.name == "face" {
            out.faces.reserve(capped_capacity(
                e.count,
                remaining,
                stride.saturating_add(2).max(1),
            ));
        }
        for i in 0..e.count {
            let mut v = [0.0; 3];
            for (p, r) in e.properties.iter().zip(roles) {
                match p.kind {
                    Kind::Scalar(s) => {
                        if len - pos < s.size() {
                            return Err(err(
                                len,
                                format!(
                                    "file ends inside {} {i} of {} (property '{}')",
                                    e.name, e.count, p.name
                                ),
                            ));
                        }
                        if let Role::Coordinate(d) = r {
                            v[*d] = decode_f64::<BIG>(s, &bytes[pos..]);
                            if !v[*d].is_finite() {
                                return Err(err(
                                    pos,
                                    format!("vertex {i} has a non-finite coordinate {}", v[*d]),
                                ));
                            }
                        }
                        pos += s.size();
                    }
                    Kind::List { count, item } => {
                        if len - pos < count.size() {
                            return Err(err(
                                len,
                                format!(
                                    "file ends inside {} {i} of {} (the count of list '{}')",
                                    e.name, e.count, p.name
                                ),
                            ));
                        }
                        let at = pos;
                        let k = decode_int::<BIG>(count, &bytes[pos..]);
                        pos += count.size();
                        if k < 0 {
                            return Err(err(
                                at,
                                format!(
                                    "{} {i}: list '{}' has a negative length {k}",
                                    e.name, p.name
                                ),
                            ));
                        }
                        let k = k as u64;
                        let need = k.checked_mul(item.size() as u64);
                        if need.is_none_or(|n| n > (len - pos) as u64) {
                            return Err(err(
                                at,
                                format!(
                                    "{} {i}: list '{}' declares {k} items but only {} bytes remain",
                                    e.name,
                                    p.name,
                                    len - pos
                                ),
                            ));
                        }
                        let k = k as usize;
                        if *r == Role::Indices {
                            if k < 3 {
                                return Err(err(
                                    at,
                                    format!("face {i} has {k} vertices; a face needs at least 3"),
                                ));
                            }
                            out.poly.clear();
                            for j in 0..k {
                                let q = pos + j * item.size();
                                let idx = decode_int::<BIG>(item, &bytes[q..]);
                                if idx < 0 {
                                    return Err(err(
                                        q,
                                        format!("face {i} has a negative index {idx}"),
                                    ));
                                }
                                let idx = idx as u64;
                                if idx >= out.nv as u64 {
                                    return Err(err(
                                        q,
                                        format!(
                                            "face {i} refers to vertex {idx}, but there are \
                                             only {} vertices",
                                            out.nv
                                        ),
                                    ));
                                }
                                out.poly.push(idx as usize);
                            }
                            super::push_fan(&mut out.faces, &out.poly);
                        }
                        pos += k * item.size();
                    }
                }
            }
            if is_vertex {
                out.vertices.push(v);
            }
        }
    }
    if pos < len {
        return Err(err(
            pos,
            format!(
                "{} bytes after the last element (do the header's types and counts match the data?)",
                len - pos
            ),
        ));
    }
    Ok(())
}

/// Whitespace-separated tokens with the 1-based line each starts on.
struct Tokens<'a> {
    data: &'a [u8],
    pos: usize,
    line: usize,
}

impl<'a> Tokens<'a> {
    fn next_token(&mut self) -> Option<(&'a [u8], usize)> {
        let d = self.data;
        while self.pos < d.len() && d[self.pos].is_ascii_whitespace() {
            if d[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        if self.pos >= d.len() {
            return None;
        }
        let start = self.pos;
        while self.pos < d.len() && !d[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        Some((&d[start..self.pos], self.line))
    }
}

fn read_ascii_body(
    header: &Header,
    roles: &[Vec<Role>],
    body: &[u8],
    name: &Path,
    out: &mut Output,
) -> Result<(), GeometryError> {
    let err = |line: usize, msg: String| parse_error(name, Location::Line(line), msg);
    let mut t = Tokens {
        data: body,
        pos: 0,
        line: header.lines + 1,
    };
    for (e, roles) in header.elements.iter().zip(roles) {
        if e.properties.is_empty() {
            continue;
        }
        let remaining = body.len() - t.pos;
        // Each value takes at least one digit and one separator.
        let min_item = 2 * e.properties.len();
        if e.name == "vertex" {
            out.vertices
                .reserve(capped_capacity(e.count, remaining, min_item));
        } else if e.name == "face" {
            out.faces
                .reserve(capped_capacity(e.count, remaining, min_item + 6));
        }
        for i in 0..e.count {
            let mut v = [0.0; 3];
            for (p, r) in e.properties.iter().zip(roles) {
                let mut next = |what: &str| {
                    t.next_token().ok_or_else(|| {
                        err(
                            t.line,
                            format!(
                                "file ends inside {} {i} of {} ({what} '{}')",
                                e.name, e.count, p.name
                            ),
                        )
                    })
                };
                match p.kind {
                    Kind::Scalar(_) => {
                        let (tok, line) = next("property")?;
                        if let Role::Coordinate(d) = r {
                            let x = parse_f64(tok).ok_or_else(|| {
                                err(line, format!("vertex {i}: '{}' is not a number", show(tok)))
                            })?;
                            if !x.is_finite() {
                                return Err(err(
                                    line,
                                    format!("vertex {i} has a non-finite coordinate {x}"),
                                ));
                            }
                            v[*d] = x;
                        }
                    }
                    Kind::List { .. } => {
                        let (tok, line) = next("the count of list")?;
                        let k = parse_count(tok).map_err(|m| {
                            err(line, format!("{} {i}: list '{}': {m}", e.name, p.name))
                        })?;
                        let indices = *r == Role::Indices;
                        if indices && k < 3 {
                            return Err(err(
                                line,
                                format!("face {i} has {k} vertices; a face needs at least 3"),
                            ));
                        }
                        out.poly.clear();
                        for _ in 0..k {
                            let (tok, line) = next("list")?;
                            if indices {
                                let idx = parse_i64(tok).ok_or_else(|| {
                                    err(
                                        line,
                                        format!("face {i}: '{}' is not a vertex index", show(tok)),
                                    )
                                })?;
                                if idx < 0 {
                                    return Err(err(
                                        line,
                                        format!("face {i} has a negative index {idx}"),
                                    ));
                                }
                                let idx = idx as u64;
                                if idx >= out.nv as u64 {
                                    return Err(err(
                                        line,
                                        format!(
                                            "face {i} refers to vertex {idx}, but there are \
                                             only {} vertices",
                                            out.nv
                                        ),
                                    ));
                                }
                                out.poly.push(idx as usize);
                            }
                        }
                        if indices {
                            super::push_fan(&mut out.faces, &out.poly);
                        }
                    }
                }
            }
            if e.name == "vertex" {
                out.vertices.push(v);
            }
        }
    }
    if let Some((tok, line)) = t.next_token() {
        return Err(err(
            line,
            format!("unexpected '{}' after the last element", show(tok)),
        ));
    }
    Ok(())
}
