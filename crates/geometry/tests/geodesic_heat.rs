//! Heat-method geodesics held to exact distances (great circles, Euclidean on a plane), to a dense
//! textbook implementation, to Dijkstra / chord bounds, and to their own batched variants.

#![allow(clippy::needless_range_loop)] // dense textbook loops read best with indices

mod shared;
use shared::shared_data;

use proptest::prelude::*;
use std::collections::BinaryHeap;
use std::f64::consts::PI;
use tofu_geometry::geodesic::{geodesic_distances, HeatGeodesics, HeatOptions};
use tofu_geometry::laplacian::MassKind;
use tofu_geometry::shapes::{bumpy_sphere, grid, icosphere, perturbed};
use tofu_geometry::{GeometryError, TriMesh};

fn dist3(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn great_circle(a: [f64; 3], b: [f64; 3]) -> f64 {
    (a[0] * b[0] + a[1] * b[1] + a[2] * b[2])
        .clamp(-1.0, 1.0)
        .acos()
}

/// Mean and max relative error against great circles, over vertices at angle in
/// `[margin, pi - margin]` from the source.
fn sphere_errors(mesh: &TriMesh, d: &[f64], source: usize, margin: f64) -> (f64, f64) {
    let p = mesh.vertices()[source];
    let (mut sum, mut count, mut max) = (0.0, 0usize, 0.0f64);
    for (i, &v) in mesh.vertices().iter().enumerate() {
        let truth = great_circle(p, v);
        if truth > margin && truth < PI - margin {
            let r = (d[i] - truth).abs() / truth;
            sum += r;
            count += 1;
            max = max.max(r);
        }
    }
    (sum / count as f64, max)
}

/// Measured: subdivision 5 (10242 vertices), t = h^2, angles in [0.1, pi - 0.1]: mean relative
/// error 0.68%, max 6.3% (at the inner margin). With t = 2 h^2 the mean is 0.55%.
#[test]
fn sphere_matches_great_circles_within_one_percent() {
    let mesh = icosphere(5);
    let geo = HeatGeodesics::new(&mesh).unwrap();
    for source in [0, 1234, 10241] {
        let d = geo.distance_from(source).unwrap();
        let (mean, max) = sphere_errors(&mesh, &d, source, 0.1);
        eprintln!("icosphere(5) source {source}: mean relative error {mean:.4}, max {max:.4}");
        assert!(mean < 0.01, "mean relative error {mean}");
        assert!(max < 0.08, "max relative error {max}");
        // The antipode is about pi away (inscribed polyhedron: slightly less).
        let far = d.iter().cloned().fold(0.0, f64::max);
        assert!((far - PI).abs() < 0.03 * PI, "farthest {far}");
    }
}

#[test]
fn accuracy_improves_with_resolution_and_options_are_honoured() {
    let mut previous = f64::INFINITY;
    for s in [3, 4] {
        let mesh = icosphere(s);
        let d = geodesic_distances(&mesh, 0).unwrap();
        let (mean, _) = sphere_errors(&mesh, &d, 0, 0.3);
        assert!(mean < previous, "subdivision {s}: {mean} >= {previous}");
        previous = mean;
    }
    let mesh = icosphere(4);
    let h = mesh.mean_edge_length();
    let geo = HeatGeodesics::with_time_factor(&mesh, 2.0).unwrap();
    assert!((geo.time() - 2.0 * h * h).abs() < 1e-15);
    let voronoi = HeatGeodesics::with_options(
        &mesh,
        HeatOptions {
            time_factor: 1.0,
            mass: MassKind::VoronoiMixed,
        },
    )
    .unwrap();
    assert_eq!(voronoi.options().mass, MassKind::VoronoiMixed);
    let (mean, _) = sphere_errors(&mesh, &voronoi.distance_from(7).unwrap(), 7, 0.3);
    assert!(mean < 0.015, "{mean}");
}

/// A flat grid has Euclidean distances; boundaries (Neumann heat) cost a little accuracy.
/// Measured: 41 x 41 vertices (diagonals all one way), source at the centre, mean relative error
/// 1.8% beyond 3 edges.
#[test]
fn flat_grid_matches_euclidean_distance() {
    let mesh = grid(40, 40).unwrap();
    let centre = 20 * 41 + 20;
    let d = geodesic_distances(&mesh, centre).unwrap();
    let p = mesh.vertices()[centre];
    let (mut sum, mut count) = (0.0, 0);
    for (i, &v) in mesh.vertices().iter().enumerate() {
        let truth = dist3(p, v);
        if truth > 3.0 / 40.0 {
            sum += (d[i] - truth).abs() / truth;
            count += 1;
        }
    }
    let mean = sum / count as f64;
    eprintln!("grid 40x40: mean relative error {mean:.4}");
    assert!(mean < 0.03, "{mean}");
}

#[test]
fn zero_at_source_nonnegative_symmetric_and_triangle_inequality() {
    let mesh = bumpy_sphere(4, 5, 3);
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let h = mesh.mean_edge_length();
    let picks = [0usize, 17, 500, 1200, 2561];
    let fields = geo.distances_from(&picks).unwrap();
    for (k, f) in fields.iter().enumerate() {
        assert_eq!(f.len(), mesh.n_vertices());
        assert_eq!(f[picks[k]], 0.0);
        assert!(f.iter().all(|&x| x >= 0.0 && x.is_finite()));
    }
    for a in 0..picks.len() {
        for b in 0..picks.len() {
            let (dab, dba) = (fields[a][picks[b]], fields[b][picks[a]]);
            assert!(
                (dab - dba).abs() <= 0.02 * dab.max(dba) + h,
                "d({a},{b}) = {dab} vs {dba}"
            );
            for c in 0..picks.len() {
                let direct = fields[a][picks[c]];
                let via = dab + fields[b][picks[c]];
                assert!(direct <= 1.02 * via + h, "{a}->{c}: {direct} > {via}");
            }
        }
    }
}

#[test]
fn bad_arguments_are_errors() {
    let mesh = icosphere(1);
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let n = mesh.n_vertices();
    assert!(matches!(
        geo.distance_from(n),
        Err(GeometryError::InvalidArgument(_))
    ));
    assert!(geo.distances_from(&[0, n + 5]).is_err());
    assert!(geo.distances_between(&[(0, 1), (n, 0)]).is_err());
    assert!(geodesic_distances(&mesh, n).is_err());
    for m in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(HeatGeodesics::with_time_factor(&mesh, m).is_err());
    }
    assert!(geo.distances_from(&[]).unwrap().is_empty());
    assert!(geo.distances_between(&[]).unwrap().is_empty());
}

#[test]
fn components_are_infinitely_far_and_isolated_vertices_are_handled() {
    // Two spheres, far apart, plus an unreferenced vertex and a degenerate face.
    let a = icosphere(2);
    let na = a.n_vertices();
    let mut v: Vec<[f64; 3]> = a.vertices().to_vec();
    v.extend(a.vertices().iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    v.push([10.0, 0.0, 0.0]);
    let mut f: Vec<[usize; 3]> = a.faces().to_vec();
    f.extend(a.faces().iter().map(|t| t.map(|i| i + na)));
    f.push([2 * na, 2 * na, 0]);
    let mesh = TriMesh::new(v, f).unwrap();
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let d0 = geo.distance_from(3).unwrap();
    let d1 = geo.distance_from(na + 3).unwrap();
    let single = geodesic_distances(&a, 3).unwrap();
    for i in 0..na {
        assert!(d0[i].is_finite() && d0[na + i].is_infinite());
        assert!(d1[na + i].is_finite() && d1[i].is_infinite());
        // Each component alone gives the same field as the lone sphere.
        assert!((d0[i] - single[i]).abs() < 1e-9);
        assert!((d1[na + i] - single[i]).abs() < 1e-9);
    }
    assert!(d0[2 * na].is_infinite());
    let lone = geo.distance_from(2 * na).unwrap();
    assert_eq!(lone[2 * na], 0.0);
    assert!(lone[..2 * na].iter().all(|x| x.is_infinite()));
}

#[test]
fn batched_queries_match_single_sources() {
    let mesh = perturbed(&icosphere(3), 0.2, 9).unwrap();
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let n = mesh.n_vertices();
    let sources: Vec<usize> = (0..n).step_by(23).collect();
    let fields = geo.distances_from(&sources).unwrap();
    for (k, &s) in sources.iter().enumerate() {
        let single = geo.distance_from(s).unwrap();
        for i in 0..n {
            assert!((fields[k][i] - single[i]).abs() <= 1e-12 * (1.0 + single[i]));
        }
    }
    // distances_between: more distinct first vertices than second ones -> fields from the second.
    let pairs: Vec<(usize, usize)> = (0..n).map(|i| (i, sources[i % 3])).collect();
    let got = geo.distances_between(&pairs).unwrap();
    for (k, &(a, b)) in pairs.iter().enumerate() {
        let j = sources.iter().position(|&s| s == b).unwrap();
        assert!((got[k] - fields[j][a]).abs() <= 1e-12 * (1.0 + got[k]));
    }
    // ... and from the first when they have fewer distinct vertices.
    let flipped: Vec<(usize, usize)> = pairs.iter().map(|&(a, b)| (b, a)).collect();
    let again = geo.distances_between(&flipped).unwrap();
    for k in 0..n {
        assert!((again[k] - got[k]).abs() <= 1e-12 * (1.0 + got[k]));
    }
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let mesh = perturbed(&icosphere(3), 0.2, 4).unwrap();
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let sources: Vec<usize> = (0..mesh.n_vertices()).step_by(7).collect();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| geo.distances_from(&sources).unwrap())
    };
    assert_eq!(run(1), run(2));
    assert_eq!(run(2), run(3));
}

// ---------------------------------------------------------------------------------------------
// A dense textbook implementation: explicit angles, Crane et al.'s cotangent divergence formula,
// Gaussian elimination with the source row and column removed for the Poisson step.
// ---------------------------------------------------------------------------------------------

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
fn angle(a: [f64; 3], b: [f64; 3]) -> f64 {
    (dot(a, b) / (dot(a, a).sqrt() * dot(b, b).sqrt()))
        .clamp(-1.0, 1.0)
        .acos()
}

/// Solve `m x = b` by Gaussian elimination with partial pivoting.
fn gauss(mut m: Vec<Vec<f64>>, mut b: Vec<f64>) -> Vec<f64> {
    let n = b.len();
    for c in 0..n {
        let p = (c..n)
            .max_by(|&i, &j| m[i][c].abs().total_cmp(&m[j][c].abs()))
            .unwrap();
        m.swap(c, p);
        b.swap(c, p);
        for r in c + 1..n {
            let f = m[r][c] / m[c][c];
            for k in c..n {
                m[r][k] -= f * m[c][k];
            }
            b[r] -= f * b[c];
        }
    }
    let mut x = vec![0.0; n];
    for r in (0..n).rev() {
        let s: f64 = (r + 1..n).map(|k| m[r][k] * x[k]).sum();
        x[r] = (b[r] - s) / m[r][r];
    }
    x
}

fn dense_heat_method(mesh: &TriMesh, source: usize) -> Vec<f64> {
    let n = mesh.n_vertices();
    let p = mesh.vertices();
    let t = mesh.mean_edge_length().powi(2);
    // Laplacian L (negative semi-definite, L_ij = (cot a + cot b) / 2) and barycentric mass.
    let mut lap = vec![vec![0.0; n]; n];
    let mut mass = vec![0.0; n];
    for f in mesh.faces() {
        let area = dot(
            cross(sub(p[f[1]], p[f[0]]), sub(p[f[2]], p[f[0]])),
            cross(sub(p[f[1]], p[f[0]]), sub(p[f[2]], p[f[0]])),
        )
        .sqrt()
            / 2.0;
        for c in 0..3 {
            let (i, j, k) = (f[c], f[(c + 1) % 3], f[(c + 2) % 3]);
            mass[i] += area / 3.0;
            // The angle at k is opposite edge ij.
            let w = 0.5 / angle(sub(p[i], p[k]), sub(p[j], p[k])).tan();
            lap[i][j] += w;
            lap[j][i] += w;
            lap[i][i] -= w;
            lap[j][j] -= w;
        }
    }
    // (A - t L) u = delta_s.
    let heat: Vec<Vec<f64>> = (0..n)
        .map(|i| {
            (0..n)
                .map(|j| (if i == j { mass[i] } else { 0.0 }) - t * lap[i][j])
                .collect()
        })
        .collect();
    let mut delta = vec![0.0; n];
    delta[source] = 1.0;
    let u = gauss(heat, delta);
    // Per face: grad u = 1/(2A) sum_i u_i (N x e_i); X = -grad u / |grad u|; Crane's divergence
    // div_i = 1/2 sum_f (cot th1 (e1 . X) + cot th2 (e2 . X)), e1, e2 the edges leaving i.
    let mut div = vec![0.0; n];
    for f in mesh.faces() {
        let q = f.map(|i| p[i]);
        let nrm = cross(sub(q[1], q[0]), sub(q[2], q[0]));
        let l = dot(nrm, nrm).sqrt();
        let nu = [nrm[0] / l, nrm[1] / l, nrm[2] / l];
        let mut g = [0.0; 3];
        for c in 0..3 {
            let e = sub(q[(c + 2) % 3], q[(c + 1) % 3]);
            let ne = cross(nu, e);
            for d in 0..3 {
                g[d] += u[f[c]] * ne[d] / l;
            }
        }
        let gl = dot(g, g).sqrt();
        let x = [-g[0] / gl, -g[1] / gl, -g[2] / gl];
        for c in 0..3 {
            let (a, b) = ((c + 1) % 3, (c + 2) % 3);
            let e1 = sub(q[a], q[c]);
            let e2 = sub(q[b], q[c]);
            // th1 is opposite e1 (at b), th2 opposite e2 (at a).
            let th1 = angle(sub(q[c], q[b]), sub(q[a], q[b]));
            let th2 = angle(sub(q[c], q[a]), sub(q[b], q[a]));
            div[f[c]] += 0.5 * (dot(e1, x) / th1.tan() + dot(e2, x) / th2.tan());
        }
    }
    // L phi = div with phi(source) = 0: drop the source's row and column.
    let keep: Vec<usize> = (0..n).filter(|&i| i != source).collect();
    let m: Vec<Vec<f64>> = keep
        .iter()
        .map(|&i| keep.iter().map(|&j| lap[i][j]).collect())
        .collect();
    let rhs: Vec<f64> = keep.iter().map(|&i| div[i]).collect();
    let x = gauss(m, rhs);
    let mut phi = vec![0.0; n];
    for (k, &i) in keep.iter().enumerate() {
        phi[i] = x[k].max(0.0);
    }
    phi
}

/// Dijkstra on the edge graph: an upper bound of the exact polyhedral geodesic distance.
fn dijkstra(mesh: &TriMesh, source: usize) -> Vec<f64> {
    let n = mesh.n_vertices();
    let mut adj = vec![Vec::new(); n];
    for [a, b] in mesh.edges() {
        let l = dist3(mesh.vertices()[a], mesh.vertices()[b]);
        adj[a].push((b, l));
        adj[b].push((a, l));
    }
    #[derive(PartialEq)]
    struct Item(f64, usize);
    impl Eq for Item {}
    impl PartialOrd for Item {
        fn partial_cmp(&self, o: &Self) -> Option<std::cmp::Ordering> {
            Some(self.cmp(o))
        }
    }
    impl Ord for Item {
        fn cmp(&self, o: &Self) -> std::cmp::Ordering {
            o.0.total_cmp(&self.0)
        }
    }
    let mut d = vec![f64::INFINITY; n];
    d[source] = 0.0;
    let mut heap = BinaryHeap::from([Item(0.0, source)]);
    while let Some(Item(dv, v)) = heap.pop() {
        if dv > d[v] {
            continue;
        }
        for &(w, l) in &adj[v] {
            if dv + l < d[w] {
                d[w] = dv + l;
                heap.push(Item(dv + l, w));
            }
        }
    }
    d
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(12))]

    /// The sparse, pinned, hat-gradient implementation equals the dense textbook one.
    #[test]
    fn sparse_equals_dense_textbook(seed in 0u64..1000, source in 0usize..42) {
        let mesh = perturbed(&icosphere(1), 0.25, seed).unwrap();
        let fast = HeatGeodesics::new(&mesh).unwrap().distance_from(source).unwrap();
        let slow = dense_heat_method(&mesh, source);
        for i in 0..mesh.n_vertices() {
            prop_assert!((fast[i] - slow[i]).abs() < 1e-9 * (1.0 + slow[i]),
                "vertex {i}: {} vs {}", fast[i], slow[i]);
        }
    }

    /// Chord <= geodesic <= Dijkstra, loosely (the heat method is an approximation), beyond the
    /// fourth ring around the source (the heat method smooths the cone at the source).
    #[test]
    fn between_chord_and_dijkstra(seed in 0u64..1000, source in 0usize..642) {
        let mesh = perturbed(&icosphere(3), 0.2, seed).unwrap();
        let d = HeatGeodesics::new(&mesh).unwrap().distance_from(source).unwrap();
        let upper = dijkstra(&mesh, source);
        let h = mesh.mean_edge_length();
        let p = mesh.vertices()[source];
        for i in 0..mesh.n_vertices() {
            let chord = dist3(p, mesh.vertices()[i]);
            if chord > 4.0 * h {
                prop_assert!(d[i] >= 0.95 * chord, "vertex {i}: {} < chord {chord}", d[i]);
                prop_assert!(d[i] <= 1.03 * upper[i], "vertex {i}: {} > dijkstra {}", d[i], upper[i]);
            }
        }
    }
}

/// Real data (run with `cargo test -p tofu-geometry --test geodesic_heat -- --ignored`): on FAUST
/// `tr_reg_000` every distance is finite and d(a, b) ~ d(b, a) within 2%. Beyond 4 mean edge
/// lengths from 5 sources, measured: `d / dijkstra` has mean 0.944-0.970 (Dijkstra on edges
/// overestimates by a few percent) and max 0.98-1.16, `d / chord` has min 0.855-1.017. The
/// extremes are the heat method's own error where the mesh is much finer or coarser than its mean
/// edge length (which sets t); potpourri3d gives the same values to 0.4% (`bench/geodesic.py`).
#[test]
#[ignore = "reads ../shared/data/faust/tr_reg_000.ply"]
fn faust_distances_are_consistent() {
    let path = &shared_data("faust/tr_reg_000.ply");
    if !path.exists() {
        eprintln!("{} is absent: nothing checked", path.display());
        return;
    }
    let mesh = tofu_geometry::io::read_mesh(path).unwrap();
    let geo = HeatGeodesics::new(&mesh).unwrap();
    let h = mesh.mean_edge_length();
    let sources = [0usize, 1000, 3000, 5000, 6889];
    let fields = geo.distances_from(&sources).unwrap();
    for (k, &s) in sources.iter().enumerate() {
        let upper = dijkstra(&mesh, s);
        let p = mesh.vertices()[s];
        let (mut low, mut high, mut sum, mut count) = (f64::INFINITY, 0.0f64, 0.0, 0);
        for (i, &d) in fields[k].iter().enumerate() {
            assert!(d.is_finite());
            let chord = dist3(p, mesh.vertices()[i]);
            if chord > 4.0 * h {
                low = low.min(d / chord);
                high = high.max(d / upper[i]);
                sum += d / upper[i];
                count += 1;
            }
        }
        let mean = sum / count as f64;
        eprintln!("source {s}: min d / chord {low:.3}, d / dijkstra mean {mean:.3} max {high:.3}");
        assert!(low > 0.85 && high < 1.25, "source {s}: {low} {high}");
        assert!(
            mean > 0.9 && mean < 1.0,
            "source {s}: mean d / dijkstra {mean}"
        );
        for (j, &t) in sources.iter().enumerate() {
            let (a, b) = (fields[k][t], fields[j][s]);
            assert!(
                (a - b).abs() <= 0.02 * a.max(b) + h,
                "{s}<->{t}: {a} vs {b}"
            );
        }
    }
}
