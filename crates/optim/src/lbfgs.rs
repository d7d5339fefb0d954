//! The L-BFGS driver shared by the unconstrained and the projected solvers.
//!
//! One iteration (Nocedal & Wright, Algorithm 7.5), with `P` the orthogonal projector onto the
//! null space of `B` (the identity without constraints) and `p_k = P g(x_k)`:
//!
//! 1. `d = -H_k p_k` by the two-loop recursion (Algorithm 7.4) on the stored pairs, `H_k^0 =
//!    gamma_k I`, `gamma_k = s.y / y.y` of the newest pair; then `d <- P d` (it already lies in
//!    `null(B)` up to rounding). If `d` is not a descent direction (`p_k . d >= 0`), the memory is
//!    cleared and `d = -p_k`.
//! 2. First trial step: `1` with a non-empty memory; with an empty memory (first iteration, after
//!    a reset, or when every pair so far was skipped) `2 (E_{k-1} - E_k) / |p_k . d|` (N&W eq.
//!    3.60) if there was a previous step, else `1 / ||d||_2` (a first step of unit length, as in
//!    scipy and liblbfgs).
//! 3. The monotone Wolfe line search (weak condition by default, strong as an option) of [`crate::line_search`] on
//!    `phi(a) = E(Pi(x_k + a d))`, `Pi` the projection onto the affine set (applied to every trial
//!    point so that drift is removed at every step, not just periodically), `phi'(a) = P g . d`.
//! 4. If it finds no point of strictly lower energy: clear the memory and retry once along
//!    `-p_k`; if that fails too, stop with [`StopReason::LineSearchFailed`] at `x_k`.
//! 5. `s = P (x_{k+1} - x_k)`, `y = p_{k+1} - p_k`; store the pair only if
//!    `s.y > curvature_tolerance ||s|| ||y||`.
//!
//! Cost per iteration: `4 m n + O(n)` flops for the direction, `O(n)` per line-search trial plus
//! one objective evaluation (usually exactly one trial once the memory is warm), and with
//! constraints `16 k n` flops per trial (projection of the point and of the gradient).

use std::time::Instant;

use crate::constraints::EqualityConstraints;
use crate::error::OptimError;
use crate::line_search::{wolfe_search, LineFunction, LineSearchParams, LineSearchStatus};
use crate::memory::{dot, norm2, norm_inf, Memory};
use crate::options::{IterationLog, LbfgsOptions, LbfgsReport, LineSearchCondition, StopReason};

/// The restriction of the objective to the line `x + a d`, with its trial and kept buffers.
struct Line<'a, F> {
    objective: &'a mut F,
    constraints: Option<&'a EqualityConstraints>,
    x: &'a [f64],
    d: &'a [f64],
    xt: &'a mut [f64],
    gt: &'a mut [f64],
    pgt: &'a mut [f64],
    xb: &'a mut [f64],
    gb: &'a mut [f64],
    pgb: &'a mut [f64],
    evaluations: &'a mut usize,
}

impl<F: FnMut(&[f64], &mut [f64]) -> f64> LineFunction for Line<'_, F> {
    fn eval(&mut self, alpha: f64) -> Option<(f64, f64)> {
        for ((xt, x), d) in self.xt.iter_mut().zip(self.x).zip(self.d) {
            *xt = x + alpha * d;
        }
        if let Some(c) = self.constraints {
            c.project_point(self.xt);
        }
        self.gt.fill(0.0);
        *self.evaluations += 1;
        let f = (self.objective)(self.xt, self.gt);
        if !f.is_finite() || self.gt.iter().any(|v| !v.is_finite()) {
            return None;
        }
        self.pgt.copy_from_slice(self.gt);
        if let Some(c) = self.constraints {
            c.project_direction(self.pgt);
        }
        Some((f, dot(self.pgt, self.d)))
    }

    fn keep(&mut self) {
        self.xb.copy_from_slice(self.xt);
        self.gb.copy_from_slice(self.gt);
        self.pgb.copy_from_slice(self.pgt);
    }
}

/// Runs L-BFGS from `x0` (projected onto `constraints` first, if any).
pub(crate) fn run<F, C>(
    mut objective: F,
    x0: &[f64],
    constraints: Option<&EqualityConstraints>,
    options: &LbfgsOptions,
    mut callback: C,
) -> Result<LbfgsReport, OptimError>
where
    F: FnMut(&[f64], &mut [f64]) -> f64,
    C: FnMut(&IterationLog) -> bool,
{
    options.validate()?;
    let n = x0.len();
    if n == 0 {
        return Err(OptimError::EmptyStart);
    }
    if let Some(c) = constraints {
        if c.dim() != n {
            return Err(OptimError::DimensionMismatch {
                what: "x0 (constraints are on R^dim)".into(),
                expected: c.dim(),
                found: n,
            });
        }
    }
    if let Some((index, &value)) = x0.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(OptimError::NonFiniteStart { index, value });
    }

    let start = Instant::now();
    let project_dir = |v: &mut [f64]| {
        if let Some(c) = constraints {
            c.project_direction(v);
        }
    };
    let mut x = x0.to_vec();
    if let Some(c) = constraints {
        c.project_point(&mut x);
    }
    let mut g = vec![0.0; n];
    let mut evaluations = 1usize;
    let mut f = objective(&x, &mut g);
    let finite_start = f.is_finite() && g.iter().all(|v| v.is_finite());
    let mut pg = g.clone();
    project_dir(&mut pg);
    let mut gnorm = norm_inf(&pg);
    let initial_energy = f;
    let mut history = vec![IterationLog {
        iteration: 0,
        energy: f,
        gradient_norm: gnorm,
        step: 0.0,
        evaluations,
        seconds: start.elapsed().as_secs_f64(),
    }];
    let mut iterations = 0usize;

    let report = |x: Vec<f64>,
                  energy: f64,
                  iterations: usize,
                  evaluations: usize,
                  stop: StopReason,
                  history: Vec<IterationLog>| LbfgsReport {
        x,
        energy,
        initial_energy,
        iterations,
        evaluations,
        stop,
        history,
        seconds: start.elapsed().as_secs_f64(),
    };

    if !finite_start {
        return Ok(report(
            x,
            f,
            0,
            evaluations,
            StopReason::NonFiniteEnergy,
            history,
        ));
    }
    if !callback(&history[0]) {
        return Ok(report(x, f, 0, evaluations, StopReason::Callback, history));
    }
    let gradient_converged =
        |gnorm: f64, f: f64| gnorm == 0.0 || gnorm <= options.gradient_tolerance * f.abs().max(1.0);
    if gradient_converged(gnorm, f) {
        return Ok(report(
            x,
            f,
            0,
            evaluations,
            StopReason::GradientTolerance,
            history,
        ));
    }

    let mut memory = Memory::new(n, options.memory);
    let mut d = vec![0.0; n];
    let (mut xt, mut gt, mut pgt) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut xb, mut gb, mut pgb) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut s, mut y) = (vec![0.0; n], vec![0.0; n]);
    let mut previous_decrease: Option<f64> = None;

    let stop = loop {
        if iterations >= options.max_iterations {
            break StopReason::MaxIterations;
        }
        if evaluations >= options.max_evaluations {
            break StopReason::MaxEvaluations;
        }
        let mut steepest = memory.is_empty();
        let accepted = loop {
            if steepest {
                d.iter_mut().zip(&pg).for_each(|(di, gi)| *di = -gi);
            } else {
                memory.direction(&pg, &mut d);
                project_dir(&mut d);
            }
            let slope0 = dot(&pg, &d);
            if !(slope0 < 0.0 && slope0.is_finite()) {
                if steepest {
                    // -p.p is not negative: p is zero or non-finite, nothing can be done.
                    break None;
                }
                memory.clear();
                steepest = true;
                continue;
            }
            let alpha0 = if !memory.is_empty() {
                1.0
            } else {
                previous_decrease
                    .map(|dec| 2.0 * dec / -slope0)
                    .filter(|a| a.is_finite() && *a > 0.0)
                    .unwrap_or_else(|| 1.0 / norm2(&d))
            };
            let budget = options
                .max_line_search
                .min(options.max_evaluations.saturating_sub(evaluations));
            if budget == 0 {
                break None;
            }
            let mut line = Line {
                objective: &mut objective,
                constraints,
                x: &x,
                d: &d,
                xt: &mut xt,
                gt: &mut gt,
                pgt: &mut pgt,
                xb: &mut xb,
                gb: &mut gb,
                pgb: &mut pgb,
                evaluations: &mut evaluations,
            };
            let params = LineSearchParams {
                c1: options.armijo,
                c2: options.wolfe,
                max_evals: budget,
                strong: options.line_search == LineSearchCondition::StrongWolfe,
            };
            let result = wolfe_search(&mut line, f, slope0, alpha0, params);
            match result.status {
                LineSearchStatus::Wolfe | LineSearchStatus::SufficientDecrease => {
                    break Some(result.energy)
                }
                LineSearchStatus::NoDecrease => {
                    if steepest || evaluations >= options.max_evaluations {
                        break None;
                    }
                    memory.clear();
                    steepest = true;
                }
            }
        };
        let Some(f_new) = accepted else {
            break if evaluations >= options.max_evaluations {
                StopReason::MaxEvaluations
            } else {
                StopReason::LineSearchFailed
            };
        };

        // Curvature pair from the accepted point (xb, pgb).
        for i in 0..n {
            s[i] = xb[i] - x[i];
            y[i] = pgb[i] - pg[i];
        }
        project_dir(&mut s);
        project_dir(&mut y);
        let sy = dot(&s, &y);
        if sy > options.curvature_tolerance * norm2(&s) * norm2(&y) && sy.is_finite() {
            memory.push(&s, &y, sy);
        }
        let step_inf = norm_inf(&s);
        let x_prev_inf = norm_inf(&x);
        let f_prev = f;
        std::mem::swap(&mut x, &mut xb);
        std::mem::swap(&mut g, &mut gb);
        std::mem::swap(&mut pg, &mut pgb);
        f = f_new;
        previous_decrease = Some(f_prev - f);
        iterations += 1;
        gnorm = norm_inf(&pg);
        history.push(IterationLog {
            iteration: iterations,
            energy: f,
            gradient_norm: gnorm,
            step: norm2(&s),
            evaluations,
            seconds: start.elapsed().as_secs_f64(),
        });

        if !callback(history.last().expect("history is never empty")) {
            break StopReason::Callback;
        }
        if gradient_converged(gnorm, f) {
            break StopReason::GradientTolerance;
        }
        if f_prev - f <= options.energy_tolerance * f_prev.abs().max(f.abs()).max(1.0) {
            break StopReason::EnergyTolerance;
        }
        if step_inf <= options.step_tolerance * x_prev_inf.max(1.0) {
            break StopReason::StepTolerance;
        }
    };
    Ok(report(x, f, iterations, evaluations, stop, history))
}
