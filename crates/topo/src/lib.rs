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
#![deny(missing_docs)]

pub mod align;
pub mod energy;
pub mod error;
pub mod optimize;
pub mod simplify;
pub mod spectral;

pub use error::TopoError;
