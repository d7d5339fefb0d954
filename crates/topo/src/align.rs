//! Topological function alignment (the paper's section 7.2): match diagrams across shapes.
//!
//! Given a function `f1` on shape 1 and `f2` on shape 2 — with no correspondence between the shapes —
//! write `f2` in the first `k` eigenfunctions of shape 2 and minimise the bottleneck distance (Eq. 6-7)
//! or the squared 2-Wasserstein distance (Eq. 8) between `P_{Phi2 a}` and the fixed diagram of `f1`.
//! The paper reports 29 iterations and 0.84 s (MATLAB) for two HKS with k = 40.
//!
//! The target diagram is that of `f1` written in the first `k` eigenfunctions of shape 1 when a basis
//! of shape 1 is given ([`target_diagram`]), so that both functions live in spaces of the same
//! smoothness; pass the raw function's diagram to align to it instead.

use crate::energy::DiagramEnergy;
use crate::optimize::{default_lbfgs, optimize_in_basis, BasisOptimization};
use crate::spectral::SpectralFunction;
use crate::TopoError;
use tofu_geometry::eigen::Eigenbasis;
use tofu_optim::{IterationLog, LbfgsOptions};
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::{Diagram, Graph};

/// Which distance between diagrams the alignment minimises.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum AlignDistance {
    /// Bottleneck distance (the paper's choice in 7.2).
    #[default]
    Bottleneck,
    /// Squared 2-Wasserstein distance with the Euclidean ground metric.
    Wasserstein2,
}

/// Options of [`align`].
#[derive(Debug, Clone)]
pub struct AlignOptions {
    /// The distance minimised.
    pub distance: AlignDistance,
    /// Number of eigenfunctions (the paper: 40).
    pub k: usize,
    /// Filtration and essential convention (default: super-level, essential paired).
    pub persistence: PersistenceOptions,
    /// Optimiser settings (default: [`default_lbfgs`]).
    pub lbfgs: LbfgsOptions,
}

impl Default for AlignOptions {
    fn default() -> Self {
        AlignOptions {
            distance: AlignDistance::Bottleneck,
            k: 40,
            persistence: PersistenceOptions::default(),
            lbfgs: default_lbfgs(),
        }
    }
}

/// The diagram of `f` after projection onto the first `k` vectors of `basis` (`Phi Phi^T A f`).
///
/// # Errors
/// On a length mismatch or non-finite values.
pub fn target_diagram(
    graph: &Graph,
    basis: &Eigenbasis,
    f: &[f64],
    k: usize,
    options: PersistenceOptions,
) -> Result<Diagram, TopoError> {
    let sf = SpectralFunction::new(graph, basis, k, options)?;
    let smooth = sf.reconstruct(&sf.project(f)?)?;
    Ok(persistence(graph, &smooth, options)?)
}

/// Deform `f2` (on the mesh of `graph2`, `basis2`) in the first `options.k` eigenfunctions so that its
/// diagram approaches `target` (`(birth, death)` pairs). Returns the function and diagram before and
/// after and the optimiser's report.
///
/// # Errors
/// On length mismatches, non-finite values, or a target with infinite or NaN points.
pub fn align(
    graph2: &Graph,
    basis2: &Eigenbasis,
    f2: &[f64],
    target: &[[f64; 2]],
    options: &AlignOptions,
    callback: impl FnMut(&IterationLog) -> bool,
) -> Result<BasisOptimization, TopoError> {
    let mut sf = SpectralFunction::new(graph2, basis2, options.k, options.persistence)?;
    let a0 = sf.project(f2)?;
    let energy = match options.distance {
        AlignDistance::Bottleneck => DiagramEnergy::Bottleneck {
            target: target.to_vec(),
        },
        AlignDistance::Wasserstein2 => DiagramEnergy::Wasserstein2 {
            target: target.to_vec(),
        },
    };
    optimize_in_basis(&mut sf, &a0, &energy, &options.lbfgs, callback)
}
