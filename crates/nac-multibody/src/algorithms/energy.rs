//! Kinetic and potential energy.

use super::update_placements;
use crate::error::{DynamicsError, check_data, check_len, check_lens};
use crate::{Data, Model};

/// Kinetic energy `1/2 qd^T M(q) qd = sum_i 1/2 (v_i . (I_i v_i) + Ia_i qd_i^2)`
/// (the bodies and the rotors). O(n).
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn kinetic_energy(model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Result<f64, DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_lens(n, &[("q", q), ("qd", qd)])?;
    update_placements(model, data, q);
    let mut e = 0.0;
    for i in 0..n {
        let vj = *model.motion_subspace(i) * qd[i];
        let v = match model.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.v[p]) + vj,
            None => vj,
        };
        data.v[i] = v;
        let ia = model.armature(i);
        e += model.inertia(i).kinetic_energy(&v) + 0.5 * ia * qd[i] * qd[i];
    }
    Ok(e)
}

/// Potential energy in the gravity field, `-g . sum_i m_i c_i` with `c_i`
/// the centre of mass in the base frame (zero at the base origin). O(n).
///
/// # Errors
/// [`DynamicsError::Dimension`] if `q` has the wrong length.
pub fn potential_energy(model: &Model, data: &mut Data, q: &[f64]) -> Result<f64, DynamicsError> {
    check_data(data, model.nv())?;
    check_len("q", q, model.nv())?;
    update_placements(model, data, q);
    let g = model.gravity();
    let mut e = 0.0;
    for i in 0..model.nv() {
        let x = &data.x_world[i];
        let inertia = model.inertia(i);
        // m c_world = R h + m t
        let mc = x.rot * inertia.h + x.trans * inertia.mass;
        e -= g.dot(&mc);
    }
    Ok(e)
}
