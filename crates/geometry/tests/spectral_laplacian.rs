//! Cotangent stiffness and lumped mass: symmetry, zero row sums, positive semi-definiteness, areas,
//! and agreement with a textbook (angle-based) reference, on regular, perturbed and degenerate meshes.

use faer::Mat;
use proptest::prelude::*;
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions};
use tofu_geometry::laplacian::{cotangent_stiffness, lumped_mass, MassKind, COT_BOUND};
use tofu_geometry::shapes::{grid, icosphere, perturbed, torus};
use tofu_geometry::{GeometryError, TriMesh};

fn dense(w: &faer::sparse::SparseColMat<usize, f64>) -> Mat<f64> {
    let n = w.nrows();
    let mut d = Mat::<f64>::zeros(n, n);
    for j in 0..n {
        for (i, v) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter()) {
            d[(i, j)] += v;
        }
    }
    d
}

/// Textbook reference: cot of the angle computed with acos, accumulated into a dense matrix.
fn reference_stiffness(mesh: &TriMesh) -> Mat<f64> {
    let n = mesh.n_vertices();
    let mut d = Mat::<f64>::zeros(n, n);
    let p = mesh.vertices();
    for f in mesh.faces() {
        for c in 0..3 {
            let (o, a, b) = (f[c], f[(c + 1) % 3], f[(c + 2) % 3]);
            let u: Vec<f64> = (0..3).map(|k| p[a][k] - p[o][k]).collect();
            let v: Vec<f64> = (0..3).map(|k| p[b][k] - p[o][k]).collect();
            let dot: f64 = u.iter().zip(&v).map(|(x, y)| x * y).sum();
            let nu = u.iter().map(|x| x * x).sum::<f64>().sqrt();
            let nv = v.iter().map(|x| x * x).sum::<f64>().sqrt();
            let angle = (dot / (nu * nv)).clamp(-1.0, 1.0).acos();
            let w = 0.5 / angle.tan();
            d[(a, b)] -= w;
            d[(b, a)] -= w;
            d[(a, a)] += w;
            d[(b, b)] += w;
        }
    }
    d
}

fn check_laplacian(mesh: &TriMesh) {
    let w = cotangent_stiffness(mesh);
    let d = dense(&w);
    let n = mesh.n_vertices();
    let scale = (0..n).map(|i| d[(i, i)].abs()).fold(0.0, f64::max).max(1.0);
    for i in 0..n {
        let mut row = 0.0;
        for j in 0..n {
            assert_eq!(
                d[(i, j)].to_bits(),
                d[(j, i)].to_bits(),
                "W not symmetric at {i},{j}"
            );
            assert!(d[(i, j)].is_finite());
            row += d[(i, j)];
        }
        assert!(row.abs() <= 1e-12 * scale, "row {i} sums to {row}");
    }
    let eig = d.self_adjoint_eigenvalues(faer::Side::Lower).unwrap();
    assert!(eig[0] >= -1e-10 * scale, "W has eigenvalue {}", eig[0]);
    let area = mesh.area();
    for kind in [MassKind::Barycentric, MassKind::VoronoiMixed] {
        let m = lumped_mass(mesh, kind);
        assert!(m.iter().all(|&x| x >= 0.0));
        let s: f64 = m.iter().sum();
        assert!(
            (s - area).abs() <= 1e-12 * area,
            "{kind:?}: mass {s} vs area {area}"
        );
    }
}

#[test]
fn regular_meshes() {
    check_laplacian(&icosphere(2));
    check_laplacian(&torus(2.0, 0.7, 16, 9).unwrap());
    check_laplacian(&grid(7, 5).unwrap());
}

#[test]
fn matches_the_angle_based_reference() {
    for mesh in [
        perturbed(&icosphere(2), 0.3, 4).unwrap(),
        perturbed(&grid(6, 6).unwrap(), 0.25, 2).unwrap(),
    ] {
        let ours = dense(&cotangent_stiffness(&mesh));
        let reference = reference_stiffness(&mesh);
        let err = (&ours - &reference).norm_max();
        assert!(err <= 1e-10 * reference.norm_max(), "error {err}");
    }
}

#[test]
fn voronoi_mass_of_an_acute_triangle_is_its_voronoi_regions() {
    // Equilateral triangle: each vertex gets a third.
    let h = 3f64.sqrt() / 2.0;
    let m = TriMesh::new(
        vec![[0., 0., 0.], [1., 0., 0.], [0.5, h, 0.]],
        vec![[0, 1, 2]],
    )
    .unwrap();
    let v = lumped_mass(&m, MassKind::VoronoiMixed);
    for x in v {
        assert!((x - m.area() / 3.0).abs() < 1e-15);
    }
}

#[test]
fn near_degenerate_and_degenerate_faces_give_finite_psd_matrices() {
    // A strip with a needle, a cap (angle near pi), a zero-area face and a repeated index.
    let v = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.5, 1e-9, 0.0],
        [0.5, 1.0, 0.0],
        [2.0, 0.0, 0.0],
        [1.5, 0.0, 0.0],
        [0.5, -1.0, 0.3],
    ];
    let f = vec![
        [0, 1, 2],
        [0, 2, 3],
        [2, 1, 3],
        [1, 4, 5],
        [1, 1, 3],
        [0, 6, 1],
        [1, 6, 4],
        [3, 1, 4],
    ];
    let mesh = TriMesh::new(v, f).unwrap();
    let w = cotangent_stiffness(&mesh);
    let d = dense(&w);
    for i in 0..d.nrows() {
        for j in 0..d.ncols() {
            assert!(d[(i, j)].is_finite());
            if i != j {
                // An off-diagonal entry is half a sum of at most two bounded cotangents.
                assert!(d[(i, j)].abs() <= COT_BOUND, "W[{i},{j}] = {}", d[(i, j)]);
            }
        }
    }
    check_laplacian(&mesh);
}

#[test]
fn unreferenced_vertex_is_a_clear_error() {
    let mut v = icosphere(1).vertices().to_vec();
    v.push([5.0, 5.0, 5.0]);
    let mesh = TriMesh::new(v, icosphere(1).faces().to_vec()).unwrap();
    match laplace_beltrami_basis(&mesh, 5, &EigenOptions::default()) {
        Err(GeometryError::InvalidMesh(msg)) => assert!(msg.contains("vertex 42"), "{msg}"),
        other => panic!("expected InvalidMesh, got {other:?}"),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, ..ProptestConfig::default() })]

    /// Random jitter up to 45 % of the edge length makes obtuse and sliver triangles.
    #[test]
    fn perturbed_meshes_keep_the_laplacian_properties(seed in 0u64..1000, amp in 0.0f64..0.45, which in 0usize..3) {
        let base = match which {
            0 => icosphere(1),
            1 => torus(1.5, 0.5, 9, 7).unwrap(),
            _ => grid(5, 4).unwrap(),
        };
        check_laplacian(&perturbed(&base, amp, seed).unwrap());
    }
}
