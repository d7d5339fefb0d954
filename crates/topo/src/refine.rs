//! The paper's refinement schedules for functional maps (sections 7.3 and 7.4), their ablation and
//! their variants.
//!
//! # One round
//! A round with `n` regions, from the current `C = fmap_12` (`k2 x k1`):
//!
//! 1. **regions**: `n` seeds on the carrying shape(s) ([`Carrier`]), drawn by [`SeedSampling`] from a
//!    seed derived from [`RefineOptions::seed`] and the round index only
//!    ([`round_seed`]), and their geodesic Voronoi cells ([`crate::regions::geodesic_regions`]);
//! 2. **energy**: at most [`RefineOptions::iterations`] L-BFGS iterations on
//!    `E(C) = E_cont-kind(C) + w ||C A - B||_F^2 + w_p ||C - C_start||_F^2 + w_l sum_ij M_ij C_ij^2`
//!    ([`crate::continuity`], [`DataTerm`], [`RefineOptions::proximity`],
//!    [`RefineOptions::laplacian`]; the last three off by default) from the current `C`;
//! 3. **projection**: `C -> p2p_21 -> C`, i.e. `p2p_21 = ` the point map of `C` ([`Conversion`]),
//!    then `C = Phi2^+ Pi_21 Phi1` ([`tofu_fmaps::convert::fmap_12_from_p2p_21`]).
//!
//! `refine_74` repeats this `R` times with `n` regions each (the paper: `R` unspecified, `n = 5`,
//! 12 iterations); `refine_73` runs one round per entry of a list of region counts (the paper:
//! `n = 5, 15, ..., 45`). With `iterations = 0` step 2 is skipped and the rest is identical — the
//! same regions are drawn, since they depend on the seed and the round only — which is the
//! ablation `proj` (`C -> p2p -> C` rounds; the energies are still evaluated for the log).
//!
//! # The constraint
//! `C` maps the constant function to the constant function: its first column is fixed to
//! [`tofu_fmaps::solve::constant_first_column`] (the coefficients on shape 2 of the constant with
//! the mean value of shape 1's first basis function). The optimisation runs over the other
//! `k2 (k1 - 1)` entries only, so the constraint holds *exactly* (not as a penalty, and without
//! projections that would leave rounding drift): it is imposed on the starting map, kept through
//! L-BFGS, and re-imposed after each projection (where `Phi2^+ Pi_21 Phi1` reproduces it up to the
//! rounding of the basis' first vector). This is the reduced problem that
//! [`tofu_optim::minimize_projected`] would solve, without its projections.
//!
//! # Example
//! ```
//! use tofu_geometry::{shapes::{bumpy_sphere, perturbed}, geodesic::HeatGeodesics};
//! use tofu_geometry::eigen::{laplace_beltrami_basis, EigenOptions};
//! use tofu_persistence::Graph;
//! use tofu_topo::refine::{refine_74, RefineOptions, RefinePair};
//!
//! let m1 = bumpy_sphere(2, 3, 1);
//! let m2 = perturbed(&m1, 0.1, 2)?; // same vertex order: the ground truth is the identity
//! let (k, eo) = (12, EigenOptions::default());
//! let (b1, b2) = (laplace_beltrami_basis(&m1, k, &eo)?, laplace_beltrami_basis(&m2, k, &eo)?);
//! let g1 = Graph::from_edges(m1.n_vertices(), &m1.edges())?;
//! let g2 = Graph::from_edges(m2.n_vertices(), &m2.edges())?;
//! let (h1, h2) = (HeatGeodesics::new(&m1)?, HeatGeodesics::new(&m2)?);
//! let pair = RefinePair::new(&b1, &g1, &h1, &b2, &g2, &h2, k, k)?;
//! let identity: Vec<usize> = (0..m2.n_vertices()).collect();
//! let c0 = pair.fmap_12(&identity)?; // or the descriptor solve of tofu_fmaps
//! let topo = refine_74(&pair, c0.as_ref(), 3, 5, &RefineOptions::default())?;
//! let proj = refine_74(&pair, c0.as_ref(), 3, 5, &RefineOptions::default().projection_only())?;
//! assert_eq!(topo.rounds[0].seeds1, proj.rounds[0].seeds1); // the same regions
//! assert!(topo.rounds.iter().all(|r| r.energy_after <= r.energy_before));
//! assert_eq!(topo.p2p_21.len(), m2.n_vertices());
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
//!
//! # Timing
//! Every [`RoundLog`] splits its wall time into the region sampling (distance fields, cells,
//! coefficients), the energy (every evaluation: L-BFGS's and the logged values) and the conversion
//! (`C -> p2p_21 -> C`, twice per round with a [`Guard`]).

use crate::continuity::{ContinuityEnergy, Direction, MapEnergy, SpectralShape};
use crate::regions::{geodesic_regions, Sampling};
use crate::TopoError;
use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use std::time::Instant;
use tofu_fmaps::convert::{fmap_12_from_p2p_21, p2p_21_from_fmap_12_adjoint};
use tofu_fmaps::nearest::{nearest_rows, nearest_rows_clustered, PointClusters};
use tofu_fmaps::solve::{constant_first_column, laplacian_mask, LaplacianMask};
use tofu_fmaps::FmapError;
use tofu_geometry::eigen::Eigenbasis;
use tofu_geometry::geodesic::HeatGeodesics;
use tofu_optim::{minimize, LbfgsOptions, StopReason};
use tofu_persistence::Graph;

/// The paper's section 7.4: number of regions per round.
pub const PAPER_74_REGIONS: usize = 5;
/// Default number of rounds of [`refine_74`] (the paper does not say; 5).
pub const PAPER_74_ROUNDS: usize = 5;
/// The paper's section 7.4: L-BFGS iterations per round.
pub const PAPER_74_ITERATIONS: usize = 12;
/// The paper's section 7.3: region counts of the successive rounds.
pub const PAPER_73_REGIONS: [usize; 5] = [5, 15, 25, 35, 45];

fn fmap_error(e: FmapError) -> TopoError {
    TopoError::InvalidArgument(format!("functional map: {e}"))
}

/// Which shape carries the regions (the paper leaves it open; its text puts them on the source).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Carrier {
    /// Regions on shape 1, images `Phi2 C a_r` on shape 2 (Eq. 10-11 as written). Default.
    #[default]
    Source,
    /// Regions on shape 2, carried to shape 1 by the adjoint `C^T`
    /// ([`crate::continuity::Direction::Adjoint`]).
    Target,
    /// The symmetric energy: `n` regions on each shape (independent seeds), the sum of both.
    Both,
}

/// How the seeds of a round are drawn from its seed ([`round_seed`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum SeedSampling {
    /// Uniformly random distinct vertices ([`Sampling::Random`] with the round seed). Default (the
    /// paper: "we randomly sample n points").
    #[default]
    Random,
    /// Farthest-point sampling from the vertex `round_seed % n_vertices`.
    Farthest,
}

/// The point map used by the projection step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Conversion {
    /// `p2p_21[y] = argmin_x ||Phi2[y, :k2] - (Phi1[:, :k1] C^T)[x, :]||` (the conversion of
    /// [`tofu_fmaps::convert::p2p_21_from_fmap_12`], Ovsjanikov et al. 2012; the paper's "basic
    /// procedure"), with one grouping of shape 1's vertices reused for the pruned search. Default.
    #[default]
    Nearest,
    /// `p2p_21[y] = argmin_x ||(Phi2 C)[y, :] - Phi1[x, :k1]||`
    /// ([`tofu_fmaps::convert::p2p_21_from_fmap_12_adjoint`]).
    Adjoint,
}

/// Descriptor preservation `w ||C A - B||_F^2` with reduced descriptors `A = Phi1^T A1 D1`
/// (`k1 x d`) and `B = Phi2^T A2 D2` (`k2 x d`), added to the energy so that long runs cannot
/// drift from the descriptors. Gradient `2 w (C A - B) A^T`, cost `4 k1 k2 d` flops.
#[derive(Debug, Clone)]
pub struct DataTerm {
    /// The weight `w >= 0`.
    pub weight: f64,
    /// `A`, `k1 x d`.
    pub a: Mat<f64>,
    /// `B`, `k2 x d`.
    pub b: Mat<f64>,
}

impl DataTerm {
    /// Reduce descriptors `d1` (`n1 x d`) and `d2` (`n2 x d`) in the first `k1` / `k2` basis
    /// functions: `A = Phi1[:, :k1]^T A1 D1`, `B = Phi2[:, :k2]^T A2 D2`. Cost `2 d (n1 k1 + n2 k2)`.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if the weight is negative or not finite, the descriptor
    /// matrices do not match their bases or each other, or a descriptor is not finite.
    #[allow(clippy::too_many_arguments)]
    pub fn from_descriptors(
        weight: f64,
        basis1: &Eigenbasis,
        d1: MatRef<'_, f64>,
        k1: usize,
        basis2: &Eigenbasis,
        d2: MatRef<'_, f64>,
        k2: usize,
    ) -> Result<DataTerm, TopoError> {
        if !(weight >= 0.0 && weight.is_finite()) {
            return Err(TopoError::InvalidArgument(format!(
                "data weight {weight} must be finite and >= 0"
            )));
        }
        if d1.ncols() != d2.ncols() || d1.nrows() != basis1.n() || d2.nrows() != basis2.n() {
            return Err(TopoError::InvalidArgument(format!(
                "descriptors {} x {} and {} x {} for shapes of {} and {} vertices",
                d1.nrows(),
                d1.ncols(),
                d2.nrows(),
                d2.ncols(),
                basis1.n(),
                basis2.n()
            )));
        }
        let reduce = |basis: &Eigenbasis, d: MatRef<'_, f64>, k: usize| {
            if k == 0 || k > basis.k() {
                return Err(TopoError::InvalidArgument(format!(
                    "k = {k} must be in 1..={}",
                    basis.k()
                )));
            }
            if (0..d.ncols()).any(|j| d.col(j).iter().any(|v| !v.is_finite())) {
                return Err(TopoError::InvalidArgument(
                    "a descriptor value is not finite".into(),
                ));
            }
            let weighted = Mat::from_fn(d.nrows(), d.ncols(), |i, j| basis.mass[i] * d[(i, j)]);
            let mut out = Mat::zeros(k, d.ncols());
            matmul(
                out.as_mut(),
                Accum::Replace,
                basis.vectors.as_ref().subcols(0, k).transpose(),
                weighted.as_ref(),
                1.0,
                Par::Seq,
            );
            Ok(out)
        };
        Ok(DataTerm {
            weight,
            a: reduce(basis1, d1, k1)?,
            b: reduce(basis2, d2, k2)?,
        })
    }

    /// `w ||C A - B||^2` at `c` (`k2 x k1`), with the gradient `2 w (C A - B) A^T` **added** into
    /// `grad` (column-major `vec(C)`, length `k2 k1`) when given. Cost `4 k1 k2 d` flops.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `c` is not `B.nrows() x A.nrows()` or `grad` has the wrong
    /// length.
    pub fn evaluate(&self, c: MatRef<'_, f64>, grad: Option<&mut [f64]>) -> Result<f64, TopoError> {
        if c.nrows() != self.b.nrows() || c.ncols() != self.a.nrows() {
            return Err(TopoError::InvalidArgument(format!(
                "the map is {} x {} but the data term needs {} x {}",
                c.nrows(),
                c.ncols(),
                self.b.nrows(),
                self.a.nrows()
            )));
        }
        if let Some(g) = grad.as_ref() {
            if g.len() != c.nrows() * c.ncols() {
                return Err(TopoError::InvalidArgument(format!(
                    "gradient buffer of {} entries for a {} x {} map",
                    g.len(),
                    c.nrows(),
                    c.ncols()
                )));
            }
        }
        Ok(self.value_and_gradient(c, grad))
    }

    /// The unweighted residual `||C A - B||_F^2` (shapes checked by the caller).
    fn residual(&self, c: MatRef<'_, f64>) -> f64 {
        let mut r = Mat::zeros(c.nrows(), self.a.ncols());
        matmul(
            r.as_mut(),
            Accum::Replace,
            c,
            self.a.as_ref(),
            1.0,
            Par::Seq,
        );
        r -= &self.b;
        r.squared_norm_l2()
    }

    fn value_and_gradient(&self, c: MatRef<'_, f64>, grad: Option<&mut [f64]>) -> f64 {
        if self.weight == 0.0 {
            return 0.0;
        }
        let mut r = Mat::zeros(c.nrows(), self.a.ncols());
        matmul(
            r.as_mut(),
            Accum::Replace,
            c,
            self.a.as_ref(),
            1.0,
            Par::Seq,
        );
        r -= &self.b;
        let value = self.weight * r.squared_norm_l2();
        if let Some(g) = grad {
            let mut gm = Mat::zeros(c.nrows(), c.ncols());
            matmul(
                gm.as_mut(),
                Accum::Replace,
                r.as_ref(),
                self.a.as_ref().transpose(),
                2.0 * self.weight,
                Par::Seq,
            );
            let rows = c.nrows();
            for j in 0..c.ncols() {
                for i in 0..rows {
                    g[i + rows * j] += gm[(i, j)];
                }
            }
        }
        value
    }
}

/// A safety net for the energy step. The continuity energies cannot tell a map from its mirror
/// image (a left-right flip is as continuous as the ground truth), and on FAUST a few rounds of
/// `topo` sometimes carry a partly flipped map to a fully flipped one. With a guard, each round also
/// projects its *starting* map (the `proj` step, one more conversion) and keeps that instead of
/// the optimised-and-projected map when the latter's descriptor residual
/// `||C A - B||_F^2` ([`DataTerm`]; its weight is ignored) exceeds `(1 + tolerance)` times the
/// former's. It did not prevent flips on the FAUST pairs it was tried on
/// (`docs/experiments/2026-12-18-from-rustdoc.md`): kept as an option for experiments; not a
/// default.
#[derive(Debug, Clone)]
pub struct Guard {
    /// The reduced descriptors `A`, `B` of the residual (the weight is not used).
    pub descriptors: DataTerm,
    /// Relative tolerance `>= 0` (0: keep the optimised map only if its residual is not larger).
    pub tolerance: f64,
}

/// Options of [`refine_74`] and [`refine_73`]; every choice the paper leaves open, with its
/// default.
#[derive(Debug, Clone)]
pub struct RefineOptions {
    /// L-BFGS iterations per round (default: 12, the paper's 7.4); `0` is the ablation `proj`.
    pub iterations: usize,
    /// Seed of the region draws (default: 0); round `t` uses [`round_seed`]`(seed, t)`.
    pub seed: u64,
    /// How seeds are drawn (default: random).
    pub sampling: SeedSampling,
    /// The energy of each region's image (default: [`MapEnergy::Persist`], Eq. 11).
    pub energy: MapEnergy,
    /// Which shape carries the regions (default: source).
    pub carrier: Carrier,
    /// The conversion of the projection step (default: nearest, the paper's basic procedure).
    pub conversion: Conversion,
    /// Weight of the continuity energy (default: 1). `0` with a regulariser below gives the ablation
    /// "L-BFGS on the regularisers alone" (the energy is then only evaluated for the log).
    pub continuity_weight: f64,
    /// Optional descriptor-preservation term (default: none, i.e. weight 0).
    pub data: Option<DataTerm>,
    /// Optional safety net against the energy pushing a map to a global flip (default: none).
    pub guard: Option<Guard>,
    /// Weight `w_p` of the proximity term `w_p ||C - C_start||_F^2`, `C_start` the round's starting
    /// map: a trust region that keeps L-BFGS near the map it started from (default: 0).
    pub proximity: f64,
    /// Weight `w_l` of Laplacian commutativity `w_l sum_ij M_ij C_ij^2` with the mask `M` of
    /// [`RefineOptions::laplacian_mask`] on the spectra normalised as in the fmaps solve (default: 0).
    pub laplacian: f64,
    /// The mask of the Laplacian term (default: [`LaplacianMask::Resolvent`]` { gamma: 0.5 }`,
    /// pyFM's).
    pub laplacian_mask: LaplacianMask,
    /// The L-BFGS settings (default: memory 10, weak Wolfe, `gradient_tolerance = 1e-10`,
    /// `energy_tolerance = 1e-12`); `max_iterations` and `max_evaluations` are replaced by
    /// `iterations` and `10 * iterations`.
    pub lbfgs: LbfgsOptions,
}

impl Default for RefineOptions {
    fn default() -> Self {
        RefineOptions {
            iterations: PAPER_74_ITERATIONS,
            seed: 0,
            sampling: SeedSampling::Random,
            energy: MapEnergy::Persist,
            carrier: Carrier::Source,
            conversion: Conversion::Nearest,
            continuity_weight: 1.0,
            data: None,
            guard: None,
            proximity: 0.0,
            laplacian: 0.0,
            laplacian_mask: LaplacianMask::Resolvent { gamma: 0.5 },
            lbfgs: LbfgsOptions {
                gradient_tolerance: 1e-10,
                energy_tolerance: 1e-12,
                ..LbfgsOptions::default()
            },
        }
    }
}

impl RefineOptions {
    /// The ablation `proj`: these options with `iterations = 0` (same regions, no energy).
    pub fn projection_only(&self) -> RefineOptions {
        RefineOptions {
            iterations: 0,
            ..self.clone()
        }
    }
}

/// What one round did.
#[derive(Debug, Clone)]
pub struct RoundLog {
    /// Round index (0-based).
    pub round: usize,
    /// Regions per carrying shape.
    pub n_regions: usize,
    /// The seed the round's regions were drawn from ([`round_seed`]).
    pub seed: u64,
    /// Seed vertices on shape 1 (empty unless the source carries regions).
    pub seeds1: Vec<usize>,
    /// Seed vertices on shape 2 (empty unless the target carries regions).
    pub seeds2: Vec<usize>,
    /// The round's objective (weighted continuity energy of the round's regions plus the enabled
    /// data, proximity and Laplacian terms) at the round's starting map.
    pub energy_before: f64,
    /// Energy after L-BFGS (equal to `energy_before` when `iterations = 0`).
    pub energy_after: f64,
    /// Energy of the same regions at the projected map that ends the round.
    pub energy_after_projection: f64,
    /// Frobenius norm of the round's starting map `||C||_F`.
    pub norm_before: f64,
    /// Frobenius norm after L-BFGS (before the projection). The continuity energies vanish as the
    /// non-constant columns shrink to zero, so a falling norm means the energy was lowered by
    /// shrinking the map rather than by making it more continuous.
    pub norm_after: f64,
    /// `||C_after - C_before||_F`: how far L-BFGS moved the map (0 when it did not run).
    pub change: f64,
    /// Whether the [`Guard`] replaced the round's result by the projection of its starting map.
    pub fell_back: bool,
    /// L-BFGS iterations taken.
    pub iterations: usize,
    /// Energy evaluations by L-BFGS.
    pub evaluations: usize,
    /// Why L-BFGS stopped (`None` when it did not run).
    pub stop: Option<StopReason>,
    /// Fraction of shape 2's vertices whose image `p2p_21[y]` differs from the previous round's
    /// (for round 0: from the point map of the starting map).
    pub moved_fraction: f64,
    /// Seconds spent drawing regions (distance fields, cells, coefficients, reference diagrams).
    pub seconds_regions: f64,
    /// Seconds spent evaluating the energy (every evaluation of the round).
    pub seconds_energy: f64,
    /// Seconds spent in L-BFGS outside the evaluations (two-loop recursion, line search).
    pub seconds_optimizer: f64,
    /// Seconds spent in the projection `C -> p2p_21 -> C` (two of them with a [`Guard`]).
    pub seconds_conversion: f64,
}

/// The result of a refinement.
#[derive(Debug, Clone)]
pub struct Refinement {
    /// The final map `fmap_12` (`k2 x k1`), first column the constant column exactly.
    pub fmap_12: Mat<f64>,
    /// The final point map `p2p_21` (length `n2`), the one the last projection produced (for an
    /// empty schedule: the point map of the starting map).
    pub p2p_21: Vec<usize>,
    /// The point map of the starting map (after imposing the constant column).
    pub initial_p2p_21: Vec<usize>,
    /// One entry per round.
    pub rounds: Vec<RoundLog>,
}

/// A pair of shapes ready for refinement: both bases truncated to `k1` / `k2`, their graphs and
/// geodesics, the constant column and the grouping of shape 1's vertices used by the conversion.
/// Build once per pair (cost `O(n k)` plus the grouping, `2 n1^2 k1 / 64` flops).
pub struct RefinePair<'a> {
    basis1: &'a Eigenbasis,
    basis2: &'a Eigenbasis,
    graph1: &'a Graph,
    graph2: &'a Graph,
    geo1: &'a HeatGeodesics,
    geo2: &'a HeatGeodesics,
    shape1: SpectralShape<'a>,
    shape2: SpectralShape<'a>,
    k1: usize,
    k2: usize,
    constant_column: Vec<f64>,
    clusters: Option<PointClusters>,
}

/// Below this many vertices on shape 1 the conversion uses the dense exact search.
const CLUSTER_MIN_POINTS: usize = 2048;

impl<'a> RefinePair<'a> {
    /// The pair (shape 1: `basis1`, `graph1`, `geo1`; shape 2 likewise) for maps `fmap_12` of size
    /// `k2 x k1`. The three objects of a shape must belong to the same mesh.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if the vertex counts of a shape's objects differ, a `k` is 0
    /// or exceeds its basis, or [`constant_first_column`] fails (non-positive area).
    #[allow(clippy::too_many_arguments)]
    pub fn new(
        basis1: &'a Eigenbasis,
        graph1: &'a Graph,
        geo1: &'a HeatGeodesics,
        basis2: &'a Eigenbasis,
        graph2: &'a Graph,
        geo2: &'a HeatGeodesics,
        k1: usize,
        k2: usize,
    ) -> Result<RefinePair<'a>, TopoError> {
        for (name, basis, geo) in [("1", basis1, geo1), ("2", basis2, geo2)] {
            if geo.n_vertices() != basis.n() {
                return Err(TopoError::InvalidArgument(format!(
                    "shape {name}: geodesics on {} vertices but the basis on {}",
                    geo.n_vertices(),
                    basis.n()
                )));
            }
        }
        let shape1 = SpectralShape::new(graph1, basis1, k1)?;
        let shape2 = SpectralShape::new(graph2, basis2, k2)?;
        let constant_column = constant_first_column(basis1, basis2, k2).map_err(fmap_error)?;
        let phi1 = basis1.vectors.as_ref().subcols(0, k1);
        let clusters = if basis1.n() >= CLUSTER_MIN_POINTS {
            Some(PointClusters::from_points(phi1).map_err(fmap_error)?)
        } else {
            None
        };
        Ok(RefinePair {
            basis1,
            basis2,
            graph1,
            graph2,
            geo1,
            geo2,
            shape1,
            shape2,
            k1,
            k2,
            constant_column,
            clusters,
        })
    }

    /// `(k1, k2)`: the map is `k2 x k1`.
    pub fn dims(&self) -> (usize, usize) {
        (self.k1, self.k2)
    }

    /// The fixed first column of every map (`k2` values, [`constant_first_column`]).
    pub fn constant_column(&self) -> &[f64] {
        &self.constant_column
    }

    /// Shape 1 as the energies see it.
    pub fn shape1(&self) -> &SpectralShape<'a> {
        &self.shape1
    }

    /// Shape 2 as the energies see it.
    pub fn shape2(&self) -> &SpectralShape<'a> {
        &self.shape2
    }

    fn check_map(&self, c: MatRef<'_, f64>) -> Result<(), TopoError> {
        if c.nrows() != self.k2 || c.ncols() != self.k1 {
            return Err(TopoError::InvalidArgument(format!(
                "fmap_12 is {} x {} but the pair was built for {} x {} (k2 x k1)",
                c.nrows(),
                c.ncols(),
                self.k2,
                self.k1
            )));
        }
        Ok(())
    }

    /// The point map `p2p_21` of `c` (`k2 x k1`) by `conversion`. Cost: the embedding
    /// `2 n1 k1 k2` flops plus the exact nearest-neighbour search (pruned by the pair's grouping on
    /// large meshes) for [`Conversion::Nearest`]; see the fmaps crate for [`Conversion::Adjoint`].
    ///
    /// # Errors
    /// If `c` has the wrong shape or non-finite entries.
    pub fn p2p_21(
        &self,
        c: MatRef<'_, f64>,
        conversion: Conversion,
    ) -> Result<Vec<usize>, TopoError> {
        self.check_map(c)?;
        let phi1 = self.basis1.vectors.as_ref().subcols(0, self.k1);
        let phi2 = self.basis2.vectors.as_ref().subcols(0, self.k2);
        match conversion {
            Conversion::Nearest => {
                let mut emb = Mat::zeros(phi1.nrows(), self.k2);
                matmul(
                    emb.as_mut(),
                    Accum::Replace,
                    phi1,
                    c.transpose(),
                    1.0,
                    Par::Seq,
                );
                match &self.clusters {
                    Some(cl) => nearest_rows_clustered(emb.as_ref(), phi2, cl),
                    None => nearest_rows(emb.as_ref(), phi2),
                }
                .map_err(fmap_error)
            }
            Conversion::Adjoint => {
                p2p_21_from_fmap_12_adjoint(c, self.basis1, self.basis2).map_err(fmap_error)
            }
        }
    }

    /// The map `Phi2^+ Pi_21 Phi1` (`k2 x k1`) of a point map, with the first column set to
    /// [`RefinePair::constant_column`]. Cost `2 n2 k1 k2` flops.
    ///
    /// # Errors
    /// If `p2p_21` is not a map from shape 2 to shape 1.
    pub fn fmap_12(&self, p2p_21: &[usize]) -> Result<Mat<f64>, TopoError> {
        let mut c = fmap_12_from_p2p_21(p2p_21, self.basis1, self.basis2, self.k1, self.k2)
            .map_err(fmap_error)?;
        self.impose_constant(&mut c);
        Ok(c)
    }

    /// `c` with its first column replaced by the constant column.
    fn impose_constant(&self, c: &mut Mat<f64>) {
        for (i, &v) in self.constant_column.iter().enumerate() {
            c[(i, 0)] = v;
        }
    }

    /// The continuity energy of each point map of `maps`, converted to `k2 x k1` functional maps
    /// ([`RefinePair::fmap_12`]), on one common draw of `n` regions per carrying shape (seed `seed`,
    /// `options.sampling`, `options.carrier`, `options.energy`; the other options are ignored):
    /// an unsupervised judge between candidate maps of the same pair. A map that sends part of a
    /// region to one place and the rest elsewhere (a limb sent to its mirror limb while the body
    /// stays direct) has images with several maxima and a higher energy; a global mirror image is
    /// exactly as continuous as the right map and scores alike. Cost: the regions (`n` distance
    /// fields per carrying shape) plus, per map, one conversion (`2 n2 k1 k2` flops) and one
    /// energy evaluation.
    ///
    /// # Errors
    /// If a map is not a map from shape 2 to shape 1, `n` is 0 or exceeds a shape's vertices, or
    /// an energy fails (non-finite values).
    pub fn continuity_of(
        &self,
        maps: &[&[usize]],
        n: usize,
        seed: u64,
        options: &RefineOptions,
    ) -> Result<Vec<f64>, TopoError> {
        let (mut energies, _, _) = self.round_energies(n, seed, options)?;
        maps.iter()
            .map(|p2p| {
                let c = self.fmap_12(p2p)?;
                energies
                    .iter_mut()
                    .map(|e| e.evaluate(c.as_ref(), None))
                    .sum::<Result<f64, TopoError>>()
            })
            .collect()
    }

    /// The continuity energies of one round: regions on the carrying shapes.
    fn round_energies(
        &self,
        n: usize,
        seed: u64,
        options: &RefineOptions,
    ) -> Result<RoundEnergies<'_>, TopoError> {
        let sampling = |geo: &HeatGeodesics, s: u64| match options.sampling {
            SeedSampling::Random => Sampling::Random { seed: s },
            SeedSampling::Farthest => Sampling::Farthest {
                first: (s % geo.n_vertices() as u64) as usize,
            },
        };
        let mut energies = Vec::new();
        let (mut seeds1, mut seeds2) = (Vec::new(), Vec::new());
        if matches!(options.carrier, Carrier::Source | Carrier::Both) {
            let r = geodesic_regions(
                self.geo1,
                self.graph1,
                self.basis1,
                self.k1,
                n,
                sampling(self.geo1, seed),
            )?;
            energies.push(ContinuityEnergy::new(
                &self.shape1,
                &self.shape2,
                r.coefficients.as_ref(),
                Direction::Forward,
                options.energy,
            )?);
            seeds1 = r.seeds;
        }
        if matches!(options.carrier, Carrier::Target | Carrier::Both) {
            let s2 = splitmix(seed ^ 0x7461_7267_6574_0002);
            let r = geodesic_regions(
                self.geo2,
                self.graph2,
                self.basis2,
                self.k2,
                n,
                sampling(self.geo2, s2),
            )?;
            energies.push(ContinuityEnergy::new(
                &self.shape2,
                &self.shape1,
                r.coefficients.as_ref(),
                Direction::Adjoint,
                options.energy,
            )?);
            seeds2 = r.seeds;
        }
        Ok((energies, seeds1, seeds2))
    }
}

/// A round's energies with the seeds on shape 1 and shape 2.
type RoundEnergies<'p> = (Vec<ContinuityEnergy<'p>>, Vec<usize>, Vec<usize>);

/// SplitMix64's output function (Steele, Lea, Flood 2014): a bijective 64-bit mix.
fn splitmix(x: u64) -> u64 {
    let mut z = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// The seed of round `round`'s regions: `splitmix64(seed + round * 0x9E3779B97F4A7C15)`. It depends
/// on nothing else, so `topo` and `proj` (and any two runs with the same seed) draw the same regions.
pub fn round_seed(seed: u64, round: usize) -> u64 {
    splitmix(seed.wrapping_add((round as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)))
}

/// The quadratic terms beside the continuity energy, for one round.
struct Extra<'x> {
    /// Weight of the continuity energies.
    continuity: f64,
    data: Option<&'x DataTerm>,
    /// `(w, C_start)`: `w ||C - C_start||_F^2`.
    proximity: Option<(f64, &'x Mat<f64>)>,
    /// `(w, M)`: `w sum_ij M_ij C_ij^2`.
    laplacian: Option<(f64, &'x Mat<f64>)>,
}

fn total_energy(
    energies: &mut [ContinuityEnergy<'_>],
    extra: &Extra<'_>,
    c: MatRef<'_, f64>,
    mut grad: Option<&mut [f64]>,
) -> Result<f64, TopoError> {
    let mut e = 0.0;
    let rows = c.nrows();
    if extra.continuity == 1.0 {
        for en in energies.iter_mut() {
            e += en.evaluate(c, grad.as_deref_mut())?;
        }
    } else if extra.continuity > 0.0 {
        let mut scratch = grad.as_ref().map(|g| vec![0.0; g.len()]);
        for en in energies.iter_mut() {
            e += extra.continuity * en.evaluate(c, scratch.as_deref_mut())?;
        }
        if let (Some(g), Some(s)) = (grad.as_deref_mut(), scratch) {
            for (gi, si) in g.iter_mut().zip(s) {
                *gi += extra.continuity * si;
            }
        }
    }
    if let Some(d) = extra.data {
        e += d.value_and_gradient(c, grad.as_deref_mut());
    }
    if let Some((w, start)) = extra.proximity {
        for j in 0..c.ncols() {
            for i in 0..rows {
                let d = c[(i, j)] - start[(i, j)];
                e += w * d * d;
                if let Some(g) = grad.as_deref_mut() {
                    g[i + rows * j] += 2.0 * w * d;
                }
            }
        }
    }
    if let Some((w, m)) = extra.laplacian {
        for j in 0..c.ncols() {
            for i in 0..rows {
                let v = c[(i, j)];
                e += w * m[(i, j)] * v * v;
                if let Some(g) = grad.as_deref_mut() {
                    g[i + rows * j] += 2.0 * w * m[(i, j)] * v;
                }
            }
        }
    }
    Ok(e)
}

/// The refinement of `fmap_12` (`k2 x k1`) by one round per entry of `regions_per_round` (module
/// doc). [`refine_74`] and [`refine_73`] are this with the paper's schedules.
///
/// Cost per round: the regions (`n` distance fields per carrying shape), at most
/// `options.lbfgs.max_line_search * iterations` energy evaluations (typically `1.2 - 2` per
/// iteration; [`crate::continuity`] gives the cost of one) and one projection.
///
/// # Errors
/// [`TopoError::InvalidArgument`] if `fmap_12` has the wrong shape or non-finite entries, a region
/// count is 0 or exceeds a shape's vertices, the data term does not fit the map; the errors of the
/// energies, of L-BFGS's options and of the conversions.
pub fn refine(
    pair: &RefinePair<'_>,
    fmap_12: MatRef<'_, f64>,
    regions_per_round: &[usize],
    options: &RefineOptions,
) -> Result<Refinement, TopoError> {
    pair.check_map(fmap_12)?;
    let (k1, k2) = (pair.k1, pair.k2);
    if let Some(d) = &options.data {
        if d.a.nrows() != k1 || d.b.nrows() != k2 || d.a.ncols() != d.b.ncols() {
            return Err(TopoError::InvalidArgument(format!(
                "data term A is {} x {} and B {} x {}, the map is {k2} x {k1}",
                d.a.nrows(),
                d.a.ncols(),
                d.b.nrows(),
                d.b.ncols()
            )));
        }
        if !(d.weight >= 0.0 && d.weight.is_finite()) {
            return Err(TopoError::InvalidArgument(format!(
                "data weight {} must be finite and >= 0",
                d.weight
            )));
        }
    }
    let lbfgs = options
        .lbfgs
        .clone()
        .with_max_iterations(options.iterations.max(1));
    lbfgs.validate()?;
    let mut c = fmap_12.to_owned();
    pair.impose_constant(&mut c);
    let initial_p2p_21 = pair.p2p_21(c.as_ref(), options.conversion)?;
    let mut p2p = initial_p2p_21.clone();
    let mut rounds = Vec::with_capacity(regions_per_round.len());
    let data = options.data.as_ref().filter(|d| d.weight > 0.0);
    for (name, w) in [
        ("continuity", options.continuity_weight),
        ("proximity", options.proximity),
        ("laplacian", options.laplacian),
    ] {
        if !(w >= 0.0 && w.is_finite()) {
            return Err(TopoError::InvalidArgument(format!(
                "{name} weight {w} must be finite and >= 0"
            )));
        }
    }
    if let Some(g) = &options.guard {
        let d = &g.descriptors;
        if d.a.nrows() != k1 || d.b.nrows() != k2 || d.a.ncols() != d.b.ncols() {
            return Err(TopoError::InvalidArgument(format!(
                "guard descriptors A is {} x {} and B {} x {}, the map is {k2} x {k1}",
                d.a.nrows(),
                d.a.ncols(),
                d.b.nrows(),
                d.b.ncols()
            )));
        }
        if g.tolerance.is_nan() || g.tolerance < 0.0 {
            return Err(TopoError::InvalidArgument(format!(
                "guard tolerance {} must be >= 0",
                g.tolerance
            )));
        }
    }
    let mask = if options.laplacian > 0.0 {
        Some(
            laplacian_mask(
                &pair.basis1.eigenvalues[..k1],
                &pair.basis2.eigenvalues[..k2],
                options.laplacian_mask,
            )
            .map_err(fmap_error)?,
        )
    } else {
        None
    };
    let free = k2 * (k1 - 1);
    for (round, &n) in regions_per_round.iter().enumerate() {
        let seed = round_seed(options.seed, round);
        let t = Instant::now();
        let (mut energies, seeds1, seeds2) = pair.round_energies(n, seed, options)?;
        let seconds_regions = t.elapsed().as_secs_f64();

        let norm_before = c.norm_l2();
        let c_start = c.clone();
        let extra = Extra {
            continuity: options.continuity_weight,
            data,
            proximity: (options.proximity > 0.0).then_some((options.proximity, &c_start)),
            laplacian: mask.as_ref().map(|m| (options.laplacian, m)),
        };
        let t = Instant::now();
        let energy_before = total_energy(&mut energies, &extra, c.as_ref(), None)?;
        let mut seconds_energy = t.elapsed().as_secs_f64();
        let mut seconds_optimizer = 0.0;
        let (mut energy_after, mut iterations, mut evaluations, mut stop) =
            (energy_before, 0, 0, None);
        if options.iterations > 0 && free > 0 {
            let x0: Vec<f64> = (1..k1)
                .flat_map(|j| (0..k2).map(move |i| (i, j)))
                .map(|(i, j)| c[(i, j)])
                .collect();
            let mut cm = c.clone();
            let mut full = vec![0.0; k1 * k2];
            let mut inner = 0.0;
            let t = Instant::now();
            let report = minimize(
                |x: &[f64], g: &mut [f64]| {
                    let ti = Instant::now();
                    for j in 1..k1 {
                        for i in 0..k2 {
                            cm[(i, j)] = x[i + k2 * (j - 1)];
                        }
                    }
                    full.iter_mut().for_each(|v| *v = 0.0);
                    let e = total_energy(&mut energies, &extra, cm.as_ref(), Some(&mut full))
                        .unwrap_or(f64::NAN);
                    g.copy_from_slice(&full[k2..]);
                    inner += ti.elapsed().as_secs_f64();
                    e
                },
                &x0,
                &lbfgs,
            )?;
            let total = t.elapsed().as_secs_f64();
            seconds_energy += inner;
            seconds_optimizer = (total - inner).max(0.0);
            for j in 1..k1 {
                for i in 0..k2 {
                    c[(i, j)] = report.x[i + k2 * (j - 1)];
                }
            }
            energy_after = report.energy;
            iterations = report.iterations;
            evaluations = report.evaluations;
            stop = Some(report.stop);
        }

        let norm_after = c.norm_l2();
        let change = (&c - &c_start).norm_l2();
        let t = Instant::now();
        let mut next = pair.p2p_21(c.as_ref(), options.conversion)?;
        c = pair.fmap_12(&next)?;
        let mut fell_back = false;
        if let Some(guard) = &options.guard {
            if options.iterations > 0 {
                let proj_p2p = pair.p2p_21(c_start.as_ref(), options.conversion)?;
                let proj_c = pair.fmap_12(&proj_p2p)?;
                let r_topo = guard.descriptors.residual(c.as_ref());
                let r_proj = guard.descriptors.residual(proj_c.as_ref());
                if r_topo > (1.0 + guard.tolerance) * r_proj {
                    next = proj_p2p;
                    c = proj_c;
                    fell_back = true;
                }
            }
        }
        let seconds_conversion = t.elapsed().as_secs_f64();
        let moved = next.iter().zip(&p2p).filter(|(a, b)| a != b).count();
        let moved_fraction = moved as f64 / next.len().max(1) as f64;
        p2p = next;

        let t = Instant::now();
        let energy_after_projection = total_energy(&mut energies, &extra, c.as_ref(), None)?;
        seconds_energy += t.elapsed().as_secs_f64();
        rounds.push(RoundLog {
            round,
            n_regions: n,
            seed,
            seeds1,
            seeds2,
            energy_before,
            energy_after,
            energy_after_projection,
            norm_before,
            norm_after,
            change,
            fell_back,
            iterations,
            evaluations,
            stop,
            moved_fraction,
            seconds_regions,
            seconds_energy,
            seconds_optimizer,
            seconds_conversion,
        });
    }
    Ok(Refinement {
        fmap_12: c,
        p2p_21: p2p,
        initial_p2p_21,
        rounds,
    })
}

/// The paper's section 7.4: `rounds` rounds ([`PAPER_74_ROUNDS`] by default) of `regions` regions
/// ([`PAPER_74_REGIONS`]), each round at most `options.iterations` L-BFGS iterations
/// ([`PAPER_74_ITERATIONS`] by default) then the projection; a new seed per round
/// ([`round_seed`]). `options.iterations = 0` is the ablation `proj`.
///
/// # Errors
/// As [`refine`].
pub fn refine_74(
    pair: &RefinePair<'_>,
    fmap_12: MatRef<'_, f64>,
    rounds: usize,
    regions: usize,
    options: &RefineOptions,
) -> Result<Refinement, TopoError> {
    refine(pair, fmap_12, &vec![regions; rounds], options)
}

/// The paper's section 7.3: one round per entry of `region_counts` ([`PAPER_73_REGIONS`]: 5, 15,
/// ..., 45 in the paper), each optimised then projected. The paper does not say how many
/// iterations each round takes; that is `options.iterations`.
///
/// # Errors
/// As [`refine`].
pub fn refine_73(
    pair: &RefinePair<'_>,
    fmap_12: MatRef<'_, f64>,
    region_counts: &[usize],
    options: &RefineOptions,
) -> Result<Refinement, TopoError> {
    refine(pair, fmap_12, region_counts, options)
}
