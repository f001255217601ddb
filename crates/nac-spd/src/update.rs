//! Discrete-time steps of the natural adaptation law (paper eq. 27),
//!
//! $$ \dot P = -\tfrac{1}{\gamma}\,P B P, \qquad B = f^*(b), $$
//!
//! over one control period `dt` with `B` held constant, written with
//! `h = dt / gamma`. Three steps are offered side by side:
//!
//! | step | formula | stays positive-definite? |
//! |---|---|---|
//! | [`euler_step`] (the paper's) | `P - h P B P` | no: leaves the cone once `h lambda_max(P^1/2 B P^1/2) >= 1` |
//! | [`exact_inverse_step`] | `(P^-1 + h B)^-1` | only while `P^-1 + h B` is positive-definite; otherwise an error |
//! | [`retraction_step`] | `P^1/2 expm(-h P^1/2 B P^1/2) P^1/2` | always (for finite `h B`) |
//!
//! Eq. 27 is linear in `P^-1`: `d(P^-1)/dt = B / gamma`, so with `B` held
//! over the period the exact solution is `P^-1 + h B`; when that matrix
//! loses definiteness the continuous law itself blows up within the period.
//! The retraction is the Riemannian exponential map of the affine-invariant
//! metric applied to the natural-gradient velocity `-h P B P`: a geodesic
//! step. All three agree to first order in `h`.

use crate::spd4::{Cholesky4, expm4};
use crate::{Mat4, SpdError};

/// Which discrete step of the natural law to take.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum NaturalStep {
    /// Explicit Euler, `P - h P B P` (the paper's choice, sec. V).
    Euler,
    /// The exact zero-order-hold step in `P^-1`, `(P^-1 + h B)^-1`.
    ExactInverse,
    /// The exponential retraction (geodesic step).
    Retraction,
}

impl NaturalStep {
    /// All variants, in a fixed order.
    pub const ALL: [NaturalStep; 3] = [NaturalStep::Euler, NaturalStep::ExactInverse, NaturalStep::Retraction];

    /// A short lowercase name (`euler`, `exact-inverse`, `retraction`).
    pub fn name(self) -> &'static str {
        match self {
            NaturalStep::Euler => "euler",
            NaturalStep::ExactInverse => "exact-inverse",
            NaturalStep::Retraction => "retraction",
        }
    }

    /// Takes this step from `p` with `B = b` and `h = dt / gamma`.
    ///
    /// # Errors
    /// See [`exact_inverse_step`] and [`retraction_step`]; the Euler step
    /// never fails (and may leave the cone).
    #[inline]
    pub fn apply(self, p: &Mat4, b: &Mat4, h: f64) -> Result<Mat4, SpdError> {
        match self {
            NaturalStep::Euler => Ok(euler_step(p, b, h)),
            NaturalStep::ExactInverse => exact_inverse_step(p, b, h),
            NaturalStep::Retraction => retraction_step(p, b, h),
        }
    }
}

/// `(m + m^T) / 2`.
#[inline]
pub fn symmetrize(m: &Mat4) -> Mat4 {
    (m + m.transpose()) * 0.5
}

/// The explicit Euler step `P - h P B P` (paper sec. V). It can leave the
/// positive-definite cone: with `P = L L^T` it equals `L (1 - h S) L^T`,
/// `S = L^T B L`, which is indefinite once `h lambda_max(S) > 1`.
#[inline]
pub fn euler_step(p: &Mat4, b: &Mat4, h: f64) -> Mat4 {
    symmetrize(&(p - p * b * p * h))
}

/// The exact step for `B` held constant: `(P^-1 + h B)^-1`, computed as
/// `L (1 + h L^T B L)^-1 L^T` without inverting `P`. The result is
/// positive-definite whenever it exists.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` is not positive-definite, or if
/// `P^-1 + h B` is not (the continuous law would blow up within the step).
pub fn exact_inverse_step(p: &Mat4, b: &Mat4, h: f64) -> Result<Mat4, SpdError> {
    let c = Cholesky4::try_new(p, "P before the step")?;
    let l = c.l();
    let m = Mat4::identity() + l.transpose() * b * l * h;
    let k = Cholesky4::try_new(&symmetrize(&m), "1 + h L^T B L (that is, P^-1 + h B)")?;
    // L M^-1 L^T = Z Z^T with Z = L K^-T.
    let z = l * k.l_solve(&Mat4::identity()).transpose();
    Ok(symmetrize(&(z * z.transpose())))
}

/// The exponential retraction `P^1/2 expm(-h P^1/2 B P^1/2) P^1/2`, computed
/// as `W W^T` with `W = L expm(-h L^T B L / 2)` and `P = L L^T` (the Cholesky
/// factor gives the same matrix as the symmetric square root). As a product
/// `W W^T` with `W` invertible, the result is positive-definite by
/// construction; in floating point its smallest eigenvalue underflows only
/// when `h lambda_max(L^T B L)` exceeds about 700. The exponential is the
/// scaling-and-squaring Pade approximant [`crate::expm4`].
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` is not positive-definite.
pub fn retraction_step(p: &Mat4, b: &Mat4, h: f64) -> Result<Mat4, SpdError> {
    let c = Cholesky4::try_new(p, "P before the step")?;
    let l = c.l();
    let s = symmetrize(&(l.transpose() * b * l));
    let w = l * expm4(&(s * (-0.5 * h)));
    Ok(symmetrize(&(w * w.transpose())))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spd4::tests::{spd4, sym4};
    use crate::{Consistency, exp_map, natural_gradient};
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(51), ..ProptestConfig::default() })]

        #[test]
        fn exact_step_solves_the_law_in_p_inverse(p in spd4(), b in sym4(), h in 1e-4..1e-2f64) {
            if let Ok(next) = exact_inverse_step(&p, &b, h) {
                let lhs = Cholesky4::new(&next).unwrap().inverse();
                let rhs = Cholesky4::new(&p).unwrap().inverse() + b * h;
                prop_assert!((lhs - rhs).norm() < 1e-7 * rhs.norm());
            }
        }

        #[test]
        fn retraction_is_the_exponential_map_of_the_natural_gradient(p in spd4(), b in sym4(), h in 1e-3..1.0f64) {
            let r = retraction_step(&p, &b, h).unwrap();
            let e = exp_map(&p, &(natural_gradient(&p, &b) * -h)).unwrap();
            prop_assert!((r - e).norm() < 1e-9 * e.norm());
        }

        #[test]
        fn all_steps_agree_to_first_order(p in spd4(), b in sym4()) {
            // Scale B to P so that h = 1e-3 is a small step.
            let c = Cholesky4::new(&p).unwrap();
            let s = (c.l().transpose() * b * c.l()).norm();
            let b = b / s;
            let mut gaps = Vec::new();
            for h in [1e-2, 5e-3] {
                let e = euler_step(&p, &b, h);
                let x = exact_inverse_step(&p, &b, h).unwrap();
                let r = retraction_step(&p, &b, h).unwrap();
                gaps.push(((x - e).norm() / p.norm(), (r - e).norm() / p.norm(), (r - x).norm() / p.norm()));
            }
            // Second-order differences: halving h divides each gap by about 4.
            for (a, b2) in [(gaps[0].0, gaps[1].0), (gaps[0].1, gaps[1].1), (gaps[0].2, gaps[1].2)] {
                prop_assert!(a < 2e-4, "gap {a}");
                prop_assert!(b2 < 0.3 * a + 1e-12, "{gaps:?}");
            }
        }

        #[test]
        fn retraction_never_leaves_the_cone(p in spd4(), b in spd4(), big in 1.0..20.0f64, sign in prop::bool::ANY) {
            // Huge steps: h lambda_max(L^T B L) = big.
            let c = Cholesky4::new(&p).unwrap();
            let s = c.l().transpose() * b * c.l();
            let lmax = crate::symmetric_eigen4(&s).0[3];
            let h = big / lmax * if sign { 1.0 } else { -1.0 };
            let r = retraction_step(&p, &b, h).unwrap();
            prop_assert!(Cholesky4::new(&r).is_some(), "{:?}", Consistency::of_matrix(&r));
            if sign {
                // The Euler step with the same gain has left the cone.
                let e = euler_step(&p, &b, h * 1.05);
                prop_assert!(!Consistency::of_matrix(&e).is_consistent());
            }
        }
    }

    #[test]
    fn exact_step_reports_blow_up() {
        // B = -2 P^-1 with h = 1: P^-1 + h B = -P^-1.
        let p = Mat4::from_diagonal(&nalgebra::Vector4::new(1.0, 2.0, 3.0, 4.0));
        let b = -Cholesky4::new(&p).unwrap().inverse() * 2.0;
        let err = exact_inverse_step(&p, &b, 1.0).unwrap_err();
        assert!(err.to_string().contains("P^-1 + h B"), "{err}");
        assert!(NaturalStep::Retraction.apply(&p, &b, 1.0).is_ok());
        let e = NaturalStep::Euler.apply(&p, &b, 1.0).unwrap();
        // Euler: P - P B P = P + 2 P = 3 P, here still definite (B < 0 pushes outwards).
        assert!((e - p * 3.0).norm() < 1e-12);
    }

    #[test]
    fn step_names_are_distinct() {
        let names: std::collections::HashSet<_> = NaturalStep::ALL.iter().map(|s| s.name()).collect();
        assert_eq!(names.len(), 3);
    }
}
