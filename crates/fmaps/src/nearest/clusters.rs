//! Groupings of the rows of a point set ([`PointClusters`]) for the pruned searches: Lloyd-refined
//! clusters and their bisection into small groups.

use super::{mean_row, nearest_rows, nearest_rows_pruned, row_major, squared_distance};
use crate::FmapError;
use faer::{Mat, MatRef};

/// Target number of points per cluster of [`nearest_rows_pruned`](super::nearest_rows_pruned).
pub const CLUSTER_SIZE: usize = 24;

/// Rounds of Lloyd's algorithm in [`PointClusters::from_points`] (tighter clusters prune better:
/// on FAUST two rounds halve the points a query visits).
pub const LLOYD_ROUNDS: usize = 2;

/// Largest query group of the groupings that ZoomOut and ICP pass to [`nearest_rows_dual`](super::nearest_rows_dual)
/// ([`PointClusters::split`] of the target's clusters).
pub const QUERY_GROUP: usize = 8;

/// Centres from which [`PointClusters::from_points`] assigns points with the pruned search (itself
/// clustering the centres) instead of the dense one: the assignment then costs about `n log n`
/// instead of `n^2 / CLUSTER_SIZE` distance evaluations.
const PRUNED_ASSIGNMENT: usize = 1024;

/// The nearest centre of every point (exact, ties to the smallest index).
fn assign_to_centres(
    centres: MatRef<'_, f64>,
    points: MatRef<'_, f64>,
) -> Result<Vec<usize>, FmapError> {
    if centres.nrows() >= PRUNED_ASSIGNMENT {
        nearest_rows_pruned(centres, points)
    } else {
        nearest_rows(centres, points)
    }
}

/// A grouping of the `n` rows of a point set into clusters, for [`nearest_rows_clustered`](super::nearest_rows_clustered). Any
/// grouping gives exact answers; groups of nearby points give fast ones.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct PointClusters {
    /// Cluster `c` holds the points `order[start[c]..start[c + 1]]` (ascending inside a cluster).
    pub(super) start: Vec<usize>,
    pub(super) order: Vec<usize>,
}

impl PointClusters {
    /// Groups the rows of `points` (`n x k`) around `max(1, n / CLUSTER_SIZE)` centres: the points
    /// at evenly spaced indices, then [`LLOYD_ROUNDS`] rounds of Lloyd's algorithm (each point
    /// joins its nearest centre by [`nearest_rows`], each centre moves to its members' mean; a
    /// centre left without members stays). Cost `2 (LLOYD_ROUNDS + 1) n^2 k / CLUSTER_SIZE` flops.
    /// Deterministic.
    ///
    /// # Errors
    /// [`FmapError::InvalidArgument`] if `points` is empty or has a non-finite value.
    pub fn from_points(points: MatRef<'_, f64>) -> Result<PointClusters, FmapError> {
        let (n, k) = (points.nrows(), points.ncols());
        if n == 0 {
            return Err(FmapError::InvalidArgument(
                "clusters of an empty point set".into(),
            ));
        }
        let n_c = (n / CLUSTER_SIZE).max(1);
        let mut centres = Mat::from_fn(n_c, k, |c, j| points[(c * n / n_c, j)]);
        let mut assign = assign_to_centres(centres.as_ref(), points)?;
        for _ in 0..LLOYD_ROUNDS {
            let mut count = vec![0usize; n_c];
            let mut sum = Mat::<f64>::zeros(n_c, k);
            for (x, &a) in assign.iter().enumerate() {
                count[a] += 1;
                for j in 0..k {
                    sum[(a, j)] += points[(x, j)];
                }
            }
            for (c, &m) in count.iter().enumerate() {
                if m > 0 {
                    for j in 0..k {
                        centres[(c, j)] = sum[(c, j)] / m as f64;
                    }
                }
            }
            assign = assign_to_centres(centres.as_ref(), points)?;
        }
        PointClusters::from_assignment(&assign, n_c)
    }

    /// Splits every cluster into groups of at most `max_size` points by recursive bisection in the
    /// rows of `points` (`n x k`, the grouped points): a set larger than `max_size` is split
    /// between its member `a` farthest from its mean and the member `b` farthest from `a`, each
    /// point joining the closer of the two (ties to `a`; halves by index if all points
    /// coincide). Cost `O(n k log(CLUSTER_SIZE))`. Deterministic.
    ///
    /// # Errors
    /// [`FmapError::Dimension`] if `points` does not have one row per grouped point;
    /// [`FmapError::InvalidArgument`] if `max_size` is 0.
    pub fn split(
        &self,
        points: MatRef<'_, f64>,
        max_size: usize,
    ) -> Result<PointClusters, FmapError> {
        if points.nrows() != self.n_points() {
            return Err(FmapError::Dimension(format!(
                "splitting a grouping of {} points with {} rows",
                self.n_points(),
                points.nrows()
            )));
        }
        if max_size == 0 {
            return Err(FmapError::InvalidArgument(
                "groups of at most 0 points".into(),
            ));
        }
        let rows = row_major(points);
        let k = points.ncols();
        let row = |x: usize| &rows[x * k..(x + 1) * k];
        let mut assign = vec![0usize; self.n_points()];
        let mut n_groups = 0;
        let mut stack: Vec<Vec<usize>> = Vec::new();
        for c in 0..self.start.len() - 1 {
            stack.push(self.order[self.start[c]..self.start[c + 1]].to_vec());
            while let Some(set) = stack.pop() {
                if set.is_empty() {
                    continue;
                }
                if set.len() <= max_size {
                    for &x in &set {
                        assign[x] = n_groups;
                    }
                    n_groups += 1;
                    continue;
                }
                let mean = mean_row(&set, row, k);
                let farthest = |from: &[f64]| {
                    let mut best = (f64::NEG_INFINITY, usize::MAX);
                    for &x in &set {
                        let d = squared_distance(row(x), from);
                        if d > best.0 || (d == best.0 && x < best.1) {
                            best = (d, x);
                        }
                    }
                    best.1
                };
                let a = farthest(&mean);
                let b = farthest(row(a));
                let (mut near_a, mut near_b): (Vec<usize>, Vec<usize>) =
                    set.iter().partition(|&&x| {
                        squared_distance(row(x), row(a)) <= squared_distance(row(x), row(b))
                    });
                if near_a.is_empty() || near_b.is_empty() {
                    near_a = set[..set.len() / 2].to_vec();
                    near_b = set[set.len() / 2..].to_vec();
                }
                stack.push(near_b);
                stack.push(near_a);
            }
        }
        PointClusters::from_assignment(&assign, n_groups.max(1))
    }

    /// The grouping where point `x` belongs to cluster `assign[x]` (any grouping is valid). Cost
    /// `O(n + n_c)`.
    ///
    /// # Errors
    /// [`FmapError::InvalidArgument`] if `n_c` is 0 or an entry of `assign` is not below `n_c`.
    pub fn from_assignment(assign: &[usize], n_c: usize) -> Result<PointClusters, FmapError> {
        if n_c == 0 {
            return Err(FmapError::InvalidArgument(
                "a grouping needs at least one cluster".into(),
            ));
        }
        if let Some((x, &a)) = assign.iter().enumerate().find(|(_, &a)| a >= n_c) {
            return Err(FmapError::InvalidArgument(format!(
                "point {x} is assigned to cluster {a} of {n_c}"
            )));
        }
        // Counting sort of the points by cluster (ascending index inside a cluster).
        let mut start = vec![0usize; n_c + 1];
        for &a in assign {
            start[a + 1] += 1;
        }
        for c in 0..n_c {
            start[c + 1] += start[c];
        }
        let mut fill = start.clone();
        let mut order = vec![0usize; assign.len()];
        for (x, &a) in assign.iter().enumerate() {
            order[fill[a]] = x;
            fill[a] += 1;
        }
        Ok(PointClusters { start, order })
    }

    /// Number of points grouped.
    pub fn n_points(&self) -> usize {
        self.order.len()
    }

    /// Number of groups (empty ones included).
    pub fn n_groups(&self) -> usize {
        self.start.len() - 1
    }

    /// The members of each group (ascending indices inside a group, empty groups included).
    pub fn groups(&self) -> Vec<Vec<usize>> {
        self.start
            .windows(2)
            .map(|w| self.order[w[0]..w[1]].to_vec())
            .collect()
    }
}
