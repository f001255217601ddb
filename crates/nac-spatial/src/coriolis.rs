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

use crate::{Force, Inertia, Mat3, Mat6, Motion, Vec3};
use std::ops::{Add, AddAssign};

/// The body Coriolis factor `B(I, V)` (module docs) in block form. Of its
/// four 3x3 blocks only two are nonzero:
///
/// $$ B(\mathcal I, V) = \begin{bmatrix} B_{\omega\omega} & 0 \\ -\hat f & 0 \end{bmatrix}, \qquad
///    B_{\omega\omega} = \tfrac12\left(\hat\omega \bar I - \bar I\hat\omega - \hat n
///    - h\nu^T - \nu h^T\right) + (h\cdot\nu)\,\mathbf 1, $$
///
/// where `V = [omega; nu]`, `I = (m, h, bar I)` and `[n; f] = I V` is the
/// momentum (`f = m nu + omega x h`). So `B w` depends only on the angular
/// part of `w`, and the factor is 12 numbers instead of 36. It is linear in
/// the inertia, so the factors of several bodies moving differently (all in
/// one frame) add up to the factor of their sum, the composite `B^c` of the
/// Coriolis-matrix algorithm.
///
/// Built by [`Inertia::coriolis_factor`]; equal to
/// [`Inertia::coriolis_matrix`] (tested).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CoriolisFactor {
    /// The angular-angular block `B_ww`.
    pub ang: Mat3,
    /// The linear momentum `f` of `I V`; the linear-angular block is `-[f]`.
    pub momentum: Vec3,
}

impl Default for CoriolisFactor {
    fn default() -> Self {
        Self::zero()
    }
}

impl CoriolisFactor {
    /// The zero factor.
    #[inline]
    pub fn zero() -> Self {
        Self { ang: Mat3::zeros(), momentum: Vec3::zeros() }
    }

    /// `B w = [B_ww omega_w; omega_w x f]`.
    #[inline]
    pub fn apply(&self, w: &Motion) -> Force {
        Force { ang: self.ang * w.ang, lin: w.ang.cross(&self.momentum) }
    }

    /// `B^T x = [B_ww^T x_ang + f x x_lin; 0]`, returned as the angular part
    /// only (the linear part is zero): the pairing `x . (B w)` equals
    /// `w_ang . transpose_apply_ang(x)` for every `w`.
    #[inline]
    pub fn transpose_apply_ang(&self, x: &Motion) -> Vec3 {
        self.ang.tr_mul(&x.ang) + self.momentum.cross(&x.lin)
    }

    /// The 6x6 matrix.
    pub fn matrix(&self) -> Mat6 {
        let mut out = Mat6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.ang);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-crate::skew(&self.momentum)));
        out
    }
}

impl AddAssign for CoriolisFactor {
    #[inline]
    fn add_assign(&mut self, o: Self) {
        self.ang += o.ang;
        self.momentum += o.momentum;
    }
}

impl Add for CoriolisFactor {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self { ang: self.ang + o.ang, momentum: self.momentum + o.momentum }
    }
}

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

    /// The body Coriolis factor `B(I, V)` in block form ([`CoriolisFactor`]),
    /// in closed form: with `W = [omega] bar I` (so that
    /// `[omega] bar I - bar I [omega] = W + W^T`), `n = bar I omega + h x nu`
    /// and `f = m nu + omega x h`,
    /// `B_ww = (W + W^T - h nu^T - nu h^T - [n]) / 2 + (h . nu) 1`.
    /// About 60 multiplications, against two 6x6 products for
    /// [`Inertia::coriolis_matrix`].
    #[inline]
    pub fn coriolis_factor(&self, v: &Motion) -> CoriolisFactor {
        let (om, nu, h, i) = (&v.ang, &v.lin, &self.h, &self.rot);
        // W = [omega] bar I, column by column.
        let w0 = om.cross(&i.column(0).into_owned());
        let w1 = om.cross(&i.column(1).into_owned());
        let w2 = om.cross(&i.column(2).into_owned());
        let n = i * om + h.cross(nu);
        let f = nu * self.mass + om.cross(h);
        let hn = h.dot(nu);
        // Symmetric part S = (W + W^T - h nu^T - nu h^T) / 2 + (h . nu) 1,
        // skew part -[n] / 2.
        let sxx = w0.x - h.x * nu.x + hn;
        let syy = w1.y - h.y * nu.y + hn;
        let szz = w2.z - h.z * nu.z + hn;
        let sxy = 0.5 * (w1.x + w0.y - h.x * nu.y - nu.x * h.y);
        let syz = 0.5 * (w2.y + w1.z - h.y * nu.z - nu.y * h.z);
        let szx = 0.5 * (w0.z + w2.x - h.z * nu.x - nu.z * h.x);
        let (nx, ny, nz) = (0.5 * n.x, 0.5 * n.y, 0.5 * n.z);
        #[rustfmt::skip]
        let ang = Mat3::new(
            sxx,      sxy + nz, szx - ny,
            sxy - nz, syy,      syz + nx,
            szx + ny, syz - nx, szz,
        );
        CoriolisFactor { ang, momentum: f }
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

    #[test]
    fn zero_factor_is_zero() {
        assert_eq!(super::CoriolisFactor::default().matrix(), Mat6::zeros());
    }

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
        fn block_factor_matches_matrix(i in inertia(), v in motion(3.0), w in motion(3.0), x in motion(3.0), x_pose in crate::se3::tests::se3()) {
            // Also in a frame where the origin is far from the centre of mass.
            for i in [i, i.transformed(&x_pose)] {
                let b = i.coriolis_matrix(&v);
                let f = i.coriolis_factor(&v);
                let scale = 1.0 + b.norm();
                prop_assert!((f.matrix() - b).norm() < 1e-12 * scale);
                prop_assert!((f.apply(&w).to_vector() - b * w.to_vector()).norm() < 1e-12 * scale * (1.0 + w.coord_norm()));
                let bt = b.transpose() * x.to_vector();
                prop_assert!((f.transpose_apply_ang(&x) - bt.fixed_rows::<3>(0)).norm() < 1e-12 * scale * (1.0 + x.coord_norm()));
                prop_assert!(bt.fixed_rows::<3>(3).norm() < 1e-12 * scale * (1.0 + x.coord_norm()));
            }
        }

        #[test]
        fn block_factors_add_like_matrices(i in inertia(), j in inertia(), v in motion(3.0), u in motion(3.0)) {
            let sum = i.coriolis_factor(&v) + j.coriolis_factor(&u);
            let mut acc = i.coriolis_factor(&v);
            acc += j.coriolis_factor(&u);
            prop_assert_eq!(sum, acc);
            let expected = i.coriolis_matrix(&v) + j.coriolis_matrix(&u);
            prop_assert!((sum.matrix() - expected).norm() < 1e-12 * (1.0 + expected.norm()));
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
