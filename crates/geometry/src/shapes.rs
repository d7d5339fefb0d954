//! Procedural meshes for tests and demos. Every function is deterministic (the pseudo-random ones
//! take a seed and use a fixed SplitMix64 generator), and faces are oriented outward (closed
//! surfaces) or towards `+z` (the grid).
//!
//! | shape | vertices | faces |
//! |---|---|---|
//! | [`icosphere`]`(s)` | `10 * 4^s + 2` | `20 * 4^s` |
//! | [`uv_sphere`]`(n_lat, n_lon)` | `n_lon (n_lat - 1) + 2` | `2 n_lon (n_lat - 1)` |
//! | [`torus`]`(R, r, n_major, n_minor)` | `n_major n_minor` | `2 n_major n_minor` |
//! | [`grid`]`(nx, ny)` | `(nx + 1)(ny + 1)` | `2 nx ny` |
//! | [`bumpy_sphere`]`(s, ..)` | as `icosphere(s)` | as `icosphere(s)` |

use crate::mesh::{dot, norm};
use crate::{GeometryError, TriMesh};
use std::collections::HashMap;

/// SplitMix64: a tiny, well-mixed, reproducible generator (Steele, Lea, Flood 2014).
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `[0, 1)`.
    pub(crate) fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }
    /// Uniform in `[-1, 1)`.
    pub(crate) fn symmetric(&mut self) -> f64 {
        2.0 * self.uniform() - 1.0
    }
}

fn normalized(v: [f64; 3]) -> [f64; 3] {
    let l = norm(v);
    [v[0] / l, v[1] / l, v[2] / l]
}

/// The unit icosphere: an icosahedron subdivided `subdivisions` times (every triangle into four,
/// new vertices at edge midpoints pushed to the sphere). `10 * 4^s + 2` vertices, `20 * 4^s` faces
/// (`s = 3`: 642, `s = 4`: 2562, `s = 5`: 10242, `s = 6`: 40962, `s = 7`: 163842). Cost
/// `O(4^s)` time and memory.
pub fn icosphere(subdivisions: usize) -> TriMesh {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let mut v: Vec<[f64; 3]> = [
        [-1., t, 0.],
        [1., t, 0.],
        [-1., -t, 0.],
        [1., -t, 0.],
        [0., -1., t],
        [0., 1., t],
        [0., -1., -t],
        [0., 1., -t],
        [t, 0., -1.],
        [t, 0., 1.],
        [-t, 0., -1.],
        [-t, 0., 1.],
    ]
    .iter()
    .map(|&p| normalized(p))
    .collect();
    let mut f: Vec<[usize; 3]> = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    for _ in 0..subdivisions {
        let mut mid: HashMap<(usize, usize), usize> = HashMap::with_capacity(f.len() * 3 / 2);
        let mut next = Vec::with_capacity(f.len() * 4);
        let mut midpoint = |a: usize, b: usize, v: &mut Vec<[f64; 3]>| -> usize {
            let key = if a < b { (a, b) } else { (b, a) };
            *mid.entry(key).or_insert_with(|| {
                let (p, q) = (v[a], v[b]);
                v.push(normalized([p[0] + q[0], p[1] + q[1], p[2] + q[2]]));
                v.len() - 1
            })
        };
        for &[a, b, c] in &f {
            let ab = midpoint(a, b, &mut v);
            let bc = midpoint(b, c, &mut v);
            let ca = midpoint(c, a, &mut v);
            next.extend_from_slice(&[[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        f = next;
    }
    TriMesh::new(v, f).expect("icosphere construction is valid")
}

/// A unit latitude-longitude sphere with `n_lat` bands of latitude and `n_lon` meridians: two poles
/// plus `n_lat - 1` rings of `n_lon` vertices, `n_lon (n_lat - 1) + 2` vertices and
/// `2 n_lon (n_lat - 1)` faces (fans at the poles). It has exact rotational symmetry about `z`, so
/// eigenvalues of multiplicity 2 are exact.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `n_lat < 2` or `n_lon < 3`.
pub fn uv_sphere(n_lat: usize, n_lon: usize) -> Result<TriMesh, GeometryError> {
    if n_lat < 2 || n_lon < 3 {
        return Err(GeometryError::InvalidArgument(format!(
            "uv_sphere needs n_lat >= 2 and n_lon >= 3, got n_lat = {n_lat}, n_lon = {n_lon}"
        )));
    }
    let mut v = vec![[0.0, 0.0, 1.0]];
    for i in 1..n_lat {
        let theta = std::f64::consts::PI * i as f64 / n_lat as f64;
        for j in 0..n_lon {
            let phi = 2.0 * std::f64::consts::PI * j as f64 / n_lon as f64;
            v.push([
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            ]);
        }
    }
    v.push([0.0, 0.0, -1.0]);
    let south = v.len() - 1;
    let ring = |i: usize, j: usize| 1 + (i - 1) * n_lon + j % n_lon;
    let mut f = Vec::with_capacity(2 * n_lon * (n_lat - 1));
    for j in 0..n_lon {
        f.push([0, ring(1, j), ring(1, j + 1)]);
    }
    for i in 1..n_lat - 1 {
        for j in 0..n_lon {
            let (a, b, c, d) = (
                ring(i, j),
                ring(i, j + 1),
                ring(i + 1, j),
                ring(i + 1, j + 1),
            );
            f.push([a, c, d]);
            f.push([a, d, b]);
        }
    }
    for j in 0..n_lon {
        f.push([south, ring(n_lat - 1, j + 1), ring(n_lat - 1, j)]);
    }
    TriMesh::new(v, f)
}

/// A torus around the `z` axis with tube centre radius `major` and tube radius `minor`:
/// `n_major n_minor` vertices, `2 n_major n_minor` faces, no boundary.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] unless `0 < minor < major` (finite) and both counts are >= 3.
pub fn torus(
    major: f64,
    minor: f64,
    n_major: usize,
    n_minor: usize,
) -> Result<TriMesh, GeometryError> {
    if !(minor > 0.0 && minor < major && major.is_finite()) || n_major < 3 || n_minor < 3 {
        return Err(GeometryError::InvalidArgument(format!(
            "torus needs 0 < minor < major and counts >= 3, got major = {major}, minor = {minor}, \
             n_major = {n_major}, n_minor = {n_minor}"
        )));
    }
    let mut v = Vec::with_capacity(n_major * n_minor);
    for i in 0..n_major {
        let u = 2.0 * std::f64::consts::PI * i as f64 / n_major as f64;
        for j in 0..n_minor {
            let w = 2.0 * std::f64::consts::PI * j as f64 / n_minor as f64;
            let r = major + minor * w.cos();
            v.push([r * u.cos(), r * u.sin(), minor * w.sin()]);
        }
    }
    let id = |i: usize, j: usize| (i % n_major) * n_minor + j % n_minor;
    let mut f = Vec::with_capacity(2 * n_major * n_minor);
    for i in 0..n_major {
        for j in 0..n_minor {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i, j + 1), id(i + 1, j + 1));
            f.push([a, b, d]);
            f.push([a, d, c]);
        }
    }
    TriMesh::new(v, f)
}

/// The unit square `[0, 1]^2` in the plane `z = 0`, an open surface with boundary:
/// `(nx + 1)(ny + 1)` vertices on a regular lattice (vertex `j (nx + 1) + i` at
/// `(i / nx, j / ny, 0)`), each cell split into two triangles along its `(i, j)-(i+1, j+1)` diagonal.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `nx` or `ny` is 0.
pub fn grid(nx: usize, ny: usize) -> Result<TriMesh, GeometryError> {
    if nx == 0 || ny == 0 {
        return Err(GeometryError::InvalidArgument(format!(
            "grid needs nx, ny >= 1, got {nx} x {ny}"
        )));
    }
    let mut v = Vec::with_capacity((nx + 1) * (ny + 1));
    for j in 0..=ny {
        for i in 0..=nx {
            v.push([i as f64 / nx as f64, j as f64 / ny as f64, 0.0]);
        }
    }
    let id = |i: usize, j: usize| j * (nx + 1) + i;
    let mut f = Vec::with_capacity(2 * nx * ny);
    for j in 0..ny {
        for i in 0..nx {
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    TriMesh::new(v, f)
}

/// The bump directions and heights of [`bumpy_sphere`]: `n_bumps` unit vectors drawn from `seed`
/// (each at least [`BUMP_SEPARATION`] rad from the others when that is possible within 1000 draws)
/// and heights `0.15 + 0.35 (b + 1) / n_bumps`, all different.
pub fn bump_centres(n_bumps: usize, seed: u64) -> Vec<([f64; 3], f64)> {
    let mut rng = SplitMix64(seed ^ 0x6275_6d70_7973_7068);
    let mut dirs: Vec<[f64; 3]> = Vec::with_capacity(n_bumps);
    while dirs.len() < n_bumps {
        let mut best: Option<([f64; 3], f64)> = None;
        for _ in 0..1000 {
            let d = loop {
                let p = [rng.symmetric(), rng.symmetric(), rng.symmetric()];
                let l = norm(p);
                if l > 1e-3 && l <= 1.0 {
                    break normalized(p);
                }
            };
            let sep = dirs
                .iter()
                .map(|q| dot(*q, d).clamp(-1.0, 1.0).acos())
                .fold(f64::INFINITY, f64::min);
            if best.is_none_or(|(_, s)| sep > s) {
                best = Some((d, sep));
            }
            if sep >= BUMP_SEPARATION {
                break;
            }
        }
        dirs.push(best.expect("at least one draw").0);
    }
    dirs.into_iter()
        .enumerate()
        .map(|(b, d)| (d, 0.15 + 0.35 * (b + 1) as f64 / n_bumps as f64))
        .collect()
}

/// Minimum angle (radians) between two bump centres of [`bumpy_sphere`] when it can be met.
pub const BUMP_SEPARATION: f64 = 0.9;

/// Angular width (radians) of a bump of [`bumpy_sphere`].
pub const BUMP_WIDTH: f64 = 0.22;

/// A unit icosphere (`10 * 4^s + 2` vertices) with `n_bumps` smooth radial bumps: vertex `x` moves
/// to `r(x) x` with `r(x) = 1 + sum_b h_b exp(-(angle(x, d_b) / BUMP_WIDTH)^2)`, directions `d_b`
/// and distinct heights `h_b` from [`bump_centres`]. Its HKS at small times has one prominent
/// maximum per bump, of different heights.
pub fn bumpy_sphere(subdivisions: usize, n_bumps: usize, seed: u64) -> TriMesh {
    let base = icosphere(subdivisions);
    let bumps = bump_centres(n_bumps, seed);
    let v = base
        .vertices()
        .iter()
        .map(|&x| {
            let r = 1.0
                + bumps
                    .iter()
                    .map(|&(d, h)| {
                        let a = dot(x, d).clamp(-1.0, 1.0).acos() / BUMP_WIDTH;
                        h * (-a * a).exp()
                    })
                    .sum::<f64>();
            [r * x[0], r * x[1], r * x[2]]
        })
        .collect();
    TriMesh::new(v, base.faces().to_vec()).expect("radial scaling keeps the mesh valid")
}

/// A copy of `mesh` with every vertex moved by an independent uniform offset in
/// `[-a, a]^3`, `a = amplitude * mesh.mean_edge_length()` (so `amplitude` is relative to the mesh
/// resolution; 0.1-0.3 gives irregular, partly obtuse triangles that are still a valid surface).
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `amplitude` is negative or not finite.
pub fn perturbed(mesh: &TriMesh, amplitude: f64, seed: u64) -> Result<TriMesh, GeometryError> {
    if !(amplitude >= 0.0 && amplitude.is_finite()) {
        return Err(GeometryError::InvalidArgument(format!(
            "perturbation amplitude must be finite and >= 0, got {amplitude}"
        )));
    }
    let a = amplitude * mesh.mean_edge_length();
    let mut rng = SplitMix64(seed);
    let v = mesh
        .vertices()
        .iter()
        .map(|p| {
            [
                p[0] + a * rng.symmetric(),
                p[1] + a * rng.symmetric(),
                p[2] + a * rng.symmetric(),
            ]
        })
        .collect();
    TriMesh::new(v, mesh.faces().to_vec())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn euler(m: &TriMesh) -> i64 {
        m.n_vertices() as i64 - m.edges().len() as i64 + m.n_faces() as i64
    }

    #[test]
    fn counts_and_topology() {
        for s in 0..4 {
            let m = icosphere(s);
            assert_eq!(m.n_vertices(), 10 * 4usize.pow(s as u32) + 2);
            assert_eq!(m.n_faces(), 20 * 4usize.pow(s as u32));
            assert_eq!(euler(&m), 2);
            assert!(m.vertices().iter().all(|v| (norm(*v) - 1.0).abs() < 1e-14));
        }
        let m = uv_sphere(5, 7).unwrap();
        assert_eq!(m.n_vertices(), 7 * 4 + 2);
        assert_eq!(m.n_faces(), 2 * 7 * 4);
        assert_eq!(euler(&m), 2);
        let m = torus(2.0, 0.5, 12, 8).unwrap();
        assert_eq!(m.n_vertices(), 96);
        assert_eq!(euler(&m), 0);
        let m = grid(3, 4).unwrap();
        assert_eq!(m.n_vertices(), 20);
        assert_eq!(m.n_faces(), 24);
        assert_eq!(euler(&m), 1);
        assert!((m.area() - 1.0).abs() < 1e-14);
        assert!(uv_sphere(1, 5).is_err() && torus(1.0, 2.0, 5, 5).is_err() && grid(0, 1).is_err());
    }

    #[test]
    fn outward_orientation() {
        // Signed volume (divergence theorem) is positive for outward faces.
        let vol = |m: &TriMesh| -> f64 {
            m.faces()
                .iter()
                .map(|f| {
                    let [a, b, c] = f.map(|i| m.vertices()[i]);
                    dot(a, crate::mesh::cross(b, c)) / 6.0
                })
                .sum()
        };
        assert!(vol(&icosphere(2)) > 4.0);
        assert!(vol(&uv_sphere(8, 12).unwrap()) > 3.5);
        assert!(vol(&torus(2.0, 0.5, 24, 12).unwrap()) > 9.0);
    }

    #[test]
    fn deterministic_and_seeded() {
        assert_eq!(bumpy_sphere(2, 4, 7), bumpy_sphere(2, 4, 7));
        assert_ne!(bumpy_sphere(2, 4, 7), bumpy_sphere(2, 4, 8));
        let c = bump_centres(5, 1);
        for i in 0..5 {
            for j in 0..i {
                assert!(dot(c[i].0, c[j].0).acos() >= BUMP_SEPARATION);
                assert_ne!(c[i].1, c[j].1);
            }
        }
        let m = icosphere(1);
        let p = perturbed(&m, 0.2, 3).unwrap();
        assert_eq!(p, perturbed(&m, 0.2, 3).unwrap());
        assert_ne!(p, m);
        assert!(perturbed(&m, f64::NAN, 3).is_err());
    }
}
