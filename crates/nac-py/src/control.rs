//! `nac.AdaptiveController` (Slotine-Li with Remark 1's gains and one of the
//! adaptation laws) and `nac.simulate`, one closed-loop trial on the Rust
//! simulator.

use crate::convert::{Array1, Vector, value_error, vector_out};
use crate::input;
use crate::model::PyModel;
use nac_control::{
    Adaptation, AdaptiveController, ControlLaw, Desired, Plant, Reference, SimConfig, SlotineLiGains, Termination,
};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// An adaptive controller: Slotine-Li with Remark 1's gains
/// (`K = lambda M(q, Phi_hat)`, `Lambda = lambda 1`), an adaptation law
/// with one gain, the estimate it adapts, and the paper's reference
/// trajectory `q_d,i(t) = A_i (cos(2 pi t / T_i) - 1)`.
#[pyclass(module = "nac", name = "AdaptiveController")]
pub struct PyController {
    pub(crate) controller: AdaptiveController,
    pub(crate) reference: Reference,
    desired: Desired,
    qdd: Vec<f64>,
    lambda: f64,
    control_rate: f64,
    links: Vec<usize>,
}

impl PyController {
    fn n(&self) -> usize {
        self.controller.estimate().nv()
    }

    /// The tick with the desired state already in `self.desired`.
    fn tick_desired<'py>(&mut self, py: Python<'py>, q: &[f64], qd: &[f64]) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n();
        input::check_vector("q", q, n)?;
        input::check_vector("qd", qd, n)?;
        let u = self.controller.tick(q, qd, &self.qdd, &self.desired).map_err(value_error)?;
        Ok(vector_out(py, u))
    }
}

#[pymethods]
impl PyController {
    /// Builds the controller on a copy of `estimate` (holding
    /// `Phi_hat(0)`), adapting the bodies `links` (default: all) with the
    /// law named `law` and gain `gain = 1/gamma` (default: the paper's,
    /// 5e-5 for `euclidean`, 1 otherwise).
    ///
    /// Laws: `no-adaptation`, `euclidean` (`dPhi/dt = -(1/gamma) b`),
    /// `const-pullback` (`-(1/gamma) G(Phi_hat(0))^-1 b`), `natural`
    /// (eq. 27, `dP_i/dt = -(1/gamma) P_i B_i P_i`, Euler step),
    /// `natural-exact-inverse`, `natural-retraction`; all driven by
    /// `b = Y(q, qd, a - lambda r, v)^T r`.
    ///
    /// The reference has amplitudes `amplitude` (rad, default 0.8) and
    /// periods `period` (s, default 5), one number for all joints or one per
    /// joint, for `rounds` rounds;
    /// the controller ticks at `control_rate` Hz (its adaptation step is
    /// `1 / control_rate`). Raises `ValueError` for a bad law name, gain,
    /// setting, or an estimate the natural and const-pullback laws cannot
    /// start from (a pseudo-inertia that is not positive-definite).
    #[new]
    #[pyo3(signature = (estimate, law = "natural", gain = None, *, lambda_ = 10.0, links = None, control_rate = 1000.0, amplitude = None, period = None, rounds = 1))]
    fn new(
        estimate: PyRef<'_, PyModel>,
        law: &str,
        gain: Option<f64>,
        lambda_: f64,
        links: Option<Vec<i64>>,
        control_rate: f64,
        amplitude: Option<&Bound<'_, PyAny>>,
        period: Option<&Bound<'_, PyAny>>,
        rounds: i64,
    ) -> PyResult<Self> {
        let rounds = input::count("rounds", rounds)?;
        let model = estimate.model.clone();
        let n = model.nv();
        let law = input::adaptation_law(law)?;
        let gain = match gain {
            Some(g) => input::check_scalar("gain", g, false)?,
            None => law.paper_inv_gamma(),
        };
        let lambda = input::check_scalar("lambda_", lambda_, true)?;
        let control_rate = input::check_scalar("control_rate", control_rate, true)?;
        let links = input::body_indices(links.as_deref(), n)?;
        let per_joint = |x: Option<&Bound<'_, PyAny>>, what, default: f64| -> PyResult<Vec<f64>> {
            match x {
                Some(x) => Ok(input::per_joint(what, Vector::new(x, what)?.as_slice(), n)?),
                None => Ok(vec![default; n]),
            }
        };
        let reference = Reference::Cosine {
            amplitudes: per_joint(amplitude, "amplitude", 0.8)?,
            periods: per_joint(period, "period", 5.0)?,
            rounds,
        };
        reference.validate(n).map_err(value_error)?;
        let adaptation = Adaptation::new(law, gain, &model, &links).map_err(value_error)?;
        let controller = AdaptiveController::new(
            ControlLaw::SlotineLi(SlotineLiGains::Remark1 { lambda }),
            adaptation,
            model,
            1.0 / control_rate,
        )
        .map_err(value_error)?;
        Ok(Self { controller, reference, desired: Desired::zeros(n), qdd: vec![0.0; n], lambda, control_rate, links })
    }

    fn __repr__(&self) -> String {
        format!(
            "nac.AdaptiveController(law={:?}, gain={}, lambda_={}, links={:?}, control_rate={})",
            self.controller.adaptation().law().name(),
            self.controller.adaptation().inv_gamma(),
            self.lambda,
            self.links,
            self.control_rate
        )
    }

    /// One control tick at time `t` (s) on the measured `(q, qd)`: the
    /// reference at `t`, `qt = q - q_d`, `v = qd_d - lambda qt`,
    /// `a = qdd_d - lambda (qd - qd_d)`, `r = qd - v`, the torque
    /// `u = Y(q, qd, a - lambda r, v) Phi_hat`, then one adaptation step of
    /// length `1 / control_rate`. Returns `u`.
    fn tick<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        t: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = input::check_scalar("t", t, false)?;
        let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
        self.reference.eval(t, &mut self.desired);
        self.tick_desired(py, q.as_slice(), qd.as_slice())
    }

    /// A control tick towards a desired state of the caller's own
    /// trajectory `(q_d, qd_d, qdd_d)` instead of the built-in reference.
    fn tick_towards<'py>(
        &mut self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qd: &Bound<'py, PyAny>,
        q_d: &Bound<'py, PyAny>,
        qd_d: &Bound<'py, PyAny>,
        qdd_d: &Bound<'py, PyAny>,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let n = self.n();
        let (q, qd) = (Vector::new(q, "q")?, Vector::new(qd, "qd")?);
        for (what, x, out) in [
            ("q_d", q_d, &mut self.desired.q),
            ("qd_d", qd_d, &mut self.desired.qd),
            ("qdd_d", qdd_d, &mut self.desired.qdd),
        ] {
            let x = Vector::new(x, what)?;
            input::check_vector(what, x.as_slice(), n)?;
            out.copy_from_slice(x.as_slice());
        }
        self.tick_desired(py, q.as_slice(), qd.as_slice())
    }

    /// The reference `(q_d, qd_d, qdd_d)` at time `t`.
    fn desired<'py>(&mut self, py: Python<'py>, t: f64) -> PyResult<(Array1<'py>, Array1<'py>, Array1<'py>)> {
        let t = input::check_scalar("t", t, false)?;
        self.reference.eval(t, &mut self.desired);
        Ok((vector_out(py, &self.desired.q), vector_out(py, &self.desired.qd), vector_out(py, &self.desired.qdd)))
    }

    /// The estimate `Phi_hat` (a copy, length `10 n`).
    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, &self.controller.estimate().params())
    }

    /// A copy of the estimated model.
    fn estimate_model(&self) -> PyModel {
        PyModel::new(self.controller.estimate().clone())
    }

    /// Per adapted link: whether its estimate is physically consistent.
    #[getter]
    fn consistent(&self) -> Vec<bool> {
        self.controller.adaptation().consistent().collect()
    }

    /// Whether every adapted estimate is physically consistent.
    #[getter]
    fn all_consistent(&self) -> bool {
        self.controller.adaptation().all_consistent()
    }

    /// Per adapted link: the smallest eigenvalue of `f(phi_hat)` relative to
    /// the largest (positive when consistent).
    fn consistency_margins<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        let mut m = vec![0.0; self.links.len()];
        self.controller.adaptation().consistency_margins(&mut m);
        vector_out(py, &m)
    }

    /// `sum_i D(f(phi_i) || f(phi_hat_i))` over the adapted links, true
    /// parameters first (eq. 25); infinite if an estimate is inconsistent.
    /// `ValueError` if `truth` has another number of joints than the
    /// estimate.
    fn divergence_to(&self, truth: PyRef<'_, PyModel>) -> PyResult<f64> {
        self.controller.adaptation().divergence_to(&truth.model).map_err(value_error)
    }

    /// `|Phi_hat - Phi|` over the adapted links. `ValueError` if `truth` has
    /// another number of joints than the estimate.
    fn param_error_norm(&self, truth: PyRef<'_, PyModel>) -> PyResult<f64> {
        self.controller.adaptation().param_error_norm(&truth.model).map_err(value_error)
    }

    /// The torque of the last tick (zeros before the first).
    #[getter]
    fn torque<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.controller.torque())
    }

    /// The adaptation signal `b = Y^T r` of the last tick: `10 n` link
    /// entries, then `3 n` joint entries (zero: joints are not adapted).
    #[getter]
    fn b<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.controller.b())
    }

    /// The sliding variable `r = qd - v` of the last tick (zeros before the
    /// first).
    #[getter]
    fn r<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.controller.r())
    }

    /// The tracking error `q - q_d` of the last tick (zeros before the
    /// first).
    #[getter]
    fn tracking_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        vector_out(py, self.controller.tracking_error())
    }

    /// The adaptation law's name.
    #[getter]
    fn law(&self) -> &'static str {
        self.controller.adaptation().law().name()
    }

    /// The adaptation gain `1/gamma`.
    #[getter]
    fn gain(&self) -> f64 {
        self.controller.adaptation().inv_gamma()
    }

    /// The adapted bodies.
    #[getter]
    fn links(&self) -> Vec<usize> {
        self.links.clone()
    }

    /// The control period `1 / control_rate` (s).
    #[getter]
    fn dt(&self) -> f64 {
        1.0 / self.control_rate
    }

    /// The reference's duration (s): rounds times the longest period.
    #[getter]
    fn duration(&self) -> f64 {
        self.reference.duration()
    }
}

/// Runs one closed-loop trial on the Rust simulator and returns its metrics.
///
/// The plant is `truth` under forward dynamics (ABA) at `plant_rate` Hz,
/// started at rest on the reference; the controller ticks at its own
/// control rate with the torque held in between. The controller is
/// advanced through the run (afterwards it holds the final estimate), so
/// use a fresh one per trial. Runs without holding the GIL, and with
/// `truth` free for other threads (the plant is a copy of it).
#[pyfunction]
// pyo3 renders a default that is a path (`TAU`) as `...` in
// `__text_signature__`; spell the value out, as the stub `_nac.pyi` does.
#[pyo3(
    signature = (truth, controller, *, plant_rate = 10000.0, integrator = "semi-implicit-euler", max_tracking_error = std::f64::consts::TAU, record_every = None),
    text_signature = "(truth, controller, *, plant_rate=10000.0, integrator='semi-implicit-euler', max_tracking_error=6.283185307179586, record_every=None)"
)]
pub(crate) fn simulate<'py>(
    py: Python<'py>,
    truth: PyRef<'py, PyModel>,
    mut controller: PyRefMut<'py, PyController>,
    plant_rate: f64,
    integrator: &str,
    max_tracking_error: f64,
    record_every: Option<i64>,
) -> PyResult<Bound<'py, PyDict>> {
    let record_every = record_every.map(|r| input::count("record_every", r)).transpose()?;
    let truth_model = truth.model.clone();
    // The run steps its own copy: release `truth`, so that other threads
    // can use that model (its dynamics need it mutably) while this one runs.
    // (A copy of another joint count is refused by `nac_control::simulate`.)
    drop(truth);
    let config = SimConfig {
        plant_rate: input::check_scalar("plant_rate", plant_rate, true)?,
        control_rate: controller.control_rate,
        integrator: input::integrator(integrator)?,
        max_tracking_error: input::check_scalar("max_tracking_error", max_tracking_error, true)?,
        record_every,
        ..SimConfig::default()
    };
    let c = &mut *controller;
    let outcome = py
        .detach(|| {
            let mut plant = Plant::new(truth_model, config.integrator);
            nac_control::simulate(&mut plant, &mut c.controller, &c.reference, &config)
        })
        .map_err(value_error)?;
    outcome_dict(py, &outcome)
}

/// The outcome as a dict of plain Python values and arrays.
fn outcome_dict<'py>(py: Python<'py>, o: &nac_control::SimOutcome) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let m = &o.metrics;
    d.set_item("rms_deg", m.rms_deg)?;
    d.set_item("rms_last_round_deg", m.rms_last_round_deg)?;
    d.set_item("frac_inconsistent", m.frac_inconsistent)?;
    d.set_item("max_torque", m.max_torque)?;
    d.set_item("final_divergence", m.final_divergence)?;
    d.set_item("final_param_error", m.final_param_error)?;
    d.set_item("ticks", m.ticks)?;
    d.set_item("saturated_frac", m.saturated_frac)?;
    let rounds = PyList::empty(py);
    for r in &o.rounds {
        let rd = PyDict::new(py);
        rd.set_item("round", r.round)?;
        rd.set_item("amplitude", r.amplitude)?;
        rd.set_item("rms_deg", r.rms_deg)?;
        rounds.append(rd)?;
    }
    d.set_item("rounds", rounds)?;
    match &o.termination {
        Termination::Completed => {
            d.set_item("diverged", false)?;
            d.set_item("diverged_at", py.None())?;
            d.set_item("reason", py.None())?;
        }
        Termination::Diverged { t, reason } => {
            d.set_item("diverged", true)?;
            d.set_item("diverged_at", *t)?;
            d.set_item("reason", reason)?;
        }
    }
    match &o.record {
        Some(rec) => {
            let (n, k) = (rec.n, rec.t.len());
            let r = PyDict::new(py);
            r.set_item("t", vector_out(py, &rec.t))?;
            let per_joint = |x: &[f64]| crate::convert::matrix_out(py, k, n, x.to_vec());
            r.set_item("q", per_joint(&rec.q))?;
            r.set_item("qd", per_joint(&rec.qd))?;
            r.set_item("qdd", per_joint(&rec.qdd))?;
            r.set_item("q_desired", per_joint(&rec.q_desired))?;
            r.set_item("torque", per_joint(&rec.torque))?;
            r.set_item("rms_inst_deg", vector_out(py, &rec.rms_inst_deg))?;
            r.set_item("consistency", crate::convert::matrix_out(py, k, rec.n_adapted, rec.consistency.clone()))?;
            r.set_item("divergence", vector_out(py, &rec.divergence))?;
            r.set_item("param_error", vector_out(py, &rec.param_error))?;
            d.set_item("record", r)?;
        }
        None => d.set_item("record", py.None())?,
    }
    d.set_item("wall_seconds", o.wall_seconds)?;
    Ok(d)
}
