//! Slow, obviously-correct reference implementations that the tests hold the fast algorithms to.
//!
//! Nothing here is meant for production sizes: each function states its (poor) cost. They are public so
//! that integration tests and downstream crates can use the same references.
//!
//! # Persistence
//!
//! [`persistence_brute_force`] and [`local_maxima_count`] re-derive the 0-dimensional diagram of
//! [`crate::filtration`] from its definition, sharing no code with it: the total order is produced by a
//! comparison sort on the comparator written out literally, and the components of every super-level
//! set are recomputed from scratch by breadth-first search.

use crate::{Diagram, Essential, Filtration, Graph, PersistenceError, PersistencePoint};
use std::cmp::Ordering;
use std::collections::VecDeque;

// ---------------------------------------------------------------------------------------------------
// Persistence
// ---------------------------------------------------------------------------------------------------

/// Check lengths and finiteness as [`crate::filtration::persistence`] does.
fn validate(graph: &Graph, values: &[f64]) -> Result<(), PersistenceError> {
    if values.len() != graph.n_vertices() {
        return Err(PersistenceError::LengthMismatch {
            expected: graph.n_vertices(),
            got: values.len(),
        });
    }
    for (index, &value) in values.iter().enumerate() {
        if !value.is_finite() {
            return Err(PersistenceError::NonFiniteValue { index, value });
        }
    }
    Ok(())
}

/// Whether `u` strictly precedes `v` in the super-level total order of the (finite) values `s`:
/// `s(u) > s(v)`, or `s(u) == s(v)` and `u < v`.
fn precedes(s: &[f64], u: usize, v: usize) -> bool {
    s[u] > s[v] || (s[u] == s[v] && u < v)
}

/// The vertices sorted in the super-level total order of `s`, by a comparison sort.
fn total_order(s: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..s.len()).collect();
    order.sort_by(|&u, &v| {
        if u == v {
            Ordering::Equal
        } else if precedes(s, u, v) {
            Ordering::Less
        } else {
            Ordering::Greater
        }
    });
    order
}

/// For every vertex with `inside[v]`, the vertex of its connected component (in the subgraph induced by
/// `inside`) with the smallest `position`; `usize::MAX` for the others. Plain BFS, `O(N + E)`.
fn oldest_of_components(graph: &Graph, inside: &[bool], position: &[usize]) -> Vec<usize> {
    let n = graph.n_vertices();
    let mut label = vec![usize::MAX; n];
    let mut seen = vec![false; n];
    let mut queue = VecDeque::new();
    for start in 0..n {
        if !inside[start] || seen[start] {
            continue;
        }
        let mut members = vec![start];
        seen[start] = true;
        queue.push_back(start);
        while let Some(u) = queue.pop_front() {
            for &w in graph.neighbors(u) {
                let w = w as usize;
                if inside[w] && !seen[w] {
                    seen[w] = true;
                    members.push(w);
                    queue.push_back(w);
                }
            }
        }
        let oldest = *members
            .iter()
            .min_by_key(|&&u| position[u])
            .unwrap_or(&start);
        for u in members {
            label[u] = oldest;
        }
    }
    label
}

/// The 0-dimensional persistence diagram by brute force, for testing
/// [`crate::filtration::persistence`].
///
/// Same definition (total order with ties by index, elder rule, essential classes per [`Essential`]),
/// computed differently: for each prefix `v_0..v_t` of the total order, the connected components of the
/// induced subgraph are recomputed by BFS and each is named by its oldest vertex; a name present after
/// step `t - 1` and absent after step `t` is a class born at that vertex and dying at `v_t`. The
/// essential class of each component of the whole graph dies at the component's last vertex in the order.
/// Output sorted by [`Diagram::sort_by_persistence`]. Cost `O(N (N + E))` time, `O(N)` memory.
///
/// # Errors
/// [`PersistenceError::LengthMismatch`] and [`PersistenceError::NonFiniteValue`], as the fast version.
pub fn persistence_brute_force(
    graph: &Graph,
    values: &[f64],
    options: crate::filtration::PersistenceOptions,
) -> Result<Diagram, PersistenceError> {
    validate(graph, values)?;
    let n = values.len();
    // Sub-level is the super-level order of -f.
    let s: Vec<f64> = match options.filtration {
        Filtration::Superlevel => values.to_vec(),
        Filtration::Sublevel => values.iter().map(|x| -x).collect(),
    };
    let order = total_order(&s);
    let mut position = vec![0usize; n];
    for (i, &v) in order.iter().enumerate() {
        position[v] = i;
    }
    let mut inside = vec![false; n];
    let mut alive: Vec<usize> = Vec::new();
    let mut points = Vec::new();
    for &v in &order {
        inside[v] = true;
        let label = oldest_of_components(graph, &inside, &position);
        let mut now: Vec<usize> = (0..n).filter(|&u| inside[u]).map(|u| label[u]).collect();
        now.sort_unstable();
        now.dedup();
        for &a in &alive {
            if now.binary_search(&a).is_err() {
                points.push(PersistencePoint {
                    birth: values[a],
                    death: values[v],
                    birth_vertex: a,
                    death_vertex: v,
                    essential: false,
                });
            }
        }
        alive = now;
    }
    // Essential classes: one per component of the whole graph.
    let label = oldest_of_components(graph, &inside, &position);
    for &a in &alive {
        let last = (0..n)
            .filter(|&u| label[u] == a)
            .max_by_key(|&u| position[u])
            .unwrap_or(a);
        let death = match (options.essential, options.filtration) {
            (Essential::Paired, _) => values[last],
            (Essential::Infinite, Filtration::Superlevel) => f64::NEG_INFINITY,
            (Essential::Infinite, Filtration::Sublevel) => f64::INFINITY,
        };
        points.push(PersistencePoint {
            birth: values[a],
            death,
            birth_vertex: a,
            death_vertex: last,
            essential: true,
        });
    }
    let mut diagram = Diagram {
        points,
        filtration: options.filtration,
    };
    diagram.sort_by_persistence();
    Ok(diagram)
}

/// The number of local maxima of `values` in the super-level total order: vertices `v` that precede
/// every neighbour `w` (`f(v) > f(w)`, or `f(v) == f(w)` and `v < w`). Isolated vertices count. For
/// local minima in the sub-level order, pass `-f`. This is the number of points of every 0-dimensional
/// super-level diagram (essential ones included). Cost `O(N + E)`.
///
/// # Errors
/// [`PersistenceError::LengthMismatch`] and [`PersistenceError::NonFiniteValue`], as the fast version.
pub fn local_maxima_count(graph: &Graph, values: &[f64]) -> Result<usize, PersistenceError> {
    validate(graph, values)?;
    Ok((0..values.len())
        .filter(|&v| {
            graph
                .neighbors(v)
                .iter()
                .all(|&w| precedes(values, v, w as usize))
        })
        .count())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::filtration::PersistenceOptions;

    #[test]
    fn brute_force_on_a_hand_example() {
        // Path 0 - 1 - 2 - 3 - 4 with values 1, 5, 2, 4, 0.
        let g = Graph::from_edges(5, &[[0, 1], [1, 2], [2, 3], [3, 4]]).unwrap();
        let f = [1.0, 5.0, 2.0, 4.0, 0.0];
        let d = persistence_brute_force(&g, &f, PersistenceOptions::default()).unwrap();
        let got: Vec<_> = d
            .points
            .iter()
            .map(|p| (p.birth_vertex, p.death_vertex, p.essential))
            .collect();
        assert_eq!(got, vec![(1, 4, true), (3, 2, false)]);
        assert_eq!(local_maxima_count(&g, &f).unwrap(), 2);
        assert_eq!(
            local_maxima_count(&g, &f[..3]).unwrap_err(),
            PersistenceError::LengthMismatch {
                expected: 5,
                got: 3
            }
        );
    }

    #[test]
    fn total_order_breaks_ties_by_index() {
        assert_eq!(
            total_order(&[1.0, 2.0, 1.0, 2.0, -0.0, 0.0]),
            vec![1, 3, 0, 2, 4, 5]
        );
    }
}
