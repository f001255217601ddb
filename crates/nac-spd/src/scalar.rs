//! The same geometry on positive scalars: a joint-level parameter
//! (armature `Ia`, viscous friction `Fv`, Coulomb friction `Fc`) is a 1x1
//! positive-definite matrix, so the construction of the paper applies
//! unchanged with `P = theta > 0` and `B = b`:
//!
//! | object | 4x4 (links) | 1x1 (joint parameters) |
//! |---|---|---|
//! | log-det Bregman divergence (eq. 18-19) | `log(|Q|/|P|) + tr(Q^-1 P) - 4` | `D(x || y) = x/y - log(x/y) - 1` |
//! | affine-invariant metric (eq. 13, without 1/2) | `tr(P^-1 X P^-1 Y)` | `dx dy / theta^2` |
//! | geodesic distance (eq. 14) | `(sum log^2 lambda_i)^1/2` | `|log(y/x)|` |
//! | natural gradient (eq. 17) | `P B P` | `theta^2 b` |
//! | natural law (eq. 27) | `dP/dt = -(1/gamma) P B P` | `d theta/dt = -(1/gamma) theta^2 b` |
//!
//! With `V_p = gamma D(theta || theta_hat)` (true value first, as in eq. 25)
//! the law gives `dV_p/dt = (theta_hat - theta) b`, the term that cancels
//! the joint parameter's share of `Phi_tilde^T b` in the Lyapunov
//! derivative, exactly as for the links.
//!
//! Discrete steps over a control period with `b` held and `h = dt / gamma`,
//! the scalar forms of [`crate::update`]:
//!
//! | step | formula | stays positive? |
//! |---|---|---|
//! | [`euler_step`] | `theta - h theta^2 b` | only while `h theta b < 1` |
//! | [`exact_inverse_step`] | `1 / (1/theta + h b)` | whenever it exists; when `1/theta + h b <= 0` the continuous law reaches infinity within the period, and the step is an error |
//! | [`retraction_step`] | `theta exp(-h theta b)` | always (an error only if the exponential under- or overflows, `|h theta b| > 709`) |

use crate::SpdError;

fn not_positive(what: &'static str, x: f64) -> SpdError {
    if x.is_finite() {
        SpdError::NotPositiveDefinite { what, min_eigenvalue: x, relative: if x == 0.0 { 0.0 } else { x.signum() } }
    } else {
        SpdError::NonFinite { what }
    }
}

fn check_positive(what: &'static str, x: f64) -> Result<f64, SpdError> {
    if x.is_finite() && x > 0.0 { Ok(x) } else { Err(not_positive(what, x)) }
}

/// The log-det Bregman divergence of positive scalars,
/// `D(x || y) = x/y - log(x/y) - 1 >= 0`, zero only at `x = y`, and
/// invariant under a common scaling `x, y -> c x, c y` (the units).
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `x` or `y` is not positive.
pub fn divergence(x: f64, y: f64) -> Result<f64, SpdError> {
    let x = check_positive("x (first argument of the scalar divergence)", x)?;
    let y = check_positive("y (second argument of the scalar divergence)", y)?;
    let r = x / y;
    // ln_1p keeps accuracy near r = 1, where D ~ (r - 1)^2 / 2.
    Ok(((r - 1.0) - (r - 1.0).ln_1p()).max(0.0))
}

/// The affine-invariant metric at `theta`, `g(dx, dy) = dx dy / theta^2`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `theta` is not positive.
pub fn metric(theta: f64, dx: f64, dy: f64) -> Result<f64, SpdError> {
    let t = check_positive("theta (base point of the scalar metric)", theta)?;
    Ok(dx * dy / (t * t))
}

/// The geodesic distance `|log(y / x)|`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `x` or `y` is not positive.
pub fn distance(x: f64, y: f64) -> Result<f64, SpdError> {
    let x = check_positive("x (first argument of the scalar distance)", x)?;
    let y = check_positive("y (second argument of the scalar distance)", y)?;
    Ok((y / x).ln().abs())
}

/// The natural gradient `theta^2 b` of a function whose ordinary derivative
/// is `b`: the metric's inverse applied to `b`.
#[inline]
pub fn natural_gradient(theta: f64, b: f64) -> f64 {
    theta * theta * b
}

/// The explicit Euler step `theta - h theta^2 b` (positive only while
/// `h theta b < 1`).
#[inline]
pub fn euler_step(theta: f64, b: f64, h: f64) -> f64 {
    theta - h * theta * theta * b
}

/// The exact step for `b` held constant: `d(1/theta)/dt = b / gamma`, so
/// `theta+ = 1 / (1/theta + h b)`, positive whenever it exists.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `theta` is not positive, or if
/// `1/theta + h b <= 0` (the continuous law escapes to infinity within the
/// period).
pub fn exact_inverse_step(theta: f64, b: f64, h: f64) -> Result<f64, SpdError> {
    let t = check_positive("theta before the step", theta)?;
    let inv = check_positive("1/theta + h b", 1.0 / t + h * b)?;
    Ok(1.0 / inv)
}

/// The exponential retraction `theta exp(-h theta b)`: the geodesic of the
/// metric leaving `theta` with the natural-gradient velocity `-h theta^2 b`.
/// Positive for every finite `h b`.
///
/// # Errors
/// [`SpdError::NotPositiveDefinite`] if `theta` is not positive or the
/// result underflows to zero (`h theta b` above about 745);
/// [`SpdError::NonFinite`] if it overflows (`h theta b` below about -709).
pub fn retraction_step(theta: f64, b: f64, h: f64) -> Result<f64, SpdError> {
    let t = check_positive("theta before the step", theta)?;
    check_positive("theta exp(-h theta b)", t * (-h * t * b).exp())
}

impl crate::update::NaturalStep {
    /// Takes this step for a positive scalar parameter: the 1x1 case of
    /// [`crate::update::NaturalStep::apply`].
    ///
    /// # Errors
    /// See [`exact_inverse_step`] and [`retraction_step`]; the Euler step
    /// never fails (and may leave the positive half-line).
    #[inline]
    pub fn apply_scalar(self, theta: f64, b: f64, h: f64) -> Result<f64, SpdError> {
        match self {
            crate::update::NaturalStep::Euler => Ok(euler_step(theta, b, h)),
            crate::update::NaturalStep::ExactInverse => exact_inverse_step(theta, b, h),
            crate::update::NaturalStep::Retraction => retraction_step(theta, b, h),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::update::NaturalStep;
    use crate::{Mat4, bregman_divergence, geodesic_distance, metric_inner};
    use proptest::prelude::*;

    /// `diag(x, 1, 1, 1)`: embeds a scalar into P(4), where the 4x4 code
    /// must give the scalar answers.
    fn embed(x: f64) -> Mat4 {
        let mut m = Mat4::identity();
        m[(0, 0)] = x;
        m
    }

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, rng_seed: proptest::test_runner::RngSeed::Fixed(81), ..ProptestConfig::default() })]

        #[test]
        fn divergence_metric_and_distance_are_the_1x1_case(lx in -8.0..8.0f64, ly in -8.0..8.0f64, d in -3.0..3.0f64) {
            let (x, y) = (lx.exp(), ly.exp());
            let dm = bregman_divergence(&embed(x), &embed(y)).unwrap();
            prop_assert!((divergence(x, y).unwrap() - dm).abs() < 1e-9 * (1.0 + dm));
            let mut dx = Mat4::zeros();
            dx[(0, 0)] = d;
            let g = metric_inner(&embed(x), &dx, &dx).unwrap();
            prop_assert!((metric(x, d, d).unwrap() - g).abs() < 1e-12 * (1.0 + g));
            let dist = geodesic_distance(&embed(x), &embed(y)).unwrap();
            prop_assert!((distance(x, y).unwrap() - dist).abs() < 1e-9 * (1.0 + dist));
        }

        #[test]
        fn divergence_is_non_negative_scale_invariant_and_second_order(lx in -6.0..6.0f64, ly in -6.0..6.0f64, lc in -5.0..5.0f64) {
            let (x, y, c) = (lx.exp(), ly.exp(), lc.exp());
            let dxy = divergence(x, y).unwrap();
            prop_assert!(dxy >= 0.0);
            prop_assert!((divergence(c * x, c * y).unwrap() - dxy).abs() < 1e-10 * (1.0 + dxy));
            // D(x || x + e) = e^2 / (2 x^2) + O(e^3): the metric's quadratic form.
            let e = 1e-4 * x;
            let quad = 0.5 * metric(x, e, e).unwrap();
            prop_assert!((divergence(x, x + e).unwrap() - quad).abs() < 1e-3 * quad);
        }

        #[test]
        fn steps_are_the_1x1_case_of_the_matrix_steps(lt in -5.0..3.0f64, b in -20.0..20.0f64, h in 1e-4..1e-1f64) {
            let t = lt.exp();
            for step in NaturalStep::ALL {
                let mut bm = Mat4::zeros();
                bm[(0, 0)] = b;
                let matrix = step.apply(&embed(t), &bm, h).map(|p| p[(0, 0)]);
                let scalar = step.apply_scalar(t, b, h);
                match (matrix, scalar) {
                    (Ok(m), Ok(s)) => prop_assert!((m - s).abs() < 1e-9 * (1.0 + m.abs()), "{}: {m} vs {s}", step.name()),
                    (Err(_), Err(_)) => {}
                    (m, s) => prop_assert!(false, "{}: matrix {m:?} scalar {s:?}", step.name()),
                }
            }
        }

        #[test]
        fn retraction_stays_positive_at_any_gain(lt in -5.0..3.0f64, b in -1e3..1e3f64, lh in -4.0..0.5f64) {
            let t = lt.exp();
            let h = 10f64.powf(lh);
            if (h * t * b).abs() < 700.0 {
                let next = retraction_step(t, b, h).unwrap();
                prop_assert!(next > 0.0 && next.is_finite());
            }
        }
    }

    #[test]
    fn closed_forms() {
        // D(2 || 1) = 2 - ln 2 - 1; D(1 || 2) = 1/2 + ln 2 - 1.
        assert!((divergence(2.0, 1.0).unwrap() - (1.0 - 2f64.ln())).abs() < 1e-15);
        assert!((divergence(1.0, 2.0).unwrap() - (2f64.ln() - 0.5)).abs() < 1e-15);
        assert_eq!(divergence(3.0, 3.0).unwrap(), 0.0);
        assert!((distance(1.0, std::f64::consts::E).unwrap() - 1.0).abs() < 1e-15);
        assert_eq!(natural_gradient(3.0, 2.0), 18.0);
        // With b held, d theta/dt = -theta^2 b / gamma solves to
        // theta(t) = 1 / (1/theta0 + b t / gamma): the exact step is exact.
        let (t0, b, h) = (0.5, 3.0, 0.1);
        assert!((exact_inverse_step(t0, b, h).unwrap() - 1.0 / (2.0 + 0.3)).abs() < 1e-15);
        assert!((euler_step(t0, b, h) - (0.5 - 0.1 * 0.25 * 3.0)).abs() < 1e-15);
        assert!((retraction_step(t0, b, h).unwrap() - 0.5 * (-0.15f64).exp()).abs() < 1e-15);
    }

    #[test]
    fn steps_that_leave_the_half_line_are_reported() {
        // h theta b = -2: the exact step's 1/theta + h b = (1 - 2)/theta < 0.
        let err = exact_inverse_step(1.0, -2.0, 1.0).unwrap_err();
        assert!(err.to_string().contains("1/theta + h b"), "{err}");
        // The Euler step with h theta b = 2 is negative; the retraction is not.
        assert!(euler_step(1.0, 2.0, 1.0) < 0.0);
        assert!((retraction_step(1.0, 2.0, 1.0).unwrap() - (-2f64).exp()).abs() < 1e-15);
        assert!(retraction_step(1.0, 1e4, 1.0).unwrap_err().to_string().contains("theta exp"));
        for bad in [0.0, -1.0, f64::NAN] {
            assert!(divergence(bad, 1.0).is_err());
            assert!(divergence(1.0, bad).is_err());
            assert!(exact_inverse_step(bad, 1.0, 0.1).is_err());
            assert!(retraction_step(bad, 1.0, 0.1).is_err());
            assert!(metric(bad, 1.0, 1.0).is_err());
        }
        assert!(matches!(divergence(f64::NAN, 1.0), Err(SpdError::NonFinite { .. })));
    }
}
