//! The indirect baseline (paper sec. V-B): a batch least-squares fit of the
//! adapted links' parameters from a recorded run.

use crate::ControlError;
use crate::simulate::Record;
use faer::Mat;
use faer::linalg::solvers::SolveLstsq;
use nac_multibody::{Data, Model, regressor};
use nac_spd::{Vec10, bregman_divergence_params, consistency};

/// The result of [`fit_least_squares`].
#[derive(Clone, Debug, PartialEq)]
pub struct LeastSquaresFit {
    /// The fitted parameters of each adapted link.
    pub params: Vec<Vec10>,
    /// Smallest relative eigenvalue of each fitted `f(phi)` (negative: inconsistent).
    pub consistency: Vec<f64>,
    /// `sum_i D(f(phi_i) || f(phi_fit_i))` against the truth (infinite if any
    /// fit is inconsistent).
    pub divergence: f64,
    /// Numerical rank of the stacked regressor (at most `10 * links`); the
    /// fit of the unidentifiable directions is the minimum-norm-like basic
    /// solution of column-pivoted QR.
    pub rank: usize,
    /// Root-mean-square torque residual (N m).
    pub residual_rms: f64,
}

/// Fits `phi_i` of the bodies `links` by least squares from the samples of
/// `record`: stacked rows of the inverse-dynamics regressor
/// `Y(q, qd, qdd)` (the Slotine-Li regressor at `v = qd`) against the applied
/// torques, with the other links' (known) contributions subtracted using
/// `known`, the true model. Solved by column-pivoted QR (faer).
///
/// # Errors
/// [`ControlError::InvalidSetting`] if the record is empty or holds non-finite
/// samples; [`ControlError::UnknownLink`] for a bad link index.
pub fn fit_least_squares(known: &Model, links: &[usize], record: &Record) -> Result<LeastSquaresFit, ControlError> {
    let n = known.nv();
    let samples = record.t.len();
    if samples == 0 || links.is_empty() {
        return Err(ControlError::InvalidSetting {
            what: "least-squares data",
            value: samples as f64,
            why: "needs recorded samples and at least one link",
        });
    }
    if let Some(&b) = links.iter().find(|&&b| b >= n) {
        return Err(ControlError::UnknownLink(format!("index {b}")));
    }
    let cols = 10 * links.len();
    let rows = samples * n;
    let mut a = Mat::<f64>::zeros(rows, cols);
    let mut rhs = Mat::<f64>::zeros(rows, 1);
    let mut data = Data::new(known);
    let phi_all = known.params();
    for s in 0..samples {
        let q = &record.q[s * n..(s + 1) * n];
        let qd = &record.qd[s * n..(s + 1) * n];
        let qdd = &record.qdd[s * n..(s + 1) * n];
        let tau = &record.torque[s * n..(s + 1) * n];
        if !(q.iter().chain(qd).chain(qdd).chain(tau)).all(|x| x.is_finite()) {
            return Err(ControlError::InvalidSetting {
                what: "recorded sample time",
                value: record.t[s],
                why: "the sample holds non-finite values",
            });
        }
        let y = regressor(known, &mut data, q, qd, qdd)?;
        for j in 0..n {
            let row = s * n + j;
            // Torque minus the known links' share.
            let mut known_part = 0.0;
            for c in 0..10 * n {
                if !links.contains(&(c / 10)) {
                    known_part += y[(j, c)] * phi_all[c];
                }
            }
            rhs[(row, 0)] = tau[j] - known_part;
            for (k, &b) in links.iter().enumerate() {
                for p in 0..10 {
                    a[(row, 10 * k + p)] = y[(j, 10 * b + p)];
                }
            }
        }
    }
    let qr = a.col_piv_qr();
    let r = qr.R();
    let rmax = (0..cols.min(rows)).map(|i| r[(i, i)].abs()).fold(0.0, f64::max);
    let rank = (0..cols.min(rows)).filter(|&i| r[(i, i)].abs() > 1e-10 * rmax).count();
    let x = qr.solve_lstsq(&rhs);
    let resid = &a * &x - &rhs;
    let residual_rms = (resid.squared_norm_l2() / rows as f64).sqrt();
    let params: Vec<Vec10> = (0..links.len()).map(|k| Vec10::from_fn(|p, _| x[(10 * k + p, 0)])).collect();
    let consistency: Vec<f64> = params.iter().map(|p| consistency(p).relative()).collect();
    let mut divergence = 0.0;
    for (k, &b) in links.iter().enumerate() {
        match bregman_divergence_params(known.link_params(b), &params[k]) {
            Ok(d) => divergence += d,
            Err(_) => {
                divergence = f64::INFINITY;
                break;
            }
        }
    }
    Ok(LeastSquaresFit { params, consistency, divergence, rank, residual_rms })
}
