//! Farthest-point sampling and geodesic Voronoi regions over heat-method distances.

use super::HeatGeodesics;
use crate::GeometryError;

/// How many seeds' distance fields [`voronoi_regions`] holds at once (memory `O(n * 64)`).
const SEED_CHUNK: usize = 64;

/// Greedy farthest-point sampling of `k` distinct vertices: `s_0 = first`, then
/// `s_{j+1} = argmax_v min_{i <= j} d(s_i, v)` over the vertices not yet chosen, ties broken by the
/// smaller vertex index, with `d(s_i, .)` the heat-method distance from `s_i`.
///
/// A vertex unreachable from every sample so far (another connected component, or a vertex in no
/// face) is at distance `+inf` and is therefore chosen first, so every component gets a sample
/// before any is refined. Returns the samples in the order chosen (`k` entries). Cost: `k - 1`
/// distance fields plus `O(n k)`.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `first >= n` or `k > n`.
pub fn farthest_point_sampling(
    geo: &HeatGeodesics,
    k: usize,
    first: usize,
) -> Result<Vec<usize>, GeometryError> {
    let n = geo.n_vertices();
    if first >= n {
        return Err(GeometryError::InvalidArgument(format!(
            "farthest-point sampling: first sample {first} is not a vertex (the mesh has {n})"
        )));
    }
    if k > n {
        return Err(GeometryError::InvalidArgument(format!(
            "farthest-point sampling: {k} samples asked of a mesh with {n} vertices"
        )));
    }
    if k == 0 {
        return Ok(Vec::new());
    }
    let mut samples = vec![first];
    let mut chosen = vec![false; n];
    chosen[first] = true;
    let mut nearest = geo.distance_from(first)?;
    while samples.len() < k {
        let mut best: Option<usize> = None;
        for v in 0..n {
            if !chosen[v] && best.is_none_or(|b| nearest[v] > nearest[b]) {
                best = Some(v);
            }
        }
        // k <= n guarantees an unchosen vertex remains.
        let Some(next) = best else { break };
        samples.push(next);
        chosen[next] = true;
        if samples.len() < k {
            let d = geo.distance_from(next)?;
            for (m, x) in nearest.iter_mut().zip(d) {
                *m = m.min(x);
            }
        }
    }
    Ok(samples)
}

/// Geodesic Voronoi regions: `label[v] = argmin_i d(seeds[i], v)` (the index into `seeds`, not
/// the vertex), ties broken by the smaller seed index, with `d(seeds[i], .)` the heat-method
/// distance from seed `i` (length `n`). Every seed is labelled with its own index. A vertex that no
/// seed reaches (all distances `+inf`, a tie) gets label 0. Cost: one distance field per seed,
/// computed in parallel, memory `O(64 n)`.
///
/// # Errors
/// [`GeometryError::InvalidArgument`] if `seeds` is empty, has a vertex `>= n` or a repeated vertex.
pub fn voronoi_regions(geo: &HeatGeodesics, seeds: &[usize]) -> Result<Vec<usize>, GeometryError> {
    let n = geo.n_vertices();
    if seeds.is_empty() {
        return Err(GeometryError::InvalidArgument(
            "Voronoi regions need at least one seed".into(),
        ));
    }
    let mut seed_of = vec![usize::MAX; n];
    for (i, &s) in seeds.iter().enumerate() {
        if s >= n {
            return Err(GeometryError::InvalidArgument(format!(
                "Voronoi seed {i} is vertex {s}, but the mesh has {n} vertices"
            )));
        }
        if seed_of[s] != usize::MAX {
            return Err(GeometryError::InvalidArgument(format!(
                "Voronoi seeds {} and {i} are the same vertex {s}",
                seed_of[s]
            )));
        }
        seed_of[s] = i;
    }
    let mut best = vec![f64::INFINITY; n];
    let mut label = vec![0usize; n];
    for (c, chunk) in seeds.chunks(SEED_CHUNK).enumerate() {
        let fields = geo.distances_from(chunk)?;
        for (j, d) in fields.iter().enumerate() {
            let i = c * SEED_CHUNK + j;
            for v in 0..n {
                if d[v] < best[v] {
                    best[v] = d[v];
                    label[v] = i;
                }
            }
        }
    }
    for (v, &i) in seed_of.iter().enumerate() {
        if i != usize::MAX {
            label[v] = i;
        }
    }
    Ok(label)
}
