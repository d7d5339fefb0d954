//! The heat method for geodesic distance (Crane, Weischedel, Wardetzky 2013).
//!
//! With `W` the cotangent stiffness matrix (symmetric positive semi-definite, see
//! [`crate::laplacian`]), `A` the lumped mass and `t = m h^2` (`h` the mean length of the edges of
//! the non-degenerate faces, `m` the time factor, 1 by default), the distance from a vertex `s` is computed in three steps:
//!
//! 1. **heat flow** for time `t` by one backward-Euler step: solve `(A + t W) u = delta_s`;
//! 2. **normalised gradient** on every face `f`: `X_f = -grad u / |grad u|` (zero where the
//!    gradient vanishes), with `grad u = sum_i u_i grad phi_i` and, for the hat function `phi_i`,
//!    `grad phi_i = N x e_i / (2 area_f)` (`e_i` the edge opposite corner `i`, counter-clockwise,
//!    `N` the unit normal);
//! 3. **Poisson** problem `min int |grad phi - X|^2`, whose Euler-Lagrange equation is
//!    `W phi = b` with the integrated divergence `b_i = sum_f area_f X_f . grad phi_i =
//!    sum_f X_f . (N x e_i) / 2`; then `phi` is shifted so that `phi(s) = 0`.
//!
//! `W` is singular (constants on every connected component are in its kernel). It is made definite
//! by **pinning one vertex per component** with a rank-one diagonal update: `W + W_pp e_p e_p^T`
//! for the smallest vertex `p` of each component. Since `sum_i b_i = 0` on every component, the
//! solution of the updated system is exactly the solution of `W phi = b` with `phi(p) = 0`, and the
//! constant is then removed by the shift. Unlike the regularisation `W + eps A`, this perturbs no
//! eigenmode and keeps the condition number that of the Dirichlet problem; unlike deleting the
//! pinned row and column, it keeps `W`'s sparsity pattern, so `A + t W` and the pinned `W` share
//! one symbolic (AMD-ordered) Cholesky analysis. Both numeric factorisations are computed once in
//! [`HeatGeodesics::new`]; every source then costs two pairs of triangular solves and two `O(m)`
//! passes over the faces.
//!
//! # Conventions and edge cases
//! * Faces skipped by the Laplacian (repeated index, or doubled area at most `4 eps l^2`) are skipped
//!   here too. Connected components are those of the remaining faces: a vertex in another
//!   component than the source is at distance `+inf`; a vertex in no remaining face is a component
//!   of its own (its rows of both matrices are replaced by the identity).
//! * Heat-method distances can come out slightly negative next to the source; they are clamped to 0,
//!   so every returned distance is `>= 0`, exactly 0 at the source.
//! * The heat method is not exactly symmetric: `d(a, b)` and `d(b, a)` differ by the discretisation
//!   error (about 1% of the distance on FAUST-like meshes).
//! * Accuracy (measured; `tests/geodesic_heat.rs`, `bench/geodesic.py`): against great circles on
//!   the unit `icosphere(5)` (10242 vertices), over vertices at angle `[0.1, pi - 0.1]` from the
//!   source, the mean relative error is 0.68-0.85% with `t = h^2` (max 6.3%, at the inner margin),
//!   0.55% with `t = 2 h^2` and 0.89% with `t = h^2 / 2`; 1.08% on `icosphere(4)`. On a flat
//!   41 x 41 grid it is 1.8% (boundaries). A smaller `t` sharpens the field near the source but
//!   follows the mesh's anisotropy more; a larger `t` smooths it (too short and too round near the
//!   cut locus); the Voronoi mixed mass changes these figures by less than 0.01%.
//!   On FAUST `tr_reg_000` the distances equal a scipy implementation of the same formulas with an
//!   exactly pinned Poisson solve to `7e-13` of the diameter, and differ from potpourri3d's
//!   (geometry-central, `use_robust=False`) by 0.14% mean, 0.4% max, which is geometry-central's
//!   `W + 1e-6 I` regularisation of the Poisson matrix (reproduced by scipy to `1e-13`).
//! * Determinism: the blocked multi-source solves group sources in fixed blocks of
//!   8 in input order, so results do not depend on the number of threads. A source
//!   solved alone may differ from the same source solved in a block in the last bits.

use crate::laplacian::{cotangent_stiffness, lumped_mass, MassKind};
use crate::mesh::{cross, dot, norm, sub};
use crate::{GeometryError, TriMesh};
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par, Side};
use rayon::prelude::*;

/// How many sources are solved together as the columns of one right-hand side. Blocking amortises
/// reading the Cholesky factors over several sources; blocks run in parallel.
const SOURCE_BLOCK: usize = 8;

/// Options of [`HeatGeodesics::with_options`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HeatOptions {
    /// `m` in the diffusion time `t = m h^2` (`h` the mean edge length). Default 1, the value
    /// recommended by Crane et al.
    pub time_factor: f64,
    /// The lumped mass `A` of the heat step. Default [`MassKind::Barycentric`].
    pub mass: MassKind,
}

impl Default for HeatOptions {
    fn default() -> Self {
        HeatOptions {
            time_factor: 1.0,
            mass: MassKind::Barycentric,
        }
    }
}

/// A kept (non-degenerate) face with its hat-function gradients times twice its area.
#[derive(Clone, Debug)]
struct Face {
    v: [usize; 3],
    /// `N x e_i = 2 area grad phi_i` for corner `i`.
    g: [[f64; 3]; 3],
}

/// A sparse `LL^T` factorisation sharing its symbolic analysis with the other one.
#[derive(Debug)]
struct Numeric {
    values: Vec<f64>,
}

/// Geodesic distances on one mesh by the heat method, with both factorisations cached.
///
/// See the [module documentation](crate::geodesic::heat) for the formulas. Build once with [`HeatGeodesics::new`]
/// (cost: two sparse Cholesky factorisations, `O(m log m)` assembly), then query any number of
/// sources; the struct is `Send + Sync` and the queries take `&self`.
///
/// ```
/// use tofu_geometry::{geodesic::HeatGeodesics, shapes::icosphere};
/// let sphere = icosphere(3);
/// let geo = HeatGeodesics::new(&sphere).unwrap();
/// let d = geo.distance_from(0).unwrap();
/// assert_eq!(d[0], 0.0);
/// // The antipode of a vertex of a unit sphere is about pi away.
/// let far = d.iter().cloned().fold(0.0, f64::max);
/// assert!((far - std::f64::consts::PI).abs() < 0.1);
/// ```
#[derive(Debug)]
pub struct HeatGeodesics {
    n: usize,
    time: f64,
    options: HeatOptions,
    faces: Vec<Face>,
    /// Component of every vertex (over kept faces), numbered by smallest vertex.
    component: Vec<usize>,
    symbolic: SymbolicCholesky<usize>,
    heat: Numeric,
    poisson: Numeric,
}

impl HeatGeodesics {
    /// The solver with the default options (`t = h^2`, barycentric mass).
    ///
    /// # Errors
    /// [`GeometryError::Numerical`] if a factorisation fails (which a mesh accepted by
    /// [`TriMesh::new`] should not cause).
    pub fn new(mesh: &TriMesh) -> Result<HeatGeodesics, GeometryError> {
        Self::with_options(mesh, HeatOptions::default())
    }

    /// The solver with diffusion time `t = m h^2`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `m` is not finite and positive; as [`HeatGeodesics::new`].
    pub fn with_time_factor(mesh: &TriMesh, m: f64) -> Result<HeatGeodesics, GeometryError> {
        Self::with_options(
            mesh,
            HeatOptions {
                time_factor: m,
                ..HeatOptions::default()
            },
        )
    }

    /// The solver with the given options.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `options.time_factor` is not finite and positive;
    /// [`GeometryError::Numerical`] if a factorisation fails.
    pub fn with_options(
        mesh: &TriMesh,
        options: HeatOptions,
    ) -> Result<HeatGeodesics, GeometryError> {
        let m = options.time_factor;
        if !(m.is_finite() && m > 0.0) {
            return Err(GeometryError::InvalidArgument(format!(
                "heat-method time factor must be finite and positive, got {m}"
            )));
        }
        let n = mesh.n_vertices();
        let faces = kept_faces(mesh);
        let component = components(n, &faces);
        let h = mean_edge_length(mesh, &faces);
        let time = m * h * h;
        let w = cotangent_stiffness(mesh);
        let mass = lumped_mass(mesh, options.mass);
        // The pinned vertex of each component: its smallest vertex.
        let mut pinned = vec![false; n];
        let mut seen = vec![false; n];
        for v in 0..n {
            let c = component[v];
            if !seen[c] {
                seen[c] = true;
                pinned[v] = true;
            }
        }
        let heat_values = matrix_values(&w, |i, j, wij| {
            if i != j {
                time * wij
            } else if mass[i] > 0.0 {
                mass[i] + time * wij
            } else {
                1.0
            }
        });
        let poisson_values = matrix_values(&w, |i, j, wij| {
            if i != j {
                wij
            } else if wij > 0.0 {
                if pinned[i] {
                    2.0 * wij
                } else {
                    wij
                }
            } else {
                1.0
            }
        });
        let symbolic = factorize_symbolic_cholesky(
            w.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            Default::default(),
        )
        .map_err(|e| GeometryError::Numerical(format!("symbolic Cholesky failed: {e:?}")))?;
        let heat = factor(&symbolic, &w, heat_values, "A + t W")?;
        let poisson = factor(&symbolic, &w, poisson_values, "pinned W")?;
        Ok(HeatGeodesics {
            n,
            time,
            options,
            faces,
            component,
            symbolic,
            heat,
            poisson,
        })
    }

    /// Number of vertices `n` of the mesh.
    pub fn n_vertices(&self) -> usize {
        self.n
    }

    /// The diffusion time `t = m h^2`.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The options the solver was built with.
    pub fn options(&self) -> HeatOptions {
        self.options
    }

    /// Heat-method distances from `source` to every vertex (length `n`, `>= 0`, 0 at `source`,
    /// `+inf` in other connected components). Cost: two pairs of sparse triangular solves and two
    /// `O(m)` passes.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `source >= n`.
    pub fn distance_from(&self, source: usize) -> Result<Vec<f64>, GeometryError> {
        self.check_sources(&[source])?;
        Ok(self.solve_block(&[source]))
    }

    /// One distance field per source (`sources.len()` vectors of length `n`), computed in parallel
    /// over blocks of sources. The output is the same whatever the number of threads.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] naming the first source `>= n`.
    pub fn distances_from(&self, sources: &[usize]) -> Result<Vec<Vec<f64>>, GeometryError> {
        self.check_sources(sources)?;
        Ok(sources
            .par_chunks(SOURCE_BLOCK)
            .flat_map_iter(|block| {
                let d = self.solve_block(block);
                d.chunks_exact(self.n)
                    .map(<[f64]>::to_vec)
                    .collect::<Vec<_>>()
            })
            .collect())
    }

    /// The distance of every pair, `out[k] = d(a_k, b_k)`, computing each needed distance field
    /// once. The heat method is not exactly symmetric, so a side is chosen: if the pairs have fewer
    /// distinct second vertices than first vertices, the fields are computed from the second
    /// vertices and `out[k] = d(b_k, a_k)`; otherwise from the first. The choice depends only on
    /// the pairs, so the output is deterministic. Memory stays `O(n)` per thread (fields are
    /// computed in blocks and discarded once read). Cost: one source per distinct vertex of the
    /// chosen side.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] naming the first pair with a vertex `>= n`.
    pub fn distances_between(&self, pairs: &[(usize, usize)]) -> Result<Vec<f64>, GeometryError> {
        if let Some((k, &(a, b))) = pairs
            .iter()
            .enumerate()
            .find(|(_, &(a, b))| a >= self.n || b >= self.n)
        {
            return Err(GeometryError::InvalidArgument(format!(
                "pair {k} ({a}, {b}) has a vertex >= {} (the number of vertices)",
                self.n
            )));
        }
        let distinct = |side: &dyn Fn(&(usize, usize)) -> usize| {
            let mut seen = vec![false; self.n];
            pairs
                .iter()
                .filter(|p| !std::mem::replace(&mut seen[side(p)], true))
                .count()
        };
        let from_second = distinct(&|p| p.1) < distinct(&|p| p.0);
        // (source, target, pair index), grouped by source.
        let mut queries: Vec<(usize, usize, usize)> = pairs
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| if from_second { (b, a, k) } else { (a, b, k) })
            .collect();
        queries.sort_unstable();
        // Ranges of `queries` sharing a source.
        let mut groups: Vec<(usize, std::ops::Range<usize>)> = Vec::new();
        let mut start = 0;
        for i in 1..=queries.len() {
            if i == queries.len() || queries[i].0 != queries[start].0 {
                groups.push((queries[start].0, start..i));
                start = i;
            }
        }
        let values: Vec<Vec<(usize, f64)>> = groups
            .par_chunks(SOURCE_BLOCK)
            .map(|block| {
                let sources: Vec<usize> = block.iter().map(|g| g.0).collect();
                let d = self.solve_block(&sources);
                let mut out = Vec::new();
                for (j, (_, range)) in block.iter().enumerate() {
                    for &(_, target, k) in &queries[range.clone()] {
                        out.push((k, d[j * self.n + target]));
                    }
                }
                out
            })
            .collect();
        let mut out = vec![0.0; pairs.len()];
        for (k, v) in values.into_iter().flatten() {
            out[k] = v;
        }
        Ok(out)
    }

    fn check_sources(&self, sources: &[usize]) -> Result<(), GeometryError> {
        match sources.iter().enumerate().find(|(_, &s)| s >= self.n) {
            Some((k, &s)) => Err(GeometryError::InvalidArgument(format!(
                "source {k} is vertex {s}, but the mesh has {} vertices",
                self.n
            ))),
            None => Ok(()),
        }
    }

    /// `n x k` distances from `sources` (all `< n`), column-major (column `j` is
    /// `out[j n..(j + 1) n]`), solved as one block, sequentially.
    fn solve_block(&self, sources: &[usize]) -> Vec<f64> {
        let (n, k) = (self.n, sources.len());
        let mut u = vec![0.0; n * k];
        for (j, &s) in sources.iter().enumerate() {
            u[j * n + s] = 1.0;
        }
        self.solve(
            &self.heat,
            MatMut::from_column_major_slice_mut(&mut u, n, k),
        );
        let mut phi = vec![0.0; n * k];
        for (uc, b) in u.chunks_exact(n).zip(phi.chunks_exact_mut(n)) {
            for f in &self.faces {
                let [a0, a1, a2] = f.v.map(|v| uc[v]);
                let grad: [f64; 3] =
                    std::array::from_fn(|d| a0 * f.g[0][d] + a1 * f.g[1][d] + a2 * f.g[2][d]);
                let Some(x) = unit_negated(grad) else {
                    continue;
                };
                for c in 0..3 {
                    b[f.v[c]] += 0.5 * dot(x, f.g[c]);
                }
            }
        }
        self.solve(
            &self.poisson,
            MatMut::from_column_major_slice_mut(&mut phi, n, k),
        );
        for (col, &s) in phi.chunks_exact_mut(n).zip(sources) {
            let origin = col[s];
            let cs = self.component[s];
            for (x, &c) in col.iter_mut().zip(&self.component) {
                *x = if c != cs {
                    f64::INFINITY
                } else {
                    (*x - origin).max(0.0)
                };
            }
        }
        phi
    }

    fn solve(&self, numeric: &Numeric, rhs: MatMut<'_, f64>) {
        let mut buf = MemBuffer::new(
            self.symbolic
                .solve_in_place_scratch::<f64>(rhs.ncols(), Par::Seq),
        );
        LltRef::new(&self.symbolic, &numeric.values).solve_in_place_with_conj(
            Conj::No,
            rhs,
            Par::Seq,
            MemStack::new(&mut buf),
        );
    }
}

/// Heat-method distances from `source` on `mesh` with the default options: a one-shot
/// [`HeatGeodesics::new`] followed by [`HeatGeodesics::distance_from`]. Build the solver once
/// instead when querying several sources.
///
/// # Errors
/// As [`HeatGeodesics::new`] and [`HeatGeodesics::distance_from`].
pub fn geodesic_distances(mesh: &TriMesh, source: usize) -> Result<Vec<f64>, GeometryError> {
    if source >= mesh.n_vertices() {
        return Err(GeometryError::InvalidArgument(format!(
            "source is vertex {source}, but the mesh has {} vertices",
            mesh.n_vertices()
        )));
    }
    HeatGeodesics::new(mesh)?.distance_from(source)
}

/// `-g / |g|`, or `None` if `g` is zero or not finite. The norm is computed after scaling by the
/// largest component, so tiny gradients far from the source (heat `~1e-200`, even subnormal) do
/// not underflow.
fn unit_negated(g: [f64; 3]) -> Option<[f64; 3]> {
    let s = g[0].abs().max(g[1].abs()).max(g[2].abs());
    if !(s > 0.0 && g.iter().all(|c| c.is_finite())) {
        return None;
    }
    // 1 / s overflows for a subnormal s: divide there.
    let q = if s >= f64::MIN_POSITIVE {
        let inv = 1.0 / s;
        [g[0] * inv, g[1] * inv, g[2] * inv]
    } else {
        [g[0] / s, g[1] / s, g[2] / s]
    };
    let r = -1.0 / norm(q);
    Some([q[0] * r, q[1] * r, q[2] * r])
}

/// The faces the Laplacian keeps ([`crate::laplacian::is_skipped_face`]) with `N x e_i` per corner.
fn kept_faces(mesh: &TriMesh) -> Vec<Face> {
    let p = mesh.vertices();
    mesh.faces()
        .iter()
        .filter_map(|&f| {
            if crate::laplacian::is_skipped_face(mesh, f) {
                return None;
            }
            let q = f.map(|i| p[i]);
            // Edge opposite corner c, counter-clockwise: from corner c+1 to corner c+2.
            let e = [sub(q[2], q[1]), sub(q[0], q[2]), sub(q[1], q[0])];
            let nrm = cross(e[2], sub(q[2], q[0]));
            let double_area = norm(nrm);
            let unit = [
                nrm[0] / double_area,
                nrm[1] / double_area,
                nrm[2] / double_area,
            ];
            Some(Face {
                v: f,
                g: e.map(|ei| cross(unit, ei)),
            })
        })
        .collect()
}

/// Mean length of the edges of the kept faces (0 if there is none), so that a degenerate face
/// with a long edge does not change the diffusion time.
fn mean_edge_length(mesh: &TriMesh, faces: &[Face]) -> f64 {
    let mut e: Vec<[usize; 2]> = faces
        .iter()
        .flat_map(|f| {
            let [a, b, c] = f.v;
            [[a, b], [b, c], [c, a]]
        })
        .map(|[a, b]| if a < b { [a, b] } else { [b, a] })
        .collect();
    e.sort_unstable();
    e.dedup();
    if e.is_empty() {
        return 0.0;
    }
    let p = mesh.vertices();
    e.iter().map(|&[a, b]| norm(sub(p[a], p[b]))).sum::<f64>() / e.len() as f64
}

/// Connected components of the vertices under the kept faces, numbered by smallest vertex.
fn components(n: usize, faces: &[Face]) -> Vec<usize> {
    let mut parent: Vec<usize> = (0..n).collect();
    fn find(parent: &mut [usize], mut x: usize) -> usize {
        while parent[x] != x {
            parent[x] = parent[parent[x]];
            x = parent[x];
        }
        x
    }
    for f in faces {
        for c in 1..3 {
            let (a, b) = (find(&mut parent, f.v[0]), find(&mut parent, f.v[c]));
            if a != b {
                parent[a.max(b)] = a.min(b);
            }
        }
    }
    let mut label = vec![usize::MAX; n];
    let mut out = Vec::with_capacity(n);
    let mut count = 0;
    for v in 0..n {
        let r = find(&mut parent, v);
        if label[r] == usize::MAX {
            label[r] = count;
            count += 1;
        }
        out.push(label[r]);
    }
    out
}

/// The values of a matrix with `w`'s pattern, entry `(i, j)` given by `value(i, j, w_ij)`.
fn matrix_values(
    w: &SparseColMat<usize, f64>,
    value: impl Fn(usize, usize, f64) -> f64,
) -> Vec<f64> {
    let mut out = Vec::with_capacity(w.val().len());
    for j in 0..w.ncols() {
        for (i, &wij) in w.row_idx_of_col(j).zip(w.val_of_col(j)) {
            out.push(value(i, j, wij));
        }
    }
    out
}

fn factor(
    symbolic: &SymbolicCholesky<usize>,
    w: &SparseColMat<usize, f64>,
    values: Vec<f64>,
    what: &str,
) -> Result<Numeric, GeometryError> {
    let (n, pattern) = (w.nrows(), w.symbolic());
    let m = SparseColMat::new(
        SymbolicSparseColMat::new_checked(
            n,
            n,
            pattern.col_ptr().to_vec(),
            None,
            pattern.row_idx().to_vec(),
        ),
        values,
    );
    let l = crate::cholesky::numeric_llt(symbolic, m.as_ref(), faer::get_global_parallelism())
        .map_err(|e| {
            GeometryError::Numerical(format!(
                "heat method: {what} is not numerically positive definite ({e})"
            ))
        })?;
    Ok(Numeric { values: l })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::shapes::icosphere;

    /// The hat gradients `N x e_i / (2 area)` of a right triangle are those of `1 - x - y`, `x`, `y`.
    #[test]
    fn hat_gradients_are_textbook() {
        let m = TriMesh::new(
            vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.]],
            vec![[0, 1, 2]],
        )
        .unwrap();
        let f = &kept_faces(&m)[0];
        // 2 area = 1.
        assert_eq!(f.g[0], [-1., -1., 0.]);
        assert_eq!(f.g[1], [1., 0., 0.]);
        assert_eq!(f.g[2], [0., 1., 0.]);
    }

    #[test]
    fn unit_negated_handles_tiny_zero_and_non_finite_gradients() {
        let x = unit_negated([3e-310, -4e-310, 0.0]).unwrap();
        assert!((x[0] + 0.6).abs() < 1e-12 && (x[1] - 0.8).abs() < 1e-12 && x[2] == 0.0);
        let y = unit_negated([3e-200, -4e-200, 0.0]).unwrap();
        assert!((y[0] + 0.6).abs() < 1e-15 && (y[1] - 0.8).abs() < 1e-15);
        assert!(unit_negated([0.0; 3]).is_none());
        assert!(unit_negated([f64::NAN, 1.0, 0.0]).is_none());
        assert!(unit_negated([f64::INFINITY, 1.0, 0.0]).is_none());
    }

    #[test]
    fn divergence_of_each_component_sums_to_zero() {
        // sum_i g_i = 0 per face, so the Poisson right-hand side has zero sum, as the pinning needs.
        let m = icosphere(2);
        for f in kept_faces(&m) {
            for d in 0..3 {
                assert!((f.g[0][d] + f.g[1][d] + f.g[2][d]).abs() < 1e-15);
            }
        }
    }
}
