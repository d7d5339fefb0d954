//! The paper's function experiments on procedural shapes: simplification (7.1) leaves one prominent
//! maximum, alignment (7.2) drives the bottleneck distance between diagrams of functions on two
//! different shapes towards zero, and the energy decreases at every iteration.

mod common;

use tofu_persistence::distance::bottleneck;
use tofu_persistence::filtration::PersistenceOptions;
use tofu_persistence::Diagram;
use tofu_topo::align::{align, target_diagram, AlignDistance, AlignOptions};
use tofu_topo::simplify::{simplify, SimplifyOptions};

fn prominent(d: &Diagram, fraction: f64) -> usize {
    let top = d.points.first().map_or(0.0, |p| p.persistence());
    d.points
        .iter()
        .filter(|p| p.persistence() > fraction * top)
        .count()
}

fn strictly_decreasing(energies: &[f64]) -> bool {
    energies.windows(2).all(|w| w[1] < w[0])
}

#[test]
fn simplification_keeps_a_single_prominent_maximum() {
    let fx = common::fixture(4, 6, 7, 60);
    let options = SimplifyOptions::default();
    let r = simplify(&fx.graph, &fx.basis, &fx.hks, &options, |_| true).unwrap();
    assert!(
        prominent(&r.diagram_before, 0.05) >= 3,
        "the fixture should start with several prominent maxima: {:?}",
        r.diagram_before
            .points
            .iter()
            .take(8)
            .map(|p| p.persistence())
            .collect::<Vec<_>>()
    );
    assert_eq!(prominent(&r.diagram_after, 0.01), 1);
    assert!(r.report.energy < 1e-6 * r.report.initial_energy);
    let e: Vec<f64> = r.report.history.iter().map(|h| h.energy).collect();
    assert!(strictly_decreasing(&e), "energy history {e:?}");
}

#[test]
fn keep_two_keeps_two() {
    let fx = common::fixture(4, 6, 7, 60);
    let options = SimplifyOptions {
        keep: 2,
        ..SimplifyOptions::default()
    };
    let r = simplify(&fx.graph, &fx.basis, &fx.hks, &options, |_| true).unwrap();
    assert_eq!(prominent(&r.diagram_after, 0.01), 2);
}

/// `factor`: the bottleneck distance must fall below `factor` times its start. The bottleneck energy
/// stalls once its critical pair is a target point matched to the diagonal (the distance is then
/// locally constant in f: no existing maximum is close enough to take that point over), so it is
/// held to less than W2, which moves every point at once.
fn alignment(distance: AlignDistance, factor: f64) {
    let a = common::fixture(4, 5, 3, 60);
    let b = common::fixture(4, 5, 4, 60);
    let popts = PersistenceOptions::default();
    let target = target_diagram(&a.graph, &a.basis, &a.hks, 40, popts).unwrap();
    let t = target.coordinates();
    let options = AlignOptions {
        distance,
        ..AlignOptions::default()
    };
    let r = align(&b.graph, &b.basis, &b.hks, &t, &options, |_| true).unwrap();
    let before = bottleneck(&r.diagram_before.coordinates(), &t)
        .unwrap()
        .distance;
    let after = bottleneck(&r.diagram_after.coordinates(), &t)
        .unwrap()
        .distance;
    assert!(
        after < factor * before,
        "{distance:?}: bottleneck distance {before} -> {after}"
    );
    let e: Vec<f64> = r.report.history.iter().map(|h| h.energy).collect();
    assert!(strictly_decreasing(&e), "energy history {e:?}");
}

#[test]
fn bottleneck_alignment_of_two_shapes() {
    alignment(AlignDistance::Bottleneck, 0.5);
}

#[test]
fn wasserstein_alignment_of_two_shapes() {
    alignment(AlignDistance::Wasserstein2, 0.1);
}
