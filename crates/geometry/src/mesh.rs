//! The triangle mesh type and its elementary geometry: face areas, normals, edges.

use crate::GeometryError;

/// A triangle mesh: vertex positions and faces as triples of 0-based vertex indices.
///
/// A `TriMesh` always has at least one vertex, finite coordinates and face indices in range (checked
/// by [`TriMesh::new`]); everything else (degenerate faces, non-manifold edges, unreferenced vertices,
/// several components, boundaries) is allowed here and reported by [`crate::validate`].
#[derive(Debug, Clone, PartialEq)]
pub struct TriMesh {
    vertices: Vec<[f64; 3]>,
    faces: Vec<[usize; 3]>,
}

impl TriMesh {
    /// Build a mesh, checking that it has a vertex, every coordinate is finite and every face index
    /// is below the number of vertices.
    ///
    /// # Errors
    /// [`GeometryError::InvalidMesh`] naming the first offending vertex or face.
    pub fn new(vertices: Vec<[f64; 3]>, faces: Vec<[usize; 3]>) -> Result<TriMesh, GeometryError> {
        if vertices.is_empty() {
            return Err(GeometryError::InvalidMesh(
                "the mesh has no vertices".into(),
            ));
        }
        if let Some((i, v)) = vertices
            .iter()
            .enumerate()
            .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
        {
            return Err(GeometryError::InvalidMesh(format!(
                "vertex {i} has a non-finite coordinate {v:?}"
            )));
        }
        let n = vertices.len();
        if let Some((i, f)) = faces
            .iter()
            .enumerate()
            .find(|(_, f)| f.iter().any(|&j| j >= n))
        {
            return Err(GeometryError::InvalidMesh(format!(
                "face {i} {f:?} refers to a vertex >= {n} (the number of vertices)"
            )));
        }
        Ok(TriMesh { vertices, faces })
    }

    /// Vertex positions, `n x 3`.
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// Faces, `m x 3` vertex indices.
    pub fn faces(&self) -> &[[usize; 3]] {
        &self.faces
    }

    /// Number of vertices `n`.
    pub fn n_vertices(&self) -> usize {
        self.vertices.len()
    }

    /// Number of faces `m`.
    pub fn n_faces(&self) -> usize {
        self.faces.len()
    }

    /// The area of every face, `|(b - a) x (c - a)| / 2`. Cost `O(m)`.
    pub fn face_areas(&self) -> Vec<f64> {
        self.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| self.vertices[i]);
                norm(cross(sub(b, a), sub(c, a))) / 2.0
            })
            .collect()
    }

    /// Total surface area.
    pub fn area(&self) -> f64 {
        self.face_areas().iter().sum()
    }

    /// Unit face normals (zero for a degenerate face), oriented by the face's vertex order.
    pub fn face_normals(&self) -> Vec<[f64; 3]> {
        self.faces
            .iter()
            .map(|f| {
                let [a, b, c] = f.map(|i| self.vertices[i]);
                let n = cross(sub(b, a), sub(c, a));
                let l = norm(n);
                if l > 0.0 {
                    [n[0] / l, n[1] / l, n[2] / l]
                } else {
                    [0.0; 3]
                }
            })
            .collect()
    }

    /// Area-weighted unit vertex normals (zero at a vertex with no non-degenerate face).
    pub fn vertex_normals(&self) -> Vec<[f64; 3]> {
        let mut out = vec![[0.0; 3]; self.n_vertices()];
        for f in &self.faces {
            let [a, b, c] = f.map(|i| self.vertices[i]);
            let n = cross(sub(b, a), sub(c, a));
            for &i in f {
                for d in 0..3 {
                    out[i][d] += n[d];
                }
            }
        }
        for n in &mut out {
            let l = norm(*n);
            if l > 0.0 {
                for c in n.iter_mut() {
                    *c /= l;
                }
            }
        }
        out
    }

    /// Every undirected edge once, as `[a, b]` with `a < b`, sorted. Cost `O(m log m)`.
    pub fn edges(&self) -> Vec<[usize; 2]> {
        let mut e: Vec<[usize; 2]> = self
            .faces
            .iter()
            .flat_map(|&[a, b, c]| [[a, b], [b, c], [c, a]])
            .filter(|[a, b]| a != b)
            .map(|[a, b]| if a < b { [a, b] } else { [b, a] })
            .collect();
        e.sort_unstable();
        e.dedup();
        e
    }

    /// Mean length of the edges (0 for a mesh without edges).
    pub fn mean_edge_length(&self) -> f64 {
        let e = self.edges();
        if e.is_empty() {
            return 0.0;
        }
        e.iter()
            .map(|&[a, b]| norm(sub(self.vertices[a], self.vertices[b])))
            .sum::<f64>()
            / e.len() as f64
    }

    /// Axis-aligned bounding box `(min, max)`.
    pub fn bounding_box(&self) -> ([f64; 3], [f64; 3]) {
        let mut lo = [f64::INFINITY; 3];
        let mut hi = [f64::NEG_INFINITY; 3];
        for v in &self.vertices {
            for d in 0..3 {
                lo[d] = lo[d].min(v[d]);
                hi[d] = hi[d].max(v[d]);
            }
        }
        (lo, hi)
    }

    /// A copy scaled about the origin by `s` (areas scale by `s^2`, Laplacian eigenvalues by `1/s^2`).
    pub fn scaled(&self, s: f64) -> TriMesh {
        TriMesh {
            vertices: self
                .vertices
                .iter()
                .map(|v| [v[0] * s, v[1] * s, v[2] * s])
                .collect(),
            faces: self.faces.clone(),
        }
    }

    /// A copy with vertices permuted: new vertex `i` is old vertex `order[i]`; faces are renumbered so
    /// the surface is unchanged. `order` must be a permutation of `0..n`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `order` is not a permutation of `0..n`.
    pub fn permuted(&self, order: &[usize]) -> Result<TriMesh, GeometryError> {
        let n = self.n_vertices();
        if order.len() != n {
            return Err(GeometryError::InvalidArgument(format!(
                "permutation has {} entries for {n} vertices",
                order.len()
            )));
        }
        let mut inverse = vec![usize::MAX; n];
        for (new, &old) in order.iter().enumerate() {
            if old >= n || inverse[old] != usize::MAX {
                return Err(GeometryError::InvalidArgument(format!(
                    "entry {new} ({old}) makes the order not a permutation of 0..{n}"
                )));
            }
            inverse[old] = new;
        }
        Ok(TriMesh {
            vertices: order.iter().map(|&o| self.vertices[o]).collect(),
            faces: self.faces.iter().map(|f| f.map(|i| inverse[i])).collect(),
        })
    }
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetra() -> TriMesh {
        TriMesh::new(
            vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]],
            vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        )
        .unwrap()
    }

    #[test]
    fn areas_and_edges() {
        let m = tetra();
        let a = m.face_areas();
        assert!((a[0] - 0.5).abs() < 1e-15);
        assert!((a[3] - 3f64.sqrt() / 2.0).abs() < 1e-15);
        assert_eq!(m.edges().len(), 6);
        assert!((m.scaled(2.0).area() - 4.0 * m.area()).abs() < 1e-12);
    }

    #[test]
    fn rejects_bad_meshes() {
        assert!(TriMesh::new(vec![], vec![]).is_err());
        assert!(TriMesh::new(vec![[0., f64::NAN, 0.]], vec![]).is_err());
        assert!(TriMesh::new(vec![[0.; 3]; 3], vec![[0, 1, 3]]).is_err());
    }

    #[test]
    fn permutation_keeps_the_surface() {
        let m = tetra();
        let p = m.permuted(&[3, 1, 0, 2]).unwrap();
        assert!((p.area() - m.area()).abs() < 1e-15);
        assert_eq!(p.vertices()[0], m.vertices()[3]);
        assert!(m.permuted(&[0, 0, 1, 2]).is_err());
    }
}
