//! Physical consistency of inertial parameters (paper sec. III-A).
//!
//! `phi` is physically consistent, i.e. some non-negative mass density has
//! these moments, exactly when `f(phi)` is positive-definite (Wensing, Kim
//! and Slotine 2017). The classical equivalent: the mass is positive and the
//! principal moments of the inertia about the centre of mass satisfy the
//! strict triangle inequalities.

use crate::spd4::{Cholesky4, symmetric_eigen4};
use crate::{Mat4, Vec10, pseudo_inertia};
use nac_spatial::Inertia;

/// The extreme eigenvalues of a pseudo-inertia: a quantitative consistency
/// margin, not only a yes/no.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Consistency {
    /// Smallest eigenvalue of `P` (NaN if `P` holds a non-finite value).
    pub min_eigenvalue: f64,
    /// Largest eigenvalue of `P` (NaN if `P` holds a non-finite value).
    pub max_eigenvalue: f64,
}

impl Consistency {
    /// The eigenvalue margin of a symmetric 4x4 matrix.
    pub fn of_matrix(p: &Mat4) -> Self {
        if !p.iter().all(|x| x.is_finite()) {
            return Self { min_eigenvalue: f64::NAN, max_eigenvalue: f64::NAN };
        }
        let (vals, _) = symmetric_eigen4(p);
        Self { min_eigenvalue: vals[0], max_eigenvalue: vals[3] }
    }

    /// The smallest eigenvalue relative to the largest magnitude,
    /// `lambda_min / max |lambda|`, in `[-1, 1]`: positive exactly when
    /// consistent. A zero matrix gives 0 and a non-finite one gives
    /// negative infinity, so the value is never NaN.
    pub fn relative(&self) -> f64 {
        if self.min_eigenvalue.is_nan() || self.max_eigenvalue.is_nan() {
            return f64::NEG_INFINITY;
        }
        let scale = self.min_eigenvalue.abs().max(self.max_eigenvalue.abs());
        if scale == 0.0 { 0.0 } else { self.min_eigenvalue / scale }
    }

    /// Whether the matrix is positive-definite by its eigenvalues.
    pub fn is_consistent(&self) -> bool {
        self.min_eigenvalue > 0.0
    }
}

/// The consistency margin of `phi`: eigenvalues of `f(phi)`.
pub fn consistency(phi: &Vec10) -> Consistency {
    Consistency::of_matrix(&pseudo_inertia(phi))
}

/// Whether `f(phi)` is positive-definite, by an attempted Cholesky
/// factorisation (cheaper than [`consistency`]; agrees with it except
/// within rounding of the boundary).
#[inline]
pub fn is_consistent(phi: &Vec10) -> bool {
    Cholesky4::new(&pseudo_inertia(phi)).is_some()
}

/// The classical form of the consistency conditions: mass and the principal
/// moments of inertia about the centre of mass.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TriangleInequalities {
    /// The mass `m`.
    pub mass: f64,
    /// Principal moments `J1 <= J2 <= J3` of the inertia about the centre of
    /// mass, or `None` if the mass is not positive (no centre of mass).
    pub principal_moments: Option<[f64; 3]>,
}

impl TriangleInequalities {
    /// The binding inequality's slack, `J1 + J2 - J3`, relative to
    /// `J1 + J2 + J3` (`None` without a centre of mass). With sorted moments
    /// the other two inequalities, and `J1 > 0`, follow from this one.
    pub fn relative_margin(&self) -> Option<f64> {
        self.principal_moments.map(|[a, b, c]| {
            let s = (a + b + c).abs();
            if s == 0.0 { 0.0 } else { (a + b - c) / s }
        })
    }

    /// `m > 0` and `J1 + J2 > J3` (strict): equivalent to `f(phi)` positive-definite.
    pub fn is_satisfied(&self) -> bool {
        self.mass > 0.0 && self.principal_moments.is_some_and(|[a, b, c]| a + b > c)
    }
}

/// Checks the classical conditions: `m > 0` and the strict triangle
/// inequalities on the principal central moments (Traversaro et al. 2016).
/// The eigenvalues of the central second moment are `(J_i + J_j - J_k)/2`, so
/// this is equivalent to [`consistency`] (proved on samples in the tests).
pub fn triangle_inequalities(phi: &Vec10) -> TriangleInequalities {
    let body = Inertia::from_phi(phi);
    let mass = body.mass;
    if mass.is_nan() || mass <= 0.0 || !phi.iter().all(|x| x.is_finite()) {
        return TriangleInequalities { mass, principal_moments: None };
    }
    let ic = body.inertia_about_com();
    let mut e = nalgebra::SymmetricEigen::new(ic).eigenvalues;
    e.as_mut_slice().sort_by(f64::total_cmp);
    TriangleInequalities { mass, principal_moments: Some([e[0], e[1], e[2]]) }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fmap::tests::{consistent_phi, vec3};
    use nac_spatial::{Mat3, Vec3, exp_so3};
    use proptest::prelude::*;

    /// Parameters on both sides of the boundary: mass of either sign and
    /// central moments that may or may not satisfy the triangle inequality.
    fn any_phi() -> impl Strategy<Value = Vec10> {
        (-0.5..3.0f64, vec3(0.3), proptest::array::uniform3(-0.2..1.0f64), vec3(3.1)).prop_map(|(m, c, j, w)| {
            let r = exp_so3(&w);
            let ic = r * Mat3::from_diagonal(&Vec3::new(j[0], j[1], j[2])) * r.transpose();
            Inertia::from_mass_com_inertia(m, c, (ic + ic.transpose()) * 0.5).to_phi()
        })
    }

    #[test]
    fn examples() {
        // Thin rod along x: J = (0, J, J) is on the boundary (J1 + J2 = J3).
        let rod = Inertia::from_mass_com_inertia(1.0, Vec3::zeros(), Mat3::from_diagonal(&Vec3::new(0.0, 0.1, 0.1)));
        let t = triangle_inequalities(&rod.to_phi());
        assert!(!t.is_satisfied());
        assert!(t.relative_margin().unwrap().abs() < 1e-15);
        assert!(consistency(&rod.to_phi()).relative().abs() < 1e-12);
        // Violated: J3 > J1 + J2.
        let bad = Inertia::from_mass_com_inertia(1.0, Vec3::zeros(), Mat3::from_diagonal(&Vec3::new(0.1, 0.1, 0.3)));
        assert!(!triangle_inequalities(&bad.to_phi()).is_satisfied());
        assert!(consistency(&bad.to_phi()).relative() < 0.0);
        assert!(!is_consistent(&bad.to_phi()));
        // Negative mass.
        let neg = Vec10::from([-1.0, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0]);
        assert!(triangle_inequalities(&neg).principal_moments.is_none());
        assert!(!consistency(&neg).is_consistent());
        // Non-finite input never yields NaN.
        let nan = Vec10::from([f64::NAN, 0.0, 0.0, 0.0, 0.1, 0.1, 0.1, 0.0, 0.0, 0.0]);
        assert_eq!(consistency(&nan).relative(), f64::NEG_INFINITY);
        assert!(!is_consistent(&nan));
        assert_eq!(Consistency::of_matrix(&Mat4::zeros()).relative(), 0.0);
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 2000, rng_seed: proptest::test_runner::RngSeed::Fixed(12), ..ProptestConfig::default() })]

        #[test]
        fn positive_definite_iff_triangle_inequalities(phi in any_phi()) {
            let c = consistency(&phi);
            // Skip samples within rounding of the boundary, where the two
            // tests may legitimately disagree.
            prop_assume!(c.relative().abs() > 1e-9);
            let t = triangle_inequalities(&phi);
            prop_assume!(t.relative_margin().is_none_or(|r| r.abs() > 1e-9));
            prop_assert_eq!(c.is_consistent(), t.is_satisfied());
            prop_assert_eq!(c.is_consistent(), is_consistent(&phi));
        }

        #[test]
        fn generated_bodies_are_consistent(phi in consistent_phi()) {
            prop_assert!(consistency(&phi).is_consistent());
            prop_assert!(triangle_inequalities(&phi).is_satisfied());
            let r = consistency(&phi).relative();
            prop_assert!(r > 0.0 && r <= 1.0);
        }
    }
}
