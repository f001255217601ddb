//! The rigid-body algorithms. Each takes `(&Model, &mut Data, inputs)`,
//! checks input lengths, allocates nothing, and leaves its result in `Data`.

pub(crate) mod aba;
pub(crate) mod coriolis;
pub(crate) mod crba;
pub(crate) mod energy;
pub(crate) mod filtered;
pub(crate) mod friction;
pub(crate) mod gravity;
pub(crate) mod kinematics;
pub(crate) mod mass_solve;
pub(crate) mod momentum;
pub(crate) mod regressor;
pub(crate) mod rnea;
pub(crate) mod slotine_li;

use crate::{Data, Model};
use nac_spatial::Motion;

/// The acceleration of the base frame that accounts for gravity: the base is
/// accelerated upwards, `a_0 = [0; -g]` (RBDA sec. 5.3).
#[inline]
pub(crate) fn base_acceleration(model: &Model) -> Motion {
    Motion::new(nac_spatial::Vec3::zeros(), -model.gravity())
}

/// Fills `x_parent` and `x_world` from `q` (lengths already checked).
#[inline]
pub(crate) fn update_placements(model: &Model, data: &mut Data, q: &[f64]) {
    for i in 0..model.nv() {
        let x = model.joint(i).transform(q[i]);
        data.x_parent[i] = x;
        data.x_world[i] = match model.parent(i) {
            Some(p) => data.x_world[p] * x,
            None => x,
        };
    }
}
