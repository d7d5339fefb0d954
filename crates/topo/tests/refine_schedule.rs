//! The refinement schedules of sections 7.3 and 7.4 on procedural shapes: the constant column
//! exact, the energy decreasing in every round, `proj` and `topo` drawing the same regions,
//! `iterations = 0` being exactly the projection loop, every option running, determinism for any
//! thread count, and bad input rejected.

mod refine_fixture;

use faer::Mat;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use refine_fixture::{pair, Pair};
use tofu_fmaps::convert::{fmap_12_from_p2p_21, p2p_21_from_fmap_12};
use tofu_fmaps::solve::constant_first_column;
use tofu_topo::continuity::MapEnergy;
use tofu_topo::refine::{
    refine, refine_73, refine_74, round_seed, Carrier, Conversion, DataTerm, Guard, RefineOptions,
    RefinePair, SeedSampling, PAPER_73_REGIONS,
};

fn ctx(p: &Pair, k: usize) -> RefinePair<'_> {
    p.refine_pair(k)
}

/// A noisy start: the map of the identity with uniform noise (not the constant column on purpose).
fn start(p: &Pair, k: usize, noise: f64, seed: u64) -> Mat<f64> {
    let id: Vec<usize> = (0..p.s2.mesh.n_vertices()).collect();
    let mut c = fmap_12_from_p2p_21(&id, &p.s1.basis, &p.s2.basis, k, k).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for j in 0..k {
        for i in 0..k {
            c[(i, j)] += rng.random_range(-noise..noise);
        }
    }
    c
}

fn column_residual(p: &Pair, c: &Mat<f64>) -> f64 {
    let k2 = c.nrows();
    let reference = constant_first_column(&p.s1.basis, &p.s2.basis, k2).unwrap();
    (0..k2)
        .map(|i| (c[(i, 0)] - reference[i]).abs())
        .fold(0.0, f64::max)
}

#[test]
fn constant_column_holds_and_energy_decreases_every_round() {
    let k = 20;
    let p = pair(3, 30);
    let pr = ctx(&p, k);
    let c0 = start(&p, k, 0.1, 1);
    assert!(
        column_residual(&p, &c0) > 1e-3,
        "the start violates the constraint"
    );
    let r74 = refine_74(&pr, c0.as_ref(), 4, 5, &RefineOptions::default()).unwrap();
    let r73 = refine_73(
        &pr,
        c0.as_ref(),
        &PAPER_73_REGIONS,
        &RefineOptions {
            iterations: 20,
            ..RefineOptions::default()
        },
    )
    .unwrap();
    for (name, r) in [("7.4", &r74), ("7.3", &r73)] {
        assert!(column_residual(&p, &r.fmap_12) <= 1e-12, "{name}");
        let mut strict = 0;
        for l in &r.rounds {
            assert!(
                l.energy_after <= l.energy_before,
                "{name} round {}: {} -> {}",
                l.round,
                l.energy_before,
                l.energy_after
            );
            if l.energy_after < l.energy_before {
                strict += 1;
            }
            assert!(l.iterations >= 1 && l.evaluations >= l.iterations);
            assert!((0.0..=1.0).contains(&l.moved_fraction));
            eprintln!(
                "{name} round {} ({} regions): E {:.4e} -> {:.4e} (after projection {:.4e}), \
                 {} iterations, {} evaluations, {:.1}% moved",
                l.round,
                l.n_regions,
                l.energy_before,
                l.energy_after,
                l.energy_after_projection,
                l.iterations,
                l.evaluations,
                100.0 * l.moved_fraction
            );
        }
        assert_eq!(
            strict,
            r.rounds.len(),
            "{name}: a round did not decrease the energy"
        );
    }
    assert_eq!(r73.rounds.len(), 5);
    assert_eq!(
        r73.rounds.iter().map(|l| l.n_regions).collect::<Vec<_>>(),
        PAPER_73_REGIONS.to_vec()
    );
}

#[test]
fn proj_is_topo_without_the_energy() {
    let k = 16;
    let p = pair(3, 20);
    let pr = ctx(&p, k);
    let c0 = start(&p, k, 0.05, 2);
    let topo_opts = RefineOptions {
        seed: 11,
        ..RefineOptions::default()
    };
    let topo = refine_74(&pr, c0.as_ref(), 3, 5, &topo_opts).unwrap();
    let proj = refine_74(&pr, c0.as_ref(), 3, 5, &topo_opts.projection_only()).unwrap();
    for (a, b) in topo.rounds.iter().zip(&proj.rounds) {
        assert_eq!(a.seeds1, b.seeds1, "round {}: different regions", a.round);
        assert_eq!(a.seed, b.seed);
        assert_eq!(a.seed, round_seed(11, a.round));
        assert_eq!(b.iterations, 0);
        assert_eq!(b.evaluations, 0);
        assert_eq!(b.energy_before, b.energy_after);
    }
    // The first round's energy is evaluated at the same map with the same regions.
    assert_eq!(topo.rounds[0].energy_before, proj.rounds[0].energy_before);
    // iterations = 0 is exactly the projection loop C -> p2p -> C (with the constant column).
    let mut c = c0.clone();
    let col = pr.constant_column().to_vec();
    for (i, v) in col.iter().enumerate() {
        c[(i, 0)] = *v;
    }
    let mut p2p = Vec::new();
    for _ in 0..3 {
        p2p = pr.p2p_21(c.as_ref(), Conversion::Nearest).unwrap();
        c = pr.fmap_12(&p2p).unwrap();
    }
    assert_eq!(proj.p2p_21, p2p);
    assert_eq!(proj.fmap_12, c);
    // ... and the fmaps crate's conversions agree with the pair's.
    let ours = pr.p2p_21(c.as_ref(), Conversion::Nearest).unwrap();
    assert_eq!(
        ours,
        p2p_21_from_fmap_12(c.as_ref(), &p.s1.basis, &p.s2.basis).unwrap()
    );
    // Different seeds draw different regions.
    let other = refine_74(&pr, c0.as_ref(), 1, 5, &RefineOptions::default()).unwrap();
    assert_ne!(other.rounds[0].seeds1, topo.rounds[0].seeds1);
}

#[test]
fn every_option_runs_and_keeps_the_constraint() {
    let k = 14;
    let p = pair(2, 20);
    let pr = ctx(&p, k);
    let c0 = start(&p, k, 0.05, 3);
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let d1 = Mat::from_fn(p.s1.basis.n(), 6, |_, _| rng.random_range(-1.0..1.0));
    let data = DataTerm::from_descriptors(
        0.5,
        &p.s1.basis,
        d1.as_ref(),
        k,
        &p.s2.basis,
        d1.as_ref(),
        k,
    )
    .unwrap();
    let variants = [
        RefineOptions {
            carrier: Carrier::Target,
            ..RefineOptions::default()
        },
        RefineOptions {
            carrier: Carrier::Both,
            energy: MapEnergy::Cont,
            ..RefineOptions::default()
        },
        RefineOptions {
            energy: MapEnergy::ContW2,
            sampling: SeedSampling::Farthest,
            conversion: Conversion::Adjoint,
            ..RefineOptions::default()
        },
        RefineOptions {
            data: Some(data),
            iterations: 30,
            ..RefineOptions::default()
        },
        RefineOptions {
            continuity_weight: 0.5,
            proximity: 0.3,
            laplacian: 2.0,
            laplacian_mask: tofu_fmaps::solve::LaplacianMask::Squared,
            carrier: Carrier::Both,
            ..RefineOptions::default()
        },
    ];
    for (v, opts) in variants.iter().enumerate() {
        let r = refine(&pr, c0.as_ref(), &[4, 6], opts).unwrap();
        assert!(column_residual(&p, &r.fmap_12) <= 1e-12, "variant {v}");
        for l in &r.rounds {
            assert!(l.energy_after <= l.energy_before, "variant {v}");
            match opts.carrier {
                Carrier::Source => assert!(l.seeds1.len() == l.n_regions && l.seeds2.is_empty()),
                Carrier::Target => assert!(l.seeds2.len() == l.n_regions && l.seeds1.is_empty()),
                Carrier::Both => {
                    assert!(l.seeds1.len() == l.n_regions && l.seeds2.len() == l.n_regions)
                }
            }
        }
    }
    // An empty schedule returns the start with the constant column and its point map.
    let r = refine(&pr, c0.as_ref(), &[], &RefineOptions::default()).unwrap();
    assert!(r.rounds.is_empty());
    assert_eq!(r.p2p_21, r.initial_p2p_21);
    assert!(column_residual(&p, &r.fmap_12) <= 1e-12);
}

#[test]
fn same_seed_same_result_for_any_thread_count() {
    let k = 16;
    let p = pair(3, 20);
    let pr = ctx(&p, k);
    let c0 = start(&p, k, 0.08, 5);
    let opts = RefineOptions {
        carrier: Carrier::Both,
        seed: 3,
        ..RefineOptions::default()
    };
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| refine_74(&pr, c0.as_ref(), 2, 5, &opts).unwrap())
    };
    let a = run(1);
    for threads in [2, 3] {
        let b = run(threads);
        assert_eq!(a.p2p_21, b.p2p_21);
        assert_eq!(a.fmap_12, b.fmap_12);
        for (x, y) in a.rounds.iter().zip(&b.rounds) {
            assert_eq!(x.energy_after.to_bits(), y.energy_after.to_bits());
            assert_eq!(x.seeds1, y.seeds1);
            assert_eq!(x.seeds2, y.seeds2);
        }
    }
}

#[test]
fn bad_input_is_an_error() {
    let k = 10;
    let p = pair(2, 12);
    let pr = ctx(&p, k);
    let opts = RefineOptions::default();
    assert!(refine(&pr, Mat::<f64>::zeros(k, k + 1).as_ref(), &[3], &opts).is_err());
    let c = start(&p, k, 0.01, 0);
    assert!(refine(&pr, c.as_ref(), &[0], &opts).is_err());
    assert!(refine(&pr, c.as_ref(), &[p.s1.mesh.n_vertices() + 1], &opts).is_err());
    let mut nan = c.clone();
    nan[(1, 1)] = f64::NAN;
    assert!(refine(&pr, nan.as_ref(), &[3], &opts).is_err());
    let bad_data = RefineOptions {
        data: Some(DataTerm {
            weight: 1.0,
            a: Mat::zeros(k + 1, 2),
            b: Mat::zeros(k, 2),
        }),
        ..RefineOptions::default()
    };
    assert!(refine(&pr, c.as_ref(), &[3], &bad_data).is_err());
    assert!(RefinePair::new(
        &p.s1.basis,
        &p.s1.graph,
        &p.s2.geo,
        &p.s2.basis,
        &p.s2.graph,
        &p.s2.geo,
        13,
        k
    )
    .is_err());
}

#[test]
fn regularisers_alone_reach_their_closed_form_minimum() {
    // With the continuity energy off, E(C) = w_p ||C - C0||^2 + w_l sum M_ij C_ij^2 over the free
    // columns is separable: C_ij = w_p C0_ij / (w_p + w_l M_ij), minimum
    // sum w_p w_l M_ij C0_ij^2 / (w_p + w_l M_ij) (+ the fixed first column's terms). L-BFGS must
    // reach it, which checks both gradients and the plumbing of the free columns.
    let k = 12;
    let p = pair(2, 16);
    let pr = ctx(&p, k);
    let mut c0 = start(&p, k, 0.2, 8);
    for (i, v) in pr.constant_column().iter().enumerate() {
        c0[(i, 0)] = *v;
    }
    let (wp, wl) = (0.7, 3.0);
    let mask = tofu_fmaps::solve::laplacian_mask(
        &p.s1.basis.eigenvalues[..k],
        &p.s2.basis.eigenvalues[..k],
        tofu_fmaps::solve::LaplacianMask::Resolvent { gamma: 0.5 },
    )
    .unwrap();
    let mut expected = 0.0;
    for j in 0..k {
        for i in 0..k {
            let (m, c) = (mask[(i, j)], c0[(i, j)]);
            expected += if j == 0 {
                wl * m * c * c
            } else {
                wp * wl * m * c * c / (wp + wl * m)
            };
        }
    }
    let opts = RefineOptions {
        continuity_weight: 0.0,
        proximity: wp,
        laplacian: wl,
        iterations: 500,
        ..RefineOptions::default()
    };
    let r = refine(&pr, c0.as_ref(), &[3], &opts).unwrap();
    let l = &r.rounds[0];
    assert!(
        (l.energy_after - expected).abs() <= 1e-9 * expected,
        "L-BFGS reached {} but the minimum is {expected}",
        l.energy_after
    );
    assert!(l.energy_before > l.energy_after);
    assert!(column_residual(&p, &r.fmap_12) <= 1e-12);
    let bad = RefineOptions {
        proximity: -1.0,
        ..RefineOptions::default()
    };
    assert!(refine(&pr, c0.as_ref(), &[3], &bad).is_err());
}

#[test]
fn guard_falls_back_to_the_projection_or_stays_out_of_the_way() {
    let k = 14;
    let p = pair(3, 20);
    let pr = ctx(&p, k);
    let c0 = start(&p, k, 0.08, 6);
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let d1 = Mat::from_fn(p.s1.basis.n(), 5, |_, _| rng.random_range(-1.0..1.0));
    let descriptors = DataTerm::from_descriptors(
        1.0,
        &p.s1.basis,
        d1.as_ref(),
        k,
        &p.s2.basis,
        d1.as_ref(),
        k,
    )
    .unwrap();
    let plain = refine_74(&pr, c0.as_ref(), 3, 5, &RefineOptions::default()).unwrap();
    // An infinite tolerance never falls back: the result is the unguarded one.
    let lax = RefineOptions {
        guard: Some(Guard {
            descriptors: descriptors.clone(),
            tolerance: f64::INFINITY,
        }),
        ..RefineOptions::default()
    };
    let r = refine_74(&pr, c0.as_ref(), 3, 5, &lax).unwrap();
    assert!(r.rounds.iter().all(|l| !l.fell_back));
    assert_eq!(r.p2p_21, plain.p2p_21);
    // A strict guard: every round's result has a residual no larger than the projection of its
    // starting map, and a round that fell back ends exactly at that projection.
    let strict = RefineOptions {
        guard: Some(Guard {
            descriptors: descriptors.clone(),
            tolerance: 0.0,
        }),
        ..RefineOptions::default()
    };
    let mut c = c0.clone();
    for (i, v) in pr.constant_column().iter().enumerate() {
        c[(i, 0)] = *v;
    }
    let proj_p2p = pr.p2p_21(c.as_ref(), Conversion::Nearest).unwrap();
    let proj_c = pr.fmap_12(&proj_p2p).unwrap();
    let res = |m: &Mat<f64>| descriptors.evaluate(m.as_ref(), None).unwrap();
    let mut fell_back = 0;
    for seed in 0..6 {
        let one = refine(
            &pr,
            c.as_ref(),
            &[5],
            &RefineOptions {
                seed,
                ..strict.clone()
            },
        )
        .unwrap();
        assert!(
            res(&one.fmap_12) <= res(&proj_c) * (1.0 + 1e-12),
            "seed {seed}"
        );
        if one.rounds[0].fell_back {
            fell_back += 1;
            assert_eq!(one.p2p_21, proj_p2p);
            assert_eq!(one.fmap_12, proj_c);
        }
    }
    eprintln!("strict guard: fell back in {fell_back} of 6 rounds");
    let bad = RefineOptions {
        guard: Some(Guard {
            descriptors,
            tolerance: -1.0,
        }),
        ..RefineOptions::default()
    };
    assert!(refine(&pr, c0.as_ref(), &[3], &bad).is_err());
}
