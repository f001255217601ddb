//! The Christoffel-consistent Coriolis matrix `C(q, qd)`.

use super::update_placements;
use crate::error::{DynamicsError, check_len};
use crate::{Data, Model};
use nac_spatial::Motion;
use nalgebra::DMatrix;

/// The Coriolis matrix `C(q, qd)` with `Mdot - 2C` skew-symmetric and
/// `C(q, qd) v` equal to the velocity terms of [`crate::slotine_li`]. O(n d).
///
/// In base coordinates, with joint screws `S_j`, their rates
/// `Sdot_j = V_j x S_j`, and per body the inertia `I_k` and Coriolis factor
/// `B_k = B(I_k, V_k)` (`nac_spatial::Inertia::coriolis_matrix`), the matrix
/// `C = sum_k J_k^T (I_k Jdot_k + B_k J_k)` has entries (Echeandia and Wensing
/// 2021, with composites `I^c_i = sum_(k >= i) I_k`, `B^c_i = sum_(k >= i) B_k`):
///
/// - `C_ij = S_i . (I^c_i Sdot_j + B^c_i S_j)` when `j` supports `i`,
/// - `C_ij = S_i . (I^c_j Sdot_j + B^c_j S_j)` when `i` strictly supports `j`,
/// - 0 otherwise.
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn coriolis_matrix<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    let n = model.nv();
    check_len("q", q, n)?;
    check_len("qd", qd, n)?;
    update_placements(model, data, q);
    // Velocities in base coordinates, screws and their rates.
    for i in 0..n {
        let xw = data.x_world[i];
        let s = xw.act_motion(model.motion_subspace(i));
        let vp = match model.parent(i) {
            Some(p) => data.v[p],
            None => Motion::zero(),
        };
        let v = vp + s * qd[i];
        data.v[i] = v;
        data.s_world[i] = s;
        data.sdot_world[i] = v.cross(&s);
        let iw = model.inertia(i).transformed(&xw);
        data.bc[i] = iw.coriolis_matrix(&v);
        data.ic[i] = iw;
    }
    for i in (0..n).rev() {
        if let Some(p) = model.parent(i) {
            let (ic, bc) = (data.ic[i], data.bc[i]);
            data.ic[p] += ic;
            data.bc[p] += bc;
        }
    }
    let c = &mut data.coriolis;
    c.fill(0.0);
    for i in 0..n {
        let (ic, bc, si) = (&data.ic[i], &data.bc[i], &data.s_world[i]);
        // Row i against the columns j that support i (including j = i).
        let mut k = Some(i);
        while let Some(j) = k {
            let f = ic.apply(&data.sdot_world[j]).to_vector() + bc * data.s_world[j].to_vector();
            c[(i, j)] = si.to_vector().dot(&f);
            k = model.parent(j);
        }
        // Column i against the rows j that strictly support i.
        let f = nac_spatial::Force::from_vector(&(ic.apply(&data.sdot_world[i]).to_vector() + bc * si.to_vector()));
        let mut k = model.parent(i);
        while let Some(j) = k {
            c[(j, i)] = data.s_world[j].dot(&f);
            k = model.parent(j);
        }
    }
    Ok(&data.coriolis)
}
