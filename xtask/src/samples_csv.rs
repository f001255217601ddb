//! The samples file of `cargo xtask identify` and `record`: a CSV file with
//! the header `t, q0..q(n-1), qd0..qd(n-1), [qdd0..qdd(n-1),] tau0..tau(n-1)`
//! (the `qdd` columns optional), one row per sample, time increasing.
//! Errors name the file, the line (1-based, the header is line 1) and the
//! column (1-based, with its name).

use nac_identify::Samples;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a samples file could not be read or written.
#[derive(Debug, Error)]
pub enum SamplesCsvError {
    /// The file could not be opened, read or written.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A row could not be split into fields (bad quoting or encoding).
    #[error("{}: line {line}: {message}", path.display())]
    Malformed {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The CSV reader's message.
        message: String,
    },
    /// A header column has the wrong name.
    #[error("{}: line 1, column {column}: expected `{expected}`, found `{found}` (header: t, q0.., qd0.., [qdd0..,] tau0..)", path.display())]
    BadHeader {
        /// The file.
        path: PathBuf,
        /// The column (1-based).
        column: usize,
        /// The expected name.
        expected: String,
        /// The name found.
        found: String,
    },
    /// The file has columns for another number of joints than the robot.
    #[error("{}: line 1: the columns are for {file} joints, the robot has {robot}", path.display())]
    JointCount {
        /// The file.
        path: PathBuf,
        /// Joints in the file (number of `q` columns).
        file: usize,
        /// Joints of the robot.
        robot: usize,
    },
    /// A row has the wrong number of fields.
    #[error("{}: line {line}: {found} columns, the header has {expected}", path.display())]
    ColumnCount {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// Columns in the header.
        expected: usize,
        /// Columns in this row.
        found: usize,
    },
    /// A field is not a number, or not finite.
    #[error("{}: line {line}, column {column} (`{name}`): `{text}` is not a finite number", path.display())]
    BadNumber {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// The column (1-based).
        column: usize,
        /// The column's name.
        name: String,
        /// The field as written.
        text: String,
    },
    /// Time does not increase.
    #[error("{}: line {line}, column 1 (`t`): time {t} does not increase (previous sample at {previous})", path.display())]
    TimeNotIncreasing {
        /// The file.
        path: PathBuf,
        /// The line.
        line: u64,
        /// This row's time.
        t: f64,
        /// The previous row's time.
        previous: f64,
    },
    /// Too few samples for the unknowns.
    #[error("{}: {samples} samples give {rows} torque equations for {params} unknown parameters; record at least {needed} samples", path.display())]
    TooFewSamples {
        /// The file.
        path: PathBuf,
        /// Samples read.
        samples: usize,
        /// Scalar equations.
        rows: usize,
        /// Unknowns.
        params: usize,
        /// Samples needed.
        needed: usize,
    },
}

/// The header for `n` joints, with or without `qdd`.
pub fn header(n: usize, with_qdd: bool) -> Vec<String> {
    let mut h = vec!["t".to_string()];
    let groups: &[&str] = if with_qdd { &["q", "qd", "qdd", "tau"] } else { &["q", "qd", "tau"] };
    for g in groups {
        h.extend((0..n).map(|j| format!("{g}{j}")));
    }
    h
}

/// Reads a samples file for a robot of `n` joints, needing at least
/// `params` unknowns' worth of equations (`n` per sample; one sample fewer
/// without `qdd`, which the filtered form spends on starting its filter).
///
/// # Errors
/// A [`SamplesCsvError`] naming the line and column at fault.
pub fn read_samples(path: &Path, n: usize, params: usize) -> Result<Samples, SamplesCsvError> {
    let file = std::fs::File::open(path).map_err(|source| SamplesCsvError::Io { path: path.into(), source })?;
    let mut reader = csv::ReaderBuilder::new().has_headers(false).flexible(true).trim(csv::Trim::All).from_reader(file);
    let mut records = reader.records();
    let malformed = |e: csv::Error| SamplesCsvError::Malformed {
        path: path.into(),
        line: e.position().map_or(0, |p| p.line()),
        message: e.to_string(),
    };
    let head = match records.next() {
        Some(r) => r.map_err(malformed)?,
        None => {
            return Err(SamplesCsvError::TooFewSamples {
                path: path.into(),
                samples: 0,
                rows: 0,
                params,
                needed: params.div_ceil(n) + 1,
            });
        }
    };
    let names: Vec<String> = head.iter().map(str::to_string).collect();
    // Joints in the file: the q columns right after t.
    let file_n = names.iter().skip(1).take_while(|c| c.starts_with('q') && c[1..].parse::<usize>().is_ok()).count();
    let with_qdd = names.iter().any(|c| c.starts_with("qdd"));
    let expected = header(file_n, with_qdd);
    for (k, e) in expected.iter().enumerate() {
        match names.get(k) {
            Some(f) if f == e => {}
            found => {
                return Err(SamplesCsvError::BadHeader {
                    path: path.into(),
                    column: k + 1,
                    expected: e.clone(),
                    found: found.cloned().unwrap_or_else(|| "<end of line>".into()),
                });
            }
        }
    }
    if names.len() > expected.len() {
        return Err(SamplesCsvError::BadHeader {
            path: path.into(),
            column: expected.len() + 1,
            expected: "<end of line>".into(),
            found: names[expected.len()].clone(),
        });
    }
    if file_n != n {
        return Err(SamplesCsvError::JointCount { path: path.into(), file: file_n, robot: n });
    }
    let mut s = Samples { n, qdd: with_qdd.then(Vec::new), ..Samples::default() };
    let width = expected.len();
    for record in records {
        let record = record.map_err(malformed)?;
        let line = record.position().map_or(0, |p| p.line());
        if record.len() != width {
            return Err(SamplesCsvError::ColumnCount { path: path.into(), line, expected: width, found: record.len() });
        }
        let mut values = Vec::with_capacity(width);
        for (k, text) in record.iter().enumerate() {
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => values.push(v),
                _ => {
                    return Err(SamplesCsvError::BadNumber {
                        path: path.into(),
                        line,
                        column: k + 1,
                        name: expected[k].clone(),
                        text: text.to_string(),
                    });
                }
            }
        }
        if let Some(&previous) = s.t.last()
            && values[0] <= previous
        {
            return Err(SamplesCsvError::TimeNotIncreasing { path: path.into(), line, t: values[0], previous });
        }
        s.t.push(values[0]);
        s.q.extend(&values[1..1 + n]);
        s.qd.extend(&values[1 + n..1 + 2 * n]);
        let mut at = 1 + 2 * n;
        if let Some(qdd) = &mut s.qdd {
            qdd.extend(&values[at..at + n]);
            at += n;
        }
        s.tau.extend(&values[at..at + n]);
    }
    let samples = s.len();
    let equations = if with_qdd { samples } else { samples.saturating_sub(1) };
    if equations * n < params {
        return Err(SamplesCsvError::TooFewSamples {
            path: path.into(),
            samples,
            rows: equations * n,
            params,
            needed: params.div_ceil(n) + usize::from(!with_qdd),
        });
    }
    Ok(s)
}

/// Writes `samples` as a samples file.
///
/// # Errors
/// [`SamplesCsvError::Io`].
pub fn write_samples(path: &Path, samples: &Samples) -> Result<(), SamplesCsvError> {
    let io = |source| SamplesCsvError::Io { path: path.into(), source };
    let mut text = header(samples.n, samples.qdd.is_some()).join(",");
    text.push('\n');
    let n = samples.n;
    for k in 0..samples.len() {
        let mut row = vec![format!("{:?}", samples.t[k])];
        let mut push = |v: &[f64]| row.extend(v[k * n..(k + 1) * n].iter().map(|x| format!("{x:?}")));
        push(&samples.q);
        push(&samples.qd);
        if let Some(qdd) = &samples.qdd {
            push(qdd);
        }
        push(&samples.tau);
        text.push_str(&row.join(","));
        text.push('\n');
    }
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    std::fs::write(path, text).map_err(io)
}
