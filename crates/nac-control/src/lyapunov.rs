//! The continuous Lyapunov equation `A^T P + P A = -Q` (dense, faer).

use crate::ControlError;
use faer::Mat;
use faer::linalg::solvers::Solve;
use nalgebra::DMatrix;

/// Solves `A^T P + P A = -Q` for `P` by its Kronecker form
/// `(1 (x) A^T + A^T (x) 1) vec(P) = -vec(Q)` with a partial-pivoting LU
/// (faer). Meant for the small systems of computed-torque control (`2n`
/// states); the cost is `O(m^6)` for `m = 2n`, milliseconds for `n = 7`.
/// The result is symmetrised and checked positive-definite, which holds
/// exactly when `A` is Hurwitz and `Q` is positive-definite.
///
/// # Errors
/// [`ControlError::Lyapunov`] if the matrices are not square of one size,
/// the system is singular, or the solution is not positive-definite.
pub fn solve_lyapunov(a: &DMatrix<f64>, q: &DMatrix<f64>) -> Result<DMatrix<f64>, ControlError> {
    let m = a.nrows();
    if a.ncols() != m || q.nrows() != m || q.ncols() != m {
        return Err(ControlError::Lyapunov(format!(
            "A is {}x{} and Q is {}x{}; both must be square of the same size",
            a.nrows(),
            a.ncols(),
            q.nrows(),
            q.ncols()
        )));
    }
    let mm = m * m;
    // Column-major vec: vec(P)[i + m j] = P[i, j].
    let mut k = Mat::<f64>::zeros(mm, mm);
    for j in 0..m {
        for i in 0..m {
            let row = i + m * j;
            // (A^T P)[i, j] = sum_l A[l, i] P[l, j]
            for l in 0..m {
                k[(row, l + m * j)] += a[(l, i)];
            }
            // (P A)[i, j] = sum_l P[i, l] A[l, j]
            for l in 0..m {
                k[(row, i + m * l)] += a[(l, j)];
            }
        }
    }
    let mut rhs = Mat::<f64>::zeros(mm, 1);
    for j in 0..m {
        for i in 0..m {
            rhs[(i + m * j, 0)] = -q[(i, j)];
        }
    }
    k.partial_piv_lu().solve_in_place(&mut rhs);
    let mut p = DMatrix::zeros(m, m);
    for j in 0..m {
        for i in 0..m {
            p[(i, j)] = rhs[(i + m * j, 0)];
        }
    }
    if !p.iter().all(|x| x.is_finite()) {
        return Err(ControlError::Lyapunov(
            "the Kronecker system is singular (A has eigenvalues summing to zero)".into(),
        ));
    }
    let p = (&p + p.transpose()) * 0.5;
    let residual = (a.transpose() * &p + &p * a + q).norm();
    if residual > 1e-8 * (1.0 + q.norm()) {
        return Err(ControlError::Lyapunov(format!("the solve is inaccurate (residual {residual:.3e})")));
    }
    if p.clone().cholesky().is_none() {
        return Err(ControlError::Lyapunov("the solution is not positive-definite (A is not Hurwitz)".into()));
    }
    Ok(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scalar_case() {
        // a p + p a = -q  =>  p = q / (-2a)
        let p = solve_lyapunov(&DMatrix::from_element(1, 1, -3.0), &DMatrix::from_element(1, 1, 2.0)).unwrap();
        assert!((p[(0, 0)] - 1.0 / 3.0).abs() < 1e-14);
    }

    #[test]
    fn second_order_error_dynamics() {
        // A = [[0, 1], [-kp, -kv]], Q = 1: closed form (e.g. Spong et al., sec. 8.4)
        // p11 = (kp^2 + kp + kv^2) / (2 kp kv), p12 = 1/(2 kp), p22 = (1 + kp) / (2 kp kv).
        let (kp, kv) = (25.0, 10.0);
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -kp, -kv]);
        let p = solve_lyapunov(&a, &DMatrix::identity(2, 2)).unwrap();
        assert!((p[(0, 0)] - (kp * kp + kp + kv * kv) / (2.0 * kp * kv)).abs() < 1e-12);
        assert!((p[(0, 1)] - 1.0 / (2.0 * kp)).abs() < 1e-12);
        assert!((p[(1, 1)] - (1.0 + kp) / (2.0 * kp * kv)).abs() < 1e-12);
    }

    #[test]
    fn unstable_or_malformed_systems_are_refused() {
        let a = DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 4.0, -1.0]);
        let e = solve_lyapunov(&a, &DMatrix::identity(2, 2)).unwrap_err().to_string();
        assert!(e.contains("Hurwitz") || e.contains("singular"), "{e}");
        let e = solve_lyapunov(&DMatrix::identity(2, 2), &DMatrix::identity(3, 3)).unwrap_err().to_string();
        assert!(e.contains("square"), "{e}");
    }
}
