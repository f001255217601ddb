//! Desired joint trajectories: the paper's periodic cosine (sec. V) and
//! sequences of rounds with different amplitudes (its Figure 2).

use std::f64::consts::TAU;

/// Desired joint position, velocity and acceleration at one instant.
#[derive(Clone, Debug, PartialEq)]
pub struct Desired {
    /// `q_d`.
    pub q: Vec<f64>,
    /// `qd_d`.
    pub qd: Vec<f64>,
    /// `qdd_d`.
    pub qdd: Vec<f64>,
}

impl Desired {
    /// Zeros for `n` joints.
    pub fn zeros(n: usize) -> Self {
        Self { q: vec![0.0; n], qd: vec![0.0; n], qdd: vec![0.0; n] }
    }
}

/// A reference trajectory with analytic derivatives.
///
/// Both forms are `q_d,i(t) = A_i (cos(2 pi t / T_i) - 1)` (paper sec. V),
/// which starts at rest at `q = 0` and returns to rest at every multiple of
/// `T_i`.
#[derive(Clone, Debug, PartialEq)]
pub enum Reference {
    /// Per-joint amplitudes `A_i` (rad) and periods `T_i` (s), repeated for
    /// `rounds` periods of the longest `T_i`.
    Cosine {
        /// Amplitude of each joint (rad).
        amplitudes: Vec<f64>,
        /// Period of each joint (s).
        periods: Vec<f64>,
        /// How many rounds (periods of the longest `T_i`) to run.
        rounds: usize,
    },
    /// The same amplitude `A_k` for every joint in round `k`, one round per
    /// period `T`; position and velocity are continuous between rounds (both
    /// are zero at round boundaries), the acceleration jumps.
    Rounds {
        /// Period of every round (s).
        period: f64,
        /// Amplitude of each round (rad).
        amplitudes: Vec<f64>,
    },
    /// [`Reference::Rounds`] shaped per joint for a robot with joint limits:
    /// `q_d,i(t) = c_i + s_i A_k (cos(2 pi t / T) - 1)`, so joint `i` sweeps
    /// `[c_i - 2 s_i A_k, c_i]` in round `k` and starts at rest at `c_i`.
    ScaledRounds {
        /// Period of every round (s).
        period: f64,
        /// Amplitude of each round (rad).
        amplitudes: Vec<f64>,
        /// Scale `s_i` of each joint's amplitude.
        scale: Vec<f64>,
        /// Start (and top) position `c_i` of each joint (rad or m).
        offset: Vec<f64>,
    },
}

impl Reference {
    /// The paper's trajectory: every joint with amplitude `a` and period `t`,
    /// for `rounds` rounds.
    pub fn uniform(n: usize, amplitude: f64, period: f64, rounds: usize) -> Self {
        Reference::Cosine { amplitudes: vec![amplitude; n], periods: vec![period; n], rounds }
    }

    /// The length of one round (s): `T` or the longest `T_i`.
    pub fn round_period(&self) -> f64 {
        match self {
            Reference::Cosine { periods, .. } => periods.iter().copied().fold(0.0, f64::max),
            Reference::Rounds { period, .. } | Reference::ScaledRounds { period, .. } => *period,
        }
    }

    /// Number of rounds.
    pub fn n_rounds(&self) -> usize {
        match self {
            Reference::Cosine { rounds, .. } => *rounds,
            Reference::Rounds { amplitudes, .. } | Reference::ScaledRounds { amplitudes, .. } => amplitudes.len(),
        }
    }

    /// Total duration (s).
    pub fn duration(&self) -> f64 {
        self.round_period() * self.n_rounds() as f64
    }

    /// The amplitude of round `k` (for `Cosine`, the largest `A_i`).
    pub fn round_amplitude(&self, k: usize) -> f64 {
        match self {
            Reference::Cosine { amplitudes, .. } => amplitudes.iter().copied().fold(0.0, f64::max),
            Reference::Rounds { amplitudes, .. } | Reference::ScaledRounds { amplitudes, .. } => {
                amplitudes[k.min(amplitudes.len().saturating_sub(1))]
            }
        }
    }

    /// Number of joints, if the reference fixes it (`Cosine`).
    pub fn n_joints(&self) -> Option<usize> {
        match self {
            Reference::Cosine { amplitudes, .. } => Some(amplitudes.len()),
            Reference::Rounds { .. } => None,
            Reference::ScaledRounds { scale, .. } => Some(scale.len()),
        }
    }

    /// Checks the settings: positive finite periods, finite amplitudes,
    /// matching lengths, at least one round, and `n` joints for `Cosine`.
    ///
    /// # Errors
    /// [`crate::ControlError::InvalidSetting`] naming the bad value.
    pub fn validate(&self, n: usize) -> Result<(), crate::ControlError> {
        use crate::ControlError::InvalidSetting;
        let bad = |what, value| Err(InvalidSetting { what, value, why: "must be finite and positive" });
        match self {
            Reference::Cosine { amplitudes, periods, rounds } => {
                if amplitudes.len() != n || periods.len() != n {
                    return Err(InvalidSetting {
                        what: "number of trajectory amplitudes/periods",
                        value: amplitudes.len() as f64,
                        why: "must equal the number of joints",
                    });
                }
                if let Some(&t) = periods.iter().find(|t| !(t.is_finite() && **t > 0.0)) {
                    return bad("trajectory period", t);
                }
                if let Some(&a) = amplitudes.iter().find(|a| !a.is_finite()) {
                    return Err(InvalidSetting { what: "trajectory amplitude", value: a, why: "must be finite" });
                }
                if *rounds == 0 {
                    return bad("number of rounds", 0.0);
                }
            }
            Reference::Rounds { period, amplitudes } => {
                if !(period.is_finite() && *period > 0.0) {
                    return bad("round period", *period);
                }
                if amplitudes.is_empty() {
                    return bad("number of rounds", 0.0);
                }
                if let Some(&a) = amplitudes.iter().find(|a| !a.is_finite()) {
                    return Err(InvalidSetting { what: "round amplitude", value: a, why: "must be finite" });
                }
            }
            Reference::ScaledRounds { period, amplitudes, scale, offset } => {
                Reference::Rounds { period: *period, amplitudes: amplitudes.clone() }.validate(n)?;
                if scale.len() != n || offset.len() != n {
                    return Err(InvalidSetting {
                        what: "number of per-joint trajectory scales/offsets",
                        value: scale.len() as f64,
                        why: "must equal the number of joints",
                    });
                }
                if let Some(&x) = scale.iter().chain(offset).find(|x| !x.is_finite()) {
                    return Err(InvalidSetting { what: "trajectory scale or offset", value: x, why: "must be finite" });
                }
            }
        }
        Ok(())
    }

    /// The round that contains time `t` (clamped to the last round).
    pub fn round_at(&self, t: f64) -> usize {
        let k = (t / self.round_period()).floor().max(0.0) as usize;
        k.min(self.n_rounds().saturating_sub(1))
    }

    /// Writes `q_d(t)`, `qd_d(t)`, `qdd_d(t)` into `out` (no allocation):
    ///
    /// $$ q_d = A(\cos\omega t - 1),\quad \dot q_d = -A\omega\sin\omega t,\quad
    ///    \ddot q_d = -A\omega^2\cos\omega t,\qquad \omega = 2\pi/T $$
    pub fn eval(&self, t: f64, out: &mut Desired) {
        match self {
            Reference::Cosine { amplitudes, periods, .. } => {
                for i in 0..out.q.len() {
                    let w = TAU / periods[i];
                    write(&mut *out, i, amplitudes[i], w, (w * t).sin_cos());
                }
            }
            Reference::Rounds { period, amplitudes } => {
                let a = amplitudes[self.round_at(t)];
                let w = TAU / period;
                // One phase for every joint: its sine and cosine once.
                let phase = (w * t).sin_cos();
                for i in 0..out.q.len() {
                    write(&mut *out, i, a, w, phase);
                }
            }
            Reference::ScaledRounds { period, amplitudes, scale, offset } => {
                let a = amplitudes[self.round_at(t)];
                let w = TAU / period;
                let phase = (w * t).sin_cos();
                for i in 0..out.q.len() {
                    write(&mut *out, i, scale[i] * a, w, phase);
                    out.q[i] += offset[i];
                }
            }
        }
    }
}

/// Joint `i` of the reference at amplitude `a`, frequency `w`, with
/// `(sin wt, cos wt)`.
#[inline]
fn write(out: &mut Desired, i: usize, a: f64, w: f64, (s, c): (f64, f64)) {
    out.q[i] = a * (c - 1.0);
    out.qd[i] = -a * w * s;
    out.qdd[i] = -a * w * w * c;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivatives_match_finite_differences() {
        let r = Reference::Cosine { amplitudes: vec![0.8, 0.3], periods: vec![5.0, 2.0], rounds: 2 };
        let (mut a, mut b, mut c) = (Desired::zeros(2), Desired::zeros(2), Desired::zeros(2));
        let h = 1e-6;
        for k in 0..50 {
            let t = 0.17 * k as f64;
            r.eval(t, &mut a);
            r.eval(t + h, &mut b);
            r.eval(t - h, &mut c);
            for i in 0..2 {
                assert!(((b.q[i] - c.q[i]) / (2.0 * h) - a.qd[i]).abs() < 1e-7);
                assert!(((b.qd[i] - c.qd[i]) / (2.0 * h) - a.qdd[i]).abs() < 1e-6);
            }
        }
    }

    #[test]
    fn starts_at_rest_and_rounds_join_continuously() {
        let r = Reference::Rounds { period: 5.0, amplitudes: vec![0.4, 0.6, 0.8] };
        assert_eq!(r.duration(), 15.0);
        let mut d = Desired::zeros(3);
        r.eval(0.0, &mut d);
        assert_eq!(d.q, vec![0.0; 3]);
        assert_eq!(d.qd, vec![-0.0; 3]);
        // Just before and after the first boundary.
        let (mut x, mut y) = (Desired::zeros(1), Desired::zeros(1));
        r.eval(5.0 - 1e-9, &mut x);
        r.eval(5.0 + 1e-9, &mut y);
        assert!((x.q[0] - y.q[0]).abs() < 1e-8 && (x.qd[0] - y.qd[0]).abs() < 1e-7);
        // Mid-round amplitude: q = -2A at t = T/2.
        r.eval(7.5, &mut x);
        assert!((x.q[0] + 1.2).abs() < 1e-12);
        assert_eq!(r.round_at(7.5), 1);
        assert_eq!(r.round_at(100.0), 2);
        assert_eq!(r.round_amplitude(2), 0.8);
    }

    #[test]
    fn scaled_rounds_shift_and_scale_each_joint() {
        let r = Reference::ScaledRounds {
            period: 4.0,
            amplitudes: vec![0.8, 0.4],
            scale: vec![1.0, 0.5],
            offset: vec![0.0, -1.0],
        };
        assert!(r.validate(2).is_ok());
        assert!(r.validate(3).is_err());
        let plain = Reference::Rounds { period: 4.0, amplitudes: vec![0.8, 0.4] };
        let (mut a, mut b) = (Desired::zeros(2), Desired::zeros(2));
        for k in 0..40 {
            let t = 0.2 * k as f64;
            r.eval(t, &mut a);
            plain.eval(t, &mut b);
            // Joint 0 is the plain reference; joint 1 half of it, shifted.
            assert_eq!((a.q[0], a.qd[0], a.qdd[0]), (b.q[0], b.qd[0], b.qdd[0]));
            assert!((a.q[1] - (0.5 * b.q[1] - 1.0)).abs() < 1e-15);
            assert!((a.qd[1] - 0.5 * b.qd[1]).abs() < 1e-15 && (a.qdd[1] - 0.5 * b.qdd[1]).abs() < 1e-14);
        }
        // Starts at rest at the offset; bottom of round 1 at c - 2 s A.
        r.eval(0.0, &mut a);
        assert_eq!(a.q, vec![0.0, -1.0]);
        r.eval(2.0, &mut a);
        assert!((a.q[1] - (-1.0 - 2.0 * 0.5 * 0.8)).abs() < 1e-12);
    }

    #[test]
    fn validation_names_the_bad_setting() {
        let e = Reference::uniform(2, 0.8, -5.0, 4).validate(2).unwrap_err().to_string();
        assert!(e.contains("trajectory period"), "{e}");
        let e = Reference::uniform(2, 0.8, 5.0, 4).validate(3).unwrap_err().to_string();
        assert!(e.contains("number of joints"), "{e}");
        let e = Reference::Rounds { period: 5.0, amplitudes: vec![] }.validate(3).unwrap_err().to_string();
        assert!(e.contains("rounds"), "{e}");
        assert!(Reference::uniform(7, 0.8, 5.0, 4).validate(7).is_ok());
    }
}
