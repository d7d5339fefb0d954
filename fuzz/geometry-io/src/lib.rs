//! The mesh readers of `tofu-geometry` (`io`, with the `mesh`, `error` and `validate` modules they
//! use), compiled from `crates/geometry/src` itself, as the same files under the same module
//! paths, but without the rest of that crate.
//!
//! Why: `tofu-geometry` depends on faer, whose gemm kernels take most of the build of a fuzz
//! target (minutes with coverage instrumentation) although no reader calls them. These four
//! modules need only `thiserror` and `serde`, so a target built on this crate builds in seconds.
//! If the readers come to use another module of `tofu-geometry`, this crate stops compiling and
//! that module is added below (or `tofu-geometry` grows a feature without faer).
// The modules are compiled as they are: what the rest of tofu-geometry uses and the targets do
// not is dead code here, and their lints are those of tofu-geometry.
#![allow(dead_code, missing_docs)]

#[path = "../../../crates/geometry/src/error.rs"]
pub mod error;
#[path = "../../../crates/geometry/src/io/mod.rs"]
pub mod io;
#[path = "../../../crates/geometry/src/mesh.rs"]
pub mod mesh;
#[path = "../../../crates/geometry/src/validate.rs"]
pub mod validate;

pub use error::GeometryError;
pub use mesh::TriMesh;
