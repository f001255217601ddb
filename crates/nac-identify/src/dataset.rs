//! Samples of a motion and the stacked linear system `A x = y` they give.

use crate::IdentifyError;
use faer::Mat;
use nac_multibody::{Data, FilteredRegressor, Model, SignFunction, friction_torques, regressor};

/// Samples of a motion: times, joint positions, velocities, optionally
/// accelerations, and the applied torques. Each of `q`, `qd`, `qdd`, `tau`
/// holds `n` numbers per sample, sample after sample. The torque of sample
/// `k` is the one applied from `t_k` on (a controller's held command).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Samples {
    /// Number of joints.
    pub n: usize,
    /// Sample times (s), increasing.
    pub t: Vec<f64>,
    /// Joint positions.
    pub q: Vec<f64>,
    /// Joint velocities.
    pub qd: Vec<f64>,
    /// Joint accelerations, if measured.
    pub qdd: Option<Vec<f64>>,
    /// Applied torques.
    pub tau: Vec<f64>,
}

impl Samples {
    /// The number of samples.
    pub fn len(&self) -> usize {
        self.t.len()
    }

    /// Whether there is no sample.
    pub fn is_empty(&self) -> bool {
        self.t.is_empty()
    }

    /// The slice of `v` for sample `k`.
    fn at<'a>(&self, v: &'a [f64], k: usize) -> &'a [f64] {
        &v[k * self.n..(k + 1) * self.n]
    }

    /// The samples `range` (a contiguous piece, e.g. for held-out data).
    pub fn slice(&self, range: std::ops::Range<usize>) -> Samples {
        let n = self.n;
        let cut = |v: &[f64]| v[range.start * n..range.end * n].to_vec();
        Samples {
            n,
            t: self.t[range.clone()].to_vec(),
            q: cut(&self.q),
            qd: cut(&self.qd),
            qdd: self.qdd.as_deref().map(cut),
            tau: cut(&self.tau),
        }
    }

    /// Checks lengths, finiteness and increasing time.
    ///
    /// # Errors
    /// [`IdentifyError::Samples`] or [`IdentifyError::NonFinite`], naming the sample.
    pub fn validate(&self, n: usize) -> Result<(), IdentifyError> {
        if self.n != n {
            return Err(IdentifyError::Samples(format!("the samples have {} joints, the model {n}", self.n)));
        }
        let m = self.len();
        let mut columns: Vec<(&str, &[f64])> = vec![("q", &self.q), ("qd", &self.qd), ("tau", &self.tau)];
        if let Some(qdd) = &self.qdd {
            columns.push(("qdd", qdd));
        }
        for (name, v) in &columns {
            if v.len() != m * n {
                return Err(IdentifyError::Samples(format!(
                    "`{name}` holds {} numbers, {m} samples of {n} joints need {}",
                    v.len(),
                    m * n
                )));
            }
        }
        for k in 0..m {
            if !self.t[k].is_finite() {
                return Err(IdentifyError::NonFinite { sample: k, t: self.t[k], what: "t".into() });
            }
            if k > 0 && self.t[k] <= self.t[k - 1] {
                return Err(IdentifyError::Samples(format!(
                    "time is not increasing at sample {k}: t = {} after {}",
                    self.t[k],
                    self.t[k - 1]
                )));
            }
            for (name, v) in &columns {
                if let Some(j) = self.at(v, k).iter().position(|x| !x.is_finite()) {
                    return Err(IdentifyError::NonFinite { sample: k, t: self.t[k], what: format!("{name}{j}") });
                }
            }
        }
        Ok(())
    }
}

/// How the torque equations are formed.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TorqueForm {
    /// The inverse-dynamics regressor `Y(q, qd, qdd) Phi = tau` (needs `qdd`).
    Acceleration,
    /// The filtered momentum form `W Phi = tau_f` of
    /// [`nac_multibody::FilteredRegressor`] (no `qdd`; the samples must be
    /// evenly spaced and the torque held between them).
    Filtered {
        /// The filter's bandwidth (rad/s).
        bandwidth: f64,
    },
}

/// The stacked, weighted system `A x = y` of a set of samples, for the
/// parameters `x` of the identified links (`10` per link, in the order
/// given); the known links' and the joints' contributions (from the model)
/// are already subtracted from `y`.
#[derive(Clone, Debug)]
pub struct Dataset {
    a: Mat<f64>,
    y: Mat<f64>,
    links: Vec<usize>,
    n: usize,
}

impl Dataset {
    /// Builds the system from `samples` for the links `links` of `model`;
    /// the model's other links and its joint parameters are taken as known.
    /// `weights` (one per joint, the inverse noise variances of `Sigma`)
    /// scale the rows by their square roots; `None` is all ones. `sign` is
    /// the sign function of the model's Coulomb friction.
    ///
    /// # Errors
    /// Bad samples, links or settings; [`IdentifyError::TooFewSamples`] if
    /// there are fewer equations than unknowns.
    pub fn new(
        model: &Model,
        samples: &Samples,
        links: &[usize],
        form: TorqueForm,
        weights: Option<&[f64]>,
        sign: SignFunction,
    ) -> Result<Self, IdentifyError> {
        let n = model.nv();
        samples.validate(n)?;
        check_links(model, links)?;
        let w: Vec<f64> = match weights {
            Some(w) if w.len() != n => {
                return Err(IdentifyError::InvalidSetting {
                    what: "number of joint weights",
                    value: w.len() as f64,
                    why: "must equal the number of joints",
                });
            }
            Some(w) => {
                if let Some(&bad) = w.iter().find(|x| !(x.is_finite() && **x > 0.0)) {
                    return Err(IdentifyError::InvalidSetting {
                        what: "joint weight",
                        value: bad,
                        why: "must be finite and positive",
                    });
                }
                w.iter().map(|x| x.sqrt()).collect()
            }
            None => vec![1.0; n],
        };
        let cols = 10 * links.len();
        let m = samples.len();
        let equations = match form {
            TorqueForm::Acceleration => m,
            TorqueForm::Filtered { .. } => m.saturating_sub(1),
        };
        if equations * n < cols {
            return Err(IdentifyError::TooFewSamples { rows: equations * n, params: cols });
        }
        let mut a = Mat::<f64>::zeros(equations * n, cols);
        let mut y = Mat::<f64>::zeros(equations * n, 1);
        let mut data = Data::new(model);
        let phi_model = model.params();
        let psi_model = model.joint_param_vector();
        let mut known = vec![true; n];
        for &l in links {
            known[l] = false;
        }
        // Writes the rows of one equation block: `reg` is n x (10 n [+ 3 n]),
        // `rhs` the torques it explains.
        let mut put = |e: usize, reg: &nalgebra::DMatrix<f64>, rhs: &[f64]| {
            for j in 0..n {
                let row = e * n + j;
                let mut r = rhs[j];
                for b in (0..n).filter(|&b| known[b]) {
                    for c in 0..10 {
                        r -= reg[(j, 10 * b + c)] * phi_model[10 * b + c];
                    }
                }
                if reg.ncols() > 10 * n {
                    for c in 0..3 * n {
                        r -= reg[(j, 10 * n + c)] * psi_model[c];
                    }
                }
                y[(row, 0)] = w[j] * r;
                for (k, &b) in links.iter().enumerate() {
                    for c in 0..10 {
                        a[(row, 10 * k + c)] = w[j] * reg[(j, 10 * b + c)];
                    }
                }
            }
        };
        match form {
            TorqueForm::Acceleration => {
                let qdd = samples
                    .qdd
                    .as_ref()
                    .ok_or_else(|| IdentifyError::Samples("the acceleration form needs qdd".into()))?;
                let mut fr = vec![0.0; n];
                let mut rhs = vec![0.0; n];
                for k in 0..m {
                    let (q, qd, qa) = (samples.at(&samples.q, k), samples.at(&samples.qd, k), samples.at(qdd, k));
                    friction_torques(model, qd, sign, &mut fr)?;
                    for j in 0..n {
                        rhs[j] = samples.at(&samples.tau, k)[j] - fr[j] - model.armature(j) * qa[j];
                    }
                    let reg = regressor(model, &mut data, q, qd, qa)?;
                    put(k, reg, &rhs);
                }
            }
            TorqueForm::Filtered { bandwidth } => {
                let dt = (samples.t[m - 1] - samples.t[0]) / (m - 1) as f64;
                for k in 1..m {
                    let step = samples.t[k] - samples.t[k - 1];
                    if (step - dt).abs() > 1e-6 * dt {
                        return Err(IdentifyError::Samples(format!(
                            "the filtered form needs evenly spaced samples: step {step} s before sample {k}, mean {dt} s"
                        )));
                    }
                }
                let mut filter = FilteredRegressor::new(model, bandwidth, dt, Some(sign))?;
                for k in 0..m {
                    let (q, qd) = (samples.at(&samples.q, k), samples.at(&samples.qd, k));
                    let held = samples.at(&samples.tau, k.saturating_sub(1));
                    filter.update(model, &mut data, q, qd, held)?;
                    if k > 0 {
                        let tau_f = filter.tau_f().to_vec();
                        put(k - 1, filter.w(), &tau_f);
                    }
                }
            }
        }
        Ok(Self { a, y, links: links.to_vec(), n })
    }

    /// The identified links.
    pub fn links(&self) -> &[usize] {
        &self.links
    }

    /// The number of scalar equations.
    pub fn rows(&self) -> usize {
        self.a.nrows()
    }

    /// The number of unknowns, `10` per identified link.
    pub fn cols(&self) -> usize {
        self.a.ncols()
    }

    /// The number of joints.
    pub fn joints(&self) -> usize {
        self.n
    }

    /// The stacked weighted regressor `A`.
    pub fn matrix(&self) -> &Mat<f64> {
        &self.a
    }

    /// The stacked weighted torques `y`.
    pub fn rhs(&self) -> &Mat<f64> {
        &self.y
    }

    /// The weighted residual `A x - y`.
    pub fn residual(&self, x: &[f64]) -> Mat<f64> {
        let xm = Mat::from_fn(x.len(), 1, |i, _| x[i]);
        &self.a * &xm - &self.y
    }

    /// The root-mean-square weighted residual of `x`, and the same relative
    /// to the root-mean-square of `y`.
    pub fn fit(&self, x: &[f64]) -> (f64, f64) {
        let r = self.residual(x).squared_norm_l2();
        let rows = self.rows().max(1) as f64;
        let y = self.y.squared_norm_l2();
        ((r / rows).sqrt(), if y > 0.0 { (r / y).sqrt() } else { r.sqrt() })
    }
}

/// Checks that `links` are distinct bodies of `model`.
pub(crate) fn check_links(model: &Model, links: &[usize]) -> Result<(), IdentifyError> {
    if links.is_empty() {
        return Err(IdentifyError::BadLink("list is empty: identify at least one link".into()));
    }
    for (k, &l) in links.iter().enumerate() {
        if l >= model.nv() {
            return Err(IdentifyError::BadLink(format!("{l} does not exist (the model has {})", model.nv())));
        }
        if links[..k].contains(&l) {
            return Err(IdentifyError::BadLink(format!("{l} is listed twice")));
        }
    }
    Ok(())
}
