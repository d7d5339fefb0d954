//! L-BFGS on the coefficients of a function in a reduced basis, for any diagram energy.

use crate::energy::DiagramEnergy;
use crate::spectral::SpectralFunction;
use crate::TopoError;
use tofu_optim::{minimize_with_callback, IterationLog, LbfgsOptions, LbfgsReport};
use tofu_persistence::Diagram;

/// The outcome of [`optimize_in_basis`]: the function and its diagram before and after.
#[derive(Debug, Clone)]
pub struct BasisOptimization {
    /// Starting coefficients `a0` (`k`).
    pub coefficients_before: Vec<f64>,
    /// Optimised coefficients (`k`).
    pub coefficients: Vec<f64>,
    /// `Phi a0` (`n`).
    pub function_before: Vec<f64>,
    /// `Phi a` (`n`).
    pub function: Vec<f64>,
    /// Diagram of `Phi a0`.
    pub diagram_before: Diagram,
    /// Diagram of `Phi a`.
    pub diagram_after: Diagram,
    /// The optimiser's report: energy history, iterations, evaluations, stopping reason, time.
    pub report: LbfgsReport,
}

/// Minimise `E(a) = F(P_{Phi a})` over the coefficients `a`, starting from `a0`, by L-BFGS with the
/// chain-rule gradient `Phi^T dF/df` (the paper's section 5.1).
///
/// Each evaluation costs one reconstruction `O(n k)`, one persistence computation
/// `O(n log n + E alpha(n))`, the energy (a matching for the distance energies) and `O(k)` per gradient
/// non-zero. The line search accepts only points of strictly lower energy, so the energy decreases at
/// every iteration (section 5.2). `callback` sees every iteration and may stop the run by returning
/// `false`.
///
/// # Errors
/// If `a0` has the wrong length, or the energy cannot be evaluated at `a0` (an infinite point in a
/// target diagram, say).
pub fn optimize_in_basis(
    sf: &mut SpectralFunction<'_>,
    a0: &[f64],
    energy: &DiagramEnergy,
    options: &LbfgsOptions,
    callback: impl FnMut(&IterationLog) -> bool,
) -> Result<BasisOptimization, TopoError> {
    let diagram_before = sf.diagram(a0)?;
    // Evaluate once up front so that an energy that cannot be evaluated is an error, not a NaN.
    energy.evaluate(&diagram_before)?;
    let k = sf.k();
    let mut grad_k = vec![0.0; k];
    let report = minimize_with_callback(
        |a: &[f64], grad: &mut [f64]| {
            let d = match sf.diagram(a) {
                Ok(d) => d,
                Err(_) => return f64::NAN,
            };
            match energy.evaluate(&d) {
                Ok((value, g)) => {
                    sf.pull_back(&g, &mut grad_k);
                    grad.copy_from_slice(&grad_k);
                    value
                }
                Err(_) => f64::NAN,
            }
        },
        a0,
        options,
        callback,
    )?;
    let coefficients = report.x.clone();
    let diagram_after = sf.diagram(&coefficients)?;
    Ok(BasisOptimization {
        coefficients_before: a0.to_vec(),
        function_before: sf.reconstruct(a0)?,
        function: sf.reconstruct(&coefficients)?,
        coefficients,
        diagram_before,
        diagram_after,
        report,
    })
}

/// The L-BFGS settings the paper's function experiments use by default: memory 10, at most 1000
/// iterations, stop when the energy stalls to 1e-10 relative or the gradient vanishes.
pub fn default_lbfgs() -> LbfgsOptions {
    LbfgsOptions {
        max_iterations: 1000,
        gradient_tolerance: 1e-9,
        energy_tolerance: 1e-10,
        ..LbfgsOptions::default()
    }
}
