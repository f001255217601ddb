//! The simulated robot: the true model stepped in time by forward dynamics.

use nac_multibody::{Data, DynamicsError, Model, aba, kinetic_energy, potential_energy};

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

/// The true robot: its model (with the true `Phi`, payloads included), the
/// state `(q, qd)`, and an integrator. Steps allocate nothing.
#[derive(Debug)]
pub struct Plant {
    model: Model,
    data: Data,
    integrator: Integrator,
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
        Self {
            data: Data::new(&model),
            model,
            integrator,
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

    /// The acceleration `FD(q, qd, u)` at the current state under torque `u`
    /// (what an ideal accelerometer reads just before `u` changes).
    ///
    /// # Errors
    /// As [`nac_multibody::aba`].
    pub fn acceleration(&mut self, u: &[f64]) -> Result<&[f64], DynamicsError> {
        aba(&self.model, &mut self.data, &self.q, &self.qd, u)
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
                let qdd = aba(&self.model, &mut self.data, &self.q, &self.qd, u)?;
                self.qdd.copy_from_slice(qdd);
                for i in 0..n {
                    self.qd[i] += dt * self.qdd[i];
                    self.q[i] += dt * self.qd[i];
                }
            }
            Integrator::Rk4 => {
                let half = 0.5 * dt;
                for stage in 0..4 {
                    let (qs, vs): (&[f64], &[f64]) = if stage == 0 {
                        (&self.q, &self.qd)
                    } else {
                        let s = if stage == 3 { dt } else { half };
                        for i in 0..n {
                            self.q_tmp[i] = self.q[i] + s * self.k_q[stage - 1][i];
                            self.v_tmp[i] = self.qd[i] + s * self.k_v[stage - 1][i];
                        }
                        (&self.q_tmp, &self.v_tmp)
                    };
                    let acc = aba(&self.model, &mut self.data, qs, vs, u)?;
                    self.k_v[stage].copy_from_slice(acc);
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
