//! Undirected graphs in compressed sparse row form: the domain of a vertex filtration.

use crate::PersistenceError;

/// An undirected simple graph on vertices `0..n`, stored as compressed adjacency lists (CSR).
///
/// Built once per domain (a mesh's edge graph, say) and reused for every function on it.
/// Memory: `n + 1` offsets and `2 E` neighbour indices (`u32`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Graph {
    offsets: Vec<usize>,
    neighbors: Vec<u32>,
}

impl Graph {
    /// Build the graph on `n_vertices` vertices from an edge list.
    ///
    /// Duplicate edges (in either orientation) are merged and self-loops dropped; each adjacency list
    /// comes out sorted. Cost `O(n + E log E)`.
    ///
    /// # Errors
    /// [`PersistenceError::EdgeOutOfRange`] if an edge names a vertex `>= n_vertices`;
    /// [`PersistenceError::InvalidArgument`] if `n_vertices` does not fit in `u32`.
    pub fn from_edges(n_vertices: usize, edges: &[[usize; 2]]) -> Result<Graph, PersistenceError> {
        if n_vertices > u32::MAX as usize {
            return Err(PersistenceError::InvalidArgument(format!(
                "{n_vertices} vertices exceed the supported maximum of {}",
                u32::MAX
            )));
        }
        let mut degree = vec![0usize; n_vertices + 1];
        for (e, &[a, b]) in edges.iter().enumerate() {
            for v in [a, b] {
                if v >= n_vertices {
                    return Err(PersistenceError::EdgeOutOfRange {
                        edge: e,
                        vertex: v,
                        n_vertices,
                    });
                }
            }
            if a != b {
                degree[a] += 1;
                degree[b] += 1;
            }
        }
        let mut offsets = vec![0usize; n_vertices + 1];
        for v in 0..n_vertices {
            offsets[v + 1] = offsets[v] + degree[v];
        }
        let mut fill = offsets.clone();
        let mut neighbors = vec![0u32; offsets[n_vertices]];
        for &[a, b] in edges {
            if a != b {
                neighbors[fill[a]] = b as u32;
                fill[a] += 1;
                neighbors[fill[b]] = a as u32;
                fill[b] += 1;
            }
        }
        // Sort and deduplicate each list, compacting in place.
        let mut out = 0usize;
        let mut new_offsets = vec![0usize; n_vertices + 1];
        for v in 0..n_vertices {
            let (s, e) = (offsets[v], offsets[v + 1]);
            neighbors[s..e].sort_unstable();
            let mut last = u32::MAX;
            for i in s..e {
                let w = neighbors[i];
                if w != last {
                    neighbors[out] = w;
                    out += 1;
                    last = w;
                }
            }
            new_offsets[v + 1] = out;
        }
        neighbors.truncate(out);
        neighbors.shrink_to_fit();
        Ok(Graph {
            offsets: new_offsets,
            neighbors,
        })
    }

    /// Number of vertices.
    pub fn n_vertices(&self) -> usize {
        self.offsets.len() - 1
    }

    /// Number of (undirected, distinct) edges.
    pub fn n_edges(&self) -> usize {
        self.neighbors.len() / 2
    }

    /// The sorted neighbours of vertex `v`. Panics if `v >= n_vertices()` (a programming error, not
    /// user input).
    pub fn neighbors(&self, v: usize) -> &[u32] {
        &self.neighbors[self.offsets[v]..self.offsets[v + 1]]
    }

    /// Every edge once, as `[a, b]` with `a < b`, in lexicographic order.
    pub fn edges(&self) -> Vec<[usize; 2]> {
        let mut out = Vec::with_capacity(self.n_edges());
        for a in 0..self.n_vertices() {
            for &b in self.neighbors(a) {
                if (b as usize) > a {
                    out.push([a, b as usize]);
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merges_duplicates_and_drops_loops() {
        let g = Graph::from_edges(4, &[[0, 1], [1, 0], [2, 2], [1, 2], [3, 1]]).unwrap();
        assert_eq!(g.n_edges(), 3);
        assert_eq!(g.neighbors(1), &[0, 2, 3]);
        assert_eq!(g.edges(), vec![[0, 1], [1, 2], [1, 3]]);
    }

    #[test]
    fn rejects_out_of_range() {
        let err = Graph::from_edges(2, &[[0, 1], [1, 5]]).unwrap_err();
        assert_eq!(
            err,
            PersistenceError::EdgeOutOfRange {
                edge: 1,
                vertex: 5,
                n_vertices: 2
            }
        );
    }
}
