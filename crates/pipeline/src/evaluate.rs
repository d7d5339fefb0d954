//! Evaluation of maps against a ground truth: the geodesic error of Kim et al. 2011, as in the
//! paper's curves. For ground-truth point pairs `(s_i, t_i)` (a vertex of the SOURCE and its true
//! image on the TARGET) and a map `p2p_21`, the error of point `i` is
//! `d_T(t_i, p2p_21[s_i]) / sqrt(area(T))`, with `d_T` the exact polyhedral or the heat-method
//! geodesic distance on the target ([`Geodesics`]).
//!
//! Cost: all maps of a pair are evaluated in one batch of distance queries, so each distinct
//! ground-truth vertex costs one (early-terminated) distance field for every method together.

use crate::{Geodesics, PipelineError, PreparedShape};

/// The errors of each of `maps` (each a `p2p_21` with one target vertex per source vertex), at
/// the ground-truth points: `source_points[i]` on the source corresponds to `target_points[i]` on
/// `target`. Returns one vector of `source_points.len()` errors per map, normalised by
/// `sqrt(area(target))`; an error is `+inf` for a vertex mapped into another connected component
/// than its ground truth.
///
/// # Errors
/// [`PipelineError::Invalid`] if the point lists differ in length, a source point is not a
/// vertex of a map's domain, or a target point or image is not a vertex of `target`;
/// [`PipelineError::On`] naming the target if its geodesics of `kind` were not prepared
/// ([`PreparedShape::for_evaluation`]).
pub fn batched_errors(
    target: &PreparedShape,
    kind: Geodesics,
    source_points: &[usize],
    target_points: &[usize],
    maps: &[&[usize]],
) -> Result<Vec<Vec<f64>>, PipelineError> {
    if source_points.len() != target_points.len() {
        return Err(PipelineError::Invalid(format!(
            "the ground truth has {} points on the source and {} on the target",
            source_points.len(),
            target_points.len()
        )));
    }
    let nt = target.mesh.n_vertices();
    if let Some(t) = target_points.iter().find(|&&t| t >= nt) {
        return Err(PipelineError::Invalid(format!(
            "ground-truth vertex {t} is not a vertex of {} ({nt} vertices)",
            target.name
        )));
    }
    let mut queries = Vec::with_capacity(maps.len() * source_points.len());
    for (m, map) in maps.iter().enumerate() {
        for (&s, &t) in source_points.iter().zip(target_points) {
            let p = *map.get(s).ok_or_else(|| {
                PipelineError::Invalid(format!(
                    "map {m} has {} entries, but the ground truth names source vertex {s}",
                    map.len()
                ))
            })?;
            if p >= nt {
                return Err(PipelineError::Invalid(format!(
                    "map {m} sends source vertex {s} to {p}, but {} has {nt} vertices",
                    target.name
                )));
            }
            queries.push((t, p));
        }
    }
    if source_points.is_empty() {
        return Ok(vec![Vec::new(); maps.len()]);
    }
    let d = target.evaluator(kind)?.distances_between(&queries)?;
    let scale = 1.0 / target.mesh.area().sqrt();
    Ok(d.chunks(source_points.len())
        .map(|c| c.iter().map(|v| v * scale).collect())
        .collect())
}
