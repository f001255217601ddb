//! Damped Newton's method on the convex identification problem.
//!
//! From the prior `x_0` (feasible by assumption), each iteration solves
//! `nabla^2 J(x) d = -nabla J(x)` by Cholesky (faer), in the iterate's
//! affine-invariant frame (`newton_direction`), whose success also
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
    /// hit, the line search could not decrease `J` to working precision, or
    /// the Newton system at an iterate near the cone's boundary could not be
    /// factored even after scaling: the last iterate is returned, and
    /// `newton_decrement` is NaN).
    pub converged: bool,
}

/// Solves `hess d = -grad` in the affine-invariant frame of the current
/// iterate. Per link, with `P = f(phi) = C C^T` (Cholesky) and an
/// orthonormal basis `E_k` of the symmetric 4x4 matrices
/// (`tr(E_j E_k) = delta_jk`), the columns `t_k = f^-1(C E_k C^T)` form the
/// block-diagonal change of variables `d = T y`, in which the divergence's
/// Hessian is exactly the identity, `T^T G(phi) T = 1`, because
/// `tr(P^-1 C E_j C^T P^-1 C E_k C^T) = tr(E_j E_k)`. The system
/// `(T^T hess T) y = -T^T grad` is then `T^T H_data T + gamma 1 (+ barrier)`,
/// whose condition number no longer grows like that of `P^-2` near the
/// cone's boundary (where the plain Hessian is too ill-conditioned to
/// factor). The direction is the same Newton direction in exact arithmetic.
/// `None` if the factorisation still fails or `x` is outside the cone.
fn newton_direction(objective: &Objective, grad: &[f64], x: &[f64]) -> Result<Option<Vec<f64>>, IdentifyError> {
    let dim = grad.len();
    let mut t = Mat::<f64>::zeros(dim, dim);
    for link in 0..dim / 10 {
        let Some(chol) = nac_spd::Cholesky4::new(&nac_spd::pseudo_inertia(&block(x, link))) else {
            return Ok(None);
        };
        let c = chol.l();
        for (k, e) in symmetric_basis().iter().enumerate() {
            let col = nac_spd::inertial_params(&(c * e * c.transpose()));
            for r in 0..10 {
                t[(10 * link + r, 10 * link + k)] = col[r];
            }
        }
    }
    let scaled = objective.scaled_hessian(x, &t)?;
    let Ok(llt) = scaled.llt(faer::Side::Lower) else { return Ok(None) };
    let rhs = t.transpose() * Mat::from_fn(dim, 1, |i, _| -grad[i]);
    let y = llt.solve(rhs);
    let d = &t * y;
    let d: Vec<f64> = (0..dim).map(|i| d[(i, 0)]).collect();
    Ok(d.iter().all(|v| v.is_finite()).then_some(d))
}

/// An orthonormal basis of the symmetric 4x4 matrices under `tr(A B)`:
/// `e_i e_i^T`, and `(e_i e_j^T + e_j e_i^T) / sqrt 2` for `i < j`.
fn symmetric_basis() -> [nac_spd::Mat4; 10] {
    let mut out = [nac_spd::Mat4::zeros(); 10];
    let mut k = 0;
    for i in 0..4 {
        for j in i..4 {
            if i == j {
                out[k][(i, i)] = 1.0;
            } else {
                out[k][(i, j)] = std::f64::consts::FRAC_1_SQRT_2;
                out[k][(j, i)] = std::f64::consts::FRAC_1_SQRT_2;
            }
            k += 1;
        }
    }
    out
}

/// Minimises `objective` from `start` (one `phi` per identified link, which
/// must be feasible), with `j0`, the objective there (for the history).
///
/// # Errors
/// [`IdentifyError::InvalidSetting`] if `start` is not feasible,
/// [`IdentifyError::SingularHessian`] if the Newton system cannot be
/// factored at the start (later, the iteration stops at the last iterate).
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
        let Some(d) = newton_direction(objective, &grad, &x)? else {
            if iterations == 0 {
                return Err(IdentifyError::SingularHessian { iteration: 0 });
            }
            // Past the first step every iterate has decreased J: stop at the
            // last one, not converged (it is near the cone's boundary).
            decrement = f64::NAN;
            break;
        };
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
