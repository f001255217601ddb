//! The composite-rigid-body algorithm for the mass matrix (RBDA table 6.2).

use super::update_placements;
use crate::error::{DynamicsError, check_len};
use crate::{Data, Model};
use nalgebra::DMatrix;

/// The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm
/// (RBDA table 6.2). O(n d) with `d` the depth of the tree.
///
/// Everything is in base coordinates (as Pinocchio does): each body's
/// inertia is moved to the base once, `I^w_i = X_i^* I_i X_i^-1`
/// (`nac_spatial::Inertia::transformed`, on the 10 parameters), the
/// composites `I^c_i = I^w_i + sum_children I^c_child` are plain sums, and
/// with the joint screws `S^w_j` in base coordinates
/// `M_ji = M_ij = S^w_j . (I^c_i S^w_i)` for every `j` supporting `i`: one
/// 6-vector dot product per entry instead of moving a force inwards joint by
/// joint. The joints' armatures are added on the diagonal, `M + diag(Ia)`.
///
/// # Errors
/// [`DynamicsError::Dimension`] if `q` has the wrong length.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>, DynamicsError> {
    let n = model.nv();
    check_len("q", q, n)?;
    update_placements(model, data, q);
    for i in 0..n {
        let xw = &data.x_world[i];
        data.s_world[i] = model.joint(i).screw_in(xw);
        data.ic[i] = model.inertia(i).transformed(xw);
    }
    for i in (0..n).rev() {
        if let Some(p) = model.parent(i) {
            let ic = data.ic[i];
            data.ic[p] += ic;
        }
    }
    let m = data.mass.as_mut_slice();
    m.fill(0.0);
    for i in 0..n {
        let f = data.ic[i].apply(&data.s_world[i]);
        m[i * n + i] = data.s_world[i].dot(&f) + model.armature(i);
        for &j in model.ancestors(i) {
            let mji = data.s_world[j].dot(&f);
            m[i * n + j] = mji;
            m[j * n + i] = mji;
        }
    }
    Ok(&data.mass)
}
