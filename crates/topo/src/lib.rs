//! # tofu-topo
//!
//! The paper's topological optimisation of functions written in a Laplace-Beltrami eigenbasis
//! (Poulenard, Skraba, Ovsjanikov, SGP 2018, sections 5 and 7.1-7.2):
//!
//! * [`spectral`] — a function `f = Phi a` on a mesh's edge graph, its persistence diagram and the chain
//!   rule `dE/da = Phi^T dE/df` that carries a diagram energy's sparse vertex gradient to the
//!   coefficients;
//! * [`energy`] — the diagram energies the optimiser can minimise (`Pers_k`, bottleneck or squared
//!   2-Wasserstein distance to a fixed diagram);
//! * [`optimize`] — L-BFGS over the coefficients for any of those energies;
//! * [`simplify`] — section 7.1: keep only the `k` most prominent maxima of a function;
//! * [`align`] — section 7.2: deform a function on one shape until its diagram matches the diagram of a
//!   function on another shape, with no correspondence between the shapes.
//!
//! Everything here is independent of files and of the command line.
//!
//! ```
//! use tofu_geometry::{shapes::bumpy_sphere, eigen::{laplace_beltrami_basis, EigenOptions}};
//! use tofu_geometry::descriptors::{hks, Scaling};
//! use tofu_persistence::{Graph, filtration::{persistence, PersistenceOptions}};
//! use tofu_topo::simplify::{simplify, SimplifyOptions};
//!
//! let mesh = bumpy_sphere(3, 4, 1); // or tofu_geometry::io::read_mesh(path)?
//! let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges())?;
//! let basis = laplace_beltrami_basis(&mesh, 60, &EigenOptions::default())?;
//! let f: Vec<f64> = hks(&basis, &[0.01], Scaling::UnitArea)?.col(0).iter().copied().collect();
//! let diagram = persistence(&graph, &f, PersistenceOptions::default())?; // with birth/death vertices
//! let r = simplify(&graph, &basis, &f, &SimplifyOptions::default(), |_| true)?;
//! assert!(diagram.len() >= 1 && r.report.energy <= r.report.initial_energy);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]

pub mod align;
pub mod energy;
pub mod error;
pub mod optimize;
pub mod simplify;
pub mod spectral;

pub use error::TopoError;
