//! The `bad-prior` experiment: how each scheme copes with an initial guess
//! of the payload far from the truth (the weakness the paper reports for
//! 'Ellipsoid1' in sec. V-B).
//!
//! The setting of Fig. 3 (the WAM, only the last link adapted, the paper's
//! trajectory of constant amplitude), with the three payloads of Fig. 3 as
//! truths and several wrong guesses. Each guess is placed at a distance from
//! each truth measured on the adapted link's pseudo-inertia (estimate `P`
//! versus truth `P*`):
//!
//! - the affine-invariant (geodesic) distance
//!   `d(P, P*) = |log(P^-1/2 P* P^-1/2)|_F` ([`nac_spd::geodesic_distance`]);
//! - the log-det divergence `D(P* || P)` of eq. 25, the natural law's
//!   parameter term of the Lyapunov function at `t = 0`.
//!
//! Schemes (law names): the direct laws (`natural`, `euclidean`, ... any
//! [`nac_control::AdaptationLaw`] name), the composite laws
//! (`composite-<law>`, [`nac_control::composite_law_from_name`], with the
//! experiment's `kappa` and filter bandwidth), and `indirect`
//! ([`nac_control::IndirectSettings`]; `indirect-initial` and
//! `indirect-current` fix its prior, `indirect` takes the experiment's). Metrics per trial: the RMS of each
//! round, the number of control ticks with an inconsistent estimate, and
//! the round of convergence ([`converge_round`]).
//!
//! Trials are numbered guess-major, then payload, then law, and each is a
//! function of its index only (nothing is random), so the results do not
//! depend on the thread count.

use crate::ExperimentError;
use crate::spec::{ControllerSpec, Experiment, PayloadSpec, SimSpec};
use crate::trial::stream_loops;
use nac_control::{
    Adaptation, AdaptationLaw, AdaptiveController, ClosedLoop, ControlError, FinishedLoop, IndirectPrior,
    IndirectSettings, Plant, Reference, SimOutcome, Termination, composite_law_from_name, simulate,
};
use nac_multibody::Model;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Settings of the composite laws of the experiment.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompositeSpec {
    /// The prediction gain `kappa` (>= 0).
    pub kappa: f64,
    /// The filter's bandwidth (rad/s).
    pub bandwidth: f64,
}

/// Settings of the indirect scheme (mirrors [`IndirectSettings`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct IndirectSpec {
    /// Time constant of the exponential window (s).
    pub window: f64,
    /// Time between solves (s).
    pub update_period: f64,
    /// Divergence weight `gamma`.
    pub gamma: f64,
    /// Filter bandwidth (rad/s).
    pub bandwidth: f64,
    /// `initial` or `current`.
    pub prior: String,
    /// Newton iterations per solve, at most.
    pub max_iterations: usize,
}

impl Default for IndirectSpec {
    fn default() -> Self {
        let d = IndirectSettings::default();
        Self {
            window: d.window,
            update_period: d.update_period,
            gamma: d.gamma,
            bandwidth: d.bandwidth,
            prior: d.prior.name().to_string(),
            max_iterations: d.max_iterations,
        }
    }
}

/// The `bad-prior` experiment as data (TOML).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BadPriorExperiment {
    /// Name; also the output folder.
    pub name: String,
    /// What it shows.
    #[serde(default)]
    pub description: String,
    /// The robot's URDF file (relative paths from the workspace root).
    pub robot: String,
    /// The frame the payloads and guesses are placed in.
    pub frame: String,
    /// Schemes by name (module docs).
    pub laws: Vec<String>,
    /// Rounds of the trajectory.
    pub rounds: usize,
    /// Period of a round (s).
    pub period: f64,
    /// Amplitude of every joint (rad).
    pub amplitude: f64,
    /// The controller.
    pub controller: ControllerSpec,
    /// The composite laws' settings.
    pub composite: CompositeSpec,
    /// The indirect scheme's settings.
    #[serde(default)]
    pub indirect: IndirectSpec,
    /// Simulation settings.
    #[serde(default)]
    pub sim: SimSpec,
    /// The true loads.
    pub payloads: Vec<PayloadSpec>,
    /// The initial guesses of the load.
    pub guesses: Vec<PayloadSpec>,
}

/// A scheme of the experiment.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Scheme {
    /// A direct law.
    Direct(AdaptationLaw),
    /// A composite law on this base law.
    Composite(AdaptationLaw),
    /// The indirect scheme, with its prior (`None`: the experiment's).
    Indirect(Option<IndirectPrior>),
}

impl Scheme {
    /// The scheme of a law name (module docs).
    pub fn from_name(name: &str) -> Option<Self> {
        if name == "indirect" {
            return Some(Scheme::Indirect(None));
        }
        if let Some(p) = name.strip_prefix("indirect-") {
            return IndirectPrior::from_name(p).map(|p| Scheme::Indirect(Some(p)));
        }
        if let Some(l) = composite_law_from_name(name) {
            return Some(Scheme::Composite(l));
        }
        AdaptationLaw::from_name(name).map(Scheme::Direct)
    }
}

/// One trial: a guess, a payload, a scheme.
#[derive(Clone, Debug, PartialEq)]
pub struct BadPriorTrial {
    /// Position in the enumeration.
    pub index: usize,
    /// Index of the guess.
    pub guess: usize,
    /// Index of the payload.
    pub payload: usize,
    /// Index of the law.
    pub law: usize,
}

/// What one trial produced.
#[derive(Clone, Debug)]
pub struct BadPriorOutput {
    /// The trial.
    pub trial: BadPriorTrial,
    /// The simulation.
    pub outcome: SimOutcome,
    /// Control ticks with an inconsistent estimate.
    pub inconsistent_ticks: usize,
    /// Solves of the indirect scheme (0 for the others), failed ones, and
    /// ones that stopped before the Newton tolerance.
    pub solves: (usize, usize, usize),
}

/// The round from which the RMS stays within 10 % of the last round's:
/// the smallest `r` (1-based) with `rms_s <= 1.1 rms_last` for every round
/// `s >= r`, or `None` if a round is not finite.
pub fn converge_round(rms: &[f64]) -> Option<usize> {
    let last = *rms.last()?;
    if !rms.iter().all(|x| x.is_finite()) {
        return None;
    }
    let mut r = rms.len();
    while r > 1 && rms[r - 2] <= 1.1 * last {
        r -= 1;
    }
    Some(r)
}

/// The distance of a guess from a truth (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuessDistance {
    /// Affine-invariant distance of the adapted link's pseudo-inertias.
    pub geodesic: f64,
    /// `D(P* || P)`.
    pub divergence: f64,
}

impl BadPriorExperiment {
    /// Reads the experiment from a TOML file.
    ///
    /// # Errors
    /// [`ExperimentError::Io`], [`ExperimentError::BadToml`], [`ExperimentError::Invalid`].
    pub fn from_toml_file(path: &Path) -> Result<Self, ExperimentError> {
        let exp: Self = crate::spec::read_toml(path)?;
        exp.validate()?;
        Ok(exp)
    }

    /// The experiment as TOML.
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("experiments always serialise")
    }

    fn invalid(&self, message: impl Into<String>) -> ExperimentError {
        ExperimentError::Invalid { experiment: self.name.clone(), message: message.into() }
    }

    /// The schemes, parsed.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] naming an unknown law.
    pub fn schemes(&self) -> Result<Vec<Scheme>, ExperimentError> {
        self.laws
            .iter()
            .map(|l| {
                Scheme::from_name(l).ok_or_else(|| {
                    self.invalid(format!(
                        "unknown law `{l}` (known: a direct law such as natural or euclidean, composite-<law>, indirect)"
                    ))
                })
            })
            .collect()
    }

    /// The indirect scheme's settings.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] for an unknown prior.
    pub fn indirect_settings(&self) -> Result<IndirectSettings, ExperimentError> {
        let i = &self.indirect;
        let prior = IndirectPrior::from_name(&i.prior)
            .ok_or_else(|| self.invalid(format!("indirect prior `{}` (known: initial, current)", i.prior)))?;
        Ok(IndirectSettings {
            window: i.window,
            update_period: i.update_period,
            gamma: i.gamma,
            bandwidth: i.bandwidth,
            prior,
            max_iterations: i.max_iterations,
        })
    }

    /// As a generic [`Experiment`] (for the settings they share: controller,
    /// simulation, robot).
    fn as_experiment(&self) -> Experiment {
        let mut e = crate::paper::fig3();
        e.name = self.name.clone();
        e.robot = self.robot.clone();
        e.controller = self.controller.clone();
        e.sim = self.sim.clone();
        e.timeseries_every = None;
        e
    }

    /// Checks every setting (errors name the value at fault).
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`].
    pub fn validate(&self) -> Result<(), ExperimentError> {
        if self.name.is_empty() || !self.name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_') {
            return Err(self.invalid(format!("name `{}` must be non-empty ASCII letters, digits, - or _", self.name)));
        }
        if self.laws.is_empty() {
            return Err(self.invalid("`laws` is empty"));
        }
        self.schemes()?;
        if self.rounds == 0 {
            return Err(self.invalid("`rounds` must be at least 1"));
        }
        if !(self.period.is_finite() && self.period > 0.0) {
            return Err(self.invalid(format!("`period` {} must be finite and positive", self.period)));
        }
        if !self.amplitude.is_finite() {
            return Err(self.invalid(format!("`amplitude` {} must be finite", self.amplitude)));
        }
        if !(self.composite.kappa.is_finite() && self.composite.kappa >= 0.0) {
            return Err(
                self.invalid(format!("composite `kappa` {} must be finite and non-negative", self.composite.kappa))
            );
        }
        if !(self.composite.bandwidth.is_finite() && self.composite.bandwidth > 0.0) {
            return Err(self.invalid(format!("composite `bandwidth` {} must be positive", self.composite.bandwidth)));
        }
        if !(self.indirect.bandwidth.is_finite() && self.indirect.bandwidth > 0.0) {
            return Err(
                self.invalid(format!("indirect `bandwidth` {} must be finite and positive", self.indirect.bandwidth))
            );
        }
        // The scheme's own checks (window, update period in whole control
        // periods, gamma, iterations), so that a bad value is refused before
        // any trial runs.
        self.indirect_settings()?
            .ticks_per_update(1.0 / self.sim.control_rate)
            .map_err(|e| self.invalid(e.to_string()))?;
        if self.payloads.is_empty() {
            return Err(self.invalid("`payloads` is empty"));
        }
        if self.guesses.is_empty() {
            return Err(self.invalid("`guesses` is empty"));
        }
        for p in self.payloads.iter().chain(&self.guesses) {
            nac_spd::Shape::from(p.shape)
                .params(p.mass)
                .map_err(|e| self.invalid(format!("payload `{}`: {e}", p.name)))?;
        }
        let e = self.as_experiment();
        e.validate()?;
        Ok(())
    }

    /// The number of trials.
    pub fn len(&self) -> usize {
        self.guesses.len() * self.payloads.len() * self.laws.len()
    }

    /// Whether there is no trial.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Trial `index` (guess-major, then payload, then law), or `None` past
    /// the end.
    pub fn trial(&self, index: usize) -> Option<BadPriorTrial> {
        if index >= self.len() {
            return None;
        }
        let (l, p) = (self.laws.len(), self.payloads.len());
        Some(BadPriorTrial { index, guess: index / (l * p), payload: index / l % p, law: index % l })
    }

    /// The true model and the initial estimate of guess `g` and payload `p`.
    ///
    /// # Errors
    /// [`ExperimentError::Invalid`] if a load cannot be attached, or if
    /// `frame` is not on the last link (the one link this experiment
    /// adapts, so a load elsewhere would be one the law cannot learn).
    pub fn models(&self, robot: &Model, g: usize, p: usize) -> Result<(Model, Model), ExperimentError> {
        let Some(last) = robot.nv().checked_sub(1) else {
            return Err(self.invalid(format!("robot `{}` has no moving joint", robot.name())));
        };
        let attach = |spec: &PayloadSpec| {
            let mut m = robot.clone();
            let body = spec
                .to_payload(&self.frame)
                .attach_to(&mut m)
                .map_err(|e| self.invalid(format!("payload `{}`: {e}", spec.name)))?;
            if body != last {
                return Err(self.invalid(format!(
                    "frame `{}` is on body `{}`, but `{}` adapts only the last link, `{}`",
                    self.frame,
                    robot.body_name(body),
                    self.name,
                    robot.body_name(last)
                )));
            }
            Ok::<Model, ExperimentError>(m)
        };
        Ok((attach(&self.payloads[p])?, attach(&self.guesses[g])?))
    }

    /// The distance of guess `g` from payload `p` on the last link.
    ///
    /// # Errors
    /// As [`BadPriorExperiment::models`], or if a pseudo-inertia is not
    /// positive-definite.
    pub fn distance(&self, robot: &Model, g: usize, p: usize) -> Result<GuessDistance, ExperimentError> {
        let (truth, guess) = self.models(robot, g, p)?;
        let last = robot.nv() - 1;
        let (pt, pg) =
            (nac_spd::pseudo_inertia(truth.link_params(last)), nac_spd::pseudo_inertia(guess.link_params(last)));
        let bad = |e: nac_spd::SpdError| self.invalid(format!("guess `{}`: {e}", self.guesses[g].name));
        Ok(GuessDistance {
            geodesic: nac_spd::geodesic_distance(&pg, &pt).map_err(bad)?,
            divergence: nac_spd::bregman_divergence(&pt, &pg).map_err(bad)?,
        })
    }

    /// Runs one trial.
    ///
    /// # Errors
    /// [`ExperimentError::Trial`] if it cannot be set up or simulated.
    pub fn run_trial(&self, robot: &Model, trial: &BadPriorTrial) -> Result<BadPriorOutput, ExperimentError> {
        let mut s = self.setup(robot, trial)?;
        let outcome = simulate(&mut s.plant, &mut s.controller, &s.reference, &s.config)
            .map_err(|e| self.trial_error(trial, e.to_string()))?;
        Ok(Self::output(trial, outcome, &s.controller))
    }

    fn trial_error(&self, trial: &BadPriorTrial, message: String) -> ExperimentError {
        ExperimentError::Trial { experiment: self.name.clone(), trial: trial.index, message }
    }

    /// The plant, controller, reference and settings of one trial.
    fn setup(&self, robot: &Model, trial: &BadPriorTrial) -> Result<ClosedLoop, ExperimentError> {
        let fail = |m: String| self.trial_error(trial, m);
        let (truth, estimate) = self.models(robot, trial.guess, trial.payload)?;
        let base = self.as_experiment();
        let config = base.sim_config()?;
        let dt = 1.0 / config.control_rate;
        let last = [robot.nv() - 1];
        let scheme = self.schemes()?[trial.law];
        let law = match scheme {
            Scheme::Direct(l) | Scheme::Composite(l) => l,
            Scheme::Indirect(_) => AdaptationLaw::NoAdaptation,
        };
        let adaptation =
            Adaptation::new(law, law.paper_inv_gamma(), &estimate, &last).map_err(|e| fail(e.to_string()))?;
        let mut controller = AdaptiveController::new(base.control_law(robot.nv()), adaptation, estimate, dt)
            .map_err(|e| fail(e.to_string()))?;
        controller = match scheme {
            Scheme::Direct(_) => Ok(controller),
            Scheme::Composite(_) => controller.with_composite(self.composite.kappa, self.composite.bandwidth),
            Scheme::Indirect(prior) => {
                let mut settings = self.indirect_settings()?;
                if let Some(p) = prior {
                    settings.prior = p;
                }
                controller.with_indirect(settings)
            }
        }
        .map_err(|e| fail(e.to_string()))?;
        let reference = Reference::Rounds { period: self.period, amplitudes: vec![self.amplitude; self.rounds] };
        let plant = Plant::new(truth, config.integrator);
        Ok(ClosedLoop { plant, controller, reference, config })
    }

    /// A trial's output from its simulation.
    fn output(trial: &BadPriorTrial, outcome: SimOutcome, controller: &AdaptiveController) -> BadPriorOutput {
        // `frac_inconsistent` is over the ticks the run reached (fewer than
        // the nominal count if it diverged).
        let inconsistent_ticks = (outcome.metrics.frac_inconsistent * outcome.metrics.ticks as f64).round() as usize;
        let solves = controller.indirect().map_or((0, 0, 0), |i| (i.solves(), i.failures(), i.unconverged()));
        BadPriorOutput { trial: trial.clone(), outcome, inconsistent_ticks, solves }
    }

    /// Runs the trials `next` hands out on the batched simulator, `width`
    /// lanes refilled as trials end ([`crate::trial::stream_loops`]), each
    /// output into `done` with its position; output for output what
    /// [`BadPriorExperiment::run_trial`] gives (each lane is bit-identical
    /// to the trial alone, and a trial that cannot be set up or shared
    /// gets the error or the run it gets there).
    fn run_stream(
        &self,
        width: usize,
        robot: &Model,
        next: &mut dyn FnMut() -> Option<(usize, BadPriorTrial)>,
        done: &mut dyn FnMut(usize, Result<BadPriorOutput, ExperimentError>),
    ) {
        let mut source = || next().map(|(pos, t)| (pos, self.setup(robot, &t).map(|lp| (lp, t))));
        let mut sink = |pos, result: Result<(FinishedLoop, BadPriorTrial), ExperimentError>| {
            done(pos, result.map(|(f, t)| Self::output(&t, f.outcome, &f.controller)))
        };
        let describe = |t: &BadPriorTrial, e: ControlError| self.trial_error(t, e.to_string());
        if stream_loops(width, &mut source, &mut sink, &describe).is_err() {
            // Listed in `BATCH_WIDTHS` but not compiled here: an error,
            // never a silent fall-back.
            while let Some((pos, _)) = next() {
                done(pos, Err(self.invalid(crate::runner::unsupported_width_message(width))));
            }
        }
    }

    /// Runs every trial on `threads` worker threads (0: one per core), each
    /// taking the trials in index order one at a time onto its batched
    /// plant of `batch` lanes (`None`: [`crate::default_batch`]; 1: one
    /// trial at a time on the scalar plant), and returns the outputs in
    /// index order. Neither the thread count nor the batch width changes a
    /// number.
    ///
    /// # Errors
    /// The first trial error, in index order; [`ExperimentError::Invalid`]
    /// for a batch width that is not one of [`crate::BATCH_WIDTHS`].
    pub fn run(
        &self,
        robot: &Model,
        threads: usize,
        batch: Option<usize>,
    ) -> Result<Vec<BadPriorOutput>, ExperimentError> {
        self.validate()?;
        let width = batch.unwrap_or_else(crate::default_batch);
        if !crate::BATCH_WIDTHS.contains(&width) {
            return Err(self.invalid(crate::runner::unsupported_width_message(width)));
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| self.invalid(format!("thread pool: {e}")))?;
        let n = self.len();
        let next_trial = AtomicUsize::new(0);
        let results: Mutex<Vec<Option<Result<BadPriorOutput, ExperimentError>>>> =
            Mutex::new((0..n).map(|_| None).collect());
        pool.scope(|s| {
            for _ in 0..pool.current_num_threads() {
                s.spawn(|_| {
                    let mut next = || loop {
                        let pos = next_trial.fetch_add(1, Ordering::Relaxed);
                        if pos >= n {
                            return None;
                        }
                        if let Some(t) = self.trial(pos) {
                            return Some((pos, t));
                        }
                    };
                    let mut done = |pos: usize, out| results.lock().expect("no worker panics")[pos] = Some(out);
                    if width == 1 {
                        while let Some((pos, t)) = next() {
                            done(pos, self.run_trial(robot, &t));
                        }
                    } else {
                        self.run_stream(width, robot, &mut next, &mut done);
                    }
                });
            }
        });
        results.into_inner().expect("no worker panics").into_iter().flatten().collect()
    }

    /// Writes `trials.csv`, `rounds.csv` and `experiment.toml` into
    /// `out/<name>/` and returns that folder.
    ///
    /// # Errors
    /// I/O errors, or a distance that cannot be computed.
    pub fn write(&self, robot: &Model, outputs: &[BadPriorOutput], out: &Path) -> Result<PathBuf, ExperimentError> {
        let dir = out.join(&self.name);
        std::fs::create_dir_all(&dir).map_err(crate::error::io(&dir))?;
        let mut trials = String::from(BAD_PRIOR_TRIALS_HEADER);
        trials.push('\n');
        let mut rounds = String::from(BAD_PRIOR_ROUNDS_HEADER);
        rounds.push('\n');
        for o in outputs {
            let t = &o.trial;
            let d = self.distance(robot, t.guess, t.payload)?;
            let rms: Vec<f64> = o.outcome.rounds.iter().map(|r| r.rms_deg).collect();
            let diverged = o.outcome.termination != Termination::Completed;
            let conv = if diverged { None } else { converge_round(&rms) };
            let first = rms.first().copied().unwrap_or(f64::NAN);
            let final_ = if diverged { f64::NAN } else { rms.last().copied().unwrap_or(f64::NAN) };
            let _ = writeln!(
                trials,
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                self.guesses[t.guess].name,
                d.geodesic,
                d.divergence,
                self.payloads[t.payload].name,
                self.laws[t.law],
                rms.len(),
                first,
                final_,
                o.outcome.metrics.rms_deg,
                conv.map_or(String::new(), |c| c.to_string()),
                o.inconsistent_ticks,
                o.outcome.metrics.final_divergence,
                diverged,
                o.solves.0,
                o.solves.1,
                o.solves.2,
            );
            for (k, r) in rms.iter().enumerate() {
                let _ = writeln!(
                    rounds,
                    "{},{},{},{},{}",
                    self.guesses[t.guess].name,
                    self.payloads[t.payload].name,
                    self.laws[t.law],
                    k + 1,
                    r
                );
            }
        }
        for (name, text) in [("trials.csv", trials), ("rounds.csv", rounds), ("experiment.toml", self.to_toml())] {
            let path = dir.join(name);
            std::fs::write(&path, text).map_err(crate::error::io(&path))?;
        }
        Ok(dir)
    }
}

/// Header of the `bad-prior` `trials.csv`.
pub const BAD_PRIOR_TRIALS_HEADER: &str = "guess,guess_geodesic,guess_divergence,payload,law,rounds,rms_first_round_deg,rms_last_round_deg,rms_deg,converge_round,inconsistent_ticks,final_divergence,diverged,solves,failed_solves,unconverged_solves";

/// Header of the `bad-prior` `rounds.csv`.
pub const BAD_PRIOR_ROUNDS_HEADER: &str = "guess,payload,law,round,rms_deg";

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn convergence_round_is_the_first_of_the_final_plateau() {
        assert_eq!(converge_round(&[5.0, 2.0, 1.05, 1.2, 1.0]), Some(5));
        assert_eq!(converge_round(&[5.0, 2.0, 1.05, 1.08, 1.0]), Some(3));
        assert_eq!(converge_round(&[1.0]), Some(1));
        assert_eq!(converge_round(&[1.0, f64::NAN]), None);
        assert_eq!(converge_round(&[]), None);
    }

    #[test]
    fn trials_are_functions_of_their_index() {
        let e = crate::paper::bad_prior();
        e.validate().unwrap();
        let (g, p, l) = (e.guesses.len(), e.payloads.len(), e.laws.len());
        let mut k = 0;
        for gi in 0..g {
            for pi in 0..p {
                for li in 0..l {
                    assert_eq!(e.trial(k), Some(BadPriorTrial { index: k, guess: gi, payload: pi, law: li }));
                    k += 1;
                }
            }
        }
        assert_eq!(e.trial(k), None);
    }

    #[test]
    fn bad_settings_name_the_value() {
        let e = crate::paper::bad_prior();
        let check = |f: &dyn Fn(&mut BadPriorExperiment), want: &str| {
            let mut x = e.clone();
            f(&mut x);
            let m = x.validate().unwrap_err().to_string();
            assert!(m.contains(want), "{m} should name {want}");
        };
        check(&|x| x.laws.push("gradient-descent".into()), "gradient-descent");
        check(&|x| x.rounds = 0, "rounds");
        check(&|x| x.composite.kappa = -2.0, "-2");
        check(&|x| x.indirect.window = f64::NAN, "window");
        check(&|x| x.indirect.prior = "latest".into(), "latest");
        check(&|x| x.guesses.clear(), "guesses");
        check(&|x| x.guesses[0].mass = -1.0, &e.guesses[0].name);
        check(&|x| x.indirect.update_period = 0.0105, "0.0105");
        // A load on a link the experiment does not adapt is refused by name.
        let robot =
            Model::from_urdf_file(Path::new(env!("CARGO_MANIFEST_DIR")).join("../..").join(crate::paper::WAM_URDF))
                .unwrap();
        let mut x = e.clone();
        x.frame = robot.body_name(2).to_string();
        let m = x.models(&robot, 0, 0).unwrap_err().to_string();
        assert!(m.contains(robot.body_name(2)) && m.contains(robot.body_name(robot.nv() - 1)), "{m}");
        // The TOML round trip.
        let back: BadPriorExperiment = toml::from_str(&e.to_toml()).unwrap();
        assert_eq!(back, e);
    }
}
