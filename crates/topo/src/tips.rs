//! Landmarks without a user: the *tips* of two shapes — the most persistent maxima of their heat
//! kernel signatures — matched to each other, the symmetric ambiguity settled by the orientation
//! score.
//!
//! A functional map from symmetric descriptors (the WKS) cannot tell a body from its mirror image,
//! and a map solved from them alone often sends a limb to the mirror limb; one landmark pair fixes
//! part of that, but most users have none. The tips give landmarks for free, and persistence is what
//! finds them robustly (the paper's own tool, section 4): the maxima of the HKS at a small time are
//! the extremities (head, hands, feet of a person), and their persistence separates them from the
//! small bumps by a wide gap.
//!
//! # Algorithm
//! 1. On each shape, the super-level persistence diagram of `HKS(x, t)` (shape scaled to unit
//!    area, [`TipOptions::hks_time`]); the tips are the birth vertices of the points whose
//!    persistence is at least [`TipOptions::min_relative_persistence`] times the largest (the
//!    essential class included), the same number `p` on both shapes (the smaller count, at most
//!    [`TipOptions::max_tips`]).
//! 2. Each tip is described by its row of the WKS columns of the matching descriptors; an
//!    assignment `pi` of the tips of shape 2 to those of shape 1 costs
//!    `sum_i ||w1(t1_i) - w2(t2_pi(i))||`. All `p!` assignments are scored; the candidates are those
//!    within [`TipOptions::candidate_ratio`] of the cheapest (at most
//!    [`TipOptions::max_candidates`]): on a person, the direct assignment, the two with hands or feet
//!    swapped, and the mirror image all cost about the same.
//! 3. Each candidate's tip pairs are the landmarks of a functional-map solve (WKS plus the wave
//!    kernel maps of the tips, [`tofu_fmaps::solve`] with the caller's options), converted to a
//!    point map `p2p_21`.
//! 4. The judge is the orientation score ([`tofu_fmaps::orientation::orientation_score`]) of the
//!    solved functional map (its leading `min(`[`TipOptions::judge_k`]`, k)` block), with the
//!    operators of the WKS columns (the same for every candidate): a map that keeps the surface's
//!    orientation commutes with them, its mirror image anti-commutes, and a map with two limbs
//!    swapped is torn and scores lower. The candidate with the highest score wins (ties: the
//!    cheaper assignment). The solve should include the orientation term (`w_orient > 0`): without
//!    it the scores of the candidates are small and unreliable.
//!
//! The judge scores the functional map rather than the point map, a choice made on the 40 FAUST
//! validation pairs of `bench/pairs/`; see `docs/experiments/2026-12-18-from-rustdoc.md`.
//!
//! Cost: two persistence diagrams, `p!` assignment costs, and one solve plus one conversion per
//! candidate, candidates in parallel.
//!
//! Written here rather than taken from a library: no library finds landmarks this way.

use crate::error::TopoError;
use faer::Mat;
use rayon::prelude::*;
use tofu_fmaps::convert::p2p_21_from_fmap_12;
use tofu_fmaps::descriptors::{matching_descriptors, DescriptorOptions};
use tofu_fmaps::orientation::{orientation_operators, orientation_score};
use tofu_fmaps::solve::{Descriptors, FmapProblem, SolveOptions};
use tofu_fmaps::FmapError;
use tofu_geometry::descriptors::{hks, Scaling};
use tofu_geometry::eigen::Eigenbasis;
use tofu_geometry::TriMesh;
use tofu_persistence::filtration::{persistence, PersistenceOptions};
use tofu_persistence::Graph;

/// Options of [`tips`] and [`match_tips`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipOptions {
    /// HKS time on the shape scaled to unit area (default 0.01, the paper's).
    pub hks_time: f64,
    /// A maximum is a tip when its persistence is at least this fraction of the largest (default
    /// 0.2; on FAUST the five extremities have 9-37 and the next bump 3-5).
    pub min_relative_persistence: f64,
    /// At most this many tips (default 6: `6! = 720` assignments).
    pub max_tips: usize,
    /// Assignments costing at most this factor times the cheapest are candidates (default 1.25).
    pub candidate_ratio: f64,
    /// At most this many candidates are solved and judged (default 8).
    pub max_candidates: usize,
    /// Size of the judge's functional map (default 50; the orientation score is reliable from
    /// about 30, see [`tofu_fmaps::orientation`]).
    pub judge_k: usize,
}

impl Default for TipOptions {
    fn default() -> Self {
        TipOptions {
            hks_time: 0.01,
            min_relative_persistence: 0.2,
            max_tips: 6,
            candidate_ratio: 1.25,
            max_candidates: 8,
            judge_k: 50,
        }
    }
}

impl TipOptions {
    fn check(&self) -> Result<(), TopoError> {
        let bad = |m: String| Err(TopoError::InvalidArgument(format!("tips: {m}")));
        if !(self.hks_time > 0.0 && self.hks_time.is_finite()) {
            return bad(format!(
                "the HKS time must be positive, got {}",
                self.hks_time
            ));
        }
        if !(self.min_relative_persistence > 0.0 && self.min_relative_persistence <= 1.0) {
            return bad(format!(
                "the relative persistence must be in (0, 1], got {}",
                self.min_relative_persistence
            ));
        }
        if self.max_tips == 0 || self.max_tips > 8 {
            return bad(format!(
                "max_tips must be in 1..=8 (the assignments are enumerated), got {}",
                self.max_tips
            ));
        }
        if !(self.candidate_ratio >= 1.0 && self.candidate_ratio.is_finite()) {
            return bad(format!(
                "the candidate ratio must be at least 1, got {}",
                self.candidate_ratio
            ));
        }
        if self.max_candidates == 0 {
            return bad("max_candidates must be at least 1".into());
        }
        if self.judge_k < 2 {
            return bad(format!("judge_k must be at least 2, got {}", self.judge_k));
        }
        Ok(())
    }
}

/// A tip: the birth vertex of a persistent maximum of the HKS and its persistence.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tip {
    /// The vertex.
    pub vertex: usize,
    /// The persistence `birth - death` of its diagram point.
    pub persistence: f64,
}

/// The tips of a shape, most persistent first: every maximum of `HKS(., options.hks_time)` whose
/// persistence is at least `options.min_relative_persistence` times the largest, at most
/// `options.max_tips` (module doc, step 1). Cost: the HKS (`O(n k)`) and one persistence diagram.
///
/// # Errors
/// [`TopoError::InvalidArgument`] for bad options or a graph of another size than the basis; those
/// of the HKS and of the persistence computation.
pub fn tips(
    graph: &Graph,
    basis: &Eigenbasis,
    options: &TipOptions,
) -> Result<Vec<Tip>, TopoError> {
    options.check()?;
    if graph.n_vertices() != basis.n() {
        return Err(TopoError::InvalidArgument(format!(
            "tips: the graph has {} vertices but the basis {}",
            graph.n_vertices(),
            basis.n()
        )));
    }
    let h = hks(basis, &[options.hks_time], Scaling::UnitArea)?;
    let values: Vec<f64> = (0..basis.n()).map(|x| h[(x, 0)]).collect();
    let diagram = persistence(graph, &values, PersistenceOptions::default())?;
    let largest = diagram
        .points
        .iter()
        .map(|p| p.persistence())
        .filter(|p| p.is_finite())
        .fold(0.0f64, f64::max);
    Ok(diagram
        .points
        .iter()
        .filter(|p| p.persistence() >= options.min_relative_persistence * largest)
        .take(options.max_tips)
        .map(|p| Tip {
            vertex: p.birth_vertex,
            persistence: p.persistence(),
        })
        .collect())
}

/// One shape as [`match_tips`] needs it.
#[derive(Clone, Copy, Debug)]
pub struct TipShape<'a> {
    /// The mesh (for the orientation operators).
    pub mesh: &'a TriMesh,
    /// Its eigenbasis (scaled to unit area when the shapes differ in size, as the pipeline's).
    pub basis: &'a Eigenbasis,
    /// Its edge graph (for the persistence of the HKS).
    pub graph: &'a Graph,
}

/// A candidate assignment of tips, solved and judged.
#[derive(Clone, Debug)]
pub struct TipCandidate {
    /// The landmarks on shape 1 (its tips, most persistent first).
    pub landmarks1: Vec<usize>,
    /// The corresponding landmarks on shape 2.
    pub landmarks2: Vec<usize>,
    /// The assignment's descriptor cost (module doc, step 2).
    pub cost: f64,
    /// The orientation score of its functional map (module doc, step 4), in `[-1, 1]`.
    pub score: f64,
    /// The matching descriptors with these landmarks.
    pub descriptors: Descriptors,
    /// The solved functional map `fmap_12` (`k2 x k1`).
    pub fmap_12: Mat<f64>,
    /// Its point map `p2p_21`.
    pub p2p_21: Vec<usize>,
}

/// The judged candidates of [`match_tips`] and the one chosen.
#[derive(Clone, Debug)]
pub struct TipMatching {
    /// The tips of shape 1 and of shape 2.
    pub tips: [Vec<Tip>; 2],
    /// The candidates, cheapest assignment first.
    pub candidates: Vec<TipCandidate>,
    /// Index of the chosen candidate (the highest score).
    pub chosen: usize,
}

impl TipMatching {
    /// The chosen candidate.
    pub fn best(&self) -> &TipCandidate {
        &self.candidates[self.chosen]
    }
}

fn fmap_error(e: FmapError) -> TopoError {
    TopoError::InvalidArgument(format!("functional map: {e}"))
}

/// All permutations of `0..n` (`n <= 8`), in a fixed order.
fn permutations(n: usize) -> Vec<Vec<usize>> {
    let mut out = vec![Vec::new()];
    for m in 0..n {
        out = out
            .into_iter()
            .flat_map(|p| {
                (0..=p.len()).map(move |i| {
                    let mut q = p.clone();
                    q.insert(i, m);
                    q
                })
            })
            .collect();
    }
    out
}

/// Landmarks for a pair without any: the tips of both shapes, matched as in the module doc; the
/// candidates are solved with `descriptors` and `solve` (`solve.k1`, `solve.k2` the map's size) and
/// judged by the orientation score. Cost: module doc.
///
/// # Errors
/// [`TopoError::InvalidArgument`] for bad options, shapes whose parts disagree in size, a shape
/// without any tip, and those of the descriptors, the solve and the conversions.
pub fn match_tips(
    shape1: TipShape<'_>,
    shape2: TipShape<'_>,
    descriptors: &DescriptorOptions,
    solve: &SolveOptions,
    options: &TipOptions,
) -> Result<TipMatching, TopoError> {
    options.check()?;
    for (name, s) in [("shape 1", &shape1), ("shape 2", &shape2)] {
        if s.mesh.n_vertices() != s.basis.n() {
            return Err(TopoError::InvalidArgument(format!(
                "tips: {name}: the mesh has {} vertices but the basis {}",
                s.mesh.n_vertices(),
                s.basis.n()
            )));
        }
    }
    let t1 = tips(shape1.graph, shape1.basis, options)?;
    let t2 = tips(shape2.graph, shape2.basis, options)?;
    let p = t1.len().min(t2.len());
    if p == 0 {
        return Err(TopoError::InvalidArgument(
            "tips: a shape has no maximum of its HKS".into(),
        ));
    }
    // The WKS columns (no landmarks) describe the tips and carry the judge's operators.
    let w1 = matching_descriptors(shape1.basis, &[], descriptors).map_err(fmap_error)?;
    let w2 = matching_descriptors(shape2.basis, &[], descriptors).map_err(fmap_error)?;
    let distance = |i: usize, j: usize| -> f64 {
        (0..w1.ncols())
            .map(|c| (w1[(t1[i].vertex, c)] - w2[(t2[j].vertex, c)]).powi(2))
            .sum::<f64>()
            .sqrt()
    };
    let mut assignments: Vec<(f64, Vec<usize>)> = permutations(p)
        .into_iter()
        .map(|pi| ((0..p).map(|i| distance(i, pi[i])).sum(), pi))
        .collect();
    // Stable: equal costs keep the enumeration order.
    assignments.sort_by(|a, b| a.0.total_cmp(&b.0));
    let cheapest = assignments[0].0;
    assignments.retain(|a| a.0 <= options.candidate_ratio * cheapest);
    assignments.truncate(options.max_candidates);

    let kj = options.judge_k.min(solve.k1).min(solve.k2);
    let ops1 =
        orientation_operators(shape1.mesh, shape1.basis, kj, w1.as_ref()).map_err(fmap_error)?;
    let ops2 =
        orientation_operators(shape2.mesh, shape2.basis, kj, w2.as_ref()).map_err(fmap_error)?;
    let candidates: Vec<TipCandidate> = assignments
        .par_iter()
        .map(|(cost, pi)| {
            let landmarks1: Vec<usize> = (0..p).map(|i| t1[i].vertex).collect();
            let landmarks2: Vec<usize> = (0..p).map(|i| t2[pi[i]].vertex).collect();
            let d = Descriptors {
                d1: matching_descriptors(shape1.basis, &landmarks1, descriptors)
                    .map_err(fmap_error)?,
                d2: matching_descriptors(shape2.basis, &landmarks2, descriptors)
                    .map_err(fmap_error)?,
            };
            let fmap_12 = FmapProblem::with_meshes(
                shape1.mesh,
                shape1.basis,
                shape2.mesh,
                shape2.basis,
                &d,
                solve,
            )
            .and_then(|pr| pr.solve())
            .map_err(fmap_error)?;
            let p2p_21 = p2p_21_from_fmap_12(fmap_12.as_ref(), shape1.basis, shape2.basis)
                .map_err(fmap_error)?;
            let score = orientation_score(fmap_12.as_ref().submatrix(0, 0, kj, kj), &ops1, &ops2)
                .map_err(fmap_error)?;
            Ok(TipCandidate {
                landmarks1,
                landmarks2,
                cost: *cost,
                score,
                descriptors: d,
                fmap_12,
                p2p_21,
            })
        })
        .collect::<Result<_, TopoError>>()?;
    let chosen = (0..candidates.len()).fold(0, |b, i| {
        if candidates[i].score > candidates[b].score {
            i
        } else {
            b
        }
    });
    Ok(TipMatching {
        tips: [t1[..p].to_vec(), t2[..p].to_vec()],
        candidates,
        chosen,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn permutations_are_all_distinct() {
        for n in 0..6 {
            let mut p = permutations(n);
            let count = p.len();
            assert_eq!(count, (1..=n).product::<usize>().max(1));
            p.sort();
            p.dedup();
            assert_eq!(p.len(), count);
            assert!(p.iter().all(|q| {
                let mut s = q.clone();
                s.sort();
                s == (0..n).collect::<Vec<_>>()
            }));
        }
    }
}
