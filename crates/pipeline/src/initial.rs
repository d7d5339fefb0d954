//! The settings of the pipeline and the initial map of a pair: matching descriptors with given
//! landmarks or with the shapes' tips, then the functional-map solve (Nogneng & Ovsjanikov 2017,
//! with the orientation term of Ren et al. 2018) and its point-to-point conversion.

use crate::{PipelineError, PreparedShape};
use faer::Mat;
use std::time::Instant;
use tofu_fmaps::convert::p2p_21_from_fmap_12;
use tofu_fmaps::descriptors::{matching_descriptors, DescriptorOptions};
use tofu_fmaps::icp::IcpOptions;
use tofu_fmaps::solve::{fmap_12_from_shapes, Descriptors, SolveOptions};
use tofu_topo::tips::{match_tips, TipOptions, TipShape};

/// The pipeline's orientation weight (the solve's `w_orient`; the library's default is 0, which
/// needs no meshes): chosen on the 40 FAUST validation pairs of `bench/pairs/`; see
/// `docs/experiments/2026-12-18-from-rustdoc.md`.
pub const DEFAULT_W_ORIENT: f64 = 0.3;

/// Settings of the pipeline.
#[derive(Debug, Clone)]
pub struct PipelineOptions {
    /// Size of the initial functional map (k1 = k2; the paper and pyFM's anchor: 50).
    pub k: usize,
    /// Final size of ZoomOut (default 100); the basis is computed with this many eigenpairs.
    pub zoomout_to: usize,
    /// Matching descriptors (WKS + wave kernel maps of the landmarks).
    pub descriptors: DescriptorOptions,
    /// Weights of the functional-map solve.
    pub solve: SolveOptions,
    /// ICP iterations.
    pub icp: IcpOptions,
    /// Tips as landmarks ([`Landmarks::Tips`]).
    pub tips: TipOptions,
}

impl Default for PipelineOptions {
    fn default() -> Self {
        PipelineOptions {
            k: 50,
            zoomout_to: 100,
            descriptors: DescriptorOptions::default(),
            solve: SolveOptions {
                w_orient: DEFAULT_W_ORIENT,
                ..SolveOptions::default()
            },
            icp: IcpOptions::default(),
            tips: TipOptions::default(),
        }
    }
}

impl PipelineOptions {
    /// Number of eigenpairs every shape needs.
    pub fn basis_size(&self) -> usize {
        self.k.max(self.zoomout_to).max(self.descriptors.k)
    }
}

/// The initial map of a pair and what refinements need.
pub struct PairInput<'a> {
    /// Shape 1 (the TARGET).
    pub shape1: &'a PreparedShape,
    /// Shape 2 (the SOURCE).
    pub shape2: &'a PreparedShape,
    /// The Nogneng-Ovsjanikov map, `k x k`.
    pub init_fmap_12: Mat<f64>,
    /// Its point-to-point conversion.
    pub init_p2p_21: Vec<usize>,
    /// The landmarks of the initial map on shape 1 (given, or the chosen tips).
    pub landmarks1: Vec<usize>,
    /// The corresponding landmarks on shape 2.
    pub landmarks2: Vec<usize>,
    /// The matching descriptors of both shapes (vertex-wise), for methods with a data term.
    pub descriptors: Descriptors,
    /// Seconds spent on descriptors, the solve and the conversion.
    pub init_seconds: f64,
    /// The pipeline settings.
    pub options: &'a PipelineOptions,
}

/// Where the landmarks of an initial map come from.
#[derive(Clone, Copy, Debug)]
pub enum Landmarks<'a> {
    /// Corresponding vertices given by the user: `.0[i]` on shape 1 matches `.1[i]` on shape 2.
    Given(&'a [usize], &'a [usize]),
    /// The tips of both shapes, matched and judged by [`tofu_topo::tips::match_tips`].
    Tips,
}

impl Landmarks<'_> {
    /// A one-word description for reports.
    pub fn describe(&self) -> String {
        match self {
            Landmarks::Given(l, _) => format!("{} landmarks", l.len()),
            Landmarks::Tips => "landmarks from the tips".into(),
        }
    }
}

/// The initial map between `shape1` (TARGET) and `shape2` (SOURCE): descriptors with the given
/// landmarks (or none), or with the shapes' tips ([`Landmarks::Tips`]), then the solve.
pub fn initial_map<'a>(
    shape1: &'a PreparedShape,
    shape2: &'a PreparedShape,
    landmarks: Landmarks<'_>,
    options: &'a PipelineOptions,
) -> Result<PairInput<'a>, PipelineError> {
    let start = Instant::now();
    let solve = SolveOptions {
        k1: options.k,
        k2: options.k,
        ..options.solve
    };
    let (landmarks1, landmarks2, descriptors, fmap, p2p) = match landmarks {
        Landmarks::Given(l1, l2) => {
            let d1 = matching_descriptors(&shape1.basis, l1, &options.descriptors)
                .map_err(|e| PipelineError::on(&shape1.name, e))?;
            let d2 = matching_descriptors(&shape2.basis, l2, &options.descriptors)
                .map_err(|e| PipelineError::on(&shape2.name, e))?;
            let descriptors = Descriptors { d1, d2 };
            let fmap = fmap_12_from_shapes(
                &shape1.mesh,
                &shape1.basis,
                &shape2.mesh,
                &shape2.basis,
                &descriptors,
                &solve,
            )?;
            let p2p = p2p_21_from_fmap_12(fmap.as_ref(), &shape1.basis, &shape2.basis)?;
            (l1.to_vec(), l2.to_vec(), descriptors, fmap, p2p)
        }
        Landmarks::Tips => {
            let shape = |s: &'a PreparedShape| TipShape {
                mesh: &s.mesh,
                basis: &s.basis,
                graph: &s.graph,
            };
            let m = match_tips(
                shape(shape1),
                shape(shape2),
                &options.descriptors,
                &solve,
                &options.tips,
            )
            .map_err(|e| PipelineError::on(format!("{} -> {}", shape2.name, shape1.name), e))?;
            let best = m.candidates.into_iter().nth(m.chosen).expect("chosen");
            (
                best.landmarks1,
                best.landmarks2,
                best.descriptors,
                best.fmap_12,
                best.p2p_21,
            )
        }
    };
    Ok(PairInput {
        shape1,
        shape2,
        init_fmap_12: fmap,
        init_p2p_21: p2p,
        landmarks1,
        landmarks2,
        descriptors,
        init_seconds: start.elapsed().as_secs_f64(),
        options,
    })
}
