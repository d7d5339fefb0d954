//! ICP and ZoomOut: equal to naive loops over the public conversions, and improving a perturbed
//! map on a shuffled bumpy sphere with known correspondence.

#[path = "convert_support/mod.rs"]
mod convert_support;

use convert_support::*;
use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_fmaps::convert::{fmap_12_from_p2p_21, p2p_21_from_fmap_12};
use tofu_fmaps::icp::{icp_refine, nearest_orthonormal, IcpOptions};
use tofu_fmaps::zoomout::{zoomout_refine, ZoomOutOptions};
use tofu_fmaps::FmapError;

fn noisy(c: &Mat<f64>, amplitude: f64, seed: u64) -> Mat<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Mat::from_fn(c.nrows(), c.ncols(), |i, j| {
        c[(i, j)] + amplitude * (rng.random::<f64>() - 0.5)
    })
}

#[test]
fn zoomout_equals_naive_loop() {
    let b1 = synthetic_basis(120, 16, 1);
    let b2 = synthetic_basis(110, 16, 2);
    let c0 = noisy(&Mat::zeros(4, 5), 2.0, 3);
    let opts = ZoomOutOptions {
        n_iter: 5,
        step1: 1,
        step2: 2,
    };
    let out = zoomout_refine(c0.as_ref(), &b1, &b2, &opts).unwrap();
    let mut c = c0.clone();
    for _ in 0..5 {
        let p2p = p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap();
        c = fmap_12_from_p2p_21(&p2p, &b1, &b2, c.ncols() + 1, c.nrows() + 2).unwrap();
    }
    assert_eq!((out.fmap_12.nrows(), out.fmap_12.ncols()), (14, 10));
    assert_eq!(out.fmap_12, c);
    assert_eq!(
        out.p2p_21,
        p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap()
    );
}

#[test]
fn icp_equals_naive_loop() {
    let b1 = synthetic_basis(100, 8, 4);
    let b2 = synthetic_basis(90, 8, 5);
    let c0 = noisy(&Mat::identity(6, 6), 1.0, 6);
    let out = icp_refine(c0.as_ref(), &b1, &b2, &IcpOptions { max_iter: 4 }).unwrap();
    let mut c = c0.clone();
    let mut p2p = p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap();
    for _ in 0..out.iterations {
        c = nearest_orthonormal(fmap_12_from_p2p_21(&p2p, &b1, &b2, 6, 6).unwrap().as_ref())
            .unwrap();
        p2p = p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap();
    }
    assert_eq!(out.fmap_12, c);
    assert_eq!(out.p2p_21, p2p);
    // The result is orthogonal.
    let ctc = c.transpose() * &c;
    let eye = Mat::<f64>::identity(6, 6);
    assert!((0..6).all(|i| (0..6).all(|j| (ctc[(i, j)] - eye[(i, j)]).abs() < 1e-10)));
}

#[test]
fn nearest_orthonormal_of_rectangular() {
    let c = noisy(&Mat::zeros(3, 5), 2.0, 9);
    let q = nearest_orthonormal(c.as_ref()).unwrap();
    let qqt = &q * q.transpose();
    let eye = Mat::<f64>::identity(3, 3);
    assert!((0..3).all(|i| (0..3).all(|j| (qqt[(i, j)] - eye[(i, j)]).abs() < 1e-12)));
}

/// ZoomOut from a noisy 8 x 8 map to 30 x 30 improves the map a lot on a shuffled bumpy sphere.
#[test]
fn zoomout_improves_a_perturbed_map() {
    let pair = shuffled_pair(30);
    let c_true = fmap_12_from_p2p_21(&pair.truth_21, &pair.basis1, &pair.basis2, 8, 8).unwrap();
    let c0 = noisy(&c_true, 0.4, 1);
    let before = p2p_21_from_fmap_12(c0.as_ref(), &pair.basis1, &pair.basis2).unwrap();
    let out = zoomout_refine(
        c0.as_ref(),
        &pair.basis1,
        &pair.basis2,
        &ZoomOutOptions::from_to(8, 30),
    )
    .unwrap();
    let (e0, e1) = (
        mean_error(&before, &pair.truth_21, &pair.positions1),
        mean_error(&out.p2p_21, &pair.truth_21, &pair.positions1),
    );
    let (a0, a1) = (
        agreement(&before, &pair.truth_21),
        agreement(&out.p2p_21, &pair.truth_21),
    );
    assert!(
        e1 < 0.5 * e0 && a1 > a0 && a1 >= 0.9,
        "error {e0} -> {e1}, correct {a0} -> {a1}"
    );
}

/// ICP at fixed size improves a noisy 15 x 15 map.
#[test]
fn icp_improves_a_perturbed_map() {
    let pair = shuffled_pair(15);
    let c_true = fmap_12_from_p2p_21(&pair.truth_21, &pair.basis1, &pair.basis2, 15, 15).unwrap();
    let c0 = noisy(&c_true, 0.3, 2);
    let before = p2p_21_from_fmap_12(c0.as_ref(), &pair.basis1, &pair.basis2).unwrap();
    let out = icp_refine(
        c0.as_ref(),
        &pair.basis1,
        &pair.basis2,
        &IcpOptions { max_iter: 20 },
    )
    .unwrap();
    let (e0, e1) = (
        mean_error(&before, &pair.truth_21, &pair.positions1),
        mean_error(&out.p2p_21, &pair.truth_21, &pair.positions1),
    );
    let (a0, a1) = (
        agreement(&before, &pair.truth_21),
        agreement(&out.p2p_21, &pair.truth_21),
    );
    assert!(
        e1 < e0 && a1 > a0,
        "error {e0} -> {e1}, correct {a0} -> {a1}"
    );
}

#[test]
fn rejects_bad_input() {
    let b1 = synthetic_basis(30, 6, 1);
    let b2 = synthetic_basis(30, 6, 2);
    let c = Mat::<f64>::identity(4, 4);
    assert!(matches!(
        zoomout_refine(
            c.as_ref(),
            &b1,
            &b2,
            &ZoomOutOptions {
                n_iter: 3,
                step1: 1,
                step2: 1
            }
        ),
        Err(FmapError::Dimension(_))
    ));
    assert!(matches!(
        icp_refine(
            Mat::<f64>::identity(7, 7).as_ref(),
            &b1,
            &b2,
            &IcpOptions::default()
        ),
        Err(FmapError::Dimension(_))
    ));
    let mut nan = c.clone();
    nan[(0, 0)] = f64::NAN;
    assert!(zoomout_refine(nan.as_ref(), &b1, &b2, &ZoomOutOptions::from_to(4, 5)).is_err());
}

/// Above `PRUNE_MIN_POINTS` vertices ZoomOut reuses one grouping of each shape for every search
/// (the dual search on row-major embeddings); it must still equal the naive loop over the public
/// conversions (each grouping its own points).
#[test]
fn zoomout_with_shared_clusters_equals_naive_loop() {
    let b1 = synthetic_basis(2600, 14, 21);
    let b2 = synthetic_basis(2500, 14, 22);
    assert!(b1.n() >= tofu_fmaps::convert::PRUNE_MIN_POINTS);
    let c_true = fmap_12_from_p2p_21(&(0..2500).collect::<Vec<_>>(), &b1, &b2, 6, 6).unwrap();
    let c0 = noisy(&c_true, 0.2, 23);
    let out = zoomout_refine(c0.as_ref(), &b1, &b2, &ZoomOutOptions::from_to(6, 12)).unwrap();
    let mut c = c0.clone();
    for _ in 0..6 {
        let p2p = p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap();
        c = fmap_12_from_p2p_21(&p2p, &b1, &b2, c.ncols() + 1, c.nrows() + 1).unwrap();
    }
    assert_eq!(out.fmap_12, c);
    assert_eq!(
        out.p2p_21,
        p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap()
    );
}
