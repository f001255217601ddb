//! The Slotine-Li regressor `Y(q, qd, a, v)`, `n x 10n`, with
//! `Y Phi = M(q) a + C(q, qd) v + g(q)`.

use super::slotine_li::outward_pass;
use super::update_placements;
use crate::error::{DynamicsError, check_len};
use crate::{Data, Model};
use nac_spatial::body_regressor_columns;
use nalgebra::DMatrix;

/// The Slotine-Li regressor: `Y(q, qd, a, v) Phi = M(q) a + C(q, qd) v + g(q)`
/// with the Christoffel-consistent `C`. O(n^2): only the nonzero blocks are
/// filled (block `(j, i)` is nonzero only if joint `j` supports body `i`, so `Y`
/// is block upper-triangular for a chain).
///
/// Block `(j, i)` is `S_j^T X_(j<-i)^* A_i(alpha_i, v_i, w_i)`, with `A_i` the
/// body regressor of `nac-spatial`: the 10 force columns of `A_i` are moved
/// inwards one joint at a time and projected on each joint's axis.
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn slotine_li_regressor<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    let n = model.nv();
    check_len("q", q, n)?;
    check_len("qd", qd, n)?;
    check_len("v", v, n)?;
    check_len("a", a, n)?;
    update_placements(model, data, q);
    outward_pass(model, data, qd, v, a);
    fill_regressor(model, data);
    Ok(&data.regressor)
}

/// The ordinary inverse-dynamics regressor `Y(q, qd, qdd)` with
/// `Y Phi = RNEA(q, qd, qdd)`: the Slotine-Li regressor at `v = qd`, `a = qdd`
/// (paper eq. 4).
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn regressor<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    slotine_li_regressor(model, data, q, qd, qd, qdd)
}

fn fill_regressor(model: &Model, data: &mut Data) {
    let n = model.nv();
    let y = &mut data.regressor;
    for i in 0..n {
        let mut cols = body_regressor_columns(&data.a[i], &data.v[i], &data.w[i]);
        // Zero the column block above the supporting chain (other branches).
        for c in 10 * i..10 * i + 10 {
            y.column_mut(c).fill(0.0);
        }
        let mut j = i;
        loop {
            let s = model.motion_subspace(j);
            for (k, col) in cols.iter().enumerate() {
                y[(j, 10 * i + k)] = s.dot(col);
            }
            match model.parent(j) {
                Some(p) => {
                    let x = &data.x_parent[j];
                    for col in cols.iter_mut() {
                        *col = x.act_force(col);
                    }
                    j = p;
                }
                None => break,
            }
        }
    }
}
