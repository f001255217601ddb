//! `K` trials of one robot simulated in lockstep: a batched plant (one trial
//! per SIMD lane) and the closed loop around it, with each controller's
//! state kept per trial and their Slotine-Li torques computed as a batch.
//!
//! Lane `l` of [`BatchPlant::step`] is bit-identical to [`Plant::step`] of
//! trial `l` (the plant's forward dynamics is the batched ABA on one lane,
//! whose lanes do not depend on the batch width, see
//! [`nac_multibody::batch`], and the integrators and friction here repeat
//! the plant's arithmetic lane by lane). [`simulate_batch`] runs the scalar
//! simulator's own control-tick code for every lane, except that the
//! controllers' Slotine-Li torques and signals come from one call of the
//! batched kernel (`SlotineLiBatch`), of which each controller's own
//! computation is the one-lane case. So every trial's [`SimOutcome`] equals
//! what [`simulate`](crate::simulate) gives it, whatever `K` and whatever
//! the other lanes do.

use crate::ControlError;
use crate::controller::AdaptiveController;
use crate::plant::{Integrator, Plant, PlantFriction};
use crate::simulate::{Episode, SimConfig, SimOutcome, TickStart, substeps};
use crate::trajectory::Reference;
use nac_multibody::batch::{BatchData, BatchModel, Lane, LaneMask, SlotineLiBatch, aba_batch};
use nac_multibody::{DynamicsError, saturating_tanh};
use std::borrow::Cow;
use std::time::Instant;

/// The true robots of `K` trials: one mechanism, each lane with its own
/// inertial and joint parameters (payload, armature, friction) and state,
/// stepped together. States are stored structure-of-arrays: `q[j].0[l]` is
/// joint `j` of lane `l`. Steps allocate nothing.
///
/// Supports everything [`Plant::step`] does: both integrators, armature,
/// and the plant's friction law per lane. (Torque saturation acts on the
/// torque before it reaches the plant, at the control tick, and stays with
/// the per-trial [`Plant`]s in [`simulate_batch`].)
#[derive(Debug)]
pub struct BatchPlant<const K: usize> {
    model: BatchModel<K>,
    data: BatchData<K>,
    integrator: Integrator,
    friction: [PlantFriction; K],
    has_friction: [bool; K],
    /// Each lane's `v_eps` (1 where the lane has no friction).
    sign_velocity: Lane<K>,
    fv: Vec<Lane<K>>,
    fc: Vec<Lane<K>>,
    lanes: usize,
    q: Vec<Lane<K>>,
    qd: Vec<Lane<K>>,
    tau: Vec<Lane<K>>,
    net: Vec<Lane<K>>,
    k_q: [Vec<Lane<K>>; 4],
    k_v: [Vec<Lane<K>>; 4],
    q_tmp: Vec<Lane<K>>,
    v_tmp: Vec<Lane<K>>,
    errors: [Option<DynamicsError>; K],
}

impl<const K: usize> BatchPlant<K> {
    /// The batch of the plants `plants` (1 to `K`, one robot structure, one
    /// integrator), each lane starting from its plant's state and friction
    /// law; lanes past `plants.len()` are unused copies of the first.
    ///
    /// # Errors
    /// [`ControlError::Batch`] if the plants do not fit one batch;
    /// [`ControlError::InvalidSetting`] if their integrators differ.
    pub fn new(plants: &[&Plant]) -> Result<Self, ControlError> {
        let models: Vec<_> = plants.iter().map(|p| p.model().clone()).collect();
        let model = BatchModel::<K>::new(&models)?;
        let integrator = plants[0].integrator();
        if plants.iter().any(|p| p.integrator() != integrator) {
            return Err(ControlError::InvalidSetting {
                what: "integrators of a batch",
                value: plants.len() as f64,
                why: "the trials of one batch must use the same integrator",
            });
        }
        let n = model.nv();
        let z = || vec![Lane::splat(0.0); n];
        let mut out = Self {
            data: BatchData::new(&model),
            model,
            integrator,
            friction: [PlantFriction::default(); K],
            has_friction: [false; K],
            sign_velocity: Lane::splat(1.0),
            fv: z(),
            fc: z(),
            lanes: plants.len(),
            q: z(),
            qd: z(),
            tau: z(),
            net: z(),
            k_q: [z(), z(), z(), z()],
            k_v: [z(), z(), z(), z()],
            q_tmp: z(),
            v_tmp: z(),
            errors: std::array::from_fn(|_| None),
        };
        for (l, p) in plants.iter().enumerate() {
            out.load_joints_and_state(l, p);
        }
        Ok(out)
    }

    /// Puts `plant` into lane `l` in place of what it held: its inertial
    /// and joint parameters, friction law and state (the torque is zero
    /// until [`BatchPlant::set_torque`]). So a batch can take trial after
    /// trial without allocating; the lane then steps as `plant` would.
    ///
    /// # Errors
    /// [`ControlError::Batch`] for a lane past `K` or a plant of another
    /// structure, [`ControlError::InvalidSetting`] for another integrator
    /// (the lane is then unchanged).
    pub fn load(&mut self, l: usize, plant: &Plant) -> Result<(), ControlError> {
        if plant.integrator() != self.integrator {
            return Err(ControlError::InvalidSetting {
                what: "integrator of a batch lane",
                value: l as f64,
                why: "every lane of a batch uses the batch's integrator",
            });
        }
        self.model.set_lane(l, plant.model())?;
        self.load_joints_and_state(l, plant);
        self.errors[l] = None;
        for t in &mut self.tau {
            t.0[l] = 0.0;
        }
        Ok(())
    }

    /// Lane `l`'s friction law, joint friction parameters and state from `p`.
    fn load_joints_and_state(&mut self, l: usize, p: &Plant) {
        self.friction[l] = *p.friction();
        self.has_friction[l] = p.has_friction();
        self.sign_velocity.0[l] = if p.has_friction() { p.friction().sign_velocity } else { 1.0 };
        for j in 0..self.nv() {
            let jp = p.model().joint_params(j);
            self.fv[j].0[l] = jp.viscous;
            self.fc[j].0[l] = jp.coulomb;
        }
        self.set_state(l, p.q(), p.qd());
    }

    /// The number of plants given to [`BatchPlant::new`] (the lanes
    /// [`BatchPlant::load`] fills are not counted).
    pub fn lanes(&self) -> usize {
        self.lanes
    }

    /// Number of joints.
    pub fn nv(&self) -> usize {
        self.model.nv()
    }

    /// The integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Sets lane `l`'s state (lengths must be `nv`).
    ///
    /// # Panics
    /// If `l >= K` (or a slice is shorter than `nv`).
    pub fn set_state(&mut self, l: usize, q: &[f64], qd: &[f64]) {
        assert!(l < K, "lane {l} of a batch of {K}");
        for j in 0..self.nv() {
            self.q[j].0[l] = q[j];
            self.qd[j].0[l] = qd[j];
        }
    }

    /// Lane `l`'s state, into `q` and `qd`.
    ///
    /// # Panics
    /// If `l >= K` (or a slice is shorter than `nv`).
    pub fn state(&self, l: usize, q: &mut [f64], qd: &mut [f64]) {
        assert!(l < K, "lane {l} of a batch of {K}");
        for j in 0..self.nv() {
            q[j] = self.q[j].0[l];
            qd[j] = self.qd[j].0[l];
        }
    }

    /// Sets the torque lane `l` holds over the next steps.
    ///
    /// # Panics
    /// If `l >= K` (or a slice is shorter than `nv`).
    pub fn set_torque(&mut self, l: usize, u: &[f64]) {
        assert!(l < K, "lane {l} of a batch of {K}");
        for j in 0..self.nv() {
            self.tau[j].0[l] = u[j];
        }
    }

    /// Takes lane `l` out of the computation's way: state and torque zero.
    /// The lane is still computed (lanes cannot be skipped), on values that
    /// cannot overflow, and whatever it then computes never reaches the
    /// other lanes.
    ///
    /// # Panics
    /// If `l >= K`.
    pub fn freeze(&mut self, l: usize) {
        assert!(l < K, "lane {l} of a batch of {K}");
        for j in 0..self.nv() {
            self.q[j].0[l] = 0.0;
            self.qd[j].0[l] = 0.0;
            self.tau[j].0[l] = 0.0;
        }
    }

    /// The error [`Plant::step`] would have returned for lane `l` in the
    /// last [`BatchPlant::step`], if any.
    pub fn lane_error(&self, l: usize) -> Option<&DynamicsError> {
        self.errors.get(l).and_then(Option::as_ref)
    }

    /// `FD(q, qd, u - tau_f(qd))` at the state or the RK4 stage state, lane
    /// by lane as `Plant::forward`; failures are recorded per lane (the
    /// first of the step).
    fn forward(&mut self, tmp: bool, failed: &mut LaneMask) {
        let n = self.nv();
        let (q, qd) = if tmp { (&self.q_tmp, &self.v_tmp) } else { (&self.q, &self.qd) };
        let any_friction = self.has_friction.iter().any(|&f| f);
        if any_friction {
            // Without a Stribeck effect in any lane, the lanes' friction
            // torques as lane vectors; else lane by lane.
            let stribeck = (0..K).any(|l| self.has_friction[l] && self.friction[l].stiction_ratio != 1.0);
            if stribeck {
                for j in 0..n {
                    for l in 0..K {
                        let u = self.tau[j].0[l];
                        self.net[j].0[l] = if self.has_friction[l] {
                            u - self.friction[l].torque(self.fv[j].0[l], self.fc[j].0[l], qd[j].0[l])
                        } else {
                            u
                        };
                    }
                }
            } else {
                let op = NetTorques {
                    qd,
                    tau: &self.tau,
                    fv: &self.fv,
                    fc: &self.fc,
                    sign_velocity: self.sign_velocity,
                    has_friction: self.has_friction,
                    net: &mut self.net,
                };
                nac_multibody::batch::dispatch::<K, _>(op);
            }
        }
        let tau = if any_friction { &self.net } else { &self.tau };
        let (_, bad) = aba_batch(&self.model, &mut self.data, q, qd, tau).expect("batch buffers sized for the model");
        if !bad.is_empty() {
            for l in 0..K {
                if bad.contains(l) && !failed.contains(l) {
                    self.errors[l] = self.data.lane_error(l);
                    *failed = failed.with(l);
                }
            }
        }
    }

    /// Advances every lane by `dt` with its torque held, as [`Plant::step`]
    /// does for one trial. Returns the lanes whose dynamics failed (their
    /// errors in [`BatchPlant::lane_error`]); as with [`Plant::step`], their
    /// states are left where the step started.
    pub fn step(&mut self, dt: f64) -> LaneMask {
        let n = self.nv();
        // The last step's errors, if any (rare: a scan, not a write per lane).
        if self.errors.iter().any(Option::is_some) {
            self.errors = std::array::from_fn(|_| None);
        }
        let mut failed = LaneMask::NONE;
        let dt_l = Lane::splat(dt);
        // Both integrators evaluate the dynamics first and change the state
        // only at the end, so a failed lane is simply not advanced.
        match self.integrator {
            Integrator::SemiImplicitEuler => {
                self.forward(false, &mut failed);
                let update =
                    SemiImplicitEuler { q: &mut self.q, qd: &mut self.qd, qdd: self.data.qdd(), dt: dt_l, failed };
                nac_multibody::batch::dispatch::<K, _>(update);
            }
            Integrator::Rk4 => {
                let half = Lane::splat(0.5 * dt);
                for stage in 0..4 {
                    if stage > 0 {
                        let s = if stage == 3 { dt_l } else { half };
                        for i in 0..n {
                            self.q_tmp[i] = self.q[i] + s * self.k_q[stage - 1][i];
                            self.v_tmp[i] = self.qd[i] + s * self.k_v[stage - 1][i];
                        }
                    }
                    self.forward(stage > 0, &mut failed);
                    self.k_v[stage].copy_from_slice(self.data.qdd());
                    let vs = if stage == 0 { &self.qd } else { &self.v_tmp };
                    self.k_q[stage].copy_from_slice(vs);
                }
                let w = Lane::splat(dt / 6.0);
                let two = Lane::splat(2.0);
                for i in 0..n {
                    let (kq, kv) = (&self.k_q, &self.k_v);
                    let q = self.q[i] + w * (kq[0][i] + two * kq[1][i] + two * kq[2][i] + kq[3][i]);
                    let qd = self.qd[i] + w * (kv[0][i] + two * kv[1][i] + two * kv[2][i] + kv[3][i]);
                    for l in 0..K {
                        if !failed.contains(l) {
                            self.q[i].0[l] = q.0[l];
                            self.qd[i].0[l] = qd.0[l];
                        }
                    }
                }
            }
        }
        failed
    }
}

/// `u - tau_f(qd)` of every lane whose plant has friction (`u` elsewhere),
/// with no Stribeck effect in any lane: [`PlantFriction::torque`]'s
/// operations as lane vectors, `fv qd + fc s(qd / v_eps)`, the smooth sign
/// lane by lane by the plant's own [`nac_multibody::saturating_tanh`], so
/// the same bits as the plant's.
struct NetTorques<'a, const K: usize> {
    qd: &'a [Lane<K>],
    tau: &'a [Lane<K>],
    fv: &'a [Lane<K>],
    fc: &'a [Lane<K>],
    sign_velocity: Lane<K>,
    has_friction: [bool; K],
    net: &'a mut [Lane<K>],
}

impl<const K: usize> pulp::WithSimd for NetTorques<'_, K> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Self { qd, tau, fv, fc, sign_velocity, has_friction, net } = self;
        for ((((net, &qd), &u), &fv), &fc) in net.iter_mut().zip(qd).zip(tau).zip(fv).zip(fc) {
            let x = qd / sign_velocity;
            let sign = x.map(saturating_tanh);
            let torque = fv * qd + fc * sign;
            let with = u - torque;
            for l in 0..K {
                net.0[l] = if has_friction[l] { with.0[l] } else { u.0[l] };
            }
        }
    }
}

/// The semi-implicit Euler update `qd += dt qdd`, `q += dt qd` of every lane
/// but the failed ones, vectorised under the batch's dispatch (Rust never
/// fuses the multiply and the add, so the bits are [`Plant::step`]'s).
struct SemiImplicitEuler<'a, const K: usize> {
    q: &'a mut [Lane<K>],
    qd: &'a mut [Lane<K>],
    qdd: &'a [Lane<K>],
    dt: Lane<K>,
    failed: LaneMask,
}

impl<const K: usize> pulp::WithSimd for SemiImplicitEuler<'_, K> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Self { q, qd, qdd, dt, failed } = self;
        if failed.is_empty() {
            for ((q, qd), qdd) in q.iter_mut().zip(qd.iter_mut()).zip(qdd) {
                *qd += dt * *qdd;
                *q += dt * *qd;
            }
            return;
        }
        for ((q, qd), qdd) in q.iter_mut().zip(qd.iter_mut()).zip(qdd) {
            for l in (0..K).filter(|&l| !failed.contains(l)) {
                qd.0[l] += dt.0[l] * qdd.0[l];
                q.0[l] += dt.0[l] * qd.0[l];
            }
        }
    }
}

/// One closed loop to simulate, owned: what [`simulate`](crate::simulate)
/// takes by reference.
#[derive(Clone, Debug)]
pub struct ClosedLoop {
    /// The true robot.
    pub plant: Plant,
    /// The controller with its estimate.
    pub controller: AdaptiveController,
    /// The reference to track.
    pub reference: Reference,
    /// Rates, integrator, realism and recording.
    pub config: SimConfig,
}

/// A closed loop run to its end by [`simulate_stream`]: its outcome, and
/// its plant and controller as the run left them (as after
/// [`simulate`](crate::simulate)).
#[derive(Debug)]
pub struct FinishedLoop {
    /// The outcome, number for number what `simulate` gives the loop.
    pub outcome: SimOutcome,
    /// The plant at the run's last state.
    pub plant: Plant,
    /// The controller with its final estimate.
    pub controller: AdaptiveController,
}

/// Runs the closed loops of up to `K` trials together: trial `l` is
/// `plants[l]`, `controllers[l]`, `references[l]` and `configs[l]`, exactly
/// as [`simulate`](crate::simulate) would run it alone, and its outcome is
/// identical to that of `simulate` (every number, bit for bit).
///
/// This is [`simulate_stream`] over a fixed set of trials, after checking
/// that they can share one batch: see there for how a batch steps. The
/// trials may differ in their true parameters, controllers, references,
/// sensing, delay, torque limits and divergence bound, but must share the
/// robot's structure, the integrator and the plant and control rates.
/// Afterwards each `plants[l]` holds its trial's last state and each
/// `controllers[l]` its final estimate, as after `simulate`.
///
/// # Errors
/// As [`simulate`](crate::simulate) for any trial's settings (the first
/// failing trial's error, after the others have run; the plants and
/// controllers are then left as given); [`ControlError::Batch`] or
/// [`ControlError::InvalidSetting`] if the trials cannot share a batch
/// (more than `K`, none, another structure, another integrator or rate) or
/// the slices' lengths differ.
pub fn simulate_batch<const K: usize>(
    plants: &mut [Plant],
    controllers: &mut [AdaptiveController],
    references: &[Reference],
    configs: &[SimConfig],
) -> Result<Vec<SimOutcome>, ControlError> {
    let lanes = plants.len();
    if controllers.len() != lanes || references.len() != lanes || configs.len() != lanes {
        return Err(ControlError::InvalidSetting {
            what: "batch: trials given",
            value: lanes as f64,
            why: "there must be as many controllers, references and configurations as plants",
        });
    }
    if lanes == 0 {
        return Ok(Vec::new());
    }
    let rates = substeps(&configs[0])?;
    for c in configs {
        if substeps(c)? != rates || c.integrator != configs[0].integrator {
            return Err(ControlError::InvalidSetting {
                what: "batch: plant rate",
                value: c.plant_rate,
                why: "the trials of one batch must share the plant and control rates and the integrator",
            });
        }
    }
    // The same checks of structure and integrator as the stream's first batch.
    BatchPlant::<K>::new(&plants.iter().collect::<Vec<_>>())?;
    let mut pending = (0..lanes).map(|l| {
        let (plant, controller) = (plants[l].clone(), controllers[l].clone());
        (l, ClosedLoop { plant, controller, reference: references[l].clone(), config: configs[l].clone() })
    });
    let mut finished: Vec<Option<Result<FinishedLoop, ControlError>>> = (0..lanes).map(|_| None).collect();
    stream::<K>(&mut || pending.next(), &mut |l, result| finished[l] = Some(result));
    // All or nothing: on an error the plants and controllers stay as given.
    let finished = finished
        .into_iter()
        .map(|r| r.expect("every loop given to the stream comes back"))
        .collect::<Result<Vec<_>, _>>()?;
    let mut outcomes = Vec::with_capacity(lanes);
    for (l, f) in finished.into_iter().enumerate() {
        plants[l] = f.plant;
        controllers[l] = f.controller;
        outcomes.push(f.outcome);
    }
    Ok(outcomes)
}

/// Runs every closed loop `next` hands out, `width` at a time in the lanes
/// of one batched plant (`width` one of [`LANE_WIDTHS`]), and hands each
/// one back to `done` with the tag it came with as soon as it ends. An
/// empty lane asks `next` for a loop at every control tick: a lane whose
/// loop ends before its controller runs takes the next loop in the same
/// tick, one whose loop ends after it at the next tick, so the lanes stay
/// busy however unequal the loops' lengths. The stream returns when every
/// lane is empty and `next` gives nothing (`next` may give nothing for a
/// while and loops again later, for example to keep the caller's buffer of
/// finished loops short; the lanes it leaves empty meanwhile idle).
///
/// At each control tick every loop's own control-tick code runs on its
/// lane's state (checks, measurement, the controller's errors and
/// reference signals), then the Slotine-Li torques and adaptation signals
/// of all lanes in one batched call, then the rest of each tick
/// (adaptation, delay, saturation, metrics); then the batched plant takes
/// the plant steps of all lanes at once. Each loop's outcome is identical,
/// bit for bit, to what [`simulate`](crate::simulate) gives it alone,
/// whatever the width and whatever the other lanes hold.
///
/// The first loop handed out whose batch can be built (valid rates) fixes
/// the batch's robot structure, rates and integrator for the whole
/// stream; a loop that does not share them runs on the scalar plant
/// ([`simulate`](crate::simulate)) when it comes, while the lanes wait, so
/// every loop is run (a stream is meant for loops of one shape: after an
/// odd first loop, all the others run alone). An error of a
/// loop's settings (as `simulate` would return it) is handed to `done` in
/// its place. Each outcome's `wall_seconds` is the time its lane held it
/// divided by the width.
///
/// `next` and `done` are called between control ticks; everything that
/// runs per tick is compiled here, in this crate.
///
/// # Errors
/// [`ControlError::InvalidSetting`] for a width that is not one of
/// [`LANE_WIDTHS`] (then no loop is taken).
pub fn simulate_stream(
    width: usize,
    next: &mut dyn FnMut() -> Option<(usize, ClosedLoop)>,
    done: &mut dyn FnMut(usize, Result<FinishedLoop, ControlError>),
) -> Result<(), ControlError> {
    match width {
        4 => stream::<4>(next, done),
        8 => stream::<8>(next, done),
        other => return Err(unsupported_width(other)),
    }
    Ok(())
}

/// The loop in lane `l` of a stream, with its run so far.
struct Occupant {
    tag: usize,
    plant: Plant,
    controller: AdaptiveController,
    run: Episode<'static>,
    /// The control tick to run next.
    k: usize,
    since: Instant,
}

/// The batch of a stream: the plant, the controllers' Slotine-Li kernel,
/// the rates, and the loop in each lane.
struct Lanes<const K: usize> {
    plant: BatchPlant<K>,
    slotine: ControllerBatch<K>,
    rates: (usize, f64),
    occupants: [Option<Occupant>; K],
}

impl<const K: usize> Lanes<K> {
    /// The batch shaped by `first` (its structure, rates and integrator).
    fn new(first: &ClosedLoop) -> Result<Self, ControlError> {
        let mut plant = BatchPlant::<K>::new(&[&first.plant])?;
        for l in 0..K {
            plant.freeze(l);
        }
        Ok(Self {
            plant,
            slotine: ControllerBatch::new(&first.controller)?,
            rates: substeps(&first.config)?,
            occupants: std::array::from_fn(|_| None),
        })
    }

    /// Whether `lp` can take a lane of this batch.
    fn fits(&self, lp: &ClosedLoop) -> bool {
        substeps(&lp.config).is_ok_and(|r| r == self.rates)
            && lp.config.integrator == self.plant.integrator()
            && lp.plant.integrator() == self.plant.integrator()
            && self.plant.model.fits(lp.plant.model())
    }

    /// Starts `lp` in the empty lane `l`, or, if it cannot start there,
    /// runs it on the scalar plant or reports its error.
    fn admit(
        &mut self,
        l: usize,
        tag: usize,
        lp: ClosedLoop,
        done: &mut dyn FnMut(usize, Result<FinishedLoop, ControlError>),
    ) {
        if !self.fits(&lp) {
            done(tag, run_alone(lp));
            return;
        }
        let ClosedLoop { mut plant, controller, reference, config } = lp;
        let run = match Episode::new(&mut plant, &controller, Cow::Owned(reference), Cow::Owned(config)) {
            Ok(run) => run,
            Err(e) => {
                done(tag, Err(e));
                return;
            }
        };
        self.plant.load(l, &plant).expect("a loop that fits has the batch's structure");
        self.slotine.fits[l] = self.slotine.model.fits(controller.estimate());
        self.occupants[l] = Some(Occupant { tag, plant, controller, run, k: 0, since: Instant::now() });
    }

    /// Lane `l`'s loop has ended: hands it to `done` and frees the lane.
    fn release(&mut self, l: usize, done: &mut dyn FnMut(usize, Result<FinishedLoop, ControlError>)) {
        let Some(Occupant { tag, plant, controller, run, since, .. }) = self.occupants[l].take() else {
            return;
        };
        self.plant.freeze(l);
        let outcome = run.finish(&plant, &controller, since.elapsed().as_secs_f64() / K as f64);
        done(tag, Ok(FinishedLoop { outcome, plant, controller }));
    }
}

/// `lp` on the scalar plant.
fn run_alone(mut lp: ClosedLoop) -> Result<FinishedLoop, ControlError> {
    let outcome = crate::simulate(&mut lp.plant, &mut lp.controller, &lp.reference, &lp.config)?;
    Ok(FinishedLoop { outcome, plant: lp.plant, controller: lp.controller })
}

/// [`simulate_stream`] at width `K`.
fn stream<const K: usize>(
    next: &mut dyn FnMut() -> Option<(usize, ClosedLoop)>,
    done: &mut dyn FnMut(usize, Result<FinishedLoop, ControlError>),
) {
    // The first loop that can shape a batch does; before it (and all of
    // them, should none be able to), loops run alone.
    let mut batch = loop {
        let Some((tag, lp)) = next() else {
            return;
        };
        match Lanes::<K>::new(&lp) {
            Ok(mut b) => {
                b.admit(0, tag, lp, done);
                break b;
            }
            Err(_) => done(tag, run_alone(lp)),
        }
    };
    let n = batch.plant.nv();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let mut ticks: [Option<(TickStart, LaneTick)>; K] = std::array::from_fn(|_| None);
    loop {
        // Each lane's tick up to its controller's Slotine-Li torque, which
        // is left to one batched call for all of them; an empty lane takes
        // the next loop first, a lane whose loop ends here the one after.
        for l in 0..K {
            ticks[l] = None;
            loop {
                if batch.occupants[l].is_none() {
                    let Some((tag, lp)) = next() else {
                        break;
                    };
                    batch.admit(l, tag, lp, done);
                    continue;
                }
                let o = batch.occupants[l].as_mut().expect("the lane is taken");
                // The plant holds the lane's state, as `simulate`'s does at
                // this point (also when the reference has ended).
                batch.plant.state(l, &mut q, &mut qd);
                o.plant.set_state(&q, &qd);
                let start = if o.k < o.run.ticks { o.run.tick_begin(o.k, &mut o.plant, &o.controller) } else { None };
                let Some(start) = start else {
                    batch.release(l, done);
                    continue;
                };
                let (mq, mqd) = o.run.measured(&o.plant);
                let (qdd, desired) = o.run.controller_inputs();
                let lane = match o.controller.begin(mq, mqd, qdd, desired) {
                    Err(e) => LaneTick::Failed(Box::new(e)),
                    Ok(false) => LaneTick::Computed,
                    Ok(true) if batch.slotine.fits[l] => {
                        batch.slotine.load(l, &o.controller, mq, mqd);
                        LaneTick::Batched
                    }
                    Ok(true) => LaneTick::Own,
                };
                ticks[l] = Some((start, lane));
                break;
            }
        }
        if batch.occupants.iter().all(Option::is_none) {
            return;
        }
        if ticks.iter().flatten().any(|(_, lane)| matches!(lane, LaneTick::Batched)) {
            batch.slotine.compute();
        }
        // The rest of each tick.
        for l in 0..K {
            let Some((start, lane)) = ticks[l].take() else {
                continue;
            };
            let o = batch.occupants[l].as_mut().expect("a lane that ticked is taken");
            let (mq, mqd) = o.run.measured(&o.plant);
            let c = &mut o.controller;
            let outcome = match lane {
                LaneTick::Failed(e) => Err(*e),
                LaneTick::Computed => c.complete(mq, mqd),
                LaneTick::Own => c.run_slotine_li(mq, mqd).and_then(|()| c.complete(mq, mqd)),
                LaneTick::Batched => {
                    batch.slotine.store(l, c);
                    c.complete(mq, mqd)
                }
            };
            if o.run.tick_end(o.k, &mut o.plant, start, outcome) {
                batch.plant.set_torque(l, &o.run.held);
            } else {
                batch.release(l, done);
            }
        }
        let (substeps, dt_plant) = batch.rates;
        for _ in 0..substeps {
            let failed = batch.plant.step(dt_plant);
            if failed.is_empty() {
                continue;
            }
            for l in 0..K {
                let Some(o) = batch.occupants[l].as_mut().filter(|_| failed.contains(l)) else {
                    continue;
                };
                let e = batch.plant.lane_error(l).cloned().expect("a failed lane has its error");
                // The state the failing step started from, as a scalar plant keeps it.
                batch.plant.state(l, &mut q, &mut qd);
                o.plant.set_state(&q, &qd);
                o.run.plant_failed(o.k, &e, &o.plant);
                batch.release(l, done);
            }
        }
        for o in batch.occupants.iter_mut().flatten() {
            o.k += 1;
        }
    }
}

/// The error for a width [`simulate_lanes`] and [`simulate_stream`] are
/// not compiled for.
fn unsupported_width(width: usize) -> ControlError {
    ControlError::InvalidSetting {
        what: "batch width",
        value: width as f64,
        why: "the batched simulator is compiled for the widths in LANE_WIDTHS (4 and 8); simulate_batch takes any",
    }
}

/// The batch widths [`simulate_lanes`] is compiled for: 4 (one AVX2
/// register of doubles) and 8 (one AVX-512 register), the widths the
/// sweeps use.
pub const LANE_WIDTHS: [usize; 2] = [4, 8];

/// [`simulate_batch`] at a width chosen at run time, one of
/// [`LANE_WIDTHS`]; the same outcomes, bit for bit.
///
/// Unlike the generic [`simulate_batch`], which every crate that calls it
/// compiles again for its own widths (at that crate's optimisation level),
/// this function and the batched kernels under it are compiled once, here.
/// So a crate that only sets trials up and reads their outcomes (the
/// experiments, the Python bindings) can call it and be compiled quickly,
/// or without optimisation, and still step its trials at full speed.
///
/// # Errors
/// As [`simulate_batch`]; [`ControlError::InvalidSetting`] for a width
/// that is not one of [`LANE_WIDTHS`].
pub fn simulate_lanes(
    width: usize,
    plants: &mut [Plant],
    controllers: &mut [AdaptiveController],
    references: &[Reference],
    configs: &[SimConfig],
) -> Result<Vec<SimOutcome>, ControlError> {
    match width {
        4 => simulate_batch::<4>(plants, controllers, references, configs),
        8 => simulate_batch::<8>(plants, controllers, references, configs),
        other => Err(unsupported_width(other)),
    }
}

/// Where a lane's control tick stands between its two halves.
enum LaneTick {
    /// The controller failed in its first half (boxed: a rare case should
    /// not make every lane's entry large).
    Failed(Box<ControlError>),
    /// The torque is computed (computed-torque control).
    Computed,
    /// The Slotine-Li torque is in the batch.
    Batched,
    /// The Slotine-Li torque is to be computed on the controller's own
    /// kernel (its estimate does not share the batch's structure).
    Own,
}

/// The Slotine-Li torques and adaptation signals of the `K` controllers of
/// a batch in one call of the batched kernel. A lane gives the same bits as
/// the controller's own one-lane kernel, so batching the controllers
/// changes no number.
struct ControllerBatch<const K: usize> {
    model: BatchModel<K>,
    work: SlotineLiBatch<K>,
    /// Whether lane `l`'s controller's estimate has the batch's structure.
    fits: [bool; K],
    /// `q`, `qd`, `v`, `a`, `r` as lane vectors.
    inputs: [Vec<Lane<K>>; 5],
}

impl<const K: usize> ControllerBatch<K> {
    /// The kernel for estimates of `first`'s structure (no lane fits yet).
    fn new(first: &AdaptiveController) -> Result<Self, ControlError> {
        let model = BatchModel::<K>::new(std::slice::from_ref(first.estimate()))?;
        let n = model.nv();
        Ok(Self {
            work: SlotineLiBatch::new(&model),
            model,
            fits: [false; K],
            inputs: std::array::from_fn(|_| vec![Lane::splat(0.0); n]),
        })
    }

    /// Lane `l` takes controller `c`'s estimate and pending inputs, with the
    /// measured state `q`, `qd`.
    fn load(&mut self, l: usize, c: &AdaptiveController, q: &[f64], qd: &[f64]) {
        assert!(l < K, "lane {l} of a batch of {K}");
        let (estimate, v, a, r) = c.slotine_li_inputs();
        self.work.set_lane(l, estimate);
        for (lane, x) in self.inputs.iter_mut().zip([q, qd, v, a, r]) {
            for (dst, src) in lane.iter_mut().zip(x) {
                dst.0[l] = *src;
            }
        }
    }

    fn compute(&mut self) {
        let [q, qd, v, a, r] = &self.inputs;
        self.work.compute(&self.model, q, qd, v, a, r).expect("batch buffers sized for the model");
    }

    /// Lane `l`'s torque and `b` into controller `c`.
    fn store(&self, l: usize, c: &mut AdaptiveController) {
        assert!(l < K, "lane {l} of a batch of {K}");
        let (u, b) = c.slotine_li_outputs();
        for (dst, src) in u.iter_mut().zip(self.work.tau()) {
            *dst = src.0[l];
        }
        for (i, block) in b.chunks_exact_mut(10).enumerate() {
            for (dst, src) in block.iter_mut().zip(self.work.b(i)) {
                *dst = src.0[l];
            }
        }
    }
}
