//! Forward dynamics: the articulated-body algorithm, and CRBA + Cholesky.

use super::{base_acceleration, update_placements};
use crate::error::{DynamicsError, check_data, check_len, check_lens};
use crate::{Data, Model};
use nac_spatial::ArticulatedInertia;

/// Forward dynamics `qdd = M(q)^-1 (tau - C(q, qd) qd - g(q))` by the
/// articulated-body algorithm (RBDA table 7.1). O(n). With armature the joint
/// inertia is `D_i = S_i^T I^A_i S_i + Ia_i`, and `D_i` is what the
/// articulated inertia passed to the parent is reduced by, so ABA inverts
/// RNEA and agrees with CRBA's `M + diag(Ia)`.
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length;
/// [`DynamicsError::SingularArticulatedInertia`] if a joint's articulated
/// inertia `S^T I^A S + Ia` is not positive (inconsistent parameters).
pub fn aba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_lens(n, &[("q", q), ("qd", qd), ("tau", tau)])?;
    update_placements(model, data, q);
    // Pass 1: velocities, velocity-product accelerations, bias forces.
    for i in 0..n {
        let s = model.motion_subspace(i);
        let vj = *s * qd[i];
        let v = match model.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.v[p]) + vj,
            None => vj,
        };
        data.v[i] = v;
        data.c[i] = v.cross(&vj);
        let inertia = model.inertia(i);
        data.ia[i] = ArticulatedInertia::from(inertia);
        data.pa[i] = v.cross_force(&inertia.apply(&v));
    }
    // Pass 2: articulated inertias and bias forces, inwards.
    for i in (0..n).rev() {
        let s = model.motion_subspace(i);
        let u = data.ia[i].apply(s);
        // D_i = S^T I^A S + Ia_i: the armature is felt by the joint alone.
        let d = s.dot(&u) + model.armature(i);
        if d.is_nan() || d <= 0.0 {
            return Err(DynamicsError::SingularArticulatedInertia { index: i, value: d });
        }
        let uu = tau[i] - s.dot(&data.pa[i]);
        data.u[i] = u;
        data.d[i] = d;
        data.uu[i] = uu;
        if let Some(p) = model.parent(i) {
            let ia = data.ia[i].sub_outer(&u, d);
            let pa = data.pa[i] + ia.apply(&data.c[i]) + u * (uu / d);
            let x = &data.x_parent[i];
            let moved = ia.transformed(x);
            let pmoved = x.act_force(&pa);
            data.ia[p] += moved;
            data.pa[p] += pmoved;
        }
    }
    // Pass 3: accelerations, outwards.
    let a0 = base_acceleration(model);
    for i in 0..n {
        let s = model.motion_subspace(i);
        let ap = match model.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.a[p]),
            None => data.x_parent[i].inv_act_motion(&a0),
        };
        let a = ap + data.c[i];
        let qdd = (data.uu[i] - data.u[i].dot(&a)) / data.d[i];
        data.qdd[i] = qdd;
        data.a[i] = a + *s * qdd;
    }
    Ok(&data.qdd)
}

/// Forward dynamics by the mass matrix: CRBA for `M(q)`, RNEA for the bias
/// `C qd + g`, then a Cholesky solve (faer, in place, no allocation). O(n^3)
/// but simple; kept as an independent check of [`aba`] and for comparison.
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length;
/// [`DynamicsError::SingularMassMatrix`] if `M(q)` is not positive-definite.
pub fn forward_dynamics_crba<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    tau: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_len("tau", tau, n)?;
    super::rnea::nonlinear_effects(model, data, q, qd)?;
    for i in 0..n {
        data.qdd[i] = tau[i] - data.tau[i];
    }
    let mut rhs = std::mem::take(&mut data.qdd);
    let solved = super::mass_solve::mass_matrix_solve(model, data, q, &mut rhs);
    data.qdd = rhs;
    solved?;
    Ok(&data.qdd)
}

/// The joint-space articulated inertias `D_i = S_i^T I^A_i S_i + Ia_i` of
/// every joint at configuration `q` (pass 2 of [`aba`] without the bias
/// terms), written into `data.d`. Unlike [`aba`] this never refuses: a joint
/// with `D_i <= 0` passes its articulated inertia on unreduced. Used when a
/// model is built to find joints that can move no inertia at all.
pub(crate) fn joint_articulated_inertias<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> &'d [f64] {
    update_placements(model, data, q);
    for i in 0..model.nv() {
        data.ia[i] = ArticulatedInertia::from(model.inertia(i));
    }
    for i in (0..model.nv()).rev() {
        let s = model.motion_subspace(i);
        let u = data.ia[i].apply(s);
        let d = s.dot(&u) + model.armature(i);
        data.d[i] = d;
        if let Some(p) = model.parent(i) {
            let ia = if d > 0.0 { data.ia[i].sub_outer(&u, d) } else { data.ia[i] };
            let moved = ia.transformed(&data.x_parent[i]);
            data.ia[p] += moved;
        }
    }
    &data.d
}
