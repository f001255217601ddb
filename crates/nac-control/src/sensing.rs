//! What the controller measures: joint encoders with a finite resolution and
//! Gaussian noise, and a joint velocity estimated from those positions.
//!
//! At each control tick `k` (period `dt`), for every joint,
//!
//! $$ q_m = \delta\,\mathrm{round}\bigl((q + n)/\delta\bigr), \quad n \sim \mathcal N(0, \sigma^2), $$
//! $$ \dot q_m \leftarrow \dot q_m + \alpha\Bigl(\frac{q_m - q_m^{prev}}{dt} - \dot q_m\Bigr), \quad
//!    \alpha = 1 - e^{-2\pi f_c\,dt}, $$
//!
//! a backward difference followed by a first-order low-pass filter of cutoff
//! `f_c` (the exact discretisation of `1/(1 + s/(2 pi f_c))` for an input held
//! over the period). `delta = 0` means no quantisation, `sigma = 0` no noise.
//! The filter starts at the true initial velocity and the difference at the
//! first measurement (the estimator is taken as settled before `t = 0`).
//! The noise stream is a ChaCha8 generator seeded by the caller, so a
//! seeded run gives the same measurements on every machine.

use crate::ControlError;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Encoder and velocity-estimation settings.
#[derive(Clone, Debug, PartialEq)]
pub struct Sensing {
    /// Encoder resolution `delta` at the joint (rad per count; 0: none).
    pub resolution: f64,
    /// Standard deviation `sigma` of the position noise (rad; 0: none).
    pub noise_std: f64,
    /// Cutoff `f_c` of the velocity filter (Hz).
    pub velocity_cutoff_hz: f64,
    /// Seed of the noise stream.
    pub seed: u64,
}

impl Sensing {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`ControlError::InvalidSetting`] for a negative or non-finite
    /// resolution or noise level, or a cutoff that is not finite and positive.
    pub fn validate(&self) -> Result<(), ControlError> {
        let bad = |what, value, why| Err(ControlError::InvalidSetting { what, value, why });
        if !(self.resolution.is_finite() && self.resolution >= 0.0) {
            return bad("encoder resolution", self.resolution, "must be finite and non-negative");
        }
        if !(self.noise_std.is_finite() && self.noise_std >= 0.0) {
            return bad("encoder noise level", self.noise_std, "must be finite and non-negative");
        }
        if !(self.velocity_cutoff_hz.is_finite() && self.velocity_cutoff_hz > 0.0) {
            return bad("velocity filter cutoff", self.velocity_cutoff_hz, "must be finite and positive");
        }
        Ok(())
    }
}

/// The measurement chain of one run (module docs). Allocation-free after
/// construction.
#[derive(Clone, Debug)]
pub struct Sensor {
    settings: Sensing,
    dt: f64,
    alpha: f64,
    rng: ChaCha8Rng,
    normal: Option<Normal<f64>>,
    q: Vec<f64>,
    q_prev: Vec<f64>,
    qd: Vec<f64>,
    started: bool,
}

impl Sensor {
    /// A sensor for `n` joints read every `dt` seconds.
    ///
    /// # Errors
    /// As [`Sensing::validate`], and for a non-positive `dt`.
    pub fn new(n: usize, settings: &Sensing, dt: f64) -> Result<Self, ControlError> {
        settings.validate()?;
        if !(dt.is_finite() && dt > 0.0) {
            return Err(ControlError::InvalidSetting {
                what: "sensor period",
                value: dt,
                why: "must be finite and positive",
            });
        }
        let normal = (settings.noise_std > 0.0)
            .then(|| Normal::new(0.0, settings.noise_std).expect("a finite positive standard deviation"));
        Ok(Self {
            alpha: 1.0 - (-std::f64::consts::TAU * settings.velocity_cutoff_hz * dt).exp(),
            settings: settings.clone(),
            dt,
            rng: ChaCha8Rng::seed_from_u64(settings.seed),
            normal,
            q: vec![0.0; n],
            q_prev: vec![0.0; n],
            qd: vec![0.0; n],
            started: false,
        })
    }

    /// The settings.
    pub fn settings(&self) -> &Sensing {
        &self.settings
    }

    /// The filter coefficient `alpha`.
    pub fn alpha(&self) -> f64 {
        self.alpha
    }

    /// Reads the true state; returns the measured position and the
    /// estimated velocity. `qd_true` is used only at the first reading, to
    /// start the filter.
    pub fn measure(&mut self, q_true: &[f64], qd_true: &[f64]) -> (&[f64], &[f64]) {
        let delta = self.settings.resolution;
        for (m, &q) in self.q.iter_mut().zip(q_true) {
            let noisy = match &self.normal {
                Some(normal) => q + normal.sample(&mut self.rng),
                None => q,
            };
            *m = if delta > 0.0 { delta * (noisy / delta).round() } else { noisy };
        }
        if self.started {
            for j in 0..self.q.len() {
                let raw = (self.q[j] - self.q_prev[j]) / self.dt;
                self.qd[j] += self.alpha * (raw - self.qd[j]);
            }
        } else {
            self.qd.copy_from_slice(qd_true);
            self.started = true;
        }
        self.q_prev.copy_from_slice(&self.q);
        (&self.q, &self.qd)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn settings(resolution: f64, noise_std: f64, cutoff: f64) -> Sensing {
        Sensing { resolution, noise_std, velocity_cutoff_hz: cutoff, seed: 7 }
    }

    #[test]
    fn quantisation_rounds_to_the_nearest_count() {
        let mut s = Sensor::new(2, &settings(0.01, 0.0, 50.0), 1e-3).unwrap();
        let (q, qd) = s.measure(&[0.0149, -0.0251], &[0.3, -0.2]);
        assert!((q[0] - 0.01).abs() < 1e-15 && (q[1] + 0.03).abs() < 1e-15, "{q:?}");
        assert_eq!(qd, &[0.3, -0.2], "the filter starts at the true velocity");
    }

    #[test]
    fn filtered_difference_tracks_a_ramp_with_the_first_order_lag() {
        // q = v t: the backward difference is exactly v, so the filter
        // converges to v as 1 - (1 - alpha)^k from its start value 0.
        let (v, dt, fc) = (0.7, 1e-3, 20.0);
        let mut s = Sensor::new(1, &settings(0.0, 0.0, fc), dt).unwrap();
        let alpha = s.alpha();
        assert!((alpha - (1.0 - (-std::f64::consts::TAU * fc * dt).exp())).abs() < 1e-15);
        for k in 0..200 {
            let (_, qd) = s.measure(&[v * k as f64 * dt], &[0.0]);
            let want = v * (1.0 - (1.0 - alpha).powi(k));
            assert!((qd[0] - want).abs() < 1e-9, "k {k}: {} vs {want}", qd[0]);
        }
    }

    #[test]
    fn noise_has_the_set_spread_and_is_seeded() {
        let mut a = Sensor::new(1, &settings(0.0, 1e-3, 50.0), 1e-3).unwrap();
        let mut b = Sensor::new(1, &settings(0.0, 1e-3, 50.0), 1e-3).unwrap();
        let xs: Vec<f64> = (0..20_000).map(|_| a.measure(&[0.0], &[0.0]).0[0]).collect();
        let ys: Vec<f64> = (0..20_000).map(|_| b.measure(&[0.0], &[0.0]).0[0]).collect();
        assert_eq!(xs, ys);
        let std = (xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64).sqrt();
        assert!((std - 1e-3).abs() < 3e-5, "{std}");
    }

    #[test]
    fn bad_settings_are_refused() {
        for s in [settings(-1.0, 0.0, 10.0), settings(0.0, f64::NAN, 10.0), settings(0.0, 0.0, 0.0)] {
            assert!(matches!(Sensor::new(1, &s, 1e-3), Err(ControlError::InvalidSetting { .. })), "{s:?}");
        }
        let e = Sensor::new(1, &settings(0.0, f64::INFINITY, 10.0), 1e-3).unwrap_err().to_string();
        assert!(e.contains("noise"), "{e}");
    }
}
