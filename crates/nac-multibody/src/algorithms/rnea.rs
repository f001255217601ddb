//! The recursive Newton-Euler algorithm (RBDA table 5.1).

use super::{base_acceleration, update_placements};
use crate::error::{DynamicsError, check_data, check_len, check_lens};
use crate::{Data, Model};

/// Inverse dynamics `tau = M(q) qdd + C(q, qd) qd + g(q)` by the recursive
/// Newton-Euler algorithm in body coordinates (RBDA table 5.1). O(n).
///
/// Outward pass: `v_i = X_i^-1 v_p + S_i qd_i`,
/// `a_i = X_i^-1 a_p + S_i qdd_i + v_i x S_i qd_i`,
/// `f_i = I_i a_i + v_i x* I_i v_i`, with `a_0 = -g`; inward pass:
/// `tau_i = S_i . f_i + Ia_i qdd_i`, `f_p += X_i^* f_i`, with `Ia_i` the
/// joint's armature ([`crate::JointParams`]).
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn rnea<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    qdd: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_lens(n, &[("q", q), ("qd", qd), ("qdd", qdd)])?;
    update_placements(model, data, q);
    let a0 = base_acceleration(model);
    for i in 0..n {
        let s = model.motion_subspace(i);
        let x = &data.x_parent[i];
        let vj = *s * qd[i];
        let (vp, ap) = match model.parent(i) {
            Some(p) => (x.inv_act_motion(&data.v[p]), x.inv_act_motion(&data.a[p])),
            None => (nac_spatial::Motion::zero(), x.inv_act_motion(&a0)),
        };
        let v = vp + vj;
        let a = ap + *s * qdd[i] + v.cross(&vj);
        let inertia = model.inertia(i);
        data.f[i] = inertia.apply(&a) + v.cross_force(&inertia.apply(&v));
        data.v[i] = v;
        data.a[i] = a;
    }
    for i in (0..n).rev() {
        let f = data.f[i];
        // The joint's own reflected rotor inertia (armature) adds Ia qdd_i.
        data.tau[i] = model.motion_subspace(i).dot(&f) + model.armature(i) * qdd[i];
        if let Some(p) = model.parent(i) {
            let fp = data.x_parent[i].act_force(&f);
            data.f[p] += fp;
        }
    }
    Ok(&data.tau)
}

/// The bias torques `C(q, qd) qd + g(q) = RNEA(q, qd, 0)`. O(n).
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn nonlinear_effects<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check_data(data, model.nv())?;
    check_len("q", q, model.nv())?;
    data.scratch.fill(0.0);
    let zeros = std::mem::take(&mut data.scratch);
    let out = rnea(model, data, q, qd, &zeros).map(|_| ());
    data.scratch = zeros;
    out?;
    Ok(&data.tau)
}
