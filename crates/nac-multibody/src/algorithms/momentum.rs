//! The momentum form of the dynamics and its two regressors, which need no
//! joint acceleration.
//!
//! With the generalised momentum `p = M(q) qd` and the Christoffel-consistent
//! `C` (so `Mdot = C + C^T`), the equations of motion
//! `M qdd + C qd + g + tau_fr = tau` read
//!
//! $$ \tau = \dot p - C(q,\dot q)^T \dot q + g(q) + \tau_{fr}(\dot q), $$
//!
//! and both `p` and the rest are linear in the parameters:
//!
//! $$ Y_p(q,\dot q)\,\Phi = M(q)\dot q, \qquad
//!    Y_c(q,\dot q)\,\Phi = -C(q,\dot q)^T\dot q + g(q) + \tau_{fr}(\dot q). $$
//!
//! In base coordinates, with joint screws `S_j`, their rates
//! `Sdot_j = V_j x S_j` and body velocities `V_k`, the kinetic energy is
//! `T = 1/2 sum_k V_k . I_k V_k` (body frame, `I_k` constant) and
//! `C^T qd = dT/dq` (Lagrange: `tau = pdot - dT/dq + g`). Since
//! `dV_k/dq_j = X_(k<-0) Sdot_j` in body-`k` coordinates for every `j`
//! supporting `k`,
//!
//! $$ (C^T\dot q)_j = \sum_{k \succeq j} (X_{k\leftarrow 0}\dot S_j)\cdot \mathcal I_k V_k,
//!    \qquad (M\dot q)_j = \sum_{k\succeq j} (X_{k\leftarrow 0}S_j)\cdot\mathcal I_k V_k, $$
//!
//! and `g_j = sum_k (X_(k<-0) S_j) . I_k a_(g,k)` with `a_(g,k)` the base's
//! upward acceleration `[0; -g]` in body `k`'s frame. Each term is a bilinear
//! form `x . I(phi) y`, whose gradient in `phi_k` is
//! [`nac_spatial::bilinear_gradient`]; so block `(j, k)` of `Y_p` is
//! `G(X S_j, V_k)` and of `Y_c` is `G(X S_j, a_(g,k)) - G(X Sdot_j, V_k)`.
//!
//! Joint-level parameters `psi_j = [Ia_j, Fv_j, Fc_j]` (columns `10 n + 3 j ..`)
//! when asked for: the armature adds `Ia_j qd_j` to `p_j` (it is in `M`,
//! constant, so not in `C`), friction adds `Fv_j qd_j + Fc_j s(qd_j)` to `Y_c`.

use super::{base_acceleration, update_placements};
use crate::error::{DynamicsError, check_data, check_lens};
use crate::{Data, Model, SignFunction};
use nac_spatial::{Motion, bilinear_gradient};
use nalgebra::DMatrix;

/// The momentum regressor `Y_p(q, qd)` (with `Y_p Phi = M(q) qd`) and the
/// rest of the momentum form, `Y_c(q, qd)` (with
/// `Y_c Phi = -C(q, qd)^T qd + g(q)`, plus friction when joint columns are
/// kept); see the module docs. Both `n x 10 n`, or `n x 13 n` with the
/// joint-level parameters. Buffers are allocated once in
/// [`MomentumRegressor::new`]; [`MomentumRegressor::compute`] allocates
/// nothing.
#[derive(Clone, Debug)]
pub struct MomentumRegressor {
    n: usize,
    joints: Option<SignFunction>,
    yp: DMatrix<f64>,
    yc: DMatrix<f64>,
}

impl MomentumRegressor {
    /// Buffers for `model`. With `joints: Some(sign)` the joint-level
    /// columns `[Ia_j, Fv_j, Fc_j]` are added, with `sign` the sign function
    /// of the Coulomb term.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidSetting`] for a bad sign function.
    pub fn new(model: &Model, joints: Option<SignFunction>) -> Result<Self, DynamicsError> {
        if let Some(s) = joints {
            s.validate()?;
        }
        let n = model.nv();
        let cols = if joints.is_some() { 13 * n } else { 10 * n };
        Ok(Self { n, joints, yp: DMatrix::zeros(n, cols), yc: DMatrix::zeros(n, cols) })
    }

    /// The number of columns: `10 n`, or `13 n` with joint-level parameters.
    pub fn cols(&self) -> usize {
        self.yp.ncols()
    }

    /// Whether the joint-level columns are kept.
    pub fn has_joint_columns(&self) -> bool {
        self.joints.is_some()
    }

    /// `Y_p` of the last [`MomentumRegressor::compute`].
    pub fn momentum(&self) -> &DMatrix<f64> {
        &self.yp
    }

    /// `Y_c` of the last [`MomentumRegressor::compute`].
    pub fn rest(&self) -> &DMatrix<f64> {
        &self.yc
    }

    /// Fills `Y_p(q, qd)` and `Y_c(q, qd)`. O(n d), `d` the depth of the tree.
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for wrong input lengths or a model with
    /// another number of joints.
    pub fn compute(&mut self, model: &Model, data: &mut Data, q: &[f64], qd: &[f64]) -> Result<(), DynamicsError> {
        check_data(data, model.nv())?;
        let n = self.n;
        if model.nv() != n {
            return Err(DynamicsError::Dimension { what: "model joints", expected: n, got: model.nv() });
        }
        check_lens(n, &[("q", q), ("qd", qd)])?;
        update_placements(model, data, q);
        // World-frame velocities, screws and screw rates (as the Coriolis matrix).
        for i in 0..n {
            let s = model.joint(i).screw_in(&data.x_world[i]);
            let vp = match model.parent(i) {
                Some(p) => data.v[p],
                None => Motion::zero(),
            };
            let v = vp + s * qd[i];
            data.v[i] = v;
            data.s_world[i] = s;
            data.sdot_world[i] = v.cross(&s);
        }
        let a0 = base_acceleration(model);
        let (yp, yc) = (self.yp.as_mut_slice(), self.yc.as_mut_slice());
        yp.fill(0.0);
        yc.fill(0.0);
        for k in 0..n {
            let x = &data.x_world[k];
            let vk = x.inv_act_motion(&data.v[k]);
            let ag = x.inv_act_motion(&a0);
            // Column block of body k; entry (j, 10 k + c) is at (10 k + c) n + j.
            let bp = &mut yp[10 * k * n..10 * (k + 1) * n];
            let bc = &mut yc[10 * k * n..10 * (k + 1) * n];
            let own = model.motion_subspace(k);
            let mut put = |j: usize, s: &Motion, sd: &Motion| {
                let gp = bilinear_gradient(s, &vk);
                let gc = bilinear_gradient(s, &ag) - bilinear_gradient(sd, &vk);
                for c in 0..10 {
                    bp[c * n + j] = gp[c];
                    bc[c * n + j] = gc[c];
                }
            };
            put(k, own, &vk.cross(own));
            for &j in model.ancestors(k) {
                put(j, &x.inv_act_motion(&data.s_world[j]), &x.inv_act_motion(&data.sdot_world[j]));
            }
        }
        if let Some(sign) = self.joints {
            let base = 10 * n;
            for j in 0..n {
                // Entry (j, base + 3 j + c) at (base + 3 j + c) n + j.
                let col = |c: usize| (base + 3 * j + c) * n + j;
                yp[col(0)] = qd[j];
                yc[col(1)] = qd[j];
                yc[col(2)] = sign.eval(qd[j]);
            }
        }
        Ok(())
    }
}
