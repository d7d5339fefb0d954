//! The pruned exact searches: clusters of points (and groups of queries) skipped by the triangle
//! inequality with rounding-safe bounds; the method and the guarantee are in the docs of
//! [`nearest_rows_pruned`] and [`nearest_rows_dual`].

use super::{
    check_inputs, check_shapes, combine, gamma, mean_row, row_major, squared_distance,
    squared_distance_bounded, PointClusters, LANES, QUERY_TILE,
};
use crate::FmapError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use rayon::prelude::*;

/// The rounding safety factor `4 gamma` of the bounds of [`nearest_rows_clustered`].
#[inline(always)]
fn safety(gamma: f64) -> (f64, f64) {
    (1.0 - 4.0 * gamma, 1.0 + 4.0 * gamma)
}

/// One cluster for [`scan_cluster_impl`]: its members (row-major, `k` columns, by decreasing distance
/// to the centre), their indices, their computed distances `rho` to the centre, and the computed
/// distance `dq` of the query to the centre.
struct ClusterScan<'a> {
    members: &'a [f64],
    ids: &'a [usize],
    rho: &'a [f64],
    dq: f64,
}

/// Scans the members of a cluster against `q`, updating `(best, arg)` with the smallest
/// [`squared_distance`] (ties to the smallest index). A member is skipped without evaluating its
/// distance when the triangle inequality `||q - x|| >= | ||q - c|| - ||x - c|| |` proves that its
/// distance exceeds `best` (the annulus test, all roundings covered by the factors `1 +- 4 gamma`,
/// see [`nearest_rows_clustered`]); members come by decreasing `rho`, so once `rho` is too small
/// for every later member the scan stops.
#[inline(always)]
fn scan_cluster_impl(q: &[f64], c: &ClusterScan<'_>, gamma: f64, best: &mut f64, arg: &mut usize) {
    let k = q.len();
    let (lo, hi) = safety(gamma);
    let (d_lo, d_hi) = (c.dq * lo, c.dq * hi);
    // s_hi >= sqrt(best / (1 - gamma)): a member at true distance above it has a computed
    // distance above `best`. The tests use the `best` of the start of the cluster (a larger one
    // only keeps more members), the evaluations the current one.
    let s_hi = reach(*best, gamma);
    let mut kept = [0usize; 2];
    let mut n_kept = 0;
    let update = |d: f64, x: usize, best: &mut f64, arg: &mut usize| {
        if d < *best || (d == *best && x < *arg) {
            *best = d;
            *arg = x;
        }
    };
    for (t, &r) in c.rho.iter().enumerate() {
        if d_lo * lo > (r * hi + s_hi) * hi {
            // ||q - c|| - ||x - c|| > s for this member and every later (closer to the centre) one.
            break;
        }
        if r * lo * lo > (d_hi + s_hi) * hi {
            // ||x - c|| - ||q - c|| > s.
            continue;
        }
        kept[n_kept] = t;
        n_kept += 1;
        if n_kept == 2 {
            // Two members at once (independent chains hide the latency of the additions).
            let (t0, t1) = (kept[0], kept[1]);
            let (d0, d1) = squared_distance_bounded_pair(
                q,
                &c.members[t0 * k..(t0 + 1) * k],
                &c.members[t1 * k..(t1 + 1) * k],
                *best,
            );
            update(d0, c.ids[t0], best, arg);
            update(d1, c.ids[t1], best, arg);
            n_kept = 0;
        }
    }
    if n_kept == 1 {
        let t0 = kept[0];
        let d = squared_distance_bounded(q, &c.members[t0 * k..(t0 + 1) * k], *best);
        update(d, c.ids[t0], best, arg);
    }
}

/// [`squared_distance_bounded`] of `q` to two rows at once: each result is the exact
/// [`squared_distance`] or a partial value above `limit` (the evaluation stops once both are).
#[inline(always)]
fn squared_distance_bounded_pair(q: &[f64], a: &[f64], b: &[f64], limit: f64) -> (f64, f64) {
    let n = q.len().min(a.len()).min(b.len());
    let (q, a, b) = (&q[..n], &a[..n], &b[..n]);
    let (mut la, mut lb) = ([0.0f64; LANES], [0.0f64; LANES]);
    let n_chunks = n / LANES;
    let (cq, ca, cb) = (
        q.chunks_exact(LANES),
        a.chunks_exact(LANES),
        b.chunks_exact(LANES),
    );
    let (rq, ra, rb) = (cq.remainder(), ca.remainder(), cb.remainder());
    let mut count = 0usize;
    for ((x, y), z) in cq.zip(ca).zip(cb) {
        for t in 0..LANES {
            let d = x[t] - y[t];
            la[t] += d * d;
            let e = x[t] - z[t];
            lb[t] += e * e;
        }
        count += 1;
        if count.is_multiple_of(4) && count < n_chunks {
            let (pa, pb) = (combine(&la), combine(&lb));
            if pa > limit && pb > limit {
                return (pa, pb);
            }
        }
    }
    let (mut sa, mut sb) = (combine(&la), combine(&lb));
    for ((x, y), z) in rq.iter().zip(ra).zip(rb) {
        let d = x - y;
        sa += d * d;
        let e = x - z;
        sb += e * e;
    }
    (sa, sb)
}

/// Lower bounds `lb[c]` of the true distance of a query (squared norm `qn2`) to each centre `c`:
/// `lb_c = sqrt(max(d2 - e, 0)) (1 - 4 gamma)` with `d2 = qn2 + |c|^2 - 2 q.c` from the product
/// `dot` and `e = 4 gamma (|q| + |c|)^2` the rounding bound of that product trick.
#[inline(always)]
fn centre_bounds_impl(dot: &[f64], c_norm: &[f64], qn2: f64, gamma: f64, lb: &mut [f64]) {
    let qn = qn2.sqrt();
    let lo = safety(gamma).0;
    for ((l, &g), &cn) in lb.iter_mut().zip(dot).zip(c_norm) {
        let d2 = qn2 + cn * cn - 2.0 * g;
        let e = 4.0 * gamma * (qn + cn) * (qn + cn);
        *l = (d2 - e).max(0.0).sqrt() * lo;
    }
}

/// Exact nearest neighbours with cluster pruning, for point sets of low intrinsic dimension (the
/// spectral embeddings of a surface): same output and guarantee as [`nearest_rows`](super::nearest_rows).
///
/// Method: the points are grouped by [`PointClusters::from_points`] (`c = max(1, n /
/// CLUSTER_SIZE)` clusters, Lloyd-refined); a cluster's centre is its members' mean and its radius
/// `r_c` the largest distance `rho` of a member to it. For a query `q`, the distances to all
/// centres come from one blocked product; by the triangle inequality no member of cluster `c` is
/// closer than `d(q, c) - r_c`, so clusters are visited by increasing bound, skipping those whose
/// bound exceeds `sqrt(best)`, where `best` is the smallest [`squared_distance`] seen so far (whose
/// evaluation is cut short as soon as its partial sum exceeds `best`, which cannot change the
/// answer). Inside a cluster, members come by decreasing `rho`, and a member is skipped without
/// evaluating its distance when `|d(q, c) - rho| > sqrt(best)` (the annulus test; once `rho` is
/// too small, the rest of the cluster is). Every test compares sums of non-negative terms with
/// safety factors `1 +- 4 gamma`, which cover every rounding error: a point is skipped only if its
/// computed distance provably exceeds `best`, so ties still go to the smallest index. The inner
/// loops are compiled for AVX-512F or AVX2 when the CPU has them (the only `unsafe`: calling those
/// builds after checking the CPU), with the same operations in the same order, so the same results.
///
/// Cost: `2 n c k + 2 m c k` flops of products, plus `3 k` flops per visited point; when the
/// queries lie near the point set (a decent map), a few percent of the points are visited, when
/// they do not, up to all of them (then about 1.5 times slower than [`nearest_rows`](super::nearest_rows)).
///
/// # Errors
/// As [`nearest_rows`](super::nearest_rows).
pub fn nearest_rows_pruned(
    points: MatRef<'_, f64>,
    queries: MatRef<'_, f64>,
) -> Result<Vec<usize>, FmapError> {
    check_inputs(points, queries)?;
    let (m, k) = (queries.nrows(), points.ncols());
    if m == 0 {
        return Ok(Vec::new());
    }
    if k == 0 {
        return Ok(vec![0; m]);
    }
    let clusters = PointClusters::from_points(points)?;
    nearest_rows_clustered(points, queries, &clusters)
}

/// [`nearest_rows_pruned`] with a given grouping of the points (e.g. computed once from one
/// embedding and reused while the embedding changes smoothly, as in ZoomOut): centres are the
/// member means of the current `points`, radii their largest member distance; same guarantee.
///
/// # Errors
/// As [`nearest_rows`](super::nearest_rows); [`FmapError::Dimension`] if `clusters` groups a different number of points.
pub fn nearest_rows_clustered(
    points: MatRef<'_, f64>,
    queries: MatRef<'_, f64>,
    clusters: &PointClusters,
) -> Result<Vec<usize>, FmapError> {
    nearest_rows_clustered_impl(points, queries, clusters, None)
}

/// [`nearest_rows_clustered`] with the queries grouped too (`query_clusters`, e.g. computed once
/// from the fixed embedding of the target shape in ZoomOut): same answer, and no product of every
/// query with every centre.
///
/// Method: for a group `Q` of queries with centre `c_Q` (the mean of its queries), the distances
/// of `c_Q` to every point centre come from one product per tile of groups. A query `q` of `Q`,
/// at distance `delta = ||q - c_Q||` of it, has `||q - c|| >= D(c_Q, c) - delta` for every point
/// cluster `c` (triangle inequality); so once `best` is known, no member of cluster `c` is
/// closer if `D(c_Q, c) - r_c > s + delta` with `s = sqrt(best / (1 - gamma))`. The
/// clusters are put in increasing order of `D(c_Q, c) - r_c` (lazily, 32 at a time), and
/// every query of the group visits them in that order (each first tested with the exact distance
/// to its centre) until the bound certifies the rest. Every rounding is covered as in
/// [`nearest_rows_clustered`]. Deterministic for any thread count.
///
/// Cost: `2 g c k` flops of products (`g` groups, `c` point clusters) plus, per query, the
/// distances to its group centre and to the few centres and members it visits.
///
/// # Errors
/// As [`nearest_rows_clustered`]; [`FmapError::Dimension`] if `query_clusters` groups a different
/// number of queries.
pub fn nearest_rows_dual(
    points: MatRef<'_, f64>,
    queries: MatRef<'_, f64>,
    point_clusters: &PointClusters,
    query_clusters: &PointClusters,
) -> Result<Vec<usize>, FmapError> {
    if query_clusters.n_points() != queries.nrows() {
        return Err(FmapError::Dimension(format!(
            "query clusters group {} queries but there are {}",
            query_clusters.n_points(),
            queries.nrows()
        )));
    }
    nearest_rows_clustered_impl(points, queries, point_clusters, Some(query_clusters))
}

/// Clusters put in order at a time in [`nearest_rows_dual`]'s lists.
const LIST_CHUNK: usize = 32;

/// Rows of a matrix stored row by row: row `i` is `data[i * stride..i * stride + k]` (the first `k`
/// entries of a longer row when `stride > k`, e.g. a prefix of a basis).
#[derive(Clone, Copy, Debug)]
pub struct Rows<'a> {
    data: &'a [f64],
    stride: usize,
    k: usize,
    n: usize,
}

impl<'a> Rows<'a> {
    /// The first `k` entries of each of the `n` rows of `data` (row-major, `stride` entries a row).
    ///
    /// # Errors
    /// [`FmapError::Dimension`] if `k > stride` or `data` holds fewer than `n` rows.
    pub fn new(data: &'a [f64], n: usize, k: usize, stride: usize) -> Result<Rows<'a>, FmapError> {
        let needed = if n == 0 { 0 } else { (n - 1) * stride + k };
        if k > stride || data.len() < needed {
            return Err(FmapError::Dimension(format!(
                "rows: {n} rows of {k} entries with stride {stride} need {needed} values (and k <= \
                 stride), got {}",
                data.len()
            )));
        }
        Ok(Rows { data, stride, k, n })
    }

    /// Row `i`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> &'a [f64] {
        &self.data[i * self.stride..i * self.stride + self.k]
    }

    /// Number of rows.
    pub fn nrows(&self) -> usize {
        self.n
    }

    /// Entries per row.
    pub fn ncols(&self) -> usize {
        self.k
    }

    /// The same rows as a faer matrix view (`n x k`, row-major strides).
    fn as_mat(&self) -> MatRef<'a, f64> {
        MatRef::from_row_major_slice_with_stride(
            &self.data
                [..self.n.saturating_sub(1) * self.stride + if self.n == 0 { 0 } else { self.k }],
            self.n,
            self.k,
            self.stride,
        )
    }

    /// The first entry that is not finite, as `(row, column, value)`.
    pub(crate) fn first_non_finite(&self) -> Option<(usize, usize, f64)> {
        (0..self.n).find_map(|i| {
            self.row(i)
                .iter()
                .position(|v| !v.is_finite())
                .map(|j| (i, j, self.row(i)[j]))
        })
    }
}

/// A cluster's centre and its members as `(distance to the centre, index)`, farthest first.
type ClusterOrder = (Vec<f64>, Vec<(f64, usize)>);

/// The points of a grouping laid out for the search: member rows gathered cluster by cluster, each
/// cluster's members by decreasing distance to its centre.
struct Layout {
    k: usize,
    /// Cluster `c` holds layout slots `start[c]..start[c + 1]`.
    start: Vec<usize>,
    /// Centres (member means), row-major `n_c x k`.
    centres: Vec<f64>,
    /// Point index of each slot.
    ids: Vec<usize>,
    /// Computed distance of each slot's point to its centre (decreasing within a cluster).
    rho: Vec<f64>,
    /// Row of each slot, row-major `n x k`.
    members: Vec<f64>,
    /// Largest `rho` of each cluster (0 for an empty one).
    radius: Vec<f64>,
    /// Slot of each point.
    slot_of: Vec<usize>,
    /// Clusters of the cluster centres, for many clusters (see [`Supers`]).
    supers: Option<Supers>,
}

/// Clusters of the cluster centres ("super-clusters"), used by [`nearest_rows_dual`]'s search when
/// there are at least [`SUPER_MIN`] clusters, so that a query group does not bound its distance to
/// every cluster: super-cluster `S` (centre the mean of its clusters' centres) has radius
/// `R_S >= max_c (D(S, c) + r_c)` over its clusters, so `D(q, c) - r_c >= D(q, S) - R_S` for all of
/// them.
struct Supers {
    groups: PointClusters,
    /// Centres, `n_s x k`.
    centres: Mat<f64>,
    norms: Vec<f64>,
    radius: Vec<f64>,
}

/// Clusters from which the dual search groups them into [`Supers`].
const SUPER_MIN: usize = 1024;

impl Supers {
    fn new(centres: &[f64], radius: &[f64], k: usize, gamma: f64) -> Result<Supers, FmapError> {
        let n_c = radius.len();
        let hi = safety(gamma).1;
        let cm = Mat::from_fn(n_c, k, |c, j| centres[c * k + j]);
        let groups = PointClusters::from_points(cm.as_ref())?;
        let n_s = groups.start.len() - 1;
        let mut sc = Mat::<f64>::zeros(n_s, k);
        let mut sr = vec![0.0; n_s];
        for s in 0..n_s {
            let members = &groups.order[groups.start[s]..groups.start[s + 1]];
            let row = mean_row(members, |c| &centres[c * k..(c + 1) * k], k);
            for (j, &v) in row.iter().enumerate() {
                sc[(s, j)] = v;
            }
            sr[s] = members
                .iter()
                .map(|&c| {
                    let d = squared_distance(&centres[c * k..(c + 1) * k], &row).sqrt();
                    (d * hi + radius[c] * hi) * hi
                })
                .fold(0.0f64, f64::max);
        }
        let norms = (0..n_s)
            .map(|s| (0..k).map(|j| sc[(s, j)] * sc[(s, j)]).sum::<f64>().sqrt())
            .collect();
        Ok(Supers {
            groups,
            centres: sc,
            norms,
            radius: sr,
        })
    }
}

impl Layout {
    fn new(points: Rows<'_>, clusters: &PointClusters) -> Layout {
        let (n, k) = (points.nrows(), points.ncols());
        let (start, order) = (&clusters.start, &clusters.order);
        let n_c = start.len() - 1;
        // Per cluster (in parallel): the centre, the members' mean (empty clusters get the origin
        // and radius 0, and are never visited for lack of members), and the members by
        // decreasing distance to it.
        let per_cluster: Vec<ClusterOrder> = (0..n_c)
            .into_par_iter()
            .with_min_len(16)
            .map(|c| {
                let ms = &order[start[c]..start[c + 1]];
                let centre = mean_row(ms, |x| points.row(x), k);
                let mut by_rho: Vec<(f64, usize)> = ms
                    .iter()
                    .map(|&x| (squared_distance(points.row(x), &centre).sqrt(), x))
                    .collect();
                by_rho.sort_unstable_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
                (centre, by_rho)
            })
            .collect();
        let mut centres = Vec::with_capacity(n_c * k);
        let mut ids = Vec::with_capacity(n);
        let mut rho = Vec::with_capacity(n);
        for (centre, by_rho) in &per_cluster {
            centres.extend_from_slice(centre);
            for &(r, x) in by_rho {
                rho.push(r);
                ids.push(x);
            }
        }
        let mut members = vec![0.0; n * k];
        members
            .par_chunks_mut(k * 256)
            .zip(ids.par_chunks(256))
            .for_each(|(block, xs)| {
                for (dst, &x) in block.chunks_exact_mut(k).zip(xs) {
                    dst.copy_from_slice(points.row(x));
                }
            });
        let radius = (0..n_c)
            .map(|c| {
                if start[c] < start[c + 1] {
                    rho[start[c]]
                } else {
                    0.0
                }
            })
            .collect();
        let mut slot_of = vec![0usize; n];
        for (t, &x) in ids.iter().enumerate() {
            slot_of[x] = t;
        }
        Layout {
            supers: None,
            slot_of,
            k,
            start: start.clone(),
            centres,
            ids,
            rho,
            members,
            radius,
        }
    }

    /// Row of slot `t`.
    #[inline(always)]
    fn member(&self, t: usize) -> &[f64] {
        &self.members[t * self.k..(t + 1) * self.k]
    }

    fn n_clusters(&self) -> usize {
        self.start.len() - 1
    }

    fn centre(&self, c: usize) -> &[f64] {
        &self.centres[c * self.k..(c + 1) * self.k]
    }

    /// Distance of `q` to the centre of `c` (relative error below `4 gamma`).
    #[inline(always)]
    fn centre_distance(&self, q: &[f64], c: usize) -> f64 {
        squared_distance(q, self.centre(c)).sqrt()
    }

    /// [`Layout::centre_distance`], or `None` when it proves cluster `c` prunable
    /// ([`cluster_prunable`] with `s_hi`); the distance evaluation stops early once its partial
    /// sum (a lower bound of the full one) already proves it.
    #[inline(always)]
    fn centre_distance_unless_prunable(
        &self,
        q: &[f64],
        c: usize,
        s_hi: f64,
        gamma: f64,
    ) -> Option<f64> {
        let (lo, hi) = safety(gamma);
        let r = self.radius[c];
        let bound = (r * hi + s_hi) * hi / lo;
        let v = squared_distance_bounded(q, self.centre(c), bound * bound);
        if cluster_prunable(v.sqrt() * lo, r, s_hi, gamma) {
            return None;
        }
        // Not provably prunable: the full distance (v is it unless the evaluation stopped early).
        let dq = if v > bound * bound {
            self.centre_distance(q, c)
        } else {
            v.sqrt()
        };
        (!cluster_prunable(dq * lo, r, s_hi, gamma)).then_some(dq)
    }

    /// Scans cluster `c` (`dq` = [`Layout::centre_distance`]) against `q`.
    #[inline(always)]
    fn visit(&self, q: &[f64], c: usize, dq: f64, gamma: f64, best: &mut f64, arg: &mut usize) {
        let (a, b) = (self.start[c], self.start[c + 1]);
        let scan = ClusterScan {
            members: &self.members[a * self.k..b * self.k],
            ids: &self.ids[a..b],
            rho: &self.rho[a..b],
            dq,
        };
        scan_cluster_impl(q, &scan, gamma, best, arg)
    }

    /// Centre norms `|c|`.
    fn centre_norms(&self) -> Vec<f64> {
        self.centres
            .chunks_exact(self.k)
            .map(|r| r.iter().map(|v| v * v).sum::<f64>().sqrt())
            .collect()
    }

    fn centre_matrix(&self) -> Mat<f64> {
        Mat::from_fn(self.n_clusters(), self.k, |c, j| {
            self.centres[c * self.k + j]
        })
    }
}

/// `s_hi >= sqrt(best / (1 - gamma))`: a point whose true distance to the query exceeds it has a
/// computed [`squared_distance`] above `best`.
#[inline]
fn reach(best: f64, gamma: f64) -> f64 {
    (best / (1.0 - gamma)).sqrt() * safety(gamma).1
}

/// True when no member of a cluster (radius `r`) can be closer to the query than `best`, knowing a
/// lower bound `a` of the true distance of the query to its centre: `a > r + s` with `s` =
/// [`reach`], all roundings covered (sums of non-negative terms only).
#[inline]
fn cluster_prunable(a: f64, r: f64, s_hi: f64, gamma: f64) -> bool {
    let (lo, hi) = safety(gamma);
    a * lo > (r * hi + s_hi) * hi
}

fn nearest_rows_clustered_impl(
    points: MatRef<'_, f64>,
    queries: MatRef<'_, f64>,
    clusters: &PointClusters,
    query_clusters: Option<&PointClusters>,
) -> Result<Vec<usize>, FmapError> {
    check_inputs(points, queries)?;
    let (p_rm, q_rm) = (row_major(points), row_major(queries));
    let (n, m, k) = (points.nrows(), queries.nrows(), points.ncols());
    search_rows(
        Rows {
            data: &p_rm,
            stride: k,
            k,
            n,
        },
        Rows {
            data: &q_rm,
            stride: k,
            k,
            n: m,
        },
        clusters,
        query_clusters,
        None,
        None,
    )
}

/// [`nearest_rows_clustered`] (`query_clusters = None`) or [`nearest_rows_dual`] on rows stored
/// row by row (no copy of the inputs), e.g. an embedding computed transposed and a prefix of a
/// basis. Same answers and guarantee.
///
/// # Errors
/// [`FmapError::Dimension`] if the row lengths differ or a grouping groups a different number of
/// rows; [`FmapError::InvalidArgument`] if `points` is empty while `queries` is not, or a value is
/// not finite.
pub fn nearest_rows_clustered_rows(
    points: Rows<'_>,
    queries: Rows<'_>,
    clusters: &PointClusters,
    query_clusters: Option<&PointClusters>,
) -> Result<Vec<usize>, FmapError> {
    nearest_rows_checked(points, queries, clusters, query_clusters, true, None, None)
}

/// The centre (mean row, [`mean_row`]) of each group of `groups`, row-major `n_g x k`; an empty
/// group gets the origin. Each coordinate is averaged on its own, so the centres of a prefix of
/// the columns are the prefix of the centres.
pub(crate) fn group_centres(queries: Rows<'_>, groups: &PointClusters) -> Vec<f64> {
    (0..groups.n_groups())
        .into_par_iter()
        .with_min_len(64)
        .flat_map_iter(|g| {
            let members = &groups.order[groups.start[g]..groups.start[g + 1]];
            mean_row(members, |y| queries.row(y), queries.ncols())
        })
        .collect()
}

/// [`nearest_rows_clustered_rows`], checking the queries for non-finite values only when
/// `check_queries` (a caller that searches the same queries many times checks them once), and
/// with the dual search started, for query `y`, from the point `hint[y]` when given (e.g. the
/// previous iteration's answer: its distance is the first `best`, which only orders the work;
/// the answer is the same for any hint). `group_centres`, when given, are the means of each query
/// group's rows ([`group_centres`], computed once by a caller that searches growing prefixes of the
/// same queries: the mean of a prefix is the prefix of the mean, bit for bit).
pub(crate) fn nearest_rows_checked(
    points: Rows<'_>,
    queries: Rows<'_>,
    clusters: &PointClusters,
    query_clusters: Option<&PointClusters>,
    check_queries: bool,
    hint: Option<&[usize]>,
    group_centres: Option<Rows<'_>>,
) -> Result<Vec<usize>, FmapError> {
    if let Some(h) = hint {
        if h.len() != queries.nrows() || h.iter().any(|&x| x >= points.nrows()) {
            return Err(FmapError::InvalidArgument(format!(
                "nearest neighbours: {} hints for {} queries, or a hint beyond the {} points",
                h.len(),
                queries.nrows(),
                points.nrows()
            )));
        }
    }
    check_shapes(
        points.nrows(),
        queries.nrows(),
        points.ncols(),
        queries.ncols(),
    )?;
    let checked = if check_queries { 2 } else { 1 };
    for (name, r) in [("points", points), ("queries", queries)]
        .into_iter()
        .take(checked)
    {
        if let Some((i, j, v)) = r.first_non_finite() {
            return Err(FmapError::InvalidArgument(format!(
                "nearest neighbours: {name}[{i}, {j}] = {v} is not finite"
            )));
        }
    }
    search_rows(
        points,
        queries,
        clusters,
        query_clusters,
        hint,
        group_centres,
    )
}

fn search_rows(
    points: Rows<'_>,
    queries: Rows<'_>,
    clusters: &PointClusters,
    query_clusters: Option<&PointClusters>,
    hint: Option<&[usize]>,
    group_centres: Option<Rows<'_>>,
) -> Result<Vec<usize>, FmapError> {
    let (n, m, k) = (points.nrows(), queries.nrows(), points.ncols());
    if clusters.n_points() != n {
        return Err(FmapError::Dimension(format!(
            "clusters group {} points but there are {n}",
            clusters.n_points()
        )));
    }
    if let Some(qc) = query_clusters {
        if qc.n_points() != m {
            return Err(FmapError::Dimension(format!(
                "query clusters group {} queries but there are {m}",
                qc.n_points()
            )));
        }
    }
    if let Some(gc) = group_centres {
        let n_g = query_clusters.map_or(0, PointClusters::n_groups);
        if gc.nrows() != n_g || gc.ncols() != k {
            return Err(FmapError::Dimension(format!(
                "{} group centres of {} entries for {n_g} query groups of {k}",
                gc.nrows(),
                gc.ncols()
            )));
        }
    }
    if m == 0 {
        return Ok(Vec::new());
    }
    if k == 0 {
        return Ok(vec![0; m]);
    }
    let mut layout = Layout::new(points, clusters);
    let gamma = gamma(k);
    if query_clusters.is_some() && layout.n_clusters() >= SUPER_MIN {
        layout.supers = Some(Supers::new(&layout.centres, &layout.radius, k, gamma)?);
    }
    let mut out = vec![0usize; m];
    match query_clusters {
        None => search_all(&layout, queries, gamma, &mut out),
        Some(qc) => {
            let owned;
            let gc = match group_centres {
                Some(gc) => gc,
                None => {
                    owned = self::group_centres(queries, qc);
                    Rows::new(&owned, qc.n_groups(), k, k)?
                }
            };
            search_dual(&layout, queries, qc, gc, gamma, hint, &mut out)
        }
    }
    Ok(out)
}

/// For each query: bounds to every centre from one product per tile of queries, the cluster of
/// smallest bound first, then the others that the bound does not exclude.
fn search_all(layout: &Layout, queries: Rows<'_>, gamma: f64, out: &mut [usize]) {
    let n_c = layout.n_clusters();
    let centres = layout.centre_matrix();
    let c_norm = layout.centre_norms();
    let q_mat = queries.as_mat();
    out.par_chunks_mut(QUERY_TILE)
        .enumerate()
        .for_each(|(t, out_tile)| {
            let q0 = t * QUERY_TILE;
            let nq = out_tile.len();
            let mut g = Mat::<f64>::zeros(n_c, nq);
            matmul(
                g.as_mut(),
                Accum::Replace,
                centres.as_ref(),
                q_mat.subrows(q0, nq).transpose(),
                1.0,
                Par::Seq,
            );
            let tile = AllTile {
                layout,
                queries,
                c_norm: &c_norm,
                g: &g,
                q0,
                gamma,
            };
            run_all_tile(&tile, out_tile);
        });
}

/// One tile of queries of [`search_all`].
struct AllTile<'a> {
    layout: &'a Layout,
    queries: Rows<'a>,
    c_norm: &'a [f64],
    /// Products of the centres with the tile's queries (`n_c x nq`).
    g: &'a Mat<f64>,
    q0: usize,
    gamma: f64,
}

impl AllTile<'_> {
    #[inline(always)]
    fn run(&self, out_tile: &mut [usize]) {
        let (layout, gamma) = (self.layout, self.gamma);
        let n_c = layout.n_clusters();
        let radius = &layout.radius;
        let lo = safety(gamma).0;
        let mut lb = vec![0.0f64; n_c];
        let mut todo: Vec<(f64, usize)> = Vec::with_capacity(n_c);
        for (j, slot) in out_tile.iter_mut().enumerate() {
            let qy = self.queries.row(self.q0 + j);
            let qn2: f64 = qy.iter().map(|v| v * v).sum();
            // lb[c]: a lower bound of the true distance of q to centre c.
            centre_bounds_impl(self.g.col_as_slice(j), self.c_norm, qn2, gamma, &mut lb);
            // Visit the cluster of smallest `lb - r` first (ties to the smallest index), then the
            // others that can still hold a closer point, by increasing `lb - r`.
            let mut first = 0;
            for c in 1..n_c {
                if lb[c] - radius[c] < lb[first] - radius[first] {
                    first = c;
                }
            }
            let (mut best, mut arg) = (f64::INFINITY, usize::MAX);
            let dq = layout.centre_distance(qy, first);
            layout.visit(qy, first, dq, gamma, &mut best, &mut arg);
            let mut s_hi = reach(best, gamma);
            todo.clear();
            todo.extend(
                (0..n_c)
                    .filter(|&c| c != first && !cluster_prunable(lb[c], radius[c], s_hi, gamma))
                    .map(|c| (lb[c] - radius[c], c)),
            );
            todo.sort_unstable_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)));
            for &(_, c) in &todo {
                if cluster_prunable(lb[c], radius[c], s_hi, gamma) {
                    continue;
                }
                let dq = layout.centre_distance(qy, c);
                if cluster_prunable(dq * lo, radius[c], s_hi, gamma) {
                    continue;
                }
                let before = best;
                layout.visit(qy, c, dq, gamma, &mut best, &mut arg);
                if best < before {
                    s_hi = reach(best, gamma);
                }
            }
            *slot = arg;
        }
    }
}

/// Query groups per product tile of [`search_dual`].
const GROUP_TILE: usize = 16;

/// [`nearest_rows_dual`]'s search (method there).
fn search_dual(
    layout: &Layout,
    queries: Rows<'_>,
    groups: &PointClusters,
    group_centres: Rows<'_>,
    gamma: f64,
    hint: Option<&[usize]>,
    out: &mut [usize],
) {
    let c_norm = layout.centre_norms();
    // The group centres are compared with the cluster centres, or with the super-clusters' when
    // there are many clusters.
    let cluster_centres;
    let centres = match &layout.supers {
        Some(sup) => sup.centres.as_ref(),
        None => {
            cluster_centres = layout.centre_matrix();
            cluster_centres.as_ref()
        }
    };
    let norms: &[f64] = match &layout.supers {
        Some(sup) => &sup.norms,
        None => &c_norm,
    };
    let scale = {
        let top = |v: &[f64]| v.iter().copied().fold(0.0f64, f64::max);
        let (mut nrm, mut rad) = (top(&c_norm), top(&layout.radius));
        if let Some(sup) = &layout.supers {
            nrm = nrm.max(top(&sup.norms));
            rad = rad.max(top(&sup.radius));
        }
        (nrm, rad)
    };
    let n_c = centres.nrows();
    let n_g = groups.start.len() - 1;
    let answers: Vec<Vec<(usize, usize)>> = (0..n_g.div_ceil(GROUP_TILE))
        .into_par_iter()
        .map(|tile| {
            let g0 = tile * GROUP_TILE;
            let ng = GROUP_TILE.min(n_g - g0);
            let mut dots = Mat::<f64>::zeros(n_c, ng);
            matmul(
                dots.as_mut(),
                Accum::Replace,
                centres,
                group_centres.as_mat().subrows(g0, ng).transpose(),
                1.0,
                Par::Seq,
            );
            let tile = DualTile {
                layout,
                queries,
                groups,
                c_norm: norms,
                scale,
                gc: group_centres,
                dots: &dots,
                g0,
                ng,
                gamma,
                hint,
            };
            let mut found = Vec::new();
            run_dual_tile(&tile, &mut found);
            found
        })
        .collect();
    for (y, x) in answers.into_iter().flatten() {
        out[y] = x;
    }
}

/// One tile of query groups of [`search_dual`].
struct DualTile<'a> {
    layout: &'a Layout,
    queries: Rows<'a>,
    groups: &'a PointClusters,
    /// Norms of the centres the group centres are compared with (clusters' or super-clusters').
    c_norm: &'a [f64],
    /// Largest centre norm and largest radius (clusters' and super-clusters'), for the rounding
    /// slack of the keys.
    scale: (f64, f64),
    /// Centres of all query groups (means of their queries, [`group_centres`]).
    gc: Rows<'a>,
    /// Products of the compared centres with the group centres (`n_c x ng` or `n_s x ng`).
    dots: &'a Mat<f64>,
    g0: usize,
    /// Groups `g0..g0 + ng` are this tile's.
    ng: usize,
    gamma: f64,
    hint: Option<&'a [usize]>,
}

impl DualTile<'_> {
    #[inline(always)]
    fn run(&self, found: &mut Vec<(usize, usize)>) {
        let (layout, gamma, groups) = (self.layout, self.gamma, self.groups);
        let n_c = layout.n_clusters();
        let (lo, hi) = safety(gamma);
        let radius = &layout.radius;
        let cmp = |x: &(f64, usize), y: &(f64, usize)| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1));
        let mut lb = vec![0.0f64; self.c_norm.len()];
        let mut list: Vec<(f64, usize)> = Vec::with_capacity(n_c);
        let mut starts: Vec<(f64, f64, usize)> = Vec::new();
        for t in 0..self.ng {
            let centre = self.gc.row(self.g0 + t);
            let cn2: f64 = centre.iter().map(|v| v * v).sum();
            centre_bounds_impl(self.dots.col_as_slice(t), self.c_norm, cn2, gamma, &mut lb);
            // Keys D_lo(c_Q, c) lo - r_c hi (likewise for super-clusters); `slack` bounds the
            // rounding error of any key (each term is at most |c_Q| + |c| + r).
            let slack = 8.0 * gamma * (cn2.sqrt() + self.scale.0 + self.scale.1 * hi) * hi;
            let g = self.g0 + t;
            let members = &groups.order[groups.start[g]..groups.start[g + 1]];
            // With super-clusters and no hints, each query starts from the cluster of smallest
            // key within the super-cluster of smallest key (a first `best`, hence a finite cap).
            let first = match (&layout.supers, self.hint) {
                (Some(sup), None) => {
                    let mut s_best = 0;
                    for (s_i, &l) in lb.iter().enumerate() {
                        if l * lo - sup.radius[s_i] * hi < lb[s_best] * lo - sup.radius[s_best] * hi
                        {
                            s_best = s_i;
                        }
                    }
                    sup.groups.order[sup.groups.start[s_best]..sup.groups.start[s_best + 1]]
                        .iter()
                        .map(|&c| {
                            let d = squared_distance(centre, layout.centre(c)).sqrt();
                            (d * lo - radius[c] * hi, c)
                        })
                        .min_by(cmp)
                        .map(|(_, c)| c)
                }
                _ => None,
            };
            // Per query: the distance bound to the group centre and the first `best` (the
            // hint's distance, or that of the first cluster), hence the first limit on keys.
            starts.clear();
            for &y in members {
                let qy = self.queries.row(y);
                let delta_hi = squared_distance(qy, centre).sqrt() * hi;
                let (mut best, mut arg) = match self.hint {
                    Some(h) => (
                        squared_distance(qy, layout.member(layout.slot_of[h[y]])),
                        h[y],
                    ),
                    None => (f64::INFINITY, usize::MAX),
                };
                if let (Some(c), None) = (first, self.hint) {
                    let dq = layout.centre_distance(qy, c);
                    layout.visit(qy, c, dq, gamma, &mut best, &mut arg);
                }
                starts.push((delta_hi, best, arg));
            }
            // Keys above every query's first limit can never be visited (limits only decrease),
            // so only the others are listed; the list is put in increasing order lazily, a chunk
            // at a time (most queries stop within the first chunk).
            let first_limit = |&(delta_hi, best, _): &(f64, f64, usize)| {
                slack + (reach(best, gamma) + delta_hi) * hi
            };
            let cap = starts
                .iter()
                .map(first_limit)
                .fold(f64::NEG_INFINITY, f64::max);
            list.clear();
            match &layout.supers {
                None => list.extend(
                    (0..n_c)
                        .map(|c| (lb[c] * lo - radius[c] * hi, c))
                        .filter(|&(key, _)| key <= cap),
                ),
                Some(sup) => {
                    // A super-cluster whose key exceeds the cap holds no cluster under it (its
                    // key bounds theirs from below); the others' clusters get exact keys.
                    for (s_i, &l) in lb.iter().enumerate() {
                        if l * lo - sup.radius[s_i] * hi > cap + slack {
                            continue;
                        }
                        let g = &sup.groups;
                        for &c in &g.order[g.start[s_i]..g.start[s_i + 1]] {
                            let d = squared_distance(centre, layout.centre(c)).sqrt();
                            let key = d * lo - radius[c] * hi;
                            if key <= cap {
                                list.push((key, c));
                            }
                        }
                    }
                }
            }
            let n_list = list.len();
            let mut sorted = 0;
            for (&y, start) in members.iter().zip(&starts) {
                let qy = self.queries.row(y);
                let (delta_hi, mut best, mut arg) = *start;
                let mut s_hi = reach(best, gamma);
                let mut limit = first_limit(start);
                for i in 0..n_list {
                    if i == sorted {
                        let end = (sorted + LIST_CHUNK).min(n_list);
                        let rest = &mut list[sorted..];
                        if end < n_list {
                            rest.select_nth_unstable_by(end - sorted - 1, cmp);
                        }
                        rest[..end - sorted].sort_unstable_by(cmp);
                        sorted = end;
                    }
                    let (key, c) = list[i];
                    // Every later cluster c' has D(c_Q, c') - r_c' > s + ||q - c_Q||, so
                    // ||q - c'|| - r_c' > s: none can hold a closer point.
                    if key > limit {
                        break;
                    }
                    if let Some(dq) = layout.centre_distance_unless_prunable(qy, c, s_hi, gamma) {
                        let before = best;
                        layout.visit(qy, c, dq, gamma, &mut best, &mut arg);
                        if best < before {
                            s_hi = reach(best, gamma);
                            limit = slack + (s_hi + delta_hi) * hi;
                        }
                    }
                }
                found.push((y, arg));
            }
        }
    }
}

/// Declares `$name(args)`, which runs `$body` compiled for AVX-512F or AVX2 when the CPU has them
/// (the code inlined into it then uses the wider registers), else as is: the same operations in
/// the same order on every path (no FMA contraction), so the results are identical.
macro_rules! simd_dispatch {
    ($name:ident, $avx512:ident, $avx2:ident, ($($arg:ident: $ty:ty),*), $body:expr) => {
        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx512f")]
        unsafe fn $avx512($($arg: $ty),*) {
            $body
        }

        #[cfg(target_arch = "x86_64")]
        #[target_feature(enable = "avx2")]
        unsafe fn $avx2($($arg: $ty),*) {
            $body
        }

        fn $name($($arg: $ty),*) {
            #[cfg(target_arch = "x86_64")]
            {
                if std::arch::is_x86_feature_detected!("avx512f") {
                    // SAFETY: the CPU supports AVX-512F (checked just above).
                    unsafe { $avx512($($arg),*) };
                    return;
                }
                if std::arch::is_x86_feature_detected!("avx2") {
                    // SAFETY: the CPU supports AVX2 (checked just above).
                    unsafe { $avx2($($arg),*) };
                    return;
                }
            }
            $body
        }
    };
}

simd_dispatch!(run_all_tile, run_all_tile_avx512, run_all_tile_avx2,
    (tile: &AllTile<'_>, out: &mut [usize]), tile.run(out));
simd_dispatch!(run_dual_tile, run_dual_tile_avx512, run_dual_tile_avx2,
    (tile: &DualTile<'_>, found: &mut Vec<(usize, usize)>), tile.run(found));

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nearest::nearest_rows_brute;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(48))]

        /// Any hints (here arbitrary points) leave the dual search's answers equal to the brute
        /// force's, as do skipped query checks.
        #[test]
        fn any_hints_are_exact(
            k in 1usize..10,
            pts in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 10), 1..90),
            qs in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 10), 1..50),
            seed in 0usize..1000,
            group in 1usize..6,
        ) {
            let p = Mat::from_fn(pts.len(), k, |i, j| pts[i][j]);
            let q = Mat::from_fn(qs.len(), k, |i, j| qs[i][j]);
            let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
            let (p_rm, q_rm) = (row_major(p.as_ref()), row_major(q.as_ref()));
            let pr = Rows::new(&p_rm, pts.len(), k, k).unwrap();
            let qr = Rows::new(&q_rm, qs.len(), k, k).unwrap();
            let pc = PointClusters::from_points(p.as_ref()).unwrap();
            let qc = PointClusters::from_points(q.as_ref()).unwrap().split(q.as_ref(), group).unwrap();
            let hint: Vec<usize> = (0..qs.len()).map(|y| (y * 31 + seed) % pts.len()).collect();
            let got = nearest_rows_checked(pr, qr, &pc, Some(&qc), false, Some(&hint), None).unwrap();
            prop_assert_eq!(&got, &brute);
            let got = nearest_rows_checked(pr, qr, &pc, Some(&qc), true, Some(&brute), None).unwrap();
            prop_assert_eq!(&got, &brute);
        }
    }

    /// Enough clusters for the super-cluster level (more than `SUPER_MIN`): a surface-like point
    /// set in R^6 and noisy queries, without and with hints, against the brute force.
    #[test]
    fn super_clusters_are_exact() {
        let (side, k) = (162usize, 6usize);
        let n = side * side;
        let f = |u: f64, v: f64, j: usize| ((j + 1) as f64 * u + (j % 3) as f64 * v).sin();
        let p = Mat::from_fn(n, k, |i, j| {
            f((i / side) as f64 * 0.039, (i % side) as f64 * 0.039, j)
        });
        let m = 600;
        let q = Mat::from_fn(m, k, |y, j| {
            f(
                (y * 37 % side) as f64 * 0.039 + 0.01,
                (y * 11 % side) as f64 * 0.039,
                j,
            ) + 0.003 * (((y * 7 + j) % 5) as f64 - 2.0)
        });
        let pc = PointClusters::from_points(p.as_ref()).unwrap();
        assert!(pc.start.len() > SUPER_MIN);
        let qc = PointClusters::from_points(q.as_ref())
            .unwrap()
            .split(q.as_ref(), 8)
            .unwrap();
        let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
        let (p_rm, q_rm) = (row_major(p.as_ref()), row_major(q.as_ref()));
        let pr = Rows::new(&p_rm, n, k, k).unwrap();
        let qr = Rows::new(&q_rm, m, k, k).unwrap();
        assert_eq!(
            nearest_rows_checked(pr, qr, &pc, Some(&qc), true, None, None).unwrap(),
            brute
        );
        let hint: Vec<usize> = (0..m).map(|y| (y * 4099) % n).collect();
        assert_eq!(
            nearest_rows_checked(pr, qr, &pc, Some(&qc), true, Some(&hint), None).unwrap(),
            brute
        );
    }

    #[test]
    fn rejects_bad_hints() {
        let data = [0.0, 1.0, 2.0];
        let r = Rows::new(&data, 3, 1, 1).unwrap();
        let pc = PointClusters::from_assignment(&[0, 0, 0], 1).unwrap();
        for hint in [vec![0, 1], vec![0, 1, 3]] {
            assert!(matches!(
                nearest_rows_checked(r, r, &pc, Some(&pc), true, Some(&hint), None),
                Err(FmapError::InvalidArgument(_))
            ));
        }
    }
}
