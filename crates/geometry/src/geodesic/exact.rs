//! Exact polyhedral geodesic distances by window propagation: the improved Chen-Han algorithm
//! (Xin & Wang 2009, "ICH") with exact pruning rules and a queue ordered by a lower bound, so that
//! a query can stop as soon as its targets are final.
//!
//! The distance computed is the length of the shortest path **on the polyhedral surface** (straight
//! inside every face, bending only at saddle and boundary vertices), not along edges. It is exact
//! up to rounding: on planes, cylinders, cones, the cube and the regular tetrahedron it equals the
//! closed-form distance to about `1e-15` relative, it is unchanged (to `1e-14`) by subdividing the
//! faces in their planes, symmetric to `1e-15`, and on FAUST it agrees with libigl's
//! `exact_geodesic` to `1e-13` on average (`tests/geodesic_exact.rs`, `bench/geodesic_exact.py`).
//!
//! # Algorithm
//! A **window** is a set of straight paths from one *pseudo-source* (the source, or a saddle or
//! boundary vertex `I` at distance `sigma = d(I)`) to an interval `[b0, b1]` of a mesh edge. It is
//! stored in the frame of the halfedge `A -> B` of the face it is about to enter: `A = (0, 0)`,
//! `B = (L, 0)`, the face's third corner `C = (cx, cy)` with `cy >= 0`, and the pseudo-source
//! unfolded to `S = (sx, -ay)` with `ay >= 0`. The distance it gives to a point `x` of the
//! interval is `w(x) = sigma + |S - (x, 0)|`, and its **key** is `min_x w(x)` over the interval.
//!
//! Propagating a window through its face:
//! 1. **trim** it against the edge's endpoints: keep only the `x` with `w(x) <= d(A) + x` and
//!    `w(x) <= d(B) + L - x` (current vertex distances, plus a tolerance). `w(x) - d(A) - x` is
//!    non-increasing in `x`, so each condition keeps a sub-interval whose end solves
//!    `sqrt((x - sx)^2 + ay^2) = x + k`, i.e. `x = (sx^2 + ay^2 - k^2) / (2 (k + sx))` with
//!    `k = d(A) - sigma` (mirrored for `B`). This is Xin-Wang's filter made exact: the discarded
//!    part is longer than a real path through `A` (or `B`), and so is everything a straight
//!    continuation of it reaches, so no shortest path is lost. (It subsumes ICH's two edge checks.)
//! 2. the ray `S -> C` crosses `AB` at `x_c = (sx cy + ay cx) / (cy + ay)` (a convex combination
//!    of `sx` and `cx`, well conditioned even for flat faces). If `x_c` is in the interval, `C`
//!    gets the candidate `sigma + |S - C|`.
//! 3. the rays through the interval cross the face and hit `AC` (those left of `x_c`) and `CB`:
//!    the ray through `(b, 0)` hits `A + u (C - A)` with `u = b ay / ((x_c - b) cy + x_c ay)`
//!    (mirrored for `CB`), in `[0, 1]` by construction; each hit interval becomes a child window in
//!    the frame of the neighbouring face's halfedge (a rotation fixed by the images of `AB`, then a
//!    reflection across the edge). Children of boundary edges are dropped.
//! 4. **one angle, one split** (Chen & Han 1990): of the windows crossing `AB` whose rays
//!    contain `C`, only the one giving `C` the smallest distance so far may keep both children;
//!    a later window `w2` with a larger distance to `C` keeps only the child on the side away from
//!    the best window's split point (if the best split is at `p1 < p2`, every path of `w2` to `AC`
//!    crosses the best window's path to `C`, inside the face or inside `w2`'s own funnel, and is
//!    therefore longer than a real path).
//! 5. **pairwise trimming** (MMP's and VTP's idea, one-sided): a child is trimmed at its ends
//!    where it is longer than one of the last two windows pushed on the same edge, from either
//!    side. Both are real paths to the edge's points, and continuing one of them straight from
//!    there is a real path, so the trimmed part carries no shortest path. The zeros of
//!    `w - v` solve a quadratic; they are polished by Newton steps on `w - v` itself (two windows
//!    from the same source give a near-double root, accurate only to `1e-8` before polishing).
//!
//! A saddle vertex (angle sum `> 2 pi`) or boundary vertex (angle sum `> pi`) `v` becomes a
//! pseudo-source when its vertex event (keyed by `d(v)`) is popped: its neighbours get
//! `d(v) + |v u|`, and each face around `v` whose angular span contains a direction bending by at
//! least `pi` on both sides from the one the shortest path arrived from (Mitchell, Mount and
//! Papadimitriou: a shortest path bends only that way) emits a window with source `v` on its
//! opposite edge. Other vertices are never pseudo-sources.
//!
//! **Queue and early termination.** Child keys are clamped to at least their parent's, so no key
//! pushed is below the key being processed. The queue is therefore a bucket queue (Dial): buckets
//! of width `h / 8` (`h` the mean edge length) in increasing order, last in first out within a
//! bucket, `O(1)` per operation; the lower end of the current bucket bounds from below every
//! distance still to be found. The order within a bucket is not exact, so a pseudo-source whose
//! distance drops after it emitted emits again, and the windows of its earlier emission are
//! dropped when popped. [`ExactGeodesics::distances_to`] stops as soon as every target `t` has
//! `d(t) <=` that lower bound. What it returns equals the full solve's values bit for bit: it is a
//! prefix of the same computation, and candidate distances are clamped to at least the key of the
//! window producing them, so no later update can lower a settled value. Its cost is that of the
//! geodesic ball of radius `max_t d(t)` around the source.
//!
//! # Why ICH (and not MMP or VTP)
//! * MMP (Mitchell-Mount-Papadimitriou 1987; Surazhsky et al. 2005, the code in libigl) keeps the
//!   windows of each edge disjoint by intersecting every new window with all of the edge's existing
//!   ones, in both directions: fewer windows, but many more cases to classify robustly, and
//!   windows already queued change under the queue's feet.
//! * VTP (Qin et al. 2016) is the fastest published method, but it orders its work by vertex
//!   distance and propagates all windows of a triangle together, so its queue holds no lower bound
//!   of the distances still to be found: stopping early with a certificate is not natural there.
//! * ICH windows are independent of each other; every pruning rule is a local comparison against
//!   a real path, which is easy to make robust; and the window queue is ordered by a lower bound,
//!   which is exactly what early termination needs. The exact trimming rules above and the angle
//!   restriction of pseudo-sources cut the windows a solve creates (figures, and timings against
//!   libigl's MMP, in `docs/experiments/2026-12-18-from-rustdoc.md`).
//!
//! No Rust crate implements exact polyhedral geodesics (with or without early termination): the
//! crates found compute edge-graph Dijkstra or fast-marching approximations. Hence this module.
//!
//! # Robustness
//! * The layout of every face in the frame of each of its edges is computed from the vertex
//!   coordinates (a dot product and the norm of a cross product), so thin triangles keep the
//!   relative accuracy of their height (edge lengths alone lose a height `t` below about
//!   `1e-8 l`); square roots are only taken of sums of squares. The map from a face's frame to the
//!   frame of a child edge is fixed by the images of the long edge `AB`, not by the child edge's
//!   own direction, so a tiny child edge does not amplify rounding.
//! * Tolerances are angles where lengths would fail: near a source almost on an edge's line a
//!   tiny piece of the edge carries a wide fan of directions. A ray to `C` counts as inside the
//!   interval if it misses it by at most `1e-10` rad (vertices exactly in line with an interval
//!   end, e.g. on a regular grid; the path it gives is too short by only `O(angle^2)`); a window
//!   subtending less than `1e-13` rad is dropped. The pruning rules only discard what is longer
//!   than a real path by more than `1e-9` of the bounding-box diagonal (more than the rounding of
//!   the unfoldings, which needles amplify; a larger margin only prunes less, it loses no
//!   accuracy), and a pseudo-source emits again when its distance drops by more than `1e-11`.
//! * Faces with a repeated vertex index are ignored; faces of zero area (collinear corners) are
//!   propagated through without division by zero; a window whose source lies on its edge's line
//!   (within `1e-12` of its length) and inside its interval fills the face beyond, so it is
//!   replaced by windows on that face's two other edges. Both ends of an edge at most `1e-7` of the
//!   mean edge length (coincident or nearly coincident vertices) are pseudo-sources emitting in
//!   every direction, and no window crosses such an edge, so paths pass a collapsed edge through
//!   its ends, at a cost of at most its length.
//! * Needles (measured on random perturbed icospheres with every fifth face's vertex pulled
//!   towards a neighbour): with shortest edges of `1e-3` to `1e-7` of the mean, symmetry, the
//!   Euclidean and edge-Dijkstra bounds and the triangle inequality hold to `1e-9` and
//!   subdivision invariance to `4e-9` (20000 cases each); with edges down to `1e-10`, around the
//!   collapse threshold, 14% of the meshes differ from their subdivision by `1e-9 .. 1e-6` and the
//!   worst by `2e-6` (3000 cases). Nothing is ever NaN.
//! * A window lineage crossing more faces than the mesh has is dropped (a straight segment of a
//!   shortest path crosses each face at most once): every query terminates.
//! * Non-manifold edges (more than two faces) and non-manifold vertices (several fans) are an
//!   error; inconsistent orientation is accepted (each unfolding is computed per edge pair).
//! * Every vertex outside the source's connected component (or in no face) is at `+inf`.
//!
//! # Cost
//! [`ExactGeodesics::new`] is `O(m log m)`; a full solve ([`ExactGeodesics::distance_from`]) is
//! `O(W)` for the `W` windows it creates; an early-terminated query costs the geodesic ball
//! reaching its farthest target, so a pair a few rings apart is cheap and a far pair costs about a
//! full solve (timings on FAUST against libigl's `exact_geodesic`:
//! `docs/experiments/2026-12-18-from-rustdoc.md`). Memory: a workspace of `O(n + m)`
//! per concurrent query (about 5 MB for FAUST), pooled across queries.
//!
//! Determinism: every query runs sequentially on a fully reset workspace, so results do not
//! depend on the number of threads or on the order queries are scheduled in.

// Negated comparisons are deliberate: they treat NaN as failing the test.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

use crate::mesh::{cross, dot, norm, sub};
use crate::{GeometryError, TriMesh};

use rayon::prelude::*;
use std::cmp::Ordering;
use std::collections::BinaryHeap;
use std::f64::consts::PI;

/// No halfedge / vertex / corner.
const NONE: u32 = u32::MAX;
/// Flag in [`HalfEdge::twin`]: the twin traverses the edge in the same direction (the two faces
/// are inconsistently oriented).
const SAME_DIRECTION: u32 = 1 << 31;
/// Mask of the halfedge index in [`HalfEdge::twin`].
const TWIN_MASK: u32 = SAME_DIRECTION - 1;
/// Flag of a vertex event in [`Item::h`].
const VERTEX_EVENT: u32 = 1 << 31;
/// Angle (radians) by which the ray to a face's opposite corner may miss a window's interval and
/// still count as hitting it (vertices exactly in line with an interval end, e.g. on a regular
/// grid). The path it gives is longer than a real one by only `O(angle^2)`.
const SPLIT_ANGLE: f64 = 1e-10;
/// A window whose source is within this fraction of its edge's length of the edge's line, and
/// inside its interval, is treated as a source on the edge (see [`ExactGeodesics::spray`]).
const FLAT_SOURCE: f64 = 1e-12;
/// How many flat faces in a row a spray may cross.
const MAX_SPRAY: u32 = 8;
/// Windows subtending less than this angle (radians) at their source are dropped.
const MIN_ANGLE: f64 = 1e-13;
/// Absolute distance tolerance of the pruning rules, relative to the bounding-box diagonal: they
/// only discard what is longer than a real path by more than this. It must exceed the rounding of
/// the unfoldings, which needles amplify (edges of `1e-7` of the mean: about `1e-10`); a larger
/// value only makes pruning more conservative, never less accurate.
const PRUNE_TOLERANCE: f64 = 1e-9;
/// Distance (relative to the bounding-box diagonal) by which a pseudo-source's distance must drop
/// for it to emit again (its earlier windows are then stale): the largest error it can leave.
const REEMIT_TOLERANCE: f64 = 1e-11;
/// Angle excess (radians) above which a vertex is a saddle (`> 2 pi`) or a reflex boundary
/// vertex (`> pi`), and angular slack of the pseudo-source direction test.
const ANGLE_TOLERANCE: f64 = 1e-12;
/// Edges shorter than this fraction of the mean edge length count as collapsed.
const SHORT_EDGE: f64 = 1e-7;
/// Angular slack of the "bend by at least pi" test for pseudo-source windows.
const DIRECTION_SLACK: f64 = 1e-9;

/// A halfedge `tail -> head` of a face, with the face laid out in its frame.
#[derive(Clone, Copy, Debug)]
struct HalfEdge {
    /// Edge length `L`.
    len: f64,
    /// The face's third corner `C = (ox, oy)` in the frame `tail = (0, 0)`, `head = (L, 0)`,
    /// `oy >= 0`.
    ox: f64,
    oy: f64,
    /// Tail vertex.
    tail: u32,
    /// Twin halfedge (index, `| SAME_DIRECTION` if it runs the same way), or `NONE` on the
    /// boundary.
    twin: u32,
}

/// Per-corner fan data: corner `3 f + i` is the corner of face `f` at its vertex `i`.
#[derive(Clone, Copy, Debug)]
struct Corner {
    /// Interior angle.
    angle: f64,
    /// Angular coordinate, in the vertex's fan, of the corner's first edge in fan order.
    start: f64,
    /// Whether the fan traverses the corner from its edge `v_i -> v_{i+1}` towards
    /// `v_i -> v_{i+2}` (offsets measured from the former increase the fan coordinate).
    forward: bool,
}

/// Exact geodesic distances on one mesh: the connectivity and face layouts, precomputed once.
///
/// See the [module documentation](crate::geodesic::exact) for the algorithm. The struct is
/// `Send + Sync`; queries take `&self` and allocate their own workspace.
///
/// ```
/// use tofu_geometry::{geodesic::ExactGeodesics, shapes::grid};
/// let plane = grid(8, 8).unwrap();
/// let geo = ExactGeodesics::new(&plane).unwrap();
/// let d = geo.distance_from(0).unwrap();
/// // On a plane the geodesic distance is the Euclidean one: corner to corner is sqrt(2).
/// assert!((d[80] - 2f64.sqrt()).abs() < 1e-12);
/// // Early termination: only the ball of radius d(0, 10) is explored.
/// assert_eq!(geo.distances_to(0, &[10]).unwrap()[0], d[10]);
/// ```
#[derive(Debug, Clone)]
pub struct ExactGeodesics {
    n: usize,
    /// `3 m` halfedges of the kept faces; halfedge `3 f + i` runs from corner `i` to `i + 1`.
    he: Vec<HalfEdge>,
    /// `3 m` corners, indexed like the halfedges (corner `3 f + i` is at the tail of halfedge
    /// `3 f + i`).
    corners: Vec<Corner>,
    /// Corners around each vertex, CSR: `vertex_corners[corner_ptr[v]..corner_ptr[v + 1]]`.
    corner_ptr: Vec<u32>,
    vertex_corners: Vec<u32>,
    /// Total angle around each vertex.
    angle_sum: Vec<f64>,
    boundary: Vec<bool>,
    /// Saddle (angle sum `> 2 pi`) or reflex boundary vertex (angle sum `> pi`), or on a
    /// (near) zero-length edge.
    pseudo: Vec<bool>,
    /// On a (near) zero-length edge: the direction a path arrives from means nothing there, so
    /// the vertex emits windows in every direction.
    omni: Vec<bool>,
    /// Distance tolerance of the pruning rules.
    tau: f64,
    /// Re-emission tolerance ([`REEMIT_TOLERANCE`] of the bounding-box diagonal).
    reemit: f64,
    /// Key range of one bucket of the queue (an eighth of the mean edge length).
    bucket_width: f64,
    /// Edges at most this long are collapsed ([`SHORT_EDGE`] times the mean edge length).
    short_len: f64,
    /// Workspaces of finished queries, reused by later ones.
    pool: WorkspacePool,
}

/// Idle [`Workspace`]s (each `O(n + m)` memory, so that a query need not allocate and clear a
/// fresh one). A clone of the solver starts with an empty pool.
#[derive(Default)]
struct WorkspacePool(std::sync::Mutex<Vec<Workspace>>);

/// Most idle workspaces kept.
const POOL_SIZE: usize = 16;

impl std::fmt::Debug for WorkspacePool {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let idle = self.0.lock().map(|p| p.len()).unwrap_or(0);
        write!(f, "WorkspacePool({idle} idle)")
    }
}

impl Clone for WorkspacePool {
    fn clone(&self) -> Self {
        WorkspacePool::default()
    }
}

/// A workspace taken from the pool, returned to it when dropped.
struct Pooled<'a> {
    ws: Option<Workspace>,
    pool: &'a WorkspacePool,
}

impl std::ops::Deref for Pooled<'_> {
    type Target = Workspace;
    fn deref(&self) -> &Workspace {
        self.ws.as_ref().expect("present until dropped")
    }
}

impl std::ops::DerefMut for Pooled<'_> {
    fn deref_mut(&mut self) -> &mut Workspace {
        self.ws.as_mut().expect("present until dropped")
    }
}

impl Drop for Pooled<'_> {
    fn drop(&mut self) {
        if let (Some(ws), Ok(mut pool)) = (self.ws.take(), self.pool.0.lock()) {
            if pool.len() < POOL_SIZE {
                pool.push(ws);
            }
        }
    }
}

/// Counters of one query, for benchmarks and tests.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ExactStats {
    /// Windows pushed on the queue.
    pub windows_pushed: usize,
    /// Windows popped and propagated (the rest were left when the query stopped early).
    pub windows_propagated: usize,
    /// Vertices that emitted pseudo-source windows (the source included).
    pub pseudo_sources: usize,
    /// Vertices that received a finite distance (those not reached are `+inf` or, after early
    /// termination, possibly not final).
    pub vertices_reached: usize,
}

/// A queue entry: a window on halfedge `h`, or (with `h = v | VERTEX_EVENT`) a vertex event.
#[derive(Clone, Copy, Debug)]
struct Item {
    key: f64,
    h: u32,
    /// The pseudo-source vertex.
    src: u32,
    /// Faces crossed since the pseudo-source (a straight segment of a shortest path crosses each
    /// face at most once, so longer lineages are dropped: this bounds every query).
    level: u32,
    b0: f64,
    b1: f64,
    sx: f64,
    ay: f64,
    sigma: f64,
}

/// Most buckets a [`BucketQueue`] uses; larger keys share the last one.
const MAX_BUCKETS: usize = 1 << 16;

/// A bucketed monotone queue of [`Item`]s (Dial's algorithm): keys are grouped in buckets of a
/// fixed width `delta`, buckets are processed in increasing order and the items of one bucket last
/// in, first out. Every key pushed must be at least the lower end of the current bucket (true
/// here: child keys are clamped to their parent's), so [`BucketQueue::lower_bound`] is a lower
/// bound of every key still queued. Push and pop are `O(1)`; the order is deterministic.
struct BucketQueue {
    width: f64,
    inv_width: f64,
    /// Index of the current bucket.
    base: usize,
    /// `lists[b]`: the items of bucket `b >= base`.
    lists: Vec<Vec<Item>>,
    /// Items queued.
    len: usize,
    /// Highest bucket index used since the last clear.
    top: usize,
    /// Allocations of exhausted buckets, reused by later ones (so that a query's queue memory is
    /// that of its live windows, which stays in cache).
    spare: Vec<Vec<Item>>,
}

impl BucketQueue {
    fn new(width: f64) -> BucketQueue {
        let ok = width > 0.0 && width.is_finite();
        BucketQueue {
            width: if ok { width } else { 0.0 },
            inv_width: if ok { 1.0 / width } else { 0.0 },
            base: 0,
            lists: vec![Vec::new()],
            len: 0,
            top: 0,
            spare: Vec::new(),
        }
    }

    fn clear(&mut self) {
        for l in self.lists.iter_mut().take(self.top + 1) {
            l.clear();
            if l.capacity() > 0 {
                self.spare.push(std::mem::take(l));
            }
        }
        self.base = 0;
        self.len = 0;
        self.top = 0;
    }

    #[inline]
    fn push(&mut self, item: Item) {
        // `as usize` saturates (and maps NaN to 0), so any key gives a valid bucket.
        let b = ((item.key * self.inv_width) as usize).clamp(self.base, MAX_BUCKETS - 1);
        if b >= self.lists.len() {
            self.lists.resize_with(b + 1, Vec::new);
        }
        let list = &mut self.lists[b];
        if list.capacity() == 0 {
            if let Some(v) = self.spare.pop() {
                *list = v;
            }
        }
        list.push(item);
        self.len += 1;
        self.top = self.top.max(b);
    }

    /// A lower bound of every queued key (the lower end of the first non-empty bucket), or `None`
    /// if the queue is empty.
    #[inline]
    fn lower_bound(&mut self) -> Option<f64> {
        if self.len == 0 {
            return None;
        }
        while self.lists[self.base].is_empty() {
            let v = std::mem::take(&mut self.lists[self.base]);
            if v.capacity() > 0 {
                self.spare.push(v);
            }
            self.base += 1;
        }
        Some(self.base as f64 * self.width)
    }

    #[inline]
    fn pop(&mut self) -> Option<Item> {
        self.lower_bound()?;
        self.len -= 1;
        self.lists[self.base].pop()
    }
}

/// A window as remembered on its halfedge for pairwise pruning.
#[derive(Clone, Copy, Debug)]
struct Stored {
    b0: f64,
    b1: f64,
    sx: f64,
    ay: f64,
    sigma: f64,
}

impl Stored {
    /// No window (an empty interval, which overlaps nothing).
    const EMPTY: Stored = Stored {
        b0: 0.0,
        b1: 0.0,
        sx: 0.0,
        ay: 0.0,
        sigma: 0.0,
    };
}

/// The state of one halfedge during a query.
#[derive(Clone, Copy, Debug)]
struct EdgeState {
    /// One angle, one split: the smallest distance to the halfedge's opposite corner among the
    /// windows that split there, and where that window's ray crossed the halfedge.
    split_d: f64,
    split_x: f64,
    /// The last two windows pushed on the halfedge (empty: `b1 <= b0`), for pairwise pruning.
    recent: [Stored; 2],
    /// Whether the record is in `touched_edges`.
    touched: bool,
}

impl EdgeState {
    const EMPTY: EdgeState = EdgeState {
        split_d: f64::INFINITY,
        split_x: 0.0,
        recent: [Stored::EMPTY; 2],
        touched: false,
    };
}

/// A target's distance at the time it was lowered (min-heap).
#[derive(Clone, Copy, Debug, PartialEq)]
struct TargetItem(f64, u32);
impl Eq for TargetItem {}
impl PartialOrd for TargetItem {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for TargetItem {
    fn cmp(&self, other: &Self) -> Ordering {
        other
            .0
            .total_cmp(&self.0)
            .then_with(|| other.1.cmp(&self.1))
    }
}

/// The mutable state of one query, reset between queries in time proportional to what the
/// previous query touched.
struct Workspace {
    d: Vec<f64>,
    /// The corner through which the current shortest path enters each vertex, with the
    /// direction's angular offset in that corner (`NONE`: the source).
    entry_corner: Vec<u32>,
    entry_offset: Vec<f64>,
    /// `d(v)` when `v` last emitted pseudo-source windows (`+inf`: never).
    emitted: Vec<f64>,
    touched_vertices: Vec<u32>,
    /// One angle, one split: the best distance to the opposite corner of each halfedge among the
    /// windows that split there, and where that window's ray crossed the halfedge.
    /// Per halfedge: the one-split record and the last windows pushed (one cache-friendly record).
    edge: Vec<EdgeState>,
    touched_edges: Vec<u32>,
    heap: BucketQueue,
    is_target: Vec<bool>,
    settled: Vec<bool>,
    targets: Vec<u32>,
    target_heap: BinaryHeap<TargetItem>,
    unsettled: usize,
    stats: ExactStats,
}

impl Workspace {
    fn new(n: usize, n_halfedges: usize, bucket_width: f64) -> Workspace {
        Workspace {
            d: vec![f64::INFINITY; n],
            entry_corner: vec![NONE; n],
            entry_offset: vec![0.0; n],
            emitted: vec![f64::INFINITY; n],
            touched_vertices: Vec::new(),
            edge: vec![EdgeState::EMPTY; n_halfedges],
            touched_edges: Vec::new(),
            heap: BucketQueue::new(bucket_width),
            is_target: vec![false; n],
            settled: vec![false; n],
            targets: Vec::new(),
            target_heap: BinaryHeap::new(),
            unsettled: 0,
            stats: ExactStats::default(),
        }
    }

    fn reset(&mut self) {
        for &v in &self.touched_vertices {
            let v = v as usize;
            self.d[v] = f64::INFINITY;
            self.entry_corner[v] = NONE;
            self.emitted[v] = f64::INFINITY;
        }
        self.touched_vertices.clear();
        for &h in &self.touched_edges {
            self.edge[h as usize] = EdgeState::EMPTY;
        }
        self.touched_edges.clear();
        self.heap.clear();
        for &t in &self.targets {
            self.is_target[t as usize] = false;
            self.settled[t as usize] = false;
        }
        self.targets.clear();
        self.target_heap.clear();
        self.unsettled = 0;
        self.stats = ExactStats::default();
    }
}

impl ExactGeodesics {
    /// Precompute the halfedge connectivity, the layout of every face in the frame of each of its
    /// halfedges, the vertex fans with their angle sums, and which vertices are saddle or
    /// boundary pseudo-sources. Cost `O(m log m)`.
    ///
    /// Faces with a repeated vertex index are ignored (they have no surface).
    ///
    /// # Errors
    /// [`GeometryError::InvalidMesh`] if an edge has more than two faces or a vertex's faces do
    /// not form a single fan (non-manifold), or if the mesh is too large for 32-bit indices.
    pub fn new(mesh: &TriMesh) -> Result<ExactGeodesics, GeometryError> {
        let n = mesh.n_vertices();
        let p = mesh.vertices();
        let faces: Vec<[u32; 3]> = mesh
            .faces()
            .iter()
            .filter(|f| f[0] != f[1] && f[1] != f[2] && f[0] != f[2])
            .map(|f| f.map(|i| i as u32))
            .collect();
        let nh = 3 * faces.len();
        if n >= NONE as usize || nh >= TWIN_MASK as usize {
            return Err(GeometryError::InvalidMesh(format!(
                "exact geodesics support fewer than 2^31 halfedges and 2^32 vertices, got {n} \
                 vertices and {nh} halfedges"
            )));
        }
        let tail = |h: usize| faces[h / 3][h % 3] as usize;
        let head = |h: usize| faces[h / 3][(h % 3 + 1) % 3] as usize;
        // The same bits for both directions of an edge.
        let length = |a: usize, b: usize| {
            let (x, y) = if a < b { (p[a], p[b]) } else { (p[b], p[a]) };
            norm(sub(y, x))
        };
        // Twins: sort the halfedges by undirected edge.
        let mut keys: Vec<(u32, u32, u32)> = (0..nh)
            .map(|h| {
                let (a, b) = (tail(h) as u32, head(h) as u32);
                (a.min(b), a.max(b), h as u32)
            })
            .collect();
        keys.sort_unstable();
        let mut twin = vec![NONE; nh];
        let mut i = 0;
        while i < keys.len() {
            let mut j = i + 1;
            while j < keys.len() && keys[j].0 == keys[i].0 && keys[j].1 == keys[i].1 {
                j += 1;
            }
            match j - i {
                1 => {}
                2 => {
                    let (h0, h1) = (keys[i].2 as usize, keys[i + 1].2 as usize);
                    let same = if tail(h0) == tail(h1) {
                        SAME_DIRECTION
                    } else {
                        0
                    };
                    twin[h0] = h1 as u32 | same;
                    twin[h1] = h0 as u32 | same;
                }
                k => {
                    return Err(GeometryError::InvalidMesh(format!(
                        "exact geodesics need a manifold mesh, but edge ({}, {}) has {k} faces",
                        keys[i].0, keys[i].1
                    )))
                }
            }
            i = j;
        }
        // Face layouts per halfedge.
        let mut he = Vec::with_capacity(nh);
        for h in 0..nh {
            let (a, b) = (tail(h), head(h));
            let c = faces[h / 3][(h % 3 + 2) % 3] as usize;
            let l = length(a, b);
            let (ox, oy) = layout(l, sub(p[b], p[a]), sub(p[c], p[a]));
            he.push(HalfEdge {
                len: l,
                ox,
                oy,
                tail: a as u32,
                twin: twin[h],
            });
        }
        // Corners per vertex (CSR).
        let mut count = vec![0u32; n + 1];
        for h in 0..nh {
            count[tail(h) + 1] += 1;
        }
        for v in 0..n {
            count[v + 1] += count[v];
        }
        let corner_ptr = count.clone();
        let mut fill = count;
        let mut vertex_corners = vec![0u32; nh];
        for h in 0..nh {
            let v = tail(h);
            vertex_corners[fill[v] as usize] = h as u32;
            fill[v] += 1;
        }
        // Fans: walk around each vertex from a boundary edge (if any), across shared edges.
        let mut corners: Vec<Corner> = he
            .iter()
            .map(|e| Corner {
                angle: e.oy.atan2(e.ox),
                start: 0.0,
                forward: true,
            })
            .collect();
        let mut angle_sum = vec![0.0; n];
        let mut boundary = vec![false; n];
        let mut pseudo = vec![false; n];
        let mut visited = vec![false; nh];
        for v in 0..n {
            let cs = &vertex_corners[corner_ptr[v] as usize..corner_ptr[v + 1] as usize];
            if cs.is_empty() {
                continue;
            }
            // Corner c = 3f + i: its edges are halfedge c (v -> v_{i+1}) and prev(c)
            // (v_{i+2} -> v).
            let start = cs
                .iter()
                .find_map(|&c| {
                    let c = c as usize;
                    if he[c].twin == NONE {
                        Some((c, true))
                    } else if he[prev(c)].twin == NONE {
                        Some((c, false))
                    } else {
                        None
                    }
                })
                .unwrap_or((cs[0] as usize, true));
            let is_boundary = he[start.0].twin == NONE || he[prev(start.0)].twin == NONE;
            let (mut c, mut forward) = start;
            let mut phi = 0.0;
            let mut seen = 0;
            loop {
                if visited[c] {
                    break;
                }
                visited[c] = true;
                seen += 1;
                corners[c].start = phi;
                corners[c].forward = forward;
                phi += corners[c].angle;
                // Leave through the other edge.
                let out = if forward { prev(c) } else { c };
                let t = he[out].twin;
                if t == NONE {
                    break;
                }
                let t = (t & TWIN_MASK) as usize;
                if he[t].tail as usize == v {
                    c = t;
                    forward = true;
                } else {
                    c = next(t);
                    forward = false;
                }
            }
            if seen != cs.len() {
                return Err(GeometryError::InvalidMesh(format!(
                    "exact geodesics need a manifold mesh, but the faces around vertex {v} form \
                     several fans"
                )));
            }
            angle_sum[v] = phi;
            boundary[v] = is_boundary;
            pseudo[v] = if is_boundary {
                phi > PI + ANGLE_TOLERANCE
            } else {
                phi > 2.0 * PI + ANGLE_TOLERANCE
            };
        }
        let mean_len = if nh > 0 {
            he.iter().map(|e| e.len).sum::<f64>() / nh as f64
        } else {
            0.0
        };
        // Coincident (or nearly coincident) vertices: both ends of a short edge are
        // pseudo-sources in every direction, so that paths can pass through the collapsed edge.
        let mut omni = vec![false; n];
        let short_len = SHORT_EDGE * mean_len;
        for (h, e) in he.iter().enumerate() {
            if e.len <= short_len {
                for v in [tail(h), head(h)] {
                    omni[v] = true;
                    pseudo[v] = true;
                }
            }
        }
        let (lo, hi) = mesh.bounding_box();
        let diag =
            ((hi[0] - lo[0]).powi(2) + (hi[1] - lo[1]).powi(2) + (hi[2] - lo[2]).powi(2)).sqrt();
        Ok(ExactGeodesics {
            n,
            he,
            corners,
            corner_ptr,
            vertex_corners,
            angle_sum,
            boundary,
            pseudo,
            omni,
            tau: PRUNE_TOLERANCE * diag,
            reemit: REEMIT_TOLERANCE * diag,
            bucket_width: mean_len / 8.0,
            short_len,
            pool: WorkspacePool::default(),
        })
    }

    /// Number of vertices `n` of the mesh.
    pub fn n_vertices(&self) -> usize {
        self.n
    }

    /// Whether vertex `v` is a pseudo-source: a saddle (angle sum `> 2 pi`), a boundary vertex
    /// with angle sum `> pi`, or an end of an edge at most `1e-7` of the mean edge length long.
    /// Shortest paths bend only at such vertices. `false` for `v >= n`.
    pub fn is_pseudo_source(&self, v: usize) -> bool {
        self.pseudo.get(v).copied().unwrap_or(false)
    }

    /// The total angle around every vertex (`2 pi` minus the angle defect; 0 for a vertex in no
    /// face).
    pub fn angle_sums(&self) -> &[f64] {
        &self.angle_sum
    }

    /// Exact geodesic distances from `source` to every vertex (length `n`, 0 at the source, `+inf`
    /// outside its connected component). Cost: the full propagation, `O(W)` for `W` windows.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `source >= n`.
    pub fn distance_from(&self, source: usize) -> Result<Vec<f64>, GeometryError> {
        Ok(self.distance_from_with_stats(source)?.0)
    }

    /// [`ExactGeodesics::distance_from`] with the query's counters.
    ///
    /// # Errors
    /// As [`ExactGeodesics::distance_from`].
    pub fn distance_from_with_stats(
        &self,
        source: usize,
    ) -> Result<(Vec<f64>, ExactStats), GeometryError> {
        self.check_vertex("source", source)?;
        let mut ws = self.workspace();
        self.run(&mut ws, source, None);
        Ok((ws.d.clone(), ws.stats))
    }

    /// Exact geodesic distances from `source` to each of `targets` (`out[k] = d(source,
    /// targets[k])`), propagating only until every target's distance is final: the work is that
    /// of the geodesic ball of radius `max_k out[k]`. The values equal those of
    /// [`ExactGeodesics::distance_from`] bit for bit. A target in another component makes the
    /// query run to completion and is `+inf`.
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] if `source` or a target is `>= n`.
    pub fn distances_to(
        &self,
        source: usize,
        targets: &[usize],
    ) -> Result<Vec<f64>, GeometryError> {
        Ok(self.distances_to_with_stats(source, targets)?.0)
    }

    /// [`ExactGeodesics::distances_to`] with the query's counters.
    ///
    /// # Errors
    /// As [`ExactGeodesics::distances_to`].
    pub fn distances_to_with_stats(
        &self,
        source: usize,
        targets: &[usize],
    ) -> Result<(Vec<f64>, ExactStats), GeometryError> {
        self.check_vertex("source", source)?;
        for &t in targets {
            self.check_vertex("target", t)?;
        }
        let mut ws = self.workspace();
        self.run(&mut ws, source, Some(targets));
        Ok((targets.iter().map(|&t| ws.d[t]).collect(), ws.stats))
    }

    /// The distance of every pair, `out[k] = d(a_k, b_k)`. The pairs are grouped by source and
    /// each source is solved once with early termination at all its targets, in parallel over
    /// sources (rayon). The sources are the side with fewer distinct vertices (the first on a
    /// tie); the exact distance is symmetric, so the side changes only rounding. The output does
    /// not depend on the number of threads. Cost: one early-terminated query per distinct source,
    /// i.e. the area of the ball reaching its farthest target (small for a map whose predictions
    /// are a few rings from the truth).
    ///
    /// # Errors
    /// [`GeometryError::InvalidArgument`] naming the first pair with a vertex `>= n`.
    pub fn distances_between(&self, pairs: &[(usize, usize)]) -> Result<Vec<f64>, GeometryError> {
        if let Some((k, &(a, b))) = pairs
            .iter()
            .enumerate()
            .find(|(_, &(a, b))| a >= self.n || b >= self.n)
        {
            return Err(GeometryError::InvalidArgument(format!(
                "pair {k} ({a}, {b}) has a vertex >= {} (the number of vertices)",
                self.n
            )));
        }
        let distinct = |side: &dyn Fn(&(usize, usize)) -> usize| {
            let mut seen = vec![false; self.n];
            pairs
                .iter()
                .filter(|p| !std::mem::replace(&mut seen[side(p)], true))
                .count()
        };
        let from_second = distinct(&|p| p.1) < distinct(&|p| p.0);
        // (source, target, pair index), grouped by source.
        let mut queries: Vec<(usize, usize, usize)> = pairs
            .iter()
            .enumerate()
            .map(|(k, &(a, b))| if from_second { (b, a, k) } else { (a, b, k) })
            .collect();
        queries.sort_unstable();
        let mut groups: Vec<std::ops::Range<usize>> = Vec::new();
        let mut start = 0;
        for i in 1..=queries.len() {
            if i == queries.len() || queries[i].0 != queries[start].0 {
                groups.push(start..i);
                start = i;
            }
        }
        let values: Vec<Vec<(usize, f64)>> = groups
            .par_iter()
            .map_init(
                || (self.workspace(), Vec::new()),
                |(ws, targets), range| {
                    let group = &queries[range.clone()];
                    targets.clear();
                    targets.extend(group.iter().map(|q| q.1));
                    self.run(ws, group[0].0, Some(targets));
                    group.iter().map(|&(_, t, k)| (k, ws.d[t])).collect()
                },
            )
            .collect();
        let mut out = vec![0.0; pairs.len()];
        for (k, v) in values.into_iter().flatten() {
            out[k] = v;
        }
        Ok(out)
    }

    fn check_vertex(&self, what: &str, v: usize) -> Result<(), GeometryError> {
        if v >= self.n {
            return Err(GeometryError::InvalidArgument(format!(
                "{what} is vertex {v}, but the mesh has {} vertices",
                self.n
            )));
        }
        Ok(())
    }

    /// An idle workspace from the pool, or a new one. Every query resets it first, so results do
    /// not depend on which one it gets.
    fn workspace(&self) -> Pooled<'_> {
        let idle = self.pool.0.lock().ok().and_then(|mut p| p.pop());
        Pooled {
            ws: Some(
                idle.unwrap_or_else(|| Workspace::new(self.n, self.he.len(), self.bucket_width)),
            ),
            pool: &self.pool,
        }
    }

    /// One query from `source`; with `targets`, stop once they are all final. Leaves the
    /// distances in `ws.d`.
    fn run(&self, ws: &mut Workspace, source: usize, targets: Option<&[usize]>) {
        ws.reset();
        ws.d[source] = 0.0;
        ws.touched_vertices.push(source as u32);
        if let Some(targets) = targets {
            for &t in targets {
                if !ws.is_target[t] {
                    ws.is_target[t] = true;
                    ws.targets.push(t as u32);
                    ws.unsettled += 1;
                }
            }
            if ws.is_target[source] {
                ws.target_heap.push(TargetItem(0.0, source as u32));
            }
        }
        ws.heap.push(Item {
            key: 0.0,
            h: source as u32 | VERTEX_EVENT,
            src: source as u32,
            level: 0,
            b0: 0.0,
            b1: 0.0,
            sx: 0.0,
            ay: 0.0,
            sigma: 0.0,
        });
        let early = targets.is_some();
        while let Some(key) = ws.heap.lower_bound() {
            if early {
                while let Some(&TargetItem(dt, t)) = ws.target_heap.peek() {
                    if dt > key {
                        break;
                    }
                    ws.target_heap.pop();
                    let t = t as usize;
                    if !ws.settled[t] && ws.d[t] == dt {
                        ws.settled[t] = true;
                        ws.unsettled -= 1;
                    }
                }
                if ws.unsettled == 0 {
                    break;
                }
            }
            let top = ws.heap.pop().expect("peeked");
            if top.h & VERTEX_EVENT != 0 {
                self.emit_pseudo_source(ws, (top.h & !VERTEX_EVENT) as usize, top.key);
            } else {
                ws.stats.windows_propagated += 1;
                self.propagate(ws, top);
            }
        }
        ws.stats.vertices_reached = ws.touched_vertices.len();
    }

    /// Lower `d(v)` to `cand` if smaller, recording the entry direction (`corner`, `offset`
    /// computed by `offset` only if `v` is a pseudo-source) and scheduling a vertex event.
    #[inline]
    fn relax(
        &self,
        ws: &mut Workspace,
        v: usize,
        cand: f64,
        corner: u32,
        offset: impl FnOnce() -> f64,
    ) {
        if cand < ws.d[v] {
            if ws.d[v] == f64::INFINITY {
                ws.touched_vertices.push(v as u32);
            }
            ws.d[v] = cand;
            if self.pseudo[v] {
                ws.entry_corner[v] = corner;
                ws.entry_offset[v] = offset();
                ws.heap.push(Item {
                    key: cand,
                    h: v as u32 | VERTEX_EVENT,
                    src: v as u32,
                    level: 0,
                    b0: 0.0,
                    b1: 0.0,
                    sx: 0.0,
                    ay: 0.0,
                    sigma: 0.0,
                });
            }
            if ws.is_target[v] && !ws.settled[v] {
                ws.target_heap.push(TargetItem(cand, v as u32));
            }
        }
    }

    /// A vertex event: if `d(v)` is still `key`, `v` becomes a pseudo-source: its neighbours are
    /// relaxed along the edges and every face whose angular span at `v` contains a direction
    /// bending by at least `pi` on both sides emits a window on its opposite edge.
    fn emit_pseudo_source(&self, ws: &mut Workspace, v: usize, key: f64) {
        // A stale event (a later one carries the lower distance), or already emitted with (about)
        // this distance.
        if ws.d[v] < key || ws.d[v] >= ws.emitted[v] - self.reemit {
            return;
        }
        ws.emitted[v] = ws.d[v];
        ws.stats.pseudo_sources += 1;
        let dv = ws.d[v];
        let cs = &self.vertex_corners[self.corner_ptr[v] as usize..self.corner_ptr[v + 1] as usize];
        for &c in cs {
            let c = c as usize;
            // Neighbour v_{i+1} along halfedge c: at its corner next(c) the direction to v is the
            // corner's second edge (offset = angle); neighbour v_{i+2} along prev(c): at corner
            // prev(c) the direction to v is the first edge (offset 0).
            let (n1, n2) = (next(c), prev(c));
            let w1 = self.he[n1].tail as usize;
            let w2 = self.he[n2].tail as usize;
            self.relax(ws, w1, dv + self.he[c].len, n1 as u32, || {
                self.corners[n1].angle
            });
            self.relax(ws, w2, dv + self.he[n2].len, n2 as u32, || 0.0);
        }
        // The incoming direction's fan coordinate, if v is not the source.
        let entry = ws.entry_corner[v];
        let phi_in = (entry != NONE && !self.omni[v]).then(|| {
            let k = &self.corners[entry as usize];
            let off = ws.entry_offset[v];
            k.start + if k.forward { off } else { k.angle - off }
        });
        let total = self.angle_sum[v];
        for &c in cs {
            let c = c as usize;
            let k = &self.corners[c];
            let useful = match phi_in {
                None => true,
                Some(phi) if self.boundary[v] => {
                    k.start <= phi - PI + DIRECTION_SLACK
                        || k.start + k.angle >= phi + PI - DIRECTION_SLACK
                }
                Some(phi) => {
                    let (lo, hi) = (PI - DIRECTION_SLACK, total - PI + DIRECTION_SLACK);
                    let rel = (k.start - phi).rem_euclid(total);
                    let end = rel + k.angle;
                    (rel <= hi && end >= lo) || (end > total && end - total >= lo)
                }
            };
            if !useful {
                continue;
            }
            // The opposite edge, from v_{i+1} to v_{i+2}: v is its face's third corner.
            let e = next(c);
            let t = self.he[e].twin;
            if t == NONE {
                continue;
            }
            let he = self.he[e];
            let sx = if t & SAME_DIRECTION != 0 {
                he.ox
            } else {
                he.len - he.ox
            };
            self.push_window(
                ws,
                (t & TWIN_MASK) as usize,
                v as u32,
                0.0,
                he.len,
                sx,
                he.oy,
                dv,
                dv,
                0,
                0,
            );
        }
    }

    /// Trim a window on halfedge `h` (entering `h`'s face) against `h`'s endpoints and push it.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn push_window(
        &self,
        ws: &mut Workspace,
        h: usize,
        src: u32,
        mut b0: f64,
        mut b1: f64,
        sx: f64,
        ay: f64,
        sigma: f64,
        parent_key: f64,
        level: u32,
        depth: u32,
    ) {
        let e = &self.he[h];
        let l = e.len;
        if l <= self.short_len {
            // A collapsed edge: its direction is not known to working precision, and its ends are
            // pseudo-sources emitting in every direction.
            return;
        }
        let (a, b) = (e.tail as usize, self.he[next(h)].tail as usize);
        if !(ay > FLAT_SOURCE * l) {
            // The source lies on this edge's line (a face of zero area between them). Strictly
            // inside the interval, its rays fill the face beyond: emit into that face's two other
            // edges directly. Elsewhere its rays run along the edge (at an end, the source
            // coincides with that vertex, itself a pseudo-source): nothing to propagate.
            let margin = FLAT_SOURCE * l;
            if b0 <= sx && sx <= b1 && sx > margin && sx < l - margin && depth < MAX_SPRAY {
                self.spray(ws, h, src, sx, sigma, parent_key, level, depth + 1);
            }
            return;
        }
        if !trim(
            &mut b0, &mut b1, l, sx, ay, sigma, ws.d[a], ws.d[b], self.tau,
        ) {
            return;
        }
        // Trim against the last windows pushed on this edge, from this side and from the other.
        for o in ws.edge[h].recent {
            if !trim_by_window(
                &mut b0, &mut b1, sx, ay, sigma, o.b0, o.b1, o.sx, o.ay, o.sigma, self.tau, l,
            ) {
                return;
            }
        }
        let t = e.twin;
        if t != NONE {
            let same = t & SAME_DIRECTION != 0;
            for o in ws.edge[(t & TWIN_MASK) as usize].recent {
                let (c0, c1, ox) = if same {
                    (o.b0, o.b1, o.sx)
                } else {
                    (l - o.b1, l - o.b0, l - o.sx)
                };
                if !trim_by_window(
                    &mut b0, &mut b1, sx, ay, sigma, c0, c1, ox, o.ay, o.sigma, self.tau, l,
                ) {
                    return;
                }
            }
        }
        if !subtends(b0, b1, sx, ay) {
            return;
        }
        let state = &mut ws.edge[h];
        if !state.touched {
            state.touched = true;
            ws.touched_edges.push(h as u32);
        }
        let slots = &mut state.recent;
        slots[1] = slots[0];
        slots[0] = Stored {
            b0,
            b1,
            sx,
            ay,
            sigma,
        };
        let key = (sigma + interval_distance(b0, b1, sx, ay)).max(parent_key);
        ws.stats.windows_pushed += 1;
        ws.heap.push(Item {
            key,
            h: h as u32,
            src,
            level,
            b0,
            b1,
            sx,
            ay,
            sigma,
        });
    }

    /// The point `(sx, -ay)` of halfedge `h`'s frame in the frame of the face's halfedge
    /// `prev(h)` (`C -> A`). The rigid motion is fixed by the images of the edge `AB` in both
    /// frames (`A -> (L2, 0)`, `B -> ` the corner laid out in `prev(h)`'s frame), whose direction
    /// is accurate to rounding because `|AB| = L`: deriving it from `C`'s coordinates instead would
    /// lose `1e-16 L / |CA|` of accuracy when `CA` is tiny.
    #[inline]
    fn to_left_frame(&self, h: usize, sx: f64, ay: f64) -> (f64, f64) {
        let (e, f) = (&self.he[h], &self.he[prev(h)]);
        let (cos, sin) = ((f.ox - f.len) / e.len, f.oy / e.len);
        (f.len + cos * sx + sin * ay, sin * sx - cos * ay)
    }

    /// The point `(sx, -ay)` of halfedge `h`'s frame in the frame of `next(h)` (`B -> C`): the
    /// rigid motion maps `B` to the origin and `A` to the corner laid out in `next(h)`'s frame.
    #[inline]
    fn to_right_frame(&self, h: usize, sx: f64, ay: f64) -> (f64, f64) {
        let (e, f) = (&self.he[h], &self.he[next(h)]);
        let (cos, sin) = (-f.ox / e.len, -f.oy / e.len);
        let x = sx - e.len;
        (cos * x + sin * ay, sin * x - cos * ay)
    }

    /// A source at `(sx, 0)` on halfedge `h` (entering `h`'s face): relax the face's opposite
    /// corner and push windows covering the face's two other edges entirely.
    #[allow(clippy::too_many_arguments)]
    fn spray(
        &self,
        ws: &mut Workspace,
        h: usize,
        src: u32,
        sx: f64,
        sigma: f64,
        parent_key: f64,
        level: u32,
        depth: u32,
    ) {
        let e = self.he[h];
        let l = e.len;
        let (ib, ic) = (next(h), prev(h));
        let (cx, cy) = (e.ox, e.oy);
        let c = self.he[ic].tail as usize;
        let dc = (sigma + ((cx - sx) * (cx - sx) + cy * cy).sqrt()).max(parent_key);
        self.relax(ws, c, dc, ic as u32, || {
            let x = sx.clamp(0.0, l);
            (cy * x).atan2(cy * cy - cx * (x - cx)).max(0.0)
        });
        let l2 = self.he[ic].len;
        if l2 > 0.0 && self.he[ic].twin != NONE {
            let (xs, ys) = self.to_left_frame(h, sx, 0.0);
            self.push_child(
                ws, ic, src, 0.0, l2, xs, ys, sigma, parent_key, level, depth,
            );
        }
        let l1 = self.he[ib].len;
        if l1 > 0.0 && self.he[ib].twin != NONE {
            let (xs, ys) = self.to_right_frame(h, sx, 0.0);
            self.push_child(
                ws, ib, src, 0.0, l1, xs, ys, sigma, parent_key, level, depth,
            );
        }
    }

    /// Propagate a window through its face: update the opposite corner and push the children.
    fn propagate(&self, ws: &mut Workspace, w: Item) {
        let h = w.h as usize;
        let e = self.he[h];
        let l = e.len;
        let (ib, ic) = (next(h), prev(h));
        let (a, b, c) = (
            e.tail as usize,
            self.he[ib].tail as usize,
            self.he[ic].tail as usize,
        );
        let (mut b0, mut b1) = (w.b0, w.b1);
        let (sx, ay, sigma) = (w.sx, w.ay, w.sigma);
        // Emitted by a pseudo-source whose distance has dropped since (it has re-emitted), or
        // crossing more faces than a straight shortest path can.
        if sigma > ws.d[w.src as usize] + self.reemit || w.level as usize > self.he.len() / 3 {
            return;
        }
        if !trim(
            &mut b0, &mut b1, l, sx, ay, sigma, ws.d[a], ws.d[b], self.tau,
        ) || !subtends(b0, b1, sx, ay)
        {
            return;
        }
        let (cx, cy) = (e.ox, e.oy);
        let den = cy + ay;
        if !(den > 0.0) {
            return;
        }
        // Where the ray S -> C crosses AB.
        let xc = (sx * cy + ay * cx) / den;
        let dc = (sigma + ((cx - sx) * (cx - sx) + den * den).sqrt()).max(w.key);
        // The angular tolerance as a distance along the edge near each end of the interval:
        // d(angle) / dx = ay / r^2 (capped at the edge length), but at least the rounding error of
        // `xc`, which is relative to the frame's coordinates.
        let floor = 1e-13 * (sx.abs() + l);
        let reach = |x: f64| {
            (SPLIT_ANGLE * ((x - sx) * (x - sx) + ay * ay) / ay)
                .min(l)
                .max(floor)
        };
        if xc >= b0 - reach(b0) && xc <= b1 + reach(b1) {
            // The ray to C arrives in corner ic (at C) between its first edge C -> A and C -> B.
            self.relax(ws, c, dc, ic as u32, || {
                let x = xc.clamp(0.0, l);
                (cy * x).atan2(cy * cy - cx * (x - cx)).max(0.0)
            });
        }
        // Which side of C the rays go (exact comparisons: near a source almost on the edge's line a
        // tiny piece of the interval carries a wide fan of directions).
        let (left, right) = if xc >= b1 {
            (Some((b0, b1)), None)
        } else if xc <= b0 {
            (None, Some((b0, b1)))
        } else {
            let (mut keep_left, mut keep_right) = (true, true);
            let state = &mut ws.edge[h];
            let best = state.split_d;
            if dc < best - self.tau {
                if !state.touched {
                    state.touched = true;
                    ws.touched_edges.push(h as u32);
                }
                state.split_d = dc;
                state.split_x = xc;
            } else if dc > best + self.tau {
                // A better window split at C before: keep only the child away from it.
                // (Equal split points within rounding keep both children.)
                let bx = state.split_x;
                let tol = 1e-12 * l;
                if bx < xc - tol {
                    keep_left = false;
                } else if bx > xc + tol {
                    keep_right = false;
                }
            }
            (
                keep_left.then_some((b0, xc)),
                keep_right.then_some((xc, b1)),
            )
        };
        if let Some((lo, hi)) = left {
            // Child on C -> A (halfedge ic): hits at A + u (C - A).
            let l2 = self.he[ic].len;
            if l2 > 0.0 && self.he[ic].twin != NONE {
                let u0 = hit(lo, xc, cy, ay);
                let u1 = hit(hi, xc, cy, ay);
                // In ic's frame (tail C, head A): x = l2 (1 - u).
                let (xs, ys) = self.to_left_frame(h, sx, ay);
                self.push_child(
                    ws,
                    ic,
                    w.src,
                    l2 * (1.0 - u1),
                    l2 * (1.0 - u0),
                    xs,
                    ys,
                    sigma,
                    w.key,
                    w.level + 1,
                    0,
                );
            }
        }
        if let Some((lo, hi)) = right {
            // Child on B -> C (halfedge ib): hits at B + u (C - B), mirrored formulas.
            let l1 = self.he[ib].len;
            if l1 > 0.0 && self.he[ib].twin != NONE {
                let u0 = hit(l - hi, l - xc, cy, ay);
                let u1 = hit(l - lo, l - xc, cy, ay);
                let (xs, ys) = self.to_right_frame(h, sx, ay);
                self.push_child(
                    ws,
                    ib,
                    w.src,
                    l1 * u0,
                    l1 * u1,
                    xs,
                    ys,
                    sigma,
                    w.key,
                    w.level + 1,
                    0,
                );
            }
        }
    }

    /// A child window on the face's halfedge `e` (interval `[lo, hi]` and source `(xs, -ys)`
    /// expressed in `e`'s frame with the face at `y > 0`), reflected into the frame of `e`'s twin.
    #[allow(clippy::too_many_arguments)]
    #[inline]
    fn push_child(
        &self,
        ws: &mut Workspace,
        e: usize,
        src: u32,
        lo: f64,
        hi: f64,
        xs: f64,
        ys: f64,
        sigma: f64,
        parent_key: f64,
        level: u32,
        depth: u32,
    ) {
        let l = self.he[e].len;
        let t = self.he[e].twin;
        let (lo, hi) = (lo.max(0.0), hi.min(l));
        if !(hi > lo) {
            return;
        }
        let (b0, b1, sx) = if t & SAME_DIRECTION != 0 {
            (lo, hi, xs)
        } else {
            (l - hi, l - lo, l - xs)
        };
        self.push_window(
            ws,
            (t & TWIN_MASK) as usize,
            src,
            b0,
            b1,
            sx,
            ys.max(0.0),
            sigma,
            parent_key,
            level,
            depth,
        );
    }
}

/// Exact geodesic distances from `source` on `mesh`: a one-shot [`ExactGeodesics::new`]
/// followed by [`ExactGeodesics::distance_from`].
///
/// # Errors
/// As [`ExactGeodesics::new`] and [`ExactGeodesics::distance_from`].
pub fn exact_geodesic_distances(mesh: &TriMesh, source: usize) -> Result<Vec<f64>, GeometryError> {
    if source >= mesh.n_vertices() {
        return Err(GeometryError::InvalidArgument(format!(
            "source is vertex {source}, but the mesh has {} vertices",
            mesh.n_vertices()
        )));
    }
    ExactGeodesics::new(mesh)?.distance_from(source)
}

#[inline]
fn next(h: usize) -> usize {
    if h % 3 == 2 {
        h - 2
    } else {
        h + 1
    }
}

#[inline]
fn prev(h: usize) -> usize {
    if h.is_multiple_of(3) {
        h + 2
    } else {
        h - 1
    }
}

/// The third corner `(x, y)`, `y >= 0`, of a face in the frame of its edge `A -> B` (`A` at the
/// origin, `B = (l, 0)`, `l = |ab|`), from `ab = B - A` and `ac = C - A` in space:
/// `x = ac . ab / l`, `y = |ab x ac| / l`. The cross product keeps the height of a thin face to
/// full relative precision (computing it from the three edge lengths would not: a height `t`
/// changes the lengths only by about `t^2 / l`). `(0, 0)` for a zero-length edge.
fn layout(l: f64, ab: [f64; 3], ac: [f64; 3]) -> (f64, f64) {
    if !(l > 0.0) {
        return (0.0, 0.0);
    }
    (dot(ab, ac) / l, norm(cross(ab, ac)) / l)
}

/// The parameter `u in [0, 1]` along `A -> C` where the ray from `S = (sx, -ay)` through `(b, 0)`
/// meets `AC`, given the crossing `xc` of the ray `S -> C` (`b <= xc`):
/// `u = b ay / ((xc - b) cy + xc ay)`.
#[inline]
fn hit(b: f64, xc: f64, cy: f64, ay: f64) -> f64 {
    let den = (xc - b).max(0.0) * cy + xc * ay;
    if den > 0.0 {
        (b * ay / den).clamp(0.0, 1.0)
    } else if b > 0.0 {
        1.0
    } else {
        0.0
    }
}

/// Whether the interval `[b0, b1]` subtends at least [`MIN_ANGLE`] at `S = (sx, -ay)`:
/// `sin(angle) = ay (b1 - b0) / (r0 r1)` with `r_i = |S - (b_i, 0)|`, compared squared. The
/// criterion is an angle, not a length, because near a source almost on the edge's line a tiny
/// piece of the edge carries a wide fan of directions.
#[inline]
fn subtends(b0: f64, b1: f64, sx: f64, ay: f64) -> bool {
    let w = b1 - b0;
    if !(w > 0.0) {
        return false;
    }
    let r0 = (b0 - sx) * (b0 - sx) + ay * ay;
    let r1 = (b1 - sx) * (b1 - sx) + ay * ay;
    let s = ay * w;
    s * s > MIN_ANGLE * MIN_ANGLE * r0 * r1
}

/// `min |S - (x, 0)|` over `x in [b0, b1]` for `S = (sx, -ay)`.
#[inline]
fn interval_distance(b0: f64, b1: f64, sx: f64, ay: f64) -> f64 {
    if sx < b0 {
        ((b0 - sx) * (b0 - sx) + ay * ay).sqrt()
    } else if sx > b1 {
        ((sx - b1) * (sx - b1) + ay * ay).sqrt()
    } else {
        ay
    }
}

/// Restrict `[b0, b1]` to the points where the window `w(x) = sigma + |S - (x, 0)|` is not longer
/// than the path through an endpoint of the edge by more than `tau`: `w(x) <= dp + x + tau` and
/// `w(x) <= dq + (l - x) + tau`. Each condition keeps a sub-interval (the differences are monotone)
/// whose end solves a linear equation. Returns whether a window of positive width is left.
#[allow(clippy::too_many_arguments)]
#[inline]
fn trim(
    b0: &mut f64,
    b1: &mut f64,
    l: f64,
    sx: f64,
    ay: f64,
    sigma: f64,
    dp: f64,
    dq: f64,
    tau: f64,
) -> bool {
    // `|S - (x, 0)| > k + e`, without a square root.
    let longer = |x: f64, k: f64, e: f64| {
        let rhs = k + e;
        rhs < 0.0 || (x - sx) * (x - sx) + ay * ay > rhs * rhs
    };
    if dp < f64::INFINITY {
        let k = dp + tau - sigma;
        if longer(*b1, k, *b1) {
            return false;
        }
        if longer(*b0, k, *b0) {
            let x = (sx * sx + ay * ay - k * k) / (2.0 * (k + sx));
            if x.is_finite() {
                *b0 = x.clamp(*b0, *b1);
            }
        }
    }
    if dq < f64::INFINITY {
        let k = dq + tau - sigma;
        if longer(*b0, k, l - *b0) {
            return false;
        }
        if longer(*b1, k, l - *b1) {
            let m = l - sx;
            let y = (m * m + ay * ay - k * k) / (2.0 * (k + m));
            if y.is_finite() {
                *b1 = (l - y).clamp(*b0, *b1);
            }
        }
    }
    *b1 > *b0
}

/// Trim `[b0, b1]` of the window `w(x) = sigma + |(sx, -ay) - (x, 0)|` at its ends where it is
/// longer by more than `tau` than the window `v(x) = so + |(ox, -oa) - (x, 0)|` known on
/// `[c0, c1]`.
///
/// `e(x) = w(x) - v(x) - tau` changes sign at most twice along the line (the line meets a branch
/// of a hyperbola with foci at both sources at most twice). Its zeros are among the roots of the
/// quadratic obtained by squaring `r_v = r_w + D` (`D = sigma - so - tau`) twice. Those roots are
/// only accurate to about the square root of the machine precision when they are close together,
/// which is the common case of two windows from the same pseudo-source (`D = -tau`: the squared
/// equation has a near-double root at the bisector), so every candidate (the roots and the
/// parabola's vertex) is polished by Newton steps on `e` itself. The sign of `e` on each piece
/// between candidates is then read at the piece's midpoint, so spurious candidates are harmless,
/// and each cut is backed off by `1e-12 l` towards the dominated side (keeping a little too much).
/// A cut misplaced by `dx` could drop points where `w` is better by up to `2 dx - tau`; polishing
/// keeps `dx` near rounding. Returns whether a window of positive width is left.
#[allow(clippy::too_many_arguments)]
#[inline]
fn trim_by_window(
    b0: &mut f64,
    b1: &mut f64,
    sx: f64,
    ay: f64,
    sigma: f64,
    c0: f64,
    c1: f64,
    ox: f64,
    oa: f64,
    so: f64,
    tau: f64,
    l: f64,
) -> bool {
    let lo = b0.max(c0);
    let hi = b1.min(c1);
    if !(hi > lo) {
        return true;
    }
    let dd = sigma - so - tau;
    let rw = |x: f64| ((x - sx) * (x - sx) + ay * ay).sqrt();
    let rv2 = |x: f64| (x - ox) * (x - ox) + oa * oa;
    // e(x) > 0 with one square root: r_w + D > r_v.
    let dominated_at = |x: f64| {
        let t = rw(x) + dd;
        t > 0.0 && t * t > rv2(x)
    };
    let at_start = lo <= *b0;
    let at_end = hi >= *b1;
    let start_dominated = at_start && dominated_at(lo);
    let end_dominated = at_end && dominated_at(hi);
    if !start_dominated && !end_dominated {
        return true;
    }
    // Candidates: roots of (r_v^2 - r_w^2 - D^2)^2 = 4 D^2 r_w^2 and the parabola's vertex.
    let alpha = 2.0 * (sx - ox);
    let gamma = ox * ox - sx * sx + oa * oa - ay * ay - dd * dd;
    let d2 = 4.0 * dd * dd;
    let qa = alpha * alpha - d2;
    let qb = 2.0 * alpha * gamma + 2.0 * d2 * sx;
    let qc = gamma * gamma - d2 * (sx * sx + ay * ay);
    let mut cand = [f64::NAN; 3];
    if qa.abs() > 1e-300 {
        cand[0] = -qb / (2.0 * qa);
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let q = -0.5 * (qb + qb.signum() * disc.sqrt());
            cand[1] = q / qa;
            if q != 0.0 {
                cand[2] = qc / q;
            }
        }
    } else if qb.abs() > 1e-300 {
        cand[0] = -qc / qb;
    }
    let mut pts = [lo, hi, hi, hi, hi];
    let mut np = 1;
    // Unpolished roots are good to about `1e-8` of the coordinates' scale: farther out, a
    // candidate cannot belong to the overlap.
    let margin = 1e-5 * (l + sx.abs() + ox.abs() + ay + oa);
    for x0 in cand {
        if !(x0 > lo - margin && x0 < hi + margin) {
            continue;
        }
        // Newton on e (e' = (x - sx) / r_w - (x - ox) / r_v), from inside [lo, hi].
        let mut x = x0.clamp(lo, hi);
        for _ in 0..2 {
            let (a, b) = (rw(x), rv2(x).sqrt());
            let step = (a + dd - b) / ((x - sx) / a - (x - ox) / b);
            if !step.is_finite() {
                break;
            }
            x = (x - step).clamp(lo, hi);
            if step.abs() <= 1e-15 * (l + x.abs()) {
                break;
            }
        }
        if x > lo && x < hi {
            pts[np] = x;
            np += 1;
        }
    }
    pts[np] = hi;
    np += 1;
    pts[..np].sort_by(f64::total_cmp);
    let dominated = |i: usize| dominated_at(0.5 * (pts[i] + pts[i + 1]));
    let pieces = np - 1;
    let backoff = 1e-12 * l;
    if start_dominated {
        let mut i = 0;
        while i < pieces && dominated(i) {
            i += 1;
        }
        if i == pieces && at_end {
            return false;
        }
        *b0 = (pts[i] - backoff).max(*b0);
    }
    if end_dominated {
        let mut i = pieces;
        while i > 0 && dominated(i - 1) {
            i -= 1;
        }
        *b1 = (pts[i] + backoff).min(*b1);
    }
    *b1 > *b0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_of_a_right_triangle_and_degenerate_ones() {
        // Base (0,0,0)-(3,0,0), C = (0, 4, 0).
        let (x, y) = layout(3.0, [3.0, 0.0, 0.0], [0.0, 4.0, 0.0]);
        assert!(x.abs() < 1e-15 && (y - 4.0).abs() < 1e-15);
        assert_eq!(layout(0.0, [0.0; 3], [1.0, 1.0, 0.0]), (0.0, 0.0));
        // Collinear: C = (1, 0, 0) on a base of length 2.
        let (x, y) = layout(2.0, [2.0, 0.0, 0.0], [1.0, 0.0, 0.0]);
        assert!((x - 1.0).abs() < 1e-15 && y == 0.0);
        // A sliver of relative height 1e-12 keeps its height.
        let (_, y) = layout(1.0, [1.0, 0.0, 0.0], [0.5, 1e-12, 0.0]);
        assert!((y - 1e-12).abs() < 1e-27);
    }

    #[test]
    fn trim_keeps_exactly_the_undominated_part() {
        // Source at (0.5, -1), sigma 0, edge of length 1; A at distance 0.1 makes points near A
        // cheaper through A.
        let (sx, ay) = (0.5, 1.0);
        let (mut b0, mut b1) = (0.0, 1.0);
        assert!(trim(
            &mut b0,
            &mut b1,
            1.0,
            sx,
            ay,
            0.0,
            1.0,
            f64::INFINITY,
            0.0
        ));
        // w(x) = sqrt((x - .5)^2 + 1) = 1 + x at the new b0.
        let w = ((b0 - sx).powi(2) + ay * ay).sqrt();
        assert!((w - (1.0 + b0)).abs() < 1e-14 && b0 > 0.0 && b1 == 1.0);
        // Dominated everywhere by B.
        let (mut b0, mut b1) = (0.0, 1.0);
        assert!(!trim(
            &mut b0,
            &mut b1,
            1.0,
            sx,
            ay,
            0.0,
            f64::INFINITY,
            0.0,
            0.0
        ));
    }

    #[test]
    fn hit_parameters_are_in_the_unit_interval() {
        for &(b, xc, cy, ay) in &[
            (0.0, 0.5, 1.0, 1.0),
            (0.5, 0.5, 1.0, 1.0),
            (0.25, 0.5, 0.0, 1.0),
            (0.0, 0.0, 0.0, 0.0),
            (1.0, 0.5, 1e-300, 1e-300),
        ] {
            let u = hit(b, xc, cy, ay);
            assert!((0.0..=1.0).contains(&u), "{u}");
        }
        assert_eq!(hit(0.5, 0.5, 1.0, 1.0), 1.0);
    }
}
