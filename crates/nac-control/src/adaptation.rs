//! The four adaptation laws of the paper (sec. V), driven by the signal
//! `b` of eq. 23, for any subset of links, in discrete time.
//!
//! | law | continuous form | `V_p` (parameter part of the Lyapunov function) |
//! |---|---|---|
//! | No-adaptation | `dPhi_hat/dt = 0` | - |
//! | Euclidean | `dPhi_hat/dt = -(1/gamma) b` | `gamma/2 |Phi_tilde|^2` |
//! | Const. pullback | `dPhi_hat/dt = -(1/gamma) G(Phi_hat(0))^-1 b` | `gamma/2 Phi_tilde^T G(Phi_hat(0)) Phi_tilde` |
//! | Natural (eq. 27) | `dP_i/dt = -(1/gamma) P_i B_i P_i`, `B_i = f^*(b_i)` | `gamma sum_i D(P_i || P_hat_i)` (eq. 25) |
//!
//! `G` is the pullback of `tr(P^-1 X P^-1 Y)` (see `nac-spd`), so
//! `G(phi)^-1 b = f^-1(P f^*(b) P)` and the natural law's vector form is
//! eq. 28 exactly. Each law takes one scalar gain `1/gamma`; the paper's
//! values are [`AdaptationLaw::paper_inv_gamma`].
//!
//! # Joint parameters
//! Every law can also adapt joint-level parameters (armature, viscous and
//! Coulomb friction; [`Adaptation::with_joints`]). Each is a positive scalar,
//! the 1x1 case of the geometry above (`nac_spd::scalar`): with `b_theta`
//! its entry of the adaptation signal,
//!
//! | law | joint parameter `theta` | its part of `V_p` |
//! |---|---|---|
//! | Euclidean | `d theta/dt = -(1/gamma_J) b_theta` | `gamma_J/2 (theta_hat - theta)^2` |
//! | Const. pullback | `d theta/dt = -(1/gamma_J) theta_hat(0)^2 b_theta` | `gamma_J/2 (theta_hat - theta)^2 / theta_hat(0)^2` |
//! | Natural | `d theta/dt = -(1/gamma_J) theta_hat^2 b_theta` | `gamma_J (theta/theta_hat - log(theta/theta_hat) - 1)` |
//!
//! `1/gamma_J` is the links' gain unless a separate one is given: the
//! natural and constant-pullback laws are invariant to the units of each
//! parameter, so one gain can serve both; the Euclidean law is not.
//!
//! The adaptation signal then has length `13 n`: `b = [b_links; b_joints]`,
//! the `10 n` link entries (body `i` at `10 i..10 i + 10`) followed by
//! `psi_j = [Ia_j, Fv_j, Fc_j]` for every joint (joint `j` at
//! `10 n + 3 j..10 n + 3 j + 3`), the layout of the parameter vector
//! `[Phi; Psi]`; only the entries of adapted links and joint parameters are read.

use crate::ControlError;
use nac_multibody::{JointParams, Model};
use nac_spd::update::{NaturalStep, congruence, dispatch_four_wide, euler_step_in};
use nac_spd::{
    Cholesky4, Mat4, Vec10, adjoint, bregman_divergence, consistency, inertial_params, pseudo_inertia, scalar,
};

/// Which adaptation law.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum AdaptationLaw {
    /// `Phi_hat` constant: a plain passivity-based tracking controller.
    NoAdaptation,
    /// Gradient law with `Gamma = gamma 1` (paper eq. 9).
    Euclidean,
    /// Gradient law with the constant metric `Gamma = gamma G(Phi_hat(0))`.
    ConstPullback,
    /// The natural law (eq. 27), with the chosen discrete step.
    Natural(NaturalStep),
}

impl AdaptationLaw {
    /// The four laws of the paper, with the natural law stepped by explicit
    /// Euler as in the paper.
    pub const PAPER: [AdaptationLaw; 4] = [
        AdaptationLaw::NoAdaptation,
        AdaptationLaw::Euclidean,
        AdaptationLaw::ConstPullback,
        AdaptationLaw::Natural(NaturalStep::Euler),
    ];

    /// Every law, with each step of the natural law, in a fixed order.
    pub const ALL: [AdaptationLaw; 6] = [
        AdaptationLaw::NoAdaptation,
        AdaptationLaw::Euclidean,
        AdaptationLaw::ConstPullback,
        AdaptationLaw::Natural(NaturalStep::Euler),
        AdaptationLaw::Natural(NaturalStep::ExactInverse),
        AdaptationLaw::Natural(NaturalStep::Retraction),
    ];

    /// The paper's gains (sec. V): `1/gamma = 5e-5` for Euclidean and `1` for
    /// the constant pullback and natural laws (0 for no adaptation).
    pub fn paper_inv_gamma(self) -> f64 {
        match self {
            AdaptationLaw::NoAdaptation => 0.0,
            AdaptationLaw::Euclidean => 5e-5,
            AdaptationLaw::ConstPullback | AdaptationLaw::Natural(_) => 1.0,
        }
    }

    /// A stable lowercase name: `no-adaptation`, `euclidean`,
    /// `const-pullback`, `natural` (Euler), `natural-exact-inverse`,
    /// `natural-retraction`.
    pub fn name(self) -> &'static str {
        match self {
            AdaptationLaw::NoAdaptation => "no-adaptation",
            AdaptationLaw::Euclidean => "euclidean",
            AdaptationLaw::ConstPullback => "const-pullback",
            AdaptationLaw::Natural(NaturalStep::Euler) => "natural",
            AdaptationLaw::Natural(NaturalStep::ExactInverse) => "natural-exact-inverse",
            AdaptationLaw::Natural(NaturalStep::Retraction) => "natural-retraction",
        }
    }

    /// The law with this [`AdaptationLaw::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|l| l.name() == name)
    }
}

/// Which of a joint's three parameters `[Ia, Fv, Fc]` are adapted.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct JointParamSelection {
    /// Adapt the armature `Ia`.
    pub armature: bool,
    /// Adapt the viscous friction `Fv`.
    pub viscous: bool,
    /// Adapt the Coulomb friction `Fc`.
    pub coulomb: bool,
}

impl JointParamSelection {
    /// All three.
    pub const ALL: JointParamSelection = JointParamSelection { armature: true, viscous: true, coulomb: true };
    /// Viscous and Coulomb friction only.
    pub const FRICTION: JointParamSelection = JointParamSelection { armature: false, viscous: true, coulomb: true };

    /// `[armature, viscous, coulomb]`.
    pub fn mask(self) -> [bool; 3] {
        [self.armature, self.viscous, self.coulomb]
    }
}

/// The state of one adapted joint.
#[derive(Clone, Debug)]
struct JointState {
    joint: usize,
    name: String,
    which: [bool; 3],
    /// `[Ia_hat, Fv_hat, Fc_hat]`, unselected entries held.
    theta: [f64; 3],
    /// `theta_hat(0)^2`, the inverse metric of the constant pullback.
    theta0_sq: [f64; 3],
}

/// The state of one adapted link.
#[derive(Clone, Debug)]
struct LinkState {
    body: usize,
    phi: Vec10,
    /// `P_hat` (natural) or `P_hat(0)` (constant pullback).
    p: Mat4,
    /// `P_hat^-1`, accumulated by the exact step in `P^-1` (which is
    /// `nac_spd::update::exact_inverse_step` computed from the stored inverse),
    /// or `P_hat(0)^-1` for the constant pullback; not kept up to date by the
    /// other natural steps, which do not use it.
    p_inv: Mat4,
    consistent: bool,
}

/// An adaptation law with its gain and per-link state.
#[derive(Clone, Debug)]
pub struct Adaptation {
    law: AdaptationLaw,
    inv_gamma: f64,
    joint_inv_gamma: f64,
    links: Vec<LinkState>,
    names: Vec<String>,
    joints: Vec<JointState>,
    /// The joint count of the estimate it was set up on (what a truth
    /// model must have, [`Adaptation::check_truth`]).
    nv: usize,
    /// The smallest adapted joint parameter seen so far (initial estimate
    /// included), `INFINITY` when none is adapted.
    min_joint_param: f64,
}

impl Adaptation {
    /// Sets up `law` with gain `1/gamma = inv_gamma` for the bodies `links`
    /// of `estimate`, starting from its current parameters.
    ///
    /// # Errors
    /// [`ControlError::UnknownLink`], [`ControlError::InvalidSetting`] for a
    /// negative or non-finite gain, and
    /// [`ControlError::InconsistentInitialEstimate`] when the natural or
    /// constant-pullback law is given an estimate whose pseudo-inertia is
    /// not positive-definite.
    pub fn new(law: AdaptationLaw, inv_gamma: f64, estimate: &Model, links: &[usize]) -> Result<Self, ControlError> {
        if !(inv_gamma.is_finite() && inv_gamma >= 0.0) {
            return Err(ControlError::InvalidSetting {
                what: "adaptation gain 1/gamma",
                value: inv_gamma,
                why: "must be finite and non-negative",
            });
        }
        let mut states = Vec::with_capacity(links.len());
        let mut names = Vec::with_capacity(links.len());
        for &body in links {
            if body >= estimate.nv() {
                return Err(ControlError::UnknownLink(format!("index {body}")));
            }
            if states.iter().any(|s: &LinkState| s.body == body) {
                return Err(ControlError::UnknownLink(format!("index {body} listed twice")));
            }
            let phi = *estimate.link_params(body);
            let p = pseudo_inertia(&phi);
            let chol = Cholesky4::new(&p);
            let needs_pd = matches!(law, AdaptationLaw::ConstPullback | AdaptationLaw::Natural(_));
            if needs_pd && chol.is_none() {
                return Err(ControlError::InconsistentInitialEstimate {
                    link: estimate.body_name(body).to_string(),
                    law: law.name(),
                    relative: consistency(&phi).relative(),
                });
            }
            let p_inv = chol.map(|c| c.inverse()).unwrap_or_else(Mat4::zeros);
            states.push(LinkState { body, phi, p, p_inv, consistent: chol.is_some() });
            names.push(estimate.body_name(body).to_string());
        }
        Ok(Self {
            law,
            inv_gamma,
            joint_inv_gamma: inv_gamma,
            links: states,
            names,
            joints: Vec::new(),
            nv: estimate.nv(),
            min_joint_param: f64::INFINITY,
        })
    }

    /// Also adapts the joint-level parameters `which` of the joints
    /// `joints` of `estimate` (starting from its current joint parameters),
    /// with gain `joint_inv_gamma`, or the links' gain if `None`.
    ///
    /// # Errors
    /// [`ControlError::UnknownLink`] for a joint index out of range or
    /// listed twice, [`ControlError::InvalidSetting`] for a bad gain, and
    /// [`ControlError::NonPositiveJointEstimate`] when the natural or
    /// constant-pullback law is given a selected joint parameter that is not
    /// strictly positive (its log-det divergence and metric need `theta > 0`).
    pub fn with_joints(
        mut self,
        joints: &[usize],
        which: JointParamSelection,
        estimate: &Model,
        joint_inv_gamma: Option<f64>,
    ) -> Result<Self, ControlError> {
        let g = joint_inv_gamma.unwrap_or(self.inv_gamma);
        if !(g.is_finite() && g >= 0.0) {
            return Err(ControlError::InvalidSetting {
                what: "joint-parameter gain 1/gamma_J",
                value: g,
                why: "must be finite and non-negative",
            });
        }
        self.joint_inv_gamma = g;
        let needs_positive = matches!(self.law, AdaptationLaw::ConstPullback | AdaptationLaw::Natural(_));
        for &joint in joints {
            if joint >= estimate.nv().min(self.nv) {
                return Err(ControlError::UnknownLink(format!("joint index {joint}")));
            }
            if self.joints.iter().any(|s| s.joint == joint) {
                return Err(ControlError::UnknownLink(format!("joint index {joint} listed twice")));
            }
            let theta = estimate.joint_params(joint).to_array();
            let mask = which.mask();
            for k in 0..3 {
                if mask[k] && needs_positive && !(theta[k].is_finite() && theta[k] > 0.0) {
                    return Err(ControlError::NonPositiveJointEstimate {
                        joint: estimate.joint(joint).name.clone(),
                        parameter: JointParams::NAMES[k],
                        value: theta[k],
                        law: self.law.name(),
                    });
                }
                if mask[k] {
                    self.min_joint_param = self.min_joint_param.min(theta[k]);
                }
            }
            self.joints.push(JointState {
                joint,
                name: estimate.joint(joint).name.clone(),
                which: mask,
                theta,
                theta0_sq: theta.map(|t| t * t),
            });
        }
        Ok(self)
    }

    /// Whether `estimate` has the joint count of the model the adaptation
    /// was set up on (what its links and joints index).
    ///
    /// # Errors
    /// [`ControlError::EstimateMismatch`] naming both joint counts.
    pub fn check_estimate(&self, estimate: &Model) -> Result<(), ControlError> {
        if estimate.nv() == self.nv {
            Ok(())
        } else {
            Err(ControlError::EstimateMismatch { adaptation: self.nv, estimate: estimate.nv() })
        }
    }

    /// The law.
    pub fn law(&self) -> AdaptationLaw {
        self.law
    }

    /// The gain `1/gamma`.
    pub fn inv_gamma(&self) -> f64 {
        self.inv_gamma
    }

    /// The gain `1/gamma_J` of the joint parameters.
    pub fn joint_inv_gamma(&self) -> f64 {
        self.joint_inv_gamma
    }

    /// The adapted bodies.
    pub fn links(&self) -> impl Iterator<Item = usize> + '_ {
        self.links.iter().map(|s| s.body)
    }

    /// The joints with adapted parameters.
    pub fn joints(&self) -> impl Iterator<Item = usize> + '_ {
        self.joints.iter().map(|s| s.joint)
    }

    /// Whether any joint parameter is adapted.
    pub fn adapts_joints(&self) -> bool {
        !self.joints.is_empty()
    }

    /// Whether some adapted joint parameter is a friction coefficient.
    pub fn adapts_friction(&self) -> bool {
        self.joints.iter().any(|s| s.which[1] || s.which[2])
    }

    /// The smallest adapted joint parameter over the run so far (the
    /// initial estimate included), or `None` if none is adapted.
    pub fn min_joint_param(&self) -> Option<f64> {
        (!self.joints.is_empty()).then_some(self.min_joint_param)
    }

    /// Replaces the state of every adapted link by the estimate's current
    /// parameters (the indirect scheme writes its solutions into the model;
    /// this keeps the consistency flags, divergence and error metrics in
    /// step). For the constant pullback and the exact step the stored
    /// matrices are those of the new point.
    pub(crate) fn reset_links(&mut self, estimate: &Model) {
        for s in &mut self.links {
            s.phi = *estimate.link_params(s.body);
            s.p = pseudo_inertia(&s.phi);
            let chol = Cholesky4::new(&s.p);
            s.consistent = chol.is_some();
            if let Some(c) = chol {
                s.p_inv = c.inverse();
            }
        }
    }

    /// Whether every adapted estimate is physically consistent: each
    /// adapted link's `f(phi_hat)` positive-definite (by Cholesky; this is the
    /// per-tick check), and each adapted joint parameter non-negative.
    pub fn all_consistent(&self) -> bool {
        self.links.iter().all(|s| s.consistent)
            && self.joints.iter().all(|s| (0..3).all(|k| !s.which[k] || (s.theta[k].is_finite() && s.theta[k] >= 0.0)))
    }

    /// Per adapted link: whether its estimate is consistent.
    pub fn consistent(&self) -> impl Iterator<Item = bool> + '_ {
        self.links.iter().map(|s| s.consistent)
    }

    /// The smallest relative eigenvalue of `f(phi_hat)` per adapted link
    /// (a margin, computed on demand: eigenvalues cost more than the
    /// per-tick Cholesky test).
    pub fn consistency_margins(&self, out: &mut [f64]) {
        for (o, s) in out.iter_mut().zip(&self.links) {
            *o = consistency(&s.phi).relative();
        }
    }

    /// `sum_i D(f(phi_i) || f(phi_hat_i))` over the adapted links (true
    /// parameters first, as in eq. 25), plus the scalar divergence
    /// `D(theta || theta_hat)` of every adapted joint parameter, or infinity
    /// if some estimate is inconsistent or some true joint parameter is zero
    /// (the divergence is then undefined, i.e. unbounded).
    ///
    /// # Errors
    /// [`ControlError::TruthMismatch`] if `truth` is not a model of the
    /// estimate's mechanism ([`Adaptation::check_truth`]).
    pub fn divergence_to(&self, truth: &Model) -> Result<f64, ControlError> {
        self.check_truth(truth)?;
        Ok(self.divergence_of(truth))
    }

    /// [`Adaptation::divergence_to`] for a truth model already checked.
    pub(crate) fn divergence_of(&self, truth: &Model) -> f64 {
        let mut total = 0.0;
        for s in &self.links {
            match bregman_divergence(&pseudo_inertia(truth.link_params(s.body)), &pseudo_inertia(&s.phi)) {
                Ok(d) => total += d,
                Err(_) => return f64::INFINITY,
            }
        }
        for s in &self.joints {
            let real = truth.joint_params(s.joint).to_array();
            for k in (0..3).filter(|&k| s.which[k]) {
                match scalar::divergence(real[k], s.theta[k]) {
                    Ok(d) => total += d,
                    Err(_) => return f64::INFINITY,
                }
            }
        }
        total
    }

    /// The Euclidean norm of `[Phi_hat; Psi_hat] - [Phi; Psi]` over the
    /// adapted links and joint parameters (infinite, never NaN, if an
    /// estimate is not finite).
    ///
    /// # Errors
    /// [`ControlError::TruthMismatch`] if `truth` is not a model of the
    /// estimate's mechanism ([`Adaptation::check_truth`]).
    pub fn param_error_norm(&self, truth: &Model) -> Result<f64, ControlError> {
        self.check_truth(truth)?;
        Ok(self.param_error_of(truth))
    }

    /// [`Adaptation::param_error_norm`] for a truth model already checked.
    pub(crate) fn param_error_of(&self, truth: &Model) -> f64 {
        let links = self.links.iter().map(|s| (s.phi - truth.link_params(s.body)).norm_squared()).sum::<f64>();
        let e = (links + self.joint_error_squares(truth, |_, _| 1.0)).sqrt();
        if e.is_nan() { f64::INFINITY } else { e }
    }

    /// `sum w(s, k) (theta_hat - theta)^2` over the adapted joint parameters.
    fn joint_error_squares(&self, truth: &Model, w: impl Fn(&JointState, usize) -> f64) -> f64 {
        let mut sum = 0.0;
        for s in &self.joints {
            let real = truth.joint_params(s.joint).to_array();
            for k in (0..3).filter(|&k| s.which[k]) {
                sum += w(s, k) * (s.theta[k] - real[k]).powi(2);
            }
        }
        sum
    }

    /// The parameter part `V_p` of the Lyapunov function (table above),
    /// against the true parameters: infinite for the natural law with an
    /// inconsistent estimate; zero without adaptation.
    ///
    /// # Errors
    /// [`ControlError::TruthMismatch`] if `truth` is not a model of the
    /// estimate's mechanism ([`Adaptation::check_truth`]).
    pub fn lyapunov_value(&self, truth: &Model) -> Result<f64, ControlError> {
        self.check_truth(truth)?;
        Ok(self.lyapunov_of(truth))
    }

    /// Whether `truth` can be compared with the estimate: the same number
    /// of joints (and so of bodies) as the model the adaptation was set up
    /// on, which is what indexing its links and joints needs. (Another
    /// robot with as many joints passes: its parameters are then the truth
    /// the error is measured against.)
    ///
    /// # Errors
    /// [`ControlError::TruthMismatch`] naming both joint counts.
    pub fn check_truth(&self, truth: &Model) -> Result<(), ControlError> {
        if truth.nv() == self.nv {
            Ok(())
        } else {
            Err(ControlError::TruthMismatch { truth: truth.nv(), estimate: self.nv })
        }
    }

    /// [`Adaptation::lyapunov_value`] for a truth model already checked.
    fn lyapunov_of(&self, truth: &Model) -> f64 {
        let gamma = if self.inv_gamma > 0.0 { 1.0 / self.inv_gamma } else { 0.0 };
        let gamma_j = if self.joint_inv_gamma > 0.0 { 1.0 / self.joint_inv_gamma } else { 0.0 };
        match self.law {
            AdaptationLaw::NoAdaptation => 0.0,
            AdaptationLaw::Euclidean => {
                let links = self.links.iter().map(|s| (s.phi - truth.link_params(s.body)).norm_squared()).sum::<f64>();
                0.5 * gamma * links + 0.5 * gamma_j * self.joint_error_squares(truth, |_, _| 1.0)
            }
            AdaptationLaw::ConstPullback => {
                let mut v = 0.0;
                for s in &self.links {
                    let e = s.phi - truth.link_params(s.body);
                    // e^T G(phi0) e = tr(P0^-1 f(e) P0^-1 f(e)).
                    let w = s.p_inv * pseudo_inertia(&e);
                    v += 0.5 * gamma * (w * w).trace();
                }
                v + 0.5 * gamma_j * self.joint_error_squares(truth, |s, k| 1.0 / s.theta0_sq[k])
            }
            AdaptationLaw::Natural(_) => {
                let mut v = 0.0;
                for s in &self.links {
                    match bregman_divergence(&pseudo_inertia(truth.link_params(s.body)), &pseudo_inertia(&s.phi)) {
                        Ok(d) => v += gamma * d,
                        Err(_) => return f64::INFINITY,
                    }
                }
                for s in &self.joints {
                    let real = truth.joint_params(s.joint).to_array();
                    for k in (0..3).filter(|&k| s.which[k]) {
                        match scalar::divergence(real[k], s.theta[k]) {
                            Ok(d) => v += gamma_j * d,
                            Err(_) => return f64::INFINITY,
                        }
                    }
                }
                v
            }
        }
    }

    /// One control period `dt` of the law, given `b` (length `10 n`: the
    /// Slotine-Li signal `Y^T r` of the controller's kernel, equal to
    /// [`nac_multibody::slotine_li_with_adjoint`]'s to rounding, or the
    /// computed-torque equivalent), writing the new estimates into
    /// `estimate`. Every link is stepped first and its consistency tested
    /// after (the same tests, which then overlap in the CPU). Allocates
    /// nothing.
    ///
    /// # Errors
    /// [`ControlError::LeftCone`] if the natural law's exact step in `P^-1`
    /// leaves the cone (the continuous law would blow up within the step).
    pub fn update(&mut self, b: &[f64], dt: f64, estimate: &mut Model) -> Result<(), ControlError> {
        if self.law == AdaptationLaw::NoAdaptation {
            return Ok(());
        }
        self.update_joints(b, dt, estimate)?;
        let h = dt * self.inv_gamma;
        if h == 0.0 {
            return Ok(());
        }
        if self.law == AdaptationLaw::Natural(NaturalStep::Euler) {
            // The paper's step for every link under one AVX2 dispatch.
            return dispatch_four_wide(NaturalEulerLinks { links: &mut self.links, b, h, estimate });
        }
        // The steps first, then the consistency tests (as for the natural
        // law's Euler step above): on an error, the links stepped so far are
        // tested, the failing one included if its step was taken, exactly
        // as when each test followed its step.
        let law = self.law;
        let mut stepped = 0;
        let mut result = Ok(());
        for (s, name) in self.links.iter_mut().zip(&self.names) {
            match Self::step_link(law, s, name, &b[10 * s.body..10 * s.body + 10], h) {
                Ok(()) => stepped += 1,
                Err(e) => {
                    result = Err(e);
                    break;
                }
            }
            if !s.phi.iter().all(|x| x.is_finite()) {
                result = Err(ControlError::NonFinite("adapted parameter estimate"));
                break;
            }
            estimate.set_link_params(s.body, &s.phi);
        }
        match law {
            AdaptationLaw::Natural(NaturalStep::ExactInverse) => {
                self.links[..stepped].iter_mut().for_each(|s| s.consistent = true);
            }
            AdaptationLaw::Euclidean | AdaptationLaw::ConstPullback => {
                test_links(&mut self.links[..stepped], |s| pseudo_inertia(&s.phi));
            }
            _ => test_links(&mut self.links[..stepped], |s| s.p),
        }
        result
    }

    /// Link `s`'s step of [`Adaptation::update`] (without its consistency
    /// test), from its block `bi` of the adaptation signal.
    #[inline(always)]
    fn step_link(law: AdaptationLaw, s: &mut LinkState, name: &str, bi: &[f64], h: f64) -> Result<(), ControlError> {
        let bi = Vec10::from_column_slice(bi);
        match law {
            AdaptationLaw::NoAdaptation => {}
            AdaptationLaw::Euclidean => s.phi -= bi * h,
            AdaptationLaw::ConstPullback => {
                // G(phi0)^-1 b = f^-1(P0 f^*(b) P0).
                let step = inertial_params(&congruence(&s.p, &adjoint(&bi)));
                s.phi -= step * h;
            }
            AdaptationLaw::Natural(kind) => {
                let bm = adjoint(&bi);
                match kind {
                    NaturalStep::ExactInverse => {
                        // d(P^-1)/dt = B / gamma, exactly, with B held.
                        let next = s.p_inv + bm * h;
                        let chol = Cholesky4::try_new(&next, "P^-1 + h B")
                            .map_err(|source| ControlError::LeftCone { link: name.to_string(), source })?;
                        s.p_inv = next;
                        s.p = chol.inverse();
                    }
                    NaturalStep::Euler | NaturalStep::Retraction => {
                        s.p = kind
                            .apply(&s.p, &bm, h)
                            .map_err(|source| ControlError::LeftCone { link: name.to_string(), source })?;
                    }
                }
                s.phi = inertial_params(&s.p);
            }
        }
        Ok(())
    }

    /// The joint-parameter part of [`Adaptation::update`].
    fn update_joints(&mut self, b: &[f64], dt: f64, estimate: &mut Model) -> Result<(), ControlError> {
        let h = dt * self.joint_inv_gamma;
        if self.joints.is_empty() || h == 0.0 {
            return Ok(());
        }
        let base = 10 * estimate.nv();
        let needed = base + 3 * estimate.nv();
        if b.len() < needed {
            return Err(ControlError::Dynamics(nac_multibody::DynamicsError::Dimension {
                what: "adaptation signal b (with joint parameters)",
                expected: needed,
                got: b.len(),
            }));
        }
        for s in &mut self.joints {
            for k in (0..3).filter(|&k| s.which[k]) {
                let bk = b[base + 3 * s.joint + k];
                let t = s.theta[k];
                s.theta[k] = match self.law {
                    AdaptationLaw::NoAdaptation => t,
                    AdaptationLaw::Euclidean => t - h * bk,
                    AdaptationLaw::ConstPullback => t - h * s.theta0_sq[k] * bk,
                    AdaptationLaw::Natural(step) => step.apply_scalar(t, bk, h).map_err(|source| {
                        ControlError::LeftHalfLine { joint: s.name.clone(), parameter: JointParams::NAMES[k], source }
                    })?,
                };
                if !s.theta[k].is_finite() {
                    return Err(ControlError::NonFinite("adapted joint-parameter estimate"));
                }
                self.min_joint_param = self.min_joint_param.min(s.theta[k]);
            }
            estimate.set_joint_params_unchecked(s.joint, JointParams::from_array(s.theta));
        }
        Ok(())
    }
}

/// The natural law's explicit Euler step (the paper's) for every adapted
/// link, `P - h P B P` with `B = f^*(b_i)` (four-wide under AVX2; the same
/// bits on every instruction set), its consistency test and the new
/// estimate, inside one pulp dispatch.
struct NaturalEulerLinks<'a> {
    links: &'a mut [LinkState],
    b: &'a [f64],
    h: f64,
    estimate: &'a mut Model,
}

impl pulp::WithSimd for NaturalEulerLinks<'_> {
    type Output = Result<(), ControlError>;

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, simd: S) -> Result<(), ControlError> {
        // The steps first, then the consistency tests: each test is a long
        // chain of square roots and divisions, and separated from the steps
        // the tests of several links overlap in the CPU. On an error the
        // links stepped so far (the failing one included) are tested, as
        // when each test followed its step.
        let mut stepped = 0;
        let mut result = Ok(());
        for s in self.links.iter_mut() {
            let bi = Vec10::from_column_slice(&self.b[10 * s.body..10 * s.body + 10]);
            s.p = euler_step_in(simd, &s.p, &adjoint(&bi), self.h);
            s.phi = inertial_params(&s.p);
            stepped += 1;
            if !s.phi.iter().all(|x| x.is_finite()) {
                result = Err(ControlError::NonFinite("adapted parameter estimate"));
                break;
            }
            self.estimate.set_link_params(s.body, &s.phi);
        }
        test_links(&mut self.links[..stepped], |s| s.p);
        result
    }
}

/// Sets each link's `consistent` flag to whether `matrix(link)` (its
/// pseudo-inertia) is positive-definite, eight links per
/// [`Cholesky4::are_positive_definite`] (the same answers as one test per
/// link; a short group is padded with the identity), so that a 7-DOF arm's
/// tests are one chain of square roots and divisions, not seven.
#[inline(always)]
fn test_links(links: &mut [LinkState], matrix: impl Fn(&LinkState) -> Mat4) {
    const GROUP: usize = 8;
    let identity = Mat4::identity();
    for group in links.chunks_mut(GROUP) {
        let mats: [Mat4; GROUP] = std::array::from_fn(|k| group.get(k).map_or(identity, &matrix));
        let ok = Cholesky4::are_positive_definite::<GROUP>(std::array::from_fn(|k| &mats[k]));
        for (s, ok) in group.iter_mut().zip(ok) {
            s.consistent = ok;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wam() -> Model {
        Model::from_urdf_file(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/robots/wam7.urdf")).unwrap()
    }

    #[test]
    fn each_natural_step_is_the_one_nac_spd_tests_and_benchmarks() {
        // The controller keeps P^-1 for the exact step; it must agree with
        // nac_spd::update::exact_inverse_step (and the others with NaturalStep::apply).
        let est = wam();
        let links: Vec<usize> = (0..7).collect();
        let b: Vec<f64> = (0..70).map(|k| 0.3 * ((k as f64) * 0.77).sin()).collect();
        for step in NaturalStep::ALL {
            let mut adapted = est.clone();
            let mut a = Adaptation::new(AdaptationLaw::Natural(step), 2.0, &est, &links).unwrap();
            a.update(&b, 1e-3, &mut adapted).unwrap();
            for i in 0..7 {
                let p = pseudo_inertia(est.link_params(i));
                let bm = adjoint(&Vec10::from_column_slice(&b[10 * i..10 * i + 10]));
                let expected = step.apply(&p, &bm, 2e-3).unwrap();
                let ours = pseudo_inertia(adapted.link_params(i));
                assert!((ours - expected).norm() < 1e-12 * expected.norm(), "{} link {i}", step.name());
            }
        }
    }
}
