//! Property tests holding the union-find persistence to its brute-force reference and to the theory:
//! exact equality with [`persistence_brute_force`] (same points, same vertices), one point per local
//! maximum of the total order, the map `pi`, sub-level of `f` = super-level of `-f`, and the stability
//! theorem `d_B(P_f, P_g) <= ||f - g||_inf` (with a brute-force bottleneck distance written here, so this
//! file does not depend on the crate's own distances).

use proptest::prelude::*;
use tofu_persistence::filtration::{persistence, PersistenceOptions, PersistenceWorkspace};
use tofu_persistence::reference::{local_maxima_count, persistence_brute_force};
use tofu_persistence::{Diagram, Essential, Filtration, Graph, PersistencePoint};

const ALL_OPTIONS: [PersistenceOptions; 4] = [
    PersistenceOptions {
        filtration: Filtration::Superlevel,
        essential: Essential::Paired,
    },
    PersistenceOptions {
        filtration: Filtration::Superlevel,
        essential: Essential::Infinite,
    },
    PersistenceOptions {
        filtration: Filtration::Sublevel,
        essential: Essential::Paired,
    },
    PersistenceOptions {
        filtration: Filtration::Sublevel,
        essential: Essential::Infinite,
    },
];

/// Values either from a tiny set (many ties, both zeros) or continuous.
fn values(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        prop::collection::vec(
            prop::sample::select(vec![-2.0, -1.0, -0.0, 0.0, 1.0, 2.0]),
            n
        ),
        prop::collection::vec(-10.0f64..10.0, n),
        prop::collection::vec((0i32..3).prop_map(|x| x as f64 * 0.5), n),
    ]
}

/// A random graph on `1..max_n` vertices (random edges, sparse and often disconnected or dense, with
/// duplicates and loops in the input) and a function on it.
fn graph_and_values(max_n: usize) -> impl Strategy<Value = (Graph, Vec<f64>)> {
    (1..max_n).prop_flat_map(|n| {
        (
            // Sparse (often disconnected) or dense (vertices of degree up to n - 1).
            prop_oneof![0..(2 * n + 1), 0..(n * n + 1)]
                .prop_flat_map(move |m| prop::collection::vec((0..n, 0..n), m)),
            values(n),
        )
            .prop_map(move |(edges, f)| {
                let edges: Vec<[usize; 2]> = edges.into_iter().map(|(a, b)| [a, b]).collect();
                (Graph::from_edges(n, &edges).unwrap(), f)
            })
    })
}

fn negated(f: &[f64]) -> Vec<f64> {
    f.iter().map(|x| -x).collect()
}

// ------------------------------------------------------------------------------------------------
// A brute-force bottleneck distance: binary search over the candidate thresholds, perfect matching in
// the usual augmented bipartite graph (each diagram plus the diagonal projections of the other) by
// simple augmenting paths.
// ------------------------------------------------------------------------------------------------

/// L-infinity cost between two points; infinite deaths of the same sign cost nothing on that axis.
fn point_cost(p: &PersistencePoint, q: &PersistencePoint) -> f64 {
    let db = (p.birth - q.birth).abs();
    let dd = if p.death.is_infinite() || q.death.is_infinite() {
        if p.death == q.death {
            0.0
        } else {
            f64::INFINITY
        }
    } else {
        (p.death - q.death).abs()
    };
    db.max(dd)
}

fn diagonal_cost(p: &PersistencePoint) -> f64 {
    (p.birth - p.death).abs() / 2.0
}

fn try_augment(u: usize, adj: &[Vec<usize>], seen: &mut [bool], match_right: &mut [usize]) -> bool {
    for &w in &adj[u] {
        if seen[w] {
            continue;
        }
        seen[w] = true;
        if match_right[w] == usize::MAX || try_augment(match_right[w], adj, seen, match_right) {
            match_right[w] = u;
            return true;
        }
    }
    false
}

fn has_perfect_matching(cost: &[Vec<f64>], t: f64) -> bool {
    let size = cost.len();
    let adj: Vec<Vec<usize>> = cost
        .iter()
        .map(|row| (0..size).filter(|&j| row[j] <= t).collect())
        .collect();
    let mut match_right = vec![usize::MAX; size];
    (0..size).all(|u| try_augment(u, &adj, &mut vec![false; size], &mut match_right))
}

fn bottleneck_brute_force(a: &Diagram, b: &Diagram) -> f64 {
    let (n, m) = (a.len(), b.len());
    let size = n + m;
    let cost: Vec<Vec<f64>> = (0..size)
        .map(|i| {
            (0..size)
                .map(|j| match (i < n, j < m) {
                    (true, true) => point_cost(&a.points[i], &b.points[j]),
                    (true, false) if j - m == i => diagonal_cost(&a.points[i]),
                    (false, true) if i - n == j => diagonal_cost(&b.points[j]),
                    (false, false) => 0.0,
                    _ => f64::INFINITY,
                })
                .collect()
        })
        .collect();
    let mut candidates: Vec<f64> = cost
        .iter()
        .flatten()
        .copied()
        .filter(|c| c.is_finite())
        .collect();
    candidates.push(0.0);
    candidates.sort_by(f64::total_cmp);
    candidates.dedup();
    if !has_perfect_matching(&cost, *candidates.last().unwrap()) {
        return f64::INFINITY;
    }
    let (mut lo, mut hi) = (0, candidates.len() - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if has_perfect_matching(&cost, candidates[mid]) {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    candidates[lo]
}

fn point(birth: f64, death: f64) -> PersistencePoint {
    PersistencePoint {
        birth,
        death,
        birth_vertex: 0,
        death_vertex: 0,
        essential: false,
    }
}

#[test]
fn brute_force_bottleneck_on_hand_examples() {
    let d = |pts: Vec<PersistencePoint>| Diagram {
        points: pts,
        filtration: Filtration::Superlevel,
    };
    let a = d(vec![point(5.0, 0.0), point(4.0, 2.0)]);
    assert_eq!(bottleneck_brute_force(&a, &a), 0.0);
    assert_eq!(bottleneck_brute_force(&a, &d(vec![])), 2.5);
    // (4, 2) to the diagonal costs 1; (5, 0) to (5.5, 0) costs 0.5.
    assert_eq!(bottleneck_brute_force(&a, &d(vec![point(5.5, 0.0)])), 1.0);
    // Matching each point to its neighbour costs max(0.1, 0.3); any other matching costs more.
    let b = d(vec![point(4.1, 2.0), point(5.0, 0.3)]);
    assert!((bottleneck_brute_force(&a, &b) - 0.3).abs() < 1e-12);
    let inf = d(vec![point(3.0, f64::NEG_INFINITY)]);
    assert_eq!(bottleneck_brute_force(&inf, &a), f64::INFINITY);
    assert_eq!(
        bottleneck_brute_force(&inf, &d(vec![point(3.5, f64::NEG_INFINITY)])),
        0.5
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    #[test]
    fn fast_equals_brute_force_exactly((g, f) in graph_and_values(24)) {
        let mut ws = PersistenceWorkspace::new();
        for options in ALL_OPTIONS {
            let fast = ws.compute(&g, &f, options).unwrap();
            let slow = persistence_brute_force(&g, &f, options).unwrap();
            prop_assert_eq!(&fast, &slow);
            prop_assert_eq!(&fast, &persistence(&g, &f, options).unwrap());
            let signed = match options.filtration {
                Filtration::Superlevel => f.clone(),
                Filtration::Sublevel => negated(&f),
            };
            prop_assert_eq!(fast.len(), local_maxima_count(&g, &signed).unwrap());
        }
    }
}

/// Values for graphs large enough for the radix sort: ties, values differing in their last bits
/// only, or continuous over many magnitudes.
fn large_values(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop_oneof![
        values(n),
        prop::collection::vec(
            (prop::sample::select(vec![1.0, -2.0, 3e-5, 7e8]), 0u64..8)
                .prop_map(|(b, ulps)| f64::from_bits(f64::to_bits(b) + ulps)),
            n
        ),
        prop::collection::vec(
            (-1.0f64..1.0, -20i32..20).prop_map(|(m, e)| m * 2f64.powi(e)),
            n
        ),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 48, ..ProptestConfig::default() })]

    #[test]
    fn large_graphs_equal_brute_force(
        (g, f) in (256usize..400).prop_flat_map(|n| {
            (prop::collection::vec((0..n, 0..n), 0..(2 * n)), large_values(n)).prop_map(
                move |(edges, f)| {
                    let edges: Vec<[usize; 2]> = edges.into_iter().map(|(a, b)| [a, b]).collect();
                    (Graph::from_edges(n, &edges).unwrap(), f)
                },
            )
        })
    ) {
        for options in [ALL_OPTIONS[0], ALL_OPTIONS[3]] {
            let fast = persistence(&g, &f, options).unwrap();
            prop_assert_eq!(&fast, &persistence_brute_force(&g, &f, options).unwrap());
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn pi_maps_points_to_their_vertices((g, f) in graph_and_values(40)) {
        for options in ALL_OPTIONS {
            let d = persistence(&g, &f, options).unwrap();
            let mut births: Vec<usize> = d.points.iter().map(|p| p.birth_vertex).collect();
            births.sort_unstable();
            births.dedup();
            prop_assert_eq!(births.len(), d.len(), "each vertex creates at most one point");
            for p in &d.points {
                prop_assert_eq!(p.birth, f[p.birth_vertex]);
                if p.essential && options.essential == Essential::Infinite {
                    let inf = match options.filtration {
                        Filtration::Superlevel => f64::NEG_INFINITY,
                        Filtration::Sublevel => f64::INFINITY,
                    };
                    prop_assert_eq!(p.death, inf);
                } else {
                    prop_assert_eq!(p.death, f[p.death_vertex]);
                }
                match options.filtration {
                    Filtration::Superlevel => prop_assert!(p.birth >= p.death),
                    Filtration::Sublevel => prop_assert!(p.birth <= p.death),
                }
            }
            // Sorted most persistent first, ties by birth vertex.
            for w in d.points.windows(2) {
                prop_assert!(
                    w[0].persistence() > w[1].persistence()
                        || (w[0].persistence() == w[1].persistence()
                            && w[0].birth_vertex < w[1].birth_vertex)
                );
            }
        }
    }

    #[test]
    fn sublevel_of_f_is_superlevel_of_minus_f((g, f) in graph_and_values(40)) {
        for essential in [Essential::Paired, Essential::Infinite] {
            let sub = persistence(&g, &f, PersistenceOptions { filtration: Filtration::Sublevel, essential }).unwrap();
            let sup = persistence(&g, &negated(&f), PersistenceOptions { filtration: Filtration::Superlevel, essential }).unwrap();
            let flipped: Vec<PersistencePoint> = sup
                .points
                .iter()
                .map(|p| PersistencePoint { birth: -p.birth, death: -p.death, ..*p })
                .collect();
            prop_assert_eq!(sub.points, flipped);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 1000, ..ProptestConfig::default() })]

    #[test]
    fn stability_bottleneck_at_most_sup_norm(
        ((g, f), noise, scale) in graph_and_values(16).prop_flat_map(|(g, f)| {
            let n = f.len();
            (Just((g, f)), values(n), prop::sample::select(vec![0.0, 0.01, 0.3, 1.0]))
        })
    ) {
        let h: Vec<f64> = f.iter().zip(&noise).map(|(a, b)| a + scale * b).collect();
        let sup_norm = f.iter().zip(&h).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
        for options in ALL_OPTIONS {
            let pf = persistence(&g, &f, options).unwrap();
            let ph = persistence(&g, &h, options).unwrap();
            let db = bottleneck_brute_force(&pf, &ph);
            prop_assert!(db <= sup_norm + 1e-12, "d_B = {} > ||f - g|| = {}", db, sup_norm);
        }
    }
}
