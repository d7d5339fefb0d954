//! `validate` and `connected_components` held to slow, obviously-correct references on random
//! meshes (random triangles over a few vertices, so defects of every kind are frequent).

use proptest::prelude::*;
use std::collections::{BTreeMap, BTreeSet};
use tofu_geometry::validate::{connected_components, validate, Finding};
use tofu_geometry::TriMesh;

fn random_mesh() -> impl Strategy<Value = TriMesh> {
    (1usize..9).prop_flat_map(|n| {
        let coords = proptest::collection::vec(
            (-3i32..4, -3i32..4, -3i32..4).prop_map(|(a, b, c)| [a as f64, b as f64, c as f64]),
            n,
        );
        let faces = proptest::collection::vec([0..n, 0..n, 0..n], 0..14);
        (coords, faces).prop_map(|(v, f)| TriMesh::new(v, f).unwrap())
    })
}

fn degenerate(f: &[usize; 3]) -> bool {
    f[0] == f[1] || f[1] == f[2] || f[0] == f[2]
}

/// Components by repeated relaxation of labels to the minimum over edges until nothing changes.
fn reference_components(m: &TriMesh) -> Vec<usize> {
    let mut label: Vec<usize> = (0..m.n_vertices()).collect();
    loop {
        let mut changed = false;
        for f in m.faces() {
            for (a, b) in [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])] {
                let l = label[a].min(label[b]);
                if label[a] != l || label[b] != l {
                    label[a] = l;
                    label[b] = l;
                    changed = true;
                }
            }
        }
        if !changed {
            return label;
        }
    }
}

/// Number of groups of `items` under the symmetric relation `linked`, by flood fill.
fn groups(items: &[usize], linked: impl Fn(usize, usize) -> bool) -> usize {
    let mut seen = vec![false; items.len()];
    let mut count = 0;
    for s in 0..items.len() {
        if seen[s] {
            continue;
        }
        count += 1;
        let mut stack = vec![s];
        seen[s] = true;
        while let Some(i) = stack.pop() {
            for j in 0..items.len() {
                if !seen[j] && linked(items[i], items[j]) {
                    seen[j] = true;
                    stack.push(j);
                }
            }
        }
    }
    count
}

fn finding_count(findings: &[Finding], pick: fn(&Finding) -> Option<usize>) -> usize {
    findings.iter().find_map(pick).unwrap_or(0)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]

    #[test]
    fn components_match_the_reference(m in random_mesh()) {
        let (count, labels) = connected_components(&m);
        let reference = reference_components(&m);
        // Same partition.
        for a in 0..m.n_vertices() {
            for b in 0..m.n_vertices() {
                prop_assert_eq!(labels[a] == labels[b], reference[a] == reference[b]);
            }
        }
        // Labels 0..count in order of the smallest vertex of each component.
        let mut firsts: Vec<usize> = reference.clone();
        firsts.sort_unstable();
        firsts.dedup();
        prop_assert_eq!(count, firsts.len());
        for (k, &v) in firsts.iter().enumerate() {
            prop_assert_eq!(labels[v], k);
        }
        prop_assert_eq!(validate(&m).n_components, count);
    }

    #[test]
    fn topology_matches_brute_force(m in random_mesh()) {
        let r = validate(&m);
        let faces = m.faces();
        let n = m.n_vertices();
        let good: Vec<usize> = (0..faces.len()).filter(|&f| !degenerate(&faces[f])).collect();

        // Edges and the faces on each, by scanning every face for every vertex pair.
        let mut all_edges = BTreeSet::new();
        let mut on_edge: BTreeMap<(usize, usize), Vec<usize>> = BTreeMap::new();
        for a in 0..n {
            for b in a + 1..n {
                for (fi, f) in faces.iter().enumerate() {
                    let sides = [(f[0], f[1]), (f[1], f[2]), (f[2], f[0])];
                    if sides.iter().any(|&(p, q)| (p, q) == (a, b) || (p, q) == (b, a)) {
                        all_edges.insert((a, b));
                        if !degenerate(f) {
                            on_edge.entry((a, b)).or_default().push(fi);
                        }
                    }
                }
            }
        }
        prop_assert_eq!(r.n_edges, all_edges.len());
        prop_assert_eq!(
            r.euler_characteristic,
            n as i64 - all_edges.len() as i64 + faces.len() as i64
        );
        let boundary: Vec<(usize, usize)> =
            on_edge.iter().filter(|(_, f)| f.len() == 1).map(|(e, _)| *e).collect();
        prop_assert_eq!(r.n_boundary_edges, boundary.len());
        let nm = on_edge.values().filter(|f| f.len() > 2).count();
        prop_assert_eq!(
            finding_count(&r.findings, |f| match f {
                Finding::NonManifoldEdge { count, .. } => Some(*count),
                _ => None,
            }),
            nm
        );
        // Orientation: both faces of a two-face edge go a -> b.
        let forward = |f: usize, a: usize, b: usize| {
            let t = faces[f];
            [(t[0], t[1]), (t[1], t[2]), (t[2], t[0])].contains(&(a, b))
        };
        let flipped = on_edge
            .iter()
            .filter(|(&(a, b), f)| f.len() == 2 && forward(f[0], a, b) == forward(f[1], a, b))
            .count();
        prop_assert_eq!(
            finding_count(&r.findings, |f| match f {
                Finding::InconsistentOrientation { count, .. } => Some(*count),
                _ => None,
            }),
            flipped
        );
        // Boundary loops: groups of boundary edges sharing a vertex.
        let idx: Vec<usize> = (0..boundary.len()).collect();
        let loops = groups(&idx, |i, j| {
            let (a, b) = boundary[i];
            let (c, d) = boundary[j];
            a == c || a == d || b == c || b == d
        });
        prop_assert_eq!(r.n_boundary_loops, loops);
        // Non-manifold vertices: the good faces at v, linked when they share an edge at v.
        let mut bowties = 0;
        for v in 0..n {
            let at: Vec<usize> = good.iter().copied().filter(|&f| faces[f].contains(&v)).collect();
            let fans = groups(&at, |f, g| {
                faces[f].iter().any(|&w| w != v && faces[g].contains(&w))
            });
            if fans > 1 {
                bowties += 1;
            }
        }
        prop_assert_eq!(
            finding_count(&r.findings, |f| match f {
                Finding::NonManifoldVertex { count, .. } => Some(*count),
                _ => None,
            }),
            bowties
        );
        // Duplicates: faces whose vertex set appeared in an earlier face.
        let dups = (0..faces.len())
            .filter(|&j| {
                let mut b = faces[j];
                b.sort_unstable();
                (0..j).any(|i| {
                    let mut a = faces[i];
                    a.sort_unstable();
                    a == b
                })
            })
            .count();
        prop_assert_eq!(
            finding_count(&r.findings, |f| match f {
                Finding::DuplicateFace { count, .. } => Some(*count),
                _ => None,
            }),
            dups
        );
        // Degenerate and unreferenced.
        prop_assert_eq!(
            finding_count(&r.findings, |f| match f {
                Finding::RepeatedIndexInFace { count, .. } => Some(*count),
                _ => None,
            }),
            faces.len() - good.len()
        );
        let unref = (0..n).filter(|v| !faces.iter().any(|f| f.contains(v))).count();
        prop_assert_eq!(
            finding_count(&r.findings, |f| match f {
                Finding::UnreferencedVertex { count, .. } => Some(*count),
                _ => None,
            }),
            unref
        );
    }
}
