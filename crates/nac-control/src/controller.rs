//! The adaptive controllers: Slotine-Li passivity-based control (paper
//! eq. 7, with Remark 1's gains or constant diagonal gains) and adaptive
//! computed-torque control (eq. 2 and 6). Both produce the adaptation signal
//! `b` of eq. 23, so every adaptation law works with either.
//!
//! # Joint parameters
//! The estimate's armature is part of its rigid-body dynamics (it is in
//! `M(q, Phi_hat)`, hence in `Y Phi_hat` and in Remark 1's `K`). Its friction
//! is compensated as a separate term, `u += Fv_hat qd + Fc_hat s(qd)` on the
//! measured velocity, whenever the estimate has friction or friction is
//! adapted. The sign function `s` is the smooth
//! `tanh(qd / 0.05 rad/s)` by default ([`AdaptiveController::DEFAULT_FRICTION_SIGN`]):
//! at the study's speeds (about 1 rad/s) it is the full Coulomb level except
//! near reversals, and unlike `sgn` it does not switch the compensation by
//! `2 Fc` on every sign change of a noisy measured velocity (which would put
//! chatter into the torque and into the adaptation signal). The joint part of
//! `b` is `r_j [a_j, qd_j, s(qd_j)]` (Slotine-Li; `a` is the reference
//! acceleration, `a - lambda r` under Remark 1) or `y_j [qdd_j, qd_j, s(qd_j)]`
//! (computed torque), matching [`nac_multibody::joint_regressor`].

use crate::ControlError;
use crate::adaptation::Adaptation;
use crate::composite::Composite;
use crate::indirect::{Indirect, IndirectSettings};
use crate::lyapunov::solve_lyapunov;
use crate::trajectory::Desired;
use nac_multibody::batch::SingleLaneSlotineLi;
use nac_multibody::{Data, DynamicsError, Model, SignFunction, mass_matrix_solve, rnea, slotine_li_with_adjoint};
use nalgebra::DMatrix;

/// Gains of the Slotine-Li controller.
#[derive(Clone, Debug, PartialEq)]
pub enum SlotineLiGains {
    /// Remark 1: `K = lambda M(q, Phi_hat)`, `Lambda = lambda 1`, which folds
    /// the feedback into the regressor: `u = Y(q, qd, a - lambda r, v) Phi_hat`,
    /// and the adaptation uses the same `Y` (`b = Y^T r`). Paper: `lambda = 10`.
    Remark1 {
        /// `lambda` (1/s).
        lambda: f64,
    },
    /// Constant diagonal gains: `u = Y(q, qd, a, v) Phi_hat - K r`, `b = Y^T r`.
    Diagonal {
        /// Diagonal of `K` (N m s / rad).
        k: Vec<f64>,
        /// Diagonal of `Lambda` (1/s).
        lambda: Vec<f64>,
    },
}

/// Gains of adaptive computed-torque control.
#[derive(Clone, Debug, PartialEq)]
pub struct ComputedTorqueGains {
    /// Diagonal of `K_p` (1/s^2).
    pub kp: Vec<f64>,
    /// Diagonal of `K_v` (1/s).
    pub kv: Vec<f64>,
    /// Diagonal of the Lyapunov weight `Q` (length `2n`); `None` is `Q = 1`.
    pub q_weights: Option<Vec<f64>>,
}

/// Which controller.
#[derive(Clone, Debug, PartialEq)]
pub enum ControlLaw {
    /// Slotine-Li passivity-based adaptive control (paper sec. II-B).
    SlotineLi(SlotineLiGains),
    /// Adaptive computed-torque (inverse dynamics) control (paper sec. II-A).
    /// Needs the joint acceleration (from the plant in simulation) and the
    /// inverse of the estimated mass matrix.
    ComputedTorque(ComputedTorqueGains),
}

impl ControlLaw {
    /// The paper's controller: Slotine-Li with Remark 1's gains, `lambda = 10`.
    pub fn paper() -> Self {
        ControlLaw::SlotineLi(SlotineLiGains::Remark1 { lambda: 10.0 })
    }

    /// A short name (`slotine-li`, `computed-torque`).
    pub fn name(&self) -> &'static str {
        match self {
            ControlLaw::SlotineLi(_) => "slotine-li",
            ControlLaw::ComputedTorque(_) => "computed-torque",
        }
    }
}

/// Which error signal and acceleration pair with the joint-parameter
/// regressor rows `[a_j, qd_j, s(qd_j)]` in `b`.
enum JointSignal<'a> {
    /// `r_j` with the reference acceleration `a` (held in `self.a`).
    SlotineLi,
    /// `y_j = (M_hat^-1 B^T P e)_j` with the measured acceleration.
    ComputedTorque(&'a [f64]),
}

impl AdaptiveController {
    /// Fills the joint part of `b` (entries `10 n..13 n`) when joint
    /// parameters are adapted.
    fn joint_signal(&mut self, qd: &[f64], which: JointSignal<'_>) {
        if !self.adaptation.adapts_joints() {
            return;
        }
        let n = qd.len();
        let (err, acc): (&[f64], &[f64]) = match which {
            JointSignal::SlotineLi => (&self.r, &self.a),
            JointSignal::ComputedTorque(qdd) => (&self.y, qdd),
        };
        let bj = &mut self.b[10 * n..];
        for j in 0..n {
            bj[3 * j] = err[j] * acc[j];
            bj[3 * j + 1] = err[j] * qd[j];
            bj[3 * j + 2] = err[j] * self.signs[j];
        }
    }
}

/// The resolved controller with its precomputed matrices.
#[derive(Clone, Debug)]
enum Resolved {
    Remark1 { lambda: f64 },
    Diagonal { k: Vec<f64>, lambda: Vec<f64> },
    ComputedTorque { kp: Vec<f64>, kv: Vec<f64>, p_lower: DMatrix<f64> },
}

/// An adaptive controller: a control law, an adaptation law, and the
/// estimated model `Phi_hat` it adapts. All buffers are allocated at
/// construction; [`AdaptiveController::tick`] allocates nothing.
#[derive(Clone, Debug)]
pub struct AdaptiveController {
    law: ControlLaw,
    resolved: Resolved,
    adaptation: Adaptation,
    estimate: Model,
    data: Data,
    dt: f64,
    e: Vec<f64>,
    ed: Vec<f64>,
    v: Vec<f64>,
    a: Vec<f64>,
    r: Vec<f64>,
    y: Vec<f64>,
    b: Vec<f64>,
    u: Vec<f64>,
    /// `s(qd_j)` of the current tick, computed once for the friction
    /// compensation and the Coulomb entries of `b`.
    signs: Vec<f64>,
    /// Whether the tick compensates friction (the estimate has friction or
    /// friction is adapted; only the adaptation changes the estimate).
    compensate_friction: bool,
    /// Whether the tick needs `s(qd)` (friction compensated or joints adapted).
    needs_signs: bool,
    sign: SignFunction,
    /// The prediction term of a composite law (`None`: the direct law).
    composite: Option<Composite>,
    /// The indirect scheme, which replaces the adaptation law (`None`: the
    /// law adapts).
    indirect: Option<Box<Indirect>>,
    /// The Slotine-Li torque and `b`, one lane of the batched kernel.
    slotine: SingleLaneSlotineLi,
    /// Whether [`AdaptiveController::begin`] left the Slotine-Li torque to
    /// be computed and finished.
    slotine_pending: bool,
}

fn positive(what: &'static str, x: f64) -> Result<f64, ControlError> {
    if x.is_finite() && x > 0.0 {
        Ok(x)
    } else {
        Err(ControlError::InvalidSetting { what, value: x, why: "must be finite and positive" })
    }
}

fn positive_vec(what: &'static str, v: &[f64], n: usize) -> Result<Vec<f64>, ControlError> {
    if v.len() != n {
        return Err(ControlError::InvalidSetting {
            what,
            value: v.len() as f64,
            why: "length must equal the number of joints",
        });
    }
    v.iter().map(|&x| positive(what, x)).collect()
}

impl AdaptiveController {
    /// Builds the controller. `estimate` is the model holding `Phi_hat(0)`
    /// (same structure as the plant), `adaptation` was set up on it, and
    /// `dt` is the control period (s), used by the adaptation's discrete step.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] for bad gains or period;
    /// [`ControlError::Lyapunov`] if computed-torque gains give no Lyapunov
    /// matrix; [`ControlError::EstimateMismatch`] if `adaptation` was set up
    /// on a model of another joint count.
    pub fn new(law: ControlLaw, adaptation: Adaptation, estimate: Model, dt: f64) -> Result<Self, ControlError> {
        adaptation.check_estimate(&estimate)?;
        let n = estimate.nv();
        positive("control period", dt)?;
        let resolved = match &law {
            ControlLaw::SlotineLi(SlotineLiGains::Remark1 { lambda }) => {
                Resolved::Remark1 { lambda: positive("lambda", *lambda)? }
            }
            ControlLaw::SlotineLi(SlotineLiGains::Diagonal { k, lambda }) => {
                Resolved::Diagonal { k: positive_vec("K", k, n)?, lambda: positive_vec("Lambda", lambda, n)? }
            }
            ControlLaw::ComputedTorque(g) => {
                let kp = positive_vec("Kp", &g.kp, n)?;
                let kv = positive_vec("Kv", &g.kv, n)?;
                let qw = match &g.q_weights {
                    Some(w) => positive_vec("Q weight", w, 2 * n)?,
                    None => vec![1.0; 2 * n],
                };
                // A = [[0, 1], [-Kp, -Kv]]
                let mut a = DMatrix::zeros(2 * n, 2 * n);
                for i in 0..n {
                    a[(i, n + i)] = 1.0;
                    a[(n + i, i)] = -kp[i];
                    a[(n + i, n + i)] = -kv[i];
                }
                let p = solve_lyapunov(&a, &DMatrix::from_diagonal(&nalgebra::DVector::from_vec(qw)))?;
                // B^T P: the last n rows of P.
                let p_lower = p.rows(n, n).into_owned();
                Resolved::ComputedTorque { kp, kv, p_lower }
            }
        };
        let compensate_friction = adaptation.adapts_friction() || estimate.has_friction();
        let needs_signs = adaptation.adapts_joints() || estimate.has_friction();
        let slotine = SingleLaneSlotineLi::new(&estimate)?;
        Ok(Self {
            law,
            resolved,
            adaptation,
            data: Data::new(&estimate),
            estimate,
            dt,
            e: vec![0.0; n],
            ed: vec![0.0; n],
            v: vec![0.0; n],
            a: vec![0.0; n],
            r: vec![0.0; n],
            y: vec![0.0; n],
            b: vec![0.0; 13 * n],
            u: vec![0.0; n],
            signs: vec![0.0; n],
            compensate_friction,
            needs_signs,
            sign: Self::DEFAULT_FRICTION_SIGN,
            composite: None,
            indirect: None,
            slotine,
            slotine_pending: false,
        })
    }

    /// Makes the law composite (module `composite`): `b + kappa W^T e`, with
    /// the filtered regressor of bandwidth `bandwidth` (rad/s) sampled at the
    /// control period. The joint-level columns are kept when the estimate
    /// has armature or friction or adapts joint parameters, with the current
    /// friction sign for the Coulomb column.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] or [`ControlError::Dynamics`] for bad
    /// settings.
    pub fn with_composite(mut self, kappa: f64, bandwidth: f64) -> Result<Self, ControlError> {
        if self.indirect.is_some() {
            return Err(ControlError::InvalidSetting {
                what: "composite gain kappa",
                value: kappa,
                why: "the indirect scheme replaces the adaptation law; it cannot also be composite",
            });
        }
        let joints = (self.adaptation.adapts_joints() || self.estimate.has_armature() || self.estimate.has_friction())
            .then_some(self.sign);
        self.composite = Some(Composite::new(&self.estimate, kappa, bandwidth, self.dt, joints)?);
        Ok(self)
    }

    /// Replaces the adaptation law by the indirect scheme (module
    /// `indirect`): every `settings.update_period` the estimate of the
    /// adapted links becomes the geometric identification on the filtered
    /// torque equations of the recent past (exponential window), and it is
    /// held in between. The adaptation's own law is not run (build it with
    /// any law, e.g. `no-adaptation`; it only names the adapted links and
    /// keeps the consistency and divergence metrics). Not combinable with a
    /// composite law.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] for bad settings, a composite law,
    /// or adapted joint parameters; [`ControlError::InconsistentInitialEstimate`].
    pub fn with_indirect(mut self, settings: IndirectSettings) -> Result<Self, ControlError> {
        if self.composite.is_some() {
            return Err(ControlError::InvalidSetting {
                what: "composite gain kappa",
                value: self.composite.as_ref().map_or(0.0, |c| c.kappa()),
                why: "the indirect scheme replaces the adaptation law; it cannot also be composite",
            });
        }
        let joints = (self.estimate.has_armature() || self.estimate.has_friction()).then_some(self.sign);
        self.indirect = Some(Box::new(Indirect::new(&self.estimate, &self.adaptation, settings, self.dt, joints)?));
        Ok(self)
    }

    /// The indirect scheme, if it replaces the adaptation law.
    pub fn indirect(&self) -> Option<&Indirect> {
        self.indirect.as_deref()
    }

    /// The prediction term, if the law is composite.
    pub fn composite(&self) -> Option<&Composite> {
        self.composite.as_ref()
    }

    /// The sign function of friction compensation and of the Coulomb
    /// entries of `b` unless [`AdaptiveController::set_friction_sign`] says
    /// otherwise: `tanh(qd / 0.05 rad/s)` (see the module docs for why).
    pub const DEFAULT_FRICTION_SIGN: SignFunction = SignFunction::Tanh { velocity_scale: 0.05 };

    /// Sets the sign function of friction compensation.
    ///
    /// # Errors
    /// [`ControlError::Dynamics`] for a `Tanh` scale that is not finite and
    /// positive.
    pub fn set_friction_sign(&mut self, sign: SignFunction) -> Result<(), ControlError> {
        sign.validate()?;
        self.sign = sign;
        Ok(())
    }

    /// The sign function of friction compensation.
    pub fn friction_sign(&self) -> SignFunction {
        self.sign
    }

    /// The control law.
    pub fn law(&self) -> &ControlLaw {
        &self.law
    }

    /// The adaptation law and its state.
    pub fn adaptation(&self) -> &Adaptation {
        &self.adaptation
    }

    /// The estimated model `Phi_hat`.
    pub fn estimate(&self) -> &Model {
        &self.estimate
    }

    /// The torque of the last tick.
    pub fn torque(&self) -> &[f64] {
        &self.u
    }

    /// The adaptation signal `b` of the last tick (eq. 23), length `13 n`:
    /// the `10 n` link entries, then `[Ia, Fv, Fc]` per joint (filled only
    /// when joint parameters are adapted, zero otherwise).
    pub fn b(&self) -> &[f64] {
        &self.b
    }

    /// The sliding variable `r = qd - v` of the last Slotine-Li tick.
    pub fn r(&self) -> &[f64] {
        &self.r
    }

    /// The tracking error `q - q_d` of the last tick.
    pub fn tracking_error(&self) -> &[f64] {
        &self.e
    }

    /// One control tick: computes the torque and `b` with the current
    /// estimate, then advances the estimate by one period with the
    /// adaptation law. `qdd` is the measured joint acceleration, used only by
    /// computed-torque control. Returns the torque.
    ///
    /// # Errors
    /// [`ControlError::EstimatedMassMatrixSingular`] (computed torque),
    /// [`ControlError::LeftCone`] (natural law, exact step), or a dynamics
    /// error for wrong input lengths.
    pub fn tick(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], desired: &Desired) -> Result<&[f64], ControlError> {
        if self.begin(q, qd, qdd, desired)? {
            self.run_slotine_li(q, qd)?;
        }
        self.complete(q, qd)
    }

    /// The torque and `b` for this state, without adapting.
    ///
    /// # Errors
    /// As [`AdaptiveController::tick`].
    pub fn compute(&mut self, q: &[f64], qd: &[f64], qdd: &[f64], desired: &Desired) -> Result<(), ControlError> {
        if self.begin(q, qd, qdd, desired)? {
            self.run_slotine_li(q, qd)?;
        }
        self.finish_torque(qd)
    }

    /// The first part of a tick: checks the inputs and forms the errors and
    /// friction signs; for Slotine-Li control, the reference velocity `v`,
    /// acceleration `a` and sliding variable `r`, and returns `true`: the
    /// torque `Y(q, qd, a, v) Phi_hat` and `b = Y^T r` are then to be
    /// computed ([`AdaptiveController::run_slotine_li`], or a batch of
    /// controllers at once) before [`AdaptiveController::complete`] or
    /// [`AdaptiveController::finish_torque`]. Computed-torque control is
    /// computed here whole (`false`).
    pub(crate) fn begin(
        &mut self,
        q: &[f64],
        qd: &[f64],
        qdd: &[f64],
        desired: &Desired,
    ) -> Result<bool, ControlError> {
        let n = self.estimate.nv();
        self.slotine_pending = false;
        let (q_d, qd_d, qdd_d) = (&desired.q[..], &desired.qd[..], &desired.qdd[..]);
        for (what, x) in [("q", q), ("qd", qd), ("qdd", qdd), ("q_d", q_d), ("qd_d", qd_d), ("qdd_d", qdd_d)] {
            if x.len() != n {
                return Err(DynamicsError::Dimension { what, expected: n, got: x.len() }.into());
            }
        }
        // Every slice cut to `n` (checked above), so the loops below index
        // without bounds checks.
        let (q, qd, q_d, qd_d, qdd_d) = (&q[..n], &qd[..n], &q_d[..n], &qd_d[..n], &qdd_d[..n]);
        let (e, ed) = (&mut self.e[..n], &mut self.ed[..n]);
        for i in 0..n {
            e[i] = q[i] - q_d[i];
            ed[i] = qd[i] - qd_d[i];
        }
        if self.needs_signs {
            for (s, v) in self.signs.iter_mut().zip(qd) {
                *s = self.sign.eval(*v);
            }
        }
        match &self.resolved {
            Resolved::Remark1 { lambda } => {
                let l = *lambda;
                let (e, ed) = (&self.e[..n], &self.ed[..n]);
                let (v, r, a) = (&mut self.v[..n], &mut self.r[..n], &mut self.a[..n]);
                for i in 0..n {
                    v[i] = qd_d[i] - l * e[i];
                    r[i] = ed[i] + l * e[i];
                    // a - lambda r
                    a[i] = qdd_d[i] - l * ed[i] - l * r[i];
                }
            }
            Resolved::Diagonal { lambda, .. } => {
                for i in 0..n {
                    self.v[i] = desired.qd[i] - lambda[i] * self.e[i];
                    self.a[i] = desired.qdd[i] - lambda[i] * self.ed[i];
                    self.r[i] = self.ed[i] + lambda[i] * self.e[i];
                }
            }
            Resolved::ComputedTorque { kp, kv, p_lower } => {
                for i in 0..n {
                    self.a[i] = desired.qdd[i] - kv[i] * self.ed[i] - kp[i] * self.e[i];
                    self.r[i] = 0.0;
                }
                let tau = rnea(&self.estimate, &mut self.data, q, qd, &self.a)?;
                self.u.copy_from_slice(tau);
                // y = M_hat^-1 B^T P e, with e = [q_tilde; qd_tilde].
                for i in 0..n {
                    let row = p_lower.row(i);
                    let mut s = 0.0;
                    for j in 0..n {
                        s += row[j] * self.e[j] + row[n + j] * self.ed[j];
                    }
                    self.y[i] = s;
                }
                mass_matrix_solve(&self.estimate, &mut self.data, q, &mut self.y).map_err(|e| match e {
                    DynamicsError::SingularMassMatrix { index } => ControlError::EstimatedMassMatrixSingular { index },
                    other => other.into(),
                })?;
                // b = Y(q, qd, qdd)^T y (the Slotine-Li regressor at v = qd, a = qdd).
                slotine_li_with_adjoint(
                    &self.estimate,
                    &mut self.data,
                    q,
                    qd,
                    qd,
                    qdd,
                    &self.y,
                    &mut self.b[..10 * n],
                )?;
                self.joint_signal(qd, JointSignal::ComputedTorque(qdd));
                return Ok(false);
            }
        }
        self.slotine_pending = true;
        Ok(true)
    }

    /// `Y(q, qd, a, v) Phi_hat` into the torque and `Y^T r` into the link
    /// part of `b`, on this controller's own one-lane kernel (the same bits
    /// as its lane in a batch).
    pub(crate) fn run_slotine_li(&mut self, q: &[f64], qd: &[f64]) -> Result<(), ControlError> {
        let n = self.estimate.nv();
        let tau = self.slotine.compute(&self.estimate, q, qd, &self.v, &self.a, &self.r, &mut self.b[..10 * n])?;
        self.u.copy_from_slice(tau);
        Ok(())
    }

    /// The inputs of the pending Slotine-Li computation (after
    /// [`AdaptiveController::begin`] returned `true`): the estimate and
    /// `v`, `a`, `r`.
    pub(crate) fn slotine_li_inputs(&self) -> (&Model, &[f64], &[f64], &[f64]) {
        (&self.estimate, &self.v, &self.a, &self.r)
    }

    /// Where a batch writes the pending Slotine-Li results: the torque, and
    /// the link part of `b` (length `10 n`).
    pub(crate) fn slotine_li_outputs(&mut self) -> (&mut [f64], &mut [f64]) {
        let n = self.estimate.nv();
        (&mut self.u, &mut self.b[..10 * n])
    }

    /// The rest of a tick after the torque and `b`: the adaptation (or the
    /// indirect scheme, or the composite term); returns the torque.
    pub(crate) fn complete(&mut self, q: &[f64], qd: &[f64]) -> Result<&[f64], ControlError> {
        self.finish_torque(qd)?;
        if let Some(ind) = &mut self.indirect {
            ind.tick(&mut self.estimate, &mut self.adaptation, &mut self.data, q, qd)?;
            ind.hold(&self.u);
            return Ok(&self.u);
        }
        if let Some(c) = &mut self.composite {
            c.add_to_signal(&self.estimate, &mut self.data, q, qd, &mut self.b)?;
        }
        self.adaptation.update(&self.b, self.dt, &mut self.estimate)?;
        if let Some(c) = &mut self.composite {
            c.hold(&self.u);
        }
        Ok(&self.u)
    }

    /// The torque's last terms: the diagonal gains' `- K r` and the joint
    /// part of `b` (Slotine-Li), friction compensation, the finiteness check.
    fn finish_torque(&mut self, qd: &[f64]) -> Result<(), ControlError> {
        let n = self.estimate.nv();
        if std::mem::take(&mut self.slotine_pending) {
            if let Resolved::Diagonal { k, .. } = &self.resolved {
                for i in 0..n {
                    self.u[i] -= k[i] * self.r[i];
                }
            }
            self.joint_signal(qd, JointSignal::SlotineLi);
        }
        if self.compensate_friction {
            // u += Fv_hat qd + Fc_hat s(qd), the joint_regressor's friction columns.
            for j in 0..n {
                let p = self.estimate.joint_params(j);
                self.u[j] += p.viscous * qd[j] + p.coulomb * self.signs[j];
            }
        }
        if !self.u.iter().all(|x| x.is_finite()) {
            return Err(ControlError::NonFinite("control torque"));
        }
        Ok(())
    }
}
