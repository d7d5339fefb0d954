//! FAUST's left-right symmetry for the examples (shared by `paper_73` and `orientation_faust`).

use tofu_geometry::TriMesh;

/// The examples' error type.
pub type Res<T> = Result<T, Box<dyn std::error::Error>>;

/// 1-based indices, one per line (a `.vts` file), made 0-based ([`tofu_formats::dataset::read_vts`]).
pub fn read_indices(path: &std::path::Path) -> Res<Vec<usize>> {
    Ok(tofu_formats::dataset::read_vts(path, usize::MAX)?)
}

/// The template's mirror map on the 6890 FAUST vertices: `tr_reg_000.sym.vts` of the remeshed
/// set carried back through `sampleID.vts`, the vertices it misses given the mirror of their
/// nearest known vertex.
pub fn faust_symmetry(data: &std::path::Path, template: &TriMesh) -> Res<Vec<usize>> {
    let corres = data.join("faust_5k").join("corres");
    let sample = read_indices(&corres.join("sampleID.vts"))?;
    let vts = read_indices(&corres.join("tr_reg_000.vts"))?;
    let sym_vts = read_indices(&corres.join("tr_reg_000.sym.vts"))?;
    let n = template.n_vertices();
    let mut sample_of_vertex5k = std::collections::HashMap::new();
    for (j, &v) in vts.iter().enumerate() {
        sample_of_vertex5k.entry(v).or_insert(j);
    }
    let mut sym: Vec<Option<usize>> = vec![None; n];
    for (k, &a) in sym_vts.iter().enumerate() {
        if let Some(&j) = sample_of_vertex5k.get(&a) {
            if sample[k] < n && sample[j] < n {
                sym[sample[k]] = Some(sample[j]);
            }
        }
    }
    let known: Vec<usize> = (0..n).filter(|&v| sym[v].is_some()).collect();
    let p = template.vertices();
    let d2 = |a: usize, b: usize| (0..3).map(|d| (p[a][d] - p[b][d]).powi(2)).sum::<f64>();
    Ok((0..n)
        .map(|v| {
            sym[v].unwrap_or_else(|| {
                let near = known
                    .iter()
                    .copied()
                    .min_by(|&a, &b| d2(v, a).total_cmp(&d2(v, b)))
                    .unwrap_or(v);
                sym[near].unwrap_or(v)
            })
        })
        .collect())
}
