//! The geometry of inertial parameters (`nac-spd`): the pseudo-inertia map,
//! physical consistency, the log-det divergence, the affine-invariant metric
//! and distance, and the discrete steps of the natural law.

use crate::convert::{Matrix, Vector, matrix_out, value_error, vector_out};
use crate::input::{self, InputError};
use nac_spd::{Mat4, Vec10};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;

/// A symmetric 4x4 input.
fn mat4(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Mat4> {
    let m = Matrix::new(obj, what)?;
    Ok(input::symmetric4(what, m.shape(), m.as_slice())?)
}

/// A 10-vector input.
fn vec10(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Vec10> {
    Ok(input::vec10(what, Vector::new(obj, what)?.as_slice())?)
}

/// A pseudo-inertia given either as a symmetric `(4, 4)` matrix `P` or as
/// parameters `phi` of shape `(10,)` (then `P = f(phi)`).
fn spd_point(obj: &Bound<'_, PyAny>, what: &'static str) -> PyResult<Mat4> {
    let m = Matrix::new(obj, what)?;
    match m.shape() {
        [10] => Ok(nac_spd::pseudo_inertia(&input::vec10(what, m.as_slice())?)),
        [4, 4] => Ok(input::symmetric4(what, m.shape(), m.as_slice())?),
        s => Err(InputError::Shape { what, expected: "(4, 4) or (10,)", got: s.to_vec() }.into()),
    }
}

fn mat4_out<'py>(py: Python<'py>, m: &Mat4) -> Bound<'py, PyArray2<f64>> {
    matrix_out(py, 4, 4, input::mat4_row_major(m))
}

/// The pseudo-inertia `P = f(phi) = [[Sigma, h], [h^T, m]]`,
/// `Sigma = tr(I)/2 * 1 - I` (paper eq. 10-12).
#[pyfunction]
pub(crate) fn pseudo_inertia<'py>(py: Python<'py>, phi: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(mat4_out(py, &nac_spd::pseudo_inertia(&vec10(phi, "phi")?)))
}

/// The parameters `phi = f^-1(P)` of a symmetric 4x4 pseudo-inertia
/// (`I = tr(Sigma) * 1 - Sigma`).
#[pyfunction]
pub(crate) fn inertial_params<'py>(py: Python<'py>, p: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    Ok(vector_out(py, nac_spd::inertial_params(&mat4(p, "P")?).as_slice()))
}

/// The adjoint `B = f*(b)`: the symmetric 4x4 with `tr(f(x) B) = x . b`
/// for every `x` in R^10.
#[pyfunction]
pub(crate) fn adjoint<'py>(py: Python<'py>, b: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(mat4_out(py, &nac_spd::adjoint(&vec10(b, "b")?)))
}

/// The inverse of the adjoint: `b` with `adjoint(b) == B`.
#[pyfunction]
pub(crate) fn adjoint_inv<'py>(py: Python<'py>, b: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
    Ok(vector_out(py, nac_spd::adjoint_inv(&mat4(b, "B")?).as_slice()))
}

/// Whether `phi` is physically consistent: `f(phi)` positive-definite.
#[pyfunction]
pub(crate) fn is_consistent(phi: &Bound<'_, PyAny>) -> PyResult<bool> {
    Ok(nac_spd::is_consistent(&vec10(phi, "phi")?))
}

/// The consistency margin of `phi`: `(lambda_min, lambda_max, relative)`
/// of `f(phi)`, `relative = lambda_min / max |lambda|` in `[-1, 1]`,
/// positive exactly when consistent.
#[pyfunction]
pub(crate) fn consistency(phi: &Bound<'_, PyAny>) -> PyResult<(f64, f64, f64)> {
    let c = nac_spd::consistency(&vec10(phi, "phi")?);
    Ok((c.min_eigenvalue, c.max_eigenvalue, c.relative()))
}

/// The log-det Bregman divergence
/// `D(P || Q) = log(det Q / det P) + tr(Q^-1 P) - 4` (paper eq. 18-20).
#[pyfunction]
pub(crate) fn bregman_divergence(p: &Bound<'_, PyAny>, q: &Bound<'_, PyAny>) -> PyResult<f64> {
    nac_spd::bregman_divergence(&spd_point(p, "P")?, &spd_point(q, "Q")?).map_err(value_error)
}

/// The affine-invariant metric `g_P(X, Y) = tr(P^-1 X P^-1 Y)` (twice the
/// paper's eq. 13).
#[pyfunction]
pub(crate) fn metric(p: &Bound<'_, PyAny>, x: &Bound<'_, PyAny>, y: &Bound<'_, PyAny>) -> PyResult<f64> {
    nac_spd::metric_inner(&spd_point(p, "P")?, &mat4(x, "X")?, &mat4(y, "Y")?).map_err(value_error)
}

/// The geodesic distance `d(P1, P2) = (sum_i log^2 lambda_i(P1^-1 P2))^(1/2)`
/// (paper eq. 14).
#[pyfunction]
pub(crate) fn distance(p1: &Bound<'_, PyAny>, p2: &Bound<'_, PyAny>) -> PyResult<f64> {
    nac_spd::geodesic_distance(&spd_point(p1, "P1")?, &spd_point(p2, "P2")?).map_err(value_error)
}

/// The pullback metric `G(phi)` (10 x 10) of `g` through `f`.
#[pyfunction]
pub(crate) fn pullback_metric<'py>(py: Python<'py>, phi: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let g = nac_spd::pullback_metric(&vec10(phi, "phi")?).map_err(value_error)?;
    Ok(matrix_out(py, 10, 10, g.transpose().as_slice().to_vec()))
}

/// The natural gradient `P B P` (of `f*(b)` at `P`): the velocity of the
/// natural law `dP/dt = -(1/gamma) P B P` (eq. 27).
#[pyfunction]
pub(crate) fn natural_gradient<'py>(
    py: Python<'py>,
    p: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    Ok(mat4_out(py, &nac_spd::natural_gradient(&mat4(p, "P")?, &mat4(b, "B")?)))
}

/// One discrete step of the natural law `dP/dt = -(1/gamma) P B P` with
/// `h = dt / gamma`: `euler` (`P - h P B P`), `exact-inverse`
/// (`(P^-1 + h B)^-1`) or `retraction`
/// (`P^1/2 expm(-h P^1/2 B P^1/2) P^1/2`).
#[pyfunction]
#[pyo3(signature = (p, b, h, step = "euler"))]
pub(crate) fn natural_step<'py>(
    py: Python<'py>,
    p: &Bound<'py, PyAny>,
    b: &Bound<'py, PyAny>,
    h: f64,
    step: &str,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let step = input::natural_step(step)?;
    let h = input::check_scalar("h", h, false)?;
    let next = step.apply(&mat4(p, "P")?, &mat4(b, "B")?, h).map_err(value_error)?;
    Ok(mat4_out(py, &next))
}
