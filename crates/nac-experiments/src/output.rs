//! The output files of an experiment and how they are written, resumed and
//! merged. Layout, under the output folder (default `target/nac/`):
//!
//! - `<experiment>/experiment.toml`: the experiment that produced the files.
//! - `<experiment>/trials.csv`: one row per trial (see [`TRIALS_HEADER`]).
//! - `<experiment>/rounds.csv`: one row per trial and round.
//! - `<experiment>/timeseries.csv`: instantaneous RMS samples (if recorded).
//! - `<experiment>/timing.csv`: wall time per trial (the only file that is
//!   not reproducible, so it is kept apart; trials run together on the
//!   batched plant each get their batch's time divided by its size).
//!
//! The study on another robot (`cargo xtask sweep --robot R`) writes the same
//! layout one level down, under `<robot>/` (the robot file's name); the
//! WAM's results stay directly under the output folder.
//!
//! Every file lists trials in enumeration order, whatever the number of
//! threads, so a seed always gives byte-identical CSV. A trial's rows are
//! written to the other files before its `trials.csv` row, which commits it.

use crate::ExperimentError;
use crate::error::io;
use crate::trial::TrialOutput;
use std::collections::HashSet;
use std::fs::{File, OpenOptions};
use std::io::{BufRead, BufReader, Write};
use std::path::{Path, PathBuf};

/// Header of `trials.csv`.
pub const TRIALS_HEADER: &str = "trial,experiment,case,law,sigma,inv_gamma,draw,seed,rms_deg,rms_last_round_deg,frac_inconsistent,final_divergence,final_param_error,max_torque,diverged,diverged_at,diverged_reason,redraws,ticks";
/// The columns appended to [`TRIALS_HEADER`] in the `trials.csv` of an
/// experiment that uses joint parameters or the realistic plant
/// ([`crate::Experiment::is_realistic`]): how the controller treats the joint
/// parameters (`none`, `fixed`, `adapted`), their gain `1/gamma_J` (0 when
/// not adapted), the smallest adapted joint
/// parameter over the run (empty when none is adapted), the fraction of
/// ticks with some joint's torque saturated, the encoder noise (deg) and the
/// control delay (ticks).
pub const TRIALS_EXTRA_COLUMNS: &str =
    "joint_params,joint_inv_gamma,min_joint_param,saturated_frac,noise_deg,delay_ticks";

/// Header of `rounds.csv`.
pub const ROUNDS_HEADER: &str = "trial,experiment,case,law,sigma,inv_gamma,draw,round,amplitude,rms_deg";
/// Header of `timeseries.csv`.
pub const TIMESERIES_HEADER: &str = "trial,experiment,case,law,draw,t,rms_inst_deg";
/// Header of `timing.csv`.
pub const TIMING_HEADER: &str = "trial,wall_seconds";

/// The files of one experiment folder.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Table {
    Trials,
    Rounds,
    Timeseries,
    Timing,
}

impl Table {
    pub(crate) const ALL: [Table; 4] = [Table::Rounds, Table::Timeseries, Table::Timing, Table::Trials];

    pub(crate) fn file(self) -> &'static str {
        match self {
            Table::Trials => "trials.csv",
            Table::Rounds => "rounds.csv",
            Table::Timeseries => "timeseries.csv",
            Table::Timing => "timing.csv",
        }
    }

    pub(crate) fn header(self) -> &'static str {
        match self {
            Table::Trials => TRIALS_HEADER,
            Table::Rounds => ROUNDS_HEADER,
            Table::Timeseries => TIMESERIES_HEADER,
            Table::Timing => TIMING_HEADER,
        }
    }

    /// The header, with [`TRIALS_EXTRA_COLUMNS`] for `trials.csv` of an
    /// extended experiment.
    pub(crate) fn header_with(self, extended: bool) -> std::borrow::Cow<'static, str> {
        if extended && self == Table::Trials {
            format!("{TRIALS_HEADER},{TRIALS_EXTRA_COLUMNS}").into()
        } else {
            self.header().into()
        }
    }
}

/// Quotes a CSV field if it needs it.
fn field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// The rows one trial contributes to each table, as CSV text (each row ends
/// with a newline).
pub(crate) fn rows(experiment: &str, out: &TrialOutput, extended: bool) -> [String; 4] {
    let t = &out.trial;
    let m = &out.outcome.metrics;
    let (diverged, at, reason) = match &out.outcome.termination {
        nac_control::Termination::Completed => ("false", String::new(), String::new()),
        nac_control::Termination::Diverged { t, reason } => ("true", format!("{t}"), reason.clone()),
    };
    let law = t.law.name();
    let case = field(&t.case);
    let mut trials = format!(
        "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
        t.index,
        experiment,
        case,
        law,
        t.sigma,
        t.inv_gamma,
        t.draw,
        t.seed,
        m.rms_deg,
        m.rms_last_round_deg,
        m.frac_inconsistent,
        m.final_divergence,
        m.final_param_error,
        m.max_torque,
        diverged,
        at,
        field(&reason),
        out.redraws,
        m.ticks
    );
    if extended {
        let min = m.min_joint_param.map_or(String::new(), |x| format!("{x}"));
        trials += &format!(
            ",{},{},{},{},{},{}",
            t.joint_mode.name(),
            t.joint_inv_gamma,
            min,
            m.saturated_frac,
            t.noise_deg,
            t.delay_ticks
        );
    }
    trials.push('\n');
    let mut rounds = String::new();
    for r in &out.outcome.rounds {
        rounds += &format!(
            "{},{},{},{},{},{},{},{},{},{}\n",
            t.index, experiment, case, law, t.sigma, t.inv_gamma, t.draw, r.round, r.amplitude, r.rms_deg
        );
    }
    let mut series = String::new();
    if let Some(rec) = &out.outcome.record {
        for (time, rms) in rec.t.iter().zip(&rec.rms_inst_deg) {
            series += &format!("{},{},{},{},{},{},{}\n", t.index, experiment, case, law, t.draw, time, rms);
        }
    }
    let timing = format!("{},{}\n", t.index, out.outcome.wall_seconds);
    [trials, rounds, series, timing]
}

/// Appends text to the tables of one experiment folder.
pub(crate) struct Writer {
    files: Vec<(Table, File, PathBuf)>,
}

impl Writer {
    /// Opens (creating with headers where missing) the tables in `dir`.
    pub(crate) fn open(dir: &Path, tables: &[Table], extended: bool) -> Result<Self, ExperimentError> {
        let mut files = Vec::new();
        for &t in tables {
            let path = dir.join(t.file());
            let mut f = OpenOptions::new().create(true).append(true).open(&path).map_err(io(&path))?;
            // Empty also when a run was killed between creating the file and
            // writing its header.
            let fresh = f.metadata().map_err(io(&path))?.len() == 0;
            if fresh {
                f.write_all(format!("{}\n", t.header_with(extended)).as_bytes()).map_err(io(&path))?;
            }
            files.push((t, f, path));
        }
        Ok(Self { files })
    }

    /// Writes one trial's rows; `trials.csv` last, so that a trial counts as
    /// done only once everything else of it is on disk.
    pub(crate) fn write(&mut self, text: &[String; 4]) -> Result<(), ExperimentError> {
        for want in Table::ALL {
            let k = match want {
                Table::Trials => 0,
                Table::Rounds => 1,
                Table::Timeseries => 2,
                Table::Timing => 3,
            };
            if let Some((_, f, path)) = self.files.iter_mut().find(|(t, _, _)| *t == want) {
                f.write_all(text[k].as_bytes()).map_err(io(path))?;
                f.flush().map_err(io(path))?;
            }
        }
        Ok(())
    }
}

/// Reads the trial indices (first column) of a table, after cutting off an
/// incomplete last line (a run killed mid-write).
pub(crate) fn repair_and_read_trials(path: &Path, header: &str) -> Result<Vec<usize>, ExperimentError> {
    if !path.exists() {
        return Ok(Vec::new());
    }
    truncate_partial_line(path)?;
    let file = File::open(path).map_err(io(path))?;
    let mut out = Vec::new();
    for (k, line) in BufReader::new(file).lines().enumerate() {
        let line = line.map_err(io(path))?;
        if k == 0 {
            if line != header {
                return Err(ExperimentError::Mismatch {
                    path: path.to_path_buf(),
                    message: format!("unexpected header `{line}` (expected `{header}`)"),
                });
            }
            continue;
        }
        let first = line.split(',').next().unwrap_or("");
        let index = first.parse::<usize>().map_err(|_| ExperimentError::Csv {
            path: path.to_path_buf(),
            line: k + 1,
            message: format!("column `trial`: cannot parse `{first}` as a trial index"),
        })?;
        out.push(index);
    }
    Ok(out)
}

/// Cuts a file back to its last newline.
fn truncate_partial_line(path: &Path) -> Result<(), ExperimentError> {
    let bytes = std::fs::read(path).map_err(io(path))?;
    let keep = bytes.iter().rposition(|&b| b == b'\n').map_or(0, |p| p + 1);
    if keep != bytes.len() {
        let f = OpenOptions::new().write(true).open(path).map_err(io(path))?;
        f.set_len(keep as u64).map_err(io(path))?;
    }
    Ok(())
}

/// Keeps only the rows of `keep` trials (and the header) in a table, after
/// cutting an incomplete last line; checks the header.
pub(crate) fn filter_table(path: &Path, header: &str, keep: &HashSet<usize>) -> Result<(), ExperimentError> {
    if !path.exists() {
        return Ok(());
    }
    truncate_partial_line(path)?;
    let text = std::fs::read_to_string(path).map_err(io(path))?;
    if let Some(first) = text.lines().next()
        && first != header
    {
        return Err(ExperimentError::Mismatch {
            path: path.to_path_buf(),
            message: format!("unexpected header `{first}` (expected `{header}`)"),
        });
    }
    let mut out = String::with_capacity(text.len());
    for (k, line) in text.lines().enumerate() {
        let keep_line =
            k == 0 || line.split(',').next().and_then(|f| f.parse::<usize>().ok()).is_some_and(|i| keep.contains(&i));
        if keep_line {
            out.push_str(line);
            out.push('\n');
        }
    }
    if out.len() != text.len() {
        let tmp = path.with_extension("csv.tmp");
        std::fs::write(&tmp, &out).map_err(io(&tmp))?;
        std::fs::rename(&tmp, path).map_err(io(path))?;
    }
    Ok(())
}

/// Merges the shard folders `shards` of one experiment into `dest`: rows of
/// every table sorted by trial index (each shard lists its trials in order),
/// which is byte-identical to an unsharded run.
pub(crate) fn merge_tables(shards: &[PathBuf], dest: &Path, extended: bool) -> Result<usize, ExperimentError> {
    std::fs::create_dir_all(dest).map_err(io(dest))?;
    let mut total = 0;
    for table in Table::ALL {
        let mut rows: Vec<(usize, String)> = Vec::new();
        let mut present = false;
        for dir in shards {
            let path = dir.join(table.file());
            if !path.exists() {
                continue;
            }
            present = true;
            let text = std::fs::read_to_string(&path).map_err(io(&path))?;
            for (k, line) in text.lines().enumerate() {
                if k == 0 {
                    if line != table.header_with(extended) {
                        return Err(ExperimentError::Mismatch {
                            path: path.clone(),
                            message: format!("unexpected header `{line}`"),
                        });
                    }
                    continue;
                }
                let i = line.split(',').next().and_then(|f| f.parse::<usize>().ok()).ok_or_else(|| {
                    ExperimentError::Csv {
                        path: path.clone(),
                        line: k + 1,
                        message: "column `trial`: not a trial index".into(),
                    }
                })?;
                rows.push((i, line.to_string()));
            }
        }
        if !present {
            continue;
        }
        // Stable: rows of one trial keep their order.
        rows.sort_by_key(|(i, _)| *i);
        if table == Table::Trials {
            total = rows.len();
        }
        let mut text = format!("{}\n", table.header_with(extended));
        for (_, r) in rows {
            text.push_str(&r);
            text.push('\n');
        }
        let path = dest.join(table.file());
        std::fs::write(&path, text).map_err(io(&path))?;
    }
    Ok(total)
}
