//! The error type of this crate.

use thiserror::Error;

/// What can go wrong with a pseudo-inertia or a step on the SPD manifold.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum SpdError {
    /// A matrix that must be positive-definite is not.
    #[error(
        "{what} is not positive-definite (smallest eigenvalue {min_eigenvalue:.6e}, relative to the largest {relative:.6e})"
    )]
    NotPositiveDefinite {
        /// Which matrix (for example "pseudo-inertia", "P^-1 + h B").
        what: &'static str,
        /// Its smallest eigenvalue.
        min_eigenvalue: f64,
        /// Its smallest eigenvalue divided by its largest in magnitude.
        relative: f64,
    },
    /// An argument is out of its domain (for example a negative radius).
    #[error("invalid {what}: {value} (must be finite and positive)")]
    InvalidArgument {
        /// Which argument.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// A matrix holds NaN or an infinity.
    #[error("{what} holds a non-finite value")]
    NonFinite {
        /// Which matrix.
        what: &'static str,
    },
}

impl SpdError {
    /// Builds [`SpdError::NotPositiveDefinite`] for a symmetric matrix,
    /// computing its extreme eigenvalues for the message.
    pub(crate) fn not_pd(what: &'static str, m: &nac_spatial::Mat4) -> Self {
        if !m.iter().all(|x| x.is_finite()) {
            return SpdError::NonFinite { what };
        }
        let c = crate::consistency_check::Consistency::of_matrix(m);
        SpdError::NotPositiveDefinite { what, min_eigenvalue: c.min_eigenvalue, relative: c.relative() }
    }
}
