//! Distances from the diagram `P_f` of a function to a fixed target diagram, with their gradients with
//! respect to the vertex values (the paper's Eq. 6-8).
//!
//! Both energies take the optimal matching `μ` of [`crate::distance`] as fixed (it is locally constant
//! at generic `f`, paper Lemma 1) and differentiate through the map `pi`:
//! `d b_i / d f = e_{birth_vertex(i)}`, `d d_i / d f = e_{death_vertex(i)}`.
//!
//! * [`bottleneck_to`] — `d_B(P_f, T)`; the gradient flows through the single critical pair
//!   (Eq. 6-7).
//! * [`wasserstein2_sq_to`] — `W_2(P_f, T)^2 = min_μ Σ (b - μ(b))^2 + (d - μ(d))^2` with the Euclidean
//!   ground metric (Eq. 8); points of `P_f` matched to the diagonal go to their projection
//!   `((b+d)/2, (b+d)/2)`.

use super::SparseGradient;
use crate::distance::{bottleneck, diagonal_projection, wasserstein};
use crate::{Diagram, PersistenceError};

/// `sign(x)` with `sign(0) = 0`.
fn sign(x: f64) -> f64 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

fn finite_coordinates(diagram: &Diagram) -> Result<Vec<[f64; 2]>, PersistenceError> {
    for (index, p) in diagram.points.iter().enumerate() {
        if !p.birth.is_finite() || !p.death.is_finite() {
            return Err(PersistenceError::InvalidArgument(format!(
                "diagram point {index} is ({}, {}): energies need finite points, compute the \
                 diagram with Essential::Paired",
                p.birth, p.death
            )));
        }
    }
    Ok(diagram.coordinates())
}

/// `d_B(P_f, target)` and its gradient with respect to the vertex values (paper Eq. 6-7).
///
/// `diagram` is `P_f` (finite points; `Essential::Paired`), `target` a fixed diagram (m x 2, may hold
/// infinite points, which make the distance `+∞`). With `(p, q)` the critical pair of
/// [`bottleneck()`]:
/// * `p = (b, d)` of `P_f` matched to a target point `q`: `d_B = max(|b - q_0|, |d - q_1|)`; the
///   gradient is `sign(b - q_0)` at `birth_vertex` if the birth term is the larger, `sign(d - q_1)` at
///   `death_vertex` if the death term is; on a tie (a non-differentiable point) this returns the
///   minimal-norm subgradient, half of each;
/// * `p` matched to the diagonal: `d_B = |b - d| / 2`, gradient `sign(b - d)/2` at `birth_vertex` and
///   `-sign(b - d)/2` at `death_vertex`;
/// * a target point matched to the diagonal, or two empty diagrams: the distance does not depend on
///   `f` there; gradient zero.
///
/// Cost: one [`bottleneck()`] call.
///
/// # Errors
/// [`PersistenceError::InvalidArgument`] if `diagram` has an infinite point;
/// [`PersistenceError::InvalidPoint`] for an invalid target point.
pub fn bottleneck_to(
    diagram: &Diagram,
    target: &[[f64; 2]],
) -> Result<(f64, SparseGradient), PersistenceError> {
    let coords = finite_coordinates(diagram)?;
    let res = bottleneck(&coords, target)?;
    let mut grad = SparseGradient::new();
    if let Some(c) = res.critical {
        if let Some(i) = c.a {
            let p = &diagram.points[i];
            match c.b {
                Some(j) => {
                    let q = target[j];
                    let (db, dd) = (p.birth - q[0], p.death - q[1]);
                    let (ab, ad) = (db.abs(), dd.abs());
                    if ab > ad {
                        grad.push(p.birth_vertex, sign(db));
                    } else if ad > ab {
                        grad.push(p.death_vertex, sign(dd));
                    } else {
                        grad.push(p.birth_vertex, 0.5 * sign(db));
                        grad.push(p.death_vertex, 0.5 * sign(dd));
                    }
                }
                None => {
                    let s = sign(p.birth - p.death);
                    grad.push(p.birth_vertex, 0.5 * s);
                    grad.push(p.death_vertex, -0.5 * s);
                }
            }
        }
    }
    Ok((res.distance, grad))
}

/// `W_2(P_f, target)^2` (order 2, Euclidean ground metric, squared) and its gradient (paper Eq. 8).
///
/// Value: the `cost` of [`wasserstein()`]`(P_f, target, 2.0, 2.0)`,
/// `Σ_i (b_i - μ(b_i))^2 + (d_i - μ(d_i))^2` plus the squared distances of unmatched target points to
/// the diagonal, where `μ(p) = ((b+d)/2, (b+d)/2)` for a point of `P_f` matched to the diagonal.
/// Gradient: `2 (b_i - μ(b_i))` at `birth_vertex(i)` and `2 (d_i - μ(d_i))` at `death_vertex(i)` for
/// every point of `P_f` (for a diagonal match these are `b - d` and `d - b`). Cost: one
/// [`wasserstein()`] call.
///
/// # Errors
/// [`PersistenceError::InvalidArgument`] if `diagram` has an infinite point;
/// [`PersistenceError::InvalidPoint`] for an invalid target point.
pub fn wasserstein2_sq_to(
    diagram: &Diagram,
    target: &[[f64; 2]],
) -> Result<(f64, SparseGradient), PersistenceError> {
    let coords = finite_coordinates(diagram)?;
    let res = wasserstein(&coords, target, 2.0, 2.0)?;
    let mut grad = SparseGradient::new();
    for pair in &res.matching.pairs {
        if let Some(i) = pair.a {
            let p = &diagram.points[i];
            let mu = match pair.b {
                Some(j) => target[j],
                None => diagonal_projection([p.birth, p.death]),
            };
            grad.push(p.birth_vertex, 2.0 * (p.birth - mu[0]));
            grad.push(p.death_vertex, 2.0 * (p.death - mu[1]));
        }
    }
    Ok((res.cost, grad))
}
