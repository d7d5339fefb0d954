//! HKS, WKS and wave kernel maps against direct evaluations of their formulas; the UnitArea scaling
//! against the descriptor of the actually rescaled mesh; the bumpy sphere's HKS maxima.

use faer::Mat;
use tofu_geometry::descriptors::{
    hks, hks_log_times, normalize_columns, wave_kernel_map, wks, Scaling, WksGrid,
};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::shapes::{bump_centres, bumpy_sphere, perturbed, torus, BUMP_WIDTH};

fn basis_of(mesh: &tofu_geometry::TriMesh, k: usize) -> Eigenbasis {
    laplace_beltrami_basis(mesh, k, &EigenOptions::default()).unwrap()
}

fn small_basis() -> Eigenbasis {
    basis_of(
        &perturbed(&torus(2.0, 0.7, 20, 12).unwrap(), 0.2, 5).unwrap(),
        30,
    )
}

#[test]
fn hks_is_the_formula() {
    let b = small_basis();
    let times = hks_log_times(&b, 5).unwrap();
    let lmax = b.eigenvalues[29];
    assert!((times[0] - 4.0 * 10f64.ln() / lmax).abs() < 1e-12 * times[0]);
    assert!((times[4] - 4.0 * 10f64.ln() / b.eigenvalues[1]).abs() < 1e-12 * times[4]);
    assert!(times.windows(2).all(|w| w[0] < w[1]));
    let h = hks(&b, &times, Scaling::AsIs).unwrap();
    assert_eq!((h.nrows(), h.ncols()), (b.n(), 5));
    for x in (0..b.n()).step_by(17) {
        for (t, &time) in times.iter().enumerate() {
            let direct: f64 = (0..b.k())
                .map(|i| (-b.eigenvalues[i] * time).exp() * b.vectors[(x, i)].powi(2))
                .sum();
            assert!((h[(x, t)] - direct).abs() <= 1e-13 * direct);
        }
    }
}

#[test]
fn wks_and_wave_kernel_map_are_the_formulas() {
    let b = small_basis();
    let (m, w) = (12usize, 7.0);
    let d = wks(&b, m, w).unwrap();
    let wkm = wave_kernel_map(&b, 31, m, w).unwrap();
    let logs: Vec<f64> = b.eigenvalues[1..].iter().map(|l| l.ln()).collect();
    let (e0, e1) = (logs[0], *logs.last().unwrap());
    let sigma = w * (e1 - e0) / m as f64;
    for j in 0..m {
        let e = e0 + (e1 - e0) * j as f64 / (m - 1) as f64;
        let g: Vec<f64> = logs
            .iter()
            .map(|l| (-(e - l).powi(2) / (2.0 * sigma * sigma)).exp())
            .collect();
        let c = 1.0 / g.iter().sum::<f64>();
        for x in (0..b.n()).step_by(13) {
            let direct: f64 = c
                * (1..b.k())
                    .map(|i| b.vectors[(x, i)].powi(2) * g[i - 1])
                    .sum::<f64>();
            assert!((d[(x, j)] - direct).abs() <= 1e-12 * direct.abs().max(1e-300));
            let direct_map: f64 = c
                * (1..b.k())
                    .map(|i| b.vectors[(x, i)] * b.vectors[(31, i)] * g[i - 1])
                    .sum::<f64>();
            assert!((wkm[(x, j)] - direct_map).abs() <= 1e-12 * d.norm_max());
        }
    }
}

#[test]
fn unit_area_scaling_is_the_descriptor_of_the_rescaled_mesh() {
    let mesh = bumpy_sphere(3, 3, 9).scaled(2.7);
    let b = basis_of(&mesh, 40);
    let s = b.area();
    let unit = basis_of(&mesh.scaled(1.0 / s.sqrt()), 40);
    assert!((unit.area() - 1.0).abs() < 1e-12);
    let times = [0.001, 0.01, 0.1];
    let ours = hks(&b, &times, Scaling::UnitArea).unwrap();
    let rescaled = hks(&unit, &times, Scaling::AsIs).unwrap();
    let err = (&ours - &rescaled).norm_max();
    assert!(err <= 1e-8 * rescaled.norm_max(), "error {err}");
    // UnitArea on a unit-area mesh changes nothing.
    let again = hks(&unit, &times, Scaling::UnitArea).unwrap();
    assert!((&again - &rescaled).norm_max() <= 1e-12 * rescaled.norm_max());
}

#[test]
fn bumpy_sphere_hks_peaks_at_its_bumps() {
    let (s, n_bumps, seed) = (4usize, 4usize, 3u64);
    let mesh = bumpy_sphere(s, n_bumps, seed);
    let b = basis_of(&mesh, 60);
    let h = hks(&b, &[0.002], Scaling::UnitArea).unwrap();
    let n = mesh.n_vertices();
    let mut neighbours = vec![Vec::new(); n];
    for [a, c] in mesh.edges() {
        neighbours[a].push(c);
        neighbours[c].push(a);
    }
    let maxima: Vec<usize> = (0..n)
        .filter(|&v| neighbours[v].iter().all(|&u| h[(v, 0)] > h[(u, 0)]))
        .collect();
    let mut by_value = maxima.clone();
    by_value.sort_by(|&a, &c| h[(c, 0)].total_cmp(&h[(a, 0)]));
    let centres = bump_centres(n_bumps, seed);
    let unit = |v: usize| {
        let p = mesh.vertices()[v];
        let l = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        [p[0] / l, p[1] / l, p[2] / l]
    };
    // The n_bumps largest maxima are the bump tops, one per bump, the higher bump the higher value.
    let mut found = Vec::new();
    for &v in &by_value[..n_bumps] {
        let u = unit(v);
        let (bump, angle) = centres
            .iter()
            .enumerate()
            .map(|(i, (d, _))| {
                (
                    i,
                    (u[0] * d[0] + u[1] * d[1] + u[2] * d[2])
                        .clamp(-1.0, 1.0)
                        .acos(),
                )
            })
            .min_by(|a, c| a.1.total_cmp(&c.1))
            .unwrap();
        assert!(
            angle < 0.5 * BUMP_WIDTH,
            "maximum at vertex {v} is {angle} rad from bump {bump}"
        );
        found.push(bump);
    }
    let mut sorted = found.clone();
    sorted.sort();
    sorted.dedup();
    assert_eq!(sorted.len(), n_bumps, "maxima {found:?}");
    // Heights grow with the bump index; a higher, equally wide bump is more curved.
    assert!(found.windows(2).all(|w| w[0] > w[1]), "order {found:?}");
}

#[test]
fn bad_arguments_are_errors() {
    let b = small_basis();
    assert!(hks(&b, &[], Scaling::AsIs).is_err());
    assert!(hks(&b, &[0.1, -1.0], Scaling::AsIs).is_err());
    assert!(hks(&b, &[f64::NAN], Scaling::AsIs).is_err());
    assert!(hks_log_times(&b, 0).is_err());
    assert!(wks(&b, 0, 7.0).is_err());
    assert!(wks(&b, 10, 0.0).is_err());
    assert!(wave_kernel_map(&b, b.n(), 10, 7.0).is_err());
    let one = b.truncated(1).unwrap();
    assert!(wks(&one, 10, 7.0).is_err() && hks_log_times(&one, 3).is_err());
    let mut d = Mat::<f64>::zeros(3, 2);
    assert!(normalize_columns(&mut d, &b.mass).is_err());
}

#[test]
fn normalised_columns_have_unit_mass_norm() {
    let b = small_basis();
    let mut d = wks(&b, 8, 7.0).unwrap();
    normalize_columns(&mut d, &b.mass).unwrap();
    for c in 0..d.ncols() {
        let nrm: f64 = (0..d.nrows()).map(|x| b.mass[x] * d[(x, c)].powi(2)).sum();
        assert!((nrm - 1.0).abs() < 1e-12);
    }
}

#[test]
fn wks_grids_full_and_shrunk() {
    use tofu_geometry::descriptors::{
        wave_kernel_map, wave_kernel_map_on_grid, wks, wks_on_grid, WksGrid,
    };
    let mesh = tofu_geometry::shapes::bumpy_sphere(2, 3, 5);
    let basis =
        tofu_geometry::eigen::laplace_beltrami_basis(&mesh, 30, &Default::default()).unwrap();
    let full = WksGrid::full(&basis, 20, 7.0).unwrap();
    let shrunk = WksGrid::shrunk(&basis, 20, 7.0).unwrap();
    let (e_min, e_max) = (basis.eigenvalues[1].ln(), basis.eigenvalues[29].ln());
    let sigma = 7.0 * (e_max - e_min) / 20.0;
    assert!((full.sigma - sigma).abs() < 1e-12 && (shrunk.sigma - sigma).abs() < 1e-12);
    assert!((full.energies[0] - e_min).abs() < 1e-12 && (full.energies[19] - e_max).abs() < 1e-12);
    // pyFM's auto_WKS: bounds moved in by 2 sigma each; with w = 7 and 20 energies they cross.
    assert!((shrunk.energies[0] - (e_min + 2.0 * sigma)).abs() < 1e-12);
    assert!((shrunk.energies[19] - (e_max - 2.0 * sigma)).abs() < 1e-12);
    assert!(shrunk.energies[0] > shrunk.energies[19]);
    // The grid functions agree with the fixed-grid ones.
    let a = wks(&basis, 20, 7.0).unwrap();
    let b = wks_on_grid(&basis, &full);
    let c = wave_kernel_map(&basis, 4, 20, 7.0).unwrap();
    let d = wave_kernel_map_on_grid(&basis, 4, &full).unwrap();
    for i in 0..a.nrows() {
        for j in 0..a.ncols() {
            assert_eq!(a[(i, j)], b[(i, j)]);
            assert_eq!(c[(i, j)], d[(i, j)]);
        }
    }
    assert!(wave_kernel_map_on_grid(&basis, mesh.n_vertices(), &full).is_err());
}

/// At very large times the HKS of the unit-area shape tends to `phi_0^2 S = 1`, even when the
/// constant mode's eigenvalue comes out of the solver slightly off zero (issue 15: -4.4e-15 at
/// t = 1e16 gave values around 4e33; a positive one gave 1e-156).
#[test]
fn hks_at_huge_times_is_bounded_by_one_on_unit_area() {
    for l0 in [-4.4e-15, 0.0, 4.4e-15] {
        let mut b = small_basis();
        b.eigenvalues[0] = l0 / b.area();
        let h = hks(&b, &[1e16], Scaling::UnitArea).unwrap();
        for x in 0..h.nrows() {
            let v = h[(x, 0)];
            assert!(
                v.is_finite() && (v - 1.0).abs() < 1e-6,
                "{l0}: vertex {x}: {v}"
            );
        }
    }
}

/// A WKS whose `n x energies` matrix could not be allocated is refused up front (issue 15:
/// `--wks 100000000` grew by 200 MB/s until it aborted).
#[test]
fn a_wks_too_large_to_allocate_is_an_error() {
    let b = small_basis();
    let e = WksGrid::shrunk(&b, 100_000_000, 7.0)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("100000000 energies") && e.contains("fewer"),
        "{e}"
    );
}

/// A bandwidth whose square underflows or overflows is refused naming it (issue 15: `tofu match
/// --sigma-factor 5e-324` failed on "descriptors.d1[0, 0] = NaN is not finite"), and a tiny one
/// that is still in range gives the limit of the Gaussian weights — each energy's nearest
/// eigenvalue — instead of 0 / 0.
#[test]
fn wks_bandwidths_at_the_edges_give_numbers_or_errors() {
    let b = small_basis();
    for w in [5e-324, 1e-200, 1e300] {
        for grid in [WksGrid::full(&b, 10, w), WksGrid::shrunk(&b, 10, w)] {
            let e = grid.unwrap_err().to_string();
            assert!(e.contains("sigma") && e.contains(&format!("{w:e}")), "{e}");
        }
    }
    // sigma about 1e-100: every exp(-d^2 / (2 sigma^2)) underflows to 0.
    let d = wks(&b, 6, 1e-100).unwrap();
    let first = 1;
    let grid = WksGrid::full(&b, 6, 1e-100).unwrap();
    for (j, &e) in grid.energies.iter().enumerate() {
        let nearest = (first..b.k())
            .min_by(|&i, &k| {
                let (di, dk) = (
                    (e - b.eigenvalues[i].ln()).abs(),
                    (e - b.eigenvalues[k].ln()).abs(),
                );
                di.total_cmp(&dk)
            })
            .unwrap();
        for x in 0..d.nrows() {
            let want = b.vectors[(x, nearest)].powi(2);
            assert!(
                d[(x, j)].is_finite() && (d[(x, j)] - want).abs() <= 1e-12 * want.max(1.0),
                "energy {j}, vertex {x}: {} against {want}",
                d[(x, j)]
            );
        }
    }
}
