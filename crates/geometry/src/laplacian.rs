//! The cotangent Laplacian of a triangle mesh: the stiffness matrix `W` and the lumped mass `A`.
//!
//! With linear finite elements the Laplace-Beltrami eigenproblem `Delta phi = lambda phi` becomes
//! the generalized matrix problem `W phi = lambda A phi`, where
//!
//! * `W_ij = -(cot a_ij + cot b_ij) / 2` for an edge `ij` whose opposite angles are `a_ij` and
//!   `b_ij` (a boundary edge has one opposite angle and gets one term), `W_ii = -sum_{j != i} W_ij`,
//!   so every row sums to zero and `W` is symmetric positive semi-definite, and
//! * `A = diag(mass)` is a lumped mass matrix ([`MassKind`]).
//!
//! # Robustness
//! Real meshes have obtuse, sliver and zero-area triangles. This module
//!
//! * skips faces with a repeated vertex index and faces whose doubled area `|(b - a) x (c - a)|` is
//!   at most `4 eps l^2` (`l` the longest edge, `eps` the machine epsilon: the cross product is
//!   pure rounding there); a skipped face contributes neither to `W` nor to the mass;
//! * computes each cotangent as `dot(u, v) / |u x v|` (never through an angle);
//! * bounds the cotangents of a near-degenerate triangle by [`COT_BOUND`]: the two cotangents of its
//!   two smallest angles (always acute) are clamped to `COT_BOUND` and the third is recomputed from
//!   the identity `cot A cot B + cot B cot C + cot C cot A = 1` (valid for any triangle). Unlike
//!   clamping all three independently (which libigl-like codes do or do not do), this keeps every
//!   element matrix positive semi-definite, so `W` stays PSD with constants in its kernel. A triangle
//!   none of whose cotangents exceeds the bound is left exactly as the textbook formula has it.
//!
//! Cost: `O(m log m)` for `m` faces (a sort of the `6m` off-diagonal contributions).
// Negated comparisons are deliberate: they treat NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::mesh::{cross, dot, norm, sub};
use crate::TriMesh;
use faer::sparse::{SparseColMat, SymbolicSparseColMat};

/// The bound on `|cot|` used for near-degenerate triangles (see the module documentation). It
/// corresponds to an angle of about `1e-5` rad (0.0006 degrees).
pub const COT_BOUND: f64 = 1e5;

/// How the lumped mass of a vertex is computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum MassKind {
    /// A third of the area of every incident face.
    #[default]
    Barycentric,
    /// The mixed Voronoi area of Meyer, Desbrun, Schroeder and Barr (2003): in a non-obtuse
    /// triangle a vertex gets its Voronoi region `(|e_ij|^2 cot k + |e_ik|^2 cot j) / 8`; in an
    /// obtuse triangle the obtuse vertex gets half the area and the other two a quarter each.
    VoronoiMixed,
}

/// Per-face geometry shared by the stiffness and the mass.
struct FaceGeometry {
    /// Twice the area.
    double_area: f64,
    /// Cotangent of the angle at each corner, as given by the formula (unclamped).
    cot: [f64; 3],
    /// Squared length of the edge opposite each corner.
    opposite_sq: [f64; 3],
}

/// Whether the Laplacian — and everything built on the same faces (mass, heat geodesics) — skips
/// face `f`: it repeats a vertex, or twice its area is at most `4 eps` times its longest squared edge
/// (zero area up to rounding). The single rule every operator on faces follows.
pub fn is_skipped_face(mesh: &TriMesh, f: [usize; 3]) -> bool {
    if f[0] == f[1] || f[1] == f[2] || f[0] == f[2] {
        return true;
    }
    let p = f.map(|i| mesh.vertices()[i]);
    let e = [sub(p[2], p[1]), sub(p[0], p[2]), sub(p[1], p[0])];
    let longest = dot(e[0], e[0]).max(dot(e[1], e[1])).max(dot(e[2], e[2]));
    let double_area = norm(cross(e[2], e[1]));
    !(double_area > 4.0 * f64::EPSILON * longest)
}

/// The geometry of face `f`, or `None` if it is skipped ([`is_skipped_face`]).
fn face_geometry(mesh: &TriMesh, f: [usize; 3]) -> Option<FaceGeometry> {
    if is_skipped_face(mesh, f) {
        return None;
    }
    let p = f.map(|i| mesh.vertices()[i]);
    // Edge opposite corner c goes from corner c+1 to corner c+2.
    let e = [sub(p[2], p[1]), sub(p[0], p[2]), sub(p[1], p[0])];
    let opposite_sq = [dot(e[0], e[0]), dot(e[1], e[1]), dot(e[2], e[2])];
    let double_area = norm(cross(e[2], e[1]));
    // cot at corner c = dot(u, v) / |u x v| with u, v the edges leaving c.
    let mut cot = [0.0; 3];
    for (c, slot) in cot.iter_mut().enumerate() {
        let u = sub(p[(c + 1) % 3], p[c]);
        let v = sub(p[(c + 2) % 3], p[c]);
        *slot = dot(u, v) / double_area;
    }
    Some(FaceGeometry {
        double_area,
        cot,
        opposite_sq,
    })
}

/// Cotangents bounded as described in the module documentation.
fn robust_cotangents(cot: [f64; 3], opposite_sq: [f64; 3]) -> [f64; 3] {
    // The largest angle is opposite the longest edge; the other two are acute.
    let big = if opposite_sq[0] >= opposite_sq[1] && opposite_sq[0] >= opposite_sq[2] {
        0
    } else if opposite_sq[1] >= opposite_sq[2] {
        1
    } else {
        2
    };
    let (i, j) = ((big + 1) % 3, (big + 2) % 3);
    if cot[i].abs() <= COT_BOUND && cot[j].abs() <= COT_BOUND && cot[big].abs() <= COT_BOUND {
        return cot;
    }
    let p = cot[i].clamp(0.0, COT_BOUND);
    let q = cot[j].clamp(0.0, COT_BOUND);
    let mut out = [0.0; 3];
    out[i] = p;
    out[j] = q;
    out[big] = if p + q > 0.0 {
        (1.0 - p * q) / (p + q)
    } else {
        0.0
    };
    out
}

/// The cotangent stiffness matrix `W` (`n x n`, symmetric positive semi-definite, rows summing to
/// zero): `W_ij = -(cot a_ij + cot b_ij) / 2` over the one or two faces containing edge `ij`,
/// `W_ii = -sum_{j != i} W_ij`. The diagonal is always stored (also for vertices in no face, where
/// it is 0), so `W - sigma A` has the same pattern.
///
/// Degenerate faces are skipped and cotangents bounded as in the module documentation.
/// `W_ij` and `W_ji` are bit-identical. Cost `O(m log m)`.
pub fn cotangent_stiffness(mesh: &TriMesh) -> SparseColMat<usize, f64> {
    let n = mesh.n_vertices();
    // (col, row, value) off-diagonal contributions.
    let mut entries: Vec<(usize, usize, f64)> = Vec::with_capacity(6 * mesh.n_faces());
    for &f in mesh.faces() {
        let Some(g) = face_geometry(mesh, f) else {
            continue;
        };
        let cot = robust_cotangents(g.cot, g.opposite_sq);
        for c in 0..3 {
            let (a, b) = (f[(c + 1) % 3], f[(c + 2) % 3]);
            let w = -0.5 * cot[c];
            entries.push((a, b, w));
            entries.push((b, a, w));
        }
    }
    // Stable sort: duplicates are summed in face order, identically for (i, j) and (j, i).
    entries.sort_by_key(|&(c, r, _)| (c, r));
    let mut col_ptr = Vec::with_capacity(n + 1);
    let mut row_idx = Vec::with_capacity(entries.len() + n);
    let mut values = Vec::with_capacity(entries.len() + n);
    col_ptr.push(0usize);
    let mut k = 0;
    for col in 0..n {
        let start = row_idx.len();
        let mut diag_pos = None;
        let mut off_sum = 0.0;
        while k < entries.len() && entries[k].0 == col {
            let row = entries[k].1;
            let mut v = 0.0;
            while k < entries.len() && entries[k].0 == col && entries[k].1 == row {
                v += entries[k].2;
                k += 1;
            }
            if diag_pos.is_none() && row > col {
                diag_pos = Some(row_idx.len());
                row_idx.push(col);
                values.push(0.0);
            }
            row_idx.push(row);
            values.push(v);
            off_sum += v;
        }
        let d = match diag_pos {
            Some(d) => d,
            None => {
                row_idx.push(col);
                values.push(0.0);
                row_idx.len() - 1
            }
        };
        values[d] = -off_sum;
        debug_assert!(row_idx[start..].windows(2).all(|w| w[0] < w[1]));
        col_ptr.push(row_idx.len());
    }
    let symbolic = SymbolicSparseColMat::new_checked(n, n, col_ptr, None, row_idx);
    SparseColMat::new(symbolic, values)
}

/// The lumped mass `diag(A)` (length `n`, entries >= 0) of the given kind. Degenerate faces (see the
/// module documentation) contribute nothing, so a vertex in no non-degenerate face has mass 0. Both
/// kinds sum to the total area of the non-degenerate faces. Cost `O(m)`.
pub fn lumped_mass(mesh: &TriMesh, kind: MassKind) -> Vec<f64> {
    let mut mass = vec![0.0; mesh.n_vertices()];
    for &f in mesh.faces() {
        let Some(g) = face_geometry(mesh, f) else {
            continue;
        };
        let area = 0.5 * g.double_area;
        match kind {
            MassKind::Barycentric => {
                for &v in &f {
                    mass[v] += area / 3.0;
                }
            }
            MassKind::VoronoiMixed => {
                let obtuse = (0..3).find(|&c| g.cot[c] < 0.0);
                match obtuse {
                    None => {
                        for c in 0..3 {
                            // Corner c: edges to c+1 (opposite c+2) and to c+2 (opposite c+1).
                            let (c1, c2) = ((c + 1) % 3, (c + 2) % 3);
                            mass[f[c]] += (g.opposite_sq[c2] * g.cot[c2]
                                + g.opposite_sq[c1] * g.cot[c1])
                                / 8.0;
                        }
                    }
                    Some(o) => {
                        for c in 0..3 {
                            mass[f[c]] += if c == o { area / 2.0 } else { area / 4.0 };
                        }
                    }
                }
            }
        }
    }
    mass
}

#[cfg(test)]
#[allow(clippy::needless_range_loop)]
mod tests {
    use super::*;

    fn tri(p: [[f64; 3]; 3]) -> TriMesh {
        TriMesh::new(p.to_vec(), vec![[0, 1, 2]]).unwrap()
    }

    fn dense(w: &SparseColMat<usize, f64>) -> Vec<Vec<f64>> {
        let n = w.nrows();
        let mut d = vec![vec![0.0; n]; n];
        for j in 0..n {
            for (i, v) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter().copied()) {
                d[i][j] += v;
            }
        }
        d
    }

    #[test]
    fn right_triangle_has_the_textbook_weights() {
        // Right angle at vertex 0: cot = 0 there, cot 45 degrees = 1 at the other two.
        let m = tri([[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]]);
        let d = dense(&cotangent_stiffness(&m));
        assert!((d[0][1] + 0.5).abs() < 1e-15);
        assert!((d[0][2] + 0.5).abs() < 1e-15);
        assert!(d[1][2].abs() < 1e-15);
        assert!((d[0][0] - 1.0).abs() < 1e-15);
        let b = lumped_mass(&m, MassKind::Barycentric);
        let v = lumped_mass(&m, MassKind::VoronoiMixed);
        assert!(b.iter().all(|&x| (x - 1.0 / 6.0).abs() < 1e-15));
        // Right triangle: circumcentre on the hypotenuse, right-angle vertex gets a quarter + a quarter.
        assert!((v[0] - 0.25).abs() < 1e-15, "{v:?}");
        assert!((v[1] - 0.125).abs() < 1e-15 && (v[2] - 0.125).abs() < 1e-15);
    }

    #[test]
    fn obtuse_triangle_uses_the_obtuse_rule() {
        let m = tri([[0., 0., 0.], [1., 0., 0.], [-0.5, 0.1, 0.]]);
        let v = lumped_mass(&m, MassKind::VoronoiMixed);
        let area = m.area();
        assert!((v[0] - area / 2.0).abs() < 1e-15);
        assert!((v[1] - area / 4.0).abs() < 1e-15);
        assert!((v.iter().sum::<f64>() - area).abs() < 1e-15);
    }

    #[test]
    fn degenerate_faces_are_skipped_and_slivers_stay_psd() {
        // Repeated index and collinear faces contribute nothing.
        let m = TriMesh::new(
            vec![[0., 0., 0.], [1., 0., 0.], [2., 0., 0.]],
            vec![[0, 1, 2], [0, 0, 1]],
        )
        .unwrap();
        let w = cotangent_stiffness(&m);
        assert!(w.val().iter().all(|&x| x == 0.0));
        assert!(lumped_mass(&m, MassKind::Barycentric)
            .iter()
            .all(|&x| x == 0.0));
        // A needle: one angle near pi, two tiny ones beyond the bound.
        let m = tri([[0., 0., 0.], [1., 0., 0.], [0.5, 1e-7, 0.]]);
        let d = dense(&cotangent_stiffness(&m));
        assert!(d.iter().flatten().all(|x| x.is_finite()));
        // The element matrix is PSD: w01 w12 + w12 w20 + w20 w01 >= 0 for the edge weights.
        let (a, b, c) = (-d[0][1], -d[1][2], -d[2][0]);
        assert!(a * b + b * c + c * a >= -1e-6 * (a * a + b * b + c * c));
        assert!(a.abs().max(b.abs()).max(c.abs()) <= COT_BOUND);
    }
}
