//! The test family of discontinuous maps (ground truth with mirrored or shuffled patches) and the
//! refinement on it: the perturbation does what it says, deterministically, and the 7.4
//! refinement lowers the mean geodesic error of a map with mirrored patches; `topo` is compared with
//! `proj` from the same start and regions.

mod refine_fixture;

use refine_fixture::{deformed_pair, pair, Pair};
use tofu_fmaps::eval::{geodesic_errors, mean};
use tofu_topo::patches::{perturbed_p2p_21, PatchKind, PatchOptions, PatchShape};
use tofu_topo::refine::{refine_74, Carrier, RefineOptions};

fn identity(n: usize) -> Vec<usize> {
    (0..n).collect()
}

#[test]
fn mirror_map_is_an_involution_of_the_fixture() {
    let p = pair(3, 10);
    let n = p.sym1.len();
    assert!((0..n).all(|v| p.sym1[p.sym1[v]] == v));
    let moved = (0..n).filter(|&v| p.sym1[v] != v).count();
    assert!(moved > n / 2, "the mirror fixes most vertices?");
    let v = p.s1.mesh.vertices();
    for x in 0..n {
        let (a, b) = (v[x], v[p.sym1[x]]);
        assert!(
            (a[0] + b[0]).abs() < 1e-9 && (a[1] - b[1]).abs() < 1e-9 && (a[2] - b[2]).abs() < 1e-9
        );
    }
}

#[test]
fn patches_are_what_they_say_and_deterministic() {
    let p = pair(3, 10);
    let n = p.s2.mesh.n_vertices();
    let gt = identity(n);
    for shape in [
        PatchShape::Voronoi { cells: 12 },
        PatchShape::Ball { radius: 0.35 },
    ] {
        for kind in [PatchKind::Mirrored, PatchKind::Shuffled] {
            let opts = PatchOptions {
                patches: 3,
                kind,
                shape,
                seed: 4,
            };
            let m = perturbed_p2p_21(&gt, &p.sym1, &p.s2.geo, &opts).unwrap();
            let again = perturbed_p2p_21(&gt, &p.sym1, &p.s2.geo, &opts).unwrap();
            assert_eq!(m.p2p_21, again.p2p_21);
            assert_eq!(m.centres.len(), 3);
            let other =
                perturbed_p2p_21(&gt, &p.sym1, &p.s2.geo, &PatchOptions { seed: 5, ..opts })
                    .unwrap();
            assert_ne!(m.p2p_21, other.p2p_21);
            let in_patches = m.patch.iter().filter(|x| x.is_some()).count();
            assert!(in_patches > 0 && in_patches < n);
            for (y, (&patch, &image)) in m.patch.iter().zip(&m.p2p_21).enumerate() {
                match (patch, kind) {
                    (None, _) => assert_eq!(image, gt[y]),
                    (Some(_), PatchKind::Mirrored) => assert_eq!(image, p.sym1[gt[y]]),
                    (Some(_), PatchKind::Shuffled) => {
                        // Voronoi partners are other cells, disjoint from the patch: the vertex is
                        // sent to the ground truth of a vertex elsewhere.
                        if matches!(shape, PatchShape::Voronoi { .. }) {
                            assert_ne!(image, gt[y]);
                        }
                    }
                }
            }
            if let PatchShape::Ball { radius } = shape {
                for (i, &c) in m.centres.iter().enumerate() {
                    let d = p.s2.geo.distance_from(c).unwrap();
                    // Later balls overwrite earlier ones; a vertex of patch i is in ball i.
                    assert!(m
                        .patch
                        .iter()
                        .zip(&d)
                        .all(|(pt, &dy)| *pt != Some(i) || dy < radius));
                }
                assert_eq!(
                    m.patch[*m.centres.last().unwrap()],
                    Some(m.centres.len() - 1)
                );
            }
            assert!(m.changed_fraction(&gt) > 0.0);
        }
    }
    // Bad input is an error.
    let opts = PatchOptions {
        patches: 3,
        kind: PatchKind::Shuffled,
        shape: PatchShape::Voronoi { cells: 3 },
        seed: 0,
    };
    assert!(perturbed_p2p_21(&gt, &p.sym1, &p.s2.geo, &opts).is_err());
    assert!(perturbed_p2p_21(
        &gt[1..],
        &p.sym1,
        &p.s2.geo,
        &PatchOptions {
            shape: PatchShape::Voronoi { cells: 8 },
            ..opts
        }
    )
    .is_err());
    assert!(perturbed_p2p_21(
        &gt,
        &p.sym1,
        &p.s2.geo,
        &PatchOptions {
            shape: PatchShape::Ball { radius: -1.0 },
            ..opts
        }
    )
    .is_err());
    assert!(perturbed_p2p_21(
        &gt,
        &p.sym1,
        &p.s2.geo,
        &PatchOptions { patches: 0, ..opts }
    )
    .is_err());
}

struct Outcome {
    raw: f64,
    init: f64,
    topo: f64,
    proj: f64,
}

fn run(
    p: &Pair,
    k: usize,
    kind: PatchKind,
    patches: usize,
    seed: u64,
    rounds: usize,
    opts: &RefineOptions,
) -> Outcome {
    let n2 = p.s2.mesh.n_vertices();
    let gt = identity(n2);
    let m = perturbed_p2p_21(
        &gt,
        &p.sym1,
        &p.s2.geo,
        &PatchOptions {
            patches,
            kind,
            shape: PatchShape::Voronoi { cells: 12 },
            seed,
        },
    )
    .unwrap();
    let pr = p.refine_pair(k);
    let c0 = pr.fmap_12(&m.p2p_21).unwrap();
    let area1 = p.s1.mesh.area();
    let err = |p2p: &[usize]| mean(&geodesic_errors(&p.s1.geo, area1, p2p, &gt).unwrap());
    let topo = refine_74(&pr, c0.as_ref(), rounds, 5, opts).unwrap();
    let proj = refine_74(&pr, c0.as_ref(), rounds, 5, &opts.projection_only()).unwrap();
    Outcome {
        raw: err(&m.p2p_21),
        init: err(&topo.initial_p2p_21),
        topo: err(&topo.p2p_21),
        proj: err(&proj.p2p_21),
    }
}

#[test]
fn refinement_repairs_mirrored_patches() {
    // Shape 2 bent non-isometrically: on the merely perturbed copy the projection loop alone
    // already recovers the ground truth exactly, which tests nothing.
    let k = 30;
    let p = deformed_pair(3, k, 0.3);
    let mut sums = [0.0; 4];
    let seeds = [1u64, 2, 3, 4];
    for &seed in &seeds {
        let o = run(
            &p,
            k,
            PatchKind::Mirrored,
            3,
            seed,
            5,
            &RefineOptions {
                seed,
                ..RefineOptions::default()
            },
        );
        eprintln!(
            "mirrored patches, seed {seed}: raw {:.4}, init (reduced) {:.4}, topo {:.4}, proj {:.4}",
            o.raw, o.init, o.topo, o.proj
        );
        assert!(
            o.topo < o.init,
            "seed {seed}: topo {:.4} did not improve on {:.4}",
            o.topo,
            o.init
        );
        for (s, v) in sums.iter_mut().zip([o.raw, o.init, o.topo, o.proj]) {
            *s += v / seeds.len() as f64;
        }
    }
    eprintln!(
        "mirrored patches, mean over {} seeds: raw {:.4}, init {:.4}, topo {:.4}, proj {:.4}",
        seeds.len(),
        sums[0],
        sums[1],
        sums[2],
        sums[3]
    );
    assert!(sums[2] < sums[1]);
}

#[test]
#[ignore = "exploration: variants on the patch family, prints a table"]
fn patch_family_variants() {
    let k = 30;
    for s in [0.0, 0.3] {
        let p = deformed_pair(3, k, s);
        for (kind, patches) in [
            (PatchKind::Mirrored, 3),
            (PatchKind::Mirrored, 5),
            (PatchKind::Shuffled, 5),
        ] {
            for (name, opts) in [
                ("topo", RefineOptions::default()),
                (
                    "topo-both",
                    RefineOptions {
                        carrier: Carrier::Both,
                        ..RefineOptions::default()
                    },
                ),
                (
                    "topo-cont",
                    RefineOptions {
                        energy: tofu_topo::continuity::MapEnergy::Cont,
                        ..RefineOptions::default()
                    },
                ),
            ] {
                let mut sums = [0.0; 4];
                let mut wins = 0;
                for seed in 1..=8u64 {
                    let o = run(
                        &p,
                        k,
                        kind,
                        patches,
                        seed,
                        5,
                        &RefineOptions {
                            seed,
                            ..opts.clone()
                        },
                    );
                    if o.topo < o.proj {
                        wins += 1;
                    }
                    for (s, v) in sums.iter_mut().zip([o.raw, o.init, o.topo, o.proj]) {
                        *s += v / 8.0;
                    }
                }
                eprintln!(
                    "deform {s} {kind:?} x{patches} {name}: raw {:.4}, init {:.4}, topo {:.4}, proj {:.4}, topo better on {wins}/8",
                    sums[0], sums[1], sums[2], sums[3]
                );
            }
        }
    }
}

/// The continuity judge ([`RefinePair::continuity_of`]): the ground truth and its global mirror
/// image are equally continuous (a mirror-symmetric shape), a map with shuffled patches is not; the
/// same regions judge every map of one call, so the order of the maps does not matter.
#[test]
fn continuity_judge_sees_patches_not_mirror_images() {
    let k = 30;
    let p = pair(3, k);
    let n2 = p.s2.mesh.n_vertices();
    let gt = identity(n2);
    let mirror: Vec<usize> = gt.iter().map(|&x| p.sym1[x]).collect();
    let pr = p.refine_pair(k);
    let judge = RefineOptions {
        carrier: Carrier::Both,
        sampling: tofu_topo::refine::SeedSampling::Farthest,
        ..RefineOptions::default()
    };
    for seed in [1u64, 2, 3] {
        let shuffled = perturbed_p2p_21(
            &gt,
            &p.sym1,
            &p.s2.geo,
            &PatchOptions {
                patches: 4,
                kind: PatchKind::Shuffled,
                shape: PatchShape::Voronoi { cells: 12 },
                seed,
            },
        )
        .unwrap()
        .p2p_21;
        let e = pr
            .continuity_of(&[&gt, &mirror, &shuffled], 12, seed, &judge)
            .unwrap();
        assert!(
            e[2] > 2.0 * e[0].max(e[1]),
            "seed {seed}: truth {}, mirror {}, shuffled {}",
            e[0],
            e[1],
            e[2]
        );
        assert!(
            (e[0] - e[1]).abs() <= 0.5 * e[0].max(e[1]) + 1e-12,
            "seed {seed}: the truth {} and its mirror image {} differ",
            e[0],
            e[1]
        );
        let reversed = pr
            .continuity_of(&[&shuffled, &mirror, &gt], 12, seed, &judge)
            .unwrap();
        assert_eq!(reversed, vec![e[2], e[1], e[0]]);
    }
    assert!(pr.continuity_of(&[&gt[..3]], 12, 1, &judge).is_err());
}
