//! Differentiable energies on persistence diagrams and their gradients with respect to vertex values.
//!
//! Every energy `F` of a diagram `P_f` is differentiated through the map `pi` of the paper (Eq. 4-5):
//! `dF/df = sum_i dF/db_i e_{birth_vertex(i)} + dF/dd_i e_{death_vertex(i)}`, a vector with at most two
//! non-zeros per diagram point — a [`SparseGradient`]. The gradient with respect to the coefficients `a`
//! of `f = Phi a` in a basis is then `Phi^T dF/df` (see the topological-optimisation layer).
//!
//! * [`pers`] — `Pers_k`, the sum of squared distances to the diagonal of all but the k most
//!   persistent points (the paper's Eq. 11 with k = 1).
//! * [`to_diagram`] — bottleneck distance (Eq. 6-7) and squared 2-Wasserstein distance (Eq. 8) to a
//!   fixed diagram.

pub mod pers;
pub mod to_diagram;

/// A gradient with respect to vertex values that is zero except at a few vertices.
///
/// Entries may repeat an index (a vertex that is the birth of one point and the death of another);
/// their values add up. Cost of every method: `O(number of entries)` plus the output.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SparseGradient {
    /// `(vertex, partial derivative)` pairs; repeated vertices add up.
    pub entries: Vec<(usize, f64)>,
}

impl SparseGradient {
    /// An empty (all-zero) gradient.
    pub fn new() -> Self {
        Self::default()
    }

    /// Add `value` to the partial derivative at `vertex`.
    pub fn push(&mut self, vertex: usize, value: f64) {
        self.entries.push((vertex, value));
    }

    /// Add `scale` times this gradient into the dense vector `out` (`out.len()` must exceed every
    /// vertex index; panics otherwise, which is a programming error).
    pub fn accumulate_into(&self, out: &mut [f64], scale: f64) {
        for &(v, g) in &self.entries {
            out[v] += scale * g;
        }
    }

    /// The dense gradient on `n` vertices.
    pub fn to_dense(&self, n: usize) -> Vec<f64> {
        let mut out = vec![0.0; n];
        self.accumulate_into(&mut out, 1.0);
        out
    }

    /// Merge repeated vertices (summing their values), sort by vertex and drop exact zeros.
    pub fn compact(&mut self) {
        self.entries.sort_by_key(|e| e.0);
        let mut out: Vec<(usize, f64)> = Vec::with_capacity(self.entries.len());
        for &(v, g) in &self.entries {
            match out.last_mut() {
                Some(last) if last.0 == v => last.1 += g,
                _ => out.push((v, g)),
            }
        }
        out.retain(|e| e.1 != 0.0);
        self.entries = out;
    }
}
