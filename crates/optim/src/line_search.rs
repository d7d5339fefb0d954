//! A monotone bracketing line search for the (strong or weak) Wolfe conditions
//! (Nocedal & Wright, *Numerical Optimization*, 2nd ed., Algorithms 3.5 and 3.6, with the
//! safeguarded cubic interpolation of section 3.5 and the extrapolation bounds of Moré & Thuente,
//! *Line search algorithms with guaranteed sufficient decrease*, ACM TOMS 20(3), 1994).
//!
//! Along a descent direction `d` at `x`, with `phi(a) = E(x + a d)`, `phi'(a) = g(x + a d) . d`,
//! `phi'(0) < 0`, a step `a > 0` is
//!
//! * *acceptable* if `phi(a) <= phi(0) + c1 a phi'(0)` **and** `phi(a) < phi(0)` (Armijo, with the
//!   strict decrease written out so that rounding can never accept an equal energy);
//! * *strong Wolfe* if moreover `|phi'(a)| <= c2 |phi'(0)|`, *weak Wolfe* if moreover
//!   `phi'(a) >= c2 phi'(0)` (the search is the same, only the curvature test differs; the weak
//!   form accepts steps across a kink, which is what lets BFGS learn the kink — Lewis & Overton,
//!   *Nonsmooth optimization via quasi-Newton methods*, Math. Program. 141, 2013).
//!
//! The search brackets (expanding the step by cubic extrapolation into
//! `[a + 1.1 (a - a_prev), a + 4 (a - a_prev)]`), then zooms: cubic interpolation of the two
//! bracket ends, quadratic when the cubic has no minimiser, the trial clamped to at least 0.1% of
//! the bracket width from its ends; bisection when an end is non-finite or when two zoom steps
//! did not shrink the bracket to 2/3 of its width (Moré & Thuente's safeguard), so the bracket
//! shrinks geometrically. Within the zoom a trial whose energy ties the best one at rounding level
//! replaces it (slopes still separate points there). A trial whose energy or gradient is NaN
//! or infinite is treated as "too far": it becomes the upper end of the bracket and is never
//! accepted.
//!
//! Monotonicity is the contract: the search returns a Wolfe point, or else the acceptable
//! trial of lowest energy seen (if the budget ran out or the bracket collapsed — this is what
//! happens at the kinks of piecewise smooth energies, where `phi'` jumps), or reports that no trial
//! decreased the energy. It never returns a point with `phi(a) >= phi(0)`.
//!
//! Cost: one objective evaluation per trial, at most `max_evals` trials.

/// The one-dimensional restriction `phi(a) = E(x + a d)` seen by the line search.
pub(crate) trait LineFunction {
    /// Evaluates `(phi(a), phi'(a))`, or `None` if either is NaN or infinite.
    fn eval(&mut self, alpha: f64) -> Option<(f64, f64)>;
    /// Records the trial evaluated last as the current best acceptable point (the search calls
    /// this only for acceptable trials — strictly below `phi(0)` — each of energy no higher than
    /// the previous one).
    fn keep(&mut self);
}

/// Constants of the search.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LineSearchParams {
    pub c1: f64,
    pub c2: f64,
    pub max_evals: usize,
    /// Strong (`|phi'(a)| <= c2 |phi'(0)|`) or weak (`phi'(a) >= c2 phi'(0)`) curvature condition.
    pub strong: bool,
}

/// Outcome of a search.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum LineSearchStatus {
    /// The returned step satisfies the (strong or weak, as asked) Wolfe conditions.
    Wolfe,
    /// The returned step is acceptable (sufficient and strict decrease) but the curvature
    /// condition was not met within the budget.
    SufficientDecrease,
    /// No trial decreased the energy; nothing was kept.
    NoDecrease,
}

/// The step found: `alpha`, `phi(alpha)`, `phi'(alpha)` (meaningless for `NoDecrease`).
#[derive(Clone, Copy, Debug)]
#[cfg_attr(not(test), allow(dead_code))] // the driver reads the kept buffers, the tests the scalars
pub(crate) struct LineSearchResult {
    pub status: LineSearchStatus,
    pub alpha: f64,
    pub energy: f64,
    pub slope: f64,
    pub evaluations: usize,
}

#[derive(Clone, Copy, Debug)]
struct Point {
    a: f64,
    f: f64,
    d: f64,
}

impl Point {
    fn finite(&self) -> bool {
        self.f.is_finite() && self.d.is_finite()
    }
}

/// Minimiser of the cubic interpolating `(a, fa, da)` and `(b, fb, db)` (N&W eq. 3.59), if any.
fn cubic_minimizer(p: Point, q: Point) -> Option<f64> {
    let d1 = p.d + q.d - 3.0 * (p.f - q.f) / (p.a - q.a);
    let disc = d1 * d1 - p.d * q.d;
    if disc.is_nan() || disc < 0.0 {
        return None;
    }
    let d2 = (q.a - p.a).signum() * disc.sqrt();
    let a = q.a - (q.a - p.a) * (q.d + d2 - d1) / (q.d - p.d + 2.0 * d2);
    a.is_finite().then_some(a)
}

/// Minimiser of the quadratic interpolating `fa`, `da` at `a` and `fb` at `b`, if convex.
fn quadratic_minimizer(p: Point, q: Point) -> Option<f64> {
    let h = q.a - p.a;
    let curv = q.f - p.f - p.d * h;
    if curv.is_nan() || curv <= 0.0 {
        return None;
    }
    let a = p.a - p.d * h * h / (2.0 * curv);
    a.is_finite().then_some(a)
}

/// Searches for a Wolfe step (strong or weak per `params.strong`) from the trial `alpha0 > 0`.
///
/// `f0 = phi(0)` and `slope0 = phi'(0) < 0` (the caller guarantees descent).
pub(crate) fn wolfe_search<L: LineFunction>(
    fun: &mut L,
    f0: f64,
    slope0: f64,
    alpha0: f64,
    params: LineSearchParams,
) -> LineSearchResult {
    let mut search = Search {
        f0,
        slope0,
        params,
        evals: 0,
        best: None,
    };
    search.run(fun, alpha0)
}

struct Search {
    f0: f64,
    slope0: f64,
    params: LineSearchParams,
    evals: usize,
    best: Option<Point>,
}

impl Search {
    fn acceptable(&self, p: &Point) -> bool {
        p.finite() && p.f < self.f0 && p.f <= self.f0 + self.params.c1 * p.a * self.slope0
    }

    fn curvature(&self, p: &Point) -> bool {
        if self.params.strong {
            p.d.abs() <= -self.params.c2 * self.slope0
        } else {
            p.d >= self.params.c2 * self.slope0
        }
    }

    fn evaluate<L: LineFunction>(&mut self, fun: &mut L, a: f64) -> Point {
        self.evals += 1;
        match fun.eval(a) {
            Some((f, d)) if f.is_finite() && d.is_finite() => Point { a, f, d },
            _ => Point {
                a,
                f: f64::NAN,
                d: f64::NAN,
            },
        }
    }

    fn result(&self, status: LineSearchStatus) -> LineSearchResult {
        match (status, self.best) {
            (LineSearchStatus::NoDecrease, _) | (_, None) => LineSearchResult {
                status: LineSearchStatus::NoDecrease,
                alpha: 0.0,
                energy: self.f0,
                slope: self.slope0,
                evaluations: self.evals,
            },
            (status, Some(p)) => LineSearchResult {
                status,
                alpha: p.a,
                energy: p.f,
                slope: p.d,
                evaluations: self.evals,
            },
        }
    }

    fn finish(&self) -> LineSearchResult {
        if self.best.is_some() {
            self.result(LineSearchStatus::SufficientDecrease)
        } else {
            self.result(LineSearchStatus::NoDecrease)
        }
    }

    fn run<L: LineFunction>(&mut self, fun: &mut L, alpha0: f64) -> LineSearchResult {
        let mut prev = Point {
            a: 0.0,
            f: self.f0,
            d: self.slope0,
        };
        let mut a = alpha0;
        loop {
            if self.evals >= self.params.max_evals || !(a.is_finite() && a > 0.0) {
                return self.finish();
            }
            let cur = self.evaluate(fun, a);
            if !cur.finite() || !self.acceptable(&cur) || (prev.a > 0.0 && cur.f >= prev.f) {
                return self.zoom(fun, prev, cur);
            }
            fun.keep();
            self.best = Some(cur);
            if self.curvature(&cur) {
                return self.result(LineSearchStatus::Wolfe);
            }
            if cur.d >= 0.0 {
                return self.zoom(fun, cur, prev);
            }
            // Still descending: extrapolate within [a + 1.1 w, a + 4 w], w = a - a_prev.
            let w = cur.a - prev.a;
            let (lo, hi) = (cur.a + 1.1 * w, cur.a + 4.0 * w);
            let next = cubic_minimizer(prev, cur)
                .filter(|t| *t > cur.a)
                .map_or(hi, |t| t.clamp(lo, hi));
            prev = cur;
            a = next;
        }
    }

    /// N&W Algorithm 3.6. Invariants: `lo` is the start point or the best acceptable trial so far;
    /// the bracket between `lo` and `hi` contains Wolfe points (or `hi` is non-finite).
    fn zoom<L: LineFunction>(
        &mut self,
        fun: &mut L,
        mut lo: Point,
        mut hi: Point,
    ) -> LineSearchResult {
        // Widths of the bracket at the last two steps: if two steps did not shrink it to 2/3, the
        // next trial is a bisection (the safeguard of Moré & Thuente), so the bracket shrinks
        // geometrically while interpolation gives fast convergence in the smooth case.
        let mut widths = [f64::INFINITY; 2];
        loop {
            if self.evals >= self.params.max_evals {
                return self.finish();
            }
            let width = hi.a - lo.a;
            if width.abs() <= 4.0 * f64::EPSILON * lo.a.abs().max(hi.a.abs()) {
                return self.finish();
            }
            let mid = lo.a + 0.5 * width;
            let stalled = width.abs() > (2.0 / 3.0) * widths[1];
            widths = [width.abs(), widths[0]];
            let guess = if hi.finite() && !stalled {
                cubic_minimizer(lo, hi).or_else(|| quadratic_minimizer(lo, hi))
            } else {
                None
            };
            // Keep the trial strictly inside the bracket, at least 0.1% of its width from the ends.
            let (inner_lo, inner_hi) = {
                let (l, h) = (lo.a + 1e-3 * width, hi.a - 1e-3 * width);
                (l.min(h), l.max(h))
            };
            let a = guess.map_or(mid, |t| t.clamp(inner_lo, inner_hi));
            let cur = self.evaluate(fun, a);
            // Ties with lo are accepted (lo is then replaced by the point of better slope): near the
            // minimiser energies agree to rounding while slopes still tell points apart. Every
            // acceptable point is strictly below phi(0) in any case.
            if !cur.finite() || !self.acceptable(&cur) || cur.f > lo.f {
                hi = cur;
                continue;
            }
            fun.keep();
            self.best = Some(cur);
            if self.curvature(&cur) {
                return self.result(LineSearchStatus::Wolfe);
            }
            if cur.d * (hi.a - lo.a) >= 0.0 {
                hi = lo;
            }
            lo = cur;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Closure<F: FnMut(f64) -> (f64, f64)> {
        f: F,
        last: f64,
        kept: Vec<f64>,
    }

    impl<F: FnMut(f64) -> (f64, f64)> LineFunction for Closure<F> {
        fn eval(&mut self, a: f64) -> Option<(f64, f64)> {
            self.last = a;
            let (f, d) = (self.f)(a);
            (f.is_finite() && d.is_finite()).then_some((f, d))
        }
        fn keep(&mut self) {
            self.kept.push(self.last);
        }
    }

    /// The six test functions of Moré & Thuente (1994), section 5, with their derivatives.
    fn more_thuente(k: usize) -> Box<dyn Fn(f64) -> (f64, f64)> {
        match k {
            1 => Box::new(|a: f64| {
                let b = 2.0;
                (-a / (a * a + b), (a * a - b) / (a * a + b).powi(2))
            }),
            2 => Box::new(|a: f64| {
                let t = a + 0.004;
                (
                    t.powi(5) - 2.0 * t.powi(4),
                    5.0 * t.powi(4) - 8.0 * t.powi(3),
                )
            }),
            3 => Box::new(|a: f64| {
                let (b, l) = (0.01, 39.0);
                let pi = std::f64::consts::PI;
                let (f0, d0) = if a <= 1.0 - b {
                    (1.0 - a, -1.0)
                } else if a >= 1.0 + b {
                    (a - 1.0, 1.0)
                } else {
                    ((a - 1.0).powi(2) / (2.0 * b) + b / 2.0, (a - 1.0) / b)
                };
                let s = 2.0 * (1.0 - b) / (l * pi) * (l * pi * a / 2.0).sin();
                let ds = (1.0 - b) * (l * pi * a / 2.0).cos();
                (f0 + s, d0 + ds)
            }),
            _ => {
                let (b1, b2) = match k {
                    4 => (0.001, 0.001),
                    5 => (0.01, 0.001),
                    _ => (0.001, 0.01),
                };
                Box::new(move |a: f64| {
                    let g = |b: f64| (1.0 + b * b).sqrt() - b;
                    let u = ((1.0 - a).powi(2) + b2 * b2).sqrt();
                    let v = (a * a + b1 * b1).sqrt();
                    (
                        g(b1) * u + g(b2) * v,
                        -g(b1) * (1.0 - a) / u + g(b2) * a / v,
                    )
                })
            }
        }
    }

    #[test]
    fn more_thuente_functions_reach_strong_wolfe_points_monotonically() {
        let mut evals = Vec::new();
        for k in 1..=6 {
            let phi = more_thuente(k);
            // The derivatives above are themselves checked by central differences.
            for a in [0.3, 0.77, 1.9] {
                let h = 1e-6;
                let fd = (phi(a + h).0 - phi(a - h).0) / (2.0 * h);
                assert!(
                    (fd - phi(a).1).abs() < 1e-5 * (1.0 + fd.abs()),
                    "function {k}"
                );
            }
            let (c1, c2) = if k <= 2 { (1e-3, 0.1) } else { (1e-3, 1e-3) };
            let (c1, c2) = if k == 3 { (0.1, 0.1) } else { (c1, c2) };
            for alpha0 in [1e-3, 1e-1, 1e1, 1e3] {
                let (f0, d0) = phi(0.0);
                assert!(d0 < 0.0);
                let mut fun = Closure {
                    f: |a| phi(a),
                    last: 0.0,
                    kept: vec![],
                };
                let params = LineSearchParams {
                    c1,
                    c2,
                    max_evals: 40,
                    strong: true,
                };
                let r = wolfe_search(&mut fun, f0, d0, alpha0, params);
                assert_eq!(
                    r.status,
                    LineSearchStatus::Wolfe,
                    "function {k} alpha0 {alpha0}"
                );
                let (f, d) = phi(r.alpha);
                assert!(f <= f0 + c1 * r.alpha * d0 && f < f0);
                assert!(d.abs() <= -c2 * d0 * (1.0 + 1e-12));
                assert_eq!((r.energy, r.slope), (f, d));
                assert_eq!(*fun.kept.last().unwrap(), r.alpha);
                // Every kept trial is below phi(0) and no higher than the previous one.
                let energies: Vec<f64> = fun.kept.iter().map(|&a| phi(a).0).collect();
                assert!(energies.windows(2).all(|w| w[1] <= w[0]) && energies[0] < f0);
                evals.push((k, alpha0, r.evaluations));
            }
        }
        // Evaluations Moré & Thuente report for their algorithm (Tables 1-6, alpha0 = 1e-3, 1e-1,
        // 1e1, 1e3); ours must stay within twice theirs plus two (measured: 7 4 1 4 | 11 9 9 13 |
        // 11 10 10 15 | 4 1 3 4 | 6 3 6 8 | 17 18 7 22).
        let theirs = [
            [6, 3, 1, 4],
            [12, 8, 8, 11],
            [12, 12, 10, 13],
            [4, 1, 3, 4],
            [6, 3, 7, 8],
            [13, 11, 8, 11],
        ];
        for (i, &(k, _, e)) in evals.iter().enumerate() {
            assert!(e <= 2 * theirs[k - 1][i % 4] + 2, "{evals:?}");
        }
    }

    #[test]
    fn non_finite_trials_shrink_the_step_and_are_never_kept() {
        // phi(a) = (a - 0.5)^2 on a < 0.6, NaN beyond: from alpha0 = 100 the search must back off.
        let phi = |a: f64| {
            if a < 0.6 {
                ((a - 0.5).powi(2), 2.0 * (a - 0.5))
            } else {
                (f64::NAN, f64::NAN)
            }
        };
        let mut fun = Closure {
            f: phi,
            last: 0.0,
            kept: vec![],
        };
        let (f0, d0) = phi(0.0);
        let params = LineSearchParams {
            c1: 1e-4,
            c2: 0.9,
            max_evals: 30,
            strong: true,
        };
        let r = wolfe_search(&mut fun, f0, d0, 100.0, params);
        assert_ne!(r.status, LineSearchStatus::NoDecrease);
        assert!(r.alpha < 0.6 && r.energy < f0);
        assert!(fun.kept.iter().all(|&a| a < 0.6));
    }

    #[test]
    fn ascent_in_disguise_reports_no_decrease() {
        // The slope claims descent but the energy only increases: nothing may be accepted.
        let phi = |a: f64| (a * a + a, -1.0);
        let mut fun = Closure {
            f: phi,
            last: 0.0,
            kept: vec![],
        };
        let params = LineSearchParams {
            c1: 1e-4,
            c2: 0.9,
            max_evals: 20,
            strong: true,
        };
        let r = wolfe_search(&mut fun, 0.0, -1.0, 1.0, params);
        assert_eq!(r.status, LineSearchStatus::NoDecrease);
        assert!(fun.kept.is_empty());
        assert_eq!(r.evaluations, 20);
    }

    #[test]
    fn kink_returns_sufficient_decrease_or_wolfe_point_below_start() {
        // phi(a) = |a - 1| - a/2 ... a V with minimum at 1 where phi' jumps from -1.5 to 0.5:
        // no strong Wolfe point with c2 = 0.1 exists, the search must still decrease.
        let phi = |a: f64| ((a - 1.0).abs() - 0.5 * a, if a < 1.0 { -1.5 } else { 0.5 });
        let mut fun = Closure {
            f: phi,
            last: 0.0,
            kept: vec![],
        };
        let params = LineSearchParams {
            c1: 1e-4,
            c2: 0.1,
            max_evals: 20,
            strong: true,
        };
        let r = wolfe_search(&mut fun, 1.0, -1.5, 3.0, params);
        assert_eq!(r.status, LineSearchStatus::SufficientDecrease);
        assert!(r.energy < 1.0);
        assert!((r.alpha - 1.0).abs() < 0.1, "alpha {}", r.alpha);
    }

    #[test]
    fn weak_wolfe_steps_across_a_kink() {
        // Same V as above: the weak condition accepts the first trial beyond the kink, where
        // phi' = 0.5 >= c2 phi'(0), so the pair (s, y) sees the jump of the derivative.
        let phi = |a: f64| ((a - 1.0).abs() - 0.5 * a, if a < 1.0 { -1.5 } else { 0.5 });
        let mut fun = Closure {
            f: phi,
            last: 0.0,
            kept: vec![],
        };
        let params = LineSearchParams {
            c1: 1e-4,
            c2: 0.1,
            max_evals: 20,
            strong: false,
        };
        let r = wolfe_search(&mut fun, 1.0, -1.5, 1.5, params);
        assert_eq!(r.status, LineSearchStatus::Wolfe);
        assert_eq!((r.alpha, r.slope, r.evaluations), (1.5, 0.5, 1));
        assert!(r.energy < 1.0);
    }
}
