//! Error types of model building, URDF loading and the dynamics algorithms.

use std::path::PathBuf;
use thiserror::Error;

/// Why a model could not be built or loaded. Every variant names the file,
/// link or joint at fault.
#[derive(Debug, Error)]
pub enum ModelError {
    /// The URDF file could not be read.
    #[error("cannot read URDF file {}: {source}", path.display())]
    Unreadable {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The URDF text is not well-formed XML or not a URDF robot.
    #[error("cannot parse URDF {origin}: {message}")]
    Parse {
        /// The file name, or `<string>`.
        origin: String,
        /// The parser's message.
        message: String,
    },
    /// The tree has no root link, or more than one.
    #[error(
        "URDF {origin}: expected exactly one root link (a link that is no joint's child), found {}",
        describe_roots(roots)
    )]
    Roots {
        /// The file name, or `<string>`.
        origin: String,
        /// The links that are nobody's child.
        roots: Vec<String>,
    },
    /// A link is the child of more than one joint, or the joints form a cycle.
    #[error("URDF {origin}: link `{link}` {problem}")]
    Loop {
        /// The file name, or `<string>`.
        origin: String,
        /// The link where the loop was found.
        link: String,
        /// What is wrong.
        problem: String,
    },
    /// A joint refers to a link that does not exist.
    #[error("URDF {origin}: joint `{joint}` refers to unknown link `{link}`")]
    UnknownLink {
        /// The file name, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// The missing link.
        link: String,
    },
    /// Two links or two joints share a name.
    #[error("URDF {origin}: duplicate {kind} name `{name}`")]
    DuplicateName {
        /// The file name, or `<string>`.
        origin: String,
        /// "link" or "joint".
        kind: &'static str,
        /// The repeated name.
        name: String,
    },
    /// A joint type this library does not model.
    #[error(
        "URDF {origin}: joint `{joint}` has unsupported type `{kind}` (models have a fixed base; supported: revolute, continuous, prismatic, fixed)"
    )]
    UnsupportedJoint {
        /// The file name, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// Its type.
        kind: String,
    },
    /// A joint axis is zero or not finite.
    #[error("URDF {origin}: joint `{joint}` has an invalid axis {axis:?} (must be finite and non-zero)")]
    BadAxis {
        /// The file name, or `<string>`.
        origin: String,
        /// The joint.
        joint: String,
        /// The axis as written.
        axis: [f64; 3],
    },
    /// A joint moves no inertia: its articulated inertia about its axis,
    /// armature included, is zero (the whole subtree outboard of it carries
    /// no mass or inertia the joint can move), so the mass matrix is
    /// singular.
    #[error(
        "{origin}: joint `{joint}` (moving link `{link}`) moves no inertia: its articulated inertia about its axis is {value:e}, so the dynamics are singular; give the links outboard of it an <inertial>, or make the joint fixed"
    )]
    SingularJoint {
        /// The file name, `<string>` or `<builder>`.
        origin: String,
        /// The joint.
        joint: String,
        /// The link it moves.
        link: String,
        /// Its articulated inertia `S^T I^A S + Ia` at a generic configuration.
        value: f64,
    },
    /// A link's inertial parameters are not physically consistent.
    #[error(
        "{origin}: link `{link}` has physically inconsistent inertia: {condition} (pass `check_consistency: false` to load it anyway)"
    )]
    InconsistentInertia {
        /// The file name, `<string>` or `<builder>`.
        origin: String,
        /// The link.
        link: String,
        /// Which condition failed, with numbers.
        condition: String,
    },
    /// A joint-level parameter (armature, viscous or Coulomb friction) is
    /// negative or not finite.
    #[error("{origin}: joint `{joint}` has {parameter} {value}; joint parameters must be finite and non-negative")]
    InvalidJointParameter {
        /// The file name, `<string>`, `<builder>` or the model's name.
        origin: String,
        /// The joint.
        joint: String,
        /// `armature`, `viscous` or `coulomb`.
        parameter: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A value in the model is not finite.
    #[error("{origin}: {what} of `{name}` is not finite")]
    NonFinite {
        /// The file name, `<string>` or `<builder>`.
        origin: String,
        /// What quantity.
        what: &'static str,
        /// The link or joint.
        name: String,
    },
    /// A body, frame or parameter index is out of range or a name is unknown.
    #[error("{what}")]
    Lookup {
        /// What was looked up.
        what: String,
    },
    /// The model has no moving joint.
    #[error("{origin}: the model has no moving joint")]
    Empty {
        /// The file name, `<string>` or `<builder>`.
        origin: String,
    },
}

fn describe_roots(roots: &[String]) -> String {
    if roots.is_empty() { "none (every link is some joint's child: a cycle)".to_string() } else { format!("{roots:?}") }
}

/// Why a dynamics computation was refused.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DynamicsError {
    /// An input vector has the wrong length.
    #[error("`{what}` has length {got}, the model needs {expected}")]
    Dimension {
        /// The argument.
        what: &'static str,
        /// The model's number of joints (or parameters).
        expected: usize,
        /// The given length.
        got: usize,
    },
    /// The mass matrix is not positive-definite (physically inconsistent
    /// parameters, or a body without inertia).
    #[error(
        "the mass matrix is not positive-definite (Cholesky failed at joint {index}); the parameters are probably not physically consistent"
    )]
    SingularMassMatrix {
        /// The joint at which the factorisation failed.
        index: usize,
    },
    /// A setting of an algorithm is out of its domain.
    #[error("invalid {what}: {value} (must be finite and positive)")]
    InvalidSetting {
        /// Which setting.
        what: &'static str,
        /// Its value.
        value: f64,
    },
    /// The articulated inertia of a joint is not positive.
    #[error(
        "the articulated inertia of joint {index} ({value:e}, armature included) is not positive; the parameters are probably not physically consistent"
    )]
    SingularArticulatedInertia {
        /// The joint.
        index: usize,
        /// `S^T I^A S`.
        value: f64,
    },
}

/// Checks the lengths of several input vectors against the model's `n`.
#[inline]
pub(crate) fn check_lens(n: usize, inputs: &[(&'static str, &[f64])]) -> Result<(), DynamicsError> {
    inputs.iter().try_for_each(|(what, v)| check_len(what, v, n))
}

/// Checks that `data` is the workspace of a model with `n` joints (the
/// [`crate::Data`] that `Data::new` made for it): a workspace made for
/// another model would otherwise index out of its buffers.
#[inline]
pub(crate) fn check_data(data: &crate::Data, n: usize) -> Result<(), DynamicsError> {
    if data.n == n {
        Ok(())
    } else {
        Err(DynamicsError::Dimension { what: "workspace (Data)", expected: n, got: data.n })
    }
}

/// Checks the length of an input vector.
#[inline]
pub(crate) fn check_len(what: &'static str, v: &[f64], expected: usize) -> Result<(), DynamicsError> {
    if v.len() == expected { Ok(()) } else { Err(DynamicsError::Dimension { what, expected, got: v.len() }) }
}
