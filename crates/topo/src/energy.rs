//! The diagram energies that the function optimisations of the paper minimise.

use crate::TopoError;
use tofu_persistence::energy::{pers::pers_k, to_diagram, SparseGradient};
use tofu_persistence::Diagram;

/// An energy `F(P_f)` of a persistence diagram, with its gradient with respect to the vertex values.
#[derive(Debug, Clone, PartialEq)]
pub enum DiagramEnergy {
    /// `Pers_k`: sum of the squared (Euclidean) distances to the diagonal, `(b - d)^2 / 2`, of all
    /// points but the `keep` most persistent (the paper's Eq. 11 with `keep = 1`). Zero exactly when
    /// the function has at most `keep` local maxima per the diagram.
    Pers {
        /// Number of most persistent points left free.
        keep: usize,
    },
    /// Bottleneck distance to a fixed diagram (Eq. 6-7): a non-smooth energy whose gradient moves only
    /// the point of the critical pair.
    Bottleneck {
        /// The fixed target diagram, `(birth, death)` pairs.
        target: Vec<[f64; 2]>,
    },
    /// Squared 2-Wasserstein distance with the Euclidean ground metric to a fixed diagram (Eq. 8).
    Wasserstein2 {
        /// The fixed target diagram, `(birth, death)` pairs.
        target: Vec<[f64; 2]>,
    },
}

impl DiagramEnergy {
    /// Value and sparse vertex gradient of the energy at diagram `d`.
    ///
    /// # Errors
    /// The persistence layer's error if the diagram has infinite points or the target is invalid.
    pub fn evaluate(&self, d: &Diagram) -> Result<(f64, SparseGradient), TopoError> {
        Ok(match self {
            DiagramEnergy::Pers { keep } => pers_k(d, *keep)?,
            DiagramEnergy::Bottleneck { target } => to_diagram::bottleneck_to(d, target)?,
            DiagramEnergy::Wasserstein2 { target } => to_diagram::wasserstein2_sq_to(d, target)?,
        })
    }

    /// A short name for reports: `pers_k`, `bottleneck` or `w2`.
    pub fn name(&self) -> &'static str {
        match self {
            DiagramEnergy::Pers { .. } => "pers_k",
            DiagramEnergy::Bottleneck { .. } => "bottleneck",
            DiagramEnergy::Wasserstein2 { .. } => "w2",
        }
    }
}
