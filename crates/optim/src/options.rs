//! Options, stopping reasons, the per-iteration log and the final report of a run.

use crate::error::OptimError;

/// Parameters of [`minimize`](crate::minimize) and [`minimize_projected`](crate::minimize_projected).
///
/// All norms below are of the gradient *used by the method*: the gradient itself for the
/// unconstrained solvers, its orthogonal projection onto the null space of `B` for the projected
/// ones. `E` is the energy, `x` the iterate, `s = x_{k+1} - x_k` the step.
///
/// Stopping tests, applied after every accepted step (and the gradient test also at the start
/// point), in this order:
///
/// 1. callback returned `false` → [`StopReason::Callback`];
/// 2. `||g||_inf <= gradient_tolerance * max(1, |E|)` → [`StopReason::GradientTolerance`]
///    (an exactly zero gradient always stops, even with a zero tolerance);
/// 3. `E_prev - E <= energy_tolerance * max(|E_prev|, |E|, 1)` → [`StopReason::EnergyTolerance`]
///    (scipy's `ftol` test of L-BFGS-B);
/// 4. `||s||_inf <= step_tolerance * max(1, ||x_prev||_inf)` → [`StopReason::StepTolerance`];
/// 5. `iterations >= max_iterations` → [`StopReason::MaxIterations`];
/// 6. `evaluations >= max_evaluations` → [`StopReason::MaxEvaluations`].
///
/// A tolerance of `0` disables its test (except the exact-zero-gradient case).
#[derive(Clone, Debug)]
pub struct LbfgsOptions {
    /// Number `m` of curvature pairs `(s, y)` kept (default 10). `0` gives steepest descent with
    /// the same line search.
    pub memory: usize,
    /// Maximum number of accepted steps (default 1000).
    pub max_iterations: usize,
    /// Maximum number of objective evaluations, line-search trials included (default 10000, i.e.
    /// `10 * max_iterations` for the default; it is *not* updated when `max_iterations` is changed
    /// by hand — use [`LbfgsOptions::with_max_iterations`] for that).
    pub max_evaluations: usize,
    /// Relative gradient tolerance: stop when `||g||_inf <= gradient_tolerance * max(1, |E|)`
    /// (default `1e-8`).
    pub gradient_tolerance: f64,
    /// Relative energy-decrease tolerance: stop when
    /// `E_prev - E <= energy_tolerance * max(|E_prev|, |E|, 1)` (default `1e-12`; scipy's
    /// L-BFGS-B uses `2.2e-9`, which stops quadratics about `1e-4` away from their minimiser).
    pub energy_tolerance: f64,
    /// Relative step tolerance: stop when `||s||_inf <= step_tolerance * max(1, ||x_prev||_inf)`
    /// (default `1e-14`).
    pub step_tolerance: f64,
    /// Sufficient-decrease (Armijo) constant `c1` in `(0, 1)`: a trial step `a` along the
    /// direction `d` is acceptable only if `E(x + a d) <= E(x) + c1 a g.d` and `E(x + a d) < E(x)`
    /// (default `1e-4`).
    pub armijo: f64,
    /// Curvature (Wolfe) constant `c2` in `(c1, 1)`: the line search aims at
    /// `|g(x + a d).d| <= c2 |g(x).d|` (strong) or `g(x + a d).d >= c2 g(x).d` (weak), see
    /// [`LbfgsOptions::line_search`] (default `0.9`).
    pub wolfe: f64,
    /// Which curvature condition the line search aims at (default
    /// [`LineSearchCondition::WeakWolfe`], for the kinks of persistence energies; see there).
    /// Sufficient and strict decrease are required either way.
    pub line_search: LineSearchCondition,
    /// Maximum number of objective evaluations in one line search (default 20).
    pub max_line_search: usize,
    /// A curvature pair is stored only if `s.y > curvature_tolerance * ||s||_2 ||y||_2`
    /// (default `1e-10`); pairs failing this (non-convex or kinked stretches of a piecewise smooth
    /// energy) are skipped so that the inverse-Hessian approximation stays positive definite.
    pub curvature_tolerance: f64,
}

impl Default for LbfgsOptions {
    fn default() -> Self {
        Self {
            memory: 10,
            max_iterations: 1000,
            max_evaluations: 10_000,
            gradient_tolerance: 1e-8,
            energy_tolerance: 1e-12,
            step_tolerance: 1e-14,
            armijo: 1e-4,
            wolfe: 0.9,
            line_search: LineSearchCondition::WeakWolfe,
            max_line_search: 20,
            curvature_tolerance: 1e-10,
        }
    }
}

impl LbfgsOptions {
    /// Sets `max_iterations = n` and `max_evaluations = 10 n` (saturating).
    pub fn with_max_iterations(mut self, n: usize) -> Self {
        self.max_iterations = n;
        self.max_evaluations = n.saturating_mul(10);
        self
    }

    /// Checks every field against its domain.
    ///
    /// # Errors
    /// [`OptimError::InvalidOption`] naming the first field at fault: tolerances must be finite and
    /// `>= 0`, `0 < armijo < wolfe < 1`, `max_line_search >= 1`, `max_evaluations >= 1`.
    pub fn validate(&self) -> Result<(), OptimError> {
        let nonneg = |name: &'static str, v: f64| {
            if v.is_finite() && v >= 0.0 {
                Ok(())
            } else {
                Err(OptimError::InvalidOption {
                    name,
                    value: v,
                    requirement: "must be finite and >= 0",
                })
            }
        };
        nonneg("gradient_tolerance", self.gradient_tolerance)?;
        nonneg("energy_tolerance", self.energy_tolerance)?;
        nonneg("step_tolerance", self.step_tolerance)?;
        nonneg("curvature_tolerance", self.curvature_tolerance)?;
        if !(self.armijo > 0.0 && self.armijo < 1.0) {
            return Err(OptimError::InvalidOption {
                name: "armijo",
                value: self.armijo,
                requirement: "must satisfy 0 < armijo < 1",
            });
        }
        if !(self.wolfe > self.armijo && self.wolfe < 1.0) {
            return Err(OptimError::InvalidOption {
                name: "wolfe",
                value: self.wolfe,
                requirement: "must satisfy armijo < wolfe < 1",
            });
        }
        if self.max_line_search == 0 {
            return Err(OptimError::InvalidOption {
                name: "max_line_search",
                value: 0.0,
                requirement: "must be >= 1",
            });
        }
        if self.max_evaluations == 0 {
            return Err(OptimError::InvalidOption {
                name: "max_evaluations",
                value: 0.0,
                requirement: "must be >= 1 (the start point is evaluated)",
            });
        }
        Ok(())
    }
}

/// The curvature condition of the line search.
///
/// Both keep the energy strictly decreasing; they differ in which steps end the search.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum LineSearchCondition {
    /// `|phi'(a)| <= c2 |phi'(0)|` (Nocedal & Wright's Algorithm 3.5/3.6): the standard choice for
    /// smooth energies. At a kink, where `phi'` jumps, it may be unattainable; the search then
    /// returns the acceptable trial of lowest energy (just before the kink), so the curvature pair
    /// never sees the kink.
    StrongWolfe,
    /// `phi'(a) >= c2 phi'(0)`: accepts steps across a kink. Lewis & Overton (*Nonsmooth
    /// optimization via quasi-Newton methods*, Math. Program. 141, 2013) show that BFGS with this
    /// condition copes well with non-smooth energies, the pairs `(s, y)` straddling a kink building
    /// up curvature across it. Measured here on random max-of-affine-plus-quadratic energies and on
    /// a sorted-gap (persistence-like) energy, it reaches lower energies than the strong form; see
    /// `tests/nonsmooth.rs` (60 random 2-D max-of-affine energies: within 1e-3 of the brute-force
    /// minimum in 58 cases against 35 for the strong form) — and on smooth problems it costs the
    /// same (Rosenbrock n = 1000, a dense quadratic of condition 1e4: iteration counts within 3%,
    /// `bench/optim_lbfgs.py`). Hence the default.
    #[default]
    WeakWolfe,
}

/// Why a run stopped. Every reason comes with a valid report whose `x` is the best point found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// `||g||_inf <= gradient_tolerance * max(1, |E|)`: converged.
    GradientTolerance,
    /// The last decrease `E_prev - E` was at most `energy_tolerance * max(|E_prev|, |E|, 1)`.
    EnergyTolerance,
    /// The last step was at most `step_tolerance * max(1, ||x_prev||_inf)` (infinity norm).
    StepTolerance,
    /// `max_iterations` steps were taken.
    MaxIterations,
    /// `max_evaluations` objective evaluations were spent.
    MaxEvaluations,
    /// Neither the quasi-Newton direction nor, after resetting the memory, the steepest-descent
    /// direction gave a point of strictly lower energy within `max_line_search` trials. At a
    /// tight tolerance this is the usual end: the energy cannot be decreased at machine precision.
    LineSearchFailed,
    /// The energy or the gradient at the start point is NaN or infinite (trial points with
    /// non-finite values are never accepted; they only shrink the step).
    NonFiniteEnergy,
    /// The callback returned `false`.
    Callback,
}

impl StopReason {
    /// `true` for the reasons that mean convergence by a tolerance test
    /// (`GradientTolerance`, `EnergyTolerance`, `StepTolerance`).
    pub fn is_converged(self) -> bool {
        matches!(
            self,
            StopReason::GradientTolerance | StopReason::EnergyTolerance | StopReason::StepTolerance
        )
    }
}

/// One entry of the history: the state after an accepted step (entry 0 is the start point).
#[derive(Clone, Debug, serde::Serialize)]
pub struct IterationLog {
    /// Number of accepted steps so far (0 for the start point).
    pub iteration: usize,
    /// Energy at the iterate.
    pub energy: f64,
    /// `||g||_inf` of the gradient used (projected for the projected solvers).
    pub gradient_norm: f64,
    /// Euclidean length `||x_k - x_{k-1}||_2` of the step just taken (0 for the start point).
    pub step: f64,
    /// Objective evaluations so far, line-search trials included.
    pub evaluations: usize,
    /// Wall time since the call started, in seconds.
    pub seconds: f64,
}

/// The result of a run.
#[derive(Clone, Debug)]
pub struct LbfgsReport {
    /// The final iterate: the point of lowest energy among all iterates (the energy decreases
    /// strictly at every accepted step, so it is also the last one), never worse than `x0`.
    pub x: Vec<f64>,
    /// Energy at `x`.
    pub energy: f64,
    /// Energy at the start point (after projection onto the constraints for the projected solvers).
    pub initial_energy: f64,
    /// Number of accepted steps.
    pub iterations: usize,
    /// Number of objective evaluations.
    pub evaluations: usize,
    /// Why the run stopped.
    pub stop: StopReason,
    /// One entry per iterate; entry 0 is the start point, entry `k` the state after step `k`.
    pub history: Vec<IterationLog>,
    /// Wall time of the whole call, in seconds.
    pub seconds: f64,
}
