//! The affine-invariant Riemannian geometry of P(4) (paper sec. III-B/C) and
//! its pullback to the 10 inertial parameters.

use crate::spd4::{Cholesky4, symmetric_eigen4};
use crate::{Mat4, Mat10, SpdError, Vec10, adjoint, inertial_params, pseudo_inertia};
use nalgebra::Vector4;

/// `L * V diag(s) V^T L^T` for the eigen-decomposition `V diag(l) V^T` of a
/// symmetric `w`, with `s = g(l)`. Used for the matrix functions below.
fn congruent_function(l: &Mat4, w: &Mat4, g: impl Fn(f64) -> f64) -> Mat4 {
    let (vals, vecs) = symmetric_eigen4(w);
    let lv = l * vecs;
    let s = Vector4::from(vals.map(g));
    let mut out = Mat4::zeros();
    for k in 0..4 {
        let c = lv.column(k);
        out += c * c.transpose() * s[k];
    }
    (out + out.transpose()) * 0.5
}

/// The affine-invariant metric at `P`, `g_P(X, Y) = tr(P^-1 X P^-1 Y)`.
///
/// This is twice the paper's eq. 13; see the crate docs for why. It is
/// invariant under `P, X, Y -> G P G^T, G X G^T, G Y G^T`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` is not positive-definite.
pub fn metric_inner(p: &Mat4, x: &Mat4, y: &Mat4) -> Result<f64, SpdError> {
    let c = Cholesky4::try_new(p, "P (base point of the metric)")?;
    let wx = c.whiten(x);
    let wy = c.whiten(y);
    Ok(wx.component_mul(&wy).sum())
}

/// The geodesic distance of the affine-invariant metric (paper eq. 14):
/// `d(P1, P2) = (sum_i log^2 lambda_i)^(1/2)` with `lambda_i` the eigenvalues
/// of `P1^-1 P2`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if either matrix is not positive-definite.
pub fn geodesic_distance(p1: &Mat4, p2: &Mat4) -> Result<f64, SpdError> {
    let c1 = Cholesky4::try_new(p1, "P1 (first argument of the distance)")?;
    Cholesky4::try_new(p2, "P2 (second argument of the distance)")?;
    let (vals, _) = symmetric_eigen4(&c1.whiten(p2));
    Ok(vals.iter().map(|l| l.ln().powi(2)).sum::<f64>().sqrt())
}

/// The geodesic distance between parameter vectors, `d(f(phi1), f(phi2))`
/// (paper eq. 14): invariant to the body frame and to the units.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if either is physically inconsistent.
pub fn geodesic_distance_params(phi1: &Vec10, phi2: &Vec10) -> Result<f64, SpdError> {
    geodesic_distance(&pseudo_inertia(phi1), &pseudo_inertia(phi2))
}

/// The Riemannian exponential map at `P`:
/// `Exp_P(X) = P^(1/2) expm(P^(-1/2) X P^(-1/2)) P^(1/2)`, the point reached
/// at time 1 along the geodesic leaving `P` with velocity `X`. Computed with
/// the Cholesky factor in place of the symmetric square root (the two give
/// the same matrix); positive-definite by construction.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` is not positive-definite.
pub fn exp_map(p: &Mat4, x: &Mat4) -> Result<Mat4, SpdError> {
    let c = Cholesky4::try_new(p, "P (base point of the exponential map)")?;
    Ok(congruent_function(c.l(), &c.whiten(x), f64::exp))
}

/// The Riemannian logarithm at `P`, inverse of [`exp_map`]:
/// `Log_P(Q) = P^(1/2) logm(P^(-1/2) Q P^(-1/2)) P^(1/2)`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` or `Q` is not positive-definite.
pub fn log_map(p: &Mat4, q: &Mat4) -> Result<Mat4, SpdError> {
    let c = Cholesky4::try_new(p, "P (base point of the logarithm)")?;
    Cholesky4::try_new(q, "Q (argument of the logarithm)")?;
    Ok(congruent_function(c.l(), &c.whiten(q), f64::ln))
}

/// The point at parameter `t` on the geodesic from `P` (`t = 0`) to `Q`
/// (`t = 1`): `P^(1/2) (P^(-1/2) Q P^(-1/2))^t P^(1/2)`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` or `Q` is not positive-definite.
pub fn geodesic_point(p: &Mat4, q: &Mat4, t: f64) -> Result<Mat4, SpdError> {
    let c = Cholesky4::try_new(p, "P (start of the geodesic)")?;
    Cholesky4::try_new(q, "Q (end of the geodesic)")?;
    Ok(congruent_function(c.l(), &c.whiten(q), |l| l.powf(t)))
}

/// The pullback of the metric through `f`, as a 10x10 matrix:
/// `G(phi)_kl = g_P(f(e_k), f(e_l)) = tr(P^-1 f(e_k) P^-1 f(e_l))`.
///
/// The natural adaptation law in vector form (paper eq. 28) is
/// `dphi/dt = -(1/gamma) G(phi)^-1 b`; [`natural_gradient_params`] computes
/// `G(phi)^-1 b` without forming `G` or any inverse.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `phi` is physically inconsistent.
pub fn pullback_metric(phi: &Vec10) -> Result<Mat10, SpdError> {
    let c = Cholesky4::try_new(&pseudo_inertia(phi), "pseudo-inertia f(phi)")?;
    let basis: [Mat4; 10] = std::array::from_fn(|k| {
        let mut e = Vec10::zeros();
        e[k] = 1.0;
        c.whiten(&pseudo_inertia(&e))
    });
    let mut g = Mat10::zeros();
    for k in 0..10 {
        for l in k..10 {
            let v = basis[k].component_mul(&basis[l]).sum();
            g[(k, l)] = v;
            g[(l, k)] = v;
        }
    }
    Ok(g)
}

/// The natural gradient on P(4): `P B P` (paper eq. 17 and 27, with
/// `B = f^*(b)`).
#[inline]
pub fn natural_gradient(p: &Mat4, b: &Mat4) -> Mat4 {
    let out = p * b * p;
    (out + out.transpose()) * 0.5
}

/// The natural gradient in parameter coordinates, `f^-1(P f^*(b) P)`, with
/// `P = f(phi)`. It equals `G(phi)^-1 b` ([`pullback_metric`]) but needs no
/// inverse: two 4x4 products. Defined for any `phi`, consistent or not.
#[inline]
pub fn natural_gradient_params(phi: &Vec10, b: &Vec10) -> Vec10 {
    inertial_params(&natural_gradient(&pseudo_inertia(phi), &adjoint(b)))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::tests::{consistent_phi, se3, vec10};
    use crate::spd4::tests::{gl4, spd4, sym4};
    use crate::transform_params;
    use proptest::prelude::*;

    fn congruence(g: &Mat4, p: &Mat4) -> Mat4 {
        let out = g * p * g.transpose();
        (out + out.transpose()) * 0.5
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(31), ..ProptestConfig::default() })]

        #[test]
        fn natural_gradient_is_inverse_metric_times_b(phi in consistent_phi(), b in vec10(1.0)) {
            let g = pullback_metric(&phi).unwrap();
            let direct = natural_gradient_params(&phi, &b);
            // G is very ill-conditioned for realistic bodies; compare G * direct with b.
            let resid = g * direct - b;
            prop_assert!(resid.norm() < 1e-7 * (1.0 + b.norm()), "residual {}", resid.norm());
            prop_assert!((g - g.transpose()).norm() == 0.0);
            prop_assert!(g.cholesky().is_some());
        }

        #[test]
        fn pullback_metric_is_the_metric_through_f(phi in consistent_phi(), x in vec10(1.0), y in vec10(1.0)) {
            let p = pseudo_inertia(&phi);
            let lhs = x.dot(&(pullback_metric(&phi).unwrap() * y));
            let rhs = metric_inner(&p, &pseudo_inertia(&x), &pseudo_inertia(&y)).unwrap();
            prop_assert!((lhs - rhs).abs() < 1e-8 * (1.0 + rhs.abs()));
        }

        #[test]
        fn metric_and_distance_are_affine_invariant(p in spd4(), q in spd4(), x in sym4(), g in gl4()) {
            let gi = metric_inner(&p, &x, &x).unwrap();
            let gg = metric_inner(&congruence(&g, &p), &congruence(&g, &x), &congruence(&g, &x)).unwrap();
            prop_assert!((gi - gg).abs() < 1e-6 * (1.0 + gi));
            let d = geodesic_distance(&p, &q).unwrap();
            let dg = geodesic_distance(&congruence(&g, &p), &congruence(&g, &q)).unwrap();
            prop_assert!((d - dg).abs() < 1e-7 * (1.0 + d));
        }

        #[test]
        fn distance_is_symmetric_and_a_metric(p in spd4(), q in spd4(), r in spd4()) {
            let pq = geodesic_distance(&p, &q).unwrap();
            let qp = geodesic_distance(&q, &p).unwrap();
            prop_assert!((pq - qp).abs() < 1e-8 * (1.0 + pq));
            prop_assert!(geodesic_distance(&p, &p).unwrap() < 1e-7);
            let pr = geodesic_distance(&p, &r).unwrap();
            let rq = geodesic_distance(&r, &q).unwrap();
            prop_assert!(pq <= pr + rq + 1e-9);
        }

        #[test]
        fn distance_is_frame_and_unit_invariant(a in consistent_phi(), b in consistent_phi(), x in se3(), s in 0.1..10.0f64) {
            let d = geodesic_distance_params(&a, &b).unwrap();
            // Change of body frame.
            let dx = geodesic_distance_params(&transform_params(&x, &a), &transform_params(&x, &b)).unwrap();
            prop_assert!((d - dx).abs() < 1e-6 * (1.0 + d));
            // Change of length unit: P -> diag(s, s, s, 1) P diag(s, s, s, 1).
            let g = Mat4::from_diagonal(&Vector4::new(s, s, s, 1.0));
            let du = geodesic_distance(&congruence(&g, &pseudo_inertia(&a)), &congruence(&g, &pseudo_inertia(&b))).unwrap();
            prop_assert!((d - du).abs() < 1e-6 * (1.0 + d));
        }

        #[test]
        fn geodesic_has_constant_speed_and_exp_log_invert(p in spd4(), q in spd4(), t in 0.05..0.95f64) {
            let d = geodesic_distance(&p, &q).unwrap();
            let mid = geodesic_point(&p, &q, t).unwrap();
            prop_assert!((geodesic_distance(&p, &mid).unwrap() - t * d).abs() < 1e-6 * (1.0 + d));
            prop_assert!((geodesic_distance(&mid, &q).unwrap() - (1.0 - t) * d).abs() < 1e-6 * (1.0 + d));
            let back = exp_map(&p, &log_map(&p, &q).unwrap()).unwrap();
            prop_assert!((back - q).norm() < 1e-7 * q.norm());
            // The length of the initial velocity is the distance.
            let v = log_map(&p, &q).unwrap();
            prop_assert!((metric_inner(&p, &v, &v).unwrap().sqrt() - d).abs() < 1e-6 * (1.0 + d));
        }
    }

    #[test]
    fn errors_name_the_argument() {
        let bad = -Mat4::identity();
        let e = geodesic_distance(&Mat4::identity(), &bad).unwrap_err().to_string();
        assert!(e.contains("P2"), "{e}");
        let e = pullback_metric(&Vec10::zeros()).unwrap_err().to_string();
        assert!(e.contains("pseudo-inertia"), "{e}");
    }
}
