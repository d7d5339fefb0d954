//! Topological simplification (the paper's section 7.1): keep only the most prominent maxima.
//!
//! Given a function `f` on a mesh, write it in the first `k` eigenfunctions, `a0 = Phi^T A f`, then
//! minimise `Pers_keep(P_{Phi a})` — the squared distances to the diagonal of all but the `keep` most
//! persistent points of the super-level diagram — over `a` by L-BFGS. The result has `keep` prominent
//! maxima; where they end up is not imposed, only their uniqueness is promoted. The paper reports 81
//! iterations and 2.26 s (MATLAB) for the HKS at t = 0.01 of a SCAPE shape with k = 40.

use crate::energy::DiagramEnergy;
use crate::optimize::{default_lbfgs, optimize_in_basis, BasisOptimization};
use crate::spectral::SpectralFunction;
use crate::TopoError;
use tofu_geometry::eigen::Eigenbasis;
use tofu_optim::{IterationLog, LbfgsOptions};
use tofu_persistence::filtration::PersistenceOptions;
use tofu_persistence::Graph;

/// Options of [`simplify`].
#[derive(Debug, Clone)]
pub struct SimplifyOptions {
    /// Number of most persistent maxima left free (the paper: 1).
    pub keep: usize,
    /// Number of eigenfunctions the function is written in (the paper: 40).
    pub k: usize,
    /// Filtration and essential convention (default: super-level, essential paired with the minimum).
    pub persistence: PersistenceOptions,
    /// Optimiser settings (default: [`default_lbfgs`]).
    pub lbfgs: LbfgsOptions,
}

impl Default for SimplifyOptions {
    fn default() -> Self {
        SimplifyOptions {
            keep: 1,
            k: 40,
            persistence: PersistenceOptions::default(),
            lbfgs: default_lbfgs(),
        }
    }
}

/// Simplify `f` (one value per vertex of the mesh whose edge graph is `graph` and whose eigenbasis is
/// `basis`) to `options.keep` prominent maxima. See the module docs for the method.
///
/// # Errors
/// If `f` has the wrong length or non-finite values, `options.k` exceeds the basis, or the graph and
/// basis disagree on the number of vertices.
pub fn simplify(
    graph: &Graph,
    basis: &Eigenbasis,
    f: &[f64],
    options: &SimplifyOptions,
    callback: impl FnMut(&IterationLog) -> bool,
) -> Result<BasisOptimization, TopoError> {
    let mut sf = SpectralFunction::new(graph, basis, options.k, options.persistence)?;
    let a0 = sf.project(f)?;
    let energy = DiagramEnergy::Pers { keep: options.keep };
    optimize_in_basis(&mut sf, &a0, &energy, &options.lbfgs, callback)
}
