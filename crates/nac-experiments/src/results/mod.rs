//! The one reader of an experiment's results, and the statistics over
//! draws: both the summary tables ([`crate::summary`]) and the figures
//! (`cargo xtask plot`) read `trials.csv`, `rounds.csv` and `timeseries.csv`
//! through [`read`] and summarise through [`stats`], so a figure and a table
//! cannot disagree on what a file holds or on a mean.

pub mod read;
pub mod stats;

pub use read::{
    BadPriorRound, BadPriorRow, ExtendedTrial, Round, Sample, Trial, read_bad_prior_rounds, read_bad_prior_trials,
    read_extended_trials, read_rounds, read_timeseries, read_trials,
};
pub use stats::{Summary, mean, percentile, percentile_of_sorted, std_dev, summarize};

use std::path::PathBuf;

/// What can go wrong reading a results file. Messages name the file and,
/// where it applies, the 1-based line (the header is line 1, the first data
/// row line 2) and the column.
#[derive(Debug, thiserror::Error)]
pub enum ResultsError {
    /// A CSV file that the experiment folder needs is absent.
    #[error("{}: file not found (required because the folder `{}` exists)", .path.display(), .path.parent().map_or_else(String::new, |p| p.display().to_string()))]
    MissingFile {
        /// The file that was looked for.
        path: PathBuf,
    },
    /// Reading a file failed for another reason than its absence.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file being read.
        path: PathBuf,
        /// The underlying IO error.
        source: std::io::Error,
    },
    /// The header row lacks a column that the figure needs.
    #[error("{} line 1: missing column `{column}` (header has: {header})", .path.display())]
    MissingColumn {
        /// The CSV file.
        path: PathBuf,
        /// The name of the missing column.
        column: String,
        /// The header as found, comma-separated.
        header: String,
    },
    /// A field could not be parsed as the expected type.
    #[error("{} line {line}: column `{column}`: cannot parse `{value}` as {expected}", .path.display())]
    Parse {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number of the record (header = line 1).
        line: u64,
        /// The column name.
        column: String,
        /// The offending text.
        value: String,
        /// What was expected, e.g. "a number".
        expected: &'static str,
    },
    /// A field parsed but its value is not acceptable.
    #[error("{} line {line}: column `{column}`: {message}", .path.display())]
    Invalid {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number of the record (header = line 1).
        line: u64,
        /// The column name.
        column: String,
        /// What is wrong with the value.
        message: String,
    },
    /// The CSV structure itself is broken (wrong number of fields, bad UTF-8).
    #[error("{} line {line}: {message}", .path.display())]
    Malformed {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line number where the problem was found.
        line: u64,
        /// Description from the CSV parser.
        message: String,
    },
    /// The file has a header but no data row.
    #[error("{}: no data rows", .path.display())]
    Empty {
        /// The CSV file.
        path: PathBuf,
    },
}

/// An adaptation law: the four compared in the paper, in the paper's order,
/// followed by two other time steppings of the natural law. This is also
/// the fixed plotting order; a figure shows only the laws in its data.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Law {
    /// Fixed estimate, `Phi_hat(t) = Phi_hat(0)`.
    NoAdaptation,
    /// Constant identity gain, `dPhi/dt = -(1/gamma) b`.
    Euclidean,
    /// Constant gain from the pullback metric at the initial estimate.
    ConstPullback,
    /// The natural adaptation law, eq. (27), stepped by explicit Euler in `P`
    /// as in the paper.
    Natural,
    /// The natural law stepped exactly in `P^-1`, `P <- (P^-1 + h B)^-1`
    /// (eq. (27) is linear in `P^-1`; `B` held over the control period).
    NaturalExactInverse,
    /// The natural law stepped by the exponential retraction (a geodesic
    /// step of the affine-invariant metric on the SPD cone).
    NaturalRetraction,
}

impl Law {
    /// All laws in plotting order.
    pub const ALL: [Law; 6] = [
        Law::NoAdaptation,
        Law::Euclidean,
        Law::ConstPullback,
        Law::Natural,
        Law::NaturalExactInverse,
        Law::NaturalRetraction,
    ];

    /// The four laws compared in the paper (sec. V), in its order.
    pub const PAPER: [Law; 4] = [Law::NoAdaptation, Law::Euclidean, Law::ConstPullback, Law::Natural];

    /// The identifier used in the CSV `law` column, e.g. `const-pullback`.
    pub fn key(self) -> &'static str {
        match self {
            Law::NoAdaptation => "no-adaptation",
            Law::Euclidean => "euclidean",
            Law::ConstPullback => "const-pullback",
            Law::Natural => "natural",
            Law::NaturalExactInverse => "natural-exact-inverse",
            Law::NaturalRetraction => "natural-retraction",
        }
    }

    /// Parses the identifier of the CSV `law` column (exact match).
    pub fn from_key(key: &str) -> Option<Law> {
        Law::ALL.into_iter().find(|law| law.key() == key)
    }

    /// The legend label, e.g. `Const. pullback` (the paper's for its four laws).
    pub fn label(self) -> &'static str {
        match self {
            Law::NoAdaptation => "No-adaptation",
            Law::Euclidean => "Euclidean",
            Law::ConstPullback => "Const. pullback",
            Law::Natural => "Natural",
            Law::NaturalExactInverse => "Natural (exact P⁻¹ step)",
            Law::NaturalRetraction => "Natural (retraction)",
        }
    }

    /// The paper's adaptation speed `1/gamma` for this law (sec. V; the
    /// natural law's for its other time steppings), or `None` for
    /// [`Law::NoAdaptation`], which does not adapt.
    pub fn paper_inv_gamma(self) -> Option<f64> {
        match self {
            Law::NoAdaptation => None,
            Law::Euclidean => Some(5e-5),
            Law::ConstPullback | Law::Natural | Law::NaturalExactInverse | Law::NaturalRetraction => Some(1.0),
        }
    }
}
