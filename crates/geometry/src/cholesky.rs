//! The numeric sparse `LL^T` factorisation both the eigensolver and the heat method run over faer's
//! symbolic Cholesky: one place for faer's workspace boilerplate.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::SymbolicCholesky;
use faer::sparse::SparseColMatRef;
use faer::{Par, Side};

/// The values of the `LL^T` factor of the symmetric matrix `m` (lower triangle used) on the pattern
/// of `symbolic`, computed with parallelism `par`. The `Err` is faer's message, to be wrapped by the
/// caller with what the matrix is: a failure means `m` is not numerically positive definite, or the
/// workspace could not be allocated.
pub(crate) fn numeric_llt(
    symbolic: &SymbolicCholesky<usize>,
    m: SparseColMatRef<'_, usize, f64>,
    par: Par,
) -> Result<Vec<f64>, String> {
    let mut values = vec![0.0; symbolic.len_val()];
    let mut buf =
        MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(par, Default::default()))
            .map_err(|e| format!("Cholesky workspace: {e:?}"))?;
    symbolic
        .factorize_numeric_llt(
            &mut values,
            m,
            Side::Lower,
            Default::default(),
            par,
            MemStack::new(&mut buf),
            Default::default(),
        )
        .map_err(|e| format!("{e:?}"))?;
    Ok(values)
}
