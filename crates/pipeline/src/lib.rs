//! The shape-matching pipeline of tofu, shared by the command line (`tofu match`, `tofu bench`,
//! `tofu demo`), the examples and the Python package:
//!
//! 1. [`PreparedShape`]: a mesh with its edge graph and the first `basis_size()` eigenpairs of its
//!    Laplace-Beltrami operator on the unit-area shape, computed once per shape;
//! 2. [`initial_map`]: matching descriptors (WKS and the wave kernel maps of landmarks, pyFM's
//!    protocol), with given landmarks or the shapes' tips ([`Landmarks`]), and the functional-map
//!    solve of Nogneng & Ovsjanikov 2017 with the orientation term of Ren et al. 2018;
//! 3. a [`Method`] that refines the initial map: [`Init`], [`Icp`], [`ZoomOut`], or the paper's
//!    topological refinement [`Topo`] with its [`TopoSettings`]; [`MethodSpec`] describes any of
//!    them as data (serde), and front ends parse their own syntax into it;
//! 4. [`evaluate`]: geodesic errors of a map against a ground truth, normalised by
//!    `sqrt(area)` of the target;
//! 5. for benchmarks: [`shard`] splits the pairs for independent jobs, [`cache`] keeps prepared
//!    bases on disk between them.
//!
//! **Direction.** A pair maps SOURCE to TARGET. In the functional-map naming shape 1 is the
//! TARGET and shape 2 the SOURCE: `p2p_21[x]` is the TARGET vertex of SOURCE vertex `x`, and
//! `fmap_12` (`k2 x k1`) carries functions on the TARGET back to the SOURCE (pyFM's `FM_12` and
//! `p2p_21`).
#![deny(missing_docs)]

pub mod cache;
mod error;
pub mod evaluate;
mod initial;
mod method;
mod shape;
pub mod shard;
mod topo;
mod topo_keys;

pub use error::PipelineError;
pub use initial::{initial_map, Landmarks, PairInput, PipelineOptions, DEFAULT_W_ORIENT};
pub use method::{Icp, Init, MapOutput, Method, MethodSpec, ZoomOut};
pub use shape::{Geodesics, PreparedShape};
pub use topo::{Energy, Pick, PointConversion, RegionCarrier, Sampling, Topo, TopoSettings};
pub use topo_keys::TOPO_KEYS;
