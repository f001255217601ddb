//! Slotine-Li inverse dynamics, `M(q) a + C(q, qd) v + g(q)` with the
//! Christoffel-consistent `C` (the paper's "modified recursive Newton-Euler
//! algorithm", after Niemeyer and Slotine 1991), and the adjoint pass that
//! gives the adaptation signal `b = Y^T r` without forming `Y`.

use super::{base_acceleration, update_placements};
use crate::error::{DynamicsError, check_data, check_len, check_lens};
use crate::{Data, Model};
use nac_spatial::{Motion, body_regressor_transpose_apply};

/// The shared outward pass: body velocities `v_i` (from `qd`), reference
/// velocities `w_i` (from `v`) and reference accelerations
/// `alpha_i = X_i^-1 alpha_p + S_i a_i + v_i x S_i v_i` (from `a`, with
/// `alpha_0 = -g`). `alpha_i` is the fixed-frame rate `J_i a + Jdot_i v` that
/// pairs with the body Coriolis factor `B(I, v)` of `nac-spatial`.
#[inline]
pub(crate) fn outward_pass(model: &Model, data: &mut Data, qd: &[f64], v: &[f64], a: &[f64]) {
    let a0 = base_acceleration(model);
    for i in 0..model.nv() {
        let s = model.motion_subspace(i);
        let x = &data.x_parent[i];
        let vj = *s * qd[i];
        let wj = *s * v[i];
        let (vp, wp, ap) = match model.parent(i) {
            Some(p) => (x.inv_act_motion(&data.v[p]), x.inv_act_motion(&data.w[p]), x.inv_act_motion(&data.a[p])),
            None => (Motion::zero(), Motion::zero(), x.inv_act_motion(&a0)),
        };
        let vi = vp + vj;
        data.v[i] = vi;
        data.w[i] = wp + wj;
        data.a[i] = ap + *s * a[i] + vi.cross(&wj);
    }
}

/// Slotine-Li inverse dynamics `M(q) a + C(q, qd) v + g(q)` (paper eq. 7
/// without the feedback term), with `C` Christoffel-consistent so that
/// `Mdot - 2C` is skew-symmetric. O(n).
///
/// Body forces are `f_i = I_i alpha_i + B(I_i, v_i) w_i`, transmitted inwards
/// as in RNEA; each joint adds its armature term `Ia_i a_i` (`diag(Ia)` is
/// part of `M`). With `v = qd` and `a = qdd` this is [`crate::rnea`].
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn slotine_li<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    v: &[f64],
    a: &[f64],
) -> Result<&'d [f64], DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_lens(n, &[("q", q), ("qd", qd), ("v", v), ("a", a)])?;
    update_placements(model, data, q);
    outward_pass(model, data, qd, v, a);
    inward_pass(model, data, a);
    Ok(&data.tau)
}

#[inline]
fn inward_pass(model: &Model, data: &mut Data, a: &[f64]) {
    let n = model.nv();
    for i in 0..n {
        let inertia = model.inertia(i);
        data.f[i] = inertia.apply(&data.a[i]) + inertia.coriolis_apply(&data.v[i], &data.w[i]);
    }
    for i in (0..n).rev() {
        let f = data.f[i];
        // Armature: diag(Ia) is part of M(q), so it multiplies a.
        data.tau[i] = model.motion_subspace(i).dot(&f) + model.armature(i) * a[i];
        if let Some(p) = model.parent(i) {
            let fp = data.x_parent[i].act_force(&f);
            data.f[p] += fp;
        }
    }
}

/// Slotine-Li inverse dynamics together with `b = Y(q, qd, a, v)^T r`, in one
/// O(n) pass, without forming the regressor `Y`.
///
/// Since `r^T Y Phi = sum_i rho_i . (A_i phi_i)` with `rho_i` the body
/// velocity produced by joint rates `r` (`rho_i = X_i^-1 rho_p + S_i r_i`),
/// the block of `b` for body `i` is `A_i(alpha_i, v_i, w_i)^T rho_i`
/// ([`body_regressor_transpose_apply`]). `b` is what every adaptation law of
/// the paper is driven by (eq. 9, 23, 27). Returns the torques; `b` (length
/// `10 n`) is written into `b_out`.
///
/// # Errors
/// [`DynamicsError::Dimension`] if an input has the wrong length.
pub fn slotine_li_with_adjoint<'d>(
    model: &Model,
    data: &'d mut Data,
    q: &[f64],
    qd: &[f64],
    v: &[f64],
    a: &[f64],
    r: &[f64],
    b_out: &mut [f64],
) -> Result<&'d [f64], DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_len("r", r, n)?;
    check_len("b_out", b_out, 10 * n)?;
    slotine_li(model, data, q, qd, v, a)?;
    for i in 0..n {
        let rho = match model.parent(i) {
            Some(p) => data.x_parent[i].inv_act_motion(&data.rho[p]),
            None => Motion::zero(),
        } + *model.motion_subspace(i) * r[i];
        data.rho[i] = rho;
        let bi = body_regressor_transpose_apply(&data.a[i], &data.v[i], &data.w[i], &rho);
        b_out[10 * i..10 * i + 10].copy_from_slice(bi.as_slice());
    }
    Ok(&data.tau)
}
