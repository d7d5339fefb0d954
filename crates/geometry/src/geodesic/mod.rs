//! Geodesic distances on triangle meshes: approximate ones by the heat method, and what is built on
//! them (farthest-point sampling and geodesic Voronoi regions); exact polyhedral ones by window
//! propagation, with early termination for distances between nearby vertices.
//!
//! | item | computes | cost |
//! |---|---|---|
//! | [`HeatGeodesics::new`] | two sparse Cholesky factorisations, once per mesh | `O(m log m)` assembly + the factorisations |
//! | [`HeatGeodesics::distance_from`] | `n` distances from one vertex | two pairs of triangular solves + `O(m)` |
//! | [`HeatGeodesics::distances_from`] | one field per source, in parallel | as `distance_from` per source, in blocks of 8 sources |
//! | [`HeatGeodesics::distances_between`] | `d(a_k, b_k)` for many pairs, each needed source once | as above per distinct source |
//! | [`geodesic_distances`] | one-shot `distance_from` | factorisation + one source |
//! | [`farthest_point_sampling`] | `k` well-spread vertices | `k` sources |
//! | [`voronoi_regions`] | nearest seed of every vertex | one source per seed |
//! | [`ExactGeodesics::new`] | halfedges, face layouts, vertex fans and angle sums, once per mesh | `O(m log m)` |
//! | [`ExactGeodesics::distance_from`] | `n` exact polyhedral distances from one vertex | window propagation, `O(W)` for `W` windows |
//! | [`ExactGeodesics::distances_to`] | exact distances to a few targets, stopping when they are final | the geodesic ball reaching the farthest target |
//! | [`ExactGeodesics::distances_between`] | exact `d(a_k, b_k)`, one early-terminated query per distinct source, in parallel | the geodesic ball of each source's farthest target |
//! | [`exact_geodesic_distances`] | one-shot exact `distance_from` | setup + one source |
//!
//! The style is geometry-central's: a solver struct caching its factorisations next to a one-shot
//! free function. The heat method is written here rather than taken from a crate because no
//! maintained Rust crate implements it on top of faer's sparse Cholesky (the factorisation itself
//! is faer's).
//!
//! The formulas, the handling of the singular Poisson matrix and the measured accuracy are in
//! [`heat`]; the exact algorithm (improved Chen-Han with exact pruning rules and a bucket
//! queue), its robustness rules and why it was chosen over MMP and VTP are in [`exact`]. Units:
//! distances are in the units of the vertex coordinates. Timings on a FAUST mesh are in
//! `docs/experiments/2026-12-18-from-rustdoc.md`.

pub mod exact;
pub mod heat;
pub mod sampling;

pub use exact::{exact_geodesic_distances, ExactGeodesics, ExactStats};

use crate::GeometryError;

/// A solver of distances between pairs of vertices of one mesh, exact ([`ExactGeodesics`]) or
/// approximate ([`HeatGeodesics`]): what the evaluation of point maps needs.
pub trait GeodesicDistances: Sync {
    /// Number of vertices of the mesh.
    fn n_vertices(&self) -> usize;
    /// `d(a_k, b_k)` for every pair, each needed source once.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if a vertex is out of range.
    fn distances_between(&self, pairs: &[(usize, usize)]) -> Result<Vec<f64>, GeometryError>;
}

impl GeodesicDistances for HeatGeodesics {
    fn n_vertices(&self) -> usize {
        HeatGeodesics::n_vertices(self)
    }
    fn distances_between(&self, pairs: &[(usize, usize)]) -> Result<Vec<f64>, GeometryError> {
        HeatGeodesics::distances_between(self, pairs)
    }
}

impl GeodesicDistances for ExactGeodesics {
    fn n_vertices(&self) -> usize {
        ExactGeodesics::n_vertices(self)
    }
    fn distances_between(&self, pairs: &[(usize, usize)]) -> Result<Vec<f64>, GeometryError> {
        ExactGeodesics::distances_between(self, pairs)
    }
}
pub use heat::{geodesic_distances, HeatGeodesics, HeatOptions};
pub use sampling::{farthest_point_sampling, voronoi_regions};
