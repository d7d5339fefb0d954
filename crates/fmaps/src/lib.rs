//! # tofu-fmaps
//!
//! Functional maps between two shapes (Ovsjanikov et al. 2012): conversion between point-to-point
//! maps and functional maps, the descriptor-based solve of Nogneng & Ovsjanikov 2017, ICP and ZoomOut
//! refinement, and evaluation against ground truth (geodesic errors, cumulative curves).
//!
//! **Map direction** (pyFM's): `fmap_12` is a `k2 x k1` matrix carrying coefficients of functions on
//! shape 1 to shape 2; `p2p_21` has one entry per vertex of shape 2, the vertex of shape 1 it maps to;
//! `fmap_12 = Phi2^+ Pi_21 Phi1`. Every function says which direction it takes and returns.
#![deny(missing_docs)]

pub mod convert;
pub mod descriptors;
pub mod error;
pub mod eval;
pub mod icp;
pub mod nearest;
pub mod orientation;
pub mod residual;
pub mod solve;
pub mod zoomout;

pub use error::FmapError;
