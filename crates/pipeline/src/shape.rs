//! A shape ready for matching: mesh, edge graph, unit-area eigenbasis and, on demand, geodesics.
//!
//! Cost: the basis is `basis_size()` eigenpairs of the cotangent Laplacian (shift-invert Lanczos,
//! one sparse factorisation, `O(n k)` memory for the vectors); the heat-method geodesics add one
//! more factorisation; the exact geodesics a set-up linear in the mesh.

use crate::cache::{basis_key, BasisCache};
use crate::{PipelineError, PipelineOptions};
use std::time::Instant;
use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions, Eigenbasis};
use tofu_geometry::geodesic::{ExactGeodesics, GeodesicDistances, HeatGeodesics};
use tofu_geometry::TriMesh;
use tofu_persistence::Graph;

/// A shape ready for matching: its mesh, edge graph and eigenbasis, and (when a method or the
/// evaluation needs them) its heat-method geodesics.
pub struct PreparedShape {
    /// Name (file stem) for reports.
    pub name: String,
    /// The mesh.
    pub mesh: TriMesh,
    /// The edge graph of the mesh (persistence of functions on it).
    pub graph: Graph,
    /// The first `basis_size()` eigenpairs of the shape scaled to unit area
    /// ([`Eigenbasis::unit_area`], pyFM's `area_normalize`), so that shapes of different sizes
    /// are compared by their shapes: every functional map of the pipeline is between such bases.
    pub basis: Eigenbasis,
    /// The cached heat-method factorisation, if prepared with [`PreparedShape::with_geodesics`].
    pub geodesics: Option<HeatGeodesics>,
    /// The exact geodesics, if prepared with [`PreparedShape::with_exact_geodesics`].
    pub exact: Option<ExactGeodesics>,
    /// Seconds spent on the basis.
    pub basis_seconds: f64,
}

impl PreparedShape {
    /// Compute the basis and the edge graph of `mesh`.
    pub fn new(
        name: String,
        mesh: TriMesh,
        options: &PipelineOptions,
    ) -> Result<Self, PipelineError> {
        Self::new_cached(name, mesh, options, None)
    }

    /// As [`PreparedShape::new`], the basis read from `cache` when it holds this mesh's basis for
    /// these settings, and stored there otherwise ([`BasisCache`]).
    pub fn new_cached(
        name: String,
        mesh: TriMesh,
        options: &PipelineOptions,
        cache: Option<&BasisCache>,
    ) -> Result<Self, PipelineError> {
        let (n, need) = (mesh.n_vertices(), options.basis_size());
        if need >= n {
            return Err(PipelineError::on(
                &name,
                format!(
                    "the mesh has {n} vertices, too few for the {need} eigenpairs the settings need \
                     (the largest of k = {}, zoomout_to = {}, descriptor k = {}); lower them \
                     below {n}",
                    options.k, options.zoomout_to, options.descriptors.k
                ),
            ));
        }
        let start = Instant::now();
        let eigen = EigenOptions::default();
        let key = cache.map(|_| basis_key(&mesh, &format!("unit-area k={need} {eigen:?}")));
        let cached = match (cache, key) {
            (Some(c), Some(key)) => c.load(key, n, need),
            _ => None,
        };
        let basis = match cached {
            Some(b) => b,
            None => {
                let b = laplace_beltrami_basis(&mesh, need, &eigen)
                    .and_then(|b| b.unit_area())
                    .map_err(|e| PipelineError::on(&name, e))?;
                if let (Some(c), Some(key)) = (cache, key) {
                    c.store(key, &b)?;
                }
                b
            }
        };
        let basis_seconds = start.elapsed().as_secs_f64();
        let graph = Graph::from_edges(mesh.n_vertices(), &mesh.edges())
            .map_err(|e| PipelineError::on(&name, e))?;
        Ok(PreparedShape {
            name,
            mesh,
            graph,
            basis,
            geodesics: None,
            exact: None,
            basis_seconds,
        })
    }

    /// Also factor the heat method's systems (geodesic distances for regions and evaluation).
    pub fn with_geodesics(mut self) -> Result<Self, PipelineError> {
        let g = HeatGeodesics::new(&self.mesh).map_err(|e| PipelineError::on(&self.name, e))?;
        self.geodesics = Some(g);
        Ok(self)
    }

    /// Also set up the exact geodesics (evaluation with [`Geodesics::Exact`]).
    pub fn with_exact_geodesics(mut self) -> Result<Self, PipelineError> {
        let g = ExactGeodesics::new(&self.mesh).map_err(|e| PipelineError::on(&self.name, e))?;
        self.exact = Some(g);
        Ok(self)
    }

    /// Prepare what the evaluation with `kind` needs.
    pub fn for_evaluation(self, kind: Geodesics) -> Result<Self, PipelineError> {
        match kind {
            Geodesics::Exact if self.exact.is_none() => self.with_exact_geodesics(),
            Geodesics::Heat if self.geodesics.is_none() => self.with_geodesics(),
            _ => Ok(self),
        }
    }

    /// The distance solver of the evaluation with `kind`, or an error naming the shape if it was
    /// not prepared.
    pub fn evaluator(&self, kind: Geodesics) -> Result<&dyn GeodesicDistances, PipelineError> {
        let missing = || {
            PipelineError::on(
                &self.name,
                format!("the {kind:?} geodesics were not prepared (internal error)"),
            )
        };
        Ok(match kind {
            Geodesics::Exact => self.exact.as_ref().ok_or_else(missing)?,
            Geodesics::Heat => self.geodesics.as_ref().ok_or_else(missing)?,
        })
    }

    /// The heat-method geodesics, or an error naming the shape if they were not prepared.
    pub fn geodesics(&self) -> Result<&HeatGeodesics, PipelineError> {
        self.geodesics.as_ref().ok_or_else(|| {
            PipelineError::on(&self.name, "geodesics were not prepared (internal error)")
        })
    }
}

/// How geodesic errors are measured.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Geodesics {
    /// Exact polyhedral distances ([`ExactGeodesics`], early-terminated at each error): the
    /// distance the evaluation protocol means. The default.
    #[default]
    Exact,
    /// The heat method ([`HeatGeodesics`]): faster for maps with many large errors, about 3% low
    /// on FAUST's maps.
    Heat,
}

impl std::str::FromStr for Geodesics {
    type Err = PipelineError;
    /// `exact` or `heat`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s {
            "exact" => Ok(Geodesics::Exact),
            "heat" => Ok(Geodesics::Heat),
            _ => Err(PipelineError::Invalid(format!(
                "geodesics must be 'exact' or 'heat', not '{s}'"
            ))),
        }
    }
}
