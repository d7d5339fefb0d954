//! # tofu-optim
//!
//! The optimisation layer of tofu: limited-memory BFGS over a flat parameter vector, with a
//! projected variant for linear equality constraints, for the piecewise smooth energies of
//! persistence diagrams (Poulenard, Skraba, Ovsjanikov, *Topological Function Optimization for
//! Continuous Shape Matching*, SGP 2018). It knows nothing of what is optimised: an objective is a
//! closure `FnMut(&[f64], &mut [f64]) -> f64` that writes the gradient into its second argument
//! (zeroed before every call, so sparse gradients may simply be accumulated) and returns the energy.
//!
//! * [`minimize`], [`minimize_with_callback`] — unconstrained L-BFGS.
//! * [`minimize_projected`], [`minimize_projected_with_callback`] — L-BFGS on `{x : B x = c}`
//!   ([`EqualityConstraints`]), used by the paper (section 7.3) to keep the functional map sending
//!   constants to constants.
//! * [`check_gradient`] — central finite differences against an analytic gradient.
//!
//! ## The algorithm
//!
//! L-BFGS as in Nocedal & Wright, *Numerical Optimization* (2nd ed., 2006): the two-loop recursion
//! of Algorithm 7.4 computes `d = -H_k g_k` from the last `m` pairs `s_i = x_{i+1} - x_i`,
//! `y_i = g_{i+1} - g_i` on the initial matrix `H_k^0 = gamma_k I`, `gamma_k = s.y / y.y`
//! (eq. 7.20); Algorithm 7.5 is the outer loop. The step comes from a bracketing Wolfe line
//! search (N&W Algorithms 3.5 and 3.6, safeguarded cubic/quadratic interpolation, bisection
//! fallback, extrapolation bounds and interval-shrink safeguard of Moré & Thuente 1994; on their
//! six test functions it takes about as many evaluations as they report). Its curvature test is
//! the weak Wolfe condition by default — Lewis & Overton (2013) show that BFGS with it handles
//! non-smooth energies, and measured here it does markedly better at kinks than the strong one at
//! no cost on smooth problems — or the strong one ([`LineSearchCondition`]).
//!
//! One iteration, with `p_k` the gradient (projected onto `null(B)` in the projected variant):
//!
//! 1. `d = -H_k p_k` by the two-loop recursion (steepest descent when the memory is empty; memory
//!    cleared and steepest descent used if `d` is not a descent direction);
//! 2. first trial step `1` with a non-empty memory; with an empty one `2 (E_{k-1} - E_k) / |p_k.d|`
//!    (N&W eq. 3.60) after a step, `1 / ||p_0||_2` at the first iteration;
//! 3. line search; if it finds no point of strictly lower energy, clear the memory and retry once
//!    along `-p_k`; a second failure stops with [`StopReason::LineSearchFailed`];
//! 4. store `(s, y)` if `s.y > curvature_tolerance ||s|| ||y||`, else skip it;
//! 5. stopping tests of [`LbfgsOptions`].
//!
//! ## Monotone by construction
//!
//! The paper (section 5.2) relies on the optimiser checking "that the energy decreases at every
//! iteration". Persistence energies are only piecewise smooth — the pairing of critical vertices
//! changes across kinks — so the Wolfe curvature condition can be impossible to meet there and
//! curvature pairs can have `s.y <= 0`. Hence:
//!
//! * a step is accepted only if `E(x + a d) <= E(x) + c1 a g.d` **and** `E(x + a d) < E(x)`; the
//!   line search returns a Wolfe point when it finds one, else the acceptable trial of lowest
//!   energy, else failure;
//! * on failure the memory is cleared and the search retried once along steepest descent; a second
//!   failure stops the run with [`StopReason::LineSearchFailed`] at the current (best) point;
//! * a trial with NaN or infinite energy or gradient only shrinks the step, it is never accepted;
//! * pairs with `s.y <= curvature_tolerance ||s|| ||y||` are skipped, so `H_k` stays positive
//!   definite and every direction is a descent direction.
//!
//! So `report.history[k].energy` is strictly decreasing in `k`, and `report.x` is never worse than
//! `x0`.
//!
//! The price of monotonicity is that the attainable accuracy is limited by the rounding of the
//! energy: once `||g||^2 / lambda` falls below about `eps |E|`, no trial can show a decrease, and a
//! run with a tighter gradient tolerance ends with [`StopReason::LineSearchFailed`] at a point
//! whose gradient is about `sqrt(eps |E| lambda)` (scipy's L-BFGS-B ends the same way, with
//! "ABNORMAL_TERMINATION_IN_LNSRCH"). For `|E|` of order 1 the default `gradient_tolerance = 1e-8`
//! is above that floor.
//!
//! ## Projected variant
//!
//! With `P` the orthogonal projector onto `null(B)` and `Pi` the projection onto the affine set,
//! `x0` is replaced by `Pi(x0)`, every gradient by `P g` before any use (tests, two-loop recursion,
//! pairs), and every trial point `x + a d` by `Pi(x + a d)`. Since `d` lies in `null(B)`, the last
//! projection only removes rounding drift, which keeps `||B x - c||` at machine precision at every
//! iterate. This is exact L-BFGS on the reduced problem `min_z E(x_p + N z)` for any orthonormal
//! basis `N` of `null(B)`, without forming `N`.
//!
//! ## Cost
//!
//! Per iteration `4 m n + O(n)` flops and `(4 m + 12) n` floats of storage, plus one objective
//! evaluation per line-search trial (usually one once the memory is warm; the first iteration and
//! kinks take a few); with `k` independent constraints, `16 k n` more flops per trial.
//!
//! ## Why hand-written
//!
//! argmin's L-BFGS would be the natural choice, but argmin-math supports only faer <= 0.23 (the
//! workspace is on faer 0.24), its `Vec<f64>` backend has no projected variant, and
//! we need the monotone guarantees above to be ours to state and test. The whole crate is a few
//! hundred lines of `f64` slices with no dependencies beyond `thiserror` and `serde`.
#![deny(missing_docs)]

pub mod constraints;
pub mod error;
mod gradient_check;
mod lbfgs;
mod line_search;
mod memory;
pub mod options;

pub use constraints::{EqualityConstraints, DEFAULT_CONSTRAINT_TOLERANCE};
pub use error::OptimError;
pub use gradient_check::{check_gradient, GradientCheck};
pub use options::{IterationLog, LbfgsOptions, LbfgsReport, LineSearchCondition, StopReason};

/// Minimises `E` from `x0` by L-BFGS with a monotone strong-Wolfe line search.
///
/// `objective(x, g)` must write `grad E(x)` into `g` (length `n = x0.len()`, zeroed before each
/// call) and return `E(x)`. It may return NaN or infinity where `E` is undefined; such trial points
/// are never accepted.
///
/// One iteration: direction `d = -H g` by the two-loop recursion (steepest descent when the memory
/// is empty); first trial step `1`, or with an empty memory `2 (E_prev - E) / |g.d|` after a step
/// and `1 / ||g||_2` at the first iteration; Wolfe search with `c1 = options.armijo`,
/// `c2 = options.wolfe` (weak or strong per `options.line_search`); pair `(s, y)` stored if
/// `s.y > curvature_tolerance ||s|| ||y||`. See [`LbfgsOptions`] for the stopping tests and
/// [`StopReason`] for their meaning.
///
/// Output: [`LbfgsReport`] with the final (lowest-energy) iterate, counts, the per-iteration history
/// (entry 0 = start) and wall time. Cost per iteration `O(m n)` plus the evaluations.
///
/// # Errors
/// [`OptimError::EmptyStart`], [`OptimError::NonFiniteStart`] and
/// [`OptimError::InvalidOption`] (see [`LbfgsOptions::validate`]). Events during the run are stop
/// reasons, not errors.
pub fn minimize<F>(
    objective: F,
    x0: &[f64],
    options: &LbfgsOptions,
) -> Result<LbfgsReport, OptimError>
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
{
    lbfgs::run(objective, x0, None, options, |_| true)
}

/// As [`minimize`], calling `callback` with every history entry (the start point first, then after
/// every accepted step); returning `false` stops the run with [`StopReason::Callback`].
///
/// # Errors
/// As [`minimize`].
pub fn minimize_with_callback<F, C>(
    objective: F,
    x0: &[f64],
    options: &LbfgsOptions,
    callback: C,
) -> Result<LbfgsReport, OptimError>
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
    C: FnMut(&IterationLog) -> bool,
{
    lbfgs::run(objective, x0, None, options, callback)
}

/// Minimises `E` on the affine set `{x : B x = c}` by projected L-BFGS.
///
/// `x0` (length `constraints.dim()`) is first projected onto the set; the objective is evaluated
/// only at points of the set (each projected, `||B x - c||` at rounding level); every gradient is
/// projected onto `null(B)` before use, so the gradient tests of [`LbfgsOptions`] apply to the
/// projected gradient, the optimality measure of the constrained problem (the KKT conditions hold
/// when it vanishes). Everything else is as in [`minimize`]. Cost per trial point `16 k n` flops
/// more than unconstrained (`k = constraints.rank()`).
///
/// # Errors
/// As [`minimize`], and [`OptimError::DimensionMismatch`] if `x0.len() != constraints.dim()`.
pub fn minimize_projected<F>(
    objective: F,
    x0: &[f64],
    constraints: &EqualityConstraints,
    options: &LbfgsOptions,
) -> Result<LbfgsReport, OptimError>
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
{
    lbfgs::run(objective, x0, Some(constraints), options, |_| true)
}

/// As [`minimize_projected`], with the callback of [`minimize_with_callback`].
///
/// # Errors
/// As [`minimize_projected`].
pub fn minimize_projected_with_callback<F, C>(
    objective: F,
    x0: &[f64],
    constraints: &EqualityConstraints,
    options: &LbfgsOptions,
    callback: C,
) -> Result<LbfgsReport, OptimError>
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
    C: FnMut(&IterationLog) -> bool,
{
    lbfgs::run(objective, x0, Some(constraints), options, callback)
}
