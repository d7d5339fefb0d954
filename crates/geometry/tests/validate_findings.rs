//! Hand-built meshes with each kind of finding, clean closed meshes with none, and the counts
//! (Euler characteristic, boundary edges and loops, components) of known surfaces.

mod shared;
use shared::shared_data;

use tofu_geometry::validate::{connected_components, validate, Finding, MAX_EXAMPLES};
use tofu_geometry::TriMesh;

fn mesh(v: Vec<[f64; 3]>, f: Vec<[usize; 3]>) -> TriMesh {
    TriMesh::new(v, f).unwrap()
}

fn tetra_vertices() -> Vec<[f64; 3]> {
    vec![[0., 0., 0.], [1., 0., 0.], [0., 1., 0.], [0., 0., 1.]]
}

/// Consistently oriented (outward) tetrahedron.
fn tetra_faces() -> Vec<[usize; 3]> {
    vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]
}

fn octahedron() -> TriMesh {
    mesh(
        vec![
            [1., 0., 0.],
            [-1., 0., 0.],
            [0., 1., 0.],
            [0., -1., 0.],
            [0., 0., 1.],
            [0., 0., -1.],
        ],
        vec![
            [0, 2, 4],
            [2, 1, 4],
            [1, 3, 4],
            [3, 0, 4],
            [2, 0, 5],
            [1, 2, 5],
            [3, 1, 5],
            [0, 3, 5],
        ],
    )
}

/// A strip of `k` unit squares, each split into two triangles; `closed` glues the ends into an
/// annulus (a cylinder without caps); `twisted` glues them with a half turn (a Moebius strip).
fn strip(k: usize, closed: bool, twisted: bool) -> TriMesh {
    let cols = if closed { k } else { k + 1 };
    let mut v = Vec::new();
    for i in 0..cols {
        let t = i as f64 / k as f64 * std::f64::consts::TAU;
        if closed {
            v.push([t.cos() * 3.0, t.sin() * 3.0, 0.0]);
            v.push([t.cos() * 3.0, t.sin() * 3.0, 1.0]);
        } else {
            v.push([i as f64, 0.0, 0.0]);
            v.push([i as f64, 1.0, 0.0]);
        }
    }
    let mut f = Vec::new();
    for i in 0..k {
        let (a, b) = (2 * i, 2 * i + 1);
        let (mut c, mut d) = (2 * ((i + 1) % cols), 2 * ((i + 1) % cols) + 1);
        if twisted && i == k - 1 {
            std::mem::swap(&mut c, &mut d);
        }
        f.push([a, c, d]);
        f.push([a, d, b]);
    }
    mesh(v, f)
}

fn kinds(r: &tofu_geometry::validate::ValidationReport) -> Vec<&'static str> {
    r.findings
        .iter()
        .map(|f| match f {
            Finding::RepeatedIndexInFace { .. } => "repeated",
            Finding::ZeroAreaFace { .. } => "zero_area",
            Finding::DuplicateFace { .. } => "duplicate",
            Finding::NonManifoldEdge { .. } => "nm_edge",
            Finding::NonManifoldVertex { .. } => "nm_vertex",
            Finding::InconsistentOrientation { .. } => "orientation",
            Finding::UnreferencedVertex { .. } => "unreferenced",
            Finding::SeveralComponents { .. } => "components",
            Finding::BoundaryEdges { .. } => "boundary",
            _ => "other",
        })
        .collect()
}

#[test]
fn closed_meshes_are_clean_with_euler_characteristic_two() {
    for m in [mesh(tetra_vertices(), tetra_faces()), octahedron()] {
        let r = validate(&m);
        assert!(r.is_clean(), "{r}");
        assert_eq!(r.euler_characteristic, 2);
        assert_eq!(r.n_components, 1);
        assert_eq!((r.n_boundary_edges, r.n_boundary_loops), (0, 0));
        assert_eq!(r.n_edges, 3 * r.n_faces / 2);
        assert!((r.area - m.area()).abs() < 1e-15);
        assert!(r.to_string().contains("no problems found"), "{r}");
    }
    let r = validate(&octahedron());
    assert_eq!((r.n_vertices, r.n_faces, r.n_edges), (6, 8, 12));
}

#[test]
fn open_strip_has_one_boundary_loop_and_euler_characteristic_one() {
    for k in [1, 2, 5, 17] {
        let r = validate(&strip(k, false, false));
        assert_eq!(r.n_boundary_edges, 2 * k + 2, "k = {k}");
        assert_eq!(r.n_boundary_loops, 1);
        assert_eq!(r.n_edges, 4 * k + 1);
        assert_eq!(r.euler_characteristic, 1);
        assert_eq!(kinds(&r), vec!["boundary"], "{r}");
        assert_eq!(
            r.findings[0],
            Finding::BoundaryEdges {
                count: 2 * k + 2,
                loops: 1
            }
        );
    }
}

#[test]
fn annulus_has_two_boundary_loops_and_moebius_strip_one_and_a_twist() {
    let r = validate(&strip(6, true, false));
    assert_eq!((r.n_boundary_edges, r.n_boundary_loops), (12, 2));
    assert_eq!(r.euler_characteristic, 0);
    assert_eq!(kinds(&r), vec!["boundary"], "{r}");

    let r = validate(&strip(6, true, true));
    assert_eq!((r.n_boundary_edges, r.n_boundary_loops), (12, 1));
    assert_eq!(r.euler_characteristic, 0);
    assert_eq!(kinds(&r), vec!["orientation", "boundary"], "{r}");
}

#[test]
fn repeated_index_and_zero_area_faces() {
    let mut v = tetra_vertices();
    v.push([2., 0., 0.]); // 4: collinear with 0 and 1
    let mut f = tetra_faces();
    f.push([0, 0, 1]); // face 4: repeated index
    f.push([0, 1, 4]); // face 5: zero area
    let r = validate(&mesh(v, f));
    assert!(r.findings.contains(&Finding::RepeatedIndexInFace {
        count: 1,
        faces: vec![4]
    }));
    assert!(r.findings.contains(&Finding::ZeroAreaFace {
        count: 1,
        faces: vec![5]
    }));
    // Coincident corners are zero-area too (not repeated indices).
    let r = validate(&mesh(vec![[1., 1., 1.]; 3], vec![[0, 1, 2]]));
    assert_eq!(kinds(&r)[0], "zero_area");
}

#[test]
fn duplicate_faces_in_any_order() {
    let mut f = tetra_faces();
    f.push([2, 1, 0]); // face 4 repeats face 0 with the other orientation
    f.push([3, 1, 0]); // face 5 repeats face 1
    let r = validate(&mesh(tetra_vertices(), f));
    assert!(
        r.findings.contains(&Finding::DuplicateFace {
            count: 2,
            pairs: vec![[0, 4], [1, 5]]
        }),
        "{r}"
    );
    assert!(kinds(&r).contains(&"nm_edge"));
}

#[test]
fn three_faces_on_an_edge_are_non_manifold() {
    let r = validate(&mesh(
        vec![
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
            [0., -1., 0.],
            [0., 0., 1.],
        ],
        vec![[0, 1, 2], [1, 0, 3], [0, 1, 4]],
    ));
    assert!(r.findings.contains(&Finding::NonManifoldEdge {
        count: 1,
        edges: vec![([0, 1], 3)]
    }));
    assert_eq!(r.n_boundary_edges, 6);
}

#[test]
fn bow_tie_vertex_is_non_manifold() {
    // Two tetrahedra sharing only vertex 0.
    let mut v = tetra_vertices();
    v.extend([[-1., 0., 0.], [0., -1., 0.], [0., 0., -1.]]);
    let mut f = tetra_faces();
    f.extend([[0, 4, 5], [0, 5, 6], [0, 6, 4], [4, 6, 5]]);
    let r = validate(&mesh(v, f));
    assert_eq!(kinds(&r), vec!["nm_vertex"], "{r}");
    assert_eq!(
        r.findings[0],
        Finding::NonManifoldVertex {
            count: 1,
            vertices: vec![(0, 2)]
        }
    );
    assert_eq!(r.n_components, 1);
    // Two triangles touching at a corner: one non-manifold vertex, two boundary loops joined there
    // (counted as one loop: the boundary-edge graph is connected).
    let r = validate(&mesh(
        vec![
            [0., 0., 0.],
            [1., 0., 0.],
            [0., 1., 0.],
            [-1., 0., 0.],
            [0., -1., 0.],
        ],
        vec![[0, 1, 2], [0, 3, 4]],
    ));
    assert_eq!(kinds(&r), vec!["nm_vertex", "boundary"]);
    assert_eq!(r.n_boundary_loops, 1);
}

#[test]
fn flipped_face_is_inconsistent_orientation() {
    let mut f = tetra_faces();
    f[3] = [1, 3, 2];
    let r = validate(&mesh(tetra_vertices(), f));
    assert_eq!(kinds(&r), vec!["orientation"], "{r}");
    assert_eq!(
        r.findings[0],
        Finding::InconsistentOrientation {
            count: 3,
            edges: vec![[1, 2], [1, 3], [2, 3]]
        }
    );
}

#[test]
fn unreferenced_vertices_and_components() {
    let mut v = tetra_vertices();
    v.push([5., 5., 5.]);
    let r = validate(&mesh(v, tetra_faces()));
    assert_eq!(kinds(&r), vec!["unreferenced", "components"]);
    assert_eq!(
        r.findings[0],
        Finding::UnreferencedVertex {
            count: 1,
            vertices: vec![4]
        }
    );
    assert_eq!(
        r.findings[1],
        Finding::SeveralComponents {
            count: 2,
            largest: vec![4, 1]
        }
    );
    assert_eq!(r.euler_characteristic, 3);

    // Two disjoint tetrahedra: two spheres, Euler characteristic 4.
    let mut v = tetra_vertices();
    v.extend(tetra_vertices().iter().map(|p| [p[0] + 3., p[1], p[2]]));
    let mut f = tetra_faces();
    f.extend(tetra_faces().iter().map(|t| t.map(|i| i + 4)));
    let m = mesh(v, f);
    let r = validate(&m);
    assert_eq!(kinds(&r), vec!["components"]);
    assert_eq!(r.euler_characteristic, 4);
    let (count, labels) = connected_components(&m);
    assert_eq!(count, 2);
    assert_eq!(labels, vec![0, 0, 0, 0, 1, 1, 1, 1]);
}

#[test]
fn component_labels_follow_the_smallest_vertex() {
    // Vertex 0 is isolated, 1 and 3 are joined with 4, 2 is isolated.
    let m = mesh(vec![[0.; 3]; 5], vec![[1, 3, 4]]);
    assert_eq!(connected_components(&m), (3, vec![0, 1, 2, 1, 1]));
}

#[test]
fn long_lists_are_summarised() {
    let mut v = tetra_vertices();
    v.extend((0..1000).map(|i| [i as f64, 9., 9.]));
    let r = validate(&mesh(v, tetra_faces()));
    let Finding::UnreferencedVertex { count, vertices } = &r.findings[0] else {
        panic!("{r}");
    };
    assert_eq!(*count, 1000);
    assert_eq!(vertices.len(), MAX_EXAMPLES);
    assert_eq!(vertices[..3], [4, 5, 6]);
    let line = r.findings[0].to_string();
    assert!(!line.contains('\n'));
    assert!(
        line.starts_with("1000 vertex(es) belong to no face: vertices 4, 5, 6"),
        "{line}"
    );
    assert!(line.ends_with(", ..."), "{line}");
    assert_eq!(r.findings.len(), 2);
}

#[test]
fn every_finding_displays_on_one_line_and_the_report_serialises() {
    // A mesh with most defects at once.
    let mut v = tetra_vertices();
    v.extend([[2., 0., 0.], [7., 7., 7.]]);
    let mut f = tetra_faces();
    f[3] = [1, 3, 2];
    f.extend([[0, 0, 1], [0, 1, 4], [2, 1, 0]]);
    let r = validate(&mesh(v, f));
    assert!(r.findings.len() >= 6, "{r}");
    for x in &r.findings {
        let s = x.to_string();
        assert!(!s.is_empty() && !s.contains('\n'), "{s}");
    }
    let text = r.to_string();
    assert_eq!(text.lines().count(), 3 + r.findings.len(), "{text}");
    let json = serde_json::to_value(&r).unwrap();
    assert_eq!(json["n_vertices"], 6);
    assert_eq!(json["euler_characteristic"], r.euler_characteristic);
    let kinds_json: Vec<&str> = json["findings"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f["kind"].as_str().unwrap())
        .collect();
    assert!(kinds_json.contains(&"repeated_index_in_face"));
    assert!(kinds_json.contains(&"unreferenced_vertex"));
}

#[test]
fn faust_scan_is_a_closed_connected_surface_when_present() {
    let path = &shared_data("faust/tr_reg_000.ply");
    if !path.exists() {
        eprintln!("FAUST file {} absent: skipping", path.display());
        return;
    }
    let m = tofu_geometry::io::read_mesh(path).unwrap();
    let r = validate(&m);
    eprintln!("{r}");
    assert_eq!((r.n_vertices, r.n_faces), (6890, 13776));
    assert_eq!(r.n_components, 1);
    assert_eq!(r.n_boundary_edges, 0);
    assert_eq!(r.euler_characteristic, 2);
}
