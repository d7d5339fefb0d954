//! The nested-dissection ordering of the eigensolver's Cholesky factor: it is a permutation on every
//! kind of pattern (meshes, a disconnected mesh, a clique, tiny and empty patterns), deterministic,
//! its factor holds no more entries than faer's AMD on icospheres (and at most twice as many on a
//! torus and a grid) and solves as accurately, and
//! the Lanczos solver over it still matches the dense reference on a disconnected mesh (which takes
//! the ordering's component-splitting branch).

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::perm::PermRef;
use faer::sparse::linalg::cholesky::{factorize_symbolic_cholesky, LltRef, SymmetricOrdering};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Par, Side};
use tofu_geometry::eigen::ordering::{inverse_permutation, nested_dissection, LEAF_SIZE};
use tofu_geometry::eigen::{dense_eigenpairs, lanczos_eigenpairs, EigenOptions};
use tofu_geometry::laplacian::{cotangent_stiffness, lumped_mass, MassKind};
use tofu_geometry::shapes::{grid, icosphere, perturbed, torus};
use tofu_geometry::TriMesh;

fn assert_permutation(order: &[usize], n: usize) {
    assert_eq!(order.len(), n);
    let mut seen = vec![false; n];
    for &v in order {
        assert!(v < n && !seen[v], "{v} repeated or out of range");
        seen[v] = true;
    }
    let inv = inverse_permutation(order);
    assert!((0..n).all(|p| inv[order[p]] == p));
}

/// `W + A` (positive definite), lower triangle.
fn shifted(mesh: &TriMesh) -> SparseColMat<usize, f64> {
    let w = cotangent_stiffness(mesh);
    let mass = lumped_mass(mesh, MassKind::Barycentric);
    let n = w.nrows();
    let mut t = Vec::new();
    for (j, &mj) in mass.iter().enumerate() {
        t.push(Triplet::new(j, j, mj));
        for (i, v) in w.row_idx_of_col(j).zip(w.val_of_col(j).iter()) {
            if i >= j {
                t.push(Triplet::new(i, j, *v));
            }
        }
    }
    SparseColMat::try_new_from_triplets(n, n, &t).unwrap()
}

/// Stored factor entries under an ordering, and the relative residual `||M x - b|| / ||b||` of a
/// solve with 3 right-hand sides.
fn factor_and_solve(
    m: &SparseColMat<usize, f64>,
    ord: SymmetricOrdering<'_, usize>,
) -> (usize, f64) {
    let n = m.nrows();
    let symbolic =
        factorize_symbolic_cholesky(m.symbolic(), Side::Lower, ord, Default::default()).unwrap();
    let mut values = vec![0.0; symbolic.len_val()];
    let mut buf =
        MemBuffer::new(symbolic.factorize_numeric_llt_scratch::<f64>(Par::Seq, Default::default()));
    symbolic
        .factorize_numeric_llt(
            &mut values,
            m.as_ref(),
            Side::Lower,
            Default::default(),
            Par::Seq,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .unwrap();
    let b = Mat::from_fn(n, 3, |i, j| ((i * 7 + j * 5) % 11) as f64 - 5.0);
    let mut x = b.clone();
    let mut buf = MemBuffer::new(symbolic.solve_in_place_scratch::<f64>(3, Par::Seq));
    LltRef::new(&symbolic, &values).solve_in_place_with_conj(
        Conj::No,
        x.as_mut(),
        Par::Seq,
        MemStack::new(&mut buf),
    );
    // M x with M symmetric, lower triangle stored.
    let mut mx = Mat::<f64>::zeros(n, 3);
    for j in 0..n {
        for (i, v) in m.row_idx_of_col(j).zip(m.val_of_col(j).iter()) {
            for c in 0..3 {
                mx[(i, c)] += v * x[(j, c)];
                if i != j {
                    mx[(j, c)] += v * x[(i, c)];
                }
            }
        }
    }
    (symbolic.len_val(), (&mx - &b).norm_l2() / b.norm_l2())
}

fn disjoint_union(a: &TriMesh, b: &TriMesh, offset: [f64; 3]) -> TriMesh {
    let mut v = a.vertices().to_vec();
    let na = v.len();
    v.extend(
        b.vertices()
            .iter()
            .map(|p| [p[0] + offset[0], p[1] + offset[1], p[2] + offset[2]]),
    );
    let mut f = a.faces().to_vec();
    f.extend(b.faces().iter().map(|t| [t[0] + na, t[1] + na, t[2] + na]));
    TriMesh::new(v, f).unwrap()
}

fn test_meshes() -> Vec<(&'static str, TriMesh)> {
    vec![
        ("icosphere(5)", icosphere(5)),
        (
            "perturbed torus",
            perturbed(&torus(1.0, 0.35, 96, 40).unwrap(), 0.01, 3).unwrap(),
        ),
        ("grid 120 x 90", grid(120, 90).unwrap()),
        (
            "two icospheres",
            disjoint_union(&icosphere(4), &icosphere(3), [3.0, 0.0, 0.0]),
        ),
    ]
}

#[test]
fn nested_dissection_is_a_deterministic_permutation() {
    for (name, mesh) in test_meshes() {
        let m = shifted(&mesh);
        let order = nested_dissection(m.symbolic());
        assert_permutation(&order, m.nrows());
        assert_eq!(order, nested_dissection(m.symbolic()), "{name}");
        // Storing both triangles gives the same order.
        let w = cotangent_stiffness(&mesh);
        assert_eq!(order, nested_dissection(w.symbolic()), "{name}");
    }
}

#[test]
fn nested_dissection_on_degenerate_patterns() {
    // Empty, one vertex, an isolated set larger than a leaf, a clique larger than a leaf, a path.
    let pattern = |n: usize, edges: &[(usize, usize)]| {
        let mut t: Vec<Triplet<usize, usize, f64>> =
            (0..n).map(|i| Triplet::new(i, i, 1.0)).collect();
        t.extend(
            edges
                .iter()
                .map(|&(i, j)| Triplet::new(i.max(j), i.min(j), 1.0)),
        );
        SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &t).unwrap()
    };
    for (n, edges) in [
        (0, vec![]),
        (1, vec![]),
        (3 * LEAF_SIZE, vec![]),
        (
            2 * LEAF_SIZE,
            (0..2 * LEAF_SIZE)
                .flat_map(|i| (0..i).map(move |j| (i, j)))
                .collect(),
        ),
        (1000, (1..1000).map(|i| (i - 1, i)).collect::<Vec<_>>()),
    ] {
        let m = pattern(n, &edges);
        assert_permutation(&nested_dissection(m.symbolic()), n);
    }
    // On a path, fill stays linear: separators of one vertex, at most one fill entry per vertex.
    let m = pattern(1000, &(1..1000).map(|i| (i - 1, i)).collect::<Vec<_>>());
    let fwd = nested_dissection(m.symbolic());
    let inv = inverse_permutation(&fwd);
    let symbolic = factorize_symbolic_cholesky(
        m.symbolic(),
        Side::Lower,
        SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, 1000)),
        Default::default(),
    )
    .unwrap();
    assert!(symbolic.len_val() <= 3 * 1000, "{}", symbolic.len_val());
}

#[test]
fn nested_dissection_fill_and_solves_against_amd() {
    for (name, mesh) in test_meshes() {
        let m = shifted(&mesh);
        let n = m.nrows();
        let fwd = nested_dissection(m.symbolic());
        let inv = inverse_permutation(&fwd);
        let (nd, nd_res) = factor_and_solve(
            &m,
            SymmetricOrdering::Custom(PermRef::new_checked(&fwd, &inv, n)),
        );
        let (amd, amd_res) = factor_and_solve(&m, SymmetricOrdering::Amd);
        // Level-structure separators beat AMD on (unions of) icospheres, not on every mesh: on the
        // torus and the grid they store 37 % and 22 % more (the eigensolver keeps the smaller).
        if name.contains("icosphere") {
            assert!(
                nd <= amd,
                "{name}: nested dissection {nd} entries, AMD {amd}"
            );
        } else {
            assert!(
                nd <= 2 * amd,
                "{name}: nested dissection {nd} entries, AMD {amd}"
            );
        }
        assert!(
            nd_res < 1e-12 && amd_res < 1e-12,
            "{name}: {nd_res:e} {amd_res:e}"
        );
    }
}

#[test]
fn lanczos_matches_dense_on_a_disconnected_mesh() {
    let mesh = disjoint_union(&icosphere(3), &icosphere(3), [4.0, 0.0, 0.0]);
    let w = cotangent_stiffness(&mesh);
    let mass = lumped_mass(&mesh, MassKind::Barycentric);
    let opts = EigenOptions::default();
    let k = 20;
    let (ld, _) = dense_eigenpairs(&w, &mass, k, &opts).unwrap();
    let (ll, vl) = lanczos_eigenpairs(&w, &mass, k, &opts).unwrap();
    for i in 0..k {
        assert!(
            (ll[i] - ld[i]).abs() <= 1e-8 * ld[i].abs().max(1.0),
            "eigenvalue {i}: lanczos {} dense {}",
            ll[i],
            ld[i]
        );
    }
    // Two components: two zero eigenvalues, each sphere's 1..3 spectrum twice.
    assert!(ll[0].abs() < 1e-8 && ll[1].abs() < 1e-8 && ll[2] > 1.0);
    let g = vl.transpose() * Mat::from_fn(vl.nrows(), k, |i, j| mass[i] * vl[(i, j)]);
    assert!((&g - Mat::<f64>::identity(k, k)).norm_max() < 1e-10);
}
