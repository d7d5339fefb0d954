//! A headless, CPU-only triangle rasteriser for meshes coloured per vertex.
//!
//! **Why hand-written.** The Rust crates that draw triangles either need a GPU or a window
//! (wgpu, glium, kiss3d, three-d), or rasterise 2-D paths without depth or per-vertex colour
//! interpolation (tiny-skia, raqote, plotters); none does z-buffered, Gouraud-interpolated,
//! supersampled triangles on a headless machine. The algorithm is small (edge functions over each
//! triangle's bounding box, a depth buffer), so it lives here, in about 300 lines.
//!
//! **What it computes.** For each view (see [`crate::camera`]) the mesh, rotated so that its up
//! axis is `+y`, is projected orthographically: a vertex `p` goes to screen coordinates
//! `(cx + s (p - c) . right, cy - s (p - c) . up_s)` and depth `-(p - c) . d`, where `c` is the centre
//! of the mesh's bounding box and `s` the largest scale at which the mesh's bounding cylinder (or
//! sphere, see [`Framing`]) about `c` fits every panel with the margin, so every view of the image
//! has the same scale and nothing is clipped. Each vertex gets the colour
//! `colour_i * (ambient + (1 - ambient) |n_i . l|)` (Lambert, two-sided so that open meshes and
//! inconsistent orientations still look lit) with `n_i` the area-weighted vertex normal and `l` a
//! light from the upper left of the camera; colours are interpolated linearly across each triangle
//! (Gouraud; exact for an orthographic projection), and the nearest triangle wins at each sample
//! (ties: the lower face index). Samples are taken at `supersample^2` points per pixel and averaged
//! (anti-aliasing); the background fills the uncovered samples, or alpha does when it is transparent.
//!
//! **Scale.** The picture does not change when the mesh is scaled, so all of the above is computed
//! on the coordinates multiplied by a power of two `2^-k` that brings the largest absolute
//! coordinate into `(0.5, 1]` (exact: the scaled mesh is the same mesh): coordinates near `1e308`
//! or `1e-310` then neither overflow nor underflow in `p - c`, `|p - c|^2` or the normals' cross
//! products, and the image is the one of the mesh at unit scale.
//!
//! **Cost.** `O(n + m)` to project and bin the `n` vertices and `m` faces per view, plus one
//! edge-function test per sample of each face's bounding box: `O(samples + m)` for meshes whose
//! triangles do not overlap much. Rows are split into bands drawn in parallel (rayon); every band
//! processes its faces in index order, so the image is identical whatever the thread count.

use crate::camera::{dot, UpAxis, View};
use crate::colormap::{colorize, ColorMap, Rgb, ValueRange};
use crate::image::{check_size, Image};
use crate::scale::{bounds, mul_pow2, unit_points};
use crate::RenderError;
use rayon::prelude::*;
use tofu_geometry::TriMesh;

/// What fills the pixels the mesh does not cover.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Background {
    /// Opaque white (the default: figures for papers).
    #[default]
    White,
    /// Fully transparent (alpha 0), for compositing.
    Transparent,
    /// An opaque colour.
    Color(Rgb),
}

/// How the views are scaled to their panels. Either way all views of one image share one scale and
/// the mesh is never clipped.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Framing {
    /// Fit the bounding cylinder about the up axis through the centre: horizontal half-extent
    /// `r_h = max sqrt(x^2 + z^2)`, vertical `r_v = max |y|` (relative to the centre), so a view at
    /// elevation `e` spans at most `r_h` sideways and `r_v |cos e| + r_h |sin e|` up and down. Tall
    /// shapes (a standing body) fill a tall panel. The default.
    #[default]
    Cylinder,
    /// Fit the bounding sphere (radius `r = max |p - c|`) in every panel: the same scale whatever
    /// the view and the panel's aspect.
    Sphere,
}

/// Thin lines along the mesh's edges.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wireframe {
    /// Line colour.
    pub color: Rgb,
    /// Half-width of the lines in output pixels (e.g. 0.5).
    pub half_width: f64,
}

/// How to draw a mesh: image size, views, background, shading, anti-aliasing.
#[derive(Debug, Clone, PartialEq)]
pub struct RenderOptions {
    /// Width of the whole image in pixels; the views share it equally, left to right.
    pub width: u32,
    /// Height of the image in pixels.
    pub height: u32,
    /// The views, left to right (at least one). Default: front.
    pub views: Vec<View>,
    /// The mesh's up axis. Default `+y`.
    pub up: UpAxis,
    /// Background. Default white.
    pub background: Background,
    /// Samples per pixel along each axis (1 to 4; default 2, i.e. 4 samples per pixel).
    pub supersample: u32,
    /// Ambient share of the shading in `[0, 1]` (default 0.3): 1 gives flat colours, 0 pure Lambert.
    pub ambient: f64,
    /// Empty space around the framed extent, as a fraction of it (default 0.04).
    pub margin: f64,
    /// How the views are scaled (default [`Framing::Cylinder`]).
    pub framing: Framing,
    /// Edge lines (default none).
    pub wireframe: Option<Wireframe>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 600,
            height: 600,
            views: vec![View::FRONT],
            up: UpAxis::Y,
            background: Background::White,
            supersample: 2,
            ambient: 0.3,
            margin: 0.04,
            framing: Framing::Cylinder,
            wireframe: None,
        }
    }
}

/// Most samples (`width * height * supersample^2`) one render may use (about 0.5 GB of buffers).
pub const MAX_SAMPLES: u64 = 1 << 26;

/// Rows of samples per band (the unit of parallel work).
const BAND: usize = 16;

impl RenderOptions {
    fn check(&self) -> Result<(), RenderError> {
        check_size(self.width, self.height)?;
        if self.views.is_empty() {
            return Err(RenderError::invalid("no views to render"));
        }
        if self.views.len() as u32 > self.width {
            return Err(RenderError::invalid(format!(
                "{} views do not fit side by side in {} pixels",
                self.views.len(),
                self.width
            )));
        }
        for v in &self.views {
            View::new(v.azimuth, v.elevation)?;
        }
        if !(1..=4).contains(&self.supersample) {
            return Err(RenderError::invalid(format!(
                "supersample must be 1 to 4, not {}",
                self.supersample
            )));
        }
        let samples = self.width as u64 * self.height as u64 * (self.supersample as u64).pow(2);
        if samples > MAX_SAMPLES {
            return Err(RenderError::invalid(format!(
                "{} x {} pixels with {}x supersampling is {samples} samples, above the limit of {MAX_SAMPLES}",
                self.width, self.height, self.supersample
            )));
        }
        if !(0.0..=1.0).contains(&self.ambient) {
            return Err(RenderError::invalid(format!(
                "ambient must be in [0, 1], not {}",
                self.ambient
            )));
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(RenderError::invalid(format!(
                "margin must be finite and >= 0, not {}",
                self.margin
            )));
        }
        if let Some(w) = self.wireframe {
            if !(w.half_width.is_finite() && w.half_width > 0.0) {
                return Err(RenderError::invalid(format!(
                    "wireframe half-width must be finite and > 0, not {}",
                    w.half_width
                )));
            }
        }
        Ok(())
    }

    /// The columns `[x0, x1)` of the output image that view `k` occupies: `[k W / n, (k + 1) W / n)`.
    pub fn panel(&self, k: usize) -> (u32, u32) {
        let n = self.views.len().max(1) as u64;
        let w = self.width as u64;
        ((k as u64 * w / n) as u32, ((k as u64 + 1) * w / n) as u32)
    }
}

/// The centre `c` (of the bounding box) and radius `r = max |p - c|` of the sphere every view frames,
/// in the y-up frame of `up`. Computed on the coordinates scaled by a power of two `2^-k` (the
/// largest absolute coordinate in `(0.5, 1]`) and scaled back, so it neither overflows nor
/// underflows for coordinates near the ends of the finite numbers; `r` is `+inf` only when the true
/// radius exceeds the largest finite number (a mesh spanning more than `±1e308`). Cost `O(n)`.
pub fn bounding_sphere(mesh: &TriMesh, up: UpAxis) -> ([f64; 3], f64) {
    let f = Framed::new(mesh, up);
    (
        f.centre.map(|c| mul_pow2(c, f.exponent)),
        mul_pow2(f.radius, f.exponent),
    )
}

/// A mesh's vertices at a unit scale, relative to the centre of their bounding box: `q_i = (p_i -
/// c) 2^-k`, with `p` in the y-up frame and `k` chosen so that the largest absolute coordinate of
/// `p 2^-k` is in `(0.5, 1]`: every coordinate of `q_i` is in `[-1, 1]`, `|q_i| <= sqrt 3`, and
/// nothing overflows or underflows.
pub(crate) struct Framed {
    /// `q_i`.
    pub pts: Vec<[f64; 3]>,
    /// `c 2^-k`.
    pub centre: [f64; 3],
    /// `max |q_i|`.
    pub radius: f64,
    /// `k`.
    pub exponent: i32,
}

impl Framed {
    pub(crate) fn new(mesh: &TriMesh, up: UpAxis) -> Framed {
        let (mut pts, exponent) = unit_points(mesh, up);
        let (lo, hi) = bounds(&pts);
        let centre = [0, 1, 2].map(|d| 0.5 * lo[d] + 0.5 * hi[d]);
        for p in &mut pts {
            *p = [p[0] - centre[0], p[1] - centre[1], p[2] - centre[2]];
        }
        let radius = pts.iter().map(|&q| dot(q, q).sqrt()).fold(0.0, f64::max);
        Framed {
            pts,
            centre,
            radius,
            exponent,
        }
    }
}

/// Area-weighted vertex normals of the points `pts` (unit length; zero for a vertex whose faces
/// all have zero area).
fn vertex_normals(pts: &[[f64; 3]], faces: &[[usize; 3]]) -> Vec<[f64; 3]> {
    let mut out = vec![[0.0; 3]; pts.len()];
    for f in faces {
        let [a, b, c] = f.map(|i| pts[i]);
        let n = crate::camera::cross(
            [b[0] - a[0], b[1] - a[1], b[2] - a[2]],
            [c[0] - a[0], c[1] - a[1], c[2] - a[2]],
        );
        for &i in f {
            for d in 0..3 {
                out[i][d] += n[d];
            }
        }
    }
    for n in &mut out {
        let l = dot(*n, *n).sqrt();
        if l > 0.0 {
            *n = n.map(|x| x / l);
        }
    }
    out
}

/// `Ok` if `mesh` can be drawn: it has a face, and its vertices do not all coincide.
///
/// # Errors
/// [`RenderError::InvalidInput`] saying which of the two fails.
pub fn check_drawable(mesh: &TriMesh) -> Result<(), RenderError> {
    if mesh.n_faces() == 0 {
        return Err(RenderError::invalid("the mesh has no faces to draw"));
    }
    let v = mesh.vertices();
    if v.iter().all(|p| *p == v[0]) {
        return Err(RenderError::invalid(
            "all vertices of the mesh coincide: nothing to frame",
        ));
    }
    Ok(())
}

/// One projected vertex: screen x, y in samples, depth (smaller is nearer), shaded colour.
#[derive(Clone, Copy)]
struct Projected {
    x: f64,
    y: f64,
    z: f64,
    c: [f32; 3],
}

/// Draw `mesh` with one colour per vertex (`colors.len() == mesh.n_vertices()`).
///
/// Returns an image of `options.width x options.height` pixels (see the module docs for the
/// projection, shading and cost).
///
/// # Errors
/// [`RenderError::InvalidInput`] if the lengths differ, the mesh has no faces or all its vertices
/// coincide (nothing to frame), or an option is out of range (size, views, supersampling, ambient,
/// margin, wireframe).
pub fn render(
    mesh: &TriMesh,
    colors: &[Rgb],
    options: &RenderOptions,
) -> Result<Image, RenderError> {
    options.check()?;
    if colors.len() != mesh.n_vertices() {
        return Err(RenderError::invalid(format!(
            "{} colours for a mesh of {} vertices",
            colors.len(),
            mesh.n_vertices()
        )));
    }
    check_drawable(mesh)?;
    // Everything below is computed at a unit scale (`Framed`): the picture is invariant under
    // scaling, and coordinates near 1e308 or 1e-310 neither overflow nor underflow there.
    let Framed { pts, radius, .. } = Framed::new(mesh, options.up);
    if radius <= 0.0 {
        return Err(RenderError::invalid(
            "all vertices of the mesh coincide: nothing to frame",
        ));
    }
    let ss = options.supersample as usize;
    let (sw, sh) = (options.width as usize * ss, options.height as usize * ss);
    let normals = vertex_normals(&pts, mesh.faces());
    let base: Vec<[f32; 3]> = colors.iter().map(|c| c.map(|x| x as f32 / 255.0)).collect();

    // Project every view; bin (view, face) pairs by band of sample rows.
    let n_bands = sh.div_ceil(BAND);
    let mut bins: Vec<Vec<(u32, u32)>> = vec![Vec::new(); n_bands];
    let mut projected: Vec<Vec<Projected>> = Vec::with_capacity(options.views.len());
    let mut panels: Vec<(f64, f64)> = Vec::with_capacity(options.views.len());
    let (r_h, r_v) = match options.framing {
        Framing::Sphere => (radius, radius),
        Framing::Cylinder => (
            pts.iter().map(|p| p[0].hypot(p[2])).fold(0.0, f64::max),
            pts.iter().map(|p| p[1].abs()).fold(0.0, f64::max),
        ),
    };
    let tiny = radius * 1e-9;
    let scale = (0..options.views.len())
        .map(|k| {
            let (x0, x1) = options.panel(k);
            let e = options.views[k].elevation.to_radians();
            let half_w = r_h.max(tiny);
            let half_h = match options.framing {
                Framing::Sphere => radius,
                Framing::Cylinder => (r_v * e.cos().abs() + r_h * e.sin().abs()).max(tiny),
            };
            ((x1 - x0) as f64 / (2.0 * half_w)).min(options.height as f64 / (2.0 * half_h))
        })
        .fold(f64::INFINITY, f64::min)
        / (1.0 + options.margin)
        * ss as f64;
    for (k, view) in options.views.iter().enumerate() {
        let [right, up, d] = view.frame();
        // Light from the upper left of the camera, mostly frontal.
        let l = normalize([
            d[0] + 0.45 * up[0] - 0.3 * right[0],
            d[1] + 0.45 * up[1] - 0.3 * right[1],
            d[2] + 0.45 * up[2] - 0.3 * right[2],
        ]);
        let (x0, x1) = options.panel(k);
        let (pw, ph) = ((x1 - x0) as f64, options.height as f64);
        let (cx, cy) = ((x0 as f64 + pw / 2.0) * ss as f64, ph / 2.0 * ss as f64);
        let proj: Vec<Projected> = pts
            .iter()
            .zip(&normals)
            .zip(&base)
            .map(|((&p, &n), &c)| {
                let lambert = if dot(n, n) > 0.0 {
                    dot(n, l).abs()
                } else {
                    1.0
                };
                let shade = (options.ambient + (1.0 - options.ambient) * lambert) as f32;
                Projected {
                    x: cx + scale * dot(p, right),
                    y: cy - scale * dot(p, up),
                    z: -dot(p, d),
                    c: c.map(|x| x * shade),
                }
            })
            .collect();
        for (f, face) in mesh.faces().iter().enumerate() {
            let ys = face.map(|i| proj[i].y);
            let ylo = ys.iter().copied().fold(f64::INFINITY, f64::min);
            let yhi = ys.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            if yhi < 0.0 || ylo > sh as f64 {
                continue;
            }
            let b0 = (ylo.max(0.0) as usize / BAND).min(n_bands - 1);
            let b1 = (yhi.max(0.0) as usize / BAND).min(n_bands - 1);
            for bin in &mut bins[b0..=b1] {
                bin.push((k as u32, f as u32));
            }
        }
        projected.push(proj);
        panels.push(((x0 as usize * ss) as f64, (x1 as usize * ss) as f64));
    }

    // Samples: depth (infinity = background) and colour.
    let mut depth = vec![f32::INFINITY; sw * sh];
    let mut color = vec![[0u8; 3]; sw * sh];
    let wire = options
        .wireframe
        .map(|w| (w.color.map(|x| x as f32 / 255.0), w.half_width * ss as f64));
    depth
        .par_chunks_mut(BAND * sw)
        .zip(color.par_chunks_mut(BAND * sw))
        .zip(bins.par_iter())
        .enumerate()
        .for_each(|(b, ((dep, col), bin))| {
            let row0 = b * BAND;
            let rows = dep.len() / sw;
            for &(k, f) in bin {
                let face = mesh.faces()[f as usize];
                let proj = &projected[k as usize];
                let v = face.map(|i| proj[i]);
                let (px0, px1) = panels[k as usize];
                raster_triangle(v, row0, rows, sw, (px0, px1), wire, dep, col);
            }
        });

    // Resolve: average the ss x ss samples of each pixel.
    let bg = match options.background {
        Background::White => Some([1f32; 3]),
        Background::Transparent => None,
        Background::Color(c) => Some(c.map(|x| x as f32 / 255.0)),
    };
    let (w, h) = (options.width as usize, options.height as usize);
    let n_samples = (ss * ss) as f32;
    let mut pixels = vec![[0u8; 4]; w * h];
    pixels.par_chunks_mut(w).enumerate().for_each(|(y, row)| {
        for (x, px) in row.iter_mut().enumerate() {
            let mut sum = [0f32; 3];
            let mut covered = 0usize;
            for j in 0..ss {
                for i in 0..ss {
                    let s = (y * ss + j) * sw + x * ss + i;
                    if depth[s].is_finite() {
                        covered += 1;
                        for (a, c) in sum.iter_mut().zip(color[s]) {
                            *a += c as f32 / 255.0;
                        }
                    }
                }
            }
            let byte = |v: f32| (v * 255.0).round().clamp(0.0, 255.0) as u8;
            *px = match bg {
                Some(bg) => {
                    let rest = n_samples - covered as f32;
                    let c = [0, 1, 2].map(|d| byte((sum[d] + rest * bg[d]) / n_samples));
                    [c[0], c[1], c[2], 255]
                }
                None if covered == 0 => [0, 0, 0, 0],
                None => {
                    let c = [0, 1, 2].map(|d| byte(sum[d] / covered as f32));
                    [c[0], c[1], c[2], byte(covered as f32 / n_samples)]
                }
            };
        }
    });
    Image::from_pixels(options.width, options.height, pixels)
}

fn normalize(v: [f64; 3]) -> [f64; 3] {
    let l = dot(v, v).sqrt();
    [v[0] / l, v[1] / l, v[2] / l]
}

/// `(b - a) x (p - a)` in 2-D: twice the signed area of `(a, b, p)`.
fn edge(ax: f64, ay: f64, bx: f64, by: f64, px: f64, py: f64) -> f64 {
    (bx - ax) * (py - ay) - (by - ay) * (px - ax)
}

/// Rasterise one triangle into the band of sample rows `[row0, row0 + rows)`, columns
/// `[panel.0, panel.1)`; a sample at centre `p` is covered when its three barycentric coordinates are
/// `>= 0` (either orientation) and its interpolated depth is strictly nearer than the stored one.
#[allow(clippy::too_many_arguments)]
fn raster_triangle(
    v: [Projected; 3],
    row0: usize,
    rows: usize,
    sw: usize,
    panel: (f64, f64),
    wire: Option<([f32; 3], f64)>,
    dep: &mut [f32],
    col: &mut [[u8; 3]],
) {
    let area = edge(v[0].x, v[0].y, v[1].x, v[1].y, v[2].x, v[2].y);
    if area.abs() < 1e-12 || !area.is_finite() {
        return;
    }
    let xlo = v.iter().map(|p| p.x).fold(f64::INFINITY, f64::min);
    let xhi = v.iter().map(|p| p.x).fold(f64::NEG_INFINITY, f64::max);
    let ylo = v.iter().map(|p| p.y).fold(f64::INFINITY, f64::min);
    let yhi = v.iter().map(|p| p.y).fold(f64::NEG_INFINITY, f64::max);
    // Sample (i, j) has its centre at (i + 0.5, j + 0.5).
    let i0 = (xlo - 0.5).ceil().max(panel.0).max(0.0) as usize;
    let i1 = ((xhi - 0.5).floor() + 1.0).min(panel.1).min(sw as f64);
    let j0 = ((ylo - 0.5).ceil().max(row0 as f64)) as usize;
    let j1 = ((yhi - 0.5).floor() + 1.0).min((row0 + rows) as f64);
    if i1 <= i0 as f64 || j1 <= j0 as f64 {
        return;
    }
    let (i1, j1) = (i1 as usize, j1 as usize);
    let inv = 1.0 / area;
    // Distance from p to the edge opposite vertex k is w_k |area| / |edge k|.
    let lens = [
        ((v[2].x - v[1].x).hypot(v[2].y - v[1].y)),
        ((v[0].x - v[2].x).hypot(v[0].y - v[2].y)),
        ((v[1].x - v[0].x).hypot(v[1].y - v[0].y)),
    ];
    // Barycentric k is affine in the sample column: w_k(px) = a_k + d_k px on a row. Each row's
    // covered columns are therefore an interval, found from the three half-planes (with one sample
    // of slack); the samples in it are then tested exactly as they would be one by one.
    let d = [
        -(v[2].y - v[1].y) * inv,
        -(v[0].y - v[2].y) * inv,
        -(v[1].y - v[0].y) * inv,
    ];
    for j in j0..j1 {
        let py = j as f64 + 0.5;
        let a = [
            edge(v[1].x, v[1].y, v[2].x, v[2].y, 0.0, py) * inv,
            edge(v[2].x, v[2].y, v[0].x, v[0].y, 0.0, py) * inv,
            edge(v[0].x, v[0].y, v[1].x, v[1].y, 0.0, py) * inv,
        ];
        let (mut lo, mut hi) = (i0 as f64, i1 as f64);
        for k in 0..3 {
            if d[k] > 0.0 {
                lo = lo.max(-a[k] / d[k] - 0.5 - 1.0);
            } else if d[k] < 0.0 {
                hi = hi.min(-a[k] / d[k] - 0.5 + 2.0);
            } else if a[k] < -1e-9 {
                hi = lo;
            }
        }
        if lo >= hi {
            continue;
        }
        let (r0, r1) = (
            lo.ceil().max(i0 as f64) as usize,
            (hi.floor() as usize).min(i1),
        );
        for i in r0..r1 {
            let px = i as f64 + 0.5;
            let w0 = edge(v[1].x, v[1].y, v[2].x, v[2].y, px, py) * inv;
            let w1 = edge(v[2].x, v[2].y, v[0].x, v[0].y, px, py) * inv;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let z = (w0 * v[0].z + w1 * v[1].z + w2 * v[2].z) as f32;
            let s = (j - row0) * sw + i;
            if z >= dep[s] {
                continue;
            }
            dep[s] = z;
            let (a, b, c) = (w0 as f32, w1 as f32, w2 as f32);
            let mut rgb = [0, 1, 2].map(|d| a * v[0].c[d] + b * v[1].c[d] + c * v[2].c[d]);
            if let Some((wc, hw)) = wire {
                let dist = [w0, w1, w2]
                    .iter()
                    .zip(lens)
                    .map(|(w, l)| {
                        if l > 0.0 {
                            w * area.abs() / l
                        } else {
                            f64::INFINITY
                        }
                    })
                    .fold(f64::INFINITY, f64::min);
                if dist < hw {
                    rgb = wc;
                }
            }
            col[s] = rgb.map(|x| (x * 255.0).round().clamp(0.0, 255.0) as u8);
        }
    }
}

/// Draw `mesh` coloured by a vertex function through a colour map:
/// `render(mesh, colorize(values, map, range), options)`.
///
/// # Errors
/// As [`render`] and [`colorize`] (length mismatch, non-finite value naming its index).
pub fn render_function(
    mesh: &TriMesh,
    values: &[f64],
    map: ColorMap,
    range: ValueRange,
    options: &RenderOptions,
) -> Result<Image, RenderError> {
    if values.len() != mesh.n_vertices() {
        return Err(RenderError::invalid(format!(
            "{} values for a mesh of {} vertices",
            values.len(),
            mesh.n_vertices()
        )));
    }
    let colors = colorize(values, map, range)?;
    render(mesh, &colors, options)
}
