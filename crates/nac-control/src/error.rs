//! The error type of the controllers and the simulator.

use nac_multibody::DynamicsError;
use nac_spd::SpdError;
use thiserror::Error;

/// Why a controller could not be built or a tick could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ControlError {
    /// A dynamics call failed (wrong lengths, or a singular plant).
    #[error(transparent)]
    Dynamics(#[from] DynamicsError),
    /// Trials that cannot share a batch (structure or lanes).
    #[error(transparent)]
    Batch(#[from] nac_multibody::batch::BatchError),
    /// Adaptive computed torque needs `M(q, Phi_hat)^-1`, and the estimated
    /// mass matrix is not positive-definite.
    #[error(
        "the estimated mass matrix M(q, Phi_hat) is not positive-definite (Cholesky failed at joint {index}); adaptive computed torque cannot invert it"
    )]
    EstimatedMassMatrixSingular {
        /// The joint at which the factorisation failed.
        index: usize,
    },
    /// A natural-law step in `P^-1` left the positive-definite cone.
    #[error("natural adaptation of link `{link}` left the positive-definite cone: {source}")]
    LeftCone {
        /// The link.
        link: String,
        /// What failed.
        source: SpdError,
    },
    /// A natural-law step of a joint parameter left the positive half-line
    /// (the exact step in `1/theta`, when the continuous law escapes to
    /// infinity within the period).
    #[error("natural adaptation of the {parameter} of joint `{joint}` left the positive half-line: {source}")]
    LeftHalfLine {
        /// The joint.
        joint: String,
        /// `armature`, `viscous` or `coulomb`.
        parameter: &'static str,
        /// What failed.
        source: SpdError,
    },
    /// A law that needs positive initial joint parameters (natural,
    /// constant pullback) was given one that is zero, negative or not finite.
    #[error(
        "the initial estimate of the {parameter} of joint `{joint}` is {value}; the {law} law needs it strictly positive (start from a small positive guess)"
    )]
    NonPositiveJointEstimate {
        /// The joint.
        joint: String,
        /// `armature`, `viscous` or `coulomb`.
        parameter: &'static str,
        /// Its value.
        value: f64,
        /// Which law.
        law: &'static str,
    },
    /// A law that needs a positive-definite initial pseudo-inertia (natural,
    /// constant pullback) was given a physically inconsistent estimate.
    #[error(
        "the initial estimate of link `{link}` is not physically consistent (smallest relative eigenvalue of P {relative:.3e}); the {law} law needs f(phi_hat(0)) positive-definite"
    )]
    InconsistentInitialEstimate {
        /// The link.
        link: String,
        /// Which law.
        law: &'static str,
        /// Smallest relative eigenvalue of its pseudo-inertia.
        relative: f64,
    },
    /// A truth model (the plant's, or one the estimate is measured
    /// against) with another number of joints than the controller's
    /// estimate.
    #[error("the truth model has {truth} joints, the controller's estimate {estimate}")]
    TruthMismatch {
        /// The truth model's joint count.
        truth: usize,
        /// The estimate's joint count.
        estimate: usize,
    },
    /// An [`crate::Adaptation`] set up on a model of another joint count
    /// than the estimate it is given with.
    #[error("the adaptation was set up on a model with {adaptation} joints, the estimate has {estimate}")]
    EstimateMismatch {
        /// The joint count of the model the adaptation was set up on.
        adaptation: usize,
        /// The estimate's joint count.
        estimate: usize,
    },
    /// A gain or setting is out of its domain.
    #[error("invalid {what}: {value} ({why})")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
    /// A per-joint setting is out of its domain.
    #[error("joint `{joint}`: invalid {what} {value} ({why})")]
    BadJointSetting {
        /// The joint.
        joint: String,
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
        /// The rule it breaks.
        why: &'static str,
    },
    /// A computed quantity is not finite (NaN or infinite).
    #[error("the {0} is not finite")]
    NonFinite(&'static str),
    /// A payload could not be built or attached.
    #[error("payload `{name}`: {message}")]
    Payload {
        /// The payload.
        name: String,
        /// What went wrong.
        message: String,
    },
    /// A link index or name given for adaptation does not exist.
    #[error("no link {0} in the model")]
    UnknownLink(String),
    /// The Lyapunov equation of computed-torque control has no usable solution.
    #[error("the Lyapunov equation A^T P + P A = -Q has no symmetric positive-definite solution: {0}")]
    Lyapunov(String),
    /// The indirect scheme's identification could not be set up, or its
    /// statistics refused a sample (the periodic solves themselves never
    /// fail the tick; see `Indirect`).
    #[error("indirect scheme: {0}")]
    Identify(#[from] nac_identify::IdentifyError),
}
