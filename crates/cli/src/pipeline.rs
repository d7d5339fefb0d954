//! The shape-matching pipeline shared by `tofu match` and `tofu bench`: per-shape preparation (basis,
//! matching descriptors) computed once, the initial map of Nogneng & Ovsjanikov 2017, and the
//! refinement methods as implementations of one small trait, so that new methods plug into the bench
//! without touching it.
//!
//! Direction: a pair maps SOURCE to TARGET. In the functional-map naming, shape 1 is the TARGET and
//! shape 2 the SOURCE: `p2p_21[x]` is the TARGET vertex of SOURCE vertex `x`, and `fmap_12`
//! (`k2 x k1`) carries functions on TARGET back to SOURCE.

use crate::error::CliError;
use faer::Mat;
use std::time::Instant;
use tofu_fmaps::convert::p2p_21_from_fmap_12;
use tofu_fmaps::descriptors::{matching_descriptors, DescriptorOptions};
use tofu_fmaps::icp::{icp_refine, IcpOptions};
use tofu_fmaps::solve::{fmap_12_from_descriptors, Descriptors, SolveOptions};
use tofu_fmaps::zoomout::{zoomout_refine, ZoomOutOptions};
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::TriMesh;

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
}

impl Default for PipelineOptions {
    fn default() -> Self {
        PipelineOptions {
            k: 50,
            zoomout_to: 100,
            descriptors: DescriptorOptions::default(),
            solve: SolveOptions::default(),
            icp: IcpOptions::default(),
        }
    }
}

impl PipelineOptions {
    /// Number of eigenpairs every shape needs.
    pub fn basis_size(&self) -> usize {
        self.k.max(self.zoomout_to).max(self.descriptors.k)
    }
}

/// A shape ready for matching: its mesh and eigenbasis.
pub struct PreparedShape {
    /// Name (file stem) for reports.
    pub name: String,
    /// The mesh.
    pub mesh: TriMesh,
    /// The first `basis_size()` eigenpairs.
    pub basis: Eigenbasis,
    /// Seconds spent on the basis.
    pub basis_seconds: f64,
}

impl PreparedShape {
    /// Compute the basis of `mesh`.
    pub fn new(name: String, mesh: TriMesh, options: &PipelineOptions) -> Result<Self, CliError> {
        let start = Instant::now();
        let basis = laplace_beltrami_basis(&mesh, options.basis_size(), &EigenOptions::default())
            .map_err(|e| CliError::new(format!("{name}: {e}")))?;
        Ok(PreparedShape {
            name,
            mesh,
            basis,
            basis_seconds: start.elapsed().as_secs_f64(),
        })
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
    /// Seconds spent on descriptors, the solve and the conversion.
    pub init_seconds: f64,
    /// The pipeline settings.
    pub options: &'a PipelineOptions,
}

/// A map produced by a method.
pub struct MapOutput {
    /// The functional map `fmap_12`.
    pub fmap_12: Mat<f64>,
    /// For each vertex of shape 2 (SOURCE), a vertex of shape 1 (TARGET).
    pub p2p_21: Vec<usize>,
}

/// A way to turn the initial map of a pair into a (better) map.
pub trait Method: Sync {
    /// The method's name in reports (`init`, `icp`, `zoomout`, ...).
    fn name(&self) -> &str;
    /// Compute the map from the pair's initial map.
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, CliError>;
}

/// The initial map itself, converted to point-to-point.
pub struct Init;

impl Method for Init {
    fn name(&self) -> &str {
        "init"
    }
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, CliError> {
        Ok(MapOutput {
            fmap_12: pair.init_fmap_12.clone(),
            p2p_21: pair.init_p2p_21.clone(),
        })
    }
}

/// ICP refinement (Ovsjanikov et al. 2012) of the initial map.
pub struct Icp;

impl Method for Icp {
    fn name(&self) -> &str {
        "icp"
    }
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, CliError> {
        let r = icp_refine(
            pair.init_fmap_12.as_ref(),
            &pair.shape1.basis,
            &pair.shape2.basis,
            &pair.options.icp,
        )?;
        Ok(MapOutput {
            fmap_12: r.fmap_12,
            p2p_21: r.p2p_21,
        })
    }
}

/// ZoomOut (Melzi et al. 2019) from `k` to `zoomout_to`.
pub struct ZoomOut;

impl Method for ZoomOut {
    fn name(&self) -> &str {
        "zoomout"
    }
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, CliError> {
        let k0 = pair.init_fmap_12.nrows();
        let r = zoomout_refine(
            pair.init_fmap_12.as_ref(),
            &pair.shape1.basis,
            &pair.shape2.basis,
            &ZoomOutOptions::from_to(k0, pair.options.zoomout_to),
        )?;
        Ok(MapOutput {
            fmap_12: r.fmap_12,
            p2p_21: r.p2p_21,
        })
    }
}

/// The method of this name, or an error listing the known ones.
pub fn method_by_name(name: &str) -> Result<Box<dyn Method>, CliError> {
    match name {
        "init" => Ok(Box::new(Init)),
        "icp" => Ok(Box::new(Icp)),
        "zoomout" => Ok(Box::new(ZoomOut)),
        other => Err(CliError::new(format!(
            "unknown method '{other}' (known: init, icp, zoomout)"
        ))),
    }
}

/// The initial map between `shape1` (TARGET) and `shape2` (SOURCE) from corresponding landmarks
/// (`landmarks1[i]` on shape 1 matches `landmarks2[i]` on shape 2).
pub fn initial_map<'a>(
    shape1: &'a PreparedShape,
    shape2: &'a PreparedShape,
    landmarks1: &[usize],
    landmarks2: &[usize],
    options: &'a PipelineOptions,
) -> Result<PairInput<'a>, CliError> {
    let start = Instant::now();
    let d1 = matching_descriptors(&shape1.basis, landmarks1, &options.descriptors)
        .map_err(|e| CliError::new(format!("{}: {e}", shape1.name)))?;
    let d2 = matching_descriptors(&shape2.basis, landmarks2, &options.descriptors)
        .map_err(|e| CliError::new(format!("{}: {e}", shape2.name)))?;
    let solve = SolveOptions {
        k1: options.k,
        k2: options.k,
        ..options.solve
    };
    let fmap = fmap_12_from_descriptors(
        &shape1.basis,
        &shape2.basis,
        &Descriptors { d1, d2 },
        &solve,
    )?;
    let p2p = p2p_21_from_fmap_12(fmap.as_ref(), &shape1.basis, &shape2.basis)?;
    Ok(PairInput {
        shape1,
        shape2,
        init_fmap_12: fmap,
        init_p2p_21: p2p,
        init_seconds: start.elapsed().as_secs_f64(),
        options,
    })
}
