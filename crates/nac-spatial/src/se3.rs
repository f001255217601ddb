//! Rigid transforms, SE(3), acting on points and on spatial vectors.

use crate::so3::{exp_so3, left_jacobian_inv_so3, left_jacobian_so3, log_so3, rot_axis_angle, rotation_from_rpy, skew};
use crate::{Force, Mat3, Mat4, Mat6, Motion, Vec3};
use std::ops::Mul;

/// An element of SE(3): the pose `(R, t)` of a frame B in a frame A.
///
/// It maps B-coordinates of a point to A-coordinates, `p_A = R p_B + t`, so
/// its homogeneous matrix is `T = [[R, t], [0, 1]]`. On spatial vectors it is
/// the Plucker transform `^A X_B` (B-coordinates to A-coordinates); see
/// [`Se3::act_motion`] and [`Se3::act_force`].
///
/// Composition follows the matrices: `(a * b)` is `T_a T_b`, the pose of
/// frame C in A when `a` is B in A and `b` is C in B.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Se3 {
    /// The rotation `R` (columns: B's axes in A-coordinates).
    pub rot: Mat3,
    /// The translation `t` (B's origin in A-coordinates).
    pub trans: Vec3,
}

impl Default for Se3 {
    fn default() -> Self {
        Self::identity()
    }
}

impl Se3 {
    /// The identity transform.
    #[inline]
    pub fn identity() -> Self {
        Self { rot: Mat3::identity(), trans: Vec3::zeros() }
    }

    /// The transform with rotation `rot` and translation `trans`. `rot` must be
    /// a rotation matrix; this is not checked.
    #[inline]
    pub const fn new(rot: Mat3, trans: Vec3) -> Self {
        Self { rot, trans }
    }

    /// A pure translation.
    #[inline]
    pub fn from_translation(trans: Vec3) -> Self {
        Self { rot: Mat3::identity(), trans }
    }

    /// A pure rotation.
    #[inline]
    pub fn from_rotation(rot: Mat3) -> Self {
        Self { rot, trans: Vec3::zeros() }
    }

    /// A pure rotation by `angle` about the **unit** vector `axis`.
    #[inline]
    pub fn from_axis_angle(axis: &Vec3, angle: f64) -> Self {
        Self::from_rotation(rot_axis_angle(axis, angle))
    }

    /// The transform of a URDF `<origin xyz=".." rpy=".."/>`: translation `xyz`
    /// and rotation `Rz(yaw) Ry(pitch) Rx(roll)`.
    pub fn from_xyz_rpy(xyz: Vec3, rpy: Vec3) -> Self {
        Self { rot: rotation_from_rpy(&rpy), trans: xyz }
    }

    /// The homogeneous 4x4 matrix `[[R, t], [0, 1]]`.
    pub fn to_homogeneous(&self) -> Mat4 {
        let mut m = Mat4::identity();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        m.fixed_view_mut::<3, 1>(0, 3).copy_from(&self.trans);
        m
    }

    /// Reads a homogeneous matrix. Returns `None` unless its top-left block is
    /// a rotation (orthonormal, determinant +1, to 1e-9) and its last row is
    /// `[0, 0, 0, 1]`.
    pub fn from_homogeneous(m: &Mat4) -> Option<Self> {
        let rot: Mat3 = m.fixed_view::<3, 3>(0, 0).into_owned();
        let trans: Vec3 = m.fixed_view::<3, 1>(0, 3).into_owned();
        let last_row_ok = m[(3, 0)] == 0.0 && m[(3, 1)] == 0.0 && m[(3, 2)] == 0.0 && m[(3, 3)] == 1.0;
        let orthonormal = (rot.transpose() * rot - Mat3::identity()).norm() < 1e-9;
        (last_row_ok && orthonormal && rot.determinant() > 0.0).then_some(Self { rot, trans })
    }

    /// The inverse transform `(R^T, -R^T t)`: the pose of A in B.
    #[inline]
    pub fn inverse(&self) -> Self {
        let rt = self.rot.transpose();
        Self { rot: rt, trans: -(rt * self.trans) }
    }

    /// A point given in B-coordinates, in A-coordinates: `R p + t`.
    #[inline]
    pub fn act_point(&self, p: &Vec3) -> Vec3 {
        self.rot * p + self.trans
    }

    /// A point given in A-coordinates, in B-coordinates: `R^T (p - t)`.
    #[inline]
    pub fn inv_act_point(&self, p: &Vec3) -> Vec3 {
        self.rot.tr_mul(&(p - self.trans))
    }

    /// A motion vector given in B-coordinates, in A-coordinates (`^A X_B m`):
    ///
    /// $$ \omega_A = R\,\omega_B, \qquad v_A = R\,v_B + t\times\omega_A $$
    #[inline]
    pub fn act_motion(&self, m: &Motion) -> Motion {
        let ang = self.rot * m.ang;
        Motion { ang, lin: self.rot * m.lin + self.trans.cross(&ang) }
    }

    /// A motion vector given in A-coordinates, in B-coordinates (`^B X_A m`):
    ///
    /// $$ \omega_B = R^T\omega_A, \qquad v_B = R^T (v_A - t\times\omega_A) $$
    #[inline]
    pub fn inv_act_motion(&self, m: &Motion) -> Motion {
        Motion { ang: self.rot.tr_mul(&m.ang), lin: self.rot.tr_mul(&(m.lin - self.trans.cross(&m.ang))) }
    }

    /// A force vector given in B-coordinates, in A-coordinates (`^A X_B^* f`):
    ///
    /// $$ f_A = R\,f_B, \qquad n_A = R\,n_B + t\times f_A $$
    #[inline]
    pub fn act_force(&self, f: &Force) -> Force {
        let lin = self.rot * f.lin;
        Force { ang: self.rot * f.ang + self.trans.cross(&lin), lin }
    }

    /// A force vector given in A-coordinates, in B-coordinates (`^B X_A^* f`):
    ///
    /// $$ f_B = R^T f_A, \qquad n_B = R^T (n_A - t\times f_A) $$
    #[inline]
    pub fn inv_act_force(&self, f: &Force) -> Force {
        Force { ang: self.rot.tr_mul(&(f.ang - self.trans.cross(&f.lin))), lin: self.rot.tr_mul(&f.lin) }
    }

    /// The 6x6 Plucker matrix `^A X_B` of [`Se3::act_motion`]:
    /// `[[R, 0], [[t] R, R]]` (RBDA eq. 2.24, with `E = R^T`, `r = -R^T t`).
    pub fn to_motion_matrix(&self) -> Mat6 {
        let mut x = Mat6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 0).copy_from(&(skew(&self.trans) * self.rot));
        x
    }

    /// The 6x6 matrix `^A X_B^* = (^B X_A)^T` of [`Se3::act_force`]:
    /// `[[R, [t] R], [0, R]]`.
    pub fn to_force_matrix(&self) -> Mat6 {
        let mut x = Mat6::zeros();
        x.fixed_view_mut::<3, 3>(0, 0).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(3, 3).copy_from(&self.rot);
        x.fixed_view_mut::<3, 3>(0, 3).copy_from(&(skew(&self.trans) * self.rot));
        x
    }

    /// The exponential of a twist `xi = [omega; v]` (in the Lie algebra
    /// se(3)): `(exp(omega), J(omega) v)` with `J` the left Jacobian of SO(3)
    /// (Murray, Li and Sastry, *A Mathematical Introduction to Robotic
    /// Manipulation*, Prop. 2.9).
    pub fn exp(xi: &Motion) -> Self {
        Self { rot: exp_so3(&xi.ang), trans: left_jacobian_so3(&xi.ang) * xi.lin }
    }

    /// The logarithm, inverse of [`Se3::exp`] for rotation angles below `pi`.
    pub fn log(&self) -> Motion {
        let ang = log_so3(&self.rot);
        Motion { ang, lin: left_jacobian_inv_so3(&ang) * self.trans }
    }
}

impl Mul for Se3 {
    type Output = Se3;
    /// `T_self T_rhs`.
    #[inline]
    fn mul(self, rhs: Se3) -> Se3 {
        Se3 { rot: self.rot * rhs.rot, trans: self.rot * rhs.trans + self.trans }
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use crate::vectors::tests::{force, motion, vec3};
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    pub(crate) fn se3() -> impl Strategy<Value = Se3> {
        (vec3(3.1), vec3(2.0)).prop_map(|(w, t)| Se3::new(exp_so3(&w), t))
    }

    #[test]
    fn from_xyz_rpy_places_a_child_frame() {
        // A child frame 1 m along x, turned 90 degrees about z: its x axis is the parent's y.
        let x = Se3::from_xyz_rpy(Vec3::new(1.0, 0.0, 0.0), Vec3::new(0.0, 0.0, std::f64::consts::FRAC_PI_2));
        assert_relative_eq!(x.act_point(&Vec3::x()), Vec3::new(1.0, 1.0, 0.0), epsilon = 1e-15);
    }

    #[test]
    fn homogeneous_round_trip_and_rejection() {
        let x = Se3::from_xyz_rpy(Vec3::new(0.1, -0.2, 0.3), Vec3::new(0.4, 0.5, 0.6));
        assert_relative_eq!(Se3::from_homogeneous(&x.to_homogeneous()).unwrap().rot, x.rot);
        let mut bad = x.to_homogeneous();
        bad[(0, 0)] *= 2.0;
        assert!(Se3::from_homogeneous(&bad).is_none());
        let mut mirror = Mat4::identity();
        mirror[(2, 2)] = -1.0;
        assert!(Se3::from_homogeneous(&mirror).is_none());
    }

    #[test]
    fn rotating_velocity_about_offset_axis() {
        // A frame B 1 m along x of A spins about its own z axis at 1 rad/s. The
        // body-fixed point at A's origin moves at w x (0 - t) = z x (-x) = -y.
        let x = Se3::from_translation(Vec3::x());
        let m = x.act_motion(&Motion::new(Vec3::z(), Vec3::zeros()));
        assert_relative_eq!(m.lin, Vec3::new(0.0, -1.0, 0.0));
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(3), ..ProptestConfig::default() })]

        #[test]
        fn composition_and_inverse(a in se3(), b in se3(), p in vec3(2.0)) {
            let ab = a * b;
            prop_assert!((ab.act_point(&p) - a.act_point(&b.act_point(&p))).norm() < 1e-12);
            prop_assert!(((a * a.inverse()).to_homogeneous() - Mat4::identity()).norm() < 1e-12);
            prop_assert!((a.inv_act_point(&a.act_point(&p)) - p).norm() < 1e-12);
            prop_assert!((ab.to_homogeneous() - a.to_homogeneous() * b.to_homogeneous()).norm() < 1e-12);
        }

        #[test]
        fn plucker_actions_match_matrices(x in se3(), m in motion(3.0), f in force(3.0)) {
            prop_assert!((x.act_motion(&m).to_vector() - x.to_motion_matrix() * m.to_vector()).norm() < 1e-12);
            prop_assert!((x.act_force(&f).to_vector() - x.to_force_matrix() * f.to_vector()).norm() < 1e-12);
            prop_assert!((x.inv_act_motion(&x.act_motion(&m)) - m).coord_norm() < 1e-12);
            prop_assert!((x.inv_act_force(&x.act_force(&f)) - f).coord_norm() < 1e-12);
            // X^* = X^-T
            let xm = x.to_motion_matrix();
            prop_assert!((x.to_force_matrix() * xm.transpose() - Mat6::identity()).norm() < 1e-12);
            prop_assert!((x.inverse().to_motion_matrix() * xm - Mat6::identity()).norm() < 1e-12);
        }

        #[test]
        fn transforms_preserve_power_and_cross_products(x in se3(), a in motion(3.0), b in motion(3.0), f in force(3.0)) {
            prop_assert!((x.act_motion(&a).dot(&x.act_force(&f)) - a.dot(&f)).abs() < 1e-10);
            let lhs = x.act_motion(&a.cross(&b));
            let rhs = x.act_motion(&a).cross(&x.act_motion(&b));
            prop_assert!((lhs - rhs).coord_norm() < 1e-10);
            let lhs = x.act_force(&a.cross_force(&f));
            let rhs = x.act_motion(&a).cross_force(&x.act_force(&f));
            prop_assert!((lhs - rhs).coord_norm() < 1e-10);
        }

        #[test]
        fn composition_of_plucker_transforms(a in se3(), b in se3(), m in motion(3.0)) {
            let direct = (a * b).act_motion(&m);
            let chained = a.act_motion(&b.act_motion(&m));
            prop_assert!((direct - chained).coord_norm() < 1e-11);
        }

        #[test]
        fn exp_log_round_trip(w in vec3(1.8), v in vec3(2.0)) {
            let xi = Motion::new(w, v);
            let x = Se3::exp(&xi);
            prop_assert!((x.log() - xi).coord_norm() < 1e-9);
        }

        #[test]
        fn exp_of_pure_translation_and_of_screw(v in vec3(2.0), t in -2.0..2.0f64) {
            let x = Se3::exp(&Motion::new(Vec3::zeros(), v));
            prop_assert!((x.trans - v).norm() < 1e-15);
            // A screw about z through the origin with pitch 0.5: translation along z only.
            let s = Se3::exp(&Motion::new(Vec3::z() * t, Vec3::z() * (0.5 * t)));
            prop_assert!((s.trans - Vec3::z() * (0.5 * t)).norm() < 1e-12);
        }
    }
}
