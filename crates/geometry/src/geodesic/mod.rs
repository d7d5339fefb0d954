//! Geodesic distances on triangle meshes by the heat method, and what is built on them:
//! farthest-point sampling and geodesic Voronoi regions.
//!
//! | item | computes | cost |
//! |---|---|---|
//! | [`HeatGeodesics::new`] | two sparse Cholesky factorisations, once per mesh | `~ 10-20 ms` at 7k vertices |
//! | [`HeatGeodesics::distance_from`] | `n` distances from one vertex | two pairs of triangular solves + `O(m)` |
//! | [`HeatGeodesics::distances_from`] | one field per source, in parallel | as above per source, blocked |
//! | [`HeatGeodesics::distances_between`] | `d(a_k, b_k)` for many pairs, each needed source once | as above per distinct source |
//! | [`geodesic_distances`] | one-shot `distance_from` | factorisation + one source |
//! | [`farthest_point_sampling`] | `k` well-spread vertices | `k` sources |
//! | [`voronoi_regions`] | nearest seed of every vertex | one source per seed |
//!
//! The style is geometry-central's: a solver struct caching its factorisations next to a one-shot
//! free function. The heat method is written here rather than taken from a crate because no
//! maintained Rust crate implements it on top of faer's sparse Cholesky (the factorisation itself
//! is faer's).
//!
//! Units: distances are in the units of the vertex coordinates.

mod heat;
mod sampling;

pub use heat::{geodesic_distances, HeatGeodesics, HeatOptions};
pub use sampling::{farthest_point_sampling, voronoi_regions};
