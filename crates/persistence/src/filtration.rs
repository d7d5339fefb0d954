//! 0-dimensional persistence of a vertex function on a graph: the paper's Algorithm 1 (sections 4-5).
//!
//! # The total order (simulation of simplicity)
//!
//! For the **super-level** filtration (the default) vertices enter one at a time in the strict total
//! order
//!
//! > `u` comes before `v`  ⇔  `f(u) > f(v)`, or `f(u) == f(v)` and `u < v`.
//!
//! The **sub-level** filtration uses the same order on `-f`: `u` comes before `v` ⇔ `f(u) < f(v)`, or
//! `f(u) == f(v)` and `u < v` (ties are still broken by the smaller index first). `-0.0` and `0.0` are
//! equal values (they tie and are ordered by index). An edge enters with its later endpoint, so the
//! sweep is the lower-star (upper-star) filtration of the graph perturbed by the tie-break.
//!
//! # The pairing (elder rule)
//!
//! A vertex none of whose neighbours has entered yet is a local maximum (minimum for sub-level) in the
//! total order and starts a component: the point's `birth = f(v)`, `birth_vertex = v`. A vertex adjacent
//! to several components merges them; the component whose first vertex comes earliest in the order
//! survives and every other one dies at this vertex: `death = f(v)`, `death_vertex = v`. Points of zero
//! persistence (possible with equal values) are kept, so the number of points always equals the number of
//! vertices that precede all their neighbours (see [`crate::reference::local_maxima_count`]).
//!
//! The essential class of each connected component is reported as [`Essential`] says: `Paired` (the
//! paper's convention, the default) makes it die at the component's last vertex in the order (its global
//! minimum for super-level, maximum for sub-level), with that `death_vertex`; `Infinite` gives it death
//! `-inf` (super-level) or `+inf` (sub-level), with `death_vertex` still that last vertex. Either way
//! `essential = true`. An isolated vertex is its own component: a point with `birth == death` in `Paired`
//! mode.
//!
//! # Implementation and cost
//!
//! `O(N + E α(N) + P log P)` time for `P` points on continuous data (`O(N log N + E α(N))` at worst, see
//! below), `O(N)` scratch memory:
//!
//! 1. Each value is mapped to a `u64` whose unsigned order is the numeric order (inverted for
//!    super-level), checking finiteness on the way.
//! 2. The vertices are sorted by `(key, index)`: a stable least-significant-digit radix sort (11-bit
//!    digits) on the at most three highest digits on which the keys differ; keys that agree on those
//!    digits form runs that are finished by a comparison sort on `(key, index)`. For continuous data the
//!    runs are short and rare; values that agree on their top ~33 varying bits degrade gracefully to a
//!    comparison sort. Graphs with fewer than 256 vertices use a comparison sort directly.
//! 3. The sweep: a union-find with path halving and union by rank, each root recording its
//!    component's oldest vertex (the elder) and latest vertex. Per vertex, the already swept neighbours
//!    are picked from the graph's CSR list without branches (that test is a coin flip for the branch
//!    predictor), and on graphs of 65 536 vertices or more the adjacency and union-find state of
//!    vertices a few steps ahead in the order are prefetched (the order jumps all over memory).
//! 4. One essential point per remaining root; the diagram is sorted by [`Diagram::sort_by_persistence`].
//!
//! [`PersistenceWorkspace`] keeps every buffer, so a repeated call on a graph of the same size
//! allocates nothing but the output diagram. The union-find and the radix sort are hand-written: each
//! is a few dozen lines, and the general-purpose crates for either would add an indirection (closures
//! over keys, `usize` indices, no fused position output) this hot loop does not need. Measured against
//! a plain `sort_unstable_by(f64::total_cmp)` of the values and against gudhi by
//! `bench/persistence.py`.

use crate::{Diagram, Essential, Filtration, Graph, PersistenceError, PersistencePoint};

/// Options of [`persistence`]: which filtration, and how essential classes are reported.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PersistenceOptions {
    /// Super-level (default) or sub-level sets.
    pub filtration: Filtration,
    /// How the essential class of each connected component is reported (default: paired with the
    /// component's last vertex).
    pub essential: Essential,
}

/// The 0-dimensional persistence diagram of `values` (one per vertex) on `graph`.
///
/// See the [module documentation](self) for the exact total order, the elder rule and the essential
/// classes. The diagram has one point per local maximum (minimum for sub-level) of the total order, sorted
/// with [`Diagram::sort_by_persistence`]. Cost `O(N + E α(N) + P log P)` time for continuous data (see
/// the module documentation for the worst case) and `O(N)` scratch memory, allocated
/// for this call; use a [`PersistenceWorkspace`] to reuse it.
///
/// # Errors
/// [`PersistenceError::LengthMismatch`] if `values.len() != graph.n_vertices()`;
/// [`PersistenceError::NonFiniteValue`] for the first NaN or infinite value.
pub fn persistence(
    graph: &Graph,
    values: &[f64],
    options: PersistenceOptions,
) -> Result<Diagram, PersistenceError> {
    PersistenceWorkspace::new().compute(graph, values, options)
}

/// Reusable buffers for [`persistence`], so repeated calls on the same graph (L-BFGS evaluates the
/// diagram hundreds of times) do not allocate scratch memory.
///
/// Holds about `48 N` bytes for the largest graph seen (plus up to `16 N` when many values agree on
/// their highest bits, see the module documentation). The result of [`compute`](Self::compute) does not
/// depend on what the workspace was used for before.
#[derive(Debug, Clone, Default)]
pub struct PersistenceWorkspace {
    /// Sort keys (transformed values) and their ping-pong buffer.
    keys: Vec<u64>,
    keys_tmp: Vec<u64>,
    /// Vertices in the total order, and the ping-pong buffer of the radix sort.
    order: Vec<u32>,
    order_tmp: Vec<u32>,
    /// Per vertex: its index in `order` and its union-find parent (the parent is only meaningful
    /// once the vertex has been swept). Kept side by side so a neighbour costs one cache line.
    node: Vec<Node>,
    /// Per union-find root: the component's oldest and latest vertex and the root's rank.
    root: Vec<Root>,
    /// Radix-sort histograms, one per sorted digit.
    hist: Vec<[u32; RADIX_BUCKETS]>,
    /// Scratch for finishing a run of keys equal on the radix-sorted digits.
    run: Vec<(u64, u32)>,
}

/// Per-vertex state of the sweep.
#[derive(Debug, Clone, Copy, Default)]
struct Node {
    /// Index of the vertex in the total order.
    position: u32,
    /// Union-find parent.
    parent: u32,
}

/// Per-root state of the sweep (meaningful only while the vertex is a union-find root).
#[derive(Debug, Clone, Copy, Default)]
struct Root {
    /// First vertex of the component in the order: its birth vertex.
    oldest: u32,
    /// Position of `oldest` in the order.
    oldest_position: u32,
    /// Latest vertex of the component in the order so far.
    latest: u32,
    /// Union-by-rank rank.
    rank: u32,
}

/// Digit width of the radix sort, in bits.
const RADIX_BITS: u32 = 11;
/// Number of buckets per digit.
const RADIX_BUCKETS: usize = 1 << RADIX_BITS;
/// Number of digits covering a `u64`.
const RADIX_PASSES: usize = 64usize.div_ceil(RADIX_BITS as usize);
/// At most this many digits (the highest ones that vary) are radix-sorted; ties on them are finished
/// by comparison.
const RADIX_MAX_PASSES: usize = 3;
/// Below this many vertices a comparison sort beats the radix sort's histogram overhead.
const SMALL_SORT: usize = 256;

/// Map a finite `f64` to a `u64` whose unsigned order is the numeric order of the values, with
/// `-0.0` and `0.0` mapped to the same key.
#[inline]
fn ordered_bits(x: f64) -> u64 {
    let b = (x + 0.0).to_bits(); // -0.0 + 0.0 == +0.0
    if b >> 63 == 1 {
        !b
    } else {
        b | (1 << 63)
    }
}

impl PersistenceWorkspace {
    /// An empty workspace; buffers grow on first use.
    pub fn new() -> Self {
        Self::default()
    }

    /// Same as [`persistence`], reusing this workspace's buffers.
    ///
    /// # Errors
    /// As [`persistence`].
    pub fn compute(
        &mut self,
        graph: &Graph,
        values: &[f64],
        options: PersistenceOptions,
    ) -> Result<Diagram, PersistenceError> {
        let n = graph.n_vertices();
        if values.len() != n {
            return Err(PersistenceError::LengthMismatch {
                expected: n,
                got: values.len(),
            });
        }
        self.sort_vertices(values, options.filtration)?;
        let mut points = Vec::new();
        if n >= PREFETCH_MIN_VERTICES {
            self.sweep::<true>(graph, values, options, &mut points);
        } else {
            self.sweep::<false>(graph, values, options, &mut points);
        }
        let mut diagram = Diagram {
            points,
            filtration: options.filtration,
        };
        diagram.sort_by_persistence();
        Ok(diagram)
    }

    /// Fill `self.order` with the vertices in the total order and `self.node[v].position` with its
    /// inverse, checking on the way that every value is finite.
    fn sort_vertices(
        &mut self,
        values: &[f64],
        filtration: Filtration,
    ) -> Result<(), PersistenceError> {
        let n = values.len();
        // Super-level: decreasing values come first, so invert the key.
        let flip = match filtration {
            Filtration::Superlevel => u64::MAX,
            Filtration::Sublevel => 0,
        };
        self.keys.clear();
        self.keys.reserve(n);
        let mut all_finite = true;
        for &x in values {
            all_finite &= x.is_finite();
            self.keys.push(ordered_bits(x) ^ flip);
        }
        if !all_finite {
            let (index, &value) = values
                .iter()
                .enumerate()
                .find(|(_, v)| !v.is_finite())
                .unwrap_or((0, &f64::NAN));
            return Err(PersistenceError::NonFiniteValue { index, value });
        }
        self.order.clear();
        self.order.extend(0..n as u32);
        self.node.resize(n, Node::default());
        if n >= SMALL_SORT && self.radix_sort() {
            return Ok(()); // the last radix pass filled in the positions
        }
        if n < SMALL_SORT {
            let keys = &self.keys;
            // (key, index) is a strict total order: ties by index.
            self.order.sort_unstable_by_key(|&v| (keys[v as usize], v));
        }
        for (i, &v) in self.order.iter().enumerate() {
            self.node[v as usize].position = i as u32;
        }
        Ok(())
    }

    /// Sort `order` by `(keys, index)` (both in index order on entry) and write the positions
    /// `node[v].position`. Returns whether it did (if not, every key is equal, `order` is still the
    /// identity and the positions are not written).
    ///
    /// A stable LSD radix sort on the highest [`RADIX_MAX_PASSES`] digits on which the keys differ
    /// (digits where every key agrees are skipped: they cannot change the order). If lower digits
    /// also differ, keys that agree on every sorted digit form runs, each then sorted by
    /// `(key, index)` with a comparison sort; for continuous data these runs are short and rare.
    fn radix_sort(&mut self) -> bool {
        let n = self.keys.len();
        let first = self.keys[0];
        let differ = self.keys.iter().fold(0u64, |acc, &k| acc | (k ^ first));
        let digit =
            |k: u64, p: usize| (k >> (p as u32 * RADIX_BITS)) as usize & (RADIX_BUCKETS - 1);
        let mut active = [0usize; RADIX_PASSES];
        let mut n_active = 0;
        for (p, slot) in (0..RADIX_PASSES)
            .filter(|&p| digit(differ, p) != 0)
            .zip(0..)
        {
            active[slot] = p;
            n_active += 1;
        }
        if n_active == 0 {
            return false;
        }
        let truncated = n_active > RADIX_MAX_PASSES;
        let active = &active[n_active.saturating_sub(RADIX_MAX_PASSES)..n_active];
        let last = active[active.len() - 1];
        let hist = &mut self.hist;
        hist.clear();
        hist.resize(active.len(), [0u32; RADIX_BUCKETS]);
        for &k in &self.keys {
            for (h, &p) in hist.iter_mut().zip(active) {
                h[digit(k, p)] += 1;
            }
        }
        self.keys_tmp.resize(n, 0);
        self.order_tmp.resize(n, 0);
        // Local slices, so the hot loops do not reload the buffers through `self`.
        let (mut keys, mut keys_tmp) = (&mut self.keys[..], &mut self.keys_tmp[..]);
        let (mut order, mut order_tmp) = (&mut self.order[..], &mut self.order_tmp[..]);
        let node = &mut self.node[..];
        let mut swapped = false;
        for (h, &p) in hist.iter_mut().zip(active) {
            let mut sum = 0u32;
            for c in h.iter_mut() {
                let count = *c;
                *c = sum;
                sum += count;
            }
            if p == last && !truncated {
                // Keys are not needed after the last pass: write the positions instead.
                for (&k, &v) in keys.iter().zip(order.iter()) {
                    let d = digit(k, p);
                    let at = h[d];
                    h[d] += 1;
                    order_tmp[at as usize] = v;
                    node[v as usize].position = at;
                }
            } else {
                for (&k, &v) in keys.iter().zip(order.iter()) {
                    let d = digit(k, p);
                    let at = h[d] as usize;
                    h[d] += 1;
                    keys_tmp[at] = k;
                    order_tmp[at] = v;
                }
            }
            std::mem::swap(&mut keys, &mut keys_tmp);
            std::mem::swap(&mut order, &mut order_tmp);
            swapped = !swapped;
        }
        if truncated {
            // Runs of keys equal on every sorted digit: finish them by comparison, then write all
            // positions.
            let shift = active[0] as u32 * RADIX_BITS;
            let mut start = 0;
            while start < n {
                let high = keys[start] >> shift;
                let mut end = start + 1;
                while end < n && keys[end] >> shift == high {
                    end += 1;
                }
                if end - start > 1 {
                    let run = &mut self.run;
                    run.clear();
                    run.extend(
                        keys[start..end]
                            .iter()
                            .copied()
                            .zip(order[start..end].iter().copied()),
                    );
                    run.sort_unstable();
                    for (j, &(k, v)) in run.iter().enumerate() {
                        keys[start + j] = k;
                        order[start + j] = v;
                    }
                }
                start = end;
            }
            for (i, &v) in order.iter().enumerate() {
                node[v as usize].position = i as u32;
            }
        }
        if swapped {
            // The sorted data sits in the `_tmp` buffers.
            std::mem::swap(&mut self.keys, &mut self.keys_tmp);
            std::mem::swap(&mut self.order, &mut self.order_tmp);
        }
        true
    }

    /// With `PREFETCH`, the sweep asks for memory a few vertices ahead (worth it once the graph no
    /// longer fits in cache).
    fn sweep<const PREFETCH: bool>(
        &mut self,
        graph: &Graph,
        values: &[f64],
        options: PersistenceOptions,
        points: &mut Vec<PersistencePoint>,
    ) {
        let n = values.len();
        self.root.resize(n, Root::default());
        let (node, roots) = (&mut self.node[..], &mut self.root[..]);
        let order = &self.order[..];
        for (i, &v) in order.iter().enumerate() {
            // The sweep visits vertices in value order, i.e. all over memory: ask for the adjacency of
            // a vertex a few steps ahead, and for the state of the neighbours of a nearer one.
            if PREFETCH {
                if let Some(&u) = order.get(i + PREFETCH_FAR) {
                    prefetch(graph.neighbors(u as usize).as_ptr());
                }
                if let Some(&u) = order.get(i + PREFETCH_NEAR) {
                    for &w in graph.neighbors(u as usize) {
                        prefetch(&node[w as usize]);
                    }
                }
            }
            let (vi, i) = (v as usize, i as u32);
            let mut root = u32::MAX;
            for chunk in graph.neighbors(vi).chunks(NEIGHBOR_CHUNK) {
                // Branch-free compaction of the neighbours already swept: whether a neighbour comes
                // earlier is a coin flip for the branch predictor.
                let mut swept = [0u32; NEIGHBOR_CHUNK];
                let mut k = 0;
                for &w in chunk {
                    swept[k] = w;
                    k += usize::from(node[w as usize].position < i);
                }
                for &w in &swept[..k] {
                    let r = find(node, w);
                    if root == u32::MAX {
                        root = r;
                        node[vi].parent = r;
                    } else if r != root {
                        // Elder rule: the component whose oldest vertex comes first survives.
                        let (a, b) = (roots[root as usize], roots[r as usize]);
                        let (elder, younger) = if a.oldest_position < b.oldest_position {
                            (a, b)
                        } else {
                            (b, a)
                        };
                        points.push(PersistencePoint {
                            birth: values[younger.oldest as usize],
                            death: values[vi],
                            birth_vertex: younger.oldest as usize,
                            death_vertex: vi,
                            essential: false,
                        });
                        // Union by rank; the new root remembers the elder.
                        let new_root = if a.rank < b.rank {
                            node[root as usize].parent = r;
                            r
                        } else {
                            node[r as usize].parent = root;
                            root
                        };
                        roots[new_root as usize] = Root {
                            oldest: elder.oldest,
                            oldest_position: elder.oldest_position,
                            latest: v,
                            rank: a.rank.max(b.rank) + u32::from(a.rank == b.rank),
                        };
                        root = new_root;
                    }
                }
            }
            if root == u32::MAX {
                // A local maximum of the order: a new component.
                node[vi].parent = v;
                roots[vi] = Root {
                    oldest: v,
                    oldest_position: i,
                    latest: v,
                    rank: 0,
                };
            } else {
                roots[root as usize].latest = v;
            }
        }
        // One essential class per remaining root (in vertex order; the final sort fixes the order).
        let infinite = match options.filtration {
            Filtration::Superlevel => f64::NEG_INFINITY,
            Filtration::Sublevel => f64::INFINITY,
        };
        for (v, (nd, rt)) in node.iter().zip(roots.iter()).enumerate() {
            if nd.parent as usize != v {
                continue;
            }
            let (b, d) = (rt.oldest as usize, rt.latest as usize);
            points.push(PersistencePoint {
                birth: values[b],
                death: match options.essential {
                    Essential::Paired => values[d],
                    Essential::Infinite => infinite,
                },
                birth_vertex: b,
                death_vertex: d,
                essential: true,
            });
        }
    }
}

/// Neighbours are filtered in chunks of this many (any degree works; this bounds a stack buffer).
const NEIGHBOR_CHUNK: usize = 16;
/// From this many vertices on, the sweep prefetches (below, the data sits in cache anyway).
const PREFETCH_MIN_VERTICES: usize = 1 << 16;
/// How many steps ahead the sweep prefetches a vertex's adjacency list.
const PREFETCH_FAR: usize = 16;
/// How many steps ahead the sweep prefetches the state of a vertex's neighbours.
const PREFETCH_NEAR: usize = 8;

/// Hint the CPU to bring the cache line holding `*p` closer (no effect on results; a no-op off x86-64).
#[inline(always)]
fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: a prefetch is only a hint; it never faults, whatever the address.
    unsafe {
        std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(p as *const i8);
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}

/// Root of `x` with path halving.
#[inline]
fn find(node: &mut [Node], mut x: u32) -> u32 {
    loop {
        let p = node[x as usize].parent;
        if p == x {
            return x;
        }
        let gp = node[p as usize].parent;
        node[x as usize].parent = gp;
        x = gp;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference::{local_maxima_count, persistence_brute_force};

    fn pt(birth: f64, death: f64, bv: usize, dv: usize, essential: bool) -> PersistencePoint {
        PersistencePoint {
            birth,
            death,
            birth_vertex: bv,
            death_vertex: dv,
            essential,
        }
    }

    fn path(n: usize) -> Graph {
        let edges: Vec<[usize; 2]> = (1..n).map(|i| [i - 1, i]).collect();
        Graph::from_edges(n, &edges).unwrap()
    }

    const SUPER: PersistenceOptions = PersistenceOptions {
        filtration: Filtration::Superlevel,
        essential: Essential::Paired,
    };

    fn check_against_reference(g: &Graph, f: &[f64], options: PersistenceOptions) -> Diagram {
        let d = persistence(g, f, options).unwrap();
        assert_eq!(d, persistence_brute_force(g, f, options).unwrap());
        d
    }

    #[test]
    fn path_with_two_peaks() {
        // 0 - 1 - 2 - 3 - 4 with values 1, 5, 2, 4, 0: peaks at 1 (5) and 3 (4), saddle at 2.
        let g = path(5);
        let f = [1.0, 5.0, 2.0, 4.0, 0.0];
        let d = check_against_reference(&g, &f, SUPER);
        assert_eq!(d.filtration, Filtration::Superlevel);
        assert_eq!(
            d.points,
            vec![pt(5.0, 0.0, 1, 4, true), pt(4.0, 2.0, 3, 2, false)]
        );
    }

    #[test]
    fn single_peak_has_only_the_essential_point() {
        let g = path(4);
        let f = [0.0, 1.0, 2.0, 3.0];
        let d = check_against_reference(&g, &f, SUPER);
        assert_eq!(d.points, vec![pt(3.0, 0.0, 3, 0, true)]);
    }

    #[test]
    fn plateau_ties_are_broken_by_index() {
        // All equal: vertex 0 comes first, so it is the only maximum and the last vertex (3) kills it.
        let g = path(4);
        let d = check_against_reference(&g, &[2.0; 4], SUPER);
        assert_eq!(d.points, vec![pt(2.0, 2.0, 0, 3, true)]);
        // Plateau peak at 1 and 2 (value 3), a second plateau peak at 4, 5 (value 3) separated by 3.
        let g = path(7);
        let f = [0.0, 3.0, 3.0, 1.0, 3.0, 3.0, 0.0];
        let d = check_against_reference(&g, &f, SUPER);
        // Order: 1, 2, 4, 5, 3, 0, 6. Maxima: 1 and 4; 4 dies at 3 (value 1); the essential one at 6.
        assert_eq!(
            d.points,
            vec![pt(3.0, 0.0, 1, 6, true), pt(3.0, 1.0, 4, 3, false)]
        );
    }

    #[test]
    fn zero_persistence_points_are_kept() {
        // All values equal on the path 0 - 1 - 2: the order is 0, 1, 2 and only 0 is a maximum.
        let g = path(3);
        let f = [1.0, 1.0, 1.0];
        let d = check_against_reference(&g, &f, SUPER);
        assert_eq!(d.len(), 1);
        // On the path 0 - 2 - 1 the order is still 0, 1, 2, but now 1 has no earlier neighbour: two
        // maxima, and 1 dies at 2 with zero persistence.
        let g = Graph::from_edges(3, &[[0, 2], [2, 1]]).unwrap();
        let d = check_against_reference(&g, &f, SUPER);
        assert_eq!(
            d.points,
            vec![pt(1.0, 1.0, 0, 2, true), pt(1.0, 1.0, 1, 2, false)]
        );
        assert_eq!(d.len(), local_maxima_count(&g, &f).unwrap());
    }

    #[test]
    fn negative_zero_ties_with_zero() {
        let g = path(2);
        let d = check_against_reference(&g, &[-0.0, 0.0], SUPER);
        assert_eq!(d.points[0].birth_vertex, 0);
        let d = check_against_reference(&g, &[0.0, -0.0], SUPER);
        assert_eq!(d.points[0].birth_vertex, 0);
    }

    #[test]
    fn disconnected_graph_and_isolated_vertices() {
        // Components {0, 1, 2}, {3, 4}, and the isolated vertex 5.
        let g = Graph::from_edges(6, &[[0, 1], [1, 2], [3, 4]]).unwrap();
        let f = [3.0, 1.0, 2.0, 0.5, 4.0, 7.0];
        let d = check_against_reference(&g, &f, SUPER);
        assert_eq!(
            d.points,
            vec![
                pt(4.0, 0.5, 4, 3, true),
                pt(3.0, 1.0, 0, 1, true),
                pt(2.0, 1.0, 2, 1, false),
                pt(7.0, 7.0, 5, 5, true),
            ]
        );
        let inf = PersistenceOptions {
            essential: Essential::Infinite,
            ..SUPER
        };
        let d = check_against_reference(&g, &f, inf);
        let mut essential: Vec<_> = d.points.iter().filter(|p| p.essential).collect();
        essential.sort_by_key(|p| p.birth_vertex);
        assert_eq!(essential.len(), 3);
        for (p, (bv, dv)) in essential.iter().zip([(0, 1), (4, 3), (5, 5)]) {
            assert_eq!((p.birth_vertex, p.death_vertex), (bv, dv));
            assert_eq!(p.death, f64::NEG_INFINITY);
        }
        // Infinite points are the most persistent, in birth-vertex order.
        assert!(d.points[..3].iter().all(|p| p.essential));
        assert_eq!(d.points[3], pt(2.0, 1.0, 2, 1, false));
    }

    #[test]
    fn sublevel_is_superlevel_of_the_negation() {
        let g = path(5);
        let f = [1.0, 5.0, 2.0, 4.0, 0.0];
        let sub = PersistenceOptions {
            filtration: Filtration::Sublevel,
            essential: Essential::Paired,
        };
        let d = check_against_reference(&g, &f, sub);
        assert_eq!(d.filtration, Filtration::Sublevel);
        // Minima at 0 (value 1) and 4 (value 0), separated by the maximum... path: 1 5 2 4 0.
        // Order: 4 (0), 0 (1), 2 (2), 3 (4), 1 (5). Minima: 4, 0, 2. 2 merges with 4 at 3; 0 with 4 at 1.
        assert_eq!(
            d.points,
            vec![
                pt(0.0, 5.0, 4, 1, true),
                pt(1.0, 5.0, 0, 1, false),
                pt(2.0, 4.0, 2, 3, false),
            ]
        );
        let neg: Vec<f64> = f.iter().map(|x| -x).collect();
        let s = persistence(&g, &neg, SUPER).unwrap();
        assert_eq!(s.len(), d.len());
        for (a, b) in s.points.iter().zip(&d.points) {
            assert_eq!((a.birth, a.death), (-b.birth, -b.death));
            assert_eq!(
                (a.birth_vertex, a.death_vertex),
                (b.birth_vertex, b.death_vertex)
            );
        }
        let inf = PersistenceOptions {
            filtration: Filtration::Sublevel,
            essential: Essential::Infinite,
        };
        let d = check_against_reference(&g, &f, inf);
        assert_eq!(d.points[0].death, f64::INFINITY);
    }

    #[test]
    fn large_constant_function_keeps_index_order() {
        // Every radix digit agrees: no pass runs and the order stays the identity.
        let n = 1000;
        let g = path(n);
        let mut ws = PersistenceWorkspace::new();
        // Leave stale positions behind first.
        let f: Vec<f64> = (0..n).map(|i| (n - i) as f64).collect();
        ws.compute(&g, &f, SUPER).unwrap();
        let d = ws.compute(&g, &vec![0.25; n], SUPER).unwrap();
        assert_eq!(d.points, vec![pt(0.25, 0.25, 0, n - 1, true)]);
        assert!(ws.order.iter().enumerate().all(|(i, &v)| v as usize == i));
        assert!(ws
            .node
            .iter()
            .enumerate()
            .all(|(i, nd)| nd.position as usize == i));
    }

    #[test]
    fn high_degree_vertices() {
        // A hub joined to 50 leaves (more than one neighbour chunk) and a ring through the leaves.
        let n = 51;
        let mut edges: Vec<[usize; 2]> = (1..n).map(|l| [0, l]).collect();
        edges.extend((1..n).map(|l| [l, 1 + l % (n - 1)]));
        let g = Graph::from_edges(n, &edges).unwrap();
        for hub in [-1.0, 0.5, 2.0] {
            let mut f: Vec<f64> = (0..n).map(|i| ((i * 37) % 11) as f64 / 11.0).collect();
            f[0] = hub;
            for options in [
                SUPER,
                PersistenceOptions {
                    filtration: Filtration::Sublevel,
                    ..SUPER
                },
            ] {
                check_against_reference(&g, &f, options);
            }
        }
    }

    #[test]
    fn errors_name_the_fault() {
        let g = path(3);
        assert_eq!(
            persistence(&g, &[1.0, 2.0], SUPER).unwrap_err(),
            PersistenceError::LengthMismatch {
                expected: 3,
                got: 2
            }
        );
        let err = persistence(&g, &[1.0, f64::NAN, 0.0], SUPER).unwrap_err();
        assert!(matches!(
            err,
            PersistenceError::NonFiniteValue { index: 1, value } if value.is_nan()
        ));
        assert_eq!(
            persistence(&g, &[1.0, 0.0, f64::INFINITY], SUPER).unwrap_err(),
            PersistenceError::NonFiniteValue {
                index: 2,
                value: f64::INFINITY
            }
        );
        let empty = Graph::from_edges(0, &[]).unwrap();
        assert!(persistence(&empty, &[], SUPER).unwrap().is_empty());
    }

    #[test]
    fn radix_sort_matches_comparison_sort_and_workspace_is_reusable() {
        let n = 3000;
        let datasets: Vec<Vec<f64>> = vec![
            // Many exact ties, negative values, both zeros, subnormal-scale values.
            (0..n)
                .map(|i| {
                    let x = ((i * 7919) % 23) as f64 - 11.0;
                    if i % 5 == 0 {
                        x * 1e-300
                    } else if i % 7 == 0 {
                        -0.0
                    } else {
                        x * 1.5
                    }
                })
                .collect(),
            // Values equal on their highest bits and different in the last ones only: long runs for
            // the comparison finish of the truncated radix sort.
            (0..n)
                .map(|i| {
                    let base = [1.0, -3.0, 1e10, 2.5e-8][i % 4];
                    f64::from_bits(f64::to_bits(base) + ((i * 7) % 13) as u64)
                })
                .collect(),
            // Continuous values over a wide range: every digit varies.
            (0..n)
                .map(|i| ((i as f64 * 0.618_033_988_7).fract() - 0.5) * 10f64.powi((i % 9) as i32))
                .collect(),
            // Only the lowest digits vary (no truncation).
            (0..n)
                .map(|i| 1.0 + (i % 97) as f64 * f64::EPSILON)
                .collect(),
        ];
        let edges: Vec<[usize; 2]> = (0..n)
            .flat_map(|i| [[i, (i * 31 + 7) % n], [i, (i + 1) % n]])
            .collect();
        let g = Graph::from_edges(n, &edges).unwrap();
        let mut ws = PersistenceWorkspace::new();
        for f in &datasets {
            for filtration in [Filtration::Superlevel, Filtration::Sublevel] {
                let options = PersistenceOptions {
                    filtration,
                    essential: Essential::Paired,
                };
                ws.sort_vertices(f, filtration).unwrap();
                let mut expected: Vec<u32> = (0..n as u32).collect();
                let key = |v: u32| match filtration {
                    Filtration::Superlevel => -f[v as usize],
                    Filtration::Sublevel => f[v as usize],
                };
                expected.sort_by(|&a, &b| key(a).partial_cmp(&key(b)).unwrap().then(a.cmp(&b)));
                assert_eq!(ws.order, expected);
                for (i, &v) in ws.order.iter().enumerate() {
                    assert_eq!(ws.node[v as usize].position, i as u32);
                }
                let d = ws.compute(&g, f, options).unwrap();
                let signed: Vec<f64> = match filtration {
                    Filtration::Superlevel => f.clone(),
                    Filtration::Sublevel => f.iter().map(|x| -x).collect(),
                };
                assert_eq!(d.len(), local_maxima_count(&g, &signed).unwrap());
                // Reuse on a smaller graph, then again on the large one: same answer.
                let small = path(4);
                ws.compute(&small, &[0.0, 2.0, 1.0, 3.0], options).unwrap();
                assert_eq!(ws.compute(&g, f, options).unwrap(), d);
                assert_eq!(persistence(&g, f, options).unwrap(), d);
            }
        }
    }
}
