//! The blocked nearest-neighbour search against the brute force.

use faer::Mat;
use proptest::prelude::*;
use tofu_fmaps::nearest::{
    nearest_rows, nearest_rows_brute, nearest_rows_clustered, nearest_rows_clustered_rows,
    nearest_rows_dual, nearest_rows_pruned, PointClusters, Rows, POINT_TILE, QUERY_TILE,
};
use tofu_fmaps::FmapError;

fn mat(rows: &[Vec<f64>], k: usize) -> Mat<f64> {
    Mat::from_fn(rows.len(), k, |i, j| rows[i][j])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Continuous random coordinates.
    #[test]
    fn blocked_equals_brute_force(
        k in 1usize..24,
        pts in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 24), 1..120),
        qs in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 24), 0..80),
    ) {
        let (p, q) = (mat(&pts, k), mat(&qs, k));
        let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
        prop_assert_eq!(&nearest_rows(p.as_ref(), q.as_ref()).unwrap(), &brute);
        prop_assert_eq!(&nearest_rows_pruned(p.as_ref(), q.as_ref()).unwrap(), &brute);
    }

    /// Any grouping of the points (here random, with empty clusters) gives the brute-force answer.
    #[test]
    fn any_grouping_is_exact(
        k in 1usize..12,
        pts in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 12), 1..100),
        qs in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 12), 1..40),
        n_c in 1usize..12,
        seed in 0usize..1000,
    ) {
        let (p, q) = (mat(&pts, k), mat(&qs, k));
        let assign: Vec<usize> = (0..pts.len()).map(|x| (x * 7 + seed) % (n_c * 2) % n_c).collect();
        let clusters = PointClusters::from_assignment(&assign, n_c).unwrap();
        prop_assert_eq!(nearest_rows_clustered(p.as_ref(), q.as_ref(), &clusters).unwrap(),
                        nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap());
    }

    /// Any grouping of the points and any of the queries (random, with empty groups) give the
    /// brute-force answer through the dual search, as do Lloyd clusters and their bisection.
    #[test]
    fn dual_any_groupings_are_exact(
        k in 1usize..12,
        pts in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 12), 1..100),
        qs in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 12), 1..60),
        n_c in 1usize..12,
        n_g in 1usize..9,
        max_size in 1usize..6,
        seed in 0usize..1000,
    ) {
        let (p, q) = (mat(&pts, k), mat(&qs, k));
        let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
        let assign: Vec<usize> = (0..pts.len()).map(|x| (x * 7 + seed) % (n_c * 2) % n_c).collect();
        let pc = PointClusters::from_assignment(&assign, n_c).unwrap();
        let assign_q: Vec<usize> = (0..qs.len()).map(|y| (y * 5 + seed) % (n_g * 2) % n_g).collect();
        let qc = PointClusters::from_assignment(&assign_q, n_g).unwrap();
        prop_assert_eq!(&nearest_rows_dual(p.as_ref(), q.as_ref(), &pc, &qc).unwrap(), &brute);
        let pc = PointClusters::from_points(p.as_ref()).unwrap();
        let qc = PointClusters::from_points(q.as_ref()).unwrap().split(q.as_ref(), max_size).unwrap();
        prop_assert_eq!(&nearest_rows_dual(p.as_ref(), q.as_ref(), &pc, &qc).unwrap(), &brute);
    }

    /// Bisection yields a partition of the points into groups of at most `max_size`, each inside
    /// one cluster of the grouping it splits.
    #[test]
    fn split_is_a_finer_partition(
        pts in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 4), 1..150),
        max_size in 1usize..10,
    ) {
        let p = mat(&pts, 4);
        let coarse = PointClusters::from_points(p.as_ref()).unwrap();
        let fine = coarse.split(p.as_ref(), max_size).unwrap();
        prop_assert_eq!(fine.n_points(), pts.len());
        let (cg, fg) = (coarse.groups(), fine.groups());
        let mut covered = vec![0usize; pts.len()];
        for g in &fg {
            prop_assert!(!g.is_empty() && g.len() <= max_size);
            prop_assert!(cg.iter().any(|c| g.iter().all(|x| c.contains(x))));
            for &x in g {
                covered[x] += 1;
            }
        }
        prop_assert!(covered.iter().all(|&c| c == 1));
    }

    /// Row-major inputs with a longer stride (a prefix of each row) give the brute-force answer on
    /// the prefix, with and without query groups.
    #[test]
    fn rows_prefix_is_exact(
        k in 1usize..10,
        extra in 0usize..4,
        pts in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 13), 1..80),
        qs in prop::collection::vec(prop::collection::vec(-3.0f64..3.0, 13), 1..40),
    ) {
        let stride = k + extra;
        let flat = |rows: &[Vec<f64>]| -> Vec<f64> { rows.iter().flat_map(|r| r[..stride].to_vec()).collect() };
        let (pf, qf) = (flat(&pts), flat(&qs));
        let (p, q) = (mat(&pts, k), mat(&qs, k));
        let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
        let pr = Rows::new(&pf, pts.len(), k, stride).unwrap();
        let qr = Rows::new(&qf, qs.len(), k, stride).unwrap();
        let pc = PointClusters::from_points(p.as_ref()).unwrap();
        let qc = PointClusters::from_points(q.as_ref()).unwrap().split(q.as_ref(), 3).unwrap();
        prop_assert_eq!(&nearest_rows_clustered_rows(pr, qr, &pc, None).unwrap(), &brute);
        prop_assert_eq!(&nearest_rows_clustered_rows(pr, qr, &pc, Some(&qc)).unwrap(), &brute);
    }

    /// Small integer coordinates plus a huge common offset: exact ties and heavy cancellation in
    /// the dot-product trick, where only the exactness guard gets the right (smallest) index.
    #[test]
    fn ties_and_cancellation(
        k in 1usize..8,
        offset in prop::sample::select(vec![0.0, 1e3, 1e6]),
        pts in prop::collection::vec(prop::collection::vec(-2i32..3, 8), 1..100),
        qs in prop::collection::vec(prop::collection::vec(-2i32..3, 8), 1..60),
    ) {
        let p = Mat::from_fn(pts.len(), k, |i, j| offset + pts[i][j] as f64 * 0.5);
        let q = Mat::from_fn(qs.len(), k, |i, j| offset + qs[i][j] as f64 * 0.5 + 0.25 * ((i + j) % 2) as f64);
        let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
        prop_assert_eq!(&nearest_rows(p.as_ref(), q.as_ref()).unwrap(), &brute);
        prop_assert_eq!(&nearest_rows_pruned(p.as_ref(), q.as_ref()).unwrap(), &brute);
        let pc = PointClusters::from_points(p.as_ref()).unwrap();
        let qc = PointClusters::from_points(q.as_ref()).unwrap().split(q.as_ref(), 2).unwrap();
        prop_assert_eq!(&nearest_rows_dual(p.as_ref(), q.as_ref(), &pc, &qc).unwrap(), &brute);
    }
}

/// More points and queries than one tile in each direction, with duplicated points.
#[test]
fn several_tiles() {
    let (n, m, k) = (POINT_TILE + 777, QUERY_TILE * 2 + 13, 7);
    let p = Mat::from_fn(n, k, |i, j| (((i % 1500) * 31 + j * 17) % 101) as f64 / 7.0);
    let q = Mat::from_fn(m, k, |i, j| ((i * 13 + j * 29) % 97) as f64 / 6.5);
    let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
    assert_eq!(nearest_rows(p.as_ref(), q.as_ref()).unwrap(), brute);
    assert_eq!(nearest_rows_pruned(p.as_ref(), q.as_ref()).unwrap(), brute);
}

/// A noisy curve in R^40 (low intrinsic dimension, as spectral embeddings): the pruned search
/// equals the brute force, also with noisy queries off the curve.
#[test]
fn pruned_on_a_curve() {
    let (n, k) = (3000, 40);
    let curve = |t: f64, j: usize| ((j + 1) as f64 * t).sin() / (1.0 + j as f64).sqrt();
    let p = Mat::from_fn(n, k, |i, j| {
        curve(i as f64 * 0.002, j) + 1e-3 * (((i * 7 + j * 3) % 11) as f64 - 5.0)
    });
    let q = Mat::from_fn(700, k, |i, j| {
        curve(i as f64 * 0.0087 + 0.3, j) + 0.05 * (((i * 5 + j) % 7) as f64 - 3.0)
    });
    let brute = nearest_rows_brute(p.as_ref(), q.as_ref()).unwrap();
    assert_eq!(nearest_rows_pruned(p.as_ref(), q.as_ref()).unwrap(), brute);
    assert_eq!(nearest_rows(p.as_ref(), q.as_ref()).unwrap(), brute);
    let pc = PointClusters::from_points(p.as_ref()).unwrap();
    let qc = PointClusters::from_points(q.as_ref())
        .unwrap()
        .split(q.as_ref(), 8)
        .unwrap();
    assert_eq!(
        nearest_rows_dual(p.as_ref(), q.as_ref(), &pc, &qc).unwrap(),
        brute
    );
}

#[test]
fn rejects_bad_input() {
    let p = Mat::<f64>::zeros(3, 2);
    assert!(matches!(
        nearest_rows(p.as_ref(), Mat::<f64>::zeros(2, 3).as_ref()),
        Err(FmapError::Dimension(_))
    ));
    assert!(matches!(
        nearest_rows(Mat::<f64>::zeros(0, 2).as_ref(), p.as_ref()),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        nearest_rows_pruned(Mat::<f64>::zeros(0, 2).as_ref(), p.as_ref()),
        Err(FmapError::InvalidArgument(_))
    ));
    let mut bad = Mat::<f64>::zeros(3, 2);
    bad[(1, 1)] = f64::NAN;
    assert!(matches!(
        nearest_rows(bad.as_ref(), p.as_ref()),
        Err(FmapError::InvalidArgument(_))
    ));
    assert_eq!(
        nearest_rows(p.as_ref(), Mat::<f64>::zeros(0, 2).as_ref()).unwrap(),
        Vec::<usize>::new()
    );
    assert_eq!(
        nearest_rows(
            Mat::<f64>::zeros(3, 0).as_ref(),
            Mat::<f64>::zeros(2, 0).as_ref()
        )
        .unwrap(),
        vec![0, 0]
    );
    // Groupings, hints of the wrong size and bad rows.
    let pc = PointClusters::from_points(p.as_ref()).unwrap();
    let q = Mat::<f64>::zeros(4, 2);
    let wrong = PointClusters::from_assignment(&[0, 0, 0], 1).unwrap();
    assert!(matches!(
        nearest_rows_dual(p.as_ref(), q.as_ref(), &pc, &wrong),
        Err(FmapError::Dimension(_))
    ));
    assert!(matches!(
        nearest_rows_dual(p.as_ref(), q.as_ref(), &wrong, &pc),
        Err(FmapError::Dimension(_))
    ));
    assert!(matches!(
        pc.split(q.as_ref(), 2),
        Err(FmapError::Dimension(_))
    ));
    assert!(matches!(
        pc.split(p.as_ref(), 0),
        Err(FmapError::InvalidArgument(_))
    ));
    let data = [0.0, 1.0, 2.0, f64::INFINITY, 4.0, 5.0];
    assert!(matches!(
        Rows::new(&data, 3, 3, 2),
        Err(FmapError::Dimension(_))
    ));
    assert!(matches!(
        Rows::new(&data, 4, 2, 2),
        Err(FmapError::Dimension(_))
    ));
    let ok = Rows::new(&data[..3], 3, 1, 1).unwrap();
    let with_inf = Rows::new(&data, 3, 2, 2).unwrap();
    let two = Rows::new(&data[..2], 1, 2, 2).unwrap();
    let three = PointClusters::from_assignment(&[0, 0, 0], 1).unwrap();
    assert!(matches!(
        nearest_rows_clustered_rows(with_inf, two, &three, None),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        nearest_rows_clustered_rows(ok, two, &three, None),
        Err(FmapError::Dimension(_))
    ));
}
