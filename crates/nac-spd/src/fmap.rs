//! The linear map `f` between inertial parameters and pseudo-inertias
//! (paper eq. 11-12), its inverse, its adjoint, and change of frame.

use nac_spatial::{Mat4, Se3, Vec10};

/// `f(phi)`, the pseudo-inertia of paper eq. 11:
///
/// $$ f(\phi) = \begin{bmatrix} \Sigma & h \\ h^T & m \end{bmatrix},\qquad
///    \Sigma = \tfrac12\mathrm{tr}(I)\,\mathbf 1 - I $$
///
/// `Sigma` is the second moment of mass `integral(r r^T dm)` about the frame
/// origin.
#[inline]
pub fn pseudo_inertia(phi: &Vec10) -> Mat4 {
    let (m, hx, hy, hz) = (phi[0], phi[1], phi[2], phi[3]);
    let (ixx, iyy, izz, ixy, iyz, izx) = (phi[4], phi[5], phi[6], phi[7], phi[8], phi[9]);
    let half_tr = 0.5 * (ixx + iyy + izz);
    Mat4::new(
        half_tr - ixx,
        -ixy,
        -izx,
        hx,
        -ixy,
        half_tr - iyy,
        -iyz,
        hy,
        -izx,
        -iyz,
        half_tr - izz,
        hz,
        hx,
        hy,
        hz,
        m,
    )
}

/// `f^-1(P)`, paper eq. 12: `m = P_44`, `h = P_1:3,4`,
/// `I = tr(Sigma) 1 - Sigma`. Reads the lower triangle of `P`.
#[inline]
pub fn inertial_params(p: &Mat4) -> Vec10 {
    let tr = p[(0, 0)] + p[(1, 1)] + p[(2, 2)];
    Vec10::from([
        p[(3, 3)],
        p[(3, 0)],
        p[(3, 1)],
        p[(3, 2)],
        tr - p[(0, 0)],
        tr - p[(1, 1)],
        tr - p[(2, 2)],
        -p[(1, 0)],
        -p[(2, 1)],
        -p[(2, 0)],
    ])
}

/// The adjoint `f^*(b)`: the unique symmetric `B` with
/// `tr(f(x) B) = x^T b` for every `x` (used in eq. 27, `B_i = f^*(b_i)`).
///
/// With `B = [[B3, beta], [beta^T, b0]]`, `tr(f(x) B) = tr(Sigma B3) + 2 h.beta + m b0`,
/// so `b0 = b_m`, `beta = b_h / 2`, the off-diagonal entries of `B3` are
/// `-b_Ixy / 2` (and so on), and its diagonal is `t/2 - b_Ixx` (and so on)
/// with `t = tr(B3) = 2 (b_Ixx + b_Iyy + b_Izz)`. Mind the factors 2 on the
/// off-diagonal terms.
#[inline]
pub fn adjoint(b: &Vec10) -> Mat4 {
    let half_t = b[4] + b[5] + b[6];
    let (bxx, byy, bzz) = (half_t - b[4], half_t - b[5], half_t - b[6]);
    let (bxy, byz, bzx) = (-0.5 * b[7], -0.5 * b[8], -0.5 * b[9]);
    let (hx, hy, hz) = (0.5 * b[1], 0.5 * b[2], 0.5 * b[3]);
    Mat4::new(bxx, bxy, bzx, hx, bxy, byy, byz, hy, bzx, byz, bzz, hz, hx, hy, hz, b[0])
}

/// The inverse of the adjoint: the vector `b` with `b_k = tr(f(e_k) B)`, so
/// that `adjoint(adjoint_inv(B)) = B` for symmetric `B`. It turns a gradient
/// with respect to `P` into a gradient with respect to `phi`.
#[inline]
pub fn adjoint_inv(bm: &Mat4) -> Vec10 {
    let t = bm[(0, 0)] + bm[(1, 1)] + bm[(2, 2)];
    Vec10::from([
        bm[(3, 3)],
        2.0 * bm[(3, 0)],
        2.0 * bm[(3, 1)],
        2.0 * bm[(3, 2)],
        0.5 * t - bm[(0, 0)],
        0.5 * t - bm[(1, 1)],
        0.5 * t - bm[(2, 2)],
        -2.0 * bm[(1, 0)],
        -2.0 * bm[(2, 1)],
        -2.0 * bm[(2, 0)],
    ])
}

/// Change of frame of a pseudo-inertia: `P_A = T P_B T^T`, where `x` (with
/// homogeneous matrix `T`) is the pose of frame B in frame A. This follows
/// from eq. 10: `P` integrates `[r; 1][r; 1]^T dm`, and `[r_A; 1] = T [r_B; 1]`.
#[inline]
pub fn transform_pseudo_inertia(x: &Se3, p: &Mat4) -> Mat4 {
    let t = x.to_homogeneous();
    let out = t * p * t.transpose();
    (out + out.transpose()) * 0.5
}

/// The parameters `phi` of a body in frame A, given its parameters in frame
/// B and the pose `x` of B in A: `f^-1(T f(phi) T^T)`.
#[inline]
pub fn transform_params(x: &Se3, phi: &Vec10) -> Vec10 {
    inertial_params(&transform_pseudo_inertia(x, &pseudo_inertia(phi)))
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;
    use nac_spatial::{Inertia, Mat3, Vec3, exp_so3, skew};
    use proptest::prelude::*;

    pub(crate) fn vec10(range: f64) -> impl Strategy<Value = Vec10> {
        proptest::array::uniform10(-range..range).prop_map(Vec10::from)
    }

    pub(crate) fn vec3(range: f64) -> impl Strategy<Value = Vec3> {
        (-range..range, -range..range, -range..range).prop_map(|(x, y, z)| Vec3::new(x, y, z))
    }

    pub(crate) fn se3() -> impl Strategy<Value = Se3> {
        (vec3(3.1), vec3(1.0)).prop_map(|(w, t)| Se3::new(exp_so3(&w), t))
    }

    /// Random physically consistent parameters: a body of mass 0.05..20 kg
    /// with centre of mass within 0.3 m and positive second moments about
    /// rotated principal axes (so `f(phi)` is positive-definite).
    pub(crate) fn consistent_phi() -> impl Strategy<Value = Vec10> {
        (0.05..20.0f64, vec3(0.3), proptest::array::uniform3(0.005..0.3f64), vec3(3.1)).prop_map(|(m, c, s, w)| {
            let r = exp_so3(&w);
            let sigma_c = Mat3::from_diagonal(&Vec3::new(s[0] * s[0], s[1] * s[1], s[2] * s[2])) * m;
            let sigma_c = r * sigma_c * r.transpose();
            let ic = Mat3::identity() * sigma_c.trace() - sigma_c;
            Inertia::from_mass_com_inertia(m, c, (ic + ic.transpose()) * 0.5).to_phi()
        })
    }

    #[test]
    fn point_mass_pseudo_inertia_is_rank_one() {
        // A point mass m at c: P = m [c; 1][c; 1]^T.
        let m = 2.0;
        let c = Vec3::new(0.1, -0.2, 0.3);
        let phi = Inertia::from_mass_com_inertia(m, c, Mat3::zeros()).to_phi();
        let r = nalgebra::Vector4::new(c.x, c.y, c.z, 1.0);
        assert!((pseudo_inertia(&phi) - r * r.transpose() * m).norm() < 1e-15);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(11), ..ProptestConfig::default() })]

        #[test]
        fn f_inverse_round_trip(x in vec10(5.0)) {
            prop_assert!((inertial_params(&pseudo_inertia(&x)) - x).norm() < 1e-13);
            let p = pseudo_inertia(&x);
            prop_assert!((pseudo_inertia(&inertial_params(&p)) - p).norm() < 1e-13);
        }

        #[test]
        fn f_is_linear(x in vec10(5.0), y in vec10(5.0), a in -3.0..3.0f64) {
            let lhs = pseudo_inertia(&(x * a + y));
            prop_assert!((lhs - (pseudo_inertia(&x) * a + pseudo_inertia(&y))).norm() < 1e-12);
        }

        #[test]
        fn adjoint_defining_identity(x in vec10(5.0), b in vec10(5.0)) {
            let lhs = (pseudo_inertia(&x) * adjoint(&b)).trace();
            prop_assert!((lhs - x.dot(&b)).abs() < 1e-10);
            prop_assert!((adjoint_inv(&adjoint(&b)) - b).norm() < 1e-13);
        }

        #[test]
        fn adjoint_inv_is_gradient_conversion(x in vec10(5.0), b in vec10(5.0)) {
            // For symmetric B, tr(f(x) B) = x . adjoint_inv(B).
            let bm = adjoint(&b) + pseudo_inertia(&x);
            let lhs = (pseudo_inertia(&x) * bm).trace();
            prop_assert!((lhs - x.dot(&adjoint_inv(&bm))).abs() < 1e-9);
        }

        #[test]
        fn second_moment_relation(phi in consistent_phi()) {
            // Sigma = tr(I)/2 1 - I and I = tr(Sigma) 1 - Sigma.
            let i = Inertia::from_phi(&phi).rot;
            let p = pseudo_inertia(&phi);
            let sigma: Mat3 = p.fixed_view::<3, 3>(0, 0).into_owned();
            prop_assert!((sigma - (Mat3::identity() * (0.5 * i.trace()) - i)).norm() < 1e-12);
            prop_assert!((i - (Mat3::identity() * sigma.trace() - sigma)).norm() < 1e-12);
        }

        #[test]
        fn change_of_frame_is_the_parallel_axis_theorem(phi in consistent_phi(), x in se3()) {
            // Rotate the central inertia and move the centre of mass by hand
            // (Steiner): I_A = R I_C R^T + m [c_A]^T [c_A], c_A = R c + t.
            let body = Inertia::from_phi(&phi);
            let m = body.mass;
            let c_a = x.rot * body.com() + x.trans;
            let ic_a = x.rot * body.inertia_about_com() * x.rot.transpose();
            let steiner = ic_a + skew(&c_a).transpose() * skew(&c_a) * m;
            let by_p = Inertia::from_phi(&transform_params(&x, &phi));
            prop_assert!((by_p.mass - m).abs() < 1e-12);
            prop_assert!((by_p.h - c_a * m).norm() < 1e-10);
            prop_assert!((by_p.rot - steiner).norm() < 1e-9 * (1.0 + steiner.norm()));
            // And it agrees with the spatial-inertia congruence of nac-spatial.
            prop_assert!((by_p.matrix() - body.transformed(&x).matrix()).norm() < 1e-9 * (1.0 + steiner.norm()));
        }

        #[test]
        fn change_of_frame_composes(phi in consistent_phi(), a in se3(), b in se3()) {
            let two_steps = transform_params(&a, &transform_params(&b, &phi));
            let one_step = transform_params(&(a * b), &phi);
            prop_assert!((two_steps - one_step).norm() < 1e-9 * (1.0 + phi.norm()));
        }
    }
}
