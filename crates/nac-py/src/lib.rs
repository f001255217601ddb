//! Python bindings of `nac`: the compiled module `nac._nac`, wrapped by the
//! pure-Python package `nac` (`python/nac`).
//!
//! Everything takes and returns C-contiguous `float64` NumPy arrays
//! (inputs that already are such arrays are read in place). Dynamics are
//! module-level functions in Pinocchio's style, `nac.rnea(model, q, qd,
//! qdd)`, with the work buffers kept inside the `Model`. Errors are Python
//! exceptions carrying the Rust error's message: `ValueError` for bad input
//! (wrong length or shape, non-finite values, unknown names, inconsistent
//! parameters), `TypeError` for `None` or complex values where an array
//! of floats is expected, `OSError` for files.
//!
//! The conventions are those of the workspace: per body
//! `phi = [m, h_x, h_y, h_z, I_xx, I_yy, I_zz, I_xy, I_yz, I_zx]` with the
//! inertia about the body frame's origin, `P = f(phi)` the 4x4
//! pseudo-inertia, and the metric `tr(P^-1 X P^-1 Y)`.
//!
//! # Unsafe code
//! None, and none allowed: the crate is `#![forbid(unsafe_code)]`, stricter
//! than the workspace's `deny`. PyO3's attribute macros (`#[pymodule]`,
//! `#[pyclass]`, `#[pymethods]`, `#[pyfunction]`) do expand to `unsafe` FFI
//! glue, but PyO3 0.30 gives those `unsafe` tokens the macro's own span, so
//! the lint does not see them as this crate's code and no `allow` is
//! needed (see `docs/dependencies.md`).

#![forbid(unsafe_code)]

mod control;
mod convert;
pub mod input;
mod model;
mod spd;
mod sweep;

use pyo3::prelude::*;

/// The compiled core of the `nac` package.
#[pymodule]
fn _nac(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<model::PyModel>()?;
    m.add_class::<control::PyController>()?;
    m.add_function(wrap_pyfunction!(model::rnea, m)?)?;
    m.add_function(wrap_pyfunction!(model::gravity, m)?)?;
    m.add_function(wrap_pyfunction!(model::nonlinear_effects, m)?)?;
    m.add_function(wrap_pyfunction!(model::crba, m)?)?;
    m.add_function(wrap_pyfunction!(model::aba, m)?)?;
    m.add_function(wrap_pyfunction!(model::plant_aba, m)?)?;
    m.add_function(wrap_pyfunction!(model::coriolis_matrix, m)?)?;
    m.add_function(wrap_pyfunction!(model::regressor, m)?)?;
    m.add_function(wrap_pyfunction!(model::slotine_li, m)?)?;
    m.add_function(wrap_pyfunction!(model::slotine_li_regressor, m)?)?;
    m.add_function(wrap_pyfunction!(model::slotine_li_with_adjoint, m)?)?;
    m.add_function(wrap_pyfunction!(model::kinetic_energy, m)?)?;
    m.add_function(wrap_pyfunction!(model::potential_energy, m)?)?;
    m.add_function(wrap_pyfunction!(spd::pseudo_inertia, m)?)?;
    m.add_function(wrap_pyfunction!(spd::inertial_params, m)?)?;
    m.add_function(wrap_pyfunction!(spd::adjoint, m)?)?;
    m.add_function(wrap_pyfunction!(spd::adjoint_inv, m)?)?;
    m.add_function(wrap_pyfunction!(spd::is_consistent, m)?)?;
    m.add_function(wrap_pyfunction!(spd::consistency, m)?)?;
    m.add_function(wrap_pyfunction!(spd::bregman_divergence, m)?)?;
    m.add_function(wrap_pyfunction!(spd::metric, m)?)?;
    m.add_function(wrap_pyfunction!(spd::distance, m)?)?;
    m.add_function(wrap_pyfunction!(spd::pullback_metric, m)?)?;
    m.add_function(wrap_pyfunction!(spd::natural_gradient, m)?)?;
    m.add_function(wrap_pyfunction!(spd::natural_step, m)?)?;
    m.add_function(wrap_pyfunction!(control::simulate, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
