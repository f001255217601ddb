//! Rigid-body spatial inertia in its 10-parameter form.

use crate::so3::{rotate_symmetric, skew};
use crate::{Force, Mat3, Mat6, Motion, Se3, Vec3, Vec10};
use std::ops::{Add, AddAssign, Mul, Sub};

/// The spatial inertia of a rigid body, stored as its 10 inertial parameters
/// about the origin of the frame it is expressed in.
///
/// As a 6x6 operator on motion vectors `[omega; v]` (RBDA eq. 2.63):
///
/// $$ \mathcal I = \begin{bmatrix} \bar I & \hat{h} \\ \hat{h}^T & m\mathbf 1 \end{bmatrix},
///    \qquad h = m c $$
///
/// where `bar I` is the rotational inertia about the frame origin. The set of
/// physically consistent inertias is not checked here (see `nac-spd`): every
/// function is linear in the parameters and accepts any values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass `m`.
    pub mass: f64,
    /// First moment of mass `h = m c` about the frame origin.
    pub h: Vec3,
    /// Rotational inertia about the frame origin, a symmetric matrix with
    /// tensor entries (`I_xy = -integral(x y dm)`).
    pub rot: Mat3,
}

impl Default for Inertia {
    fn default() -> Self {
        Self::zero()
    }
}

impl Inertia {
    /// The zero inertia (a massless body).
    #[inline]
    pub fn zero() -> Self {
        Self { mass: 0.0, h: Vec3::zeros(), rot: Mat3::zeros() }
    }

    /// The inertia with parameters
    /// `phi = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]`.
    #[inline]
    pub fn from_phi(phi: &Vec10) -> Self {
        Self {
            mass: phi[0],
            h: Vec3::new(phi[1], phi[2], phi[3]),
            rot: Mat3::new(phi[4], phi[7], phi[9], phi[7], phi[5], phi[8], phi[9], phi[8], phi[6]),
        }
    }

    /// The parameters `phi`, inverse of [`Inertia::from_phi`] (the rotational
    /// inertia is read from its upper triangle).
    #[inline]
    pub fn to_phi(&self) -> Vec10 {
        let i = &self.rot;
        Vec10::from([
            self.mass,
            self.h.x,
            self.h.y,
            self.h.z,
            i[(0, 0)],
            i[(1, 1)],
            i[(2, 2)],
            i[(0, 1)],
            i[(1, 2)],
            i[(0, 2)],
        ])
    }

    /// The inertia of a body of mass `m` whose centre of mass is at `com` and
    /// whose rotational inertia about the centre of mass, in this frame's
    /// axes, is `inertia_com` (parallel-axis theorem):
    ///
    /// $$ \bar I = I_C + m\,\hat{c}^T \hat{c} $$
    pub fn from_mass_com_inertia(m: f64, com: Vec3, inertia_com: Mat3) -> Self {
        let cx = skew(&com);
        Self { mass: m, h: com * m, rot: inertia_com + cx.transpose() * cx * m }
    }

    /// The centre of mass `h / m` (infinite or NaN if the mass is zero).
    #[inline]
    pub fn com(&self) -> Vec3 {
        self.h / self.mass
    }

    /// The rotational inertia about the centre of mass,
    /// `I_C = bar I - m [c]^T [c] = bar I - [h]^T [h] / m`.
    pub fn inertia_about_com(&self) -> Mat3 {
        let hx = skew(&self.h);
        self.rot - hx.transpose() * hx / self.mass
    }

    /// The 6x6 matrix of the operator (RBDA eq. 2.63).
    pub fn matrix(&self) -> Mat6 {
        let hx = skew(&self.h);
        let mut out = Mat6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&hx);
        out.fixed_view_mut::<3, 3>(3, 0).copy_from(&hx.transpose());
        out.fixed_view_mut::<3, 3>(3, 3).copy_from(&(Mat3::identity() * self.mass));
        out
    }

    /// The momentum `I m` of a body moving with `m`:
    /// `n = bar I omega + h x v`, `f = m v - h x omega`.
    #[inline]
    pub fn apply(&self, m: &Motion) -> Force {
        Force { ang: self.rot * m.ang + self.h.cross(&m.lin), lin: m.lin * self.mass - self.h.cross(&m.ang) }
    }

    /// The same body expressed in another frame. `x` is the pose of this
    /// inertia's frame B in the new frame A; the result is `X^* I X^-1` with
    /// `X = ^A X_B`. Through the second moment `Sigma = tr(bar I)/2 1 - bar I`,
    /// which transforms as
    ///
    /// $$ \Sigma_A = R\Sigma_B R^T + D,\quad D = t\,g^T + g\,t^T + m\,t t^T,\quad g = R h,
    ///    \quad h_A = g + m t, $$
    ///
    /// and since the trace is invariant under rotation this is
    /// `bar I_A = R bar I_B R^T + tr(D) 1 - D`. With `k = g + m t / 2`,
    /// `D = t k^T + k t^T`: only the six distinct entries of the symmetric
    /// `R bar I R^T` (45 products) and of `D` are formed, and the result is
    /// exactly symmetric.
    #[inline]
    pub fn transformed(&self, x: &Se3) -> Inertia {
        let r = &x.rot;
        let t = &x.trans;
        let m = self.mass;
        let g = r * self.h;
        let k = g + t * (0.5 * m);
        let rir = rotate_symmetric(r, &self.rot);
        let (tk0, tk1, tk2) = (t.x * k.x, t.y * k.y, t.z * k.z);
        let xx = rir[(0, 0)] + 2.0 * (tk1 + tk2);
        let yy = rir[(1, 1)] + 2.0 * (tk0 + tk2);
        let zz = rir[(2, 2)] + 2.0 * (tk0 + tk1);
        let xy = rir[(0, 1)] - (t.x * k.y + k.x * t.y);
        let yz = rir[(1, 2)] - (t.y * k.z + k.y * t.z);
        let zx = rir[(0, 2)] - (t.z * k.x + k.z * t.x);
        Inertia { mass: m, h: g + t * m, rot: Mat3::new(xx, xy, zx, xy, yy, yz, zx, yz, zz) }
    }

    /// The same body expressed in frame B, given this inertia in frame A and
    /// the pose `x` of B in A (inverse of [`Inertia::transformed`]).
    pub fn inv_transformed(&self, x: &Se3) -> Inertia {
        self.transformed(&x.inverse())
    }

    /// The kinetic energy `1/2 v . (I v)` of the body moving with `v`.
    #[inline]
    pub fn kinetic_energy(&self, v: &Motion) -> f64 {
        0.5 * v.dot(&self.apply(v))
    }
}

impl Mul<Motion> for Inertia {
    type Output = Force;
    #[inline]
    fn mul(self, m: Motion) -> Force {
        self.apply(&m)
    }
}

impl Mul<&Motion> for &Inertia {
    type Output = Force;
    #[inline]
    fn mul(self, m: &Motion) -> Force {
        self.apply(m)
    }
}

impl Mul<f64> for Inertia {
    type Output = Inertia;
    #[inline]
    fn mul(self, s: f64) -> Inertia {
        Inertia { mass: self.mass * s, h: self.h * s, rot: self.rot * s }
    }
}

impl Add for Inertia {
    type Output = Inertia;
    /// The inertia of two bodies rigidly joined (both in the same frame).
    #[inline]
    fn add(self, o: Inertia) -> Inertia {
        Inertia { mass: self.mass + o.mass, h: self.h + o.h, rot: self.rot + o.rot }
    }
}

impl Sub for Inertia {
    type Output = Inertia;
    #[inline]
    fn sub(self, o: Inertia) -> Inertia {
        Inertia { mass: self.mass - o.mass, h: self.h - o.h, rot: self.rot - o.rot }
    }
}

impl AddAssign for Inertia {
    #[inline]
    fn add_assign(&mut self, o: Inertia) {
        self.mass += o.mass;
        self.h += o.h;
        self.rot += o.rot;
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::se3::tests::se3;
    use crate::vectors::tests::{motion, vec3};
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    /// Random physically plausible inertias: positive mass, a centre of mass
    /// within 0.5 m, and a central inertia built from positive second moments.
    pub(crate) fn inertia() -> impl Strategy<Value = Inertia> {
        (0.1..10.0f64, vec3(0.5), (0.01..0.3f64, 0.01..0.3f64, 0.01..0.3f64), vec3(3.1)).prop_map(
            |(m, c, (a, b, d), w)| {
                let r = crate::exp_so3(&w);
                let sigma = Mat3::from_diagonal(&Vec3::new(a * a, b * b, d * d)) * m;
                let ic = Mat3::identity() * sigma.trace() - sigma;
                let rotated = r * ic * r.transpose();
                Inertia::from_mass_com_inertia(m, c, (rotated + rotated.transpose()) * 0.5)
            },
        )
    }

    #[test]
    fn phi_order_is_the_papers() {
        let phi = Vec10::from([1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 10.0]);
        let i = Inertia::from_phi(&phi);
        assert_eq!(i.mass, 1.0);
        assert_eq!(i.h, Vec3::new(2.0, 3.0, 4.0));
        assert_eq!((i.rot[(0, 0)], i.rot[(1, 1)], i.rot[(2, 2)]), (5.0, 6.0, 7.0));
        assert_eq!((i.rot[(0, 1)], i.rot[(1, 2)], i.rot[(2, 0)]), (8.0, 9.0, 10.0));
        assert_eq!(i.to_phi(), phi);
    }

    #[test]
    fn point_mass_momentum() {
        // 2 kg at (1, 0, 0), frame spinning about z at 1 rad/s: the mass moves at +y with 1 m/s.
        let i = Inertia::from_mass_com_inertia(2.0, Vec3::x(), Mat3::zeros());
        let h = i * Motion::new(Vec3::z(), Vec3::zeros());
        assert_relative_eq!(h.lin, Vec3::new(0.0, 2.0, 0.0));
        assert_relative_eq!(h.ang, Vec3::new(0.0, 0.0, 2.0));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(4), ..ProptestConfig::default() })]

        #[test]
        fn apply_matches_matrix_and_matrix_is_symmetric(i in inertia(), m in motion(3.0)) {
            prop_assert!(((i * m).to_vector() - i.matrix() * m.to_vector()).norm() < 1e-10);
            prop_assert!((i.matrix() - i.matrix().transpose()).norm() == 0.0);
            prop_assert!(i.kinetic_energy(&m) >= 0.0);
        }

        #[test]
        fn phi_round_trip(i in inertia()) {
            prop_assert!((Inertia::from_phi(&i.to_phi()).matrix() - i.matrix()).norm() < 1e-15);
        }

        #[test]
        fn transformed_is_congruence(i in inertia(), x in se3()) {
            // X^* I X^-1 with X = ^A X_B.
            let xm = x.to_motion_matrix();
            let expected = x.to_force_matrix() * i.matrix() * xm.try_inverse().unwrap();
            prop_assert!((i.transformed(&x).matrix() - expected).norm() < 1e-9);
            prop_assert!((i.transformed(&x).inv_transformed(&x).matrix() - i.matrix()).norm() < 1e-9);
        }

        #[test]
        fn transformed_commutes_with_apply(i in inertia(), x in se3(), m in motion(3.0)) {
            let lhs = i.transformed(&x) * x.act_motion(&m);
            let rhs = x.act_force(&(i * m));
            prop_assert!((lhs - rhs).coord_norm() < 1e-9);
        }

        #[test]
        fn parallel_axis_recovers_central_inertia(m in 0.1..5.0f64, c in vec3(0.5), i in inertia()) {
            let ic = i.inertia_about_com();
            let j = Inertia::from_mass_com_inertia(m, c, ic);
            prop_assert!((j.com() - c).norm() < 1e-12);
            prop_assert!((j.inertia_about_com() - ic).norm() < 1e-12);
        }

        #[test]
        fn sums_are_linear(a in inertia(), b in inertia(), m in motion(3.0)) {
            prop_assert!(((a + b) * m - (a * m + b * m)).coord_norm() < 1e-10);
            prop_assert!(((a + b - b) * m - a * m).coord_norm() < 1e-10);
            let mut c = a;
            c += b;
            prop_assert_eq!(c, a + b);
            prop_assert!(((a * 2.0) * m - (a * m) * 2.0).coord_norm() < 1e-10);
        }
    }
}
