//! The Christoffel-consistent Coriolis matrix `C(q, qd)`.

use super::update_placements;
use crate::error::{DynamicsError, check_data, check_lens};
use crate::{Data, Model};
use nac_spatial::Motion;
use nalgebra::DMatrix;

/// The Coriolis matrix `C(q, qd)` with `Mdot - 2C` skew-symmetric and
/// `C(q, qd) v` equal to the velocity terms of [`crate::slotine_li`]. O(n d).
///
/// In base coordinates, with joint screws `S_j`, their rates
/// `Sdot_j = V_j x S_j`, and per body the inertia `I_k` and Coriolis factor
/// `B_k = B(I_k, V_k)` (`nac_spatial::Inertia::coriolis_factor`, the block
/// form of `nac_spatial::Inertia::coriolis_matrix`), the matrix
/// `C = sum_k J_k^T (I_k Jdot_k + B_k J_k)` has entries (Echeandia and Wensing
/// 2021, with composites `I^c_i = sum_(k >= i) I_k`, `B^c_i = sum_(k >= i) B_k`):
///
/// - `C_ij = S_i . (I^c_i Sdot_j + B^c_i S_j) = (I^c_i S_i) . Sdot_j + (B^c_i^T S_i) . S_j`
///   when `j` supports `i`,
/// - `C_ij = S_i . (I^c_j Sdot_j + B^c_j S_j)` when `i` strictly supports `j`,
/// - 0 otherwise.
///
/// So per body `i` the three vectors `I^c_i S_i`, `B^c_i^T S_i` and
/// `I^c_i Sdot_i + B^c_i S_i` are formed once, and each entry is a dot
/// product.
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn coriolis_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_lens(n, &[("q", q), ("qd", qd)])?;
    update_placements(model, data, q);
    // Velocities in base coordinates, screws and their rates.
    for i in 0..n {
        let xw = &data.x_world[i];
        let s = model.joint(i).screw_in(xw);
        let vp = match model.parent(i) {
            Some(p) => data.v[p],
            None => Motion::zero(),
        };
        let v = vp + s * qd[i];
        data.v[i] = v;
        data.s_world[i] = s;
        data.sdot_world[i] = v.cross(&s);
        let iw = model.inertia(i).transformed(xw);
        data.bc[i] = iw.coriolis_factor(&v);
        data.ic[i] = iw;
    }
    for i in (0..n).rev() {
        if let Some(p) = model.parent(i) {
            let (ic, bc) = (data.ic[i], data.bc[i]);
            data.ic[p] += ic;
            data.bc[p] += bc;
        }
    }
    let c = data.coriolis.as_mut_slice();
    c.fill(0.0);
    for i in 0..n {
        let (ic, bc, si) = (&data.ic[i], &data.bc[i], &data.s_world[i]);
        let p = ic.apply(si);
        let b = bc.transpose_apply_ang(si);
        let f = ic.apply(&data.sdot_world[i]) + bc.apply(si);
        // Column-major: entry (r, k) is at k n + r. The diagonal, then for
        // every j that strictly supports i, row i
        // C_ij = (I^c_i S_i) . Sdot_j + (B^c_i^T S_i) . S_j and column i
        // C_ji = S_j . (I^c_i Sdot_i + B^c_i S_i).
        c[i * n + i] = si.dot(&f);
        for &j in model.ancestors(i) {
            let sj = &data.s_world[j];
            c[j * n + i] = data.sdot_world[j].dot(&p) + sj.ang.dot(&b);
            c[i * n + j] = sj.dot(&f);
        }
    }
    Ok(&data.coriolis)
}
