//! # tofu-geometry
//!
//! Triangle meshes and what the rest of tofu needs to know about them: reading and writing OFF / PLY /
//! OBJ, validation, areas and the edge graph, the cotangent Laplacian with lumped mass, its smallest
//! generalized eigenpairs (the Laplace-Beltrami basis), spectral descriptors (HKS, WKS), heat-method
//! geodesic distances with farthest-point sampling and Voronoi regions, and procedural
//! shapes for tests and demos, including an articulated, mirror-symmetric body in any pose with
//! ground-truth correspondences between poses ([`body`]).
//!
//! Conventions: indices are 0-based; the basis is mass-orthonormal (`Phi^T A Phi = I`), eigenvalues
//! ascending, the first constant; the coefficients of a vertex function `f` are `Phi^T A f`.
#![deny(missing_docs)]

pub mod body;
mod cholesky;
pub mod descriptors;
pub mod eigen;
pub mod error;
pub mod geodesic;
pub mod io;
pub mod laplacian;
pub mod mesh;
pub mod shapes;
pub mod validate;

pub use error::GeometryError;
pub use mesh::TriMesh;
