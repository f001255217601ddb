//! Solving with the mass matrix: `M(q) x = y` by CRBA and a Cholesky
//! factorisation (faer, in place, no allocation).

use crate::error::{DynamicsError, check_data, check_len};
use crate::{Data, Model};
use faer::MatMut;
use faer::dyn_stack::MemStack;

/// Factors `data.mass` into `data.chol` (lower Cholesky factor).
pub(crate) fn factor_mass_matrix(data: &mut Data) -> Result<(), DynamicsError> {
    let n = data.n;
    data.chol.copy_from(&data.mass);
    let l = MatMut::from_column_major_slice_mut(data.chol.as_mut_slice(), n, n);
    let stack = MemStack::new(&mut data.chol_buf);
    faer::linalg::cholesky::llt::factor::cholesky_in_place(
        l,
        Default::default(),
        faer::Par::Seq,
        stack,
        Default::default(),
    )
    .map(|_| ())
    .map_err(|e| match e {
        faer::linalg::cholesky::llt::factor::LltError::NonPositivePivot { index } => {
            DynamicsError::SingularMassMatrix { index }
        }
    })
}

/// Overwrites `x` with `M^-1 x`, using the factor left by [`factor_mass_matrix`].
pub(crate) fn solve_factored(data: &mut Data, x: &mut [f64]) {
    let n = data.n;
    let l = faer::MatRef::from_column_major_slice(data.chol.as_slice(), n, n);
    let rhs = MatMut::from_column_major_slice_mut(x, n, 1);
    let stack = MemStack::new(&mut data.chol_buf);
    faer::linalg::cholesky::llt::solve::solve_in_place(l, rhs, faer::Par::Seq, stack);
}

/// Overwrites `x` with `M(q)^-1 x`: CRBA, then a Cholesky solve. O(n^3).
/// The mass matrix stays in [`Data::mass_matrix`].
///
/// # Errors
/// [`DynamicsError::Dimension`] for wrong lengths;
/// [`DynamicsError::SingularMassMatrix`] if `M(q)` is not positive-definite
/// (for example for physically inconsistent parameter estimates).
pub fn mass_matrix_solve(model: &Model, data: &mut Data, q: &[f64], x: &mut [f64]) -> Result<(), DynamicsError> {
    check_data(data, model.nv())?;
    check_len("x", x, model.nv())?;
    super::crba::crba(model, data, q)?;
    factor_mass_matrix(data)?;
    solve_factored(data, x);
    Ok(())
}
