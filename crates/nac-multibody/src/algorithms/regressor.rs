//! The Slotine-Li regressor `Y(q, qd, a, v)`, `n x 10n`, with
//! `Y Phi = M(q) a + C(q, qd) v + g(q)`.

use super::slotine_li::outward_pass;
use super::update_placements;
use crate::error::{DynamicsError, check_data, check_lens};
use crate::{Data, Model};
use nac_spatial::BodyRegressor;
use nalgebra::DMatrix;

/// The Slotine-Li regressor: `Y(q, qd, a, v) Phi = M(q) a + C(q, qd) v + g(q)`
/// with the Christoffel-consistent `C`. O(n^2): only the nonzero blocks are
/// filled (block `(j, i)` is nonzero only if joint `j` supports body `i`, so `Y`
/// is block upper-triangular for a chain).
///
/// Block `(j, i)` is `S_j^T X_(j<-i)^* A_i(alpha_i, v_i, w_i)`, with `A_i` the
/// body regressor of `nac-spatial`. It is computed as
/// `A_i^T (X_(i<-j) S_j)`: the joint screws are taken to base coordinates
/// once, `S^w_j`, each is brought into the frame of every body `i` it
/// supports, `rho = X_(i<-0) S^w_j`, and the body regressor, factored once
/// per body (`nac_spatial::BodyRegressor`), is projected on `rho` (36
/// multiplications for the 10 entries).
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
    check_data(data, model.nv())?;
    let n = model.nv();
    check_lens(n, &[("q", q), ("qd", qd), ("v", v), ("a", a)])?;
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
    for j in 0..n {
        data.s_world[j] = model.joint(j).screw_in(&data.x_world[j]);
    }
    let y = data.regressor.as_mut_slice();
    y.fill(0.0);
    for i in 0..n {
        let body = BodyRegressor::new(&data.a[i], &data.v[i], &data.w[i]);
        // Column block of body i; entry (j, 10 i + k) is at k n + j.
        let block = &mut y[10 * i * n..10 * (i + 1) * n];
        let row = body.transpose_apply(model.motion_subspace(i));
        for (k, value) in row.iter().enumerate() {
            block[k * n + i] = *value;
        }
        let xi = &data.x_world[i];
        for &j in model.ancestors(i) {
            let row = body.transpose_apply(&xi.inv_act_motion(&data.s_world[j]));
            for (k, value) in row.iter().enumerate() {
                block[k * n + j] = *value;
            }
        }
    }
}
