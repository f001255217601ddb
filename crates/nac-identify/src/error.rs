//! The error type of identification.

use nac_multibody::DynamicsError;
use thiserror::Error;

/// Why an identification problem could not be set up or solved. Each
/// variant names the sample, link or setting at fault.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum IdentifyError {
    /// A dynamics call failed (wrong lengths).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// The samples do not fit the model or each other.
    #[error("samples: {0}")]
    Samples(String),
    /// A sample holds a value that is not finite.
    #[error("sample {sample} (t = {t}): {what} is not finite")]
    NonFinite {
        /// The sample index (0-based).
        sample: usize,
        /// Its time.
        t: f64,
        /// Which quantity, e.g. `qd3`.
        what: String,
    },
    /// Fewer equations than unknowns.
    #[error(
        "{rows} torque equations for {params} unknown parameters: the problem is underdetermined by the data alone"
    )]
    TooFewSamples {
        /// Number of scalar equations.
        rows: usize,
        /// Number of unknowns.
        params: usize,
    },
    /// The prior of a link is not physically consistent.
    #[error(
        "the prior of link `{link}` is not physically consistent (smallest relative eigenvalue of P {relative:.3e})"
    )]
    InconsistentPrior {
        /// The link.
        link: String,
        /// Smallest relative eigenvalue of its pseudo-inertia.
        relative: f64,
    },
    /// The prior lies outside a link's bounding ellipsoid (`tr(Q P) <= 0`),
    /// so the barrier cannot start from it.
    #[error("the prior of link `{link}` is outside its bounding ellipsoid (tr(Q P) = {value:e})")]
    PriorOutsideEllipsoid {
        /// The link.
        link: String,
        /// `tr(Q P0)`.
        value: f64,
    },
    /// A setting is out of its domain.
    #[error("invalid {what}: {value} ({why})")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
    /// A link index is out of range or repeated.
    #[error("link {0}")]
    BadLink(String),
    /// The Newton system could not be solved (the Hessian is not
    /// positive-definite to working precision).
    #[error("the Newton system at iteration {iteration} is not positive-definite to working precision")]
    SingularHessian {
        /// The iteration.
        iteration: usize,
    },
}
