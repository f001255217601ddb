//! Geometric identification of inertial parameters from data (after Lee,
//! Wensing and Park, "Geometric Robot Dynamic Identification: A Convex
//! Programming Approach", IEEE T-RO 2020): least squares on the torque
//! equations, regularised by the log-det divergence to a prior,
//!
//! $$ \min_{P_i \succ 0}\ \frac{1}{2N}\|Y\Phi(P) - \tau\|^2_{\Sigma} + \gamma \sum_i D(P_i \,\|\, P_{0,i}) \ \big(-\ \mu \sum_i \log \operatorname{tr}(Q_i P_i)\big), $$
//!
//! a convex problem solved by damped Newton in the positive-definite cone.
//! The data term fixes the identifiable combinations of the parameters, the
//! divergence the rest (to the prior), and every iterate is physically
//! consistent.
//!
//! - [`Samples`] and [`Dataset`]: the stacked equations, from the
//!   inverse-dynamics regressor (with `qdd`) or the filtered momentum form
//!   (without; [`nac_multibody::FilteredRegressor`]).
//! - [`Objective`]: `J`, its gradient and Hessian.
//! - [`identify`] (with [`newton::solve`] inside) and the baseline
//!   [`least_squares`].
//! - [`BoundingEllipsoid`]: the optional realisability constraint.
//! - [`Statistics`] and [`identify_from_statistics`]: the same problem from
//!   sufficient statistics (`A^T A`, `A^T y`, `y^T y`, with optional
//!   exponential forgetting), at a cost independent of the number of
//!   samples (the indirect adaptive scheme of `nac-control`).
//!
//! Conventions are those of the workspace: `phi = [m, h, I_xx, I_yy, I_zz,
//! I_xy, I_yz, I_zx]` about the link frame's origin; `D` and the metric
//! without the factor 1/2. This crate does no I/O.

mod dataset;
mod ellipsoid;
mod error;
mod least_squares;
pub mod newton;
mod objective;
mod statistics;

pub use dataset::{Dataset, Samples, TorqueForm};
pub use ellipsoid::{BoundingEllipsoid, point_mass};
pub use error::IdentifyError;
pub use least_squares::{LeastSquares, least_squares};
pub use newton::{NewtonOptions, NewtonResult};
pub use objective::{Objective, ObjectiveParts};
pub use statistics::Statistics;

use nac_multibody::Model;
use nac_spd::{Vec10, consistency};

/// Settings of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct IdentifyOptions {
    /// The divergence weight `gamma` (> 0), relative to the data term
    /// `|A x - y|^2 / (2N)` (a mean over samples, so `gamma` does not
    /// depend on how many there are).
    pub gamma: f64,
    /// Bounding ellipsoids, one per identified link, with the barrier weight
    /// `mu`.
    pub ellipsoids: Option<(Vec<BoundingEllipsoid>, f64)>,
    /// The Newton iteration.
    pub newton: NewtonOptions,
}

impl Default for IdentifyOptions {
    fn default() -> Self {
        Self { gamma: 1e-6, ellipsoids: None, newton: NewtonOptions::default() }
    }
}

/// The result of [`identify`].
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The identified bodies.
    pub links: Vec<usize>,
    /// One `phi` per identified link (in `links` order).
    pub params: Vec<Vec10>,
    /// The solver's report: iterations, gradient norm, Newton decrement,
    /// objective history.
    pub newton: NewtonResult,
    /// The objective at the result, by parts (data term from the residual).
    pub objective: ObjectiveParts,
    /// Root-mean-square weighted torque residual on the data.
    pub fit_rms: f64,
    /// The same relative to the root-mean-square of the torques.
    pub fit_relative: f64,
    /// Smallest relative eigenvalue of each `f(phi)` (positive: consistent).
    pub margins: Vec<f64>,
}

/// Identifies the links of `dataset` from the prior `prior` (one `phi` per
/// identified link, physically consistent, inside its ellipsoid if any),
/// starting the Newton iteration at the prior. `model` names the links in
/// errors.
///
/// # Errors
/// [`IdentifyError::InconsistentPrior`], [`IdentifyError::PriorOutsideEllipsoid`],
/// [`IdentifyError::InvalidSetting`], [`IdentifyError::SingularHessian`].
pub fn identify(
    model: &Model,
    dataset: &Dataset,
    prior: &[Vec10],
    options: &IdentifyOptions,
) -> Result<Identification, IdentifyError> {
    let links = dataset.links().to_vec();
    let name = |k: usize| model.body_name(links[k]).to_string();
    let qs = check_prior(prior, options, &name)?;
    let objective = Objective::new(dataset, prior, options.gamma, qs.as_ref().map(|(q, mu)| (&q[..], *mu)))?;
    let x0: Vec<f64> = prior.iter().flat_map(|p| p.iter().copied()).collect();
    let j0 = objective.value_exact(dataset, &x0).map(|p| p.total).unwrap_or(f64::INFINITY);
    let newton = newton::solve(&objective, prior, j0, options.newton)?;
    let x: Vec<f64> = newton.params.iter().flat_map(|p| p.iter().copied()).collect();
    let objective_parts = objective.value_exact(dataset, &x).expect("Newton iterates stay feasible");
    let (fit_rms, fit_relative) = dataset.fit(&x);
    let margins = newton.params.iter().map(|p| consistency(p).relative()).collect();
    Ok(Identification {
        links,
        params: newton.params.clone(),
        newton,
        objective: objective_parts,
        fit_rms,
        fit_relative,
        margins,
    })
}

/// Checks that every prior is consistent and inside its ellipsoid; returns
/// the ellipsoids' `Q` matrices with the barrier weight.
type Barrier = Option<(Vec<nac_spd::Mat4>, f64)>;

fn check_prior(
    prior: &[Vec10],
    options: &IdentifyOptions,
    name: &dyn Fn(usize) -> String,
) -> Result<Barrier, IdentifyError> {
    for (k, phi) in prior.iter().enumerate() {
        let c = consistency(phi).relative();
        if c.is_nan() || c <= 0.0 || nac_spd::Cholesky4::new(&nac_spd::pseudo_inertia(phi)).is_none() {
            return Err(IdentifyError::InconsistentPrior { link: name(k), relative: c });
        }
    }
    if let Some((e, _)) = &options.ellipsoids {
        for (k, (ell, phi)) in e.iter().zip(prior).enumerate() {
            let m = ell.margin(phi);
            if m.is_nan() || m <= 0.0 {
                return Err(IdentifyError::PriorOutsideEllipsoid { link: name(k), value: m });
            }
        }
    }
    Ok(options.ellipsoids.as_ref().map(|(e, mu)| (e.iter().map(|e| e.q_matrix()).collect(), *mu)))
}

/// Identification from sufficient statistics ([`Statistics`]): the same
/// objective as [`identify`] (data term `(x^T S_AA x - 2 S_Ay^T x + S_yy) /
/// (2 S_w)`, divergence to `prior`, optional ellipsoids) and the same damped
/// Newton method, started at `start` (one consistent `phi` per link, inside
/// its ellipsoid; `None`: the prior). Costs `O((10 L)^3)` per Newton step
/// whatever the number of samples behind the statistics. Links are named
/// `#k` (their position in `prior`) in errors.
///
/// # Errors
/// [`IdentifyError::InconsistentPrior`], [`IdentifyError::PriorOutsideEllipsoid`],
/// [`IdentifyError::InvalidSetting`] (empty statistics, wrong counts, an
/// infeasible start), [`IdentifyError::SingularHessian`].
pub fn identify_from_statistics(
    stats: &Statistics,
    prior: &[Vec10],
    start: Option<&[Vec10]>,
    options: &IdentifyOptions,
) -> Result<NewtonResult, IdentifyError> {
    let name = |k: usize| format!("#{k}");
    let qs = check_prior(prior, options, &name)?;
    let objective = Objective::from_statistics(stats, prior, options.gamma, qs.as_ref().map(|(q, mu)| (&q[..], *mu)))?;
    let start = start.unwrap_or(prior);
    let x0: Vec<f64> = start.iter().flat_map(|p| p.iter().copied()).collect();
    let j0 = objective.value(&x0).map(|p| p.total).unwrap_or(f64::INFINITY);
    newton::solve(&objective, start, j0, options.newton)
}
