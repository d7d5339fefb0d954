//! The Nogneng-Ovsjanikov solve: normal equations against a direct dense least-squares solution,
//! and recovery of a known correspondence from exact descriptors.

#[path = "convert_support/mod.rs"]
mod convert_support;

use convert_support::*;
use faer::linalg::solvers::SolveLstsq;
use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_fmaps::convert::p2p_21_from_fmap_12;
use tofu_fmaps::solve::*;
use tofu_fmaps::FmapError;

#[test]
fn normal_equations_match_dense_least_squares() {
    for (seed, mask, normalize) in [
        (1u64, LaplacianMask::Squared, true),
        (2, LaplacianMask::Resolvent { gamma: 0.5 }, true),
        (3, LaplacianMask::Squared, false),
    ] {
        let b1 = synthetic_basis(40, 6, seed);
        let b2 = synthetic_basis(45, 6, seed + 10);
        let desc = Descriptors {
            d1: random_descriptors(40, 3, seed),
            d2: random_descriptors(45, 3, seed + 1),
        };
        let opts = SolveOptions {
            k1: 5,
            k2: 4,
            w_desc: 1.0,
            w_lap: 0.5,
            w_comm: 0.7,
            mask,
            normalize,
            fix_constant: false,
            w_orient: 0.0,
        };
        let p = FmapProblem::new(&b1, &b2, &desc, &opts).unwrap();
        let c = p.solve().unwrap();
        let (jm, t) = design(&p);
        let v = jm.qr().solve_lstsq(&t);
        let mut err = 0.0f64;
        for j in 0..5 {
            for i in 0..4 {
                err = err.max((c[(i, j)] - v[(i + 4 * j, 0)]).abs());
            }
        }
        assert!(err < 1e-9, "seed {seed}: {err}");
        // The energy is the squared residual of the stacked system, and C is its minimiser.
        let vc = Mat::from_fn(20, 1, |r, _| c[(r % 4, r / 4)]);
        let res = &(&jm * &vc) - &t;
        let e = p.energy(c.as_ref()).unwrap();
        let e_ref: f64 = (0..res.nrows()).map(|r| res[(r, 0)].powi(2)).sum();
        assert!((e - e_ref).abs() <= 1e-10 * e_ref.max(1.0));
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        for _ in 0..5 {
            let dc = Mat::from_fn(4, 5, |_, _| 1e-3 * (rng.random::<f64>() - 0.5));
            assert!(p.energy((&c + &dc).as_ref()).unwrap() >= e);
        }
    }
}

/// Shape 2 is shape 1 with shuffled vertices; with exact (heat-kernel) descriptors the solve
/// recovers the ground-truth map, and its p2p equals the shuffle on almost every vertex.
#[test]
fn exact_descriptors_recover_the_shuffle() {
    let pair = shuffled_pair(30);
    let desc = Descriptors {
        d1: hks(&pair.basis1, 40),
        d2: hks(&pair.basis2, 40),
    };
    for opts in [
        SolveOptions {
            k1: 20,
            k2: 20,
            ..SolveOptions::default()
        },
        SolveOptions {
            k1: 20,
            k2: 20,
            w_desc: 1.0,
            w_lap: 1e-3,
            w_comm: 0.0,
            mask: LaplacianMask::Squared,
            normalize: false,
            fix_constant: false,
            w_orient: 0.0,
        },
    ] {
        let c = fmap_12_from_descriptors(&pair.basis1, &pair.basis2, &desc, &opts).unwrap();
        let p2p = p2p_21_from_fmap_12(c.as_ref(), &pair.basis1, &pair.basis2).unwrap();
        let ok = agreement(&p2p, &pair.truth_21);
        assert!(ok >= 0.98, "{opts:?}: {ok}");
    }
}

#[test]
fn rejects_bad_input() {
    let b1 = synthetic_basis(20, 4, 1);
    let b2 = synthetic_basis(20, 4, 2);
    let desc = Descriptors {
        d1: random_descriptors(20, 2, 1),
        d2: random_descriptors(20, 2, 2),
    };
    let base = SolveOptions {
        k1: 4,
        k2: 4,
        ..SolveOptions::default()
    };
    let bad = |o: SolveOptions| FmapProblem::new(&b1, &b2, &desc, &o).map(|_| ());
    assert!(matches!(
        bad(SolveOptions { k1: 5, ..base }),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        bad(SolveOptions {
            w_lap: -1.0,
            ..base
        }),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        bad(SolveOptions {
            w_desc: 0.0,
            w_lap: 0.0,
            w_comm: 0.0,
            ..base
        }),
        Err(FmapError::InvalidArgument(_))
    ));
    assert!(matches!(
        bad(SolveOptions {
            mask: LaplacianMask::Resolvent { gamma: 2.0 },
            ..base
        }),
        Err(FmapError::InvalidArgument(_))
    ));
    let short = Descriptors {
        d1: random_descriptors(19, 2, 1),
        d2: random_descriptors(20, 2, 2),
    };
    assert!(matches!(
        FmapProblem::new(&b1, &b2, &short, &base),
        Err(FmapError::Dimension(_))
    ));
    let mut nan = desc.clone();
    nan.d2[(3, 1)] = f64::NAN;
    assert!(matches!(
        FmapProblem::new(&b1, &b2, &nan, &base),
        Err(FmapError::InvalidArgument(_))
    ));
    // Only a Laplacian term with identical spectra: singular normal equations.
    let lap_only = SolveOptions {
        w_desc: 0.0,
        w_comm: 0.0,
        w_lap: 1.0,
        mask: LaplacianMask::Squared,
        ..base
    };
    let b1c = b1.clone();
    assert!(matches!(
        fmap_12_from_descriptors(&b1, &b1c, &desc, &lap_only),
        Err(FmapError::Numerical(_))
    ));
    let p = FmapProblem::new(&b1, &b2, &desc, &base).unwrap();
    assert!(matches!(
        p.energy(Mat::<f64>::zeros(3, 4).as_ref()),
        Err(FmapError::Dimension(_))
    ));
}

/// Only the ratios of the weights matter, at any size: weights whose sum overflows give the map of
/// the same weights scaled down (issue 15: `tofu match` with every weight 1e308 failed with "not
/// positive definite ... raise w_desc", the effective weights all 0 from x / inf).
#[test]
fn huge_weights_give_the_map_of_their_ratios() {
    let b1 = synthetic_basis(40, 6, 7);
    let b2 = synthetic_basis(45, 6, 17);
    let desc = Descriptors {
        d1: random_descriptors(40, 3, 7),
        d2: random_descriptors(45, 3, 8),
    };
    let opts = |scale: f64| SolveOptions {
        k1: 5,
        k2: 4,
        w_desc: scale,
        w_lap: 0.5 * scale,
        w_comm: 0.7 * scale,
        mask: LaplacianMask::Squared,
        normalize: true,
        fix_constant: false,
        w_orient: 0.0,
    };
    let solve = |scale: f64| {
        FmapProblem::new(&b1, &b2, &desc, &opts(scale))
            .unwrap()
            .solve()
            .unwrap()
    };
    let (c, huge) = (solve(1.0), solve(1e308));
    for j in 0..5 {
        for i in 0..4 {
            assert!(
                (c[(i, j)] - huge[(i, j)]).abs() <= 1e-12 * c[(i, j)].abs().max(1.0),
                "({i}, {j}): {} against {}",
                huge[(i, j)],
                c[(i, j)]
            );
        }
    }
}
