//! `Pers_k`: the squared distance to the diagonal of all but the `k` most persistent points.
//!
//! For a diagram `P = {(b_i, d_i)}` stored most persistent first,
//!
//! ```text
//! Pers_k(P) = sum_{i >= k} (b_i - d_i)^2 / 2 .
//! ```
//!
//! Each term is the squared Euclidean distance from `(b_i, d_i)` to its projection
//! `mu_i = ((b_i + d_i) / 2, (b_i + d_i) / 2)` on the diagonal, so `Pers_k(P)` is exactly the squared
//! 2-Wasserstein distance from `P` to the diagram holding only its `k` most persistent points, when those
//! are matched to themselves and every other point to the diagonal (paper section 6, the simplified
//! energy after Eq. 11-12, with `k = 1`).
//!
//! Through the map `pi` (`d b_i / d f = e_{birth_vertex(i)}`, `d d_i / d f = e_{death_vertex(i)}`),
//!
//! ```text
//! dPers_k / df = sum_{i >= k} (b_i - d_i) e_{birth_vertex(i)} + (d_i - b_i) e_{death_vertex(i)}
//!              = sum_{i >= k} (d_i - b_i) (e_{death_vertex(i)} - e_{birth_vertex(i)}),
//! ```
//!
//! which is the paper's derivative `sum_i (d_i - b_i) (df(pi_d(d_i)) - df(pi_b(b_i)))` written on vertices
//! (multiply by the basis, `Phi^T`, for the gradient in coefficients). It is valid wherever the pairing
//! and the order of the `k` most persistent points do not change, i.e. almost everywhere.

use super::SparseGradient;
use crate::{Diagram, PersistenceError};

/// `Pers_k(P) = sum over all points but the first k of (b - d)^2 / 2`, with its gradient with respect to
/// the vertex values.
///
/// "The first k" are the first `k` points of `diagram.points` as stored; every diagram this crate returns
/// is sorted most persistent first ([`Diagram::sort_by_persistence`]), so they are the `k` most
/// persistent ones. If `k >= diagram.len()` the energy is `0` and the gradient empty. The gradient has
/// two entries per counted point, `(birth_vertex, b - d)` and `(death_vertex, d - b)` (repeated vertices
/// add up, see [`SparseGradient`]). Cost `O(len)`.
///
/// # Errors
/// [`PersistenceError::InvalidPoint`] for the first point (counted or not) with a non-finite birth or
/// death — in particular an essential class reported as infinite ([`crate::Essential::Infinite`]).
pub fn pers_k(diagram: &Diagram, k: usize) -> Result<(f64, SparseGradient), PersistenceError> {
    if let Some((index, p)) = diagram
        .points
        .iter()
        .enumerate()
        .find(|(_, p)| !p.birth.is_finite() || !p.death.is_finite())
    {
        return Err(PersistenceError::InvalidPoint {
            index,
            birth: p.birth,
            death: p.death,
        });
    }
    let mut energy = 0.0;
    let mut gradient = SparseGradient::new();
    for p in diagram.points.iter().skip(k) {
        let gap = p.birth - p.death;
        energy += 0.5 * gap * gap;
        gradient.push(p.birth_vertex, gap);
        gradient.push(p.death_vertex, -gap);
    }
    Ok((energy, gradient))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filtration::{persistence, PersistenceOptions};
    use crate::{Essential, Filtration, Graph};
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn path(n: usize) -> Graph {
        let edges: Vec<[usize; 2]> = (1..n).map(|i| [i - 1, i]).collect();
        Graph::from_edges(n, &edges).unwrap()
    }

    #[test]
    fn value_and_gradient_on_a_hand_example() {
        // Points (5, 0) at vertices (1, 4), essential, and (4, 2) at vertices (3, 2).
        let d = persistence(&path(5), &[1.0, 5.0, 2.0, 4.0, 0.0], Default::default()).unwrap();
        let (e0, g0) = pers_k(&d, 0).unwrap();
        assert_eq!(e0, 25.0 / 2.0 + 4.0 / 2.0);
        assert_eq!(g0.to_dense(5), vec![0.0, 5.0, -2.0, 2.0, -5.0]);
        let (e1, mut g1) = pers_k(&d, 1).unwrap();
        assert_eq!(e1, 2.0);
        g1.compact();
        assert_eq!(g1.entries, vec![(2, -2.0), (3, 2.0)]);
        let (e2, g2) = pers_k(&d, 2).unwrap();
        assert_eq!((e2, g2.entries.len()), (0.0, 0));
        assert_eq!(pers_k(&d, 7).unwrap().0, 0.0);
    }

    #[test]
    fn sublevel_diagrams_work_the_same() {
        let f = [1.0, 5.0, 2.0, 4.0, 0.0];
        let sub = PersistenceOptions {
            filtration: Filtration::Sublevel,
            essential: Essential::Paired,
        };
        let d = persistence(&path(5), &f, sub).unwrap();
        // Points (0, 5) essential, (1, 5) at (0, 1), (2, 4) at (2, 3).
        let (e, g) = pers_k(&d, 1).unwrap();
        assert_eq!(e, 16.0 / 2.0 + 4.0 / 2.0);
        assert_eq!(g.to_dense(5), vec![-4.0, 4.0, -2.0, 2.0, 0.0]);
    }

    #[test]
    fn infinite_points_are_rejected() {
        let options = PersistenceOptions {
            filtration: Filtration::Superlevel,
            essential: Essential::Infinite,
        };
        let d = persistence(&path(3), &[0.0, 1.0, 0.5], options).unwrap();
        assert_eq!(
            pers_k(&d, 1).unwrap_err(),
            PersistenceError::InvalidPoint {
                index: 0,
                birth: 1.0,
                death: f64::NEG_INFINITY
            }
        );
    }

    #[test]
    fn zero_when_at_most_k_maxima() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for k in 1..4 {
            // A path whose values rise then fall has one maximum; k disjoint such paths have k maxima.
            let mut edges = Vec::new();
            let mut f = Vec::new();
            for c in 0..k {
                let base = f.len();
                let len = rng.random_range(1..6);
                let top = rng.random_range(0..len);
                for i in 0..len {
                    f.push(c as f64 - (i as f64 - top as f64).abs() + rng.random::<f64>() * 0.1);
                    if i > 0 {
                        edges.push([base + i - 1, base + i]);
                    }
                }
            }
            let g = Graph::from_edges(f.len(), &edges).unwrap();
            let d = persistence(&g, &f, Default::default()).unwrap();
            assert!(d.len() <= k);
            let (e, grad) = pers_k(&d, k).unwrap();
            assert_eq!(e, 0.0);
            assert!(grad.entries.is_empty());
        }
    }

    fn random_graph(rng: &mut ChaCha8Rng) -> Graph {
        let n = rng.random_range(2..30);
        let m = rng.random_range(0..3 * n);
        let edges: Vec<[usize; 2]> = (0..m)
            .map(|_| [rng.random_range(0..n), rng.random_range(0..n)])
            .collect();
        Graph::from_edges(n, &edges).unwrap()
    }

    #[test]
    fn gradient_matches_central_finite_differences() {
        let mut rng = ChaCha8Rng::seed_from_u64(2018);
        let h = 1e-7;
        let mut checked = 0;
        for _ in 0..200 {
            let g = random_graph(&mut rng);
            let n = g.n_vertices();
            // Generic values: distinct with probability one, spacing ~ 1/n >> h.
            let f: Vec<f64> = (0..n).map(|_| rng.random_range(-1.0..1.0)).collect();
            for filtration in [Filtration::Superlevel, Filtration::Sublevel] {
                let options = PersistenceOptions {
                    filtration,
                    essential: Essential::Paired,
                };
                let energy = |x: &[f64], k: usize| pers_k(&persistence(&g, x, options).unwrap(), k);
                for k in 0..3 {
                    let (e, grad) = energy(&f, k).unwrap();
                    let dense = grad.to_dense(n);
                    let mut x = f.clone();
                    for v in 0..n {
                        x[v] = f[v] + h;
                        let ep = energy(&x, k).unwrap().0;
                        x[v] = f[v] - h;
                        let em = energy(&x, k).unwrap().0;
                        x[v] = f[v];
                        let fd = (ep - em) / (2.0 * h);
                        assert!(
                            (fd - dense[v]).abs() <= 1e-6 * (1.0 + e.abs()),
                            "k = {k}, vertex {v}: finite difference {fd}, gradient {}",
                            dense[v]
                        );
                        checked += 1;
                    }
                }
            }
        }
        assert!(checked > 1000);
    }
}
