//! The body-level Coriolis factorisation that makes the joint-space Coriolis
//! matrix Christoffel-consistent (`Mdot - 2C` skew-symmetric).
//!
//! For a body with inertia `I` moving with spatial velocity `V` (both in a
//! frame fixed in space at this instant), the inertia changes at the rate
//! `Idot = V x* I - I V x`. The factorisation (Niemeyer and Slotine 1991;
//! Echeandia and Wensing 2021)
//!
//! $$ B(I, V)\,w = \tfrac12\left(V\times^*(I w) + w\times^*(I V) - I\,(V\times w)\right) $$
//!
//! satisfies `B(I, V) V = V x* (I V)` (so it reproduces Newton-Euler) and
//! `B + B^T = Idot` (so `Idot - 2B` is skew-symmetric). Summed over the bodies
//! of a mechanism through their Jacobians this gives a Coriolis matrix `C`
//! with `Mdot - 2C` skew-symmetric, as Slotine-Li adaptive control needs.

use crate::{Force, Inertia, Mat6, Motion};

impl Inertia {
    /// `B(I, V) w`, the body Coriolis factor applied to `w` (module docs).
    #[inline]
    pub fn coriolis_apply(&self, v: &Motion, w: &Motion) -> Force {
        let iw = self.apply(w);
        let iv = self.apply(v);
        let i_vxw = self.apply(&v.cross(w));
        (v.cross_force(&iw) + w.cross_force(&iv) - i_vxw) * 0.5
    }

    /// The 6x6 matrix of `w -> B(I, V) w`:
    /// `1/2 (crf(V) I + crfbar(I V) - I crm(V))`, where `crfbar(f) w = w x* f`.
    pub fn coriolis_matrix(&self, v: &Motion) -> Mat6 {
        let i = self.matrix();
        let iv = self.apply(v);
        (v.cross_force_matrix() * i + iv.cross_bar_matrix() - i * v.cross_matrix()) * 0.5
    }

    /// The rate of change `Idot = crf(V) I - I crm(V)` of this inertia, in a
    /// frame fixed in space, when the body moves with spatial velocity `v`.
    pub fn derivative_matrix(&self, v: &Motion) -> Mat6 {
        let i = self.matrix();
        v.cross_force_matrix() * i - i * v.cross_matrix()
    }
}

#[cfg(test)]
mod tests {
    use crate::inertia::tests::inertia;
    use crate::vectors::tests::motion;
    use crate::{Mat6, Se3};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(5), ..ProptestConfig::default() })]

        #[test]
        fn reproduces_newton_euler(i in inertia(), v in motion(3.0)) {
            let lhs = i.coriolis_apply(&v, &v);
            let rhs = v.cross_force(&(i * v));
            prop_assert!((lhs - rhs).coord_norm() < 1e-10 * (1.0 + rhs.coord_norm()));
        }

        #[test]
        fn idot_minus_2b_is_skew(i in inertia(), v in motion(3.0)) {
            let b = i.coriolis_matrix(&v);
            let n = i.derivative_matrix(&v) - b * 2.0;
            prop_assert!((n + n.transpose()).norm() < 1e-10 * (1.0 + b.norm()));
        }

        #[test]
        fn matrix_matches_apply(i in inertia(), v in motion(3.0), w in motion(3.0)) {
            let lhs = i.coriolis_matrix(&v) * w.to_vector();
            prop_assert!((lhs - i.coriolis_apply(&v, &w).to_vector()).norm() < 1e-10 * (1.0 + lhs.norm()));
        }

        #[test]
        fn derivative_matches_finite_difference(i in inertia(), v in motion(2.0)) {
            // A body moving with spatial velocity v (fixed-frame coordinates) has pose exp(t v).
            let h = 1e-6;
            let ip = i.transformed(&Se3::exp(&(v * h))).matrix();
            let im = i.transformed(&Se3::exp(&(v * -h))).matrix();
            let fd: Mat6 = (ip - im) / (2.0 * h);
            let exact = i.derivative_matrix(&v);
            prop_assert!((fd - exact).norm() < 1e-6 * (1.0 + exact.norm()));
        }
    }
}
