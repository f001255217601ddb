//! The convex objective of geometric identification, its gradient and its
//! Hessian.
//!
//! For the identified links' parameters `x = [phi_1; ...; phi_L]` and
//! `P_i = f(phi_i)`, with `N` samples,
//!
//! $$ J(x) = \frac{1}{2N}\,\|A x - y\|^2
//!         + \gamma \sum_i D(P_i \,\|\, P_{0,i})
//!         - \mu \sum_i \log \operatorname{tr}(Q_i P_i), $$
//!
//! where `A`, `y` are the stacked weighted torque equations (the weights are
//! `Sigma^-1`), `D(P || P0) = tr(P0^-1 P) - log det(P P0^-1) - 4` is the
//! log-det divergence, and the last term (only with bounding ellipsoids) is a
//! log-barrier for `tr(Q_i P_i) >= 0`. Since `f` is linear,
//! `tr(Q_i f(phi)) = q_i . phi` with `q_i = f^*^-1(Q_i)`
//! ([`nac_spd::adjoint_inv`]), and
//!
//! $$ \nabla J = H x - g + \gamma\, [f^{*-1}(P_{0,i}^{-1} - P_i^{-1})]_i - \mu\,[q_i / (q_i\cdot\phi_i)]_i, $$
//! $$ \nabla^2 J = H + \gamma\, \operatorname{blkdiag}_i G(\phi_i) + \mu\,\operatorname{blkdiag}_i\, q_i q_i^T / (q_i\cdot\phi_i)^2, $$
//!
//! with `H = A^T A / N`, `g = A^T y / N`, and `G` the pullback of the metric
//! `tr(P^-1 X P^-1 Y)` ([`nac_spd::pullback_metric`]: the Hessian of
//! `-log det f(phi)`). Every term is convex in `x` and the divergence is
//! strictly convex, so for `gamma > 0` the Hessian is positive-definite on
//! the whole feasible set `{P_i > 0, tr(Q_i P_i) > 0}`.

use crate::IdentifyError;
use crate::dataset::Dataset;
use faer::Mat;
use nac_spd::{Cholesky4, Mat4, Vec10, adjoint_inv, pseudo_inertia, pullback_metric};

/// The objective of one identification problem (module docs), built from
/// the normal equations of a [`Dataset`] once; every evaluation then costs
/// `O((10 L)^2)`, independent of the number of samples.
#[derive(Clone, Debug)]
pub struct Objective {
    h: Mat<f64>,
    g: Vec<f64>,
    /// `|y|^2 / (2 N)`.
    c: f64,
    gamma: f64,
    prior_inv: Vec<Mat4>,
    prior_ln_det: Vec<f64>,
    barrier: Option<(f64, Vec<Vec10>)>,
}

/// The value of `J` split into its parts.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ObjectiveParts {
    /// `|A x - y|^2 / (2 N)`.
    pub data: f64,
    /// `sum_i D(P_i || P0_i)` (not multiplied by `gamma`).
    pub divergence: f64,
    /// `-sum_i log tr(Q_i P_i)` (not multiplied by `mu`; 0 without ellipsoids).
    pub barrier: f64,
    /// The total `J`.
    pub total: f64,
}

impl Objective {
    /// The objective for `dataset` with prior `prior` (one `phi` per
    /// identified link), divergence weight `gamma`, and optionally bounding
    /// ellipsoids given as `Q_i` (one per link) with barrier weight `mu`.
    ///
    /// # Errors
    /// [`IdentifyError::InvalidSetting`] for a bad weight or count,
    /// [`IdentifyError::InconsistentPrior`] (naming the link index; the
    /// solver renames it) if a prior is not positive-definite.
    pub fn new(
        dataset: &Dataset,
        prior: &[Vec10],
        gamma: f64,
        ellipsoids: Option<(&[Mat4], f64)>,
    ) -> Result<Self, IdentifyError> {
        let cols = dataset.cols();
        let a = dataset.matrix();
        let samples = (dataset.rows() / dataset.joints()).max(1) as f64;
        let h = (a.transpose() * a) * faer::Scale(1.0 / samples);
        let gm = a.transpose() * dataset.rhs();
        let g = (0..cols).map(|i| gm[(i, 0)] / samples).collect();
        let c = 0.5 * dataset.rhs().squared_norm_l2() / samples;
        Self::assemble(h, g, c, prior, gamma, ellipsoids)
    }

    /// The same objective from sufficient statistics (module
    /// [`crate::Statistics`]): `H = S_AA / S_w`, `g = S_Ay / S_w`, and the
    /// constant `S_yy / (2 S_w)`, so that with unit weights it is the
    /// objective of the samples the statistics were gathered from.
    ///
    /// # Errors
    /// As [`Objective::new`], and [`IdentifyError::InvalidSetting`] if the
    /// statistics hold no weight.
    pub fn from_statistics(
        stats: &crate::Statistics,
        prior: &[Vec10],
        gamma: f64,
        ellipsoids: Option<(&[Mat4], f64)>,
    ) -> Result<Self, IdentifyError> {
        let w = stats.weight();
        if !(w.is_finite() && w > 0.0) {
            return Err(IdentifyError::InvalidSetting {
                what: "total weight of the statistics",
                value: w,
                why: "must be positive: add at least one sample",
            });
        }
        let cols = stats.cols();
        let h = Mat::from_fn(cols, cols, |r, c| stats.aa()[c * cols + r] / w);
        let g = stats.ay().iter().map(|x| x / w).collect();
        Self::assemble(h, g, 0.5 * stats.yy() / w, prior, gamma, ellipsoids)
    }

    fn assemble(
        h: Mat<f64>,
        g: Vec<f64>,
        c: f64,
        prior: &[Vec10],
        gamma: f64,
        ellipsoids: Option<(&[Mat4], f64)>,
    ) -> Result<Self, IdentifyError> {
        let cols = h.ncols();
        if prior.len() * 10 != cols {
            return Err(IdentifyError::InvalidSetting {
                what: "number of prior links",
                value: prior.len() as f64,
                why: "must equal the number of identified links",
            });
        }
        if !(gamma.is_finite() && gamma > 0.0) {
            return Err(IdentifyError::InvalidSetting {
                what: "divergence weight gamma",
                value: gamma,
                why: "must be finite and positive (it makes the problem strictly convex)",
            });
        }
        let mut prior_inv = Vec::with_capacity(prior.len());
        let mut prior_ln_det = Vec::with_capacity(prior.len());
        for (k, phi) in prior.iter().enumerate() {
            let c = Cholesky4::new(&pseudo_inertia(phi)).ok_or_else(|| IdentifyError::InconsistentPrior {
                link: format!("#{k}"),
                relative: nac_spd::consistency(phi).relative(),
            })?;
            prior_inv.push(c.inverse());
            prior_ln_det.push(c.ln_det());
        }
        let barrier = match ellipsoids {
            None => None,
            Some((qs, mu)) => {
                if qs.len() != prior.len() {
                    return Err(IdentifyError::InvalidSetting {
                        what: "number of bounding ellipsoids",
                        value: qs.len() as f64,
                        why: "must equal the number of identified links",
                    });
                }
                if !(mu.is_finite() && mu > 0.0) {
                    return Err(IdentifyError::InvalidSetting {
                        what: "barrier weight mu",
                        value: mu,
                        why: "must be finite and positive",
                    });
                }
                Some((mu, qs.iter().map(adjoint_inv).collect()))
            }
        };
        Ok(Self { h, g, c, gamma, prior_inv, prior_ln_det, barrier })
    }

    /// The number of unknowns.
    pub fn dim(&self) -> usize {
        self.g.len()
    }

    /// The weight `gamma`.
    pub fn gamma(&self) -> f64 {
        self.gamma
    }

    /// Whether `x` is in the domain: every `f(phi_i)` positive-definite and
    /// inside its ellipsoid.
    pub fn feasible(&self, x: &[f64]) -> bool {
        (0..self.links()).all(|i| {
            let phi = block(x, i);
            Cholesky4::new(&pseudo_inertia(&phi)).is_some()
                && self.barrier.as_ref().is_none_or(|(_, q)| q[i].dot(&phi) > 0.0)
        })
    }

    fn links(&self) -> usize {
        self.prior_inv.len()
    }

    /// `H x` (data Hessian times `x`).
    fn h_times(&self, x: &[f64]) -> Vec<f64> {
        let n = self.dim();
        (0..n).map(|i| (0..n).map(|j| self.h[(i, j)] * x[j]).sum()).collect()
    }

    /// `J(x)` and its parts, from the normal equations (for values near the
    /// optimum prefer [`Objective::change`], which avoids the cancellation
    /// of `x^T H x / 2 - g^T x + |y|^2 / (2N)`), or `None` outside the domain.
    pub fn value(&self, x: &[f64]) -> Option<ObjectiveParts> {
        let hx = self.h_times(x);
        let data = (0.5 * dot(&hx, x) - dot(&self.g, x) + self.c).max(0.0);
        self.with_data(x, data)
    }

    /// `J(x)` with the data term computed from the residual of `dataset`
    /// (exact, `O(rows x cols)`), or `None` outside the domain.
    pub fn value_exact(&self, dataset: &Dataset, x: &[f64]) -> Option<ObjectiveParts> {
        let samples = (dataset.rows() / dataset.joints()).max(1) as f64;
        let data = 0.5 * dataset.residual(x).squared_norm_l2() / samples;
        self.with_data(x, data)
    }

    fn with_data(&self, x: &[f64], data: f64) -> Option<ObjectiveParts> {
        let (mut divergence, mut barrier) = (0.0, 0.0);
        for i in 0..self.links() {
            let phi = block(x, i);
            let c = Cholesky4::new(&pseudo_inertia(&phi))?;
            divergence += (self.prior_inv[i] * pseudo_inertia(&phi)).trace() - c.ln_det() + self.prior_ln_det[i] - 4.0;
            if let Some((_, q)) = &self.barrier {
                let s = q[i].dot(&phi);
                if s <= 0.0 {
                    return None;
                }
                barrier -= s.ln();
            }
        }
        let mu = self.barrier.as_ref().map_or(0.0, |(m, _)| *m);
        Some(ObjectiveParts { data, divergence, barrier, total: data + self.gamma * divergence + mu * barrier })
    }

    /// `J(x + d) - J(x)`, computed without forming either value (the data
    /// part is `d^T (H x - g) + d^T H d / 2` exactly), or `None` if `x + d`
    /// is outside the domain.
    pub fn change(&self, x: &[f64], d: &[f64]) -> Option<f64> {
        let hx = self.h_times(x);
        let hd = self.h_times(d);
        let mut delta = dot(d, &hx) - dot(d, &self.g) + 0.5 * dot(d, &hd);
        let xn: Vec<f64> = x.iter().zip(d).map(|(a, b)| a + b).collect();
        for i in 0..self.links() {
            let (p0, p1) = (block(x, i), block(&xn, i));
            let c0 = Cholesky4::new(&pseudo_inertia(&p0))?;
            let c1 = Cholesky4::new(&pseudo_inertia(&p1))?;
            let dp = pseudo_inertia(&block(d, i));
            delta += self.gamma * ((self.prior_inv[i] * dp).trace() - (c1.ln_det() - c0.ln_det()));
            if let Some((mu, q)) = &self.barrier {
                let (s0, s1) = (q[i].dot(&p0), q[i].dot(&p1));
                if s1 <= 0.0 {
                    return None;
                }
                delta -= mu * (s1 / s0).ln();
            }
        }
        Some(delta)
    }

    /// The gradient `nabla J(x)` (module docs) into `out`.
    ///
    /// # Errors
    /// [`IdentifyError::InvalidSetting`] if `x` is outside the domain.
    pub fn gradient(&self, x: &[f64], out: &mut [f64]) -> Result<(), IdentifyError> {
        let hx = self.h_times(x);
        for i in 0..self.dim() {
            out[i] = hx[i] - self.g[i];
        }
        for i in 0..self.links() {
            let phi = block(x, i);
            let c = Cholesky4::new(&pseudo_inertia(&phi)).ok_or(outside())?;
            let gd = adjoint_inv(&(self.prior_inv[i] - c.inverse())) * self.gamma;
            for k in 0..10 {
                out[10 * i + k] += gd[k];
            }
            if let Some((mu, q)) = &self.barrier {
                let s = q[i].dot(&phi);
                if s <= 0.0 {
                    return Err(outside());
                }
                for k in 0..10 {
                    out[10 * i + k] -= mu * q[i][k] / s;
                }
            }
        }
        Ok(())
    }

    /// The Hessian `nabla^2 J(x)` (module docs).
    ///
    /// # Errors
    /// [`IdentifyError::InvalidSetting`] if `x` is outside the domain.
    pub fn hessian(&self, x: &[f64]) -> Result<Mat<f64>, IdentifyError> {
        let mut hess = self.h.clone();
        for i in 0..self.links() {
            let phi = block(x, i);
            let g = pullback_metric(&phi).map_err(|_| outside())?;
            for r in 0..10 {
                for c in 0..10 {
                    hess[(10 * i + r, 10 * i + c)] += self.gamma * g[(r, c)];
                }
            }
            if let Some((mu, q)) = &self.barrier {
                let s = q[i].dot(&phi);
                if s <= 0.0 {
                    return Err(outside());
                }
                for r in 0..10 {
                    for c in 0..10 {
                        hess[(10 * i + r, 10 * i + c)] += mu * q[i][r] * q[i][c] / (s * s);
                    }
                }
            }
        }
        Ok(hess)
    }
}

impl Objective {
    /// The Hessian in the variables `y` of `x + T y`, `T^T nabla^2 J(x) T`,
    /// for the block-diagonal `T` of [`crate::newton`] whose columns satisfy
    /// `T^T G(phi) T = 1` per link: assembled as `T^T H T + gamma 1` (plus
    /// the barrier's `mu (T^T q)(T^T q)^T / (q . phi)^2`) without forming
    /// `G(phi)`, whose entries grow like `P^-2` and lose all accuracy near
    /// the cone's boundary.
    ///
    /// # Errors
    /// [`IdentifyError::InvalidSetting`] if `x` is outside the domain.
    pub(crate) fn scaled_hessian(&self, x: &[f64], t: &Mat<f64>) -> Result<Mat<f64>, IdentifyError> {
        let mut out = t.transpose() * &self.h * t;
        for i in 0..self.dim() {
            out[(i, i)] += self.gamma;
        }
        if let Some((mu, q)) = &self.barrier {
            for i in 0..self.links() {
                let phi = block(x, i);
                let s = q[i].dot(&phi);
                if s <= 0.0 {
                    return Err(outside());
                }
                // (T^T q)_k over the link's own 10 columns.
                let tq: Vec<f64> =
                    (0..10).map(|k| (0..10).map(|r| t[(10 * i + r, 10 * i + k)] * q[i][r]).sum()).collect();
                for r in 0..10 {
                    for c in 0..10 {
                        out[(10 * i + r, 10 * i + c)] += mu * tq[r] * tq[c] / (s * s);
                    }
                }
            }
        }
        Ok(out)
    }
}

fn outside() -> IdentifyError {
    IdentifyError::InvalidSetting {
        what: "point of evaluation",
        value: f64::NAN,
        why: "outside the domain: some f(phi_i) is not positive-definite or outside its ellipsoid",
    }
}

/// `phi_i` of the stacked vector `x`.
pub(crate) fn block(x: &[f64], i: usize) -> Vec10 {
    Vec10::from_column_slice(&x[10 * i..10 * i + 10])
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}
