//! Catmull-Clark subdivision of a closed quad mesh carrying a mirror map, its limit positions, and
//! a mirror-consistent triangulation.
//!
//! Each vertex carries a row of `D` numbers (position and skinning weights), all subdivided by the
//! same linear rules (Catmull & Clark 1978), for a quad `f` and an edge `e = (a, b)` between quads
//! `f1`, `f2`, and a vertex `v` of valence `n`:
//! * face point `F = (sum of the 4 corners) / 4`;
//! * edge point `E = (a + b + F(f1) + F(f2)) / 4`;
//! * vertex point `V' = (Q + 2 R + (n - 3) v) / n`, `Q` the mean of the face points around `v`,
//!   `R` the mean of the midpoints of its edges.
//!
//! The new vertices are numbered old vertices first, then one per edge (in sorted edge order),
//! then one per face; each quad `[v0 v1 v2 v3]` becomes `[vi, E(vi vi+1), F, E(vi-1 vi)]`
//! (orientation kept). A closed genus-0 quad mesh with `V` vertices has `F = V - 2` faces and
//! `E = 2F` edges, so one step gives `4V - 6` vertices.
//!
//! [`limit`] moves every vertex to its position on the limit surface with the mask
//! `(n^2 v + 4 sum e_j + sum d_j) / (n (n + 5))`, `e_j` the edge neighbours and `d_j` the vertices
//! diagonally opposite in the incident quads (Halstead et al. 1993), so the final mesh lies on the
//! smooth surface whatever the level.
//!
//! The mirror map is carried combinatorially: old vertices keep theirs, the edge point of `(a, b)`
//! maps to that of `(sym a, sym b)`, the face point of a quad to that of the quad with the mirrored
//! vertex set. It stays an exact involution at every level.

use crate::GeometryError;
use std::collections::HashMap;

/// A closed quad mesh with `D` numbers per vertex and an involutive vertex map `sym`.
#[derive(Clone, Debug)]
pub(crate) struct QuadMesh<const D: usize> {
    pub(crate) rows: Vec<[f64; D]>,
    pub(crate) quads: Vec<[usize; 4]>,
    pub(crate) sym: Vec<usize>,
}

fn sorted4(q: [usize; 4]) -> [usize; 4] {
    let mut s = q;
    s.sort_unstable();
    s
}

/// Sorted edges `[a, b]` (`a < b`) and, for each, the two quads on either side.
type EdgesAndFaces = (Vec<[usize; 2]>, Vec<[usize; 2]>);

/// The edges `(a, b)`, `a < b`, sorted, with for each the quads on either side.
fn edges_and_faces(quads: &[[usize; 4]]) -> Result<EdgesAndFaces, GeometryError> {
    let mut half: Vec<([usize; 2], usize)> = quads
        .iter()
        .enumerate()
        .flat_map(|(f, q)| {
            (0..4).map(move |i| {
                let (a, b) = (q[i], q[(i + 1) % 4]);
                ([a.min(b), a.max(b)], f)
            })
        })
        .collect();
    half.sort_unstable();
    if !half.len().is_multiple_of(2) {
        return Err(GeometryError::InvalidMesh(
            "quad cage is not closed (odd number of half-edges)".into(),
        ));
    }
    let mut edges = Vec::with_capacity(half.len() / 2);
    let mut faces = Vec::with_capacity(half.len() / 2);
    for pair in half.chunks(2) {
        if pair[0].0 != pair[1].0 || edges.last() == Some(&pair[0].0) {
            return Err(GeometryError::InvalidMesh(format!(
                "quad cage edge {:?} does not have exactly two faces",
                pair[0].0
            )));
        }
        edges.push(pair[0].0);
        faces.push([pair[0].1, pair[1].1]);
    }
    Ok((edges, faces))
}

impl<const D: usize> QuadMesh<D> {
    /// One Catmull-Clark step. Cost `O(V log V)`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidMesh`] if some edge does not have exactly two quads (the input is
    /// not a closed manifold quad mesh).
    pub(crate) fn subdivide(&self) -> Result<QuadMesh<D>, GeometryError> {
        let nv = self.rows.len();
        let (edges, edge_faces) = edges_and_faces(&self.quads)?;
        let edge_index: HashMap<[usize; 2], usize> =
            edges.iter().enumerate().map(|(i, &e)| (e, i)).collect();
        let face_index: HashMap<[usize; 4], usize> = self
            .quads
            .iter()
            .enumerate()
            .map(|(i, &q)| (sorted4(q), i))
            .collect();
        let ne = edges.len();
        let avg = |items: &[[f64; D]]| {
            let mut out = [0.0; D];
            for r in items {
                for d in 0..D {
                    out[d] += r[d];
                }
            }
            out.map(|c| c / items.len() as f64)
        };
        let face_pts: Vec<[f64; D]> = self
            .quads
            .iter()
            .map(|q| avg(&q.map(|v| self.rows[v])))
            .collect();
        let edge_pts: Vec<[f64; D]> = edges
            .iter()
            .zip(&edge_faces)
            .map(|(&[a, b], &[f1, f2])| {
                avg(&[self.rows[a], self.rows[b], face_pts[f1], face_pts[f2]])
            })
            .collect();
        // Accumulate, per vertex: sum of incident face points, of edge midpoints, valence.
        let mut q_sum = vec![[0.0; D]; nv];
        let mut q_cnt = vec![0usize; nv];
        let mut r_sum = vec![[0.0; D]; nv];
        let mut valence = vec![0usize; nv];
        for (f, q) in self.quads.iter().enumerate() {
            for &v in q {
                for d in 0..D {
                    q_sum[v][d] += face_pts[f][d];
                }
                q_cnt[v] += 1;
            }
        }
        for &[a, b] in &edges {
            let (ra, rb) = (self.rows[a], self.rows[b]);
            for (d, (x, y)) in ra.iter().zip(&rb).enumerate() {
                let m = 0.5 * (x + y);
                r_sum[a][d] += m;
                r_sum[b][d] += m;
            }
            valence[a] += 1;
            valence[b] += 1;
        }
        let mut rows = Vec::with_capacity(nv + ne + self.quads.len());
        for v in 0..nv {
            let n = valence[v] as f64;
            if valence[v] < 3 || q_cnt[v] != valence[v] {
                return Err(GeometryError::InvalidMesh(format!(
                    "quad cage vertex {v} has valence {} and {} faces",
                    valence[v], q_cnt[v]
                )));
            }
            let mut out = [0.0; D];
            for d in 0..D {
                let qv = q_sum[v][d] / n;
                let rv = r_sum[v][d] / n;
                out[d] = (qv + 2.0 * rv + (n - 3.0) * self.rows[v][d]) / n;
            }
            rows.push(out);
        }
        rows.extend_from_slice(&edge_pts);
        rows.extend_from_slice(&face_pts);
        let e_of = |a: usize, b: usize| nv + edge_index[&[a.min(b), a.max(b)]];
        let mut quads = Vec::with_capacity(4 * self.quads.len());
        for (f, q) in self.quads.iter().enumerate() {
            let fp = nv + ne + f;
            for i in 0..4 {
                let (prev, v, next) = (q[(i + 3) % 4], q[i], q[(i + 1) % 4]);
                quads.push([v, e_of(v, next), fp, e_of(prev, v)]);
            }
        }
        let mut sym = Vec::with_capacity(rows.len());
        sym.extend_from_slice(&self.sym);
        for &[a, b] in &edges {
            let (sa, sb) = (self.sym[a], self.sym[b]);
            let e = edge_index.get(&[sa.min(sb), sa.max(sb)]).ok_or_else(|| {
                GeometryError::Numerical(format!("mirror of cage edge [{a}, {b}] is not an edge"))
            })?;
            sym.push(nv + e);
        }
        for q in &self.quads {
            let f = face_index
                .get(&sorted4(q.map(|v| self.sym[v])))
                .ok_or_else(|| {
                    GeometryError::Numerical(format!("mirror of cage quad {q:?} is not a quad"))
                })?;
            sym.push(nv + ne + f);
        }
        Ok(QuadMesh { rows, quads, sym })
    }

    /// Every vertex moved to its Catmull-Clark limit position (see the module documentation).
    /// Cost `O(V)`.
    pub(crate) fn limit(&self) -> QuadMesh<D> {
        let nv = self.rows.len();
        let mut edge_sum = vec![[0.0; D]; nv];
        let mut diag_sum = vec![[0.0; D]; nv];
        let mut valence = vec![0usize; nv];
        for q in &self.quads {
            for i in 0..4 {
                let (v, next, opp) = (q[i], q[(i + 1) % 4], q[(i + 2) % 4]);
                // Each edge is seen once from each side by its "from" vertex over the two quads,
                // so count the edge (v, next) for both ends, halved.
                for d in 0..D {
                    edge_sum[v][d] += 0.5 * self.rows[next][d];
                    edge_sum[next][d] += 0.5 * self.rows[v][d];
                    diag_sum[v][d] += self.rows[opp][d];
                }
                valence[v] += 1;
            }
        }
        let rows = (0..nv)
            .map(|v| {
                let n = valence[v] as f64;
                let mut out = [0.0; D];
                for d in 0..D {
                    out[d] = (n * n * self.rows[v][d] + 4.0 * edge_sum[v][d] + diag_sum[v][d])
                        / (n * (n + 5.0));
                }
                out
            })
            .collect();
        QuadMesh {
            rows,
            quads: self.quads.clone(),
            sym: self.sym.clone(),
        }
    }

    /// Make the rows exactly mirror symmetric: for each pair `(v, sym v)` both become the mean of
    /// `row(v)` and `mirror(row(sym v))`, where `mirror` negates component 0 (x) and applies
    /// `permute` to the rest (`permute[i]` is where component `i` goes, identity for positions).
    pub(crate) fn symmetrize(&mut self, mirror_component: &[usize; D]) {
        let mirror = |r: &[f64; D]| {
            let mut m = [0.0; D];
            for d in 0..D {
                m[mirror_component[d]] = r[d];
            }
            m[0] = -m[0];
            m
        };
        for v in 0..self.rows.len() {
            let s = self.sym[v];
            if s < v {
                continue;
            }
            let ms = mirror(&self.rows[s]);
            let mut mean = [0.0; D];
            for d in 0..D {
                mean[d] = 0.5 * (self.rows[v][d] + ms[d]);
            }
            if s == v {
                mean[0] = 0.0;
                self.rows[v] = mean;
            } else {
                self.rows[s] = mirror(&mean);
                self.rows[v] = mean;
            }
        }
    }

    /// Split every quad into two triangles along the diagonal giving the larger smallest angle
    /// (positions are components 0..3), the mirror quad along the mirrored diagonal, so the
    /// triangle mesh keeps the mirror map. Quad `q` gives triangles `2q` and `2q + 1`.
    ///
    /// # Errors
    /// [`GeometryError::Numerical`] if a quad is its own mirror image or its mirror is missing
    /// (never at subdivision level >= 1 of a cage without vertices on the mirror plane).
    pub(crate) fn triangulate(&self) -> Result<Vec<[usize; 3]>, GeometryError> {
        let face_index: HashMap<[usize; 4], usize> = self
            .quads
            .iter()
            .enumerate()
            .map(|(i, &q)| (sorted4(q), i))
            .collect();
        let pos = |v: usize| [self.rows[v][0], self.rows[v][1], self.rows[v][2]];
        let mut diag = vec![0u8; self.quads.len()];
        for (f, q) in self.quads.iter().enumerate() {
            let m = *face_index
                .get(&sorted4(q.map(|v| self.sym[v])))
                .ok_or_else(|| GeometryError::Numerical(format!("quad {f} has no mirror quad")))?;
            if m == f {
                return Err(GeometryError::Numerical(format!(
                    "quad {f} is its own mirror image"
                )));
            }
            diag[f] = if m < f {
                // Mirror the choice made for quad m: its diagonal starts at corner diag[m] (0 or 1).
                let start = self.sym[self.quads[m][diag[m] as usize]];
                let at = q.iter().position(|&v| v == start).unwrap_or(0);
                (at % 2) as u8
            } else {
                let p = q.map(pos);
                let a = min_angle(p[0], p[1], p[2]).min(min_angle(p[0], p[2], p[3]));
                let b = min_angle(p[0], p[1], p[3]).min(min_angle(p[1], p[2], p[3]));
                u8::from(b > a)
            };
        }
        Ok(self
            .quads
            .iter()
            .zip(&diag)
            .flat_map(|(&[a, b, c, d], &g)| {
                if g == 0 {
                    [[a, b, c], [a, c, d]]
                } else {
                    [[a, b, d], [b, c, d]]
                }
            })
            .collect())
    }
}

/// The smallest interior angle of the triangle `(a, b, c)`, radians.
pub(crate) fn min_angle(a: [f64; 3], b: [f64; 3], c: [f64; 3]) -> f64 {
    let ang = |p: [f64; 3], q: [f64; 3], r: [f64; 3]| {
        let u = crate::mesh::sub(q, p);
        let v = crate::mesh::sub(r, p);
        let c = crate::mesh::dot(u, v) / (crate::mesh::norm(u) * crate::mesh::norm(v));
        c.clamp(-1.0, 1.0).acos()
    };
    ang(a, b, c).min(ang(b, c, a)).min(ang(c, a, b))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cube `[-1, 1]^3` with outward quads, its mirror map through `x = 0`.
    fn cube() -> QuadMesh<3> {
        let rows: Vec<[f64; 3]> = (0..8)
            .map(|i| {
                [
                    if i & 1 == 0 { -1.0 } else { 1.0 },
                    if i & 2 == 0 { -1.0 } else { 1.0 },
                    if i & 4 == 0 { -1.0 } else { 1.0 },
                ]
            })
            .collect();
        let quads = vec![
            [0, 2, 3, 1],
            [4, 5, 7, 6],
            [0, 1, 5, 4],
            [2, 6, 7, 3],
            [0, 4, 6, 2],
            [1, 3, 7, 5],
        ];
        let sym = (0..8).map(|i| i ^ 1).collect();
        QuadMesh { rows, quads, sym }
    }

    #[test]
    fn counts_orientation_and_mirror_are_kept() {
        let mut m = cube();
        for level in 1..4 {
            m = m.subdivide().unwrap();
            let v = m.rows.len();
            assert_eq!(m.quads.len(), 6 * 4usize.pow(level));
            assert_eq!(v, m.quads.len() + 2);
            let (edges, _) = edges_and_faces(&m.quads).unwrap();
            assert_eq!(v + m.quads.len() - edges.len(), 2);
            for i in 0..v {
                assert_eq!(m.sym[m.sym[i]], i);
                let (p, q) = (m.rows[i], m.rows[m.sym[i]]);
                assert!((p[0] + q[0]).abs() < 1e-14 && (p[1] - q[1]).abs() < 1e-14);
                assert!((p[2] - q[2]).abs() < 1e-14);
            }
            // Orientation: every directed edge appears once, its reverse once.
            let mut directed: Vec<(usize, usize)> = m
                .quads
                .iter()
                .flat_map(|q| (0..4).map(move |i| (q[i], q[(i + 1) % 4])))
                .collect();
            directed.sort_unstable();
            let n = directed.len();
            directed.dedup();
            assert_eq!(directed.len(), n);
            for &(a, b) in &directed {
                assert!(directed.binary_search(&(b, a)).is_ok());
            }
        }
    }

    /// The limit mask against the slow obvious reference: subdividing many more times, an old
    /// vertex (its index is kept) converges to its limit position.
    #[test]
    fn limit_positions_match_repeated_subdivision() {
        let m = cube().subdivide().unwrap();
        let lim = m.limit();
        let mut fine = m.clone();
        for _ in 0..6 {
            fine = fine.subdivide().unwrap();
        }
        let mut worst: f64 = 0.0;
        for v in 0..m.rows.len() {
            for d in 0..3 {
                worst = worst.max((fine.rows[v][d] - lim.rows[v][d]).abs());
            }
        }
        assert!(worst < 1e-3, "{worst}");
        // The limit position of a vertex does not depend on the level it is computed at.
        let fine_lim = fine.limit();
        for v in 0..m.rows.len() {
            for d in 0..3 {
                assert!((fine_lim.rows[v][d] - lim.rows[v][d]).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn triangulation_is_mirror_consistent() {
        let m = cube().subdivide().unwrap().subdivide().unwrap().limit();
        let t = m.triangulate().unwrap();
        assert_eq!(t.len(), 2 * m.quads.len());
        let set: std::collections::HashSet<[usize; 3]> = t
            .iter()
            .map(|f| {
                let mut s = *f;
                s.sort_unstable();
                s
            })
            .collect();
        for f in &t {
            let mut s = f.map(|v| m.sym[v]);
            s.sort_unstable();
            assert!(set.contains(&s));
        }
        // The level-0 cube has quads that are their own mirror image: refused.
        assert!(cube().triangulate().is_err());
    }
}
