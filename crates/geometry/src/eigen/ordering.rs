//! Fill-reducing orderings for the sparse Cholesky factorisations of mesh matrices.
//!
//! [`nested_dissection`] is George's graph nested dissection with level-structure separators: a
//! connected vertex set is split by the breadth-first level that holds its median vertex, counted
//! from a pseudo-peripheral vertex; the two sides are ordered first (recursively), the separator
//! last. Eliminating a side never creates fill in the other, so the factor of a planar or 2-manifold
//! mesh graph keeps `O(n log n)` entries (separators of `O(sqrt n)` vertices), against the faster
//! growth that minimum-degree orderings show on large meshes.
//!
//! The ordering depends only on the sparsity pattern and the vertex numbering (ties are broken by
//! the smallest index), so it is deterministic and independent of the thread count.

use faer::sparse::SymbolicSparseColMatRef;

/// Sets of at most this many vertices are not split further (they are ordered as given).
pub const LEAF_SIZE: usize = 64;

/// Breadth-first passes of the pseudo-peripheral vertex search per split (George and Liu's
/// heuristic stops earlier when the eccentricity stops growing).
const PERIPHERAL_PASSES: usize = 3;

/// A nested-dissection elimination order of the symmetric sparsity pattern `a` (`n x n`; both
/// triangles or either one may be stored, the diagonal is ignored): `order[p]` is the vertex
/// eliminated at position `p`, a permutation of `0..n`. Pass it to faer as the forward array of
/// `SymmetricOrdering::Custom` (see [`inverse_permutation`]).
///
/// Method (see the module documentation): for each vertex set, in a work list,
/// * a set of at most [`LEAF_SIZE`] vertices is emitted in increasing index order;
/// * a disconnected set is split into the component of its smallest vertex and the rest, without a
///   separator;
/// * a connected set is given breadth-first levels from a pseudo-peripheral vertex; the separator
///   is the level `L` that holds the median vertex, minus the vertices of `L` with no neighbour in
///   level `L + 1` (they move to the first side); levels before `L` form the first side, levels
///   after it the second. The sides take the first positions of the set's range, the separator the
///   last.
///
/// Cost: `O(nnz)` per level of the dissection tree, `O(nnz log n)` in all for mesh graphs; memory
/// `O(n)` besides the symmetrised adjacency (`O(nnz)`).
///
/// # Panics
/// If `a` is not square.
pub fn nested_dissection(a: SymbolicSparseColMatRef<'_, usize>) -> Vec<usize> {
    let n = a.nrows();
    assert_eq!(a.ncols(), n, "nested_dissection: the pattern is not square");
    let (ptr, adj) = symmetric_adjacency(a);
    let mut order = vec![usize::MAX; n];
    let mut g = Levels {
        ptr: &ptr,
        adj: &adj,
        stamp: vec![0; n],
        level: vec![usize::MAX; n],
    };
    let mut tasks: Vec<(Vec<usize>, usize)> = vec![((0..n).collect(), 0)];
    let mut next_stamp = 0usize;
    let mut visit = Vec::new();
    let mut visit2 = Vec::new();
    while let Some((mut set, lo)) = tasks.pop() {
        if set.len() <= LEAF_SIZE {
            set.sort_unstable();
            order[lo..lo + set.len()].copy_from_slice(&set);
            continue;
        }
        next_stamp += 1;
        let s = next_stamp;
        for &v in &set {
            g.stamp[v] = s;
        }
        let start = *set.iter().min().expect("set is not empty");
        let mut depth = g.bfs(s, &set, start, &mut visit);
        if visit.len() < set.len() {
            // Disconnected: the component of `start`, then the rest.
            let rest: Vec<usize> = set
                .iter()
                .copied()
                .filter(|&v| g.level[v] == usize::MAX)
                .collect();
            let len = visit.len();
            tasks.push((rest, lo + len));
            tasks.push((visit.clone(), lo));
            continue;
        }
        // Pseudo-peripheral root: restart from the smallest-degree vertex of the last level
        // while the eccentricity grows.
        for _ in 1..PERIPHERAL_PASSES {
            let far = visit
                .iter()
                .rev()
                .copied()
                .take_while(|&v| g.level[v] == depth - 1)
                .min_by_key(|&v| (ptr[v + 1] - ptr[v], v))
                .expect("the last level is not empty");
            let depth2 = g.bfs(s, &set, far, &mut visit2);
            std::mem::swap(&mut visit, &mut visit2);
            let grew = depth2 > depth;
            depth = depth2;
            if !grew {
                break;
            }
        }
        if depth < 3 {
            // No level leaves both sides non-empty (a near-clique): emit as a leaf.
            set.sort_unstable();
            order[lo..lo + set.len()].copy_from_slice(&set);
            continue;
        }
        // The level of the median vertex in visiting order (visit is sorted by level), kept
        // strictly inside so that both sides are non-empty.
        let median = g.level[visit[visit.len() / 2]].clamp(1, depth - 2);
        let mut first = Vec::new();
        let mut second = Vec::new();
        let mut sep = Vec::new();
        for &v in &visit {
            let l = g.level[v];
            if l < median {
                first.push(v);
            } else if l > median {
                second.push(v);
            } else if adj[ptr[v]..ptr[v + 1]]
                .iter()
                .any(|&u| g.stamp[u] == s && g.level[u] == median + 1)
            {
                sep.push(v);
            } else {
                first.push(v);
            }
        }
        sep.sort_unstable();
        let (nf, ns) = (first.len(), second.len());
        order[lo + nf + ns..lo + set.len()].copy_from_slice(&sep);
        tasks.push((second, lo + nf));
        tasks.push((first, lo));
    }
    order
}

/// Breadth-first level structures inside a marked vertex set.
struct Levels<'a> {
    ptr: &'a [usize],
    adj: &'a [usize],
    /// `stamp[v] == s` marks `v` as a member of the set of task `s`.
    stamp: Vec<usize>,
    /// The level of `v` in the last search (`usize::MAX`: not reached).
    level: Vec<usize>,
}

impl Levels<'_> {
    /// Levels from `root` inside the set `set` (stamped `s`); `visit` receives the reached vertices
    /// in visiting order (so sorted by level). Returns the number of levels.
    fn bfs(&mut self, s: usize, set: &[usize], root: usize, visit: &mut Vec<usize>) -> usize {
        for &v in set {
            self.level[v] = usize::MAX;
        }
        visit.clear();
        visit.push(root);
        self.level[root] = 0;
        let mut head = 0;
        while head < visit.len() {
            let v = visit[head];
            head += 1;
            let next = self.level[v] + 1;
            for &u in &self.adj[self.ptr[v]..self.ptr[v + 1]] {
                if self.stamp[u] == s && self.level[u] == usize::MAX {
                    self.level[u] = next;
                    visit.push(u);
                }
            }
        }
        self.level[*visit.last().expect("root was visited")] + 1
    }
}

/// The inverse of a permutation: `inv[order[p]] = p`.
///
/// # Panics
/// If `order` is not a permutation of `0..order.len()`.
pub fn inverse_permutation(order: &[usize]) -> Vec<usize> {
    let mut inv = vec![usize::MAX; order.len()];
    for (p, &v) in order.iter().enumerate() {
        assert!(
            v < order.len() && inv[v] == usize::MAX,
            "inverse_permutation: not a permutation (entry {p} is {v})"
        );
        inv[v] = p;
    }
    inv
}

/// The adjacency of the pattern made symmetric, without the diagonal: `(ptr, adj)` with the
/// neighbours of `v` in `adj[ptr[v]..ptr[v + 1]]`, sorted and without repeats.
fn symmetric_adjacency(a: SymbolicSparseColMatRef<'_, usize>) -> (Vec<usize>, Vec<usize>) {
    let n = a.nrows();
    let mut deg = vec![0usize; n];
    for j in 0..n {
        for i in a.row_idx_of_col(j) {
            if i != j {
                deg[i] += 1;
                deg[j] += 1;
            }
        }
    }
    let mut ptr = vec![0usize; n + 1];
    for v in 0..n {
        ptr[v + 1] = ptr[v] + deg[v];
    }
    let mut fill = ptr.clone();
    let mut adj = vec![0usize; ptr[n]];
    for j in 0..n {
        for i in a.row_idx_of_col(j) {
            if i != j {
                adj[fill[i]] = j;
                fill[i] += 1;
                adj[fill[j]] = i;
                fill[j] += 1;
            }
        }
    }
    // Sort and deduplicate each list (a pattern storing both triangles lists every edge twice).
    let mut out_ptr = Vec::with_capacity(n + 1);
    out_ptr.push(0);
    let mut out = Vec::with_capacity(adj.len() / 2 + n);
    for v in 0..n {
        let list = &mut adj[ptr[v]..ptr[v + 1]];
        list.sort_unstable();
        let mut prev = usize::MAX;
        for &u in list.iter() {
            if u != prev {
                out.push(u);
                prev = u;
            }
        }
        out_ptr.push(out.len());
    }
    (out_ptr, out)
}
