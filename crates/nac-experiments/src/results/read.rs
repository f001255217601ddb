//! Reading and validating the experiment CSV files (for the summary and the figures alike).
//!
//! Columns are located by header name, so the order is free and unknown
//! extra columns are ignored. Only the columns listed below are read; a
//! missing one is an error naming the file and the column. Numbers accept
//! Rust's float syntax including `inf`, `-inf` and `NaN`; booleans are
//! `true`/`false`; `case` may be empty.
//!
//! | file             | columns read |
//! |------------------|--------------|
//! | `trials.csv`     | `case, law, sigma, inv_gamma, draw, rms_deg, rms_last_round_deg, frac_inconsistent, final_divergence, diverged, redraws` |
//! | `trials.csv` of extended experiments, also | `joint_params, joint_inv_gamma, min_joint_param, saturated_frac, noise_deg, delay_ticks` |
//! | `rounds.csv`     | `case, law, sigma, inv_gamma, draw, round, amplitude, rms_deg` |
//! | `timeseries.csv` | `case, law, draw, t, rms_inst_deg` |
//! | `bad-prior/trials.csv` | `guess, guess_geodesic, guess_divergence, payload, law, rms_first_round_deg, rms_last_round_deg, converge_round, inconsistent_ticks, diverged` |
//! | `bad-prior/rounds.csv` | `guess, payload, law, round, rms_deg` |
//!
//! Validation: `sigma`, `inv_gamma` are finite and non-negative; `round` is a
//! 1-based integer; `t` and `amplitude` are finite. In `trials.csv`, a row
//! with `diverged=false` must have a finite non-negative `rms_deg` and a
//! `frac_inconsistent` in `[0, 1]`; diverged rows may hold `inf`/`NaN` there.
//! In `rounds.csv` and `timeseries.csv` non-finite errors are allowed (the
//! figures skip them) but negative ones are not. `min_joint_param` may be
//! empty (no joint parameter adapted).

use std::fs::File;
use std::path::{Path, PathBuf};

use csv::StringRecord;

use super::{Law, ResultsError};

/// One row of `trials.csv`: the summary of one simulated trial.
#[derive(Debug, Clone, PartialEq)]
pub struct Trial {
    /// Sub-case of the experiment (payload name for fig3), possibly empty.
    pub case: String,
    /// The adaptation law.
    pub law: Law,
    /// Noise level of the initial estimate (relative standard deviation).
    pub sigma: f64,
    /// Adaptation speed `1/gamma`.
    pub inv_gamma: f64,
    /// Index of the random draw of the initial estimate.
    pub draw: u64,
    /// Joint tracking RMS error over the whole trial, in degrees.
    pub rms_deg: f64,
    /// RMS error over the last round, in degrees.
    pub rms_last_round_deg: f64,
    /// Fraction (0 to 1) of the operation time with a physically inconsistent estimate.
    pub frac_inconsistent: f64,
    /// Divergence of the final estimate from the truth (may be non-finite).
    pub final_divergence: f64,
    /// Whether the trial diverged (its error columns are then not meaningful).
    pub diverged: bool,
    /// How many link estimates of this draw were redrawn for consistency.
    pub redraws: u64,
    /// 1-based line of the row in the file (header = line 1).
    pub line: u64,
}

/// One row of `rounds.csv`: the RMS error over one period of the desired trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct Round {
    /// Sub-case of the experiment (payload name for fig3), possibly empty.
    pub case: String,
    /// The adaptation law.
    pub law: Law,
    /// Noise level of the initial estimate.
    pub sigma: f64,
    /// Adaptation speed `1/gamma`.
    pub inv_gamma: f64,
    /// Index of the random draw of the initial estimate.
    pub draw: u64,
    /// 1-based round number.
    pub round: u32,
    /// Amplitude `A_i` of the desired trajectory in this round, in rad.
    pub amplitude: f64,
    /// Joint tracking RMS error over the round, in degrees (may be non-finite).
    pub rms_deg: f64,
    /// 1-based line of the row in the file (header = line 1).
    pub line: u64,
}

/// One row of `timeseries.csv`: the instantaneous RMS over joints at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct Sample {
    /// Payload case (`Sphere`, `Ellipsoid1`, `Ellipsoid2`).
    pub case: String,
    /// The adaptation law.
    pub law: Law,
    /// Index of the random draw.
    pub draw: u64,
    /// Time in seconds.
    pub t: f64,
    /// RMS over joints of the tracking error at time `t`, in degrees (may be non-finite).
    pub rms_inst_deg: f64,
    /// 1-based line of the row in the file (header = line 1).
    pub line: u64,
}

/// Reads and validates `trials.csv`. An absent file is [`ResultsError::MissingFile`].
pub fn read_trials(path: &Path) -> Result<Vec<Trial>, ResultsError> {
    let mut table = Table::open(path)?;
    let case = table.column("case")?;
    let law = table.column("law")?;
    let sigma = table.column("sigma")?;
    let inv_gamma = table.column("inv_gamma")?;
    let draw = table.column("draw")?;
    let rms = table.column("rms_deg")?;
    let rms_last = table.column("rms_last_round_deg")?;
    let frac = table.column("frac_inconsistent")?;
    let divergence = table.column("final_divergence")?;
    let diverged = table.column("diverged")?;
    let redraws = table.column("redraws")?;
    table.rows(|row| {
        let diverged = row.boolean(diverged)?;
        let rms_deg = row.number(rms)?;
        let frac_inconsistent = row.number(frac)?;
        if !diverged {
            if !(rms_deg.is_finite() && rms_deg >= 0.0) {
                return Err(row.invalid(rms, "must be finite and non-negative when `diverged` is false"));
            }
            if !(0.0..=1.0 + 1e-9).contains(&frac_inconsistent) {
                return Err(row.invalid(frac, "must be a fraction in [0, 1] when `diverged` is false"));
            }
        } else if rms_deg < 0.0 {
            return Err(row.invalid(rms, "must not be negative"));
        }
        if frac_inconsistent.is_finite() && !(0.0..=1.0 + 1e-9).contains(&frac_inconsistent) {
            return Err(row.invalid(frac, "must be a fraction in [0, 1]"));
        }
        Ok(Trial {
            case: row.text(case).to_owned(),
            law: row.law(law)?,
            sigma: row.non_negative(sigma)?,
            inv_gamma: row.non_negative(inv_gamma)?,
            draw: row.integer(draw)?,
            rms_deg,
            rms_last_round_deg: row.number(rms_last)?,
            frac_inconsistent,
            final_divergence: row.number(divergence)?,
            diverged,
            redraws: row.integer(redraws)?,
            line: row.line,
        })
    })
}

/// A row of the `trials.csv` of an experiment with joint parameters or the
/// realistic plant: the common columns and the extra ones
/// (`nac_experiments::TRIALS_EXTRA_COLUMNS`).
#[derive(Debug, Clone, PartialEq)]
pub struct ExtendedTrial {
    /// The common columns.
    pub trial: Trial,
    /// `joint_params`: `none`, `fixed` or `adapted`.
    pub joint_params: String,
    /// `joint_inv_gamma`: the joint parameters' gain (0 when not adapted).
    pub joint_inv_gamma: f64,
    /// `min_joint_param`: the smallest adapted joint parameter over the run
    /// (`None` when none is adapted: an empty field).
    pub min_joint_param: Option<f64>,
    /// `saturated_frac`: fraction of ticks with some joint's torque saturated.
    pub saturated_frac: f64,
    /// `noise_deg`: encoder noise (deg).
    pub noise_deg: f64,
    /// `delay_ticks`: control delay (ticks).
    pub delay_ticks: u64,
}

/// Reads and validates the `trials.csv` of an extended experiment (the
/// common columns as [`read_trials`] and the extra ones).
pub fn read_extended_trials(path: &Path) -> Result<Vec<ExtendedTrial>, ResultsError> {
    let trials = read_trials(path)?;
    let mut table = Table::open(path)?;
    let mode = table.column("joint_params")?;
    let gain = table.column("joint_inv_gamma")?;
    let min = table.column("min_joint_param")?;
    let saturated = table.column("saturated_frac")?;
    let noise = table.column("noise_deg")?;
    let delay = table.column("delay_ticks")?;
    let mut k = 0;
    table.rows(|row| {
        let joint_params = row.text(mode).to_owned();
        if !["none", "fixed", "adapted"].contains(&joint_params.as_str()) {
            return Err(row.invalid(mode, "must be `none`, `fixed` or `adapted`"));
        }
        let out = ExtendedTrial {
            trial: trials[k].clone(),
            joint_params,
            joint_inv_gamma: row.non_negative(gain)?,
            min_joint_param: if row.text(min).is_empty() { None } else { Some(row.number(min)?) },
            saturated_frac: row.non_negative(saturated)?,
            noise_deg: row.non_negative(noise)?,
            delay_ticks: row.integer(delay)?,
        };
        k += 1;
        Ok(out)
    })
}

/// Reads and validates `rounds.csv`. An absent file is [`ResultsError::MissingFile`].
pub fn read_rounds(path: &Path) -> Result<Vec<Round>, ResultsError> {
    let mut table = Table::open(path)?;
    let case = table.column("case")?;
    let law = table.column("law")?;
    let sigma = table.column("sigma")?;
    let inv_gamma = table.column("inv_gamma")?;
    let draw = table.column("draw")?;
    let round = table.column("round")?;
    let amplitude = table.column("amplitude")?;
    let rms = table.column("rms_deg")?;
    table.rows(|row| {
        let round_number = row.integer(round)?;
        let round_number = u32::try_from(round_number)
            .ok()
            .filter(|&r| r >= 1)
            .ok_or_else(|| row.invalid(round, "must be a 1-based round number"))?;
        let rms_deg = row.number(rms)?;
        if rms_deg < 0.0 {
            return Err(row.invalid(rms, "must not be negative"));
        }
        Ok(Round {
            case: row.text(case).to_owned(),
            law: row.law(law)?,
            sigma: row.non_negative(sigma)?,
            inv_gamma: row.non_negative(inv_gamma)?,
            draw: row.integer(draw)?,
            round: round_number,
            amplitude: row.finite(amplitude)?,
            rms_deg,
            line: row.line,
        })
    })
}

/// One row of the `bad-prior` experiment's `trials.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct BadPriorRow {
    /// The guess.
    pub guess: String,
    /// Affine-invariant distance of the guess from the truth (last link).
    pub geodesic: f64,
    /// `D(P* || P_guess)`.
    pub divergence: f64,
    /// The true payload.
    pub payload: String,
    /// The scheme's name (`natural`, `composite-natural`, `indirect`, ...).
    pub law: String,
    /// RMS of the first round (deg).
    pub rms_first: f64,
    /// RMS of the last round (deg; NaN if diverged).
    pub rms_last: f64,
    /// The round of convergence (none if diverged).
    pub converge_round: Option<u64>,
    /// Control ticks with an inconsistent estimate.
    pub inconsistent_ticks: u64,
    /// Whether the trial diverged.
    pub diverged: bool,
    /// 1-based line of the row.
    pub line: u64,
}

/// One row of the `bad-prior` experiment's `rounds.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct BadPriorRound {
    /// The guess.
    pub guess: String,
    /// The true payload.
    pub payload: String,
    /// The scheme's name.
    pub law: String,
    /// 1-based round.
    pub round: u32,
    /// RMS over the round (deg; may be non-finite).
    pub rms_deg: f64,
    /// 1-based line of the row.
    pub line: u64,
}

/// Reads and validates the `bad-prior` `trials.csv`.
pub fn read_bad_prior_trials(path: &Path) -> Result<Vec<BadPriorRow>, ResultsError> {
    let mut table = Table::open(path)?;
    let guess = table.column("guess")?;
    let geodesic = table.column("guess_geodesic")?;
    let divergence = table.column("guess_divergence")?;
    let payload = table.column("payload")?;
    let law = table.column("law")?;
    let first = table.column("rms_first_round_deg")?;
    let last = table.column("rms_last_round_deg")?;
    let conv = table.column("converge_round")?;
    let inconsistent = table.column("inconsistent_ticks")?;
    let diverged = table.column("diverged")?;
    table.rows(|row| {
        let converge_round = if row.text(conv).is_empty() { None } else { Some(row.integer(conv)?) };
        let rms_first = row.number(first)?;
        let rms_last = row.number(last)?;
        if rms_first < 0.0 || rms_last < 0.0 {
            return Err(row.invalid(if rms_first < 0.0 { first } else { last }, "must not be negative"));
        }
        Ok(BadPriorRow {
            guess: row.text(guess).to_owned(),
            geodesic: row.non_negative(geodesic)?,
            divergence: row.non_negative(divergence)?,
            payload: row.text(payload).to_owned(),
            law: row.text(law).to_owned(),
            rms_first,
            rms_last,
            converge_round,
            inconsistent_ticks: row.integer(inconsistent)?,
            diverged: row.boolean(diverged)?,
            line: row.line,
        })
    })
}

/// Reads and validates the `bad-prior` `rounds.csv`.
pub fn read_bad_prior_rounds(path: &Path) -> Result<Vec<BadPriorRound>, ResultsError> {
    let mut table = Table::open(path)?;
    let guess = table.column("guess")?;
    let payload = table.column("payload")?;
    let law = table.column("law")?;
    let round = table.column("round")?;
    let rms = table.column("rms_deg")?;
    table.rows(|row| {
        let r = u32::try_from(row.integer(round)?)
            .ok()
            .filter(|&r| r >= 1)
            .ok_or_else(|| row.invalid(round, "must be a 1-based round number"))?;
        let rms_deg = row.number(rms)?;
        if rms_deg < 0.0 {
            return Err(row.invalid(rms, "must not be negative"));
        }
        Ok(BadPriorRound {
            guess: row.text(guess).to_owned(),
            payload: row.text(payload).to_owned(),
            law: row.text(law).to_owned(),
            round: r,
            rms_deg,
            line: row.line,
        })
    })
}

/// Reads and validates `timeseries.csv`. An absent file is [`ResultsError::MissingFile`].
pub fn read_timeseries(path: &Path) -> Result<Vec<Sample>, ResultsError> {
    let mut table = Table::open(path)?;
    let case = table.column("case")?;
    let law = table.column("law")?;
    let draw = table.column("draw")?;
    let t = table.column("t")?;
    let rms = table.column("rms_inst_deg")?;
    table.rows(|row| {
        let rms_inst_deg = row.number(rms)?;
        if rms_inst_deg < 0.0 {
            return Err(row.invalid(rms, "must not be negative"));
        }
        Ok(Sample {
            case: row.text(case).to_owned(),
            law: row.law(law)?,
            draw: row.integer(draw)?,
            t: row.finite(t)?,
            rms_inst_deg,
            line: row.line,
        })
    })
}

/// A column located in the header.
#[derive(Debug, Clone, Copy)]
struct Col {
    index: usize,
    name: &'static str,
}

/// An open CSV file whose header has been read.
struct Table {
    path: PathBuf,
    reader: csv::Reader<File>,
    header: StringRecord,
}

impl Table {
    fn open(path: &Path) -> Result<Self, ResultsError> {
        let file = File::open(path).map_err(|source| {
            if source.kind() == std::io::ErrorKind::NotFound {
                ResultsError::MissingFile { path: path.to_owned() }
            } else {
                ResultsError::Io { path: path.to_owned(), source }
            }
        })?;
        let mut reader = csv::ReaderBuilder::new().has_headers(true).trim(csv::Trim::All).from_reader(file);
        let header = reader.headers().map_err(|e| csv_error(path, &e))?.clone();
        Ok(Self { path: path.to_owned(), reader, header })
    }

    fn column(&self, name: &'static str) -> Result<Col, ResultsError> {
        match self.header.iter().position(|h| h == name) {
            Some(index) => Ok(Col { index, name }),
            None => Err(ResultsError::MissingColumn {
                path: self.path.clone(),
                column: name.to_owned(),
                header: self.header.iter().collect::<Vec<_>>().join(","),
            }),
        }
    }

    /// Parses every data row with `parse`; an empty table is an error.
    fn rows<T>(&mut self, mut parse: impl FnMut(&Row<'_>) -> Result<T, ResultsError>) -> Result<Vec<T>, ResultsError> {
        let mut out = Vec::new();
        let mut record = StringRecord::new();
        while self.reader.read_record(&mut record).map_err(|e| csv_error(&self.path, &e))? {
            let line = record.position().map_or(0, csv::Position::line);
            out.push(parse(&Row { path: &self.path, line, record: &record })?);
        }
        if out.is_empty() {
            return Err(ResultsError::Empty { path: self.path.clone() });
        }
        Ok(out)
    }
}

/// Converts a CSV parser error into a [`ResultsError`] with the line number.
fn csv_error(path: &Path, error: &csv::Error) -> ResultsError {
    let line = error.position().map_or(0, csv::Position::line);
    let message = match error.kind() {
        csv::ErrorKind::UnequalLengths { expected_len, len, .. } => {
            format!("expected {expected_len} fields as in the header, found {len}")
        }
        csv::ErrorKind::Io(e) => {
            return ResultsError::Io { path: path.to_owned(), source: std::io::Error::new(e.kind(), e.to_string()) };
        }
        csv::ErrorKind::Utf8 { err, .. } => format!("invalid UTF-8: {err}"),
        _ => error.to_string(),
    };
    ResultsError::Malformed { path: path.to_owned(), line, message }
}

/// One data record with its location, for error messages.
struct Row<'a> {
    path: &'a Path,
    line: u64,
    record: &'a StringRecord,
}

impl Row<'_> {
    fn text(&self, col: Col) -> &str {
        self.record.get(col.index).unwrap_or("")
    }

    fn parse_error(&self, col: Col, expected: &'static str) -> ResultsError {
        ResultsError::Parse {
            path: self.path.to_owned(),
            line: self.line,
            column: col.name.to_owned(),
            value: self.text(col).to_owned(),
            expected,
        }
    }

    fn invalid(&self, col: Col, message: &str) -> ResultsError {
        ResultsError::Invalid {
            path: self.path.to_owned(),
            line: self.line,
            column: col.name.to_owned(),
            message: format!("`{}` {message}", self.text(col)),
        }
    }

    /// Any float, including `inf` and `NaN`.
    fn number(&self, col: Col) -> Result<f64, ResultsError> {
        self.text(col).parse::<f64>().map_err(|_| self.parse_error(col, "a number"))
    }

    fn finite(&self, col: Col) -> Result<f64, ResultsError> {
        let value = self.number(col)?;
        if value.is_finite() { Ok(value) } else { Err(self.invalid(col, "must be finite")) }
    }

    fn non_negative(&self, col: Col) -> Result<f64, ResultsError> {
        let value = self.number(col)?;
        if value.is_finite() && value >= 0.0 {
            // Normalise -0.0 so that values can be grouped by their bits.
            Ok(value + 0.0)
        } else {
            Err(self.invalid(col, "must be finite and non-negative"))
        }
    }

    fn integer(&self, col: Col) -> Result<u64, ResultsError> {
        self.text(col).parse::<u64>().map_err(|_| self.parse_error(col, "a non-negative integer"))
    }

    fn boolean(&self, col: Col) -> Result<bool, ResultsError> {
        match self.text(col) {
            "true" => Ok(true),
            "false" => Ok(false),
            _ => Err(self.parse_error(col, "a boolean (`true` or `false`)")),
        }
    }

    fn law(&self, col: Col) -> Result<Law, ResultsError> {
        Law::from_key(self.text(col)).ok_or_else(|| {
            self.parse_error(
                col,
                "a law (`no-adaptation`, `euclidean`, `const-pullback`, `natural`, `natural-exact-inverse` or \
                 `natural-retraction`)",
            )
        })
    }
}
