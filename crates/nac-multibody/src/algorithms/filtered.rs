//! The filtered regressor: a torque prediction error that needs no joint
//! acceleration (Slotine and Li 1989, through the momentum form).
//!
//! Apply the low-pass filter `H(s) = a / (s + a)` to both sides of the
//! momentum form `tau = pdot + Y_c Phi` ([`MomentumRegressor`]). Since
//! `H(s) s = a (1 - H(s))`,
//!
//! $$ W\Phi = \tau_f, \qquad W = a\,(Y_p - H[Y_p]) + H[Y_c], \qquad \tau_f = H[\tau], $$
//!
//! exactly in continuous time when the filter of `Y_p` starts at `Y_p(0)` and
//! the others at zero (at rest, all at zero). No `qdd` appears.
//!
//! # Discrete time
//! Samples come every `h` seconds and the torque is held over each interval
//! (zero-order hold, as a digital controller applies it). Integrating the
//! momentum form over `[t_k, t_(k+1)]` exactly,
//! `p_(k+1) - p_k = h tau_k - int Y_c Phi dt`, and approximating the integral
//! by the trapezoid rule gives the sampled identity
//!
//! $$ u_k\Phi = \tau_k + O(h^2), \qquad
//!    u_k = \frac{Y_{p,k+1} - Y_{p,k}}{h} + \frac{Y_{c,k} + Y_{c,k+1}}{2}, $$
//!
//! the error being the trapezoid's, `h^2/12` times the second derivative of
//! `Y_c Phi` along the motion. Both sides then go through the same
//! discrete filter, the exact zero-order-hold discretisation of `H`,
//! `x_(k+1) = beta x_k + (1 - beta) u_k` with `beta = exp(-a h)`, started at
//! zero:
//!
//! $$ W_{k+1} = \beta W_k + (1-\beta)\,u_k, \qquad
//!    \tau_{f,k+1} = \beta\,\tau_{f,k} + (1-\beta)\,\tau_k. $$
//!
//! The filter is linear with unit DC gain and `sum |impulse response| = 1`,
//! so `|W_k Phi - tau_(f,k)| <= max_j |u_j Phi - tau_j|`: the residual is
//! **O(h^2)**, uniformly in time, when the torque really is held. (For
//! samples of a torque that varies within the interval, pass the interval's
//! mean, e.g. `(tau_k + tau_(k+1)) / 2`, which keeps the order.) The only
//! other error is the simulator's or the sensor's.

use super::momentum::MomentumRegressor;
use crate::error::{DynamicsError, check_data, check_len};
use crate::{Data, Model, SignFunction};
use nalgebra::DMatrix;

/// The filtered regressor `W` and filtered torque `tau_f` (module docs),
/// updated once per sample; allocation-free after [`FilteredRegressor::new`].
#[derive(Clone, Debug)]
pub struct FilteredRegressor {
    bandwidth: f64,
    dt: f64,
    beta: f64,
    current: MomentumRegressor,
    previous: MomentumRegressor,
    w: DMatrix<f64>,
    tau_f: Vec<f64>,
    samples: usize,
}

impl FilteredRegressor {
    /// A filter of bandwidth `a = bandwidth` (rad/s) for samples every `dt`
    /// seconds, on `model`'s structure (its parameters are not used), with
    /// the joint-level columns when `joints` gives their sign function.
    ///
    /// # Errors
    /// [`DynamicsError::InvalidSetting`] for a bandwidth or period that is
    /// not finite and positive, or a bad sign function.
    pub fn new(model: &Model, bandwidth: f64, dt: f64, joints: Option<SignFunction>) -> Result<Self, DynamicsError> {
        if !(bandwidth.is_finite() && bandwidth > 0.0) {
            return Err(DynamicsError::InvalidSetting { what: "filter bandwidth", value: bandwidth });
        }
        if !(dt.is_finite() && dt > 0.0) {
            return Err(DynamicsError::InvalidSetting { what: "sample period", value: dt });
        }
        let current = MomentumRegressor::new(model, joints)?;
        let (n, cols) = (model.nv(), current.cols());
        Ok(Self {
            bandwidth,
            dt,
            beta: (-bandwidth * dt).exp(),
            previous: current.clone(),
            current,
            w: DMatrix::zeros(n, cols),
            tau_f: vec![0.0; n],
            samples: 0,
        })
    }

    /// Forgets every sample: the filters restart from zero.
    pub fn reset(&mut self) {
        self.w.fill(0.0);
        self.tau_f.fill(0.0);
        self.samples = 0;
    }

    /// The bandwidth `a` (rad/s).
    pub fn bandwidth(&self) -> f64 {
        self.bandwidth
    }

    /// The sample period `h` (s).
    pub fn dt(&self) -> f64 {
        self.dt
    }

    /// The number of samples seen since the last reset.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The number of columns of `W` (`10 n`, or `13 n` with joint columns).
    pub fn cols(&self) -> usize {
        self.w.ncols()
    }

    /// The filtered regressor `W` (zero until the second sample).
    pub fn w(&self) -> &DMatrix<f64> {
        &self.w
    }

    /// The filtered torque `tau_f`.
    pub fn tau_f(&self) -> &[f64] {
        &self.tau_f
    }

    /// Takes the sample `(q, qd)` at `t_(k+1)` together with `tau_held`, the
    /// torque applied over the interval `[t_k, t_(k+1)]` that just ended (it
    /// is ignored on the first sample, which only starts the filters).
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for wrong lengths.
    pub fn update(
        &mut self,
        model: &Model,
        data: &mut Data,
        q: &[f64],
        qd: &[f64],
        tau_held: &[f64],
    ) -> Result<(), DynamicsError> {
        check_data(data, model.nv())?;
        check_len("tau_held", tau_held, model.nv())?;
        std::mem::swap(&mut self.current, &mut self.previous);
        if let Err(e) = self.current.compute(model, data, q, qd) {
            std::mem::swap(&mut self.current, &mut self.previous);
            return Err(e);
        }
        self.samples += 1;
        if self.samples == 1 {
            return Ok(());
        }
        let (b, g) = (self.beta, 1.0 - self.beta);
        let inv_h = 1.0 / self.dt;
        let (p1, c1) = (self.current.momentum().as_slice(), self.current.rest().as_slice());
        let (p0, c0) = (self.previous.momentum().as_slice(), self.previous.rest().as_slice());
        let w = self.w.as_mut_slice();
        let len = w.len();
        let (p1, c1, p0, c0) = (&p1[..len], &c1[..len], &p0[..len], &c0[..len]);
        for idx in 0..len {
            let u = (p1[idx] - p0[idx]) * inv_h + 0.5 * (c0[idx] + c1[idx]);
            w[idx] = b * w[idx] + g * u;
        }
        for (f, t) in self.tau_f.iter_mut().zip(tau_held) {
            *f = b * *f + g * t;
        }
        Ok(())
    }

    /// The prediction error `e = W Phi - tau_f` of the parameters `phi`
    /// (length [`FilteredRegressor::cols`]), written into `out` (length `n`).
    ///
    /// # Errors
    /// [`DynamicsError::Dimension`] for wrong lengths.
    pub fn prediction_error(&self, phi: &[f64], out: &mut [f64]) -> Result<(), DynamicsError> {
        check_len("phi", phi, self.cols())?;
        check_len("out", out, self.tau_f.len())?;
        let n = self.tau_f.len();
        out.copy_from_slice(&self.tau_f);
        out.iter_mut().for_each(|o| *o = -*o);
        for (c, col) in self.w.as_slice().chunks_exact(n).enumerate() {
            let x = phi[c];
            if x != 0.0 {
                for (o, w) in out.iter_mut().zip(col) {
                    *o += w * x;
                }
            }
        }
        Ok(())
    }
}
