//! Bottleneck and squared 2-Wasserstein distances to a fixed diagram: values equal the distances of
//! the coordinates, gradients equal central finite differences, both on hand-built diagrams (perturbing
//! the coordinates directly) and through the filtration of random functions on graphs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use tofu_persistence::distance::{bottleneck, wasserstein};
use tofu_persistence::energy::to_diagram::{bottleneck_to, wasserstein2_sq_to};
use tofu_persistence::energy::SparseGradient;
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::{Diagram, Essential, Filtration, Graph, PersistenceError, PersistencePoint};

type Energy = fn(&Diagram, &[[f64; 2]]) -> Result<(f64, SparseGradient), PersistenceError>;

/// A super-level diagram of `n` generic points; point `i` has birth vertex `2i`, death vertex `2i+1`.
fn hand_diagram(rng: &mut ChaCha8Rng, n: usize) -> Diagram {
    let points = (0..n)
        .map(|i| {
            let b: f64 = rng.random_range(0.0..10.0);
            let pers: f64 = rng.random_range(0.05..4.0);
            PersistencePoint {
                birth: b,
                death: b - pers,
                birth_vertex: 2 * i,
                death_vertex: 2 * i + 1,
                essential: false,
            }
        })
        .collect();
    Diagram {
        points,
        filtration: Filtration::Superlevel,
    }
}

fn target(rng: &mut ChaCha8Rng, m: usize) -> Vec<[f64; 2]> {
    (0..m)
        .map(|_| {
            let b: f64 = rng.random_range(0.0..10.0);
            [b, b - rng.random_range(0.05..4.0)]
        })
        .collect()
}

#[test]
fn values_equal_the_distances() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..50 {
        let (n, m) = (rng.random_range(0..12), rng.random_range(0..12));
        let dgm = hand_diagram(&mut rng, n);
        let t = target(&mut rng, m);
        let c = dgm.coordinates();
        assert_eq!(
            bottleneck_to(&dgm, &t).unwrap().0,
            bottleneck(&c, &t).unwrap().distance
        );
        assert_eq!(
            wasserstein2_sq_to(&dgm, &t).unwrap().0,
            wasserstein(&c, &t, 2.0, 2.0).unwrap().cost
        );
    }
}

/// Central differences in every coordinate of every point against the gradient entries.
fn check_coordinates(energy: Energy, name: &str) {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let h = 1e-6;
    for case in 0..60 {
        let (n, m) = (rng.random_range(1..10), rng.random_range(0..10));
        let dgm = hand_diagram(&mut rng, n);
        let t = target(&mut rng, m);
        let (_, grad) = energy(&dgm, &t).unwrap();
        let dense = grad.to_dense(2 * n);
        for i in 0..n {
            for coord in 0..2 {
                let shifted = |s: f64| {
                    let mut d2 = dgm.clone();
                    if coord == 0 {
                        d2.points[i].birth += s;
                    } else {
                        d2.points[i].death += s;
                    }
                    energy(&d2, &t).unwrap().0
                };
                let fd = (shifted(h) - shifted(-h)) / (2.0 * h);
                let g = dense[2 * i + coord];
                assert!(
                    (fd - g).abs() <= 1e-5 * (1.0 + g.abs()),
                    "{name} case {case} point {i} coord {coord}: fd {fd} grad {g}"
                );
            }
        }
    }
}

#[test]
fn bottleneck_gradient_matches_finite_differences_on_coordinates() {
    check_coordinates(bottleneck_to, "bottleneck");
}

#[test]
fn wasserstein_gradient_matches_finite_differences_on_coordinates() {
    check_coordinates(wasserstein2_sq_to, "wasserstein");
}

/// A random connected graph: a path plus random chords.
fn random_graph(rng: &mut ChaCha8Rng, n: usize) -> Graph {
    let mut edges: Vec<[usize; 2]> = (1..n).map(|i| [i - 1, i]).collect();
    for _ in 0..n / 2 {
        edges.push([rng.random_range(0..n), rng.random_range(0..n)]);
    }
    Graph::from_edges(n, &edges).unwrap()
}

/// Central differences in every vertex value, through the filtration.
fn check_vertices(energy: Energy, name: &str, filtration: Filtration) {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let h = 1e-7;
    let options = PersistenceOptions {
        filtration,
        essential: Essential::Paired,
    };
    for case in 0..30 {
        let n = rng.random_range(5..40);
        let graph = random_graph(&mut rng, n);
        let f: Vec<f64> = (0..n).map(|_| rng.random_range(-3.0..3.0)).collect();
        let m = rng.random_range(0..6);
        let mut t = target(&mut rng, m);
        if filtration == Filtration::Sublevel {
            t.iter_mut().for_each(|p| p.swap(0, 1));
        }
        let dgm = persistence(&graph, &f, options).unwrap();
        let (_, grad) = energy(&dgm, &t).unwrap();
        let dense = grad.to_dense(n);
        let value = |g: &[f64]| {
            energy(&persistence(&graph, g, options).unwrap(), &t)
                .unwrap()
                .0
        };
        for v in 0..n {
            let mut fp = f.clone();
            fp[v] += h;
            let mut fm = f.clone();
            fm[v] -= h;
            let fd = (value(&fp) - value(&fm)) / (2.0 * h);
            assert!(
                (fd - dense[v]).abs() <= 1e-5 * (1.0 + dense[v].abs()),
                "{name} {filtration:?} case {case} vertex {v}: fd {fd} grad {}",
                dense[v]
            );
        }
    }
}

#[test]
fn bottleneck_gradient_matches_finite_differences_through_the_filtration() {
    check_vertices(bottleneck_to, "bottleneck", Filtration::Superlevel);
    check_vertices(bottleneck_to, "bottleneck", Filtration::Sublevel);
}

#[test]
fn wasserstein_gradient_matches_finite_differences_through_the_filtration() {
    check_vertices(wasserstein2_sq_to, "wasserstein", Filtration::Superlevel);
    check_vertices(wasserstein2_sq_to, "wasserstein", Filtration::Sublevel);
}

#[test]
fn hand_computed_gradients() {
    let p = |b: f64, d: f64, bv: usize, dv: usize| PersistencePoint {
        birth: b,
        death: d,
        birth_vertex: bv,
        death_vertex: dv,
        essential: false,
    };
    let dgm = Diagram {
        points: vec![p(5.0, 0.0, 3, 7)],
        filtration: Filtration::Superlevel,
    };
    // Matched to the diagonal: |b - d| / 2 = 2.5, gradient +1/2 at the birth, -1/2 at the death.
    let (v, mut g) = bottleneck_to(&dgm, &[]).unwrap();
    g.compact();
    assert_eq!(v, 2.5);
    assert_eq!(g.entries, vec![(3, 0.5), (7, -0.5)]);
    // Matched to (4, 0.5): the birth term (1) beats the death term (0.5).
    let (v, mut g) = bottleneck_to(&dgm, &[[4.0, 0.5]]).unwrap();
    g.compact();
    assert_eq!(v, 1.0);
    assert_eq!(g.entries, vec![(3, 1.0)]);
    // A target point far from everything decides the distance: no dependence on f.
    let (v, g) = bottleneck_to(&dgm, &[[5.0, 0.0], [100.0, 0.0]]).unwrap();
    assert_eq!(v, 50.0);
    assert!(g.entries.is_empty());
    // W2^2 to the empty diagram: (b - d)^2 / 2, gradient (b - d, d - b).
    let (v, mut g) = wasserstein2_sq_to(&dgm, &[]).unwrap();
    g.compact();
    assert!((v - 12.5).abs() < 1e-12);
    assert_eq!(g.entries, vec![(3, 5.0), (7, -5.0)]);
}

#[test]
fn infinite_points_are_rejected() {
    let dgm = Diagram {
        points: vec![PersistencePoint {
            birth: 1.0,
            death: f64::NEG_INFINITY,
            birth_vertex: 0,
            death_vertex: 1,
            essential: true,
        }],
        filtration: Filtration::Superlevel,
    };
    assert!(matches!(
        bottleneck_to(&dgm, &[]),
        Err(PersistenceError::InvalidArgument(_))
    ));
    assert!(matches!(
        wasserstein2_sq_to(&dgm, &[]),
        Err(PersistenceError::InvalidArgument(_))
    ));
}
