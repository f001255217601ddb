//! The indirect scheme: certainty equivalence on geometric identification
//! over a sliding window of the recent past.
//!
//! Instead of a gradient law, the estimate of the adapted links is, every
//! update period, the minimiser of the identification problem of
//! `nac-identify` on the filtered torque equations seen so far, with
//! exponential forgetting:
//!
//! $$ \hat\Phi(t) = \arg\min_{P_i \succ 0}\ \frac{1}{2 S_w}\sum_k \beta^{\,t_k'}\,|A_k x - y_k|^2
//!    + \gamma \sum_i D(P_i \,\|\, P_{0,i}), $$
//!
//! where `k` runs over the control ticks so far, `t_k'` is the age of tick
//! `k` in ticks, `beta = exp(-h / T)` for the period `h` and the window
//! (time constant) `T`, `S_w = sum_k beta^(t_k')`, `A_k` the columns of the
//! filtered regressor `W_k` ([`nac_multibody::FilteredRegressor`]) that
//! belong to the adapted links, and
//! `y_k = tau_(f,k) - W_k^(known) Phi^(known)` the filtered torque minus what
//! the known links and joint parameters explain. No joint acceleration is
//! needed. The prior `P_0` is the initial estimate
//! ([`IndirectPrior::Initial`]: a regularised, windowed least-squares
//! estimate) or the current one ([`IndirectPrior::Current`]: a proximal
//! step in the divergence from the last estimate).
//!
//! # Cost
//! Only the sufficient statistics `S_AA = sum beta^age A_k^T A_k`,
//! `S_Ay`, `S_yy`, `S_w` are kept ([`nac_identify::Statistics`]), so a tick
//! costs `O(n p^2)` for `p = 10 L` unknowns and allocates nothing, and a
//! solve costs `O(p^3)` per Newton step whatever the window. The periodic
//! solve allocates (the Newton iteration's vectors and Hessian, a few
//! `p x p` matrices), once per update period.
//!
//! # Solver
//! Each solve is a short path-following in the divergence weight: Newton
//! solves ([`nac_identify::identify_from_statistics`]) at
//! `gamma 10^3, 10^2, 10, gamma`, each warm-started at the previous result,
//! the first at the current estimate. At a small `gamma` alone, an estimate
//! that an early, barely exciting window pulled close to the cone's
//! boundary stayed there (Newton steps along the boundary are tiny); the
//! larger weights of the first stages keep the iterates away from it, as
//! the central path of an interior-point method does. A stage that stops at
//! its iteration limit still passes on a point that decreased its objective
//! ([`Indirect::unconverged`] counts such solves).
//!
//! # Properties
//! Every estimate is a Newton iterate of a problem whose log-det term is a
//! barrier of the cone, so every estimate is physically consistent. The
//! data term fixes the combinations the recent motion excites; the
//! divergence holds the others at the prior. Between updates the estimate
//! is held (no gradient adaptation), and the adaptation signal `b` is
//! computed but not used. A solve that fails (a Hessian not
//! positive-definite to working precision, which the strictly convex
//! problem rules out in exact arithmetic) keeps the previous estimate and is
//! counted ([`Indirect::failures`]).

use crate::ControlError;
use crate::adaptation::Adaptation;
use nac_identify::{IdentifyOptions, NewtonOptions, Statistics, identify_from_statistics};
use nac_multibody::{Data, FilteredRegressor, Model, SignFunction};
use nac_spd::Vec10;

/// The prior of each periodic solve.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum IndirectPrior {
    /// The initial estimate `Phi_hat(0)`, at every solve.
    Initial,
    /// The estimate of the previous solve.
    Current,
}

impl IndirectPrior {
    /// `initial` or `current`.
    pub fn name(self) -> &'static str {
        match self {
            IndirectPrior::Initial => "initial",
            IndirectPrior::Current => "current",
        }
    }

    /// The prior of a name ([`IndirectPrior::name`]).
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "initial" => Some(IndirectPrior::Initial),
            "current" => Some(IndirectPrior::Current),
            _ => None,
        }
    }
}

/// Settings of the indirect scheme.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IndirectSettings {
    /// The window: time constant `T` of the exponential forgetting (s).
    pub window: f64,
    /// Time between solves (s), a whole number of control periods.
    pub update_period: f64,
    /// Divergence weight `gamma` (relative to the mean squared torque
    /// residual, as in [`nac_identify::IdentifyOptions::gamma`]).
    pub gamma: f64,
    /// Bandwidth of the regressor filter (rad/s).
    pub bandwidth: f64,
    /// The prior of each solve.
    pub prior: IndirectPrior,
    /// At most this many Newton iterations per solve.
    pub max_iterations: usize,
}

impl Default for IndirectSettings {
    /// One paper round (5 s) of window, a solve every 0.2 s,
    /// `gamma = 1e-5`, a 20 rad/s filter, the initial estimate as prior,
    /// 50 Newton iterations.
    fn default() -> Self {
        Self {
            window: 5.0,
            update_period: 0.2,
            gamma: 1e-5,
            bandwidth: 20.0,
            prior: IndirectPrior::Initial,
            max_iterations: 50,
        }
    }
}

impl IndirectSettings {
    /// Checks the settings that do not depend on the model, and returns the
    /// number of control periods `dt` between solves.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] for a window, update period or gain
    /// that is not finite and positive, no Newton iteration, or an update
    /// period that is not a whole number (>= 1) of control periods.
    pub fn ticks_per_update(&self, dt: f64) -> Result<usize, ControlError> {
        let s = *self;
        for (what, x) in [("indirect window", s.window), ("indirect update period", s.update_period)] {
            if !(x.is_finite() && x > 0.0) {
                return Err(ControlError::InvalidSetting { what, value: x, why: "must be finite and positive" });
            }
        }
        if !(s.gamma.is_finite() && s.gamma > 0.0) {
            return Err(ControlError::InvalidSetting {
                what: "indirect divergence weight gamma",
                value: s.gamma,
                why: "must be finite and positive",
            });
        }
        if s.max_iterations == 0 {
            return Err(ControlError::InvalidSetting {
                what: "indirect Newton iterations",
                value: 0.0,
                why: "must be at least 1",
            });
        }
        let ratio = s.update_period / dt;
        let ticks = ratio.round();
        if ticks < 1.0 || (ratio - ticks).abs() > 1e-9 * ratio {
            return Err(ControlError::InvalidSetting {
                what: "indirect update period",
                value: s.update_period,
                why: "must be a whole number (>= 1) of control periods",
            });
        }
        Ok(ticks as usize)
    }
}

/// The state of the indirect scheme: the filter, the statistics of the
/// adapted links' columns, and the buffers of one tick (allocated once).
#[derive(Clone, Debug)]
pub struct Indirect {
    settings: IndirectSettings,
    filter: FilteredRegressor,
    stats: Statistics,
    bodies: Vec<usize>,
    /// `true` for the filter's columns that belong to adapted links.
    adapted_col: Vec<bool>,
    beta: f64,
    ticks_per_update: usize,
    ticks: usize,
    /// The known parameters `[Phi; Psi]` (adapted entries unused).
    known: Vec<f64>,
    a: Vec<f64>,
    y: Vec<f64>,
    held: Vec<f64>,
    initial: Vec<Vec10>,
    current: Vec<Vec10>,
    solves: usize,
    failures: usize,
    unconverged: usize,
    last_iterations: usize,
}

/// Stages of the path-following in `gamma` of each solve: `gamma
/// PATH_RATIO^k` for `k = PATH_STAGES - 1, ..., 0`.
const PATH_STAGES: i32 = 4;
/// The ratio of successive `gamma` along the path.
const PATH_RATIO: f64 = 10.0;

impl Indirect {
    /// The scheme for the adapted links of `adaptation` on `estimate`
    /// (which holds `Phi_hat(0)`), at control period `dt`; the filter keeps
    /// the joint-level columns when `joints` gives the Coulomb sign function.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] for a window, period, gain or
    /// iteration count out of range, joint parameters that are adapted (the
    /// indirect scheme identifies links only), or no adapted link;
    /// [`ControlError::InconsistentInitialEstimate`] if an adapted link's
    /// initial estimate is not positive-definite (it is the prior);
    /// [`ControlError::Dynamics`] for a bad bandwidth;
    /// [`ControlError::EstimateMismatch`] if `adaptation` was set up on a
    /// model of another joint count.
    pub fn new(
        estimate: &Model,
        adaptation: &Adaptation,
        settings: IndirectSettings,
        dt: f64,
        joints: Option<SignFunction>,
    ) -> Result<Self, ControlError> {
        adaptation.check_estimate(estimate)?;
        let s = settings;
        let ticks_per_update = s.ticks_per_update(dt)?;
        if adaptation.adapts_joints() {
            return Err(ControlError::InvalidSetting {
                what: "number of adapted joints",
                value: adaptation.joints().count() as f64,
                why: "the indirect scheme identifies link parameters only",
            });
        }
        let bodies: Vec<usize> = adaptation.links().collect();
        if bodies.is_empty() {
            return Err(ControlError::InvalidSetting {
                what: "number of adapted links",
                value: 0.0,
                why: "the indirect scheme needs at least one",
            });
        }
        let mut initial = Vec::with_capacity(bodies.len());
        for &b in &bodies {
            let phi = *estimate.link_params(b);
            if nac_spd::Cholesky4::new(&nac_spd::pseudo_inertia(&phi)).is_none() {
                return Err(ControlError::InconsistentInitialEstimate {
                    link: estimate.body_name(b).to_string(),
                    law: "indirect",
                    relative: nac_spd::consistency(&phi).relative(),
                });
            }
            initial.push(phi);
        }
        let filter = FilteredRegressor::new(estimate, s.bandwidth, dt, joints)?;
        let n = estimate.nv();
        let cols = filter.cols();
        let mut adapted_col = vec![false; cols];
        for &b in &bodies {
            adapted_col[10 * b..10 * b + 10].fill(true);
        }
        let p = 10 * bodies.len();
        Ok(Self {
            settings: s,
            filter,
            stats: Statistics::new(p),
            bodies,
            adapted_col,
            beta: (-dt / s.window).exp(),
            ticks_per_update,
            ticks: 0,
            known: vec![0.0; cols],
            a: vec![0.0; n * p],
            y: vec![0.0; n],
            held: vec![0.0; n],
            current: initial.clone(),
            initial,
            solves: 0,
            failures: 0,
            unconverged: 0,
            last_iterations: 0,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &IndirectSettings {
        &self.settings
    }

    /// The statistics of the window (of the adapted links' columns).
    pub fn statistics(&self) -> &Statistics {
        &self.stats
    }

    /// The number of solves so far (failed ones included).
    pub fn solves(&self) -> usize {
        self.solves
    }

    /// The number of solves that failed (the estimate was then kept).
    pub fn failures(&self) -> usize {
        self.failures
    }

    /// The number of solves whose last stage stopped before the Newton
    /// tolerance (iteration limit, or an iterate too near the cone's
    /// boundary); their result, which decreased the objective, is used.
    pub fn unconverged(&self) -> usize {
        self.unconverged
    }

    /// Newton iterations of the last successful solve (all stages).
    pub fn last_iterations(&self) -> usize {
        self.last_iterations
    }

    /// Feeds the sample `(q, qd)` (with the torque held since the last tick)
    /// to the filter and the statistics, and every update period solves the
    /// identification and writes its result into `estimate` (and into
    /// `adaptation`'s link state).
    ///
    /// # Errors
    /// [`ControlError::Dynamics`] for wrong lengths,
    /// [`ControlError::NonFinite`] for a non-finite filtered sample (the
    /// statistics are left unchanged; the filter has taken the sample).
    pub(crate) fn tick(
        &mut self,
        estimate: &mut Model,
        adaptation: &mut Adaptation,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
    ) -> Result<(), ControlError> {
        self.filter.update(estimate, data, q, qd, &self.held)?;
        let n = estimate.nv();
        if self.filter.samples() >= 2 {
            // The known part of the parameters: the estimate's, which only
            // changes in the adapted links' entries.
            estimate.params_into(&mut self.known[..10 * n]);
            if self.filter.cols() > 10 * n {
                for j in 0..n {
                    self.known[10 * n + 3 * j..10 * n + 3 * j + 3]
                        .copy_from_slice(&estimate.joint_params(j).to_array());
                }
            }
            let w = self.filter.w().as_slice();
            self.y.copy_from_slice(self.filter.tau_f());
            for (c, col) in w.chunks_exact(n).enumerate() {
                if !self.adapted_col[c] {
                    let x = self.known[c];
                    for (y, wc) in self.y.iter_mut().zip(col) {
                        *y -= wc * x;
                    }
                }
            }
            for (k, &b) in self.bodies.iter().enumerate() {
                for c in 0..10 {
                    let src = &w[(10 * b + c) * n..(10 * b + c + 1) * n];
                    self.a[(10 * k + c) * n..(10 * k + c + 1) * n].copy_from_slice(src);
                }
            }
            // Refuse a non-finite sample before the statistics change, so
            // they stay as they were.
            if !self.a.iter().chain(&self.y).all(|x| x.is_finite()) {
                return Err(ControlError::NonFinite("filtered sample of the indirect scheme"));
            }
            self.stats.forget(self.beta)?;
            self.stats.add(&self.a, &self.y, 1.0)?;
        }
        self.ticks += 1;
        if self.ticks.is_multiple_of(self.ticks_per_update) && self.stats.weight() > 0.0 {
            self.solve(estimate, adaptation);
        }
        Ok(())
    }

    /// One solve from the statistics (allocates; see the module docs): a
    /// short path-following in `gamma` (module docs, *Solver*), each stage
    /// warm-started at the previous one's result, the first at the current
    /// estimate.
    fn solve(&mut self, estimate: &mut Model, adaptation: &mut Adaptation) {
        self.solves += 1;
        let prior = match self.settings.prior {
            IndirectPrior::Initial => self.initial.clone(),
            IndirectPrior::Current => self.current.clone(),
        };
        let mut start = self.current.clone();
        let mut iterations = 0;
        let mut converged = true;
        for stage in (0..PATH_STAGES).rev() {
            let options = IdentifyOptions {
                gamma: self.settings.gamma * PATH_RATIO.powi(stage),
                ellipsoids: None,
                newton: NewtonOptions { max_iterations: self.settings.max_iterations, ..NewtonOptions::default() },
            };
            match identify_from_statistics(&self.stats, &prior, Some(&start), &options) {
                Ok(r) => {
                    iterations += r.iterations;
                    converged = r.converged;
                    start = r.params;
                }
                Err(_) => {
                    self.failures += 1;
                    return;
                }
            }
        }
        self.last_iterations = iterations;
        self.unconverged += usize::from(!converged);
        for ((&b, phi), cur) in self.bodies.iter().zip(&start).zip(&mut self.current) {
            estimate.set_link_params(b, phi);
            *cur = *phi;
        }
        adaptation.reset_links(estimate);
    }

    /// Remembers the torque commanded this tick (held until the next).
    pub(crate) fn hold(&mut self, u: &[f64]) {
        self.held.copy_from_slice(u);
    }
}
