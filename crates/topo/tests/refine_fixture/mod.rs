//! Shared fixtures of the refinement tests: a mirror-symmetric bumpy sphere (shape 1), a perturbed
//! copy of it (shape 2, same vertex order, so the ground truth `p2p_21` is the identity), their
//! bases, graphs and geodesics, and the mirror map `x -> -x` of shape 1.
#![allow(dead_code)]

use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::geodesic::HeatGeodesics;
use tofu_geometry::shapes::{icosphere, perturbed};
use tofu_geometry::TriMesh;
use tofu_persistence::Graph;

pub struct Shape {
    pub mesh: TriMesh,
    pub graph: Graph,
    pub basis: Eigenbasis,
    pub geo: HeatGeodesics,
}

impl Shape {
    pub fn new(mesh: TriMesh, k: usize) -> Shape {
        let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges()).unwrap();
        let basis = laplace_beltrami_basis(&mesh, k, &EigenOptions::default()).unwrap();
        let geo = HeatGeodesics::new(&mesh).unwrap();
        Shape {
            mesh,
            graph,
            basis,
            geo,
        }
    }
}

fn normalized(p: [f64; 3]) -> [f64; 3] {
    let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
    [p[0] / l, p[1] / l, p[2] / l]
}

/// An icosphere (its vertex set is symmetric under each coordinate flip) with smooth radial bumps
/// in mirror pairs `(x, y, z)`, `(-x, y, z)` of equal heights plus bumps on the plane `x = 0`, so
/// that `x -> -x` is its only reflection symmetry; elongated along `y` so the spectrum is not
/// degenerate.
pub fn mirror_symmetric(subdivisions: usize) -> TriMesh {
    let base = icosphere(subdivisions);
    let pairs = [
        ([0.6, 0.5, 0.62], 0.35),
        ([0.5, -0.6, 0.3], 0.25),
        ([0.3, 0.1, -0.9], 0.18),
    ];
    let mut bumps: Vec<([f64; 3], f64)> = Vec::new();
    for (d, h) in pairs {
        bumps.push((normalized(d), h));
        bumps.push((normalized([-d[0], d[1], d[2]]), h));
    }
    bumps.push((normalized([0.0, 0.9, -0.4]), 0.3));
    bumps.push((normalized([0.0, -0.3, -0.95]), 0.12));
    let v = base
        .vertices()
        .iter()
        .map(|&x| {
            let r = 1.0
                + bumps
                    .iter()
                    .map(|&(d, h)| {
                        let c = (x[0] * d[0] + x[1] * d[1] + x[2] * d[2]).clamp(-1.0, 1.0);
                        let a = c.acos() / 0.35;
                        h * (-a * a).exp()
                    })
                    .sum::<f64>();
            [r * x[0], 1.3 * r * x[1], r * x[2]]
        })
        .collect();
    TriMesh::new(v, base.faces().to_vec()).unwrap()
}

/// `sym[v]` = the vertex nearest to the mirror image `(-x, y, z)` of vertex `v`.
pub fn mirror_map(mesh: &TriMesh) -> Vec<usize> {
    let v = mesh.vertices();
    v.iter()
        .map(|p| {
            let q = [-p[0], p[1], p[2]];
            (0..v.len())
                .min_by(|&a, &b| {
                    let da: f64 = (0..3).map(|i| (v[a][i] - q[i]).powi(2)).sum();
                    let db: f64 = (0..3).map(|i| (v[b][i] - q[i]).powi(2)).sum();
                    da.total_cmp(&db)
                })
                .unwrap()
        })
        .collect()
}

pub struct Pair {
    pub s1: Shape,
    pub s2: Shape,
    pub sym1: Vec<usize>,
}

impl Pair {
    /// The pair ready for refinement with `k x k` maps.
    pub fn refine_pair(&self, k: usize) -> tofu_topo::refine::RefinePair<'_> {
        tofu_topo::refine::RefinePair::new(
            &self.s1.basis,
            &self.s1.graph,
            &self.s1.geo,
            &self.s2.basis,
            &self.s2.graph,
            &self.s2.geo,
            k,
            k,
        )
        .unwrap()
    }
}

/// Shape 1 = [`mirror_symmetric`], shape 2 = a perturbed copy (vertex noise of `0.15` mean edge
/// lengths), bases of `k` functions.
pub fn pair(subdivisions: usize, k: usize) -> Pair {
    deformed_pair(subdivisions, k, 0.0)
}

/// As [`pair`], with shape 2 also deformed non-isometrically by `(x, y, z) -> ((1 + s) x,
/// y + s x^2, (1 - s / 2) z)` (same vertex order, so the ground truth stays the identity).
pub fn deformed_pair(subdivisions: usize, k: usize, s: f64) -> Pair {
    let m1 = mirror_symmetric(subdivisions);
    let sym1 = mirror_map(&m1);
    let bent: Vec<[f64; 3]> = m1
        .vertices()
        .iter()
        .map(|&[x, y, z]| [(1.0 + s) * x, y + s * x * x, (1.0 - 0.5 * s) * z])
        .collect();
    let m2 = TriMesh::new(bent, m1.faces().to_vec()).unwrap();
    let m2 = perturbed(&m2, 0.15, 7).unwrap();
    Pair {
        s1: Shape::new(m1, k),
        s2: Shape::new(m2, k),
        sym1,
    }
}
