//! Checks and conversions of the bindings that do not touch Python: lengths,
//! shapes, finiteness, symmetry, names, and the row-major (C order) layout
//! NumPy uses against nalgebra's column-major one. Kept free of PyO3 so that
//! `cargo test` exercises it like any other Rust code; `errors.rs` turns a
//! [`InputError`] into a Python `ValueError` with the same message.

use nac_control::AdaptationLaw;
use nac_control::Integrator;
use nac_spd::update::NaturalStep;
use nac_spd::{Mat4, Vec10};
use nalgebra::{DMatrix, Matrix6xX};
use thiserror::Error;

/// Bad input from the caller: becomes `ValueError`.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum InputError {
    /// A vector of the wrong length.
    #[error("`{what}` has length {got}, expected {expected}")]
    Length {
        /// The argument.
        what: &'static str,
        /// The length the model (or the function) needs.
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// An array of the wrong shape.
    #[error("`{what}` has shape {got:?}, expected {expected}")]
    Shape {
        /// The argument.
        what: &'static str,
        /// The shape needed, in words (for example `(4, 4)`).
        expected: &'static str,
        /// The given shape.
        got: Vec<usize>,
    },
    /// A NaN or an infinity in an input.
    #[error("`{what}` holds a non-finite value ({value}) at index {index}")]
    NonFinite {
        /// The argument.
        what: &'static str,
        /// The flat (C-order) index of the first bad entry.
        index: usize,
        /// That entry.
        value: f64,
    },
    /// A scalar out of its domain.
    #[error("`{what}` is {value}; {why}")]
    Scalar {
        /// The argument.
        what: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        why: &'static str,
    },
    /// A matrix that must be symmetric is not.
    #[error("`{what}` is not symmetric (entries ({i}, {j}) and ({j}, {i}) differ by {diff:e})")]
    NotSymmetric {
        /// The argument.
        what: &'static str,
        /// Row of the worst pair.
        i: usize,
        /// Column of the worst pair.
        j: usize,
        /// Their difference.
        diff: f64,
    },
    /// A name that is not one of the known ones.
    #[error("unknown {what} `{name}` (known: {known})")]
    UnknownName {
        /// What kind of name.
        what: &'static str,
        /// The name given.
        name: String,
        /// The accepted names, comma-separated.
        known: String,
    },
    /// An index out of range or repeated.
    #[error("{what}")]
    Index {
        /// What is wrong.
        what: String,
    },
}

/// Checks that `x` has length `expected` and only finite entries.
///
/// # Errors
/// [`InputError::Length`] or [`InputError::NonFinite`].
pub fn check_vector(what: &'static str, x: &[f64], expected: usize) -> Result<(), InputError> {
    if x.len() != expected {
        return Err(InputError::Length { what, expected, got: x.len() });
    }
    check_finite(what, x)
}

/// Checks that every entry of `x` is finite.
///
/// # Errors
/// [`InputError::NonFinite`] naming the first bad entry.
pub fn check_finite(what: &'static str, x: &[f64]) -> Result<(), InputError> {
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(InputError::NonFinite { what, index, value: x[index] }),
        None => Ok(()),
    }
}

/// Checks a scalar: finite, and positive if `positive`.
///
/// # Errors
/// [`InputError::Scalar`].
pub fn check_scalar(what: &'static str, value: f64, positive: bool) -> Result<f64, InputError> {
    if !value.is_finite() {
        return Err(InputError::Scalar { what, value, why: "it must be finite" });
    }
    if positive && value <= 0.0 {
        return Err(InputError::Scalar { what, value, why: "it must be positive" });
    }
    Ok(value)
}

/// One body's parameters `phi` (length 10, finite).
///
/// # Errors
/// As [`check_vector`].
pub fn vec10(what: &'static str, x: &[f64]) -> Result<Vec10, InputError> {
    check_vector(what, x, 10)?;
    Ok(Vec10::from_column_slice(x))
}

/// A symmetric 4x4 matrix from its 16 entries in row-major (C) order.
///
/// The entries must be finite and symmetric to within `1e-10` of the largest
/// magnitude (rounding in the caller's arithmetic); the result is the exact
/// symmetric part `(A + A^T) / 2`, which is what every function of `nac-spd`
/// assumes.
///
/// # Errors
/// [`InputError::Shape`], [`InputError::NonFinite`] or
/// [`InputError::NotSymmetric`].
pub fn symmetric4(what: &'static str, shape: &[usize], x: &[f64]) -> Result<Mat4, InputError> {
    if shape != [4, 4] || x.len() != 16 {
        return Err(InputError::Shape { what, expected: "(4, 4)", got: shape.to_vec() });
    }
    check_finite(what, x)?;
    let a = Mat4::from_row_slice(x);
    let scale = a.amax();
    let mut worst = (0, 0, 0.0);
    for i in 0..4 {
        for j in i + 1..4 {
            let d = (a[(i, j)] - a[(j, i)]).abs();
            if d > worst.2 {
                worst = (i, j, d);
            }
        }
    }
    if worst.2 > 1e-10 * scale {
        return Err(InputError::NotSymmetric { what, i: worst.0, j: worst.1, diff: worst.2 });
    }
    Ok((a + a.transpose()) * 0.5)
}

/// The entries of a 4x4 matrix in row-major order.
pub fn mat4_row_major(m: &Mat4) -> Vec<f64> {
    m.transpose().as_slice().to_vec()
}

/// The entries of a dynamic matrix in row-major order (one pass).
pub fn dmatrix_row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let (r, c) = m.shape();
    let mut out = Vec::with_capacity(r * c);
    for i in 0..r {
        out.extend(m.row(i).iter().copied());
    }
    out
}

/// The entries of a 6 x n matrix in row-major order.
pub fn matrix6x_row_major(m: &Matrix6xX<f64>) -> Vec<f64> {
    let mut out = Vec::with_capacity(6 * m.ncols());
    for i in 0..6 {
        out.extend(m.row(i).iter().copied());
    }
    out
}

/// The natural step by its name (`euler`, `exact-inverse`, `retraction`).
///
/// # Errors
/// [`InputError::UnknownName`] listing the names.
pub fn natural_step(name: &str) -> Result<NaturalStep, InputError> {
    NaturalStep::ALL.into_iter().find(|s| s.name() == name).ok_or_else(|| InputError::UnknownName {
        what: "natural step",
        name: name.to_string(),
        known: NaturalStep::ALL.map(NaturalStep::name).join(", "),
    })
}

/// The adaptation law by its name (`no-adaptation`, `euclidean`,
/// `const-pullback`, `natural`, `natural-exact-inverse`,
/// `natural-retraction`).
///
/// # Errors
/// [`InputError::UnknownName`] listing the names.
pub fn adaptation_law(name: &str) -> Result<AdaptationLaw, InputError> {
    AdaptationLaw::from_name(name).ok_or_else(|| InputError::UnknownName {
        what: "adaptation law",
        name: name.to_string(),
        known: AdaptationLaw::ALL.map(AdaptationLaw::name).join(", "),
    })
}

/// The plant integrator by its name (`semi-implicit-euler`, `rk4`).
///
/// # Errors
/// [`InputError::UnknownName`] listing the names.
pub fn integrator(name: &str) -> Result<Integrator, InputError> {
    Integrator::from_name(name).ok_or_else(|| InputError::UnknownName {
        what: "integrator",
        name: name.to_string(),
        known: [Integrator::SemiImplicitEuler, Integrator::Rk4].map(Integrator::name).join(", "),
    })
}

/// A per-joint value given either as one number for every joint or as one
/// per joint.
///
/// # Errors
/// [`InputError::Length`] or [`InputError::NonFinite`].
pub fn per_joint(what: &'static str, values: &[f64], n: usize) -> Result<Vec<f64>, InputError> {
    match values.len() {
        1 => {
            check_finite(what, values)?;
            Ok(vec![values[0]; n])
        }
        _ => {
            check_vector(what, values, n)?;
            Ok(values.to_vec())
        }
    }
}

/// A count or an index given as a Python `int`: `v` as a `usize`. (Taking
/// `usize` in the signature would let PyO3 refuse a negative `int` with an
/// `OverflowError` that does not name the argument.)
///
/// # Errors
/// [`InputError::Index`] naming `what` if `v` is negative.
pub fn count(what: &'static str, v: i64) -> Result<usize, InputError> {
    usize::try_from(v)
        .map_err(|_| InputError::Index { what: format!("`{what}` is {v}; it must be a non-negative integer") })
}

/// Body indices: each below `n`, none repeated; `None` is every body.
///
/// # Errors
/// [`InputError::Index`].
pub fn body_indices(links: Option<&[i64]>, n: usize) -> Result<Vec<usize>, InputError> {
    let Some(links) = links else {
        return Ok((0..n).collect());
    };
    let mut out = Vec::with_capacity(links.len());
    for &l in links {
        let Some(i) = usize::try_from(l).ok().filter(|&i| i < n) else {
            return Err(InputError::Index { what: format!("link index {l} is out of range 0..{n}") });
        };
        if out.contains(&i) {
            return Err(InputError::Index { what: format!("link index {l} is listed twice") });
        }
        out.push(i);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_are_non_negative_integers() {
        assert_eq!(count("rounds", 0), Ok(0));
        assert_eq!(count("rounds", 3), Ok(3));
        assert_eq!(count("threads", i64::MAX), Ok(i64::MAX as usize));
        let e = count("record_every", -1).unwrap_err();
        assert_eq!(e.to_string(), "`record_every` is -1; it must be a non-negative integer");
    }

    #[test]
    fn vectors_are_checked_for_length_then_finiteness() {
        assert_eq!(check_vector("q", &[1.0, 2.0], 2), Ok(()));
        assert_eq!(check_vector("q", &[1.0], 2), Err(InputError::Length { what: "q", expected: 2, got: 1 }));
        let e = check_vector("qd", &[0.0, f64::NAN, f64::INFINITY], 3).unwrap_err();
        assert!(matches!(e, InputError::NonFinite { what: "qd", index: 1, .. }), "{e:?}");
        assert_eq!(e.to_string(), "`qd` holds a non-finite value (NaN) at index 1");
        let e = check_vector("tau", &[f64::NEG_INFINITY], 1).unwrap_err();
        assert_eq!(e.to_string(), "`tau` holds a non-finite value (-inf) at index 0");
    }

    #[test]
    fn scalars() {
        assert_eq!(check_scalar("h", 0.5, true), Ok(0.5));
        assert_eq!(check_scalar("h", 0.0, false), Ok(0.0));
        assert!(check_scalar("h", 0.0, true).unwrap_err().to_string().contains("positive"));
        assert!(check_scalar("h", f64::NAN, false).unwrap_err().to_string().contains("finite"));
    }

    #[test]
    fn row_major_layouts_round_trip() {
        // A non-symmetric matrix tells the two orders apart.
        let rows: Vec<f64> = (0..16).map(f64::from).collect();
        let m = Mat4::from_row_slice(&rows);
        assert_eq!(m[(0, 1)], 1.0);
        assert_eq!(m[(1, 0)], 4.0);
        assert_eq!(mat4_row_major(&m), rows);
        let d = DMatrix::from_row_slice(2, 3, &[1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        assert_eq!(dmatrix_row_major(&d), vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let mut j = Matrix6xX::zeros(2);
        j[(0, 1)] = 7.0;
        j[(5, 0)] = 9.0;
        let flat = matrix6x_row_major(&j);
        assert_eq!(flat.len(), 12);
        assert_eq!(flat[1], 7.0);
        assert_eq!(flat[10], 9.0);
    }

    #[test]
    fn symmetric4_accepts_rounding_and_rejects_asymmetry() {
        let mut x: Vec<f64> = vec![4.0, 1.0, 0.0, 0.5, 1.0, 3.0, 0.2, 0.0, 0.0, 0.2, 2.0, 0.1, 0.5, 0.0, 0.1, 1.0];
        let p = symmetric4("P", &[4, 4], &x).unwrap();
        assert_eq!(p, p.transpose());
        x[1] += 1e-14;
        let p = symmetric4("P", &[4, 4], &x).unwrap();
        assert_eq!(p, p.transpose());
        assert_eq!(p[(0, 1)], (1.0 + (1.0 + 1e-14)) / 2.0);
        x[1] = 2.0;
        let e = symmetric4("P", &[4, 4], &x).unwrap_err();
        assert_eq!(e, InputError::NotSymmetric { what: "P", i: 0, j: 1, diff: 1.0 });
        assert!(matches!(symmetric4("P", &[2, 8], &x), Err(InputError::Shape { .. })));
        x[15] = f64::NAN;
        assert!(matches!(symmetric4("P", &[4, 4], &x), Err(InputError::NonFinite { index: 15, .. })));
    }

    #[test]
    fn names_resolve_and_unknown_names_list_the_known_ones() {
        assert_eq!(natural_step("exact-inverse"), Ok(NaturalStep::ExactInverse));
        let e = natural_step("rk4").unwrap_err().to_string();
        assert!(e.contains("euler, exact-inverse, retraction"), "{e}");
        assert_eq!(adaptation_law("natural"), Ok(AdaptationLaw::Natural(NaturalStep::Euler)));
        assert_eq!(adaptation_law("const-pullback"), Ok(AdaptationLaw::ConstPullback));
        let e = adaptation_law("newton").unwrap_err().to_string();
        assert!(e.contains("unknown adaptation law `newton`") && e.contains("natural-retraction"), "{e}");
        assert_eq!(integrator("rk4"), Ok(Integrator::Rk4));
        assert!(integrator("euler").is_err());
    }

    #[test]
    fn per_joint_values_broadcast_one_number() {
        assert_eq!(per_joint("A", &[0.8], 3), Ok(vec![0.8; 3]));
        assert_eq!(per_joint("A", &[0.1, 0.2, 0.3], 3), Ok(vec![0.1, 0.2, 0.3]));
        assert!(matches!(per_joint("A", &[0.1, 0.2], 3), Err(InputError::Length { .. })));
        assert!(matches!(per_joint("A", &[f64::NAN], 3), Err(InputError::NonFinite { .. })));
    }

    #[test]
    fn body_indices_are_checked() {
        assert_eq!(body_indices(None, 3), Ok(vec![0, 1, 2]));
        assert_eq!(body_indices(Some(&[2, 0]), 3), Ok(vec![2, 0]));
        assert!(body_indices(Some(&[3]), 3).unwrap_err().to_string().contains("out of range 0..3"));
        assert!(body_indices(Some(&[-1]), 3).is_err());
        assert!(body_indices(Some(&[1, 1]), 3).unwrap_err().to_string().contains("twice"));
    }
}
