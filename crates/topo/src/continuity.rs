//! The paper's continuity energies on a functional map (section 6, Eq. 10-11), with their exact
//! gradient with respect to the entries of the map.
//!
//! # The energies
//! `C = fmap_12` is `k2 x k1`. For regions `Omega_r` on shape 1 with coefficients
//! `a_r = Phi1^T A1 1_{Omega_r}` ([`crate::regions`]), the image of the indicator on shape 2 is
//! `g_r = Phi2 C a_r` (`n2` values) and
//!
//! * [`MapEnergy::Persist`] (Eq. 11): `E_persist(C) = sum_r Pers_1(P(g_r))` with `P` the super-level
//!   0-dimensional diagram on shape 2's edge graph (essential class paired with the global minimum,
//!   [`tofu_persistence::Essential::Paired`]) and `Pers_1(P) = sum_{i >= 1} (b_i - d_i)^2 / 2` over all
//!   points but the most persistent — the crate's `Pers_k` convention,
//!   [`DiagramEnergy::Pers`]` { keep: 1 }` (half the paper's "sum of squared persistence"; the factor
//!   changes no minimiser);
//! * [`MapEnergy::Cont`] (Eq. 10): `E_cont(C) = sum_r d_B(P(Phi1 a_r), P(g_r))`, the bottleneck
//!   distance from the diagram of the region's *reduced* indicator on shape 1 (the function the map
//!   actually carries, `Phi1 Phi1^+ 1_{Omega_r}`, computed once) to that of its image;
//! * [`MapEnergy::ContW2`]: as `Cont` with the squared 2-Wasserstein distance (Eq. 8) instead.
//!
//! # The gradient
//! With `dE/dg_r` the sparse vertex gradient of the diagram energy (at most two non-zeros per
//! diagram point, Eq. 5), the chain rule through `g_r = Phi2 (C a_r)` gives
//!
//! ```text
//! dE/dC = sum_r (Phi2^T dE/dg_r) a_r^T        (k2 x k1)
//! ```
//!
//! (`../shared/REFERENCES.md`, "The paper's energy on maps"), valid wherever the pairings do not
//! change, i.e. almost everywhere. Per region and evaluation: `C a_r` (`2 k1 k2` flops), the
//! reconstruction `Phi2 (C a_r)` (`2 n2 k2`), one persistence diagram (`O(n2 log n2)`), the energy
//! (a matching for `Cont`), `Phi2^T dE/dg_r` (`2 k2` per non-zero) and the outer product
//! (`k1 k2`).
//!
//! # The other direction
//! [`Direction::Adjoint`] carries regions of shape 2 (coefficients `b_s`, `k2` each) to shape 1 by
//! the *transpose* of the same map, `h_s = Phi1 C^T b_s` — the adjoint of `C` in the
//! mass-orthonormal bases, which is the inverse map's functional map `C_21` whenever `C` comes from an
//! area-preserving bijection (Ovsjanikov et al. 2012). Its gradient is
//! `dE/dC = sum_s b_s (Phi1^T dE/dh_s)^T`. Summing a [`Direction::Forward`] and an
//! [`Direction::Adjoint`] energy gives the paper's symmetric energy as a function of one `C`.
//!
//! # Parallelism and memory
//! Regions are evaluated in parallel (rayon), each with its own scratch (values, persistence
//! workspace, gradient buffer) kept in the energy between calls, so an optimiser's evaluations
//! allocate only the diagrams and the energies' sparse gradients (and matchings); the per-region results are then summed in region order, so the
//! value and the gradient are bit-identical whatever the number of threads.

use crate::energy::DiagramEnergy;
use crate::TopoError;
use faer::{Mat, MatRef};
use rayon::prelude::*;
use tofu_geometry::eigen::Eigenbasis;
use tofu_persistence::energy::SparseGradient;
use tofu_persistence::filtration::{PersistenceOptions, PersistenceWorkspace};
use tofu_persistence::Graph;

/// Which energy of a region's image is summed (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum MapEnergy {
    /// `Pers_1` of the image's diagram (Eq. 11). The paper's choice for its experiments; default.
    #[default]
    Persist,
    /// Bottleneck distance to the diagram of the region's reduced indicator (Eq. 10).
    Cont,
    /// Squared 2-Wasserstein distance to the diagram of the region's reduced indicator.
    ContW2,
}

impl MapEnergy {
    /// A short name for reports: `persist`, `cont` or `cont_w2`.
    pub fn name(self) -> &'static str {
        match self {
            MapEnergy::Persist => "persist",
            MapEnergy::Cont => "cont",
            MapEnergy::ContW2 => "cont_w2",
        }
    }
}

/// How a region's coefficients reach the other shape (module doc).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Regions on shape 1 (`k1` coefficients), images `Phi2 C a_r` on shape 2.
    Forward,
    /// Regions on shape 2 (`k2` coefficients), images `Phi1 C^T b_s` on shape 1.
    Adjoint,
}

/// One shape as the energies see it: its edge graph and the first `k` basis functions, stored
/// row-major (`n x k`) so that a vertex's row is contiguous for the chain rule. Memory `n k`
/// doubles. Build once per shape and basis size.
#[derive(Debug, Clone)]
pub struct SpectralShape<'g> {
    graph: &'g Graph,
    rows: Vec<f64>,
    n: usize,
    k: usize,
}

impl<'g> SpectralShape<'g> {
    /// Pair the first `k` vectors of `basis` with the graph of the same mesh. Cost `O(n k)`.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if the vertex counts differ or `k` is 0 or exceeds the basis.
    pub fn new(graph: &'g Graph, basis: &Eigenbasis, k: usize) -> Result<Self, TopoError> {
        let n = basis.n();
        if graph.n_vertices() != n {
            return Err(TopoError::InvalidArgument(format!(
                "the graph has {} vertices but the basis {n}",
                graph.n_vertices()
            )));
        }
        if k == 0 || k > basis.k() {
            return Err(TopoError::InvalidArgument(format!(
                "k = {k} must be in 1..={} (the basis size)",
                basis.k()
            )));
        }
        let mut rows = vec![0.0; n * k];
        for j in 0..k {
            let col = basis.vectors.col(j);
            for i in 0..n {
                rows[i * k + j] = col[i];
            }
        }
        Ok(SpectralShape { graph, rows, n, k })
    }

    /// Number of vertices.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of basis functions.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The edge graph.
    pub fn graph(&self) -> &'g Graph {
        self.graph
    }

    /// `out = Phi b` (`b`: `k` values, `out`: `n`). Cost `2 n k` flops.
    fn reconstruct_into(&self, b: &[f64], out: &mut [f64]) {
        for (o, row) in out.iter_mut().zip(self.rows.chunks_exact(self.k)) {
            *o = row.iter().zip(b).map(|(p, c)| p * c).sum();
        }
    }

    /// `out = Phi^T g` for a sparse vertex gradient (overwrites `out`, `k` values).
    fn pull_back(&self, g: &SparseGradient, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for &(v, gv) in &g.entries {
            let row = &self.rows[v * self.k..(v + 1) * self.k];
            for (o, p) in out.iter_mut().zip(row) {
                *o += p * gv;
            }
        }
    }
}

struct RegionScratch {
    coefficients: Vec<f64>,
    energy: DiagramEnergy,
    image_coefficients: Vec<f64>,
    values: Vec<f64>,
    workspace: PersistenceWorkspace,
    grad_image: Vec<f64>,
    value: f64,
    failed: Option<TopoError>,
}

/// A continuity energy of a functional map over a fixed set of regions (module doc), ready for
/// repeated evaluation by an optimiser.
pub struct ContinuityEnergy<'s> {
    target: &'s SpectralShape<'s>,
    direction: Direction,
    kind: MapEnergy,
    source_k: usize,
    scratch: Vec<RegionScratch>,
}

impl<'s> ContinuityEnergy<'s> {
    /// The energy `kind` of the regions with coefficient matrix `coefficients` (`source.k() x n`,
    /// column `r` = region `r`, e.g. [`crate::regions::Regions::coefficients`]) on `source`, mapped
    /// to `target` in `direction`: [`Direction::Forward`] for `source` = shape 1, `target` =
    /// shape 2 (`C` is `target.k() x source.k()`), [`Direction::Adjoint`] for `source` = shape 2,
    /// `target` = shape 1 (`C` is `source.k() x target.k()`). For [`MapEnergy::Cont`] and
    /// [`MapEnergy::ContW2`] the diagrams of `Phi_source a_r` on `source` are computed here, once.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `coefficients` has not `source.k()` rows, no column, or a
    /// non-finite entry; a persistence error for the reference diagrams.
    pub fn new(
        source: &SpectralShape<'_>,
        target: &'s SpectralShape<'s>,
        coefficients: MatRef<'_, f64>,
        direction: Direction,
        kind: MapEnergy,
    ) -> Result<Self, TopoError> {
        if coefficients.nrows() != source.k() || coefficients.ncols() == 0 {
            return Err(TopoError::InvalidArgument(format!(
                "region coefficients are {} x {}, expected {} x n with n >= 1",
                coefficients.nrows(),
                coefficients.ncols(),
                source.k()
            )));
        }
        let mut ws = PersistenceWorkspace::new();
        let mut values = vec![0.0; source.n()];
        let mut scratch = Vec::with_capacity(coefficients.ncols());
        for r in 0..coefficients.ncols() {
            let a: Vec<f64> = coefficients.col(r).iter().copied().collect();
            if let Some(j) = a.iter().position(|v| !v.is_finite()) {
                return Err(TopoError::InvalidArgument(format!(
                    "region {r}: coefficient {j} is not finite ({})",
                    a[j]
                )));
            }
            let energy = match kind {
                MapEnergy::Persist => DiagramEnergy::Pers { keep: 1 },
                MapEnergy::Cont | MapEnergy::ContW2 => {
                    source.reconstruct_into(&a, &mut values);
                    let d = ws.compute(source.graph(), &values, PersistenceOptions::default())?;
                    if kind == MapEnergy::Cont {
                        DiagramEnergy::Bottleneck {
                            target: d.coordinates(),
                        }
                    } else {
                        DiagramEnergy::Wasserstein2 {
                            target: d.coordinates(),
                        }
                    }
                }
            };
            scratch.push(RegionScratch {
                coefficients: a,
                energy,
                image_coefficients: vec![0.0; target.k()],
                values: vec![0.0; target.n()],
                workspace: PersistenceWorkspace::new(),
                grad_image: vec![0.0; target.k()],
                value: 0.0,
                failed: None,
            });
        }
        Ok(ContinuityEnergy {
            target,
            direction,
            kind,
            source_k: source.k(),
            scratch,
        })
    }

    /// Number of regions.
    pub fn n_regions(&self) -> usize {
        self.scratch.len()
    }

    /// The energy kind.
    pub fn kind(&self) -> MapEnergy {
        self.kind
    }

    /// The shape `(rows, cols)` of the maps `C = fmap_12` this energy takes.
    pub fn map_shape(&self) -> (usize, usize) {
        match self.direction {
            Direction::Forward => (self.target.k(), self.source_k),
            Direction::Adjoint => (self.source_k, self.target.k()),
        }
    }

    fn check_map(&self, c: MatRef<'_, f64>) -> Result<(), TopoError> {
        let (rows, cols) = self.map_shape();
        if c.nrows() != rows || c.ncols() != cols {
            return Err(TopoError::InvalidArgument(format!(
                "the map is {} x {}, the energy's regions need {rows} x {cols}",
                c.nrows(),
                c.ncols()
            )));
        }
        if let Some((i, j)) = (0..cols)
            .flat_map(|j| (0..rows).map(move |i| (i, j)))
            .find(|&(i, j)| !c[(i, j)].is_finite())
        {
            return Err(TopoError::InvalidArgument(format!(
                "map entry ({i}, {j}) is not finite ({})",
                c[(i, j)]
            )));
        }
        Ok(())
    }

    /// The images of the regions on the target shape: `n_target x n_regions`, column `r` =
    /// `Phi2 C a_r` ([`Direction::Forward`]) or `Phi1 C^T b_r` ([`Direction::Adjoint`]).
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `c` has the wrong shape or a non-finite entry.
    pub fn images(&self, c: MatRef<'_, f64>) -> Result<Mat<f64>, TopoError> {
        self.check_map(c)?;
        let mut out = Mat::zeros(self.target.n(), self.n_regions());
        let mut b = vec![0.0; self.target.k()];
        let mut v = vec![0.0; self.target.n()];
        for (r, s) in self.scratch.iter().enumerate() {
            apply_map(c, self.direction, &s.coefficients, &mut b);
            self.target.reconstruct_into(&b, &mut v);
            for (i, x) in v.iter().enumerate() {
                out[(i, r)] = *x;
            }
        }
        Ok(out)
    }

    /// The energy at `c` and, if `grad` is given, its gradient **added** into `grad` (column-major
    /// `vec(C)`, entry `(i, j)` at `i + rows * j`, length `rows * cols`). Regions run in parallel;
    /// the sum is taken in region order (deterministic). Cost: module doc, per region.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `c` has the wrong shape or a non-finite entry, or `grad`
    /// the wrong length; the first region's persistence or energy error in region order.
    pub fn evaluate(
        &mut self,
        c: MatRef<'_, f64>,
        grad: Option<&mut [f64]>,
    ) -> Result<f64, TopoError> {
        self.check_map(c)?;
        let (rows, cols) = self.map_shape();
        if let Some(g) = grad.as_ref() {
            if g.len() != rows * cols {
                return Err(TopoError::InvalidArgument(format!(
                    "gradient buffer of {} entries for a {rows} x {cols} map",
                    g.len()
                )));
            }
        }
        let want_grad = grad.is_some();
        let target = self.target;
        let direction = self.direction;
        self.scratch
            .par_iter_mut()
            .for_each(|s| s.run(c, direction, target, want_grad));
        let mut total = 0.0;
        for s in &mut self.scratch {
            if let Some(e) = s.failed.take() {
                return Err(e);
            }
            total += s.value;
        }
        if let Some(g) = grad {
            for s in &self.scratch {
                // Forward: dE/dC += (Phi2^T dE/dg) a^T; Adjoint: dE/dC += b (Phi1^T dE/dh)^T.
                let (left, right) = match direction {
                    Direction::Forward => (&s.grad_image, &s.coefficients),
                    Direction::Adjoint => (&s.coefficients, &s.grad_image),
                };
                for (j, &rj) in right.iter().enumerate() {
                    if rj == 0.0 {
                        continue;
                    }
                    let col = &mut g[j * rows..(j + 1) * rows];
                    for (gi, &li) in col.iter_mut().zip(left.iter()) {
                        *gi += li * rj;
                    }
                }
            }
        }
        Ok(total)
    }
}

/// `out = C a` (Forward, `C` is `k2 x k1`, `a` has `k1` entries) or `out = C^T a` (Adjoint).
fn apply_map(c: MatRef<'_, f64>, direction: Direction, a: &[f64], out: &mut [f64]) {
    match direction {
        Direction::Forward => {
            out.iter_mut().for_each(|o| *o = 0.0);
            for (j, &aj) in a.iter().enumerate() {
                let col = c.col(j);
                for (i, o) in out.iter_mut().enumerate() {
                    *o += col[i] * aj;
                }
            }
        }
        Direction::Adjoint => {
            for (j, o) in out.iter_mut().enumerate() {
                let col = c.col(j);
                *o = a.iter().enumerate().map(|(i, &ai)| col[i] * ai).sum();
            }
        }
    }
}

impl RegionScratch {
    fn run(
        &mut self,
        c: MatRef<'_, f64>,
        direction: Direction,
        target: &SpectralShape<'_>,
        want_grad: bool,
    ) {
        self.failed = None;
        apply_map(
            c,
            direction,
            &self.coefficients,
            &mut self.image_coefficients,
        );
        target.reconstruct_into(&self.image_coefficients, &mut self.values);
        let d = match self.workspace.compute(
            target.graph(),
            &self.values,
            PersistenceOptions::default(),
        ) {
            Ok(d) => d,
            Err(e) => {
                self.failed = Some(e.into());
                return;
            }
        };
        match self.energy.evaluate(&d) {
            Ok((value, g)) => {
                self.value = value;
                if want_grad {
                    target.pull_back(&g, &mut self.grad_image);
                }
            }
            Err(e) => self.failed = Some(e),
        }
    }
}
