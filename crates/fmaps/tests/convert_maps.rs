//! Conversions between point maps and functional maps, on synthetic bases (exact linear algebra)
//! and on a shuffled bumpy sphere with a ground-truth correspondence.

mod convert_support;

use convert_support::*;
use faer::Mat;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_fmaps::convert::*;
use tofu_fmaps::nearest::nearest_rows_brute;
use tofu_fmaps::FmapError;

fn max_abs_diff(a: &Mat<f64>, b: &Mat<f64>) -> f64 {
    assert_eq!((a.nrows(), a.ncols()), (b.nrows(), b.ncols()));
    let mut m = 0.0f64;
    for j in 0..a.ncols() {
        for i in 0..a.nrows() {
            m = m.max((a[(i, j)] - b[(i, j)]).abs());
        }
    }
    m
}

#[test]
fn synthetic_basis_is_mass_orthonormal() {
    let b = synthetic_basis(80, 12, 1);
    let g = Mat::from_fn(12, 12, |i, j| {
        (0..80)
            .map(|x| b.vectors[(x, i)] * b.mass[x] * b.vectors[(x, j)])
            .sum::<f64>()
    });
    assert!(max_abs_diff(&g, &Mat::identity(12, 12)) < 1e-12);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// `fmap_12_from_p2p_21` equals the dense product `Phi2^T A2 Pi_21 Phi1` for any map.
    #[test]
    fn fmap_from_p2p_equals_dense_product(n1 in 5usize..40, n2 in 5usize..40, k1 in 1usize..5, k2 in 1usize..5, seed in 0u64..1000) {
        let b1 = synthetic_basis(n1, 5, seed);
        let b2 = synthetic_basis(n2, 5, seed + 1);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let p2p: Vec<usize> = (0..n2).map(|_| rng.random_range(0..n1)).collect();
        let c = fmap_12_from_p2p_21(&p2p, &b1, &b2, k1, k2).unwrap();
        let pi = Mat::from_fn(n2, n1, |y, x| if p2p[y] == x { 1.0 } else { 0.0 });
        let a2 = Mat::from_fn(n2, n2, |i, j| if i == j { b2.mass[i] } else { 0.0 });
        let reference = b2.vectors.subcols(0, k2).transpose() * &a2 * &pi * b1.vectors.subcols(0, k1);
        prop_assert!(max_abs_diff(&c, &reference) < 1e-12);
    }

    /// `p2p_21_from_fmap_12` is the brute-force nearest neighbour of `Phi2` rows among `Phi1 C^T`
    /// rows; the adjoint compares `Phi2 C` rows with `Phi1` rows.
    #[test]
    fn p2p_from_fmap_equals_brute_force(n1 in 6usize..60, n2 in 6usize..60, k1 in 1usize..6, k2 in 1usize..6, seed in 0u64..1000) {
        let b1 = synthetic_basis(n1, 6, seed);
        let b2 = synthetic_basis(n2, 6, seed + 7);
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let c = Mat::from_fn(k2, k1, |_, _| rng.random::<f64>() - 0.5);
        let emb1 = b1.vectors.subcols(0, k1) * c.transpose();
        prop_assert_eq!(p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap(),
                        nearest_rows_brute(emb1.as_ref(), b2.vectors.subcols(0, k2)).unwrap());
        let emb2 = b2.vectors.subcols(0, k2) * &c;
        prop_assert_eq!(p2p_21_from_fmap_12_adjoint(c.as_ref(), &b1, &b2).unwrap(),
                        nearest_rows_brute(b1.vectors.subcols(0, k1), emb2.as_ref()).unwrap());
    }
}

/// On a shuffled copy with flipped signs, the fmap of the true p2p is the diagonal of signs, and
/// both conversions back give the true p2p.
#[test]
fn synthetic_permutation_round_trip() {
    let (n, k) = (300, 15);
    let b1 = synthetic_basis(n, k, 3);
    let perm = random_permutation(n, 4);
    let signs = random_signs(k, 5);
    let b2 = permuted_basis(&b1, &perm, &signs);
    let c = fmap_12_from_p2p_21(&perm, &b1, &b2, k, k).unwrap();
    let s = Mat::from_fn(k, k, |i, j| if i == j { signs[i] } else { 0.0 });
    assert!(max_abs_diff(&c, &s) < 1e-12);
    assert_eq!(p2p_21_from_fmap_12(c.as_ref(), &b1, &b2).unwrap(), perm);
    assert_eq!(
        p2p_21_from_fmap_12_adjoint(c.as_ref(), &b1, &b2).unwrap(),
        perm
    );
    let inv = invert_permutation_p2p(&perm).unwrap();
    assert_eq!(
        compose_p2p(&perm, &inv, n).unwrap(),
        (0..n).collect::<Vec<_>>()
    );
    let f1: Vec<f64> = (0..n).map(|x| x as f64).collect();
    let f2 = pull_back_p2p_21(&perm, &f1).unwrap();
    assert!(f2.iter().zip(&perm).all(|(&v, &x)| v == x as f64));
}

/// Real Laplace-Beltrami bases of a bumpy sphere and its shuffled copy (computed independently, so
/// eigenvectors differ by signs and rotations inside near-degenerate eigenspaces): fmap from the true
/// p2p, then p2p back recovers the truth on >= 99% of vertices.
#[test]
fn mesh_round_trip_recovers_truth() {
    let pair = shuffled_pair(30);
    for k in [10, 20, 30] {
        let c = fmap_12_from_p2p_21(&pair.truth_21, &pair.basis1, &pair.basis2, k, k).unwrap();
        let p2p = p2p_21_from_fmap_12(c.as_ref(), &pair.basis1, &pair.basis2).unwrap();
        let ok = agreement(&p2p, &pair.truth_21);
        assert!(ok >= 0.99, "k = {k}: {ok}");
        // C is orthogonal (the map is an isometry of the discrete L2 inner products).
        let ctc = c.transpose() * &c;
        assert!(max_abs_diff(&ctc, &Mat::identity(k, k)) < 1e-8);
    }
}

#[test]
fn rejects_bad_input() {
    let b1 = synthetic_basis(10, 4, 1);
    let b2 = synthetic_basis(12, 4, 2);
    let p2p = vec![0usize; 12];
    assert!(matches!(
        fmap_12_from_p2p_21(&p2p[..11], &b1, &b2, 4, 4),
        Err(FmapError::Dimension(_))
    ));
    let mut bad = p2p.clone();
    bad[3] = 10;
    assert!(matches!(
        fmap_12_from_p2p_21(&bad, &b1, &b2, 4, 4),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        fmap_12_from_p2p_21(&p2p, &b1, &b2, 5, 4),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        fmap_12_from_p2p_21(&p2p, &b1, &b2, 0, 4),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        p2p_21_from_fmap_12(Mat::<f64>::zeros(5, 4).as_ref(), &b1, &b2),
        Err(FmapError::Dimension(_))
    ));
    let mut c = Mat::<f64>::identity(3, 3);
    c[(0, 1)] = f64::INFINITY;
    assert!(matches!(
        p2p_21_from_fmap_12(c.as_ref(), &b1, &b2),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(invert_permutation_p2p(&[0, 0, 1]).is_err());
    assert!(compose_p2p(&[0, 1], &[2], 2).is_err());
    assert!(pull_back_p2p_21(&[3], &[1.0]).is_err());
}
