//! The closed-loop simulator: the true plant stepped at the plant rate, the
//! controller and adaptation at the control rate with the torque held
//! (zero-order hold) in between, and the study's metrics.

use crate::ControlError;
use crate::controller::{AdaptiveController, ControlLaw};
use crate::plant::{Integrator, Plant};
use crate::sensing::{Sensing, Sensor};
use crate::trajectory::{Desired, Reference};
use nac_multibody::DynamicsError;
use std::borrow::Cow;
use std::time::Instant;

/// Rates, integrator, divergence bound and recording of a simulation.
#[derive(Clone, Debug, PartialEq)]
pub struct SimConfig {
    /// Plant (forward dynamics) rate in Hz. Paper: 10 kHz.
    pub plant_rate: f64,
    /// Controller and adaptation rate in Hz; must divide the plant rate.
    /// Paper: 1 kHz.
    pub control_rate: f64,
    /// Plant integrator.
    pub integrator: Integrator,
    /// A run whose tracking error on any joint exceeds this (rad) is stopped
    /// and reported as diverged.
    pub max_tracking_error: f64,
    /// Record a sample every this many control ticks (`None`: no time series).
    pub record_every: Option<usize>,
    /// What the controller measures: `None` gives it the true `(q, qd)`;
    /// otherwise encoder positions and a filtered finite-difference velocity
    /// ([`Sensing`]).
    pub sensing: Option<Sensing>,
    /// The torque computed at tick `k` is applied from tick `k + delay_ticks`
    /// (a control delay of whole ticks). Until the first computed torque is
    /// due, the plant receives the torque of tick 0 (the controller is taken
    /// as having held the robot at its start before `t = 0`).
    pub delay_ticks: usize,
}

impl Default for SimConfig {
    /// The paper's rates (10 kHz plant, 1 kHz control), semi-implicit Euler,
    /// divergence bound one full turn (2 pi rad: poorly compensated but stable
    /// runs, such as an unknown payload without adaptation, swing the wrist by
    /// more than half a turn), no recording.
    fn default() -> Self {
        Self {
            plant_rate: 10_000.0,
            control_rate: 1_000.0,
            integrator: Integrator::SemiImplicitEuler,
            max_tracking_error: std::f64::consts::TAU,
            record_every: None,
            sensing: None,
            delay_ticks: 0,
        }
    }
}

/// Why a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Termination {
    /// It ran to the end of the reference.
    Completed,
    /// It was stopped early.
    Diverged {
        /// When (s).
        t: f64,
        /// Why (non-finite state, error bound, controller or plant error).
        reason: String,
    },
}

impl Termination {
    /// Whether the run was stopped early.
    pub fn diverged(&self) -> bool {
        matches!(self, Termination::Diverged { .. })
    }
}

/// The study's per-run metrics. None of them is ever NaN; the divergence and
/// parameter error are infinite when an estimate became inconsistent or
/// blew up.
#[derive(Clone, Debug, PartialEq)]
pub struct Metrics {
    /// RMS tracking error over the run, in degrees: the square root of the
    /// mean over control ticks and joints of `(q - q_d)^2`.
    pub rms_deg: f64,
    /// The same over the last round that was completed (or reached).
    pub rms_last_round_deg: f64,
    /// Fraction of control ticks at which some adapted link's estimate was
    /// physically inconsistent.
    pub frac_inconsistent: f64,
    /// Largest absolute joint torque commanded (N m).
    pub max_torque: f64,
    /// `sum_i D(f(phi_i) || f(phi_hat_i))` over the adapted links at the end
    /// (infinite if an estimate is inconsistent).
    pub final_divergence: f64,
    /// `|Phi_hat - Phi|` over the adapted links at the end.
    pub final_param_error: f64,
    /// Control ticks simulated.
    pub ticks: usize,
    /// Fraction of control ticks at which the plant clipped the torque of
    /// some joint (0 without torque limits).
    pub saturated_frac: f64,
    /// The smallest adapted joint parameter over the run (`None` if no
    /// joint parameter is adapted).
    pub min_joint_param: Option<f64>,
}

/// The RMS error of one round.
#[derive(Clone, Debug, PartialEq)]
pub struct RoundMetrics {
    /// Round number, from 1.
    pub round: usize,
    /// Its amplitude (rad).
    pub amplitude: f64,
    /// RMS tracking error over the round (deg).
    pub rms_deg: f64,
}

/// A time series, one sample every `record_every` control ticks. Per-joint
/// and per-link quantities are stored flat, sample-major.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Record {
    /// Number of joints.
    pub n: usize,
    /// Number of adapted links.
    pub n_adapted: usize,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Joint positions, `n` per sample.
    pub q: Vec<f64>,
    /// Joint velocities, `n` per sample.
    pub qd: Vec<f64>,
    /// Joint accelerations under the applied torque, `n` per sample.
    pub qdd: Vec<f64>,
    /// Desired positions, `n` per sample.
    pub q_desired: Vec<f64>,
    /// Torques, `n` per sample.
    pub torque: Vec<f64>,
    /// Instantaneous RMS over joints of the tracking error (deg).
    pub rms_inst_deg: Vec<f64>,
    /// Smallest relative eigenvalue of each adapted link's `f(phi_hat)`,
    /// `n_adapted` per sample.
    pub consistency: Vec<f64>,
    /// Bregman divergence of the estimate to the truth (sum over adapted links).
    pub divergence: Vec<f64>,
    /// `|Phi_hat - Phi|` over the adapted links.
    pub param_error: Vec<f64>,
}

/// Everything a run produces.
#[derive(Clone, Debug, PartialEq)]
pub struct SimOutcome {
    /// Metrics over the run.
    pub metrics: Metrics,
    /// Per-round RMS (rounds reached).
    pub rounds: Vec<RoundMetrics>,
    /// The time series, if asked for.
    pub record: Option<Record>,
    /// Completed or diverged.
    pub termination: Termination,
    /// Wall-clock time of the run (s).
    pub wall_seconds: f64,
}

/// Runs the closed loop over the whole `reference`, starting the plant at
/// rest on the trajectory (`q = q_d(0)`, `qd = qd_d(0)`).
///
/// Each control tick at `t_k = k / control_rate`: the controller reads
/// `(q, qd)` (and, for computed torque, the acceleration under the torque
/// held so far), computes the torque and adapts; the tracking error at `t_k`
/// enters the metrics; then the plant advances `plant_rate / control_rate`
/// steps with that torque. Non-finite states, errors beyond the bound, and
/// controller or plant failures stop the run with [`Termination::Diverged`].
///
/// # Errors
/// [`ControlError::InvalidSetting`] if the rates are not positive or the
/// control rate does not divide the plant rate, or the reference does not fit
/// the model; [`ControlError::TruthMismatch`] if the plant's model and the
/// controller's estimate (which has the joint count of the model its
/// adaptation was set up on, [`AdaptiveController::new`]) have different
/// joint counts.
pub fn simulate(
    plant: &mut Plant,
    controller: &mut AdaptiveController,
    reference: &Reference,
    config: &SimConfig,
) -> Result<SimOutcome, ControlError> {
    let start = Instant::now();
    let mut run = Episode::new(plant, controller, Cow::Borrowed(reference), Cow::Borrowed(config))?;
    for k in 0..run.ticks {
        if !run.control_tick(k, plant, controller) {
            break;
        }
        let mut failed = None;
        for _ in 0..run.substeps {
            if let Err(e) = plant.step(&run.held, run.dt_plant) {
                failed = Some(e);
                break;
            }
        }
        if let Some(e) = failed {
            run.plant_failed(k, &e, plant);
            break;
        }
    }
    Ok(run.finish(plant, controller, start.elapsed().as_secs_f64()))
}

/// The rates of a run: plant steps per control tick and their length.
///
/// # Errors
/// As [`simulate`].
pub(crate) fn substeps(config: &SimConfig) -> Result<(usize, f64), ControlError> {
    let bad = |what, value, why| Err(ControlError::InvalidSetting { what, value, why });
    if !(config.control_rate.is_finite() && config.control_rate > 0.0) {
        return bad("control rate", config.control_rate, "must be finite and positive");
    }
    if !(config.plant_rate.is_finite() && config.plant_rate >= config.control_rate) {
        return bad("plant rate", config.plant_rate, "must be finite and at least the control rate");
    }
    let ratio = config.plant_rate / config.control_rate;
    let substeps = ratio.round() as usize;
    if (ratio - substeps as f64).abs() > 1e-9 * ratio {
        return bad("plant rate", config.plant_rate, "must be an integer multiple of the control rate");
    }
    let dt_control = 1.0 / config.control_rate;
    Ok((substeps, dt_control / substeps as f64))
}

/// One closed-loop run without its plant steps: the checks, measurement,
/// control tick, delay, saturation and metrics of every control tick, and
/// the outcome at the end. [`simulate`] steps a scalar [`Plant`] between
/// ticks; [`crate::simulate_batch`] steps a batch of them in lockstep, so
/// both run exactly this code at the control ticks.
pub(crate) struct Episode<'a> {
    /// Borrowed by [`simulate`], owned by a lane of the batched stream.
    reference: Cow<'a, Reference>,
    config: Cow<'a, SimConfig>,
    n: usize,
    /// Plant steps per control tick.
    pub(crate) substeps: usize,
    /// Length of a plant step (s).
    pub(crate) dt_plant: f64,
    /// Control ticks of the whole reference.
    pub(crate) ticks: usize,
    needs_acceleration: bool,
    sensor: Option<Sensor>,
    desired: Desired,
    round_sum: Vec<f64>,
    round_count: Vec<usize>,
    total_sum: f64,
    total_count: usize,
    inconsistent_ticks: usize,
    max_torque: f64,
    record: Option<Record>,
    margins: Vec<f64>,
    /// The torque the plant holds until the next control tick.
    pub(crate) held: Vec<f64>,
    qdd: Vec<f64>,
    termination: Termination,
    done_ticks: usize,
    saturated_ticks: usize,
    /// Torques computed but not yet applied (delay_ticks of them), oldest first.
    queue: std::collections::VecDeque<Vec<f64>>,
    measured_q: Vec<f64>,
    measured_qd: Vec<f64>,
}

/// What the first part of a control tick hands to the second.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TickStart {
    t: f64,
    err2: f64,
    inconsistent: bool,
    recording: bool,
    divergence: f64,
    param_error: f64,
}

impl<'a> Episode<'a> {
    /// Checks the settings and puts the plant at rest on the trajectory
    /// (`q = q_d(0)`, `qd = qd_d(0)`).
    pub(crate) fn new(
        plant: &mut Plant,
        controller: &AdaptiveController,
        reference: Cow<'a, Reference>,
        config: Cow<'a, SimConfig>,
    ) -> Result<Self, ControlError> {
        let n = plant.model().nv();
        controller.adaptation().check_truth(plant.model())?;
        reference.validate(n)?;
        let (substeps, dt_plant) = substeps(&config)?;
        if config.record_every == Some(0) {
            return Err(ControlError::InvalidSetting { what: "record_every", value: 0.0, why: "must be at least 1" });
        }
        let dt_control = 1.0 / config.control_rate;
        let sensor = match &config.sensing {
            Some(s) => Some(Sensor::new(n, s, dt_control)?),
            None => None,
        };
        let ticks = (reference.duration() / dt_control).round() as usize;
        let needs_acceleration = matches!(controller.law(), ControlLaw::ComputedTorque(_));
        let n_adapted = controller.adaptation().links().count();

        let mut desired = Desired::zeros(n);
        reference.eval(0.0, &mut desired);
        plant.reset(&desired.q, &desired.qd)?;

        let n_rounds = reference.n_rounds();
        let delay_ticks = config.delay_ticks;
        let record = config.record_every.map(|every| {
            let cap = ticks / every + 1;
            Record {
                n,
                n_adapted,
                t: Vec::with_capacity(cap),
                q: Vec::with_capacity(cap * n),
                qd: Vec::with_capacity(cap * n),
                qdd: Vec::with_capacity(cap * n),
                q_desired: Vec::with_capacity(cap * n),
                torque: Vec::with_capacity(cap * n),
                rms_inst_deg: Vec::with_capacity(cap),
                consistency: Vec::with_capacity(cap * n_adapted),
                divergence: Vec::with_capacity(cap),
                param_error: Vec::with_capacity(cap),
            }
        });
        Ok(Self {
            reference,
            config,
            n,
            substeps,
            dt_plant,
            ticks,
            needs_acceleration,
            sensor,
            desired,
            round_sum: vec![0.0; n_rounds],
            round_count: vec![0; n_rounds],
            total_sum: 0.0,
            total_count: 0,
            inconsistent_ticks: 0,
            max_torque: 0.0,
            record,
            margins: vec![0.0; n_adapted],
            held: vec![0.0; n],
            qdd: vec![0.0; n],
            termination: Termination::Completed,
            done_ticks: 0,
            saturated_ticks: 0,
            queue: std::collections::VecDeque::with_capacity(delay_ticks + 1),
            measured_q: vec![0.0; n],
            measured_qd: vec![0.0; n],
        })
    }

    /// The time of control tick `k`: `k / rate` rather than `k * dt`, exact
    /// for whole milliseconds at 1 kHz.
    fn time(&self, k: usize) -> f64 {
        k as f64 / self.config.control_rate
    }

    /// Control tick `k` on the plant's current state. Returns whether the
    /// run goes on (then the plant is to hold [`Episode::held`] for the
    /// next `substeps` steps); otherwise the termination is set.
    pub(crate) fn control_tick(&mut self, k: usize, plant: &mut Plant, controller: &mut AdaptiveController) -> bool {
        let Some(tick) = self.tick_begin(k, plant, controller) else {
            return false;
        };
        let (q, qd) = self.measured(plant);
        let outcome = controller.tick(q, qd, &self.qdd, &self.desired);
        self.tick_end(k, plant, tick, outcome)
    }

    /// The measured state the controller sees this tick (after
    /// [`Episode::tick_begin`]): the sensor's, or the plant's own.
    pub(crate) fn measured<'s>(&'s self, plant: &'s Plant) -> (&'s [f64], &'s [f64]) {
        if self.sensor.is_some() { (&self.measured_q, &self.measured_qd) } else { (plant.q(), plant.qd()) }
    }

    /// The reference and desired state, the qdd the controller is given.
    pub(crate) fn controller_inputs(&self) -> (&[f64], &Desired) {
        (&self.qdd, &self.desired)
    }

    /// Tick `k` up to the controller: the reference, the divergence checks,
    /// the metrics of the estimate before it adapts, the plant's acceleration
    /// where needed, the measurement. `None` if the trial stops here.
    pub(crate) fn tick_begin(
        &mut self,
        k: usize,
        plant: &mut Plant,
        controller: &AdaptiveController,
    ) -> Option<TickStart> {
        let n = self.n;
        let config = &self.config;
        let t = self.time(k);
        self.reference.eval(t, &mut self.desired);
        // The plant's state and the reference have `n` entries (the model's).
        let (q, qd, q_d) = (&plant.q()[..n], &plant.qd()[..n], &self.desired.q[..n]);
        // Divergence checks on the state and the tracking error.
        let mut err2 = 0.0;
        let mut worst: f64 = 0.0;
        for i in 0..n {
            let e = q[i] - q_d[i];
            err2 += e * e;
            worst = worst.max(e.abs());
        }
        if !err2.is_finite() || !qd.iter().all(|x| x.is_finite()) {
            self.termination = Termination::Diverged { t, reason: "the plant state is not finite".into() };
            return None;
        }
        if worst > config.max_tracking_error {
            self.termination = Termination::Diverged {
                t,
                reason: format!(
                    "tracking error {:.1} deg exceeds the bound {:.1} deg",
                    worst.to_degrees(),
                    config.max_tracking_error.to_degrees()
                ),
            };
            return None;
        }
        // The estimate this tick uses, before the tick adapts it.
        let inconsistent = !controller.adaptation().all_consistent();
        let recording = config.record_every.is_some_and(|every| k.is_multiple_of(every));
        let (divergence, param_error) = if recording {
            controller.adaptation().consistency_margins(&mut self.margins);
            (
                controller.adaptation().divergence_of(plant.model()),
                controller.adaptation().param_error_of(plant.model()),
            )
        } else {
            (0.0, 0.0)
        };
        if self.needs_acceleration {
            match plant.acceleration(&self.held) {
                Ok(a) => self.qdd.copy_from_slice(a),
                Err(e) => {
                    self.termination = Termination::Diverged { t, reason: format!("plant: {e}") };
                    return None;
                }
            }
        }
        if let Some(s) = self.sensor.as_mut() {
            let (mq, mqd) = s.measure(plant.q(), plant.qd());
            self.measured_q.copy_from_slice(mq);
            self.measured_qd.copy_from_slice(mqd);
        }
        Some(TickStart { t, err2, inconsistent, recording, divergence, param_error })
    }

    /// The rest of tick `k` once the controller has answered: the delay, the
    /// saturation, the metrics. `false` if the trial stops here.
    pub(crate) fn tick_end(
        &mut self,
        k: usize,
        plant: &mut Plant,
        tick: TickStart,
        outcome: Result<&[f64], ControlError>,
    ) -> bool {
        let TickStart { t, err2, inconsistent, recording, divergence, param_error } = tick;
        let n = self.n;
        let config = &self.config;
        match outcome {
            Ok(u) => {
                if config.delay_ticks == 0 {
                    self.held.copy_from_slice(u);
                } else {
                    if k == 0 {
                        // The torque held before the start, for the first delay_ticks ticks.
                        self.held.copy_from_slice(u);
                        for _ in 0..config.delay_ticks {
                            self.queue.push_back(u.to_vec());
                        }
                    }
                    let mut slot = self.queue.pop_front().expect("the queue holds delay_ticks torques");
                    self.held.copy_from_slice(&slot);
                    slot.copy_from_slice(u);
                    self.queue.push_back(slot);
                }
            }
            Err(e) => {
                self.termination = Termination::Diverged { t, reason: format!("controller: {e}") };
                return false;
            }
        }
        self.max_torque = self.held.iter().fold(self.max_torque, |m, u| m.max(u.abs()));
        self.saturated_ticks += usize::from(plant.saturate(&mut self.held));
        // The tick succeeded: it counts.
        self.inconsistent_ticks += usize::from(inconsistent);
        let deg2 = err2 * (180.0 / std::f64::consts::PI).powi(2);
        let round = self.reference.round_at(t);
        self.round_sum[round] += deg2;
        self.round_count[round] += n;
        self.total_sum += deg2;
        self.total_count += n;
        if let Some(rec) = self.record.as_mut().filter(|_| recording) {
            rec.t.push(t);
            rec.q.extend_from_slice(plant.q());
            rec.qd.extend_from_slice(plant.qd());
            match plant.acceleration(&self.held) {
                Ok(a) => rec.qdd.extend_from_slice(a),
                Err(_) => rec.qdd.extend(std::iter::repeat_n(f64::NAN, n)),
            }
            rec.q_desired.extend_from_slice(&self.desired.q);
            rec.torque.extend_from_slice(&self.held);
            rec.rms_inst_deg.push((deg2 / n as f64).sqrt());
            rec.consistency.extend_from_slice(&self.margins);
            rec.divergence.push(divergence);
            rec.param_error.push(param_error);
        }
        self.done_ticks = k + 1;
        true
    }

    /// The plant failed while stepping after control tick `k`; `plant`
    /// holds the state the failing step started from.
    pub(crate) fn plant_failed(&mut self, k: usize, e: &DynamicsError, plant: &Plant) {
        // A plant error after a blow-up is the blow-up, not the model.
        let finite = plant.q().iter().chain(plant.qd()).all(|x| x.is_finite());
        let reason = if finite { format!("plant: {e}") } else { "the plant state is not finite".to_string() };
        self.termination = Termination::Diverged { t: self.time(k), reason };
    }

    /// The outcome, with the final estimate's errors to the plant's model.
    pub(crate) fn finish(self, plant: &Plant, controller: &AdaptiveController, wall_seconds: f64) -> SimOutcome {
        let done_ticks = self.done_ticks;
        let rms = |sum: f64, count: usize| if count == 0 { 0.0 } else { (sum / count as f64).sqrt() };
        let rounds: Vec<RoundMetrics> = (0..self.round_sum.len())
            .filter(|&r| self.round_count[r] > 0)
            .map(|r| RoundMetrics {
                round: r + 1,
                amplitude: self.reference.round_amplitude(r),
                rms_deg: rms(self.round_sum[r], self.round_count[r]),
            })
            .collect();
        let rms_last_round_deg = rounds.last().map_or(0.0, |r| r.rms_deg);
        let frac = |count: usize| if done_ticks == 0 { 0.0 } else { count as f64 / done_ticks as f64 };
        let metrics = Metrics {
            rms_deg: rms(self.total_sum, self.total_count),
            rms_last_round_deg,
            frac_inconsistent: frac(self.inconsistent_ticks),
            max_torque: self.max_torque,
            final_divergence: controller.adaptation().divergence_of(plant.model()),
            final_param_error: controller.adaptation().param_error_of(plant.model()),
            ticks: done_ticks,
            saturated_frac: frac(self.saturated_ticks),
            min_joint_param: controller.adaptation().min_joint_param(),
        };
        SimOutcome { metrics, rounds, record: self.record, termination: self.termination, wall_seconds }
    }
}
