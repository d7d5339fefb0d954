//! Functions written in a reduced basis, and the chain rule from vertex gradients to coefficients.
//!
//! A function on the `n` vertices of a mesh is `f = Phi a` with `Phi` the `n x k` eigenbasis and
//! `a` the `k` coefficients. The persistence diagram of `f` depends on `a` through `f`, and by the
//! paper's Eq. 5 a diagram energy's gradient with respect to `f` has at most two non-zeros per point
//! (at the birth and death vertices), so `dE/da = Phi^T dE/df` costs `O(k)` per non-zero, not `O(nk)`.

use crate::TopoError;
use tofu_geometry::eigen::Eigenbasis;
use tofu_persistence::energy::SparseGradient;
use tofu_persistence::filtration::{PersistenceOptions, PersistenceWorkspace};
use tofu_persistence::{Diagram, Graph};

/// A reduced basis on a graph, ready for repeated evaluation of `f = Phi a` and its diagram.
///
/// Holds a row-major copy of `Phi` (`n x k`, so that a vertex's row is contiguous for the chain rule)
/// and the buffers of the persistence computation, so that an optimiser's evaluations do not allocate
/// beyond the diagram itself. Memory: `n k` doubles plus the persistence workspace.
pub struct SpectralFunction<'g> {
    graph: &'g Graph,
    rows: Vec<f64>,
    mass: Vec<f64>,
    n: usize,
    k: usize,
    values: Vec<f64>,
    workspace: PersistenceWorkspace,
    options: PersistenceOptions,
}

impl<'g> SpectralFunction<'g> {
    /// Pair the first `k` vectors of `basis` with the graph of the same mesh.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if the graph and the basis have different numbers of vertices,
    /// or `k` is 0 or exceeds the basis size.
    pub fn new(
        graph: &'g Graph,
        basis: &Eigenbasis,
        k: usize,
        options: PersistenceOptions,
    ) -> Result<Self, TopoError> {
        let n = basis.n();
        if graph.n_vertices() != n {
            return Err(TopoError::InvalidArgument(format!(
                "the graph has {} vertices but the basis {n}",
                graph.n_vertices()
            )));
        }
        if k == 0 || k > basis.k() {
            return Err(TopoError::InvalidArgument(format!(
                "k = {k} must be between 1 and the basis size {}",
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
        Ok(SpectralFunction {
            graph,
            rows,
            mass: basis.mass.clone(),
            n,
            k,
            values: vec![0.0; n],
            workspace: PersistenceWorkspace::new(),
            options,
        })
    }

    /// Number of vertices `n`.
    pub fn n(&self) -> usize {
        self.n
    }

    /// Number of coefficients `k`.
    pub fn k(&self) -> usize {
        self.k
    }

    /// The persistence options (filtration, essential convention) used for every diagram.
    pub fn options(&self) -> PersistenceOptions {
        self.options
    }

    /// `f = Phi a`, written into `out` (`n` values). Cost `O(n k)`.
    ///
    /// Panics if `a.len() != k` or `out.len() != n` (callers in this crate check lengths).
    pub fn reconstruct_into(&self, a: &[f64], out: &mut [f64]) {
        assert_eq!(a.len(), self.k);
        assert_eq!(out.len(), self.n);
        for (i, o) in out.iter_mut().enumerate() {
            let row = &self.rows[i * self.k..(i + 1) * self.k];
            *o = row.iter().zip(a).map(|(p, c)| p * c).sum();
        }
    }

    /// The coefficients `a = Phi^T A f` of a vertex function (the mass-orthogonal projection onto the
    /// span of the `k` basis vectors). Cost `O(n k)`.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `f` does not have `n` values or is not finite.
    pub fn project(&self, f: &[f64]) -> Result<Vec<f64>, TopoError> {
        if f.len() != self.n {
            return Err(TopoError::InvalidArgument(format!(
                "the function has {} values but the mesh has {} vertices",
                f.len(),
                self.n
            )));
        }
        if let Some(i) = f.iter().position(|v| !v.is_finite()) {
            return Err(TopoError::InvalidArgument(format!(
                "the function value at vertex {i} is not finite ({})",
                f[i]
            )));
        }
        let mut a = vec![0.0; self.k];
        for (i, (&fi, &mi)) in f.iter().zip(&self.mass).enumerate() {
            let w = fi * mi;
            let row = &self.rows[i * self.k..(i + 1) * self.k];
            for (aj, p) in a.iter_mut().zip(row) {
                *aj += p * w;
            }
        }
        Ok(a)
    }

    /// `f = Phi a` as a new vector.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `a` does not have `k` entries.
    pub fn reconstruct(&self, a: &[f64]) -> Result<Vec<f64>, TopoError> {
        self.check_len(a)?;
        let mut out = vec![0.0; self.n];
        self.reconstruct_into(a, &mut out);
        Ok(out)
    }

    /// The persistence diagram of `Phi a`, with birth and death vertices. Cost `O(n k + n log n)`.
    ///
    /// # Errors
    /// [`TopoError::InvalidArgument`] if `a` has the wrong length; a persistence error if `Phi a` is
    /// not finite.
    pub fn diagram(&mut self, a: &[f64]) -> Result<Diagram, TopoError> {
        self.check_len(a)?;
        let mut values = std::mem::take(&mut self.values);
        self.reconstruct_into(a, &mut values);
        let d = self.workspace.compute(self.graph, &values, self.options);
        self.values = values;
        Ok(d?)
    }

    /// The chain rule: `out = Phi^T g` for a sparse vertex gradient `g` (`k` values, overwritten).
    /// Cost `O(k)` per entry of `g`.
    pub fn pull_back(&self, g: &SparseGradient, out: &mut [f64]) {
        out.iter_mut().for_each(|o| *o = 0.0);
        for &(v, gv) in &g.entries {
            let row = &self.rows[v * self.k..(v + 1) * self.k];
            for (o, p) in out.iter_mut().zip(row) {
                *o += p * gv;
            }
        }
    }

    fn check_len(&self, a: &[f64]) -> Result<(), TopoError> {
        if a.len() != self.k {
            return Err(TopoError::InvalidArgument(format!(
                "{} coefficients given for a basis of {} functions",
                a.len(),
                self.k
            )));
        }
        Ok(())
    }
}
