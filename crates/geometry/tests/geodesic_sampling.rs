//! Farthest-point sampling and geodesic Voronoi regions, held to brute-force references over the
//! full distance matrix.

use proptest::prelude::*;
use rand::seq::index::sample;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use tofu_geometry::geodesic::{farthest_point_sampling, voronoi_regions, HeatGeodesics};
use tofu_geometry::shapes::{icosphere, perturbed};
use tofu_geometry::GeometryError;

/// Reference FPS over a precomputed distance matrix `d[s][v]`.
fn fps_reference(d: &[Vec<f64>], k: usize, first: usize) -> Vec<usize> {
    let n = d.len();
    let mut out = vec![first];
    while out.len() < k {
        let score = |v: usize| out.iter().map(|&s| d[s][v]).fold(f64::INFINITY, f64::min);
        let next = (0..n)
            .filter(|v| !out.contains(v))
            .fold(None, |best: Option<usize>, v| match best {
                Some(b) if score(b) >= score(v) => Some(b),
                _ => Some(v),
            })
            .unwrap();
        out.push(next);
    }
    out
}

fn min_pairwise(d: &[Vec<f64>], samples: &[usize]) -> f64 {
    let mut m = f64::INFINITY;
    for (i, &a) in samples.iter().enumerate() {
        for &b in &samples[i + 1..] {
            m = m.min(d[a][b]);
        }
    }
    m
}

#[test]
fn fps_is_distinct_and_better_spread_than_random() {
    let mesh = icosphere(3);
    let n = mesh.n_vertices();
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let all: Vec<usize> = (0..n).collect();
    let d = geo.distances_from(&all).unwrap();
    let k = 20;
    let s = farthest_point_sampling(&geo, k, 5).unwrap();
    assert_eq!(s.len(), k);
    assert_eq!(s[0], 5);
    let mut sorted = s.clone();
    sorted.sort_unstable();
    sorted.dedup();
    assert_eq!(sorted.len(), k);
    let fps_spread = min_pairwise(&d, &s);
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let random: Vec<f64> = (0..50)
        .map(|_| min_pairwise(&d, &sample(&mut rng, n, k).into_vec()))
        .collect();
    let best_random = random.iter().cloned().fold(0.0, f64::max);
    assert!(fps_spread > best_random, "{fps_spread} <= {best_random}");
    // 20 points on a unit sphere: a cap packing bound gives spacing <= ~0.9; FPS is within 2x of it.
    assert!(fps_spread > 0.45, "{fps_spread}");
}

#[test]
fn sampling_errors_and_edge_cases() {
    let mesh = icosphere(1);
    let n = mesh.n_vertices();
    let geo = HeatGeodesics::new(&mesh).unwrap();
    assert!(matches!(
        farthest_point_sampling(&geo, 3, n),
        Err(GeometryError::InvalidArgument(_))
    ));
    assert!(farthest_point_sampling(&geo, n + 1, 0).is_err());
    assert!(farthest_point_sampling(&geo, 0, 0).unwrap().is_empty());
    let every = farthest_point_sampling(&geo, n, 0).unwrap();
    let mut sorted = every.clone();
    sorted.sort_unstable();
    assert_eq!(sorted, (0..n).collect::<Vec<_>>());
    assert!(voronoi_regions(&geo, &[]).is_err());
    assert!(voronoi_regions(&geo, &[0, n]).is_err());
    assert!(voronoi_regions(&geo, &[3, 4, 3]).is_err());
    assert_eq!(voronoi_regions(&geo, &[7]).unwrap(), vec![0; n]);
}

#[test]
fn voronoi_regions_of_an_octahedral_seed_set() {
    // Seeds near +-x, +-y, +-z: every vertex's label is the axis direction it is closest to.
    let mesh = icosphere(3);
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let dirs = [
        [1., 0., 0.],
        [-1., 0., 0.],
        [0., 1., 0.],
        [0., -1., 0.],
        [0., 0., 1.],
        [0., 0., -1.],
    ];
    let v = mesh.vertices();
    let closest = |d: [f64; 3]| {
        (0..v.len())
            .max_by(|&a, &b| {
                let da = v[a][0] * d[0] + v[a][1] * d[1] + v[a][2] * d[2];
                let db = v[b][0] * d[0] + v[b][1] * d[1] + v[b][2] * d[2];
                da.total_cmp(&db)
            })
            .unwrap()
    };
    let seeds: Vec<usize> = dirs.iter().map(|&d| closest(d)).collect();
    let labels = voronoi_regions(&geo, &seeds).unwrap();
    let mut agree = 0;
    for (i, p) in v.iter().enumerate() {
        let s = (0..6)
            .max_by(|&a, &b| {
                let q = |k: usize| seeds.iter().map(|&s| v[s]).nth(k).unwrap();
                let dot = |x: [f64; 3]| x[0] * p[0] + x[1] * p[1] + x[2] * p[2];
                dot(q(a)).total_cmp(&dot(q(b)))
            })
            .unwrap();
        agree += (labels[i] == s) as usize;
    }
    // Only vertices on (or next to) the region boundaries may disagree.
    assert!(
        agree as f64 > 0.9 * v.len() as f64,
        "{agree} of {}",
        v.len()
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(10))]

    #[test]
    fn fps_equals_the_brute_force_reference(seed in 0u64..1000, first in 0usize..162, k in 1usize..25) {
        let mesh = perturbed(&icosphere(2), 0.2, seed).unwrap();
        let geo = HeatGeodesics::new(&mesh).unwrap();
        let all: Vec<usize> = (0..mesh.n_vertices()).collect();
        let d = geo.distances_from(&all).unwrap();
        let fast = farthest_point_sampling(&geo, k, first).unwrap();
        prop_assert_eq!(fast, fps_reference(&d, k, first));
    }

    #[test]
    fn voronoi_labels_are_the_argmin(seed in 0u64..1000, n_seeds in 1usize..70) {
        let mesh = perturbed(&icosphere(2), 0.2, seed).unwrap();
        let n = mesh.n_vertices();
        let geo = HeatGeodesics::new(&mesh).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let seeds = sample(&mut rng, n, n_seeds).into_vec();
        let labels = voronoi_regions(&geo, &seeds).unwrap();
        let fields = geo.distances_from(&seeds).unwrap();
        for (i, &s) in seeds.iter().enumerate() {
            prop_assert_eq!(labels[s], i);
        }
        for v in 0..n {
            if seeds.contains(&v) {
                continue;
            }
            // The first index attaining the minimum.
            let mut best = 0;
            for i in 1..seeds.len() {
                if fields[i][v] < fields[best][v] {
                    best = i;
                }
            }
            prop_assert_eq!(labels[v], best, "vertex {}", v);
        }
    }
}
