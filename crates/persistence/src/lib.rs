//! # tofu-persistence
//!
//! 0-dimensional persistent homology of vertex functions on graphs, distances between persistence
//! diagrams with their optimal matchings, and differentiable energies on diagrams — the first layer of
//! tofu (Poulenard, Skraba, Ovsjanikov, *Topological Function Optimization for Continuous Shape
//! Matching*, SGP 2018, sections 4 and 5).
//!
//! This crate knows nothing of meshes, bases or files: a filtration is a vertex function on an
//! undirected graph given by its edges ([`Graph`]), and everything else is a [`Diagram`].
//!
//! * [`filtration`] — Algorithm 1 of the paper: union-find over the super-level (default) or sub-level
//!   filtration, with the map `pi` from every diagram point to its (birth vertex, death vertex).
//! * [`distance`] — exact bottleneck and p-Wasserstein distances with their matchings.
//! * [`energy`] — `Pers_k`, bottleneck and squared 2-Wasserstein distances to a fixed diagram, with
//!   their (sparse) gradients with respect to the vertex values.
//! * [`reference`](mod@reference) — slow, obviously-correct implementations the fast ones are tested against.
#![deny(missing_docs)]

pub mod diagram;
pub mod distance;
pub mod energy;
pub mod error;
pub mod filtration;
pub mod graph;
pub mod reference;

pub use diagram::{Diagram, Essential, Filtration, PersistencePoint};
pub use error::PersistenceError;
pub use graph::Graph;
