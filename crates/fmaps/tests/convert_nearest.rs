//! The blocked nearest-neighbour search against the brute force.

use faer::Mat;
use proptest::prelude::*;
use tofu_fmaps::nearest::{
    nearest_rows, nearest_rows_brute, nearest_rows_clustered, nearest_rows_pruned, PointClusters,
    POINT_TILE, QUERY_TILE,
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
}
