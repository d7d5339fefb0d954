//! Regions and the continuity energies on functional maps: cells connected and partitioning,
//! coefficients equal to the projected indicators, E_persist / E_cont / E_cont(W2) and the data term
//! against a slow dense reference and against central finite differences, forward and adjoint,
//! bit-identical for any thread count.

mod refine_fixture;

use faer::Mat;
use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use refine_fixture::{pair, Shape};
use tofu_fmaps::convert::fmap_12_from_p2p_21;
use tofu_geometry::shapes::{bumpy_sphere, perturbed, torus};
use tofu_optim::check_gradient;
use tofu_persistence::energy::pers::pers_k;
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::Graph;
use tofu_topo::continuity::{ContinuityEnergy, Direction, MapEnergy, SpectralShape};
use tofu_topo::energy::DiagramEnergy;
use tofu_topo::refine::DataTerm;
use tofu_topo::regions::{
    attach_stranded, geodesic_regions, indicator_coefficients, keep_seed_components, sample_seeds,
    Regions, Sampling, NO_REGION,
};

/// A generic map: the functional map of the identity point map plus uniform noise of `noise`.
fn generic_map(p: &refine_fixture::Pair, k: usize, noise: f64, seed: u64) -> Mat<f64> {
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

fn vec_of(c: &Mat<f64>) -> Vec<f64> {
    (0..c.ncols())
        .flat_map(|j| (0..c.nrows()).map(move |i| (i, j)))
        .map(|(i, j)| c[(i, j)])
        .collect()
}

fn mat_of(x: &[f64], rows: usize, cols: usize) -> Mat<f64> {
    Mat::from_fn(rows, cols, |i, j| x[i + rows * j])
}

fn regions_on(s: &Shape, k: usize, n: usize, seed: u64) -> Regions {
    geodesic_regions(&s.geo, &s.graph, &s.basis, k, n, Sampling::Random { seed }).unwrap()
}

#[test]
fn voronoi_cells_are_connected_partitions_with_projected_indicators() {
    let meshes = vec![
        bumpy_sphere(3, 5, 2),
        perturbed(&bumpy_sphere(3, 4, 9), 0.25, 3).unwrap(),
        torus(2.0, 0.7, 40, 16).unwrap(),
        refine_fixture::mirror_symmetric(3),
    ];
    for (m, mesh) in meshes.into_iter().enumerate() {
        let s = Shape::new(mesh, 20);
        for (n, sampling) in [
            (5, Sampling::Random { seed: m as u64 }),
            (
                15,
                Sampling::Random {
                    seed: 40 + m as u64,
                },
            ),
            (45, Sampling::Farthest { first: 3 }),
        ] {
            let r = geodesic_regions(&s.geo, &s.graph, &s.basis, 20, n, sampling).unwrap();
            assert_eq!(r.len(), n);
            assert!(
                r.stranded * 100 <= s.mesh.n_vertices(),
                "mesh {m}, {n} regions: {} vertices cut off from their cell",
                r.stranded
            );
            if m < 2 {
                assert_eq!(
                    r.stranded, 0,
                    "sphere {m}, {n} regions: a cell was disconnected"
                );
            }
            assert_connected(&s.graph, &r);
            let mut seen = r.seeds.clone();
            seen.sort_unstable();
            seen.dedup();
            assert_eq!(seen.len(), n, "seeds are distinct");
            for (i, &sd) in r.seeds.iter().enumerate() {
                assert_eq!(r.labels[sd], i);
            }
            assert!(r.labels.iter().all(|&l| l < n));
            // Coefficients = the basis' own projection of each indicator.
            for i in 0..n {
                let reference = s.basis.project(&r.indicator(i).unwrap()).unwrap();
                for (j, v) in reference.iter().enumerate() {
                    assert!((v - r.coefficients[(j, i)]).abs() < 1e-12);
                }
            }
        }
    }
}

/// Reference check: a breadth-first search inside each cell from its seed reaches the whole cell.
fn assert_connected(g: &Graph, r: &Regions) {
    for (i, &sd) in r.seeds.iter().enumerate() {
        let mut seen = vec![false; g.n_vertices()];
        let mut queue = std::collections::VecDeque::from([sd]);
        seen[sd] = true;
        while let Some(v) = queue.pop_front() {
            for &w in g.neighbors(v) {
                let w = w as usize;
                if !seen[w] && r.labels[w] == i {
                    seen[w] = true;
                    queue.push_back(w);
                }
            }
        }
        let size = r.labels.iter().filter(|&&l| l == i).count();
        assert_eq!(
            seen.iter().filter(|&&b| b).count(),
            size,
            "cell {i} is not connected"
        );
    }
}

#[test]
fn seeds_are_deterministic() {
    let s = Shape::new(bumpy_sphere(2, 3, 1), 10);
    let a = sample_seeds(&s.geo, 7, Sampling::Random { seed: 5 }).unwrap();
    let b = sample_seeds(&s.geo, 7, Sampling::Random { seed: 5 }).unwrap();
    let c = sample_seeds(&s.geo, 7, Sampling::Random { seed: 6 }).unwrap();
    assert_eq!(a, b);
    assert_ne!(a, c);
    let f = sample_seeds(&s.geo, 7, Sampling::Farthest { first: 2 }).unwrap();
    assert_eq!(f[0], 2);
    assert!(sample_seeds(&s.geo, 0, Sampling::Random { seed: 0 }).is_err());
    assert!(sample_seeds(&s.geo, s.geo.n_vertices() + 1, Sampling::Random { seed: 0 }).is_err());
}

#[test]
fn stray_vertices_are_cut_off_from_their_cell() {
    // A path 0-1-2-3-4-5: cell 0 = {0, 1, 4} (4 is cut off by cell 1 = {2, 3}), cell 2 = {5}.
    let edges: Vec<[usize; 2]> = (1..6).map(|i| [i - 1, i]).collect();
    let g = Graph::from_edges(6, &edges).unwrap();
    let mut labels = vec![0, 0, 1, 1, 0, 2];
    let removed = keep_seed_components(&g, &[0, 3, 5], &mut labels).unwrap();
    assert_eq!(removed, 1);
    assert_eq!(labels, vec![0, 0, 1, 1, NO_REGION, 2]);
    // Bad input is an error, not a panic.
    assert!(keep_seed_components(&g, &[0, 3], &mut [0, 0, 1]).is_err());
    assert!(keep_seed_components(&g, &[2, 0, 5], &mut labels.clone()).is_err());
    // The cut-off vertex joins an adjacent cell (the smaller label of its neighbours 3 and 5).
    assert_eq!(attach_stranded(&g, &mut labels).unwrap(), 1);
    assert_eq!(labels, vec![0, 0, 1, 1, 1, 2]);
    let s = Shape::new(bumpy_sphere(1, 2, 1), 5);
    assert!(indicator_coefficients(&s.basis, 6, &vec![0; s.basis.n()], 1).is_err());
    assert!(indicator_coefficients(&s.basis, 5, &vec![3; s.basis.n()], 2).is_err());
}

/// The slow reference: dense products, a fresh diagram and the dense vertex gradient per region.
#[allow(clippy::too_many_arguments)]
fn reference_energy(
    kind: MapEnergy,
    source: &Shape,
    target: &Shape,
    k_src: usize,
    k_tgt: usize,
    coeffs: &Mat<f64>,
    c: &Mat<f64>,
    adjoint: bool,
) -> (f64, Mat<f64>) {
    let phi_t = target.basis.vectors.as_ref().subcols(0, k_tgt);
    let phi_s = source.basis.vectors.as_ref().subcols(0, k_src);
    let map: Mat<f64> = if adjoint {
        c.transpose().to_owned()
    } else {
        c.clone()
    };
    let mut e = 0.0;
    let mut grad = Mat::<f64>::zeros(c.nrows(), c.ncols());
    for r in 0..coeffs.ncols() {
        let a = coeffs.col(r).as_mat().to_owned();
        let g = phi_t * (&map * &a);
        let values: Vec<f64> = g.col(0).iter().copied().collect();
        let d = persistence(&target.graph, &values, PersistenceOptions::default()).unwrap();
        let (v, sg) = match kind {
            MapEnergy::Persist => pers_k(&d, 1).unwrap(),
            MapEnergy::Cont | MapEnergy::ContW2 => {
                let f = phi_s * &a;
                let fv: Vec<f64> = f.col(0).iter().copied().collect();
                let t = persistence(&source.graph, &fv, PersistenceOptions::default())
                    .unwrap()
                    .coordinates();
                let en = if kind == MapEnergy::Cont {
                    DiagramEnergy::Bottleneck { target: t }
                } else {
                    DiagramEnergy::Wasserstein2 { target: t }
                };
                en.evaluate(&d).unwrap()
            }
        };
        e += v;
        let dense = sg.to_dense(target.basis.n());
        let dg = Mat::from_fn(dense.len(), 1, |i, _| dense[i]);
        let db = phi_t.transpose() * &dg; // k_tgt x 1
        if adjoint {
            grad += &a * db.transpose();
        } else {
            grad += &db * a.transpose();
        }
    }
    (e, grad)
}

fn check_energy(kind: MapEnergy, direction: Direction, seed: u64, fd: bool) {
    let k = 16;
    let p = pair(3, 20);
    let (src, tgt) = match direction {
        Direction::Forward => (&p.s1, &p.s2),
        Direction::Adjoint => (&p.s2, &p.s1),
    };
    let sh_src = SpectralShape::new(&src.graph, &src.basis, k).unwrap();
    let sh_tgt = SpectralShape::new(&tgt.graph, &tgt.basis, k).unwrap();
    let regions = regions_on(src, k, 5, seed);
    let mut en = ContinuityEnergy::new(
        &sh_src,
        &sh_tgt,
        regions.coefficients.as_ref(),
        direction,
        kind,
    )
    .unwrap();
    let c = generic_map(&p, k, 0.05, seed);
    let mut grad = vec![0.0; k * k];
    let value = en.evaluate(c.as_ref(), Some(&mut grad)).unwrap();
    let (rv, rg) = reference_energy(
        kind,
        src,
        tgt,
        k,
        k,
        &regions.coefficients,
        &c,
        direction == Direction::Adjoint,
    );
    assert!(
        (value - rv).abs() <= 1e-10 * rv.abs().max(1.0),
        "{kind:?} {direction:?}: value {value} against the reference {rv}"
    );
    let scale = grad.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    assert!(scale > 1e-6, "{kind:?}: zero gradient at a generic map");
    for (idx, g) in grad.iter().enumerate() {
        let r = rg[(idx % k, idx / k)];
        assert!(
            (g - r).abs() <= 1e-10 * scale.max(1.0),
            "{kind:?} {direction:?}: gradient entry {idx} {g} against the reference {r}"
        );
    }
    if fd {
        let check = check_gradient(
            |x: &[f64], g: &mut [f64]| {
                let cm = mat_of(x, k, k);
                en.evaluate(cm.as_ref(), Some(g)).unwrap()
            },
            &vec_of(&c),
            1e-7,
        )
        .unwrap();
        assert!(
            check.max_abs_error <= 1e-5 * scale.max(1e-3),
            "{kind:?} {direction:?} seed {seed}: |fd - grad| = {:e} at entry {} (scale {scale:e})",
            check.max_abs_error,
            check.worst_index
        );
    }
}

#[test]
fn persist_gradient_matches_finite_differences_and_reference() {
    for seed in 0..3 {
        check_energy(MapEnergy::Persist, Direction::Forward, seed, true);
    }
    check_energy(MapEnergy::Persist, Direction::Adjoint, 7, true);
}

#[test]
fn cont_gradient_matches_finite_differences_and_reference() {
    for seed in [1, 4] {
        check_energy(MapEnergy::Cont, Direction::Forward, seed, true);
    }
    check_energy(MapEnergy::Cont, Direction::Adjoint, 2, true);
    check_energy(MapEnergy::ContW2, Direction::Forward, 3, true);
    check_energy(MapEnergy::ContW2, Direction::Adjoint, 5, false);
}

#[test]
fn data_term_gradient_matches_finite_differences() {
    let p = pair(2, 12);
    let (k1, k2) = (10, 8);
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let d1 = Mat::from_fn(p.s1.basis.n(), 4, |_, _| rng.random_range(-1.0..1.0));
    let d2 = Mat::from_fn(p.s2.basis.n(), 4, |i, j| d1[(i, j)] + 0.1);
    let dt = DataTerm::from_descriptors(
        0.7,
        &p.s1.basis,
        d1.as_ref(),
        k1,
        &p.s2.basis,
        d2.as_ref(),
        k2,
    )
    .unwrap();
    let x0: Vec<f64> = (0..k1 * k2).map(|_| rng.random_range(-1.0..1.0)).collect();
    let check = check_gradient(
        |x: &[f64], g: &mut [f64]| dt.evaluate(mat_of(x, k2, k1).as_ref(), Some(g)).unwrap(),
        &x0,
        1e-6,
    )
    .unwrap();
    assert!(check.relative_error < 1e-8, "{check:?}");
    assert!(dt
        .evaluate(Mat::<f64>::zeros(k1, k2).as_ref(), None)
        .is_err());
}

#[test]
fn evaluation_is_bit_identical_for_any_thread_count() {
    let k = 20;
    let p = pair(3, k);
    let s1 = SpectralShape::new(&p.s1.graph, &p.s1.basis, k).unwrap();
    let s2 = SpectralShape::new(&p.s2.graph, &p.s2.basis, k).unwrap();
    let regions = regions_on(&p.s1, k, 15, 9);
    let c = generic_map(&p, k, 0.05, 1);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        pool.install(|| {
            let mut en = ContinuityEnergy::new(
                &s1,
                &s2,
                regions.coefficients.as_ref(),
                Direction::Forward,
                MapEnergy::Persist,
            )
            .unwrap();
            let mut g = vec![0.0; k * k];
            let e = en.evaluate(c.as_ref(), Some(&mut g)).unwrap();
            (
                e.to_bits(),
                g.iter().map(|v| v.to_bits()).collect::<Vec<_>>(),
            )
        })
    };
    let one = run(1);
    assert_eq!(one, run(2));
    assert_eq!(one, run(3));
}

#[test]
fn bad_maps_are_errors() {
    let k = 10;
    let p = pair(2, k);
    let s1 = SpectralShape::new(&p.s1.graph, &p.s1.basis, k).unwrap();
    let s2 = SpectralShape::new(&p.s2.graph, &p.s2.basis, 8).unwrap();
    let regions = regions_on(&p.s1, k, 3, 0);
    let mut en = ContinuityEnergy::new(
        &s1,
        &s2,
        regions.coefficients.as_ref(),
        Direction::Forward,
        MapEnergy::Persist,
    )
    .unwrap();
    assert_eq!(en.map_shape(), (8, 10));
    assert!(en
        .evaluate(Mat::<f64>::zeros(10, 8).as_ref(), None)
        .is_err());
    let mut c = Mat::<f64>::zeros(8, 10);
    assert!(en.evaluate(c.as_ref(), Some(&mut [0.0; 3])).is_err());
    c[(2, 3)] = f64::NAN;
    assert!(en.evaluate(c.as_ref(), None).is_err());
    assert!(ContinuityEnergy::new(
        &s2,
        &s1,
        regions.coefficients.as_ref(),
        Direction::Forward,
        MapEnergy::Persist
    )
    .is_err());
    assert!(SpectralShape::new(&p.s1.graph, &p.s1.basis, 11).is_err());
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    /// The fast parallel evaluation equals the dense reference on random maps and region seeds.
    #[test]
    fn fast_energy_equals_dense_reference(seed in 0u64..1000, noise in 0.0f64..0.3, n in 1usize..8) {
        let k = 12;
        let p = pair(2, k);
        let s1 = SpectralShape::new(&p.s1.graph, &p.s1.basis, k).unwrap();
        let s2 = SpectralShape::new(&p.s2.graph, &p.s2.basis, k).unwrap();
        let regions = regions_on(&p.s1, k, n, seed);
        let c = generic_map(&p, k, noise, seed);
        let mut en = ContinuityEnergy::new(
            &s1, &s2, regions.coefficients.as_ref(), Direction::Forward, MapEnergy::Persist,
        ).unwrap();
        let mut g = vec![0.0; k * k];
        let e = en.evaluate(c.as_ref(), Some(&mut g)).unwrap();
        let (re, rg) = reference_energy(
            MapEnergy::Persist, &p.s1, &p.s2, k, k, &regions.coefficients, &c, false,
        );
        prop_assert!((e - re).abs() <= 1e-10 * re.abs().max(1.0));
        for (idx, v) in g.iter().enumerate() {
            prop_assert!((v - rg[(idx % k, idx / k)]).abs() <= 1e-10 * (1.0 + v.abs()));
        }
        let images = en.images(c.as_ref()).unwrap();
        prop_assert_eq!(images.ncols(), n);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    /// The repair of arbitrary labellings of a grid graph: after `keep_seed_components` every cell
    /// is exactly the set a breadth-first search inside the cell reaches from its seed (the slow
    /// reference), and after `attach_stranded` every vertex is labelled and every cell is still
    /// connected.
    #[test]
    fn cell_repair_matches_breadth_first_reference(
        labels0 in proptest::collection::vec(0usize..4, 36),
        seed_picks in proptest::collection::vec(0usize..36, 4),
    ) {
        let mesh = tofu_geometry::shapes::grid(5, 5).unwrap();
        let g = Graph::from_edges(mesh.n_vertices(), &mesh.edges()).unwrap();
        // Distinct seeds, each labelled with its own index.
        let mut seeds: Vec<usize> = Vec::new();
        for s in seed_picks {
            let mut v = s;
            while seeds.contains(&v) {
                v = (v + 1) % 36;
            }
            seeds.push(v);
        }
        let mut labels = labels0.clone();
        for (r, &s) in seeds.iter().enumerate() {
            labels[s] = r;
        }
        let before = labels.clone();
        let removed = keep_seed_components(&g, &seeds, &mut labels).unwrap();
        // Reference: BFS from each seed within its original label.
        let mut expected = vec![NO_REGION; 36];
        for (r, &s) in seeds.iter().enumerate() {
            let mut queue = std::collections::VecDeque::from([s]);
            expected[s] = r;
            while let Some(v) = queue.pop_front() {
                for &w in g.neighbors(v) {
                    let w = w as usize;
                    if expected[w] == NO_REGION && before[w] == r {
                        expected[w] = r;
                        queue.push_back(w);
                    }
                }
            }
        }
        prop_assert_eq!(&labels, &expected);
        prop_assert_eq!(removed, expected.iter().filter(|&&l| l == NO_REGION).count());
        attach_stranded(&g, &mut labels).unwrap();
        prop_assert!(labels.iter().all(|&l| l < seeds.len()));
        let r = Regions {
            seeds: seeds.clone(),
            labels,
            coefficients: Mat::zeros(1, seeds.len()),
            stranded: removed,
        };
        assert_connected(&g, &r);
    }
}
