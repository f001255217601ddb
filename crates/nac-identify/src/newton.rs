//! Damped Newton's method on the convex identification problem.
//!
//! From the prior `x_0` (feasible by assumption), each iteration solves
//! `nabla^2 J(x) d = -nabla J(x)` by Cholesky (faer), whose success also
//! certifies that the Hessian is positive-definite, computes the Newton
//! decrement `lambda^2 = -nabla J . d`, and stops when `lambda^2 / 2` (an
//! estimate of `J(x) - J*` for a self-concordant function, the optimality
//! measure reported) is below the tolerance. Otherwise it backtracks,
//! `t = 1, 1/2, 1/4, ...`, until `x + t d` is feasible (every `f(phi_i)`
//! positive-definite by Cholesky, every ellipsoid constraint strictly
//! satisfied) and the Armijo condition
//! `J(x + t d) - J(x) <= alpha t nabla J . d` holds (`alpha = 1/4`), the
//! change being computed without cancellation ([`Objective::change`]). The
//! log-det term is a barrier of the cone, so the iterates stay
//! positive-definite and the objective decreases at every step.

use crate::IdentifyError;
use crate::objective::{Objective, block};
use faer::Mat;
use faer::linalg::solvers::Solve;
use nac_spd::Vec10;

/// Settings of the Newton iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NewtonOptions {
    /// At most this many iterations.
    pub max_iterations: usize,
    /// Stop when `lambda^2 / 2 <= tolerance * max(1, |J(x_0)|)`.
    pub tolerance: f64,
}

impl Default for NewtonOptions {
    fn default() -> Self {
        Self { max_iterations: 100, tolerance: 1e-15 }
    }
}

/// The result of [`solve`].
#[derive(Clone, Debug, PartialEq)]
pub struct NewtonResult {
    /// The minimiser, one `phi` per identified link.
    pub params: Vec<Vec10>,
    /// Newton iterations taken (steps, not counting the final check).
    pub iterations: usize,
    /// `|nabla J|` at the result.
    pub gradient_norm: f64,
    /// `lambda^2 / 2` at the result (the optimality measure).
    pub newton_decrement: f64,
    /// `J` at the start and after every step (each step's change added to
    /// the exact starting value).
    pub history: Vec<f64>,
    /// Whether the tolerance was reached (otherwise the iteration limit was
    /// hit or the line search could not decrease `J` to working precision).
    pub converged: bool,
}

/// Minimises `objective` from `start` (one `phi` per identified link, which
/// must be feasible), with `j0`, the objective there (for the history).
///
/// # Errors
/// [`IdentifyError::InvalidSetting`] if `start` is not feasible,
/// [`IdentifyError::SingularHessian`] if the Newton system cannot be factored.
pub fn solve(
    objective: &Objective,
    start: &[Vec10],
    j0: f64,
    options: NewtonOptions,
) -> Result<NewtonResult, IdentifyError> {
    let dim = objective.dim();
    let mut x: Vec<f64> = start.iter().flat_map(|p| p.iter().copied()).collect();
    if x.len() != dim || !objective.feasible(&x) {
        return Err(IdentifyError::InvalidSetting {
            what: "starting point",
            value: x.len() as f64,
            why: "must have one consistent phi per identified link, inside its ellipsoid",
        });
    }
    let stop = options.tolerance * j0.abs().max(1.0);
    let mut grad = vec![0.0; dim];
    let mut history = vec![j0];
    let mut j = j0;
    let mut converged = false;
    let mut iterations = 0;
    let mut decrement;
    loop {
        objective.gradient(&x, &mut grad)?;
        let hess = objective.hessian(&x)?;
        let llt = hess.llt(faer::Side::Lower).map_err(|_| IdentifyError::SingularHessian { iteration: iterations })?;
        let rhs = Mat::from_fn(dim, 1, |i, _| -grad[i]);
        let d = llt.solve(&rhs);
        let d: Vec<f64> = (0..dim).map(|i| d[(i, 0)]).collect();
        let slope: f64 = grad.iter().zip(&d).map(|(g, s)| g * s).sum();
        decrement = 0.5 * (-slope).max(0.0);
        if decrement <= stop {
            converged = true;
            break;
        }
        if iterations >= options.max_iterations {
            break;
        }
        // Backtracking: feasibility first (Cholesky inside `change`), then Armijo.
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..60 {
            let step: Vec<f64> = d.iter().map(|s| t * s).collect();
            if let Some(delta) = objective.change(&x, &step)
                && delta <= 0.25 * t * slope
            {
                accepted = Some((step, delta));
                break;
            }
            t *= 0.5;
        }
        let Some((step, delta)) = accepted else {
            // No decrease to working precision: x is optimal up to rounding.
            converged = decrement <= 1e-6 * j0.abs().max(1.0);
            break;
        };
        for (xi, s) in x.iter_mut().zip(&step) {
            *xi += s;
        }
        j += delta;
        history.push(j);
        iterations += 1;
    }
    let gradient_norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    let params = (0..dim / 10).map(|i| block(&x, i)).collect();
    Ok(NewtonResult { params, iterations, gradient_norm, newton_decrement: decrement, history, converged })
}
