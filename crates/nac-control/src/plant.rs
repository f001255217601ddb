//! The simulated robot: the true model stepped in time by forward dynamics,
//! with the joint friction of the true model and, optionally, torque limits.
//!
//! # Friction in the plant
//! When the true model has joint friction (`Fv`, `Fc` of
//! [`nac_multibody::JointParams`], e.g. from URDF `<dynamics>`), every
//! evaluation of the dynamics subtracts
//!
//! $$ \tau_f = F_v \dot q + F_c \bigl(1 + (r_s - 1) e^{-(\dot q / v_s)^2}\bigr)
//!    \tanh(\dot q / v_\epsilon) $$
//!
//! from the applied torque ([`PlantFriction`]): viscous friction, a Coulomb
//! level that rises to the breakaway level `r_s Fc` at low speed (the
//! Stribeck effect, `r_s >= 1`, `v_s` the Stribeck velocity), and a smooth
//! sign of width `v_eps`. This is a smooth model, not a stiction-capable
//! one: near rest it acts as a steep viscous term of slope `r_s Fc / v_eps`,
//! so a joint creeps at very low speed instead of sticking. The slope is
//! what limits `v_eps` for an explicit integrator: the step must satisfy
//! about `dt r_s Fc / (v_eps M_jj) < 1`; the default `v_eps = 0.01 rad/s` is
//! far inside that bound for the WAM at 10 kHz (checked by
//! [`Plant::friction_stiffness`]).
//!
//! # Forward dynamics
//! The plant's forward dynamics is the batched articulated-body algorithm
//! with one lane ([`nac_multibody::batch::aba_batch`]), the kernel that
//! steps the trials of a sweep several at a time. A lane's numbers do not
//! depend on the batch width, so a trial gives the same bits here, in a
//! batch of any width ([`crate::BatchPlant`]) and from any thread. The
//! kernel agrees with the reference [`nac_multibody::aba`] to rounding
//! (tested to 1e-12 relative; seen below 2e-15); it is faster mainly
//! because it reads the joint's column of the articulated inertia instead
//! of multiplying by `S`, keeps `A` and `C` as symmetric blocks, uses fused
//! multiply-adds and computes the joints' sines and cosines as vectors.
//! The fused multiply-adds are single instructions on x86-64 with FMA
//! (x86-64-v3, found at run time); on an older x86 machine each one is a
//! call of libm's `fma` (glibc's is correctly rounded, so the numbers are
//! the same, but the plant is several times slower there).

use crate::ControlError;
use nac_multibody::batch::SingleLaneAba;
use nac_multibody::{Data, DynamicsError, Model, kinetic_energy, potential_energy, saturating_tanh};

/// Which state the dynamics are evaluated at.
#[derive(Clone, Copy)]
enum Src {
    State,
    Tmp,
}

/// How the plant's state is advanced over one plant step with the torque held.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Integrator {
    /// `qd += dt qdd(q, qd)`, then `q += dt qd` (first order, symplectic for
    /// separable systems; one ABA per step).
    SemiImplicitEuler,
    /// Classical fourth-order Runge-Kutta (four ABA per step).
    Rk4,
}

impl Integrator {
    /// A short name (`semi-implicit-euler`, `rk4`).
    pub fn name(self) -> &'static str {
        match self {
            Integrator::SemiImplicitEuler => "semi-implicit-euler",
            Integrator::Rk4 => "rk4",
        }
    }

    /// The integrator with this [`Integrator::name`].
    pub fn from_name(name: &str) -> Option<Self> {
        [Integrator::SemiImplicitEuler, Integrator::Rk4].into_iter().find(|i| i.name() == name)
    }
}

/// The smooth Coulomb-Stribeck friction law of the plant (module docs).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlantFriction {
    /// Width `v_eps` of the smooth sign `tanh(qd / v_eps)` (rad/s).
    pub sign_velocity: f64,
    /// Breakaway-to-Coulomb ratio `r_s >= 1` (1: no Stribeck effect).
    pub stiction_ratio: f64,
    /// Stribeck velocity `v_s` (rad/s).
    pub stribeck_velocity: f64,
}

impl Default for PlantFriction {
    /// `v_eps = 0.01 rad/s`, no Stribeck effect (`r_s = 1`), `v_s = 0.1 rad/s`.
    fn default() -> Self {
        Self { sign_velocity: 0.01, stiction_ratio: 1.0, stribeck_velocity: 0.1 }
    }
}

impl PlantFriction {
    /// Checks the parameters.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] for a non-positive width or Stribeck
    /// velocity, or a ratio below 1.
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |what, value, why| Err(ControlError::InvalidSetting { what, value, why });
        if !(self.sign_velocity.is_finite() && self.sign_velocity > 0.0) {
            return bad("plant friction sign velocity", self.sign_velocity, "must be finite and positive");
        }
        if !(self.stribeck_velocity.is_finite() && self.stribeck_velocity > 0.0) {
            return bad("plant Stribeck velocity", self.stribeck_velocity, "must be finite and positive");
        }
        if !(self.stiction_ratio.is_finite() && self.stiction_ratio >= 1.0) {
            return bad("plant stiction ratio", self.stiction_ratio, "must be finite and at least 1");
        }
        Ok(())
    }

    /// The friction torque of one joint with coefficients `fv`, `fc` at
    /// velocity `qd`.
    ///
    /// Evaluated at every substep of the plant, so two shortcuts with the
    /// formula's bits for parameters that pass [`PlantFriction::validate`]
    /// (as a [`Plant`]'s do): without a Stribeck effect (`r_s = 1`, the
    /// default) the level is `fc` (the formula's `fc (1 + 0 e^(-x^2))` is
    /// exactly that for a finite or infinite `qd`, and a NaN `qd` makes the
    /// torque NaN either way), and the smooth sign is
    /// [`nac_multibody::saturating_tanh`], which skips `tanh` where it is
    /// `+-1` (`|qd / v_eps| >= 20`, about 0.2 rad/s by default).
    #[inline]
    pub fn torque(&self, fv: f64, fc: f64, qd: f64) -> f64 {
        let level = if self.stiction_ratio == 1.0 {
            fc
        } else {
            let x = qd / self.stribeck_velocity;
            fc * (1.0 + (self.stiction_ratio - 1.0) * (-x * x).exp())
        };
        fv * qd + level * saturating_tanh(qd / self.sign_velocity)
    }
}

/// The true robot: its model (with the true `Phi`, payloads included), the
/// state `(q, qd)`, and an integrator. Steps allocate nothing.
#[derive(Clone, Debug)]
pub struct Plant {
    model: Model,
    data: Data,
    /// The forward dynamics (the batched kernel on one lane).
    fd: SingleLaneAba,
    /// The net torque `u - tau_f(qd)` when the model has friction.
    net: Vec<f64>,
    integrator: Integrator,
    friction: PlantFriction,
    has_friction: bool,
    torque_limits: Option<Vec<f64>>,
    q: Vec<f64>,
    qd: Vec<f64>,
    qdd: Vec<f64>,
    // RK4 stages.
    k_q: [Vec<f64>; 4],
    k_v: [Vec<f64>; 4],
    q_tmp: Vec<f64>,
    v_tmp: Vec<f64>,
}

impl Plant {
    /// A plant at rest at `q = 0`.
    pub fn new(model: Model, integrator: Integrator) -> Self {
        let n = model.nv();
        let z = || vec![0.0; n];
        // A model always fits a batch with itself (the structure is compared
        // bit for bit, NaN gravity included).
        let fd = SingleLaneAba::new(&model).expect("one model fits a batch of one");
        Self {
            data: Data::new(&model),
            fd,
            net: z(),
            has_friction: model.has_friction(),
            model,
            integrator,
            friction: PlantFriction::default(),
            torque_limits: None,
            q: z(),
            qd: z(),
            qdd: z(),
            k_q: [z(), z(), z(), z()],
            k_v: [z(), z(), z(), z()],
            q_tmp: z(),
            v_tmp: z(),
        }
    }

    /// The true model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Sets the friction law applied to the true model's joint friction.
    ///
    /// # Errors
    /// As [`PlantFriction::validate`].
    pub fn set_friction(&mut self, friction: PlantFriction) -> Result<(), ControlError> {
        friction.validate()?;
        self.friction = friction;
        Ok(())
    }

    /// The friction law.
    pub fn friction(&self) -> &PlantFriction {
        &self.friction
    }

    /// The largest `dt (Fv + r_s Fc / v_eps) / M_jj(q)` over the joints at
    /// the current state: the stiffness of the friction law relative to the
    /// plant step `dt` (explicit integration needs it well below 1).
    ///
    /// # Errors
    /// As [`nac_multibody::crba`].
    pub fn friction_stiffness(&mut self, dt: f64) -> Result<f64, DynamicsError> {
        let m = nac_multibody::crba(&self.model, &mut self.data, &self.q)?;
        let f = &self.friction;
        Ok((0..self.model.nv())
            .map(|j| {
                let p = self.model.joint_params(j);
                dt * (p.viscous + f.stiction_ratio * p.coulomb / f.sign_velocity) / m[(j, j)]
            })
            .fold(0.0, f64::max))
    }

    /// Limits the applied torque of each joint to `[-limit, limit]`
    /// (actuator saturation); `None` removes the limits.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] naming the joint for a limit that is
    /// not positive (infinite is allowed: no limit), or a wrong length.
    pub fn set_torque_limits(&mut self, limits: Option<&[f64]>) -> Result<(), ControlError> {
        let Some(limits) = limits else {
            self.torque_limits = None;
            return Ok(());
        };
        let n = self.model.nv();
        if limits.len() != n {
            return Err(ControlError::InvalidSetting {
                what: "torque limits",
                value: limits.len() as f64,
                why: "there must be one per joint",
            });
        }
        if let Some(j) = limits.iter().position(|l| l.is_nan() || *l <= 0.0) {
            return Err(ControlError::BadJointSetting {
                joint: self.model.joint(j).name.clone(),
                what: "torque limit",
                value: limits[j],
                why: "must be positive (or infinite for no limit)",
            });
        }
        self.torque_limits = Some(limits.to_vec());
        Ok(())
    }

    /// The torque limits, if any.
    pub fn torque_limits(&self) -> Option<&[f64]> {
        self.torque_limits.as_deref()
    }

    /// Clips `u` to the torque limits in place; returns whether any joint
    /// was clipped.
    pub fn saturate(&self, u: &mut [f64]) -> bool {
        let Some(limits) = &self.torque_limits else { return false };
        let mut clipped = false;
        for (x, l) in u.iter_mut().zip(limits) {
            if x.abs() > *l {
                *x = x.clamp(-l, *l);
                clipped = true;
            }
        }
        clipped
    }

    /// The joint friction torques of the plant at velocity `qd`, into `out`.
    pub fn friction_torques(&self, qd: &[f64], out: &mut [f64]) {
        for (j, o) in out.iter_mut().enumerate() {
            let p = self.model.joint_params(j);
            *o = self.friction.torque(p.viscous, p.coulomb, qd[j]);
        }
    }

    /// `FD(q, qd, u - tau_f(qd))` into `self.fd.qdd()`.
    fn forward(&mut self, q_src: Src, u: &[f64]) -> Result<(), DynamicsError> {
        let (q, qd) = match q_src {
            Src::State => (&self.q, &self.qd),
            Src::Tmp => (&self.q_tmp, &self.v_tmp),
        };
        // (A `u` of the wrong length goes to the kernel as it is, which
        // refuses it with `Dimension { what: "tau" }`.)
        if self.has_friction && u.len() == self.net.len() {
            for j in 0..self.model.nv() {
                let p = self.model.joint_params(j);
                self.net[j] = u[j] - self.friction.torque(p.viscous, p.coulomb, qd[j]);
            }
            self.fd.aba(q, qd, &self.net)?;
        } else {
            self.fd.aba(q, qd, u)?;
        }
        Ok(())
    }

    /// The integrator.
    pub fn integrator(&self) -> Integrator {
        self.integrator
    }

    /// Sets the state.
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for wrong lengths.
    pub fn reset(&mut self, q: &[f64], qd: &[f64]) -> Result<(), DynamicsError> {
        let n = self.model.nv();
        if q.len() != n || qd.len() != n {
            return Err(DynamicsError::Dimension { what: "initial state", expected: n, got: q.len().min(qd.len()) });
        }
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
        self.qdd.fill(0.0);
        Ok(())
    }

    /// Sets the state without touching the last step's acceleration (the
    /// batched simulator mirrors a lane's state here at every control tick).
    pub(crate) fn set_state(&mut self, q: &[f64], qd: &[f64]) {
        self.q.copy_from_slice(q);
        self.qd.copy_from_slice(qd);
    }

    /// Whether the true model has joint friction (then every evaluation of
    /// the dynamics subtracts the friction torque).
    pub(crate) fn has_friction(&self) -> bool {
        self.has_friction
    }

    /// Joint positions.
    pub fn q(&self) -> &[f64] {
        &self.q
    }

    /// Joint velocities.
    pub fn qd(&self) -> &[f64] {
        &self.qd
    }

    /// The acceleration computed at the start of the last step.
    pub fn qdd(&self) -> &[f64] {
        &self.qdd
    }

    /// The acceleration `FD(q, qd, u - tau_f)` at the current state under
    /// torque `u` (what an ideal accelerometer reads just before `u` changes).
    ///
    /// # Errors
    /// As [`nac_multibody::aba`].
    pub fn acceleration(&mut self, u: &[f64]) -> Result<&[f64], DynamicsError> {
        if u.len() != self.model.nv() {
            return Err(DynamicsError::Dimension { what: "tau", expected: self.model.nv(), got: u.len() });
        }
        self.forward(Src::State, u)?;
        Ok(self.fd.qdd())
    }

    /// Total mechanical energy `T + U` at the current state.
    ///
    /// # Errors
    /// Never for a well-formed plant.
    pub fn energy(&mut self) -> Result<f64, DynamicsError> {
        Ok(kinetic_energy(&self.model, &mut self.data, &self.q, &self.qd)?
            + potential_energy(&self.model, &mut self.data, &self.q)?)
    }

    /// Advances the state by `dt` with the torque `u` held.
    ///
    /// # Errors
    /// As [`nac_multibody::aba`] (wrong lengths, singular articulated inertia).
    pub fn step(&mut self, u: &[f64], dt: f64) -> Result<(), DynamicsError> {
        let n = self.model.nv();
        match self.integrator {
            Integrator::SemiImplicitEuler => {
                self.forward(Src::State, u)?;
                self.qdd.copy_from_slice(self.fd.qdd());
                for i in 0..n {
                    self.qd[i] += dt * self.qdd[i];
                    self.q[i] += dt * self.qd[i];
                }
            }
            Integrator::Rk4 => {
                let half = 0.5 * dt;
                for stage in 0..4 {
                    let src = if stage == 0 {
                        Src::State
                    } else {
                        let s = if stage == 3 { dt } else { half };
                        for i in 0..n {
                            self.q_tmp[i] = self.q[i] + s * self.k_q[stage - 1][i];
                            self.v_tmp[i] = self.qd[i] + s * self.k_v[stage - 1][i];
                        }
                        Src::Tmp
                    };
                    self.forward(src, u)?;
                    self.k_v[stage].copy_from_slice(self.fd.qdd());
                    let vs = if stage == 0 { &self.qd } else { &self.v_tmp };
                    self.k_q[stage].copy_from_slice(vs);
                }
                self.qdd.copy_from_slice(&self.k_v[0]);
                let w = dt / 6.0;
                for i in 0..n {
                    self.q[i] += w * (self.k_q[0][i] + 2.0 * self.k_q[1][i] + 2.0 * self.k_q[2][i] + self.k_q[3][i]);
                    self.qd[i] += w * (self.k_v[0][i] + 2.0 * self.k_v[1][i] + 2.0 * self.k_v[2][i] + self.k_v[3][i]);
                }
            }
        }
        Ok(())
    }
}
