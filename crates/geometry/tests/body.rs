//! The articulated body generator: topology, exact mirror symmetry, ground truth, near-isometry of
//! poses (edge lengths, geodesics, Laplace-Beltrami spectra), determinism, remeshing, triangle
//! quality. Figures printed with `cargo test -p tofu-geometry --test body -- --nocapture`.

use std::collections::HashSet;
use std::sync::OnceLock;
use tofu_geometry::body::{
    body_pair, Body, BodyPair, BodyPairOptions, Bone, CageLayout, Physique, Pose, Resolution,
    N_BONES,
};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions};
use tofu_geometry::geodesic::HeatGeodesics;
use tofu_geometry::validate::validate;
use tofu_geometry::{GeometryError, TriMesh};

fn standard() -> &'static Body {
    static B: OnceLock<Body> = OnceLock::new();
    B.get_or_init(|| Body::standard().unwrap())
}

fn default_pair() -> &'static BodyPair {
    static P: OnceLock<BodyPair> = OnceLock::new();
    P.get_or_init(|| body_pair(&BodyPairOptions::default()).unwrap())
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn sorted_faces(m: &TriMesh, map: &[usize]) -> HashSet<[usize; 3]> {
    m.faces()
        .iter()
        .map(|f| {
            let mut g = f.map(|v| map[v]);
            g.sort_unstable();
            g
        })
        .collect()
}

/// The relative edge-length changes `|l2 / l1 - 1|` of every edge of `a`, `b` with the same faces.
fn edge_distortion(a: &TriMesh, b: &TriMesh) -> Vec<f64> {
    a.edges()
        .iter()
        .map(|&[i, j]| {
            let l1 = dist(a.vertices()[i], a.vertices()[j]);
            let l2 = dist(b.vertices()[i], b.vertices()[j]);
            (l2 / l1 - 1.0).abs()
        })
        .collect()
}

fn min_angle_deg(m: &TriMesh) -> f64 {
    let p = m.vertices();
    let mut best = f64::INFINITY;
    for f in m.faces() {
        for i in 0..3 {
            let (a, b, c) = (p[f[i]], p[f[(i + 1) % 3]], p[f[(i + 2) % 3]]);
            let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
            let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
            let cos = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (dist(a, b) * dist(a, c));
            best = best.min(cos.clamp(-1.0, 1.0).acos().to_degrees());
        }
    }
    best
}

#[test]
fn pair_shapes_are_clean_closed_spheres_with_enough_vertices() {
    let p = default_pair();
    for m in [&p.shape1, &p.shape2] {
        let r = validate(m);
        assert!(r.is_clean(), "{r}");
        assert_eq!(r.n_components, 1);
        assert_eq!(r.euler_characteristic, 2);
        assert_eq!(r.n_boundary_edges, 0);
        assert!(m.n_vertices() >= 5000, "{} vertices", m.n_vertices());
    }
}

#[test]
fn documented_sizes_and_clean_meshes_at_every_resolution_and_cage() {
    let expected = [
        (Resolution::Low, CageLayout::Standard, 1682),
        (Resolution::Medium, CageLayout::Standard, 6722),
        (Resolution::High, CageLayout::Standard, 26882),
        (Resolution::Low, CageLayout::Alternate, 1450),
        (Resolution::Medium, CageLayout::Alternate, 5794),
        (Resolution::High, CageLayout::Alternate, 23170),
    ];
    for (res, layout, n) in expected {
        let b = Body::new(&Physique::default(), res, layout).unwrap();
        assert_eq!(b.n_vertices(), n, "{res:?} {layout:?}");
        assert_eq!(b.rest().n_faces(), 2 * n - 4);
        let r = validate(b.rest());
        assert!(
            r.is_clean() && r.euler_characteristic == 2,
            "{res:?} {layout:?}: {r}"
        );
        let a = min_angle_deg(b.rest());
        println!(
            "{res:?} {layout:?}: {n} vertices, min angle {a:.2} deg, mean edge {:.4}",
            b.rest().mean_edge_length()
        );
        // Measured: 22.48, 21.10, 20.89 (standard Low, Medium, High), 19.63, 19.82, 19.39
        // (alternate).
        assert!(a > 19.0, "{res:?} {layout:?}: min angle {a}");
    }
}

#[test]
fn sym_is_an_exact_mirror_involution_mapping_faces_to_faces() {
    for b in [
        standard().clone(),
        Body::new(&Physique::stocky(), Resolution::Low, CageLayout::Alternate).unwrap(),
    ] {
        let sym = b.sym();
        let v = b.rest().vertices();
        assert_eq!(sym.len(), v.len());
        let mut on_plane = 0;
        for i in 0..v.len() {
            assert_eq!(sym[sym[i]], i, "not an involution at {i}");
            let m = v[sym[i]];
            assert_eq!(
                [-m[0], m[1], m[2]],
                v[i],
                "vertex {i} is not mirrored exactly"
            );
            if sym[i] == i {
                assert_eq!(v[i][0], 0.0);
                on_plane += 1;
            }
        }
        assert!(on_plane > 0 && on_plane < v.len() / 10);
        let identity: Vec<usize> = (0..v.len()).collect();
        assert_eq!(
            sorted_faces(b.rest(), sym),
            sorted_faces(b.rest(), &identity)
        );
        // The mirror reverses orientation: face (a, b, c) maps to a face traversing (sa, sc, sb).
        let directed: HashSet<(usize, usize)> = b
            .rest()
            .faces()
            .iter()
            .flat_map(|f| [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])])
            .collect();
        for f in b.rest().faces() {
            assert!(directed.contains(&(sym[f[1]], sym[f[0]])));
        }
    }
}

#[test]
fn skinning_weights_are_a_partition_of_unity_and_rest_is_rest() {
    let b = standard();
    for w in b.weights() {
        assert!(w.iter().all(|&x| (0.0..=1.0 + 1e-12).contains(&x)));
        assert!((w.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    }
    // Every bone dominates somewhere (the upper arms are short: their largest weight is 0.95).
    for bone in Bone::ALL {
        let max = b
            .weights()
            .iter()
            .map(|w| w[bone as usize])
            .fold(0.0, f64::max);
        assert!(max > 0.9, "{bone:?}: largest weight {max}");
    }
    // Posing in the rest pose is exact (identity dual quaternions), so the pair's shape 1 in the
    // rest pose keeps the exact mirror symmetry.
    assert_eq!(&b.posed(&Pose::rest()).unwrap(), b.rest());
    let parts = b.parts();
    for v in 0..b.n_vertices() {
        assert_eq!(parts[b.sym()[v]], parts[v].mirror());
        let w = b.weights()[v];
        assert!(w.iter().all(|&x| x <= w[parts[v] as usize]));
    }
    let p = default_pair();
    for (i, &j) in p.gt_21.iter().enumerate() {
        assert_eq!(p.parts2[i], p.parts1[j]);
    }
    assert_eq!(p.parts1, parts);
}

#[test]
fn mirrored_pose_gives_the_mirror_image() {
    let b = standard();
    for pose in [Pose::walking(), Pose::waving(), Pose::random(11)] {
        let m = b.posed(&pose).unwrap();
        let mm = b.posed(&pose.mirrored()).unwrap();
        for v in 0..b.n_vertices() {
            let p = m.vertices()[v];
            let q = mm.vertices()[b.sym()[v]];
            assert!(dist([-p[0], p[1], p[2]], q) < 1e-12, "vertex {v}");
        }
    }
    // A pose with equal sides and no head turn keeps the exact symmetry up to rounding.
    let m = b.posed(&Pose::arms_raised()).unwrap();
    for v in 0..b.n_vertices() {
        let p = m.vertices()[v];
        assert!(dist([-p[0], p[1], p[2]], m.vertices()[b.sym()[v]]) < 1e-12);
    }
}

#[test]
fn gt_is_a_bijection_and_reposing_recovers_the_positions() {
    let p = default_pair();
    let o = BodyPairOptions::default();
    let b = standard();
    let n = p.shape1.n_vertices();
    assert_eq!(p.gt_21.len(), p.shape2.n_vertices());
    let mut seen = vec![false; n];
    for &j in &p.gt_21 {
        assert!(!seen[j]);
        seen[j] = true;
    }
    assert_ne!(
        p.gt_21,
        (0..n).collect::<Vec<_>>(),
        "shuffled: identity is not the answer"
    );
    let pose1 = b.posed(&o.pose1).unwrap();
    let pose2 = b.posed(&o.pose2).unwrap();
    assert_eq!(&pose1, &p.shape1);
    for (i, &j) in p.gt_21.iter().enumerate() {
        // Shape 2's vertex i is shape 1's vertex gt_21[i] moved by pose 2 instead of pose 1.
        assert_eq!(p.shape2.vertices()[i], pose2.vertices()[j]);
        assert_eq!(p.order2[i], j);
    }
    // Faces correspond through the ground truth.
    assert_eq!(
        sorted_faces(&p.shape2, &p.gt_21),
        sorted_faces(&p.shape1, &(0..n).collect::<Vec<_>>())
    );
    // The mirror maps commute with the ground truth.
    for i in 0..p.shape2.n_vertices() {
        assert_eq!(p.sym2[p.sym2[i]], i);
        assert_eq!(p.gt_21[p.sym2[i]], p.sym1[p.gt_21[i]]);
    }
    // Without shuffling shape 2 is the posed template itself.
    let q = body_pair(&BodyPairOptions {
        shuffle: false,
        resolution: Resolution::Low,
        ..o
    })
    .unwrap();
    assert_eq!(q.gt_21, (0..q.shape2.n_vertices()).collect::<Vec<_>>());
    assert_eq!(q.sym1, q.sym2);
}

#[test]
fn poses_are_near_isometric_in_edge_lengths() {
    let b = standard();
    let rest = b.rest();
    let poses = [
        ("walking", Pose::walking(), 0.25, 0.02),
        ("arms_raised", Pose::arms_raised(), 0.40, 0.02),
        ("waving", Pose::waving(), 0.40, 0.02),
        ("crouching", Pose::crouching(), 0.45, 0.035),
        ("random(1)", Pose::random(1), 0.40, 0.03),
        ("random(2)", Pose::random(2), 0.45, 0.035),
        ("random(3)", Pose::random(3), 0.45, 0.035),
    ];
    for (name, pose, max_bound, mean_bound) in poses {
        let m = b.posed(&pose).unwrap();
        let mut d = edge_distortion(rest, &m);
        d.sort_by(f64::total_cmp);
        let max = d[d.len() - 1];
        let mean = d.iter().sum::<f64>() / d.len() as f64;
        let p90 = d[d.len() * 9 / 10];
        println!(
            "rest -> {name}: edge |l2/l1 - 1| max {max:.4}, 90th percentile {p90:.4}, mean {mean:.4}; \
             min angle {:.2} deg",
            min_angle_deg(&m)
        );
        assert!(
            max < max_bound && mean < mean_bound,
            "{name}: max {max}, mean {mean}"
        );
        assert!(validate(&m).is_clean());
    }
    // The pair's shapes, through the ground truth.
    let p = default_pair();
    let back = p.shape2.permuted(&inverse(&p.gt_21)).unwrap();
    let d = edge_distortion(&p.shape1, &back);
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    assert!(mean < 0.02);
}

fn inverse(p: &[usize]) -> Vec<usize> {
    let mut q = vec![0; p.len()];
    for (i, &j) in p.iter().enumerate() {
        q[j] = i;
    }
    q
}

/// Extreme vertices: hand tips, top of the head, feet, in the rest pose.
fn landmarks(rest: &TriMesh) -> Vec<usize> {
    let v = rest.vertices();
    let arg = |f: &dyn Fn(&[f64; 3]) -> f64| {
        (0..v.len())
            .max_by(|&a, &b| f(&v[a]).total_cmp(&f(&v[b])))
            .unwrap()
    };
    vec![
        arg(&|p| p[0]),
        arg(&|p| -p[0]),
        arg(&|p| p[1]),
        arg(&|p| -p[1] + 0.01 * p[0]),
        arg(&|p| -p[1] - 0.01 * p[0]),
        arg(&|p| p[2]),
    ]
}

#[test]
fn geodesic_distances_agree_between_poses() {
    let b = standard();
    let m1 = b.rest();
    let m2 = b.posed(&Pose::walking()).unwrap();
    let (g1, g2) = (
        HeatGeodesics::new(m1).unwrap(),
        HeatGeodesics::new(&m2).unwrap(),
    );
    let marks = landmarks(m1);
    let mut worst: f64 = 0.0;
    let mut sum = 0.0;
    let mut count = 0;
    for &s in &marks {
        let (d1, d2) = (g1.distance_from(s).unwrap(), g2.distance_from(s).unwrap());
        for &t in &marks {
            if t != s {
                let r = (d2[t] / d1[t] - 1.0).abs();
                println!(
                    "geodesic {s} -> {t}: {:.4} vs {:.4} ({:.2} %)",
                    d1[t],
                    d2[t],
                    100.0 * r
                );
                worst = worst.max(r);
            }
        }
        // All vertices farther than 0.2 from the source.
        for v in 0..d1.len() {
            if d1[v] > 0.2 {
                sum += (d2[v] / d1[v] - 1.0).abs();
                count += 1;
            }
        }
    }
    let mean = sum / count as f64;
    println!("landmark geodesics: max relative change {worst:.4}; all vertices: mean {mean:.4}");
    assert!(worst < 0.04, "{worst}");
    assert!(mean < 0.02, "{mean}");
}

#[test]
fn laplace_beltrami_spectra_agree_and_eigenfunctions_show_the_symmetry() {
    let b = standard();
    let k = 30;
    let rest = b.rest();
    let posed = b.posed(&Pose::walking()).unwrap();
    let e1 = laplace_beltrami_basis(rest, k, &EigenOptions::default()).unwrap();
    let e2 = laplace_beltrami_basis(&posed, k, &EigenOptions::default()).unwrap();
    let mut worst: f64 = 0.0;
    for i in 1..k {
        let r = (e2.eigenvalues[i] / e1.eigenvalues[i] - 1.0).abs();
        worst = worst.max(r);
    }
    println!(
        "eigenvalues rest {:?}\n            walking {:?}\nmax relative difference {worst:.4}",
        &e1.eigenvalues[..8],
        &e2.eigenvalues[..8]
    );
    assert!(worst < 0.1, "{worst}");

    // Exact mirror symmetry of the rest pose: every eigenfunction of a simple eigenvalue is even
    // or odd, phi(sym v) = +-phi(v).
    let sym = b.sym();
    let n = rest.n_vertices();
    let mut signs = Vec::new();
    for i in 1..k - 1 {
        let l = &e1.eigenvalues;
        let gap = (l[i] - l[i - 1]).min(l[i + 1] - l[i]) / l[i];
        if gap < 1e-3 {
            continue;
        }
        let phi: Vec<f64> = (0..n).map(|v| e1.vectors[(v, i)]).collect();
        let a_dot = |f: &dyn Fn(usize) -> f64| (0..n).map(|v| e1.mass[v] * f(v)).sum::<f64>();
        let s = a_dot(&|v| phi[v] * phi[sym[v]]);
        assert!(
            (s.abs() - 1.0).abs() < 1e-6,
            "eigenfunction {i}: <phi, phi o sym>_A = {s}"
        );
        let res = a_dot(&|v| (phi[sym[v]] - s.signum() * phi[v]).powi(2)).sqrt();
        assert!(res < 1e-4, "eigenfunction {i}: residual {res}");
        signs.push((i, s.signum()));
    }
    println!("symmetry of the simple eigenfunctions (index, sign): {signs:?}");
    let low: Vec<f64> = signs.iter().filter(|s| s.0 <= 6).map(|s| s.1).collect();
    assert!(
        low.contains(&-1.0),
        "an odd (left-right flipping) eigenfunction among the first six"
    );
    assert!(low.contains(&1.0));
}

#[test]
fn pairs_are_deterministic_and_seeded() {
    let o = BodyPairOptions {
        resolution: Resolution::Low,
        ..BodyPairOptions::default()
    };
    let a = body_pair(&o).unwrap();
    assert_eq!(a, body_pair(&o).unwrap());
    let b = body_pair(&BodyPairOptions { seed: 1, ..o }).unwrap();
    assert_eq!(a.shape1, b.shape1);
    assert_ne!(a.shape2, b.shape2);
    assert_ne!(a.gt_21, b.gt_21);
    assert_eq!(Pose::random(3), Pose::random(3));
    assert_ne!(Pose::random(3), Pose::random(4));
    let c = body_pair(&BodyPairOptions {
        pose2: Pose::random(5),
        ..o
    })
    .unwrap();
    assert_ne!(a.shape2, c.shape2);
    let r = BodyPairOptions::random_poses(7);
    assert_eq!(r, BodyPairOptions::random_poses(7));
    assert_ne!(r.pose1, r.pose2);
    assert_ne!(r.pose1, BodyPairOptions::random_poses(8).pose1);
}

#[test]
fn remeshed_pair_has_other_connectivity_and_close_ground_truth() {
    let o = BodyPairOptions {
        remesh: true,
        ..BodyPairOptions::default()
    };
    let p = body_pair(&o).unwrap();
    assert_eq!(p.shape1.n_vertices(), 6722);
    assert_eq!(p.shape2.n_vertices(), 5794);
    assert!(validate(&p.shape2).is_clean());
    let rest1 = standard().rest();
    let rest2 = Body::new(&o.physique1, o.resolution, CageLayout::Alternate).unwrap();
    let h = rest1.mean_edge_length();
    let mut worst: f64 = 0.0;
    let mut sum = 0.0;
    for (i, &j) in p.gt_21.iter().enumerate() {
        let d = dist(rest2.rest().vertices()[p.order2[i]], rest1.vertices()[j]);
        // Brute-force nearest-vertex reference.
        let best = rest1
            .vertices()
            .iter()
            .map(|&q| dist(q, rest2.rest().vertices()[p.order2[i]]))
            .fold(f64::INFINITY, f64::min);
        assert!(d <= best + 1e-15);
        worst = worst.max(d);
        sum += d;
    }
    let mean = sum / p.gt_21.len() as f64;
    println!(
        "remeshed gt: rest-pose distance to the mapped vertex mean {:.3} h, max {:.3} h (h = {h:.4})",
        mean / h,
        worst / h
    );
    assert!(
        mean < 0.5 * h && worst < 1.5 * h,
        "mean {mean}, max {worst}, h {h}"
    );
    // The mirror maps still commute with the ground truth up to its own tolerance.
    let mut agree = 0;
    for i in 0..p.shape2.n_vertices() {
        assert_eq!(p.sym2[p.sym2[i]], i);
        let a = p.gt_21[p.sym2[i]];
        let b = p.sym1[p.gt_21[i]];
        if dist(rest1.vertices()[a], rest1.vertices()[b]) < 2.0 * h {
            agree += 1;
        }
    }
    assert_eq!(agree, p.shape2.n_vertices());
}

#[test]
fn another_physique_keeps_exact_ground_truth() {
    let o = BodyPairOptions {
        physique2: Physique::stocky(),
        resolution: Resolution::Low,
        ..BodyPairOptions::default()
    };
    let p = body_pair(&o).unwrap();
    assert_eq!(p.shape1.n_vertices(), p.shape2.n_vertices());
    let n = p.shape1.n_vertices();
    assert_eq!(
        sorted_faces(&p.shape2, &p.gt_21),
        sorted_faces(&p.shape1, &(0..n).collect::<Vec<_>>())
    );
    assert!(validate(&p.shape2).is_clean());
    let ratio = p.shape2.area() / p.shape1.area();
    println!("stocky / standard area ratio {ratio:.3}");
    assert!(ratio > 1.05, "a different person: {ratio}");
}

#[test]
fn bad_options_are_typed_errors() {
    let bad_pose = Pose {
        left_elbow: f64::NAN,
        ..Pose::rest()
    };
    assert!(matches!(
        body_pair(&BodyPairOptions {
            pose2: bad_pose,
            ..BodyPairOptions::default()
        }),
        Err(GeometryError::InvalidArgument(_))
    ));
    assert!(matches!(
        standard().posed(&Pose {
            head: [100.0, 0.0],
            ..Pose::rest()
        }),
        Err(GeometryError::InvalidArgument(_))
    ));
    let thin = Physique {
        girth: 0.1,
        ..Physique::default()
    };
    let e = Body::new(&thin, Resolution::Low, CageLayout::Standard).unwrap_err();
    assert!(e.to_string().contains("girth"), "{e}");
    assert_eq!(N_BONES, Bone::ALL.len());
    for (i, b) in Bone::ALL.iter().enumerate() {
        assert_eq!(*b as usize, i);
        assert_eq!(b.mirror().mirror(), *b);
    }
}

/// Whether the segment `p q` crosses the interior of triangle `t` (Moller-Trumbore).
fn segment_hits_triangle(p: [f64; 3], q: [f64; 3], t: [[f64; 3]; 3]) -> bool {
    let sub = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot = |a: [f64; 3], b: [f64; 3]| a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
    let d = sub(q, p);
    let (e1, e2) = (sub(t[1], t[0]), sub(t[2], t[0]));
    let h = cross(d, e2);
    let a = dot(e1, h);
    if a.abs() < 1e-18 {
        return false;
    }
    let s = sub(p, t[0]);
    let u = dot(s, h) / a;
    let qv = cross(s, e1);
    let v = dot(d, qv) / a;
    let tt = dot(e2, qv) / a;
    let eps = 1e-9;
    u > eps && v > eps && u + v < 1.0 - eps && tt > eps && tt < 1.0 - eps
}

/// The number of pairs of faces sharing no vertex whose interiors intersect (an edge of one
/// crosses the other), found through a uniform grid of cells twice the longest edge.
fn self_intersections(m: &TriMesh) -> usize {
    use std::collections::HashMap;
    let p = m.vertices();
    let f = m.faces();
    let cell = 2.0
        * m.edges()
            .iter()
            .map(|&[a, b]| dist(p[a], p[b]))
            .fold(0.0, f64::max);
    let mut grid: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, t) in f.iter().enumerate() {
        let mut lo = [i64::MAX; 3];
        let mut hi = [i64::MIN; 3];
        for &v in t {
            for d in 0..3 {
                let c = (p[v][d] / cell).floor() as i64;
                lo[d] = lo[d].min(c);
                hi[d] = hi[d].max(c);
            }
        }
        for x in lo[0]..=hi[0] {
            for y in lo[1]..=hi[1] {
                for z in lo[2]..=hi[2] {
                    grid.entry([x, y, z]).or_default().push(i);
                }
            }
        }
    }
    let mut pairs = HashSet::new();
    for list in grid.values() {
        for (k, &a) in list.iter().enumerate() {
            for &b in &list[k + 1..] {
                if f[a].iter().any(|v| f[b].contains(v)) {
                    continue;
                }
                let key = (a.min(b), a.max(b));
                if pairs.contains(&key) {
                    continue;
                }
                let (ta, tb) = (f[a].map(|v| p[v]), f[b].map(|v| p[v]));
                let hit = (0..3).any(|e| segment_hits_triangle(ta[e], ta[(e + 1) % 3], tb))
                    || (0..3).any(|e| segment_hits_triangle(tb[e], tb[(e + 1) % 3], ta));
                if hit {
                    pairs.insert(key);
                }
            }
        }
    }
    pairs.len()
}

#[test]
fn presets_and_random_poses_do_not_self_intersect() {
    let b = standard();
    for (name, pose) in [
        ("rest", Pose::rest()),
        ("walking", Pose::walking()),
        ("arms_raised", Pose::arms_raised()),
        ("waving", Pose::waving()),
        ("crouching", Pose::crouching()),
    ] {
        let n = self_intersections(&b.posed(&pose).unwrap());
        assert_eq!(n, 0, "{name}: {n} intersecting face pairs");
    }
    let low = Body::new(&Physique::default(), Resolution::Low, CageLayout::Standard).unwrap();
    for seed in 0..24 {
        let n = self_intersections(&low.posed(&Pose::random(seed)).unwrap());
        assert_eq!(n, 0, "random({seed}): {n} intersecting face pairs");
    }
    let stocky = Body::new(&Physique::stocky(), Resolution::Low, CageLayout::Alternate).unwrap();
    for pose in [
        Pose::rest(),
        Pose::walking(),
        Pose::crouching(),
        Pose::random(9),
    ] {
        assert_eq!(
            self_intersections(&stocky.posed(&pose).unwrap()),
            0,
            "stocky {pose:?}"
        );
    }
    // The check sees a limb pushed through the body: the left arm lowered into the torso, the
    // legs crossed.
    let into_torso = Pose {
        left_shoulder: [-1.0, 0.0],
        ..Pose::rest()
    };
    assert!(self_intersections(&low.posed(&into_torso).unwrap()) > 0);
    let crossed = Pose {
        left_hip: [0.0, -0.4],
        right_hip: [0.0, -0.4],
        ..Pose::rest()
    };
    assert!(self_intersections(&low.posed(&crossed).unwrap()) > 0);
}

#[test]
fn remeshed_and_reposed_shapes_have_close_spectra() {
    let p = body_pair(&BodyPairOptions {
        remesh: true,
        ..BodyPairOptions::default()
    })
    .unwrap();
    let k = 20;
    let e1 = laplace_beltrami_basis(&p.shape1, k, &EigenOptions::default()).unwrap();
    let e2 = laplace_beltrami_basis(&p.shape2, k, &EigenOptions::default()).unwrap();
    let worst = (1..k)
        .map(|i| (e2.eigenvalues[i] / e1.eigenvalues[i] - 1.0).abs())
        .fold(0.0, f64::max);
    println!("remeshed + walking vs rest: max relative eigenvalue difference {worst:.4} (k = {k})");
    assert!(worst < 0.1, "{worst}");
}

mod properties {
    use super::*;
    use proptest::prelude::*;

    fn low() -> &'static Body {
        static B: OnceLock<Body> = OnceLock::new();
        B.get_or_init(|| {
            Body::new(&Physique::default(), Resolution::Low, CageLayout::Standard).unwrap()
        })
    }

    fn pose_strategy() -> impl Strategy<Value = Pose> {
        proptest::collection::vec(-1.0f64..1.0, 14).prop_map(|a| Pose {
            head: [0.3 * a[0], 0.6 * a[1]],
            left_shoulder: [0.4 + 0.7 * a[2], 0.5 * a[3]],
            right_shoulder: [0.4 + 0.7 * a[4], 0.5 * a[5]],
            left_elbow: 0.6 + 0.6 * a[6],
            right_elbow: 0.6 + 0.6 * a[7],
            left_hip: [0.2 + 0.4 * a[8], 0.15 + 0.15 * a[9]],
            right_hip: [0.2 + 0.4 * a[10], 0.15 + 0.15 * a[11]],
            left_knee: 0.5 + 0.5 * a[12],
            right_knee: 0.5 + 0.5 * a[13],
        })
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(24))]

        /// Posing commutes with the mirror, rigid parts keep their edge lengths exactly, and the
        /// mesh stays clean.
        #[test]
        fn posing_is_mirror_equivariant_and_rigid_where_one_bone_rules(pose in pose_strategy()) {
            let b = low();
            let m = b.posed(&pose).unwrap();
            let mm = b.posed(&pose.mirrored()).unwrap();
            for v in 0..b.n_vertices() {
                let p = m.vertices()[v];
                prop_assert!(dist([-p[0], p[1], p[2]], mm.vertices()[b.sym()[v]]) < 1e-12);
            }
            let w = b.weights();
            let mut n_rigid = 0;
            for [i, j] in b.rest().edges() {
                let rigid = (0..N_BONES).any(|k| w[i][k] == 1.0 && w[j][k] == 1.0);
                if rigid {
                    n_rigid += 1;
                    let l0 = dist(b.rest().vertices()[i], b.rest().vertices()[j]);
                    let l1 = dist(m.vertices()[i], m.vertices()[j]);
                    prop_assert!((l1 - l0).abs() < 1e-12 * (1.0 + l0));
                }
            }
            prop_assert!(n_rigid > b.rest().edges().len() / 4);
            prop_assert!(validate(&m).is_clean());
        }
    }
}

#[test]
fn geodesics_agree_on_the_remeshed_pair() {
    let o = BodyPairOptions {
        remesh: true,
        ..BodyPairOptions::default()
    };
    let p = body_pair(&o).unwrap();
    let rest2 = Body::new(&o.physique2, o.resolution, CageLayout::Alternate).unwrap();
    let inv = inverse(&p.order2);
    let marks1 = landmarks(standard().rest());
    let marks2: Vec<usize> = landmarks(rest2.rest()).iter().map(|&t| inv[t]).collect();
    let (g1, g2) = (
        HeatGeodesics::new(&p.shape1).unwrap(),
        HeatGeodesics::new(&p.shape2).unwrap(),
    );
    let mut worst: f64 = 0.0;
    for (a, (&s1, &s2)) in marks1.iter().zip(&marks2).enumerate() {
        let (d1, d2) = (g1.distance_from(s1).unwrap(), g2.distance_from(s2).unwrap());
        for (b, (&t1, &t2)) in marks1.iter().zip(&marks2).enumerate() {
            if a != b {
                worst = worst.max((d2[t2] / d1[t1] - 1.0).abs());
            }
        }
    }
    println!("remeshed + walking: landmark geodesics change by at most {worst:.4}");
    assert!(worst < 0.05, "{worst}");
}
