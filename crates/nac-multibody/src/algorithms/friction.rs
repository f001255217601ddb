//! Joint friction and the regressor of the joint-level parameters.
//!
//! Friction is a separate term of the joint torques, never folded into the
//! rigid-body algorithms:
//!
//! $$ \tau_{f,j} = F_{v,j}\,\dot q_j + F_{c,j}\, s(\dot q_j), $$
//!
//! with `s` a sign function ([`SignFunction`]). With the armature (which *is*
//! part of RNEA, CRBA and ABA) the joint-level parameters
//! `psi_j = [Ia_j, Fv_j, Fc_j]` enter the Slotine-Li torque linearly, through
//! the row `[a_j, qd_j, s(qd_j)]` of joint `j`:
//!
//! $$ \begin{bmatrix} Y(q,\dot q,a,v) & Y_J(\dot q, a) \end{bmatrix}
//!    \begin{bmatrix} \Phi \\ \Psi \end{bmatrix}
//!    = M(q)a + C(q,\dot q)v + g(q) + \tau_f(\dot q), $$
//!
//! where `M` includes `diag(Ia)` and `Y` is [`crate::slotine_li_regressor`].

use crate::error::{DynamicsError, check_data, check_lens};
use crate::{Data, Model};
use nalgebra::DMatrix;

/// The sign function of the Coulomb friction term `Fc s(qd)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SignFunction {
    /// `sgn(qd)`, with `sgn(0) = 0`: the ideal Coulomb law. Discontinuous at
    /// rest, so a controller using it on a measured (noisy) velocity chatters.
    Discontinuous,
    /// `tanh(qd / velocity_scale)`: a smooth sign that is within 1 % of
    /// `sgn` for `|qd| > 2.65 velocity_scale`, and linear (a viscous term of
    /// slope `Fc / velocity_scale`) below about `velocity_scale / 2`.
    Tanh {
        /// The velocity at which the smooth sign reaches `tanh(1) = 0.76`
        /// (rad/s or m/s); must be finite and positive.
        velocity_scale: f64,
    },
}

impl SignFunction {
    /// `s(x)`.
    #[inline]
    pub fn eval(&self, x: f64) -> f64 {
        match *self {
            SignFunction::Discontinuous => {
                if x > 0.0 {
                    1.0
                } else if x < 0.0 {
                    -1.0
                } else {
                    0.0
                }
            }
            SignFunction::Tanh { velocity_scale } => saturating_tanh(x / velocity_scale),
        }
    }

    /// Checks the smoothing scale.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidSetting`] for a `Tanh` scale that is not
    /// finite and positive.
    pub fn validate(&self) -> Result<(), DynamicsError> {
        match *self {
            SignFunction::Tanh { velocity_scale } if !(velocity_scale.is_finite() && velocity_scale > 0.0) => {
                Err(DynamicsError::InvalidSetting { what: "tanh sign velocity scale", value: velocity_scale })
            }
            _ => Ok(()),
        }
    }
}

/// Beyond this magnitude `tanh` is `+-1` in double precision: `1 - tanh(x)`
/// is about `2 e^(-2x)`, below half the spacing of the doubles under 1
/// (`2^-54`) from `x = 19.06` on, so the correctly rounded value is 1, and
/// glibc's and musl's `tanh` (fdlibm's method) return exactly 1 from about
/// 19.1 on. A libm that is only faithful (within one unit in the last
/// place) could still return the double below 1 somewhat past 20 (at 20
/// the true value is 0.92 units from it), so the shortcut's equality with
/// `f64::tanh` rests on the library's method, and is tested on the
/// machine that builds the crate.
pub const TANH_SATURATION: f64 = 20.0;

/// `tanh(x)`, without evaluating it where its value is `+-1` in doubles
/// (`|x| >= TANH_SATURATION`): the same number as glibc's or musl's
/// `x.tanh()` for every `x` (NaN gives NaN), at the cost of a comparison where the smooth signs of
/// friction laws spend most of their time. A smooth sign `tanh(qd / w)`
/// with a narrow `w` saturates at small speeds (`|qd| >= 20 w`), so a
/// plant's friction evaluated at every substep calls the library `tanh`
/// only near rest.
#[inline]
pub fn saturating_tanh(x: f64) -> f64 {
    // NaN fails the comparison and goes to `tanh`, which returns it.
    if x.abs() >= TANH_SATURATION { 1f64.copysign(x) } else { x.tanh() }
}

/// The friction torques `tau_f,j = Fv_j qd_j + Fc_j s(qd_j)` of the model's
/// joint parameters, written into `out`. O(n), no allocation.
///
/// # Errors
/// [`DynamicsError::Dimension`] for wrong lengths,
/// [`DynamicsError::InvalidSetting`] for a bad sign function.
pub fn friction_torques(model: &Model, qd: &[f64], sign: SignFunction, out: &mut [f64]) -> Result<(), DynamicsError> {
    check_lens(model.nv(), &[("qd", qd), ("out", out)])?;
    sign.validate()?;
    for (j, o) in out.iter_mut().enumerate() {
        let p = model.joint_params(j);
        *o = p.viscous * qd[j] + p.coulomb * sign.eval(qd[j]);
    }
    Ok(())
}

/// The `n x 3n` regressor `Y_J` of the joint-level parameters
/// `Psi = [psi_0; ...; psi_(n-1)]`, `psi_j = [Ia_j, Fv_j, Fc_j]`: row `j`
/// holds `[a_j, qd_j, s(qd_j)]` in columns `3j..3j+3` and zeros elsewhere, so
/// that `Y_J Psi = diag(Ia) a + Fv qd + Fc s(qd)`. In the Slotine-Li form `a`
/// is the reference acceleration; `qd` is the (measured) joint velocity. For
/// the ordinary inverse-dynamics regressor pass `a = qdd`.
///
/// The armature columns are also the part of `M(q) a` that
/// [`crate::slotine_li_regressor`] does not cover, so
/// `[Y  Y_J] [Phi; Psi] = slotine_li(q, qd, v, a) + tau_f(qd)`.
///
/// # Errors
/// [`DynamicsError::Dimension`] for wrong lengths,
/// [`DynamicsError::InvalidSetting`] for a bad sign function.
pub fn joint_regressor<'d>(
    model: &Model,
    data: &'d mut Data,
    qd: &[f64],
    a: &[f64],
    sign: SignFunction,
) -> Result<&'d DMatrix<f64>, DynamicsError> {
    check_data(data, model.nv())?;
    let n = model.nv();
    check_lens(n, &[("qd", qd), ("a", a)])?;
    sign.validate()?;
    let y = &mut data.joint_regressor;
    y.fill(0.0);
    for j in 0..n {
        y[(j, 3 * j)] = a[j];
        y[(j, 3 * j + 1)] = qd[j];
        y[(j, 3 * j + 2)] = sign.eval(qd[j]);
    }
    Ok(&data.joint_regressor)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sign_functions() {
        let s = SignFunction::Discontinuous;
        assert_eq!((s.eval(-3.0), s.eval(0.0), s.eval(1e-300)), (-1.0, 0.0, 1.0));
        let t = SignFunction::Tanh { velocity_scale: 0.1 };
        assert!((t.eval(0.1) - 1f64.tanh()).abs() < 1e-15);
        assert!((t.eval(-0.265) + 0.99).abs() < 1e-3);
        assert_eq!(t.eval(0.0), 0.0);
        assert!(SignFunction::Tanh { velocity_scale: 0.0 }.validate().is_err());
        assert!(SignFunction::Tanh { velocity_scale: f64::NAN }.validate().is_err());
        assert!(t.validate().is_ok());
    }

    #[test]
    fn the_saturating_tanh_is_the_library_tanh() {
        // Dense in the range where the library computes a value, both sides
        // of the threshold, and far out: the shortcut must not change a bit.
        let mut x = 0.0f64;
        while x < 60.0 {
            for v in [x, -x] {
                assert_eq!(saturating_tanh(v).to_bits(), v.tanh().to_bits(), "tanh({v:e})");
            }
            x += if x < 18.0 { 1.0 / 64.0 } else { 1.0 / 4096.0 };
        }
        for v in [TANH_SATURATION, f64::MAX, f64::INFINITY, 1e300, -0.0, f64::MIN_POSITIVE] {
            assert_eq!(saturating_tanh(v).to_bits(), v.tanh().to_bits(), "tanh({v:e})");
            assert_eq!(saturating_tanh(-v).to_bits(), (-v).tanh().to_bits(), "tanh({:e})", -v);
        }
        assert!(saturating_tanh(f64::NAN).is_nan());
        // Just below the threshold the library's value is already 1.
        assert_eq!(19.5f64.tanh(), 1.0);
    }
}
