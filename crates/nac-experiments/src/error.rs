//! The error type of the experiments.

use std::path::PathBuf;
use thiserror::Error;

/// What can go wrong while defining, running or reading an experiment.
#[derive(Debug, Error)]
pub enum ExperimentError {
    /// An experiment name that is not built in.
    #[error("unknown experiment `{name}` (built in: {known})")]
    UnknownExperiment {
        /// The name given.
        name: String,
        /// The built-in names.
        known: String,
    },
    /// An experiment file that is not valid TOML for an experiment.
    #[error("{}: {message}", path.display())]
    BadToml {
        /// The file.
        path: PathBuf,
        /// The parser's message (with line and column).
        message: String,
    },
    /// A setting that is syntactically fine but out of its domain.
    #[error("experiment `{experiment}`: {message}")]
    Invalid {
        /// The experiment.
        experiment: String,
        /// What is wrong.
        message: String,
    },
    /// The robot model could not be loaded or modified.
    #[error("experiment `{experiment}`: {source}")]
    Model {
        /// The experiment.
        experiment: String,
        /// The model error.
        source: nac_multibody::ModelError,
    },
    /// An experiment with more trials than an index can count.
    #[error("experiment `{experiment}` has too many trials to index ({detail} overflows a {bits}-bit count)", bits = usize::BITS)]
    TooManyTrials {
        /// The experiment.
        experiment: String,
        /// The factors whose product overflows.
        detail: String,
    },
    /// A trial could not be set up (controller or adaptation error).
    #[error("experiment `{experiment}`, trial {trial}: {message}")]
    Trial {
        /// The experiment.
        experiment: String,
        /// The trial index.
        trial: usize,
        /// What failed.
        message: String,
    },
    /// An output folder holds results of a different configuration.
    #[error("{}: {message}", path.display())]
    Mismatch {
        /// The file.
        path: PathBuf,
        /// What does not match.
        message: String,
    },
    /// A CSV file could not be read or parsed.
    #[error("{} line {line}: {message}", path.display())]
    Csv {
        /// The file.
        path: PathBuf,
        /// The 1-based line (the header is line 1).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A results file could not be read (the shared reader's error).
    #[error(transparent)]
    Results(#[from] crate::results::ResultsError),
    /// File-system trouble.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Wraps an I/O error with its path.
pub(crate) fn io(path: &std::path::Path) -> impl FnOnce(std::io::Error) -> ExperimentError + '_ {
    move |source| ExperimentError::Io { path: path.to_path_buf(), source }
}
