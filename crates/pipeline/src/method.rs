//! Refinement methods: one small trait, so that a new method plugs into `match`, `bench` and the
//! Python package without touching them, and [`MethodSpec`], the typed, serde-able description of
//! a method that the front ends parse their own syntax into.

use crate::topo::{Topo, TopoSettings};
use crate::{PairInput, PipelineError};
use faer::Mat;
use tofu_fmaps::icp::icp_refine;
use tofu_fmaps::zoomout::{zoomout_refine, ZoomOutOptions};

/// A map produced by a method.
pub struct MapOutput {
    /// The functional map `fmap_12`.
    pub fmap_12: Mat<f64>,
    /// For each vertex of shape 2 (SOURCE), a vertex of shape 1 (TARGET).
    pub p2p_21: Vec<usize>,
}

macro_rules! map_output_from {
    ($($t:ty),*) => {$(
        impl From<$t> for MapOutput {
            fn from(r: $t) -> MapOutput {
                MapOutput {
                    fmap_12: r.fmap_12,
                    p2p_21: r.p2p_21,
                }
            }
        }
    )*};
}
map_output_from!(
    tofu_fmaps::icp::IcpResult,
    tofu_fmaps::zoomout::ZoomOutResult,
    tofu_topo::refine::Refinement
);

/// A way to turn the initial map of a pair into a (better) map.
pub trait Method: Sync {
    /// The method's name in reports (`init`, `icp`, `zoomout`, ...).
    fn name(&self) -> &str;
    /// Compute the map from the pair's initial map.
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, PipelineError>;
    /// Whether the method needs the heat-method geodesics of shape 1 (the TARGET), e.g. for
    /// Voronoi regions.
    fn needs_geodesics(&self) -> bool {
        false
    }
}

/// The initial map itself, converted to point-to-point.
pub struct Init;

impl Method for Init {
    fn name(&self) -> &str {
        "init"
    }
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, PipelineError> {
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
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, PipelineError> {
        let r = icp_refine(
            pair.init_fmap_12.as_ref(),
            &pair.shape1.basis,
            &pair.shape2.basis,
            &pair.options.icp,
        )?;
        Ok(r.into())
    }
}

/// ZoomOut (Melzi et al. 2019) from `k` to `zoomout_to`.
pub struct ZoomOut;

impl Method for ZoomOut {
    fn name(&self) -> &str {
        "zoomout"
    }
    fn run(&self, pair: &PairInput<'_>) -> Result<MapOutput, PipelineError> {
        let k0 = pair.init_fmap_12.nrows();
        check_zoomout(k0, pair.options.zoomout_to)?;
        let r = zoomout_refine(
            pair.init_fmap_12.as_ref(),
            &pair.shape1.basis,
            &pair.shape2.basis,
            &ZoomOutOptions::from_to(k0, pair.options.zoomout_to),
        )?;
        Ok(r.into())
    }
}

/// ZoomOut must grow the map: from `k0` to `to > k0` (ZoomOut to its own size would return the
/// map unchanged under ZoomOut's name).
pub(crate) fn check_zoomout(k0: usize, to: usize) -> Result<(), PipelineError> {
    if to <= k0 {
        return Err(PipelineError::Invalid(format!(
            "ZoomOut from k = {k0} to zoomout_to = {to} would not change the map: zoomout_to \
             must exceed k"
        )));
    }
    Ok(())
}

/// A method and its settings, as data (`{"method": "topo", "rounds": 5, ...}` in JSON).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(tag = "method", rename_all = "lowercase")]
pub enum MethodSpec {
    /// The initial map ([`Init`]).
    Init,
    /// ICP ([`Icp`]).
    Icp,
    /// ZoomOut ([`ZoomOut`]).
    Zoomout,
    /// The topological refinement and its variants ([`Topo`]).
    Topo(TopoSettings),
}

impl MethodSpec {
    /// The method, reported under `name` (e.g. the command line's spelling of it).
    ///
    /// # Errors
    /// [`PipelineError::Invalid`] for settings out of range (rounds, regions or draws of 0,
    /// negative or non-finite weights).
    pub fn build(&self, name: &str) -> Result<Box<dyn Method>, PipelineError> {
        Ok(match self {
            MethodSpec::Init => Box::new(Init),
            MethodSpec::Icp => Box::new(Icp),
            MethodSpec::Zoomout => Box::new(ZoomOut),
            MethodSpec::Topo(s) => Box::new(Topo::new(name.to_string(), s.clone())?),
        })
    }
}
