//! The log-Cholesky chart of the pseudo-inertia (Rucker and Wensing, "Smooth
//! parameterization of rigid-body inertia", IEEE RA-L 2022).
//!
//! Every `theta` in R^10 gives a positive-definite pseudo-inertia
//!
//! $$ P = U U^T,\quad U = e^{\alpha}\begin{bmatrix}
//!   e^{d_1} & s_{12} & s_{13} & t_1 \\ 0 & e^{d_2} & s_{23} & t_2 \\
//!   0 & 0 & e^{d_3} & t_3 \\ 0 & 0 & 0 & 1 \end{bmatrix}, $$
//!
//! and every positive-definite `P` has exactly one such `theta`, so this is a
//! global smooth chart of the physically consistent parameters, with
//! `m = e^(2 alpha)`. Here `theta = [alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3]`.

use crate::spd4::Cholesky4;
use crate::{Mat4, SpdError, Vec10, inertial_params, pseudo_inertia};

/// The upper-triangular factor `U` of `theta`.
pub fn factor(theta: &Vec10) -> Mat4 {
    let [alpha, d1, d2, d3, s12, s23, s13, t1, t2, t3] = theta.data.0[0];
    #[rustfmt::skip]
    let u = Mat4::new(
        d1.exp(), s12,      s13,      t1,
        0.0,      d2.exp(), s23,      t2,
        0.0,      0.0,      d3.exp(), t3,
        0.0,      0.0,      0.0,      1.0,
    );
    u * alpha.exp()
}

/// The pseudo-inertia `U U^T` of `theta` (always positive-definite).
pub fn to_pseudo_inertia(theta: &Vec10) -> Mat4 {
    let u = factor(theta);
    let p = u * u.transpose();
    (p + p.transpose()) * 0.5
}

/// The inertial parameters `f^-1(U U^T)` of `theta`.
pub fn to_params(theta: &Vec10) -> Vec10 {
    inertial_params(&to_pseudo_inertia(theta))
}

/// The chart coordinates of a positive-definite pseudo-inertia. The factor
/// `U` comes from the Cholesky factor of the reversed matrix: with `J` the
/// exchange matrix, `J P J = (J U J)(J U J)^T` and `J U J` is lower-triangular.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `P` is not positive-definite.
pub fn from_pseudo_inertia(p: &Mat4) -> Result<Vec10, SpdError> {
    let mut rev = Mat4::zeros();
    for i in 0..4 {
        for j in 0..4 {
            rev[(i, j)] = p[(3 - i, 3 - j)];
        }
    }
    let l = *Cholesky4::try_new(&rev, "pseudo-inertia (log-Cholesky chart)")?.l();
    let u = |i: usize, j: usize| l[(3 - i, 3 - j)];
    let ea = u(3, 3);
    Ok(Vec10::from([
        ea.ln(),
        (u(0, 0) / ea).ln(),
        (u(1, 1) / ea).ln(),
        (u(2, 2) / ea).ln(),
        u(0, 1) / ea,
        u(1, 2) / ea,
        u(0, 2) / ea,
        u(0, 3) / ea,
        u(1, 3) / ea,
        u(2, 3) / ea,
    ]))
}

/// The chart coordinates of physically consistent parameters `phi`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `phi` is not physically consistent.
pub fn from_params(phi: &Vec10) -> Result<Vec10, SpdError> {
    from_pseudo_inertia(&pseudo_inertia(phi))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::tests::{consistent_phi, vec10};
    use crate::is_consistent;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 256, rng_seed: proptest::test_runner::RngSeed::Fixed(61), ..ProptestConfig::default() })]

        #[test]
        fn every_theta_is_consistent_and_round_trips(theta in vec10(2.0)) {
            let phi = to_params(&theta);
            prop_assert!(is_consistent(&phi));
            prop_assert!((phi[0] - (2.0 * theta[0]).exp()).abs() < 1e-12 * phi[0]);
            let back = from_params(&phi).unwrap();
            prop_assert!((back - theta).norm() < 1e-8, "{back} vs {theta}");
            let u = factor(&theta);
            prop_assert!(u.lower_triangle() == Mat4::from_diagonal(&u.diagonal()));
        }

        #[test]
        fn every_consistent_phi_has_coordinates(phi in consistent_phi()) {
            let theta = from_params(&phi).unwrap();
            prop_assert!((to_params(&theta) - phi).norm() < 1e-10 * (1.0 + phi.norm()));
        }
    }

    #[test]
    fn rejects_inconsistent() {
        let err = from_params(&Vec10::zeros()).unwrap_err().to_string();
        assert!(err.contains("log-Cholesky"), "{err}");
    }
}
