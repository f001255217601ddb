//! The generalised gravity `g(q)` from subtree weights, with no velocity or
//! acceleration pass.

use crate::error::{DynamicsError, check_data, check_len};
use crate::{Data, JointKind, Model};

/// The gravity torques `g(q)`, equal to `RNEA(q, 0, 0)`, in one forward pass
/// (kinematics) and one backward pass. O(n).
///
/// At rest only gravity acts, so the joint `i` carries the weight of the
/// bodies it supports, its subtree `T_i`. In base coordinates let
///
/// $$ m_{T_i} = \sum_{k \in T_i} m_k, \qquad
///    h_{T_i} = \sum_{k \in T_i} (R_k h_k + m_k t_k) $$
///
/// be the subtree's mass and first moment of mass about the base origin
/// (`(R_k, t_k)` the pose of body `k`, `h_k = m_k c_k` its first moment in its
/// own frame). The force that holds the subtree still is the spatial force
/// `I_{T_i} [0; -g] = [g x h_{T_i}; -m_{T_i} g]` (base coordinates, about the
/// base origin). Its component along the joint's screw `S_i = [w; t_i x w]`
/// (`w` the joint axis in base coordinates, `t_i` a point on it) is the
/// moment about the joint axis of the subtree's weight, reversed:
///
/// $$ g_i = w \cdot \big(g \times (h_{T_i} - m_{T_i}\, t_i)\big) \quad\text{(revolute)},
///    \qquad g_i = -m_{T_i}\, w \cdot g \quad\text{(prismatic)}. $$
///
/// The sums are accumulated leaf to root in the same backward pass that
/// reads them, so per body this costs one rotation of `h_k` and a few cross
/// and dot products, after the forward kinematics. The joints' armatures and
/// friction do not enter: they act only with motion.
///
/// # Errors
/// [`DynamicsError::Dimension`] if `q` has the wrong length.
pub fn gravity_torques<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d [f64], DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_len("q", q, n)?;
    // Forward: poses in the base frame and each body's own mass and first
    // moment in base coordinates.
    super::joint_sines(model, data, q);
    for i in 0..n {
        let x = model.joint(i).transform_with(q[i], data.sin_q[i], data.cos_q[i]);
        data.x_parent[i] = x;
        let xw = match model.parent(i) {
            Some(p) => data.x_world[p] * x,
            None => x,
        };
        let inertia = model.inertia(i);
        data.sub_mass[i] = inertia.mass;
        data.sub_moment[i] = xw.rot * inertia.h + xw.trans * inertia.mass;
        data.x_world[i] = xw;
    }
    // Backward: a body's subtree is complete once all later bodies (its
    // descendants come after it) have been added.
    let g = *model.gravity();
    for i in (0..n).rev() {
        let (m, h) = (data.sub_mass[i], data.sub_moment[i]);
        let joint = model.joint(i);
        let xw = &data.x_world[i];
        let w = joint.direction_in(xw);
        data.tau[i] = match joint.kind {
            JointKind::Revolute => w.dot(&g.cross(&(h - xw.trans * m))),
            JointKind::Prismatic => -m * w.dot(&g),
        };
        if let Some(p) = model.parent(i) {
            data.sub_mass[p] += m;
            data.sub_moment[p] += h;
        }
    }
    Ok(&data.tau)
}
