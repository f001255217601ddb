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

use crate::batch::{Lane, sin_cos};
use crate::{Data, Model};
use nac_spatial::Motion;

/// The acceleration of the base frame that accounts for gravity: the base is
/// accelerated upwards, `a_0 = [0; -g]` (RBDA sec. 5.3).
#[inline]
pub(crate) fn base_acceleration(model: &Model) -> Motion {
    Motion::new(nac_spatial::Vec3::zeros(), -model.gravity())
}

/// Fills `data.sin_q` and `data.cos_q` with `(sin, cos)(sigma_i q_i)` for
/// every joint (`sigma_i` its axis's sign), four joints per call of the
/// vector [`crate::batch::sin_cos`] under the AVX2+FMA dispatch (within one
/// unit in the last place of libm's, and the same sines the batched
/// kernels use).
#[inline]
pub(crate) fn joint_sines(model: &Model, data: &mut Data, q: &[f64]) {
    struct Sines<'a>(&'a Model, &'a mut Data, &'a [f64]);
    impl pulp::WithSimd for Sines<'_> {
        type Output = ();
        #[inline(always)]
        fn with_simd<S: pulp::Simd>(self, _simd: S) {
            joint_sines_in(self.0, self.1, self.2);
        }
    }
    nac_spd::update::dispatch_four_wide(Sines(model, data, q));
}

/// [`joint_sines`] for code already running under the dispatch (CRBA's
/// kernel), without a dispatch of its own.
#[inline(always)]
pub(crate) fn joint_sines_in(model: &Model, data: &mut Data, q: &[f64]) {
    let n = model.nv();
    for start in (0..n).step_by(4) {
        let angles = Lane::<4>(std::array::from_fn(|l| {
            let i = (start + l).min(n - 1);
            q[i] * model.joint(i).alignment().1
        }));
        let (s, c) = sin_cos(angles);
        for l in 0..4.min(n - start) {
            data.sin_q[start + l] = s.0[l];
            data.cos_q[start + l] = c.0[l];
        }
    }
}

/// Fills `x_parent` and `x_world` from `q` (lengths already checked).
#[inline]
pub(crate) fn update_placements(model: &Model, data: &mut Data, q: &[f64]) {
    joint_sines(model, data, q);
    for i in 0..model.nv() {
        let x = model.joint(i).transform_with(q[i], data.sin_q[i], data.cos_q[i]);
        data.x_parent[i] = x;
        data.x_world[i] = match model.parent(i) {
            Some(p) => data.x_world[p] * x,
            None => x,
        };
    }
}
