//! Composite adaptation (Slotine and Li 1989): the tracking signal `b` of
//! every law plus a torque-prediction term, `b + kappa W^T e`.
//!
//! With the filtered regressor `W` and filtered torque `tau_f` of
//! [`nac_multibody::FilteredRegressor`] (no joint acceleration needed;
//! `W Phi = tau_f` for the true parameters), the prediction error of the
//! estimate is `e = W Phi_hat - tau_f = W Phi_tilde`, and each law is driven by
//!
//! $$ b_c = b + \kappa\, W^T e. $$
//!
//! | law | continuous form |
//! |---|---|
//! | composite Euclidean | `dPhi_hat/dt = -(1/gamma) (b + kappa W^T e)` |
//! | composite const. pullback | `dPhi_hat/dt = -(1/gamma) G(Phi_hat(0))^-1 (b + kappa W^T e)` |
//! | composite natural | `dP_i/dt = -(1/gamma) P_i (f^*(b_i) + kappa f^*((W^T e)_i)) P_i` |
//!
//! Each keeps its Lyapunov function `V = 1/2 r^T M r + V_p` (the tables of
//! the `adaptation` module), now with
//! `dV/dt = -r^T K r - kappa |W Phi_tilde|^2 <= 0`: the extra term is
//! `-Phi_tilde^T kappa W^T e = -kappa |e|^2`. The discrete steps are those of
//! the base law applied to `b_c` (for the natural law: explicit Euler, the
//! exact step in `P^-1`, or the exponential retraction, which stays
//! positive-definite at any gain). Names: `composite-` before the base law's
//! name ([`composite_law_from_name`]).
//!
//! In discrete time the filter takes, at tick `k`, the state sampled then
//! and the torque the controller commanded at tick `k - 1` (held since):
//! the torque the plant received, unless it was delayed or saturated.

use crate::ControlError;
use crate::adaptation::AdaptationLaw;
use nac_multibody::{Data, FilteredRegressor, Model, SignFunction};

/// The prediction part of a composite law: its gain `kappa`, the filter,
/// and the buffers of one tick (all allocated once).
#[derive(Clone, Debug)]
pub struct Composite {
    kappa: f64,
    filter: FilteredRegressor,
    phi: Vec<f64>,
    e: Vec<f64>,
    held: Vec<f64>,
}

impl Composite {
    /// The prediction term with gain `kappa` and a filter of bandwidth
    /// `bandwidth` (rad/s) sampled every `dt` seconds, on `model`'s
    /// structure, with the joint-level columns when `joints` gives the sign
    /// function of the Coulomb term (needed when the estimate has armature
    /// or friction, or adapts them).
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] for a negative or non-finite `kappa`,
    /// [`ControlError::Dynamics`] for a bad bandwidth or period.
    pub fn new(
        model: &Model,
        kappa: f64,
        bandwidth: f64,
        dt: f64,
        joints: Option<SignFunction>,
    ) -> Result<Self, ControlError> {
        if !(kappa.is_finite() && kappa >= 0.0) {
            return Err(ControlError::InvalidSetting {
                what: "composite gain kappa",
                value: kappa,
                why: "must be finite and non-negative",
            });
        }
        let filter = FilteredRegressor::new(model, bandwidth, dt, joints)?;
        let n = model.nv();
        Ok(Self { kappa, phi: vec![0.0; filter.cols()], filter, e: vec![0.0; n], held: vec![0.0; n] })
    }

    /// The gain `kappa`.
    pub fn kappa(&self) -> f64 {
        self.kappa
    }

    /// The filter (its `W` and `tau_f` after the last tick).
    pub fn filter(&self) -> &FilteredRegressor {
        &self.filter
    }

    /// The prediction error `e = W Phi_hat - tau_f` of the last tick.
    pub fn prediction_error(&self) -> &[f64] {
        &self.e
    }

    /// Feeds the sample `(q, qd)` (with the torque held since the last
    /// tick) to the filter, computes `e` for `estimate`, and adds
    /// `kappa W^T e` to `b` (length at least `13 n`: `[Phi; Psi]` layout).
    ///
    /// # Errors
    /// [`ControlError::Dynamics`] for wrong lengths.
    pub(crate) fn add_to_signal(
        &mut self,
        estimate: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        b: &mut [f64],
    ) -> Result<(), ControlError> {
        self.filter.update(estimate, data, q, qd, &self.held)?;
        let n = estimate.nv();
        estimate.params_into(&mut self.phi[..10 * n]);
        if self.filter.cols() > 10 * n {
            for j in 0..n {
                self.phi[10 * n + 3 * j..10 * n + 3 * j + 3].copy_from_slice(&estimate.joint_params(j).to_array());
            }
        }
        self.filter.prediction_error(&self.phi, &mut self.e)?;
        if self.kappa == 0.0 {
            return Ok(());
        }
        let w = self.filter.w().as_slice();
        for (c, col) in w.chunks_exact(n).enumerate() {
            let dot: f64 = col.iter().zip(&self.e).map(|(x, y)| x * y).sum();
            b[c] += self.kappa * dot;
        }
        Ok(())
    }

    /// Remembers the torque commanded this tick (held until the next).
    pub(crate) fn hold(&mut self, u: &[f64]) {
        self.held.copy_from_slice(u);
    }
}

/// The base law of a composite law's name: `composite-natural` is the
/// natural law (explicit Euler) with the prediction term,
/// `composite-natural-retraction` the same with the retraction, and so on for
/// every [`AdaptationLaw::name`] except `no-adaptation`.
pub fn composite_law_from_name(name: &str) -> Option<AdaptationLaw> {
    let base = AdaptationLaw::from_name(name.strip_prefix("composite-")?)?;
    (base != AdaptationLaw::NoAdaptation).then_some(base)
}
