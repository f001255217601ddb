//! NumPy arrays in and out, and Rust errors as Python exceptions.
//!
//! Inputs: a C-contiguous `float64` array is read in place (no copy);
//! anything else array-like (lists, other dtypes, strided views) is first
//! converted by `numpy.ascontiguousarray(x, dtype=float64)`. Outputs are new
//! C-contiguous `float64` arrays; matrices built in Rust are handed to NumPy
//! without a further copy (`IntoPyArray` moves the buffer).
//!
//! Errors: bad input is `ValueError`, a file that cannot be read or written
//! is `OSError` (`FileNotFoundError` when it is missing); the message is
//! the Rust error's text.

use crate::input::InputError;
use nac_experiments::ExperimentError;
use nac_multibody::ModelError;
use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::exceptions::{PyFileNotFoundError, PyOSError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;

/// `ValueError` with the message of `e`.
pub(crate) fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// `OSError` (or `FileNotFoundError`) for an I/O error, with `message`.
pub(crate) fn os_error(source: &std::io::Error, message: String) -> PyErr {
    if source.kind() == std::io::ErrorKind::NotFound {
        PyFileNotFoundError::new_err(message)
    } else {
        PyOSError::new_err(message)
    }
}

/// A model error: `OSError` if the file could not be read, else `ValueError`.
pub(crate) fn model_error(e: ModelError) -> PyErr {
    match &e {
        ModelError::Unreadable { source, .. } => os_error(source, e.to_string()),
        _ => value_error(e),
    }
}

/// An experiment error: `OSError` for file-system trouble (the experiment
/// file, the robot file, the output folder), else `ValueError`.
pub(crate) fn experiment_error(e: ExperimentError) -> PyErr {
    match &e {
        ExperimentError::Io { source, .. } => os_error(source, e.to_string()),
        ExperimentError::Model { source: ModelError::Unreadable { source, .. }, .. } => os_error(source, e.to_string()),
        _ => value_error(e),
    }
}

impl From<InputError> for PyErr {
    fn from(e: InputError) -> Self {
        value_error(e)
    }
}

/// A read-only view of `obj` as a C-contiguous `float64` array of any
/// dimension: `obj` itself when it already is one, else a converted copy.
pub(crate) fn array<'py>(obj: &Bound<'py, PyAny>, what: &'static str) -> PyResult<PyReadonlyArrayDyn<'py, f64>> {
    if let Ok(a) = obj.cast::<PyArrayDyn<f64>>()
        && a.is_c_contiguous()
    {
        return a.try_readonly().map_err(value_error);
    }
    let py = obj.py();
    // NumPy would read `None` as NaN and a complex array as its real part
    // (with only a warning): refuse both, naming the argument.
    if obj.is_none() {
        return Err(PyTypeError::new_err(format!("`{what}` is None; expected an array of floats")));
    }
    static ISCOMPLEXOBJ: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let iscomplex = ISCOMPLEXOBJ
        .get_or_try_init(py, || -> PyResult<_> { Ok(py.import("numpy")?.getattr("iscomplexobj")?.unbind()) })?;
    // (An object `iscomplexobj` cannot inspect goes on to the conversion,
    // whose error names the argument.)
    if iscomplex.bind(py).call1((obj,)).and_then(|r| r.is_truthy()).unwrap_or(false) {
        return Err(PyTypeError::new_err(format!("`{what}` holds complex values; expected real floats")));
    }
    static ASCONTIGUOUS: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    let f = ASCONTIGUOUS
        .get_or_try_init(py, || -> PyResult<_> { Ok(py.import("numpy")?.getattr("ascontiguousarray")?.unbind()) })?;
    let converted = f
        .bind(py)
        .call1((obj, "float64"))
        .map_err(|e| value_error(format!("`{what}` cannot be read as a float64 array: {}", e.value(py))))?;
    let a = converted.cast_into::<PyArrayDyn<f64>>().map_err(value_error)?;
    a.try_readonly().map_err(value_error)
}

/// A 1-D input of `obj`: its contiguous entries. Lengths are checked by the
/// caller (or by the Rust function it calls).
pub(crate) struct Vector<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
}

impl<'py> Vector<'py> {
    /// Reads `obj` as a 1-D `float64` array with finite entries.
    pub(crate) fn new(obj: &Bound<'py, PyAny>, what: &'static str) -> PyResult<Self> {
        let array = array(obj, what)?;
        if array.ndim() != 1 {
            return Err(InputError::Shape { what, expected: "(n,)", got: array.shape().to_vec() }.into());
        }
        let v = Self { array };
        crate::input::check_finite(what, v.as_slice())?;
        Ok(v)
    }

    /// The entries (contiguous by construction).
    pub(crate) fn as_slice(&self) -> &[f64] {
        self.array.as_slice().expect("arrays are made C-contiguous on input")
    }
}

/// A 2-D (or any) input: its shape and its entries in C order.
pub(crate) struct Matrix<'py> {
    array: PyReadonlyArrayDyn<'py, f64>,
}

impl<'py> Matrix<'py> {
    /// Reads `obj` as a `float64` array with finite entries.
    pub(crate) fn new(obj: &Bound<'py, PyAny>, what: &'static str) -> PyResult<Self> {
        let m = Self { array: array(obj, what)? };
        crate::input::check_finite(what, m.as_slice())?;
        Ok(m)
    }

    /// The shape.
    pub(crate) fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    /// The entries in C order.
    pub(crate) fn as_slice(&self) -> &[f64] {
        self.array.as_slice().expect("arrays are made C-contiguous on input")
    }
}

/// A 1-D `float64` array owned by Python.
pub(crate) type Array1<'py> = Bound<'py, PyArray1<f64>>;

/// A new 1-D array holding `x`.
pub(crate) fn vector_out<'py>(py: Python<'py>, x: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, x)
}

/// A new `rows x cols` array from entries in C order (the buffer is moved,
/// not copied).
pub(crate) fn matrix_out<'py>(py: Python<'py>, rows: usize, cols: usize, x: Vec<f64>) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_vec((rows, cols), x).expect("the caller passes rows * cols entries").into_pyarray(py)
}
