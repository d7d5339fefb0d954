//! A static 2-d tree over diagram points with deletion, for the geometric queries of the matchers.
//!
//! The tree is implicit: the points are permuted so that the node covering positions `[lo, hi)` stores
//! its splitting point at `mid = (lo + hi) / 2`, its left subtree on `[lo, mid)` and its right subtree
//! on `[mid + 1, hi)`. Every node keeps its bounding box, the number of still-alive points below it
//! and an optional per-subtree maximum of an auxiliary value. Build `O(n log n)`, memory `O(n)`.
//!
//! Queries used by the distances:
//! * report-and-delete every alive point within L-infinity radius `r` (bottleneck BFS), or within
//!   a caller-given ball inside that square (the `L_q` bottleneck),
//! * find one alive point within L-infinity radius `r` (bottleneck DFS), or within such a ball,
//! * the `k` nearest points in a caller-given metric (Wasserstein candidate edges),
//! * a pruned traversal with a caller-given box predicate, near side first (Wasserstein optimality
//!   certificate).
//!
//! Comparisons with `r` use the same floating-point expressions as the bottleneck candidate values
//! (`|x - x'|`), and box pruning relies on the monotonicity of rounded subtraction, so a point is
//! reported exactly when its computed coordinate differences are `<= r`.

/// The tree; positions (`0..len`) index the permuted points.
pub(crate) struct KdTree {
    /// Points in tree order.
    pub pts: Vec<[f64; 2]>,
    /// Caller ids of the points in tree order.
    pub ids: Vec<usize>,
    bmin: Vec<[f64; 2]>,
    bmax: Vec<[f64; 2]>,
    alive_count: Vec<u32>,
    alive: Vec<bool>,
    aux: Vec<f64>,
    aux2: Vec<f64>,
}

impl KdTree {
    /// Build over `(id, point)` pairs.
    pub fn new(items: Vec<(usize, [f64; 2])>) -> KdTree {
        let n = items.len();
        let mut items = items;
        let mut t = KdTree {
            pts: Vec::new(),
            ids: Vec::new(),
            bmin: vec![[0.0; 2]; n],
            bmax: vec![[0.0; 2]; n],
            alive_count: vec![0; n],
            alive: vec![true; n],
            aux: Vec::new(),
            aux2: Vec::new(),
        };
        build(&mut items, 0, &mut t.bmin, &mut t.bmax, &mut t.alive_count);
        t.ids = items.iter().map(|x| x.0).collect();
        t.pts = items.iter().map(|x| x.1).collect();
        t
    }

    /// Make every point alive again. `O(n)`.
    pub fn revive_all(&mut self) {
        self.alive.iter_mut().for_each(|a| *a = true);
        fill_counts(&mut self.alive_count, 0, self.pts.len());
    }

    /// Delete the point at position `p` (no-op if already deleted). `O(log n)`.
    pub fn remove(&mut self, p: usize) {
        if !self.alive[p] {
            return;
        }
        self.alive[p] = false;
        let (mut lo, mut hi) = (0, self.pts.len());
        loop {
            let mid = (lo + hi) / 2;
            self.alive_count[mid] -= 1;
            if p == mid {
                return;
            }
            if p < mid {
                hi = mid;
            } else {
                lo = mid + 1;
            }
        }
    }

    /// Delete and append to `out` (as positions) every alive point `x` with
    /// `|x0 - c0| <= r` and `|x1 - c1| <= r`.
    pub fn take_within_linf(&mut self, c: [f64; 2], r: f64, out: &mut Vec<usize>) {
        self.take_within(c, r, &|x| linf_within(c, x, r), out);
    }

    /// Delete and append to `out` (as positions) every alive point `x` of the L-infinity square of
    /// radius `r` around `c` for which `keep(x)` holds. `keep` must imply the square test (e.g. an
    /// `L_q` ball of radius `r`, since every computed `L_q` distance is at least the computed
    /// L-infinity one): boxes outside the square are pruned.
    pub fn take_within<K>(&mut self, c: [f64; 2], r: f64, keep: &K, out: &mut Vec<usize>)
    where
        K: Fn([f64; 2]) -> bool,
    {
        let start = out.len();
        self.collect(0, self.pts.len(), c, r, keep, out);
        for &p in &out[start..] {
            self.remove(p);
        }
    }

    /// Position of one alive point within L-infinity radius `r` of `c` (not deleted), if any.
    pub fn find_within_linf(&self, c: [f64; 2], r: f64) -> Option<usize> {
        self.find_within(c, r, &|x| linf_within(c, x, r))
    }

    /// Position of one alive point of the square of radius `r` around `c` for which `keep` holds
    /// (not deleted), if any; `keep` as in [`KdTree::take_within`].
    pub fn find_within<K>(&self, c: [f64; 2], r: f64, keep: &K) -> Option<usize>
    where
        K: Fn([f64; 2]) -> bool,
    {
        self.find_rec(0, self.pts.len(), c, r, keep)
    }

    fn find_rec<K>(&self, lo: usize, hi: usize, c: [f64; 2], r: f64, keep: &K) -> Option<usize>
    where
        K: Fn([f64; 2]) -> bool,
    {
        if lo >= hi {
            return None;
        }
        let mid = (lo + hi) / 2;
        if self.alive_count[mid] == 0 {
            return None;
        }
        let (a, b) = (self.bmin[mid], self.bmax[mid]);
        if c[0] - b[0] > r || a[0] - c[0] > r || c[1] - b[1] > r || a[1] - c[1] > r {
            return None;
        }
        if self.alive[mid] && keep(self.pts[mid]) {
            return Some(mid);
        }
        self.find_rec(lo, mid, c, r, keep)
            .or_else(|| self.find_rec(mid + 1, hi, c, r, keep))
    }

    fn collect<K>(&self, lo: usize, hi: usize, c: [f64; 2], r: f64, keep: &K, out: &mut Vec<usize>)
    where
        K: Fn([f64; 2]) -> bool,
    {
        if lo >= hi {
            return;
        }
        let mid = (lo + hi) / 2;
        if self.alive_count[mid] == 0 {
            return;
        }
        let (a, b) = (self.bmin[mid], self.bmax[mid]);
        // Prune when every point of the box is provably farther than r on some axis.
        if c[0] - b[0] > r || a[0] - c[0] > r || c[1] - b[1] > r || a[1] - c[1] > r {
            return;
        }
        if self.alive[mid] && keep(self.pts[mid]) {
            out.push(mid);
        }
        self.collect(lo, mid, c, r, keep, out);
        self.collect(mid + 1, hi, c, r, keep, out);
    }

    /// Set the auxiliary values (indexed by position) whose subtree maxima [`KdTree::visit_from`]
    /// reports.
    pub fn set_aux(&mut self, vals: Vec<f64>, vals2: Vec<f64>) {
        let n = self.pts.len();
        self.aux = vec![f64::NEG_INFINITY; n];
        self.aux2 = vec![f64::NEG_INFINITY; n];
        aux_max(&vals, &vals2, &mut self.aux, &mut self.aux2, 0, n);
    }

    /// Traverse the tree: `enter(bmin, bmax, aux_max, aux2_max)` returns whether to descend into a
    /// subtree, `point(position)` is called for every point of an entered node; the child on
    /// `c`'s side of each split is entered first, and the traversal stops as soon as `point`
    /// returns `false`. Whether it ran to the end. Requires [`KdTree::set_aux`].
    pub fn visit_from<E, P>(&self, c: [f64; 2], enter: &mut E, point: &mut P) -> bool
    where
        E: FnMut([f64; 2], [f64; 2], f64, f64) -> bool,
        P: FnMut(usize) -> bool,
    {
        self.visit_from_rec(0, self.pts.len(), c, enter, point)
    }

    fn visit_from_rec<E, P>(
        &self,
        lo: usize,
        hi: usize,
        c: [f64; 2],
        enter: &mut E,
        point: &mut P,
    ) -> bool
    where
        E: FnMut([f64; 2], [f64; 2], f64, f64) -> bool,
        P: FnMut(usize) -> bool,
    {
        if lo >= hi {
            return true;
        }
        let mid = (lo + hi) / 2;
        if !enter(
            self.bmin[mid],
            self.bmax[mid],
            self.aux[mid],
            self.aux2[mid],
        ) {
            return true;
        }
        if !point(mid) {
            return false;
        }
        let axis = split_axis(self.bmin[mid], self.bmax[mid]);
        let (near, far) = if c[axis] <= self.pts[mid][axis] {
            ((lo, mid), (mid + 1, hi))
        } else {
            ((mid + 1, hi), (lo, mid))
        };
        self.visit_from_rec(near.0, near.1, c, enter, point)
            && self.visit_from_rec(far.0, far.1, c, enter, point)
    }

    /// The `k` nearest positions to `c` under `dist` (with `box_lb(bmin, bmax)` a lower bound of
    /// `dist` over a box), nearest first, ties by position.
    pub fn knn<D, B>(
        &self,
        c: [f64; 2],
        k: usize,
        dist: &D,
        box_lb: &B,
        out: &mut Vec<(f64, usize)>,
    ) where
        D: Fn([f64; 2], [f64; 2]) -> f64,
        B: Fn([f64; 2], [f64; 2], [f64; 2]) -> f64,
    {
        out.clear();
        if k == 0 {
            return;
        }
        self.knn_rec(0, self.pts.len(), c, k, dist, box_lb, out);
    }

    #[allow(clippy::too_many_arguments)]
    fn knn_rec<D, B>(
        &self,
        lo: usize,
        hi: usize,
        c: [f64; 2],
        k: usize,
        dist: &D,
        box_lb: &B,
        out: &mut Vec<(f64, usize)>,
    ) where
        D: Fn([f64; 2], [f64; 2]) -> f64,
        B: Fn([f64; 2], [f64; 2], [f64; 2]) -> f64,
    {
        if lo >= hi {
            return;
        }
        let mid = (lo + hi) / 2;
        if out.len() == k && box_lb(c, self.bmin[mid], self.bmax[mid]) > out[k - 1].0 {
            return;
        }
        let d = dist(c, self.pts[mid]);
        if out.len() < k || d < out[k - 1].0 {
            let at = out.partition_point(|e| e.0 <= d);
            out.insert(at, (d, mid));
            out.truncate(k);
        }
        // Descend first into the child on c's side of the split.
        let axis = split_axis(self.bmin[mid], self.bmax[mid]);
        let go_left_first = c[axis] <= self.pts[mid][axis];
        if go_left_first {
            self.knn_rec(lo, mid, c, k, dist, box_lb, out);
            self.knn_rec(mid + 1, hi, c, k, dist, box_lb, out);
        } else {
            self.knn_rec(mid + 1, hi, c, k, dist, box_lb, out);
            self.knn_rec(lo, mid, c, k, dist, box_lb, out);
        }
    }
}

/// The L-infinity point test of the bottleneck: `|x0 - c0| <= r` and `|x1 - c1| <= r`.
#[inline]
fn linf_within(c: [f64; 2], x: [f64; 2], r: f64) -> bool {
    (x[0] - c[0]).abs() <= r && (x[1] - c[1]).abs() <= r
}

fn split_axis(a: [f64; 2], b: [f64; 2]) -> usize {
    if b[1] - a[1] > b[0] - a[0] {
        1
    } else {
        0
    }
}

fn build(
    items: &mut [(usize, [f64; 2])],
    offset: usize,
    bmin: &mut [[f64; 2]],
    bmax: &mut [[f64; 2]],
    count: &mut [u32],
) {
    let n = items.len();
    if n == 0 {
        return;
    }
    let mut a = [f64::INFINITY; 2];
    let mut b = [f64::NEG_INFINITY; 2];
    for it in items.iter() {
        for k in 0..2 {
            a[k] = a[k].min(it.1[k]);
            b[k] = b[k].max(it.1[k]);
        }
    }
    let mid = n / 2;
    let axis = split_axis(a, b);
    items.select_nth_unstable_by(mid, |x, y| {
        x.1[axis].total_cmp(&y.1[axis]).then(x.0.cmp(&y.0))
    });
    bmin[offset + mid] = a;
    bmax[offset + mid] = b;
    count[offset + mid] = n as u32;
    let (left, rest) = items.split_at_mut(mid);
    build(left, offset, bmin, bmax, count);
    build(&mut rest[1..], offset + mid + 1, bmin, bmax, count);
}

fn fill_counts(count: &mut [u32], lo: usize, hi: usize) {
    if lo >= hi {
        return;
    }
    let mid = (lo + hi) / 2;
    count[mid] = (hi - lo) as u32;
    fill_counts(count, lo, mid);
    fill_counts(count, mid + 1, hi);
}

fn aux_max(
    vals: &[f64],
    vals2: &[f64],
    out: &mut [f64],
    out2: &mut [f64],
    lo: usize,
    hi: usize,
) -> (f64, f64) {
    if lo >= hi {
        return (f64::NEG_INFINITY, f64::NEG_INFINITY);
    }
    let mid = (lo + hi) / 2;
    let l = aux_max(vals, vals2, out, out2, lo, mid);
    let r = aux_max(vals, vals2, out, out2, mid + 1, hi);
    out[mid] = vals[mid].max(l.0).max(r.0);
    out2[mid] = vals2[mid].max(l.1).max(r.1);
    (out[mid], out2[mid])
}
