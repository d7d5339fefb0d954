//! The paper's 7.1 and 7.2 on real FAUST shapes, when `../shared/data/faust` (or `$TOFU_FAUST`) is
//! there. These are quick (a second or two each); without the data they say so and pass.

use std::path::PathBuf;
use tofu_geometry::descriptors::{hks, Scaling};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_persistence::distance::bottleneck;
use tofu_persistence::filtration::PersistenceOptions;
use tofu_persistence::Graph;
use tofu_topo::align::{align, target_diagram, AlignDistance, AlignOptions};
use tofu_topo::simplify::{simplify, SimplifyOptions};

fn faust_dir() -> Option<PathBuf> {
    let dir = std::env::var_os("TOFU_FAUST")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data/faust")
        });
    if dir.join("tr_reg_000.ply").exists() {
        Some(dir)
    } else {
        eprintln!(
            "FAUST not found at {} (set TOFU_FAUST): skipping the real-data check",
            dir.display()
        );
        None
    }
}

fn load(dir: &std::path::Path, i: usize) -> (Graph, Eigenbasis, Vec<f64>) {
    let mesh = tofu_geometry::io::read_mesh(&dir.join(format!("tr_reg_{i:03}.ply"))).unwrap();
    let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges()).unwrap();
    let basis = laplace_beltrami_basis(&mesh, 100, &EigenOptions::default()).unwrap();
    let h = hks(&basis, &[0.01], Scaling::UnitArea).unwrap();
    let f = h.col(0).iter().copied().collect();
    (graph, basis, f)
}

#[test]
fn faust_simplification_leaves_one_prominent_maximum() {
    let Some(dir) = faust_dir() else { return };
    let (graph, basis, f) = load(&dir, 0);
    let r = simplify(&graph, &basis, &f, &SimplifyOptions::default(), |_| true).unwrap();
    let top = r.diagram_after.points[0].persistence();
    let second = r
        .diagram_after
        .points
        .get(1)
        .map_or(0.0, |p| p.persistence());
    assert!(r.diagram_before.len() > 1);
    assert!(
        second < 0.01 * top,
        "second maximum {second} vs first {top}"
    );
    eprintln!(
        "FAUST 000 simplification: {} -> {} points, Pers_1 {:.3e} -> {:.3e}, {} iterations, {:.3} s",
        r.diagram_before.len(),
        r.diagram_after.len(),
        r.report.initial_energy,
        r.report.energy,
        r.report.iterations,
        r.report.seconds
    );
}

/// 000 and 001 are the same person in two poses, the paper's 7.2 setting (two SCAPE poses).
#[test]
fn faust_alignment_reduces_the_bottleneck_distance() {
    let Some(dir) = faust_dir() else { return };
    let (g1, b1, f1) = load(&dir, 0);
    let (g2, b2, f2) = load(&dir, 1);
    let target = target_diagram(&g1, &b1, &f1, 40, PersistenceOptions::default()).unwrap();
    let t = target.coordinates();
    for (distance, factor) in [
        (AlignDistance::Bottleneck, 0.6),
        (AlignDistance::Wasserstein2, 0.4),
    ] {
        let options = AlignOptions {
            distance,
            ..AlignOptions::default()
        };
        let r = align(&g2, &b2, &f2, &t, &options, |_| true).unwrap();
        let before = bottleneck(&r.diagram_before.coordinates(), &t)
            .unwrap()
            .distance;
        let after = bottleneck(&r.diagram_after.coordinates(), &t)
            .unwrap()
            .distance;
        eprintln!(
        "FAUST 000 / 001 alignment ({distance:?}): d_B {before:.4e} -> {after:.4e}, {} iterations, {:.3} s, {:?}",
        r.report.iterations, r.report.seconds, r.report.stop
    );
        assert!(
            after < factor * before,
            "{distance:?}: d_B {before} -> {after}"
        );
    }
}
