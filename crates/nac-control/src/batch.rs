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
use nac_multibody::DynamicsError;
use nac_multibody::batch::{BatchData, BatchModel, Lane, LaneMask, SlotineLiBatch, aba_batch};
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
            out.friction[l] = *p.friction();
            out.has_friction[l] = p.has_friction();
            for j in 0..n {
                let jp = p.model().joint_params(j);
                out.fv[j].0[l] = jp.viscous;
                out.fc[j].0[l] = jp.coulomb;
            }
            out.set_state(l, p.q(), p.qd());
        }
        Ok(out)
    }

    /// Lanes in use (the number of plants given to [`BatchPlant::new`]).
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
    pub fn set_state(&mut self, l: usize, q: &[f64], qd: &[f64]) {
        for j in 0..self.nv() {
            self.q[j].0[l] = q[j];
            self.qd[j].0[l] = qd[j];
        }
    }

    /// Lane `l`'s state, into `q` and `qd`.
    pub fn state(&self, l: usize, q: &mut [f64], qd: &mut [f64]) {
        for j in 0..self.nv() {
            q[j] = self.q[j].0[l];
            qd[j] = self.qd[j].0[l];
        }
    }

    /// Sets the torque lane `l` holds over the next steps.
    pub fn set_torque(&mut self, l: usize, u: &[f64]) {
        for j in 0..self.nv() {
            self.tau[j].0[l] = u[j];
        }
    }

    /// Takes lane `l` out of the computation's way: state and torque zero.
    /// The lane is still computed (lanes cannot be skipped), on values that
    /// cannot overflow, and whatever it then computes never reaches the
    /// other lanes.
    pub fn freeze(&mut self, l: usize) {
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

/// Runs the closed loops of up to `K` trials together: trial `l` is
/// `plants[l]`, `controllers[l]`, `references[l]` and `configs[l]`, exactly
/// as [`simulate`](crate::simulate) would run it alone, and its outcome is
/// identical to that of `simulate` (every number, bit for bit).
///
/// At each control tick every running trial's own control-tick code runs
/// on its lane's state (checks, measurement, the controller's errors and
/// reference signals), then the Slotine-Li torques and adaptation signals
/// of all lanes in one batched call, then the rest of each tick
/// (adaptation, delay, saturation, metrics); then the batched plant takes
/// the plant steps of all lanes at once. A trial that diverges, fails or
/// reaches the end of its reference drops out (its lane is frozen) while the
/// others go on. Afterwards each `plants[l]` holds its trial's last state,
/// as after `simulate`.
///
/// The trials may differ in their true parameters, controllers, references,
/// sensing, delay, torque limits and divergence bound, but must share the
/// robot's structure, the integrator and the plant and control rates.
/// Each outcome's `wall_seconds` is the batch's wall time divided by the
/// number of trials.
///
/// # Errors
/// As [`simulate`](crate::simulate) for any trial's settings;
/// [`ControlError::Batch`] or [`ControlError::InvalidSetting`] if the trials
/// cannot share a batch (more than `K`, none, another structure, another
/// integrator or rate) or the slices' lengths differ.
pub fn simulate_batch<const K: usize>(
    plants: &mut [Plant],
    controllers: &mut [AdaptiveController],
    references: &[Reference],
    configs: &[SimConfig],
) -> Result<Vec<SimOutcome>, ControlError> {
    let start = Instant::now();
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
    let mut runs = Vec::with_capacity(lanes);
    for l in 0..lanes {
        runs.push(Episode::new(&mut plants[l], &controllers[l], &references[l], &configs[l])?);
    }
    let refs: Vec<&Plant> = plants.iter().collect();
    let mut batch = BatchPlant::<K>::new(&refs)?;
    let (substeps, dt_plant) = rates;
    let n = batch.nv();
    let (mut q, mut qd) = (vec![0.0; n], vec![0.0; n]);
    let mut running: Vec<bool> = vec![true; lanes];
    for l in lanes..K {
        batch.freeze(l);
    }
    let max_ticks = runs.iter().map(|r| r.ticks).max().unwrap_or(0);
    let mut slotine = ControllerBatch::<K>::new(controllers)?;
    let mut ticks: Vec<Option<(TickStart, LaneTick)>> = (0..lanes).map(|_| None).collect();
    for k in 0..max_ticks {
        // Each running trial's tick up to its controller's Slotine-Li
        // torque, which is left to one batched call for all of them.
        for l in 0..lanes {
            ticks[l] = None;
            if !running[l] {
                continue;
            }
            // The plant holds the lane's state, as `simulate`'s does at
            // this point (also when the reference has ended).
            batch.state(l, &mut q, &mut qd);
            plants[l].set_state(&q, &qd);
            let start = if k < runs[l].ticks { runs[l].tick_begin(k, &mut plants[l], &controllers[l]) } else { None };
            let Some(start) = start else {
                running[l] = false;
                batch.freeze(l);
                continue;
            };
            let (mq, mqd) = runs[l].measured(&plants[l]);
            let (qdd, desired) = runs[l].controller_inputs();
            let lane = match controllers[l].begin(mq, mqd, qdd, desired) {
                Err(e) => LaneTick::Failed(Box::new(e)),
                Ok(false) => LaneTick::Computed,
                Ok(true) if slotine.fits[l] => {
                    slotine.load(l, &controllers[l], mq, mqd);
                    LaneTick::Batched
                }
                Ok(true) => LaneTick::Own,
            };
            ticks[l] = Some((start, lane));
        }
        if ticks.iter().flatten().any(|(_, lane)| matches!(lane, LaneTick::Batched)) {
            slotine.compute()?;
        }
        // The rest of each tick.
        for l in 0..lanes {
            let Some((start, lane)) = ticks[l].take() else {
                continue;
            };
            let (mq, mqd) = runs[l].measured(&plants[l]);
            let c = &mut controllers[l];
            let outcome = match lane {
                LaneTick::Failed(e) => Err(*e),
                LaneTick::Computed => c.complete(mq, mqd),
                LaneTick::Own => c.run_slotine_li(mq, mqd).and_then(|()| c.complete(mq, mqd)),
                LaneTick::Batched => {
                    slotine.store(l, c);
                    c.complete(mq, mqd)
                }
            };
            if runs[l].tick_end(k, &mut plants[l], start, outcome) {
                batch.set_torque(l, &runs[l].held);
            } else {
                running[l] = false;
                batch.freeze(l);
            }
        }
        if !running.iter().any(|&r| r) {
            break;
        }
        for _ in 0..substeps {
            let failed = batch.step(dt_plant);
            if failed.is_empty() {
                continue;
            }
            for l in 0..lanes {
                if running[l] && failed.contains(l) {
                    let e = batch.lane_error(l).cloned().expect("a failed lane has its error");
                    // The state the failing step started from, as a scalar plant keeps it.
                    batch.state(l, &mut q, &mut qd);
                    plants[l].set_state(&q, &qd);
                    runs[l].plant_failed(k, &e, &plants[l]);
                    running[l] = false;
                }
            }
            for l in 0..lanes {
                if !running[l] {
                    batch.freeze(l);
                }
            }
        }
    }
    for l in (0..lanes).filter(|&l| running[l]) {
        batch.state(l, &mut q, &mut qd);
        plants[l].set_state(&q, &qd);
    }
    let wall = start.elapsed().as_secs_f64() / lanes as f64;
    Ok(runs.into_iter().enumerate().map(|(l, run)| run.finish(&plants[l], &controllers[l], wall)).collect())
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
        other => Err(ControlError::InvalidSetting {
            what: "batch width",
            value: other as f64,
            why: "simulate_lanes is compiled for the widths in LANE_WIDTHS (4 and 8); simulate_batch takes any",
        }),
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
    /// Whether controller `l`'s estimate has the batch's structure.
    fits: Vec<bool>,
    /// `q`, `qd`, `v`, `a`, `r` as lane vectors.
    inputs: [Vec<Lane<K>>; 5],
}

impl<const K: usize> ControllerBatch<K> {
    fn new(controllers: &[AdaptiveController]) -> Result<Self, ControlError> {
        let model = BatchModel::<K>::new(std::slice::from_ref(controllers[0].estimate()))?;
        let fits = controllers.iter().map(|c| model.fits(c.estimate())).collect();
        let n = model.nv();
        Ok(Self {
            work: SlotineLiBatch::new(&model),
            model,
            fits,
            inputs: std::array::from_fn(|_| vec![Lane::splat(0.0); n]),
        })
    }

    /// Lane `l` takes controller `c`'s estimate and pending inputs, with the
    /// measured state `q`, `qd`.
    fn load(&mut self, l: usize, c: &AdaptiveController, q: &[f64], qd: &[f64]) {
        let (estimate, v, a, r) = c.slotine_li_inputs();
        self.work.set_lane(l, estimate);
        for (lane, x) in self.inputs.iter_mut().zip([q, qd, v, a, r]) {
            for (dst, src) in lane.iter_mut().zip(x) {
                dst.0[l] = *src;
            }
        }
    }

    fn compute(&mut self) -> Result<(), ControlError> {
        let [q, qd, v, a, r] = &self.inputs;
        self.work.compute(&self.model, q, qd, v, a, r)?;
        Ok(())
    }

    /// Lane `l`'s torque and `b` into controller `c`.
    fn store(&self, l: usize, c: &mut AdaptiveController) {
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
