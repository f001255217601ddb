//! Rotations: SO(3), its Lie algebra, and the URDF roll-pitch-yaw convention.

use crate::{Mat3, Vec3};

/// The skew-symmetric matrix `hat(v)` of `v`: `skew(v) w = v x w`.
///
/// $$ \hat{v} = \begin{bmatrix} 0 & -v_z & v_y \\ v_z & 0 & -v_x \\ -v_y & v_x & 0 \end{bmatrix} $$
#[inline]
pub fn skew(v: &Vec3) -> Mat3 {
    Mat3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

/// `R S R^T` for a symmetric `S`: `P = R S`, then only the six entries
/// `(0,0), (1,1), (2,2), (0,1), (1,2), (2,0)` of `P R^T` (45 multiplications
/// instead of 54), mirrored, so the result is exactly symmetric. For a
/// slightly asymmetric `S` it differs from the full product at the level of
/// the asymmetry.
#[inline]
pub(crate) fn rotate_symmetric(r: &Mat3, s: &Mat3) -> Mat3 {
    let p = r * s;
    let e = |a: usize, b: usize| p[(a, 0)] * r[(b, 0)] + p[(a, 1)] * r[(b, 1)] + p[(a, 2)] * r[(b, 2)];
    let (xx, yy, zz, xy, yz, zx) = (e(0, 0), e(1, 1), e(2, 2), e(0, 1), e(1, 2), e(2, 0));
    Mat3::new(xx, xy, zx, xy, yy, yz, zx, yz, zz)
}

/// The vector of the skew-symmetric part of `m`: `unskew(skew(v)) = v`.
///
/// For a matrix that is not skew-symmetric this returns the vector of
/// `(m - m^T) / 2`.
#[inline]
pub fn unskew(m: &Mat3) -> Vec3 {
    Vec3::new(0.5 * (m[(2, 1)] - m[(1, 2)]), 0.5 * (m[(0, 2)] - m[(2, 0)]), 0.5 * (m[(1, 0)] - m[(0, 1)]))
}

/// Rotation by `angle` radians about the x axis.
#[inline]
pub fn rot_x(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    Mat3::new(1.0, 0.0, 0.0, 0.0, c, -s, 0.0, s, c)
}

/// Rotation by `angle` radians about the y axis.
#[inline]
pub fn rot_y(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    Mat3::new(c, 0.0, s, 0.0, 1.0, 0.0, -s, 0.0, c)
}

/// Rotation by `angle` radians about the z axis.
#[inline]
pub fn rot_z(angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    Mat3::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
}

/// The rotation of a URDF `rpy` triple: fixed-axis roll about x, then pitch
/// about y, then yaw about z, i.e. `R = Rz(yaw) Ry(pitch) Rx(roll)`.
pub fn rotation_from_rpy(rpy: &Vec3) -> Mat3 {
    rot_z(rpy.z) * rot_y(rpy.y) * rot_x(rpy.x)
}

/// The URDF `rpy` triple of a rotation, inverse of [`rotation_from_rpy`].
///
/// Pitch is returned in `[-pi/2, pi/2]`; at the singularity
/// `|pitch| = pi/2` roll is set to zero and the whole rotation about the
/// vertical axis is reported as yaw.
pub fn rpy_from_rotation(r: &Mat3) -> Vec3 {
    let sp = (-r[(2, 0)]).clamp(-1.0, 1.0);
    let pitch = sp.asin();
    if sp.abs() > 1.0 - 1e-12 {
        // Gimbal lock: R = Rz(yaw) Ry(+-pi/2) Rx(roll) only fixes yaw -+ roll.
        let yaw = (-r[(0, 1)]).atan2(r[(1, 1)]);
        Vec3::new(0.0, pitch, yaw)
    } else {
        let roll = r[(2, 1)].atan2(r[(2, 2)]);
        let yaw = r[(1, 0)].atan2(r[(0, 0)]);
        Vec3::new(roll, pitch, yaw)
    }
}

/// Rotation by `angle` about the **unit** vector `axis` (Rodrigues' formula).
///
/// $$ R = \mathbf 1 + \sin\theta\,\hat{a} + (1-\cos\theta)\,\hat{a}^2 $$
#[inline]
pub fn rot_axis_angle(axis: &Vec3, angle: f64) -> Mat3 {
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    let (x, y, z) = (axis.x, axis.y, axis.z);
    Mat3::new(
        t * x * x + c,
        t * x * y - s * z,
        t * x * z + s * y,
        t * x * y + s * z,
        t * y * y + c,
        t * y * z - s * x,
        t * x * z - s * y,
        t * y * z + s * x,
        t * z * z + c,
    )
}

/// The exponential map of so(3): the rotation whose rotation vector is `w`
/// (axis `w / |w|`, angle `|w|`).
pub fn exp_so3(w: &Vec3) -> Mat3 {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    let k = skew(w);
    // Series for small angles keeps full precision near the identity.
    let (a, b) = if theta < 1e-4 {
        (1.0 - theta2 / 6.0, 0.5 - theta2 / 24.0)
    } else {
        (theta.sin() / theta, (1.0 - theta.cos()) / theta2)
    };
    Mat3::identity() + k * a + k * k * b
}

/// The logarithm of SO(3): the rotation vector `w` with `exp_so3(w) = r` and
/// `|w| <= pi`.
///
/// `r` must be a rotation matrix. Accurate near the identity and near
/// half-turns, where the antisymmetric part vanishes and the axis is read from
/// the symmetric part instead.
pub fn log_so3(r: &Mat3) -> Vec3 {
    let cos_theta = ((r.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    let axis_sin = unskew(r); // = sin(theta) * axis
    // atan2 keeps full precision at both ends, where acos alone would not.
    let theta = axis_sin.norm().atan2(cos_theta);
    if theta < 1e-4 {
        // theta / sin(theta) ~ 1 + theta^2 / 6
        axis_sin * (1.0 + theta * theta / 6.0)
    } else if theta < std::f64::consts::PI - 1e-4 {
        axis_sin * (theta / theta.sin())
    } else {
        // Near a half-turn: R + R^T = 2 cos(theta) 1 + 2 (1 - cos(theta)) a a^T.
        let s = (r + r.transpose()) * 0.5 - Mat3::identity() * cos_theta;
        let denom = 1.0 - cos_theta;
        let mut k = 0;
        for i in 1..3 {
            if s[(i, i)] > s[(k, k)] {
                k = i;
            }
        }
        // Column k of s is (1 - cos) a a_k; dividing by sqrt(s_kk (1 - cos)) gives +-a.
        let mut axis = Vec3::new(s[(0, k)], s[(1, k)], s[(2, k)]) / (s[(k, k)] * denom).sqrt();
        axis.normalize_mut();
        // Fix the sign from the (small) antisymmetric part when it is usable.
        if axis.dot(&axis_sin) < 0.0 {
            axis = -axis;
        }
        axis * theta
    }
}

/// The left Jacobian of SO(3), `J(w) = sum_k [w]^k / (k+1)!`.
///
/// It links the translation of an SE(3) exponential to its twist:
/// `exp([w, v]) = (exp(w), J(w) v)`.
pub fn left_jacobian_so3(w: &Vec3) -> Mat3 {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    let k = skew(w);
    let (a, b) = if theta < 1e-4 {
        (0.5 - theta2 / 24.0, 1.0 / 6.0 - theta2 / 120.0)
    } else {
        ((1.0 - theta.cos()) / theta2, (theta - theta.sin()) / (theta2 * theta))
    };
    Mat3::identity() + k * a + k * k * b
}

/// The inverse of [`left_jacobian_so3`], in closed form.
pub(crate) fn left_jacobian_inv_so3(w: &Vec3) -> Mat3 {
    let theta2 = w.norm_squared();
    let theta = theta2.sqrt();
    let k = skew(w);
    // J^-1 = 1 - k/2 + c k^2, c = 1/theta^2 - (1 + cos) / (2 theta sin)
    let c = if theta < 1e-4 {
        1.0 / 12.0 + theta2 / 720.0
    } else {
        1.0 / theta2 - (1.0 + theta.cos()) / (2.0 * theta * theta.sin())
    };
    Mat3::identity() - k * 0.5 + k * k * c
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn vec3(range: f64) -> impl Strategy<Value = Vec3> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    fn is_rotation(r: &Mat3) -> bool {
        (r.transpose() * r - Mat3::identity()).norm() < 1e-12 && (r.determinant() - 1.0).abs() < 1e-12
    }

    #[test]
    fn elementary_rotations_turn_axes_the_right_way() {
        let q = std::f64::consts::FRAC_PI_2;
        assert_relative_eq!(rot_z(q) * Vec3::x(), Vec3::y(), epsilon = 1e-15);
        assert_relative_eq!(rot_x(q) * Vec3::y(), Vec3::z(), epsilon = 1e-15);
        assert_relative_eq!(rot_y(q) * Vec3::z(), Vec3::x(), epsilon = 1e-15);
    }

    #[test]
    fn rpy_is_fixed_axis_roll_then_pitch_then_yaw() {
        // roll 90 deg takes y to z; then yaw 90 deg takes z to z, x to y.
        let r = rotation_from_rpy(&Vec3::new(std::f64::consts::FRAC_PI_2, 0.0, std::f64::consts::FRAC_PI_2));
        assert_relative_eq!(r * Vec3::y(), Vec3::z(), epsilon = 1e-15);
        assert_relative_eq!(r * Vec3::x(), Vec3::y(), epsilon = 1e-15);
    }

    #[test]
    fn rpy_round_trip_at_gimbal_lock() {
        let r = rotation_from_rpy(&Vec3::new(0.3, std::f64::consts::FRAC_PI_2, -0.4));
        let back = rotation_from_rpy(&rpy_from_rotation(&r));
        assert_relative_eq!(r, back, epsilon = 1e-9);
    }

    #[test]
    fn log_at_half_turn() {
        for axis in [Vec3::x(), Vec3::new(1.0, 2.0, -3.0).normalize(), Vec3::new(-0.2, 0.1, 0.97).normalize()] {
            let w = axis * std::f64::consts::PI;
            let r = exp_so3(&w);
            let back = exp_so3(&log_so3(&r));
            assert_relative_eq!(r, back, epsilon = 1e-9);
            assert_relative_eq!(log_so3(&r).norm(), std::f64::consts::PI, epsilon = 1e-9);
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(0x5e3), ..ProptestConfig::default() })]

        #[test]
        fn rotate_symmetric_is_congruence(w in vec3(3.1), a in vec3(2.0), b in vec3(2.0)) {
            let r = exp_so3(&w);
            let s = a * a.transpose() + b * b.transpose() + Mat3::from_diagonal(&a);
            let fast = rotate_symmetric(&r, &s);
            prop_assert!((fast - r * s * r.transpose()).norm() < 1e-12 * (1.0 + s.norm()));
            prop_assert_eq!(fast, fast.transpose());
        }

        #[test]
        fn skew_is_cross_product(a in vec3(10.0), b in vec3(10.0)) {
            prop_assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-12);
            prop_assert!((unskew(&skew(&a)) - a).norm() < 1e-15);
        }

        #[test]
        fn rpy_round_trip(rpy in (-3.1..3.1f64, -1.5..1.5f64, -3.1..3.1f64)) {
            let rpy = Vec3::new(rpy.0, rpy.1, rpy.2);
            let r = rotation_from_rpy(&rpy);
            prop_assert!(is_rotation(&r));
            prop_assert!((rpy_from_rotation(&r) - rpy).norm() < 1e-9);
        }

        #[test]
        fn exp_matches_rodrigues_and_log_inverts_it(w in vec3(1.8)) {
            let r = exp_so3(&w);
            prop_assert!(is_rotation(&r));
            let theta = w.norm();
            if theta > 1e-9 {
                prop_assert!((r - rot_axis_angle(&(w / theta), theta)).norm() < 1e-12);
            }
            prop_assert!((log_so3(&r) - w).norm() < 1e-9);
        }

        #[test]
        fn left_jacobian_inverse(w in vec3(3.0)) {
            let j = left_jacobian_so3(&w);
            prop_assert!((j * left_jacobian_inv_so3(&w) - Mat3::identity()).norm() < 1e-10);
        }

        #[test]
        fn small_angle_series_agree_with_closed_forms(w in vec3(1.0), s in 1e-6..1e-4f64) {
            // Just below and just above the series threshold must agree.
            let dir = if w.norm() > 1e-3 { w.normalize() } else { Vec3::x() };
            let a = dir * (1e-4 * (1.0 - s));
            let b = dir * (1e-4 * (1.0 + s));
            prop_assert!((exp_so3(&a) - exp_so3(&b)).norm() < 1e-7);
            prop_assert!((left_jacobian_so3(&a) - left_jacobian_so3(&b)).norm() < 1e-7);
            prop_assert!((left_jacobian_inv_so3(&a) - left_jacobian_inv_so3(&b)).norm() < 1e-7);
        }
    }
}
