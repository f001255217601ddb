//! The composite-rigid-body algorithm for the mass matrix (RBDA table 6.2).

use super::update_placements;
use crate::error::{DynamicsError, check_len};
use crate::{Data, Model};
use nalgebra::DMatrix;

/// The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm
/// (RBDA table 6.2). O(n d) with `d` the depth of the tree.
///
/// Composite inertias `I^c_i = I_i + sum_children X^* I^c_child X^-1` are
/// accumulated inwards on the 10 parameters (`nac_spatial::Inertia`); then
/// `F = I^c_i S_i` is carried inwards, `M_ji = M_ij = S_j . F`.
///
/// # Errors
/// [`DynamicsError::Dimension`] if `q` has the wrong length.
pub fn crba<'d>(model: &Model, data: &'d mut Data, q: &[f64]) -> Result<&'d DMatrix<f64>, DynamicsError> {
    let n = model.nv();
    check_len("q", q, n)?;
    update_placements(model, data, q);
    for i in 0..n {
        data.ic[i] = *model.inertia(i);
    }
    for i in (0..n).rev() {
        if let Some(p) = model.parent(i) {
            let moved = data.ic[i].transformed(&data.x_parent[i]);
            data.ic[p] += moved;
        }
    }
    let m = &mut data.mass;
    m.fill(0.0);
    for i in 0..n {
        let mut f = data.ic[i].apply(model.motion_subspace(i));
        m[(i, i)] = model.motion_subspace(i).dot(&f);
        let mut j = i;
        while let Some(p) = model.parent(j) {
            f = data.x_parent[j].act_force(&f);
            j = p;
            let mji = model.motion_subspace(j).dot(&f);
            m[(j, i)] = mji;
            m[(i, j)] = mji;
        }
    }
    Ok(&data.mass)
}
