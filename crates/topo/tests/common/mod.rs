//! Shared fixtures: a bumpy sphere with its graph, basis and HKS.

use tofu_geometry::descriptors::{hks, Scaling};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::shapes::bumpy_sphere;
use tofu_geometry::TriMesh;
use tofu_persistence::Graph;

pub struct Fixture {
    #[allow(dead_code)]
    pub mesh: TriMesh,
    pub graph: Graph,
    pub basis: Eigenbasis,
    pub hks: Vec<f64>,
}

pub fn fixture(subdivisions: usize, bumps: usize, seed: u64, k: usize) -> Fixture {
    let mesh = bumpy_sphere(subdivisions, bumps, seed);
    let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges()).unwrap();
    let basis = laplace_beltrami_basis(&mesh, k, &EigenOptions::default()).unwrap();
    let h = hks(&basis, &[0.01], Scaling::UnitArea).unwrap();
    let hks = h.col(0).iter().copied().collect();
    Fixture {
        mesh,
        graph,
        basis,
        hks,
    }
}
