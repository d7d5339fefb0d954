//! Mesh validation: the counts, topology and defects of a [`TriMesh`].
//!
//! [`validate`] returns a [`ValidationReport`]: numbers of vertices, faces, edges, connected
//! components, boundary edges and loops, the Euler characteristic `V - E + F` and the area, plus a
//! list of [`Finding`]s. Each finding is one kind of defect with its total count and the first
//! [`MAX_EXAMPLES`] instances (so a bad mesh yields a handful of findings, not thousands).
//!
//! Definitions (faces with a repeated index are *degenerate*):
//! * an **edge** is an unordered pair `{a, b}`, `a != b`, that is a side of some face;
//!   `n_edges` counts all of them, degenerate faces included (the `E` of the Euler characteristic);
//! * the topological checks (boundary, non-manifold edges and vertices, orientation) use the
//!   non-degenerate faces only; a **boundary edge** has exactly one such face, a **non-manifold
//!   edge** more than two;
//! * a **boundary loop** is a connected component of the graph of boundary edges (two holes that
//!   touch at a non-manifold vertex count as one loop);
//! * a **non-manifold vertex** is one whose incident faces do not form a single fan, i.e. they fall
//!   into several groups when two faces around the vertex are linked only through an edge at that
//!   vertex (the "bow-tie");
//! * **inconsistent orientation**: an edge with exactly two faces that traverse it in the same
//!   direction (unavoidable on a non-orientable surface such as a Moebius strip);
//! * a **zero-area face** is a non-degenerate face with `area <= 1e-12 * l^2`, `l` its longest side
//!   (collinear or coincident corners; scale invariant);
//! * a **duplicate face** uses the same three vertices as an earlier face (in any order);
//! * **components** are those of the graph on all vertices whose edges are the mesh's edges, so an
//!   unreferenced vertex is a component of its own (this is the component count that
//!   `V - E + F` relates to).
//!
//! Cost `O(m log m + n)` for `n` vertices and `m` faces.

use crate::mesh::{cross, norm, sub};
use crate::TriMesh;
use serde::Serialize;
use std::fmt;

/// The most instances a [`Finding`] lists (its `count` is always the total).
pub const MAX_EXAMPLES: usize = 8;

/// Relative area below which a face counts as zero-area: `area <= ZERO_AREA_RELATIVE * l^2`,
/// `l` the face's longest side.
pub const ZERO_AREA_RELATIVE: f64 = 1e-12;

/// A kind of defect or notable property found by [`validate`], with how many instances and the
/// first few (at most [`MAX_EXAMPLES`], in increasing order of face, edge or vertex).
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Finding {
    /// Faces that use a vertex twice (degenerate faces).
    RepeatedIndexInFace {
        /// Number of such faces.
        count: usize,
        /// The first faces.
        faces: Vec<usize>,
    },
    /// Non-degenerate faces of (numerically) zero area: collinear or coincident corners.
    ZeroAreaFace {
        /// Number of such faces.
        count: usize,
        /// The first faces.
        faces: Vec<usize>,
    },
    /// Faces with the same vertex set as an earlier face.
    DuplicateFace {
        /// Number of faces that repeat an earlier one.
        count: usize,
        /// The first pairs `[earlier face, repeating face]`.
        pairs: Vec<[usize; 2]>,
    },
    /// Edges with more than two (non-degenerate) faces.
    NonManifoldEdge {
        /// Number of such edges.
        count: usize,
        /// The first edges `[a, b]` (`a < b`) with their number of faces.
        edges: Vec<([usize; 2], usize)>,
    },
    /// Vertices whose incident faces form several fans (a bow-tie).
    NonManifoldVertex {
        /// Number of such vertices.
        count: usize,
        /// The first vertices with their number of fans.
        vertices: Vec<(usize, usize)>,
    },
    /// Edges whose two faces traverse them in the same direction.
    InconsistentOrientation {
        /// Number of such edges.
        count: usize,
        /// The first edges `[a, b]` (`a < b`).
        edges: Vec<[usize; 2]>,
    },
    /// Vertices referenced by no face.
    UnreferencedVertex {
        /// Number of such vertices.
        count: usize,
        /// The first vertices.
        vertices: Vec<usize>,
    },
    /// The mesh has more than one connected component.
    SeveralComponents {
        /// Number of components (an unreferenced vertex is one).
        count: usize,
        /// The numbers of vertices of the largest components, decreasing.
        largest: Vec<usize>,
    },
    /// The mesh has boundary edges (it is not closed).
    BoundaryEdges {
        /// Number of boundary edges.
        count: usize,
        /// Number of boundary loops.
        loops: usize,
    },
}

fn list<T: fmt::Debug>(items: &[T], count: usize) -> String {
    let shown: Vec<String> = items.iter().map(|i| format!("{i:?}")).collect();
    let more = if count > items.len() { ", ..." } else { "" };
    format!("{}{more}", shown.join(", "))
}

impl fmt::Display for Finding {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Finding::RepeatedIndexInFace { count, faces } => write!(
                f,
                "{count} face(s) use a vertex twice: faces {}",
                list(faces, *count)
            ),
            Finding::ZeroAreaFace { count, faces } => write!(
                f,
                "{count} face(s) have zero area: faces {}",
                list(faces, *count)
            ),
            Finding::DuplicateFace { count, pairs } => write!(
                f,
                "{count} face(s) repeat an earlier face: [earlier, repeat] {}",
                list(pairs, *count)
            ),
            Finding::NonManifoldEdge { count, edges } => {
                let shown: Vec<String> = edges
                    .iter()
                    .map(|(e, k)| format!("{}-{} ({k} faces)", e[0], e[1]))
                    .collect();
                let more = if *count > edges.len() { ", ..." } else { "" };
                write!(
                    f,
                    "{count} edge(s) have more than two faces: {}{more}",
                    shown.join(", ")
                )
            }
            Finding::NonManifoldVertex { count, vertices } => {
                let shown: Vec<String> = vertices
                    .iter()
                    .map(|(v, k)| format!("{v} ({k} fans)"))
                    .collect();
                let more = if *count > vertices.len() { ", ..." } else { "" };
                write!(
                    f,
                    "{count} vertex(es) are non-manifold (several fans of faces): {}{more}",
                    shown.join(", ")
                )
            }
            Finding::InconsistentOrientation { count, edges } => {
                let shown: Vec<String> =
                    edges.iter().map(|e| format!("{}-{}", e[0], e[1])).collect();
                let more = if *count > edges.len() { ", ..." } else { "" };
                write!(
                    f,
                    "{count} edge(s) are traversed in the same direction by both their faces \
                     (inconsistent orientation): {}{more}",
                    shown.join(", ")
                )
            }
            Finding::UnreferencedVertex { count, vertices } => write!(
                f,
                "{count} vertex(es) belong to no face: vertices {}",
                list(vertices, *count)
            ),
            Finding::SeveralComponents { count, largest } => write!(
                f,
                "{count} connected components; the largest have {} vertices",
                list(largest, *count)
            ),
            Finding::BoundaryEdges { count, loops } => write!(
                f,
                "{count} boundary edge(s) in {loops} boundary loop(s): the mesh is open"
            ),
        }
    }
}

/// The result of [`validate`]: counts, topology and [`Finding`]s.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ValidationReport {
    /// Number of vertices `V`.
    pub n_vertices: usize,
    /// Number of faces `F`.
    pub n_faces: usize,
    /// Number of distinct undirected edges `E` (see the module documentation).
    pub n_edges: usize,
    /// Number of connected components, an unreferenced vertex counting as one.
    pub n_components: usize,
    /// Number of edges with exactly one non-degenerate face.
    pub n_boundary_edges: usize,
    /// Number of connected components of the boundary-edge graph.
    pub n_boundary_loops: usize,
    /// `V - E + F` (2 for a closed sphere-like surface, 0 for a torus or an open annulus, 1 for a
    /// disc).
    pub euler_characteristic: i64,
    /// Total surface area.
    pub area: f64,
    /// Defects and notable properties, at most one of each kind, in the order of [`Finding`]'s
    /// variants.
    pub findings: Vec<Finding>,
}

impl ValidationReport {
    /// Whether the mesh is a closed, connected, consistently oriented 2-manifold without degenerate,
    /// zero-area, duplicate faces or unreferenced vertices: no findings at all.
    pub fn is_clean(&self) -> bool {
        self.findings.is_empty()
    }
}

impl fmt::Display for ValidationReport {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{} vertices, {} faces, {} edges; {} component(s); Euler characteristic {}; area {}",
            self.n_vertices,
            self.n_faces,
            self.n_edges,
            self.n_components,
            self.euler_characteristic,
            self.area
        )?;
        writeln!(
            f,
            "boundary: {} edge(s) in {} loop(s)",
            self.n_boundary_edges, self.n_boundary_loops
        )?;
        if self.findings.is_empty() {
            write!(f, "no problems found")
        } else {
            write!(f, "{} finding(s):", self.findings.len())?;
            for x in &self.findings {
                write!(f, "\n  - {x}")?;
            }
            Ok(())
        }
    }
}

/// Union-find with path halving and union by size.
struct DisjointSets {
    parent: Vec<usize>,
    size: Vec<usize>,
}

impl DisjointSets {
    fn new(n: usize) -> Self {
        DisjointSets {
            parent: (0..n).collect(),
            size: vec![1; n],
        }
    }

    fn find(&mut self, mut x: usize) -> usize {
        while self.parent[x] != x {
            self.parent[x] = self.parent[self.parent[x]];
            x = self.parent[x];
        }
        x
    }

    fn union(&mut self, a: usize, b: usize) {
        let (mut a, mut b) = (self.find(a), self.find(b));
        if a == b {
            return;
        }
        if self.size[a] < self.size[b] {
            std::mem::swap(&mut a, &mut b);
        }
        self.parent[b] = a;
        self.size[a] += self.size[b];
    }
}

/// Connected components of the mesh's vertices under its edges.
///
/// Returns `(count, label)` with `label.len() == n_vertices` and labels `0..count` numbered in
/// order of each component's smallest vertex (so vertex 0 is in component 0). An unreferenced
/// vertex is a component of its own. Cost `O(m α(n) + n)`.
pub fn connected_components(mesh: &TriMesh) -> (usize, Vec<usize>) {
    let n = mesh.n_vertices();
    let mut sets = DisjointSets::new(n);
    for &[a, b, c] in mesh.faces() {
        sets.union(a, b);
        sets.union(b, c);
    }
    let mut label_of_root = vec![usize::MAX; n];
    let mut labels = Vec::with_capacity(n);
    let mut count = 0;
    for v in 0..n {
        let r = sets.find(v);
        if label_of_root[r] == usize::MAX {
            label_of_root[r] = count;
            count += 1;
        }
        labels.push(label_of_root[r]);
    }
    (count, labels)
}

/// Validate `mesh`: counts, topology and defects, as defined in the module documentation.
/// Cost `O(m log m + n)`.
pub fn validate(mesh: &TriMesh) -> ValidationReport {
    let n = mesh.n_vertices();
    let faces = mesh.faces();
    let verts = mesh.vertices();
    let mut findings = Vec::new();

    let degenerate: Vec<bool> = faces
        .iter()
        .map(|&[a, b, c]| a == b || b == c || a == c)
        .collect();
    let repeated: Vec<usize> = (0..faces.len()).filter(|&f| degenerate[f]).collect();
    if !repeated.is_empty() {
        findings.push(Finding::RepeatedIndexInFace {
            count: repeated.len(),
            faces: repeated.iter().copied().take(MAX_EXAMPLES).collect(),
        });
    }

    let zero: Vec<usize> = faces
        .iter()
        .enumerate()
        .filter(|&(f, _)| !degenerate[f])
        .filter(|(_, face)| {
            let [a, b, c] = face.map(|i| verts[i]);
            let l2 = [sub(b, a), sub(c, b), sub(a, c)]
                .iter()
                .map(|e| e[0] * e[0] + e[1] * e[1] + e[2] * e[2])
                .fold(0.0, f64::max);
            norm(cross(sub(b, a), sub(c, a))) / 2.0 <= ZERO_AREA_RELATIVE * l2
        })
        .map(|(f, _)| f)
        .collect();
    if !zero.is_empty() {
        findings.push(Finding::ZeroAreaFace {
            count: zero.len(),
            faces: zero.iter().copied().take(MAX_EXAMPLES).collect(),
        });
    }

    // Duplicate faces: sort (sorted vertex triple, face index).
    let mut keyed: Vec<([usize; 3], usize)> = faces
        .iter()
        .enumerate()
        .map(|(i, f)| {
            let mut k = *f;
            k.sort_unstable();
            (k, i)
        })
        .collect();
    keyed.sort_unstable();
    let mut dup_pairs = Vec::new();
    let mut first_of_run = 0;
    for i in 1..keyed.len() {
        if keyed[i].0 == keyed[first_of_run].0 {
            dup_pairs.push([keyed[first_of_run].1, keyed[i].1]);
        } else {
            first_of_run = i;
        }
    }
    if !dup_pairs.is_empty() {
        dup_pairs.sort_unstable_by_key(|p| p[1]);
        findings.push(Finding::DuplicateFace {
            count: dup_pairs.len(),
            pairs: dup_pairs.iter().copied().take(MAX_EXAMPLES).collect(),
        });
    }

    // Half-edges of non-degenerate faces: (min, max, face, forward = a < b).
    let mut half: Vec<(usize, usize, usize, bool)> = Vec::with_capacity(3 * faces.len());
    for (fi, &[a, b, c]) in faces.iter().enumerate() {
        if degenerate[fi] {
            continue;
        }
        for (p, q) in [(a, b), (b, c), (c, a)] {
            half.push((p.min(q), p.max(q), fi, p < q));
        }
    }
    half.sort_unstable();

    // Corners (face, vertex) joined across shared edges, to find non-manifold vertices.
    let corner = |f: usize, v: usize| -> usize {
        let k = faces[f].iter().position(|&x| x == v).unwrap_or(0);
        3 * f + k
    };
    let mut corners = DisjointSets::new(3 * faces.len());
    let mut boundary: Vec<[usize; 2]> = Vec::new();
    let mut non_manifold: Vec<([usize; 2], usize)> = Vec::new();
    let mut n_non_manifold = 0;
    let mut flipped: Vec<[usize; 2]> = Vec::new();
    let mut n_flipped = 0;
    let mut i = 0;
    while i < half.len() {
        let (a, b, ..) = half[i];
        let mut j = i + 1;
        while j < half.len() && half[j].0 == a && half[j].1 == b {
            j += 1;
        }
        let run = &half[i..j];
        match run.len() {
            1 => boundary.push([a, b]),
            2 => {
                if run[0].3 == run[1].3 {
                    n_flipped += 1;
                    if flipped.len() < MAX_EXAMPLES {
                        flipped.push([a, b]);
                    }
                }
            }
            k => {
                n_non_manifold += 1;
                if non_manifold.len() < MAX_EXAMPLES {
                    non_manifold.push(([a, b], k));
                }
            }
        }
        for w in run.windows(2) {
            let (f, g) = (w[0].2, w[1].2);
            corners.union(corner(f, a), corner(g, a));
            corners.union(corner(f, b), corner(g, b));
        }
        i = j;
    }
    if n_non_manifold > 0 {
        findings.push(Finding::NonManifoldEdge {
            count: n_non_manifold,
            edges: non_manifold,
        });
    }

    // Fans per vertex: distinct corner roots among the vertex's corners.
    let mut roots: Vec<(usize, usize)> = Vec::with_capacity(3 * faces.len());
    for (fi, f) in faces.iter().enumerate() {
        if degenerate[fi] {
            continue;
        }
        for (k, &v) in f.iter().enumerate() {
            roots.push((v, corners.find(3 * fi + k)));
        }
    }
    roots.sort_unstable();
    roots.dedup();
    let mut bowties: Vec<(usize, usize)> = Vec::new();
    let mut n_bowties = 0;
    let mut i = 0;
    while i < roots.len() {
        let v = roots[i].0;
        let mut j = i + 1;
        while j < roots.len() && roots[j].0 == v {
            j += 1;
        }
        if j - i > 1 {
            n_bowties += 1;
            if bowties.len() < MAX_EXAMPLES {
                bowties.push((v, j - i));
            }
        }
        i = j;
    }
    if n_bowties > 0 {
        findings.push(Finding::NonManifoldVertex {
            count: n_bowties,
            vertices: bowties,
        });
    }
    if n_flipped > 0 {
        findings.push(Finding::InconsistentOrientation {
            count: n_flipped,
            edges: flipped,
        });
    }

    let mut referenced = vec![false; n];
    for f in faces {
        for &v in f {
            referenced[v] = true;
        }
    }
    let unreferenced: Vec<usize> = (0..n).filter(|&v| !referenced[v]).collect();
    if !unreferenced.is_empty() {
        findings.push(Finding::UnreferencedVertex {
            count: unreferenced.len(),
            vertices: unreferenced.iter().copied().take(MAX_EXAMPLES).collect(),
        });
    }

    let (n_components, labels) = connected_components(mesh);
    if n_components > 1 {
        let mut sizes = vec![0usize; n_components];
        for &l in &labels {
            sizes[l] += 1;
        }
        sizes.sort_unstable_by(|a, b| b.cmp(a));
        sizes.truncate(MAX_EXAMPLES);
        findings.push(Finding::SeveralComponents {
            count: n_components,
            largest: sizes,
        });
    }

    let mut loops = DisjointSets::new(n);
    for &[a, b] in &boundary {
        loops.union(a, b);
    }
    let mut loop_roots: Vec<usize> = boundary.iter().map(|e| loops.find(e[0])).collect();
    loop_roots.sort_unstable();
    loop_roots.dedup();
    let n_boundary_loops = loop_roots.len();
    if !boundary.is_empty() {
        findings.push(Finding::BoundaryEdges {
            count: boundary.len(),
            loops: n_boundary_loops,
        });
    }

    let n_edges = mesh.edges().len();
    ValidationReport {
        n_vertices: n,
        n_faces: faces.len(),
        n_edges,
        n_components,
        n_boundary_edges: boundary.len(),
        n_boundary_loops,
        euler_characteristic: n as i64 - n_edges as i64 + faces.len() as i64,
        area: mesh.area(),
        findings,
    }
}
