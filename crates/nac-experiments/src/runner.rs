//! Running an experiment: trials on rayon workers, written in order as they
//! finish, resumable, and splittable into shards.

use crate::ExperimentError;
use crate::error::io;
use crate::output::{Table, Writer, filter_table, merge_tables, repair_and_read_trials, rows};
use crate::spec::Experiment;
use crate::trial::{Trial, TrialOutput, TrialSpace, run_stream, run_trial};
use nac_multibody::Model;
use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Instant;

/// A slice `K/N` of an experiment's trials: those whose index is `K-1`
/// modulo `N` (round robin, so shards get similar work).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    /// This shard, from 1.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("shard `{s}` must look like K/N, e.g. 3/8"))?;
        let k: usize = k.trim().parse().map_err(|_| format!("shard `{s}`: K is not a number"))?;
        let n: usize = n.trim().parse().map_err(|_| format!("shard `{s}`: N is not a number"))?;
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard `{s}`: need 1 <= K <= N"));
        }
        Ok(Shard { k, n })
    }
}

impl Shard {
    /// How many of `total` trials this shard holds.
    pub fn count(&self, total: usize) -> usize {
        total / self.n + usize::from(total % self.n > self.k - 1)
    }

    /// The index of this shard's `pos`-th trial (`k - 1 + pos n`).
    pub fn index(&self, pos: usize) -> usize {
        self.k - 1 + pos * self.n
    }

    /// Whether trial `index` belongs to this shard.
    pub fn contains(&self, index: usize) -> bool {
        index % self.n == self.k - 1
    }

    /// The folder this shard writes to under the output folder.
    pub fn dir(&self, out: &Path) -> PathBuf {
        out.join("shards").join(format!("{}-of-{}", self.k, self.n))
    }
}

/// How to run.
#[derive(Clone, Debug, Default)]
pub struct RunOptions {
    /// Worker threads (`0`: rayon's default, one per core).
    pub threads: usize,
    /// Run only this shard (into `<out>/shards/K-of-N/`).
    pub shard: Option<Shard>,
    /// Trials stepped together on the batched plant, one per SIMD lane:
    /// 1 (the scalar plant), 4 or 8 ([`BATCH_WIDTHS`]); `None` for
    /// [`default_batch`]. The files are the same for every width.
    pub batch: Option<usize>,
    /// Stop after writing this many new trials, dropping whatever else has
    /// been computed, as an interruption would (for tests of resume).
    pub max_new_trials: Option<usize>,
    /// How far the workers may run ahead of the writer, in trials per lane
    /// of their batches (`None`: [`DEFAULT_AHEAD`]): the bound on the
    /// finished trials waiting for an earlier one, which an interruption
    /// loses. Never changes a file.
    pub ahead: Option<usize>,
}

/// [`RunOptions::ahead`] by default: 16 trials per lane.
pub const DEFAULT_AHEAD: usize = 16;

/// The batch width used when [`RunOptions::batch`] is `None`: the width
/// that suits the machine's SIMD registers, 8 with AVX-512 and 4 otherwise
/// ([`nac_multibody::batch::native_width`], chosen from the benchmarks in
/// `docs/benchmarks.md`).
pub fn default_batch() -> usize {
    nac_multibody::batch::native_width()
}

/// The batch widths the sweep takes: 1 (the scalar plant) and the widths of
/// [`nac_control::LANE_WIDTHS`], which [`default_batch`] picks from: 4
/// (AVX2, or two-wide SSE2 and NEON) and 8 (AVX-512). Each compiled width
/// costs about 15 s of CPU time in a fresh build of `nac-control`, and
/// widths 2 and 16 were slower than 4 and 8 on both instruction sets
/// (`docs/benchmarks.md`, "Trials per second per core"; the batched
/// kernels themselves take any width).
pub const BATCH_WIDTHS: [usize; 3] = [1, nac_control::LANE_WIDTHS[0], nac_control::LANE_WIDTHS[1]];

/// Runs the trials `next` hands out, on the scalar plant one at a time
/// (`width` 1) or streamed through a batched plant of `width` lanes
/// ([`run_stream`]), each output into `done` with its position.
fn run_trials(
    width: usize,
    exp: &Experiment,
    robot: &Model,
    next: &mut dyn FnMut() -> Option<(usize, Trial)>,
    done: &mut dyn FnMut(usize, Result<TrialOutput, ExperimentError>),
) {
    match width {
        1 => {
            while let Some((pos, t)) = next() {
                done(pos, run_trial(exp, robot, &t));
            }
        }
        w if nac_control::LANE_WIDTHS.contains(&w) => run_stream(w, exp, robot, next, done),
        // A width in `BATCH_WIDTHS` without its arm here: an error rather
        // than a silent fall-back to the scalar plant (the tests run every
        // listed width).
        other => {
            while let Some((pos, _)) = next() {
                done(pos, Err(unsupported_width(exp, other)));
            }
        }
    }
}

/// Why a batch width is refused: the sweep is not compiled for it.
pub(crate) fn unsupported_width_message(width: usize) -> String {
    format!("batch width {width}: must be one of {BATCH_WIDTHS:?}")
}

/// The error for a batch width the sweep is not compiled for.
fn unsupported_width(exp: &Experiment, width: usize) -> ExperimentError {
    ExperimentError::Invalid { experiment: exp.name.clone(), message: unsupported_width_message(width) }
}

/// What a run did.
#[derive(Clone, Debug, PartialEq)]
pub struct RunReport {
    /// The experiment's folder.
    pub dir: PathBuf,
    /// Trials of this (shard of the) experiment.
    pub total: usize,
    /// Trials found already done and skipped.
    pub skipped: usize,
    /// Trials run now.
    pub ran: usize,
    /// Wall time (s).
    pub wall_seconds: f64,
}

/// The folder an experiment writes to.
pub fn experiment_dir(out: &Path, exp: &Experiment, shard: Option<Shard>) -> PathBuf {
    match shard {
        Some(s) => s.dir(out).join(&exp.name),
        None => out.join(&exp.name),
    }
}

/// Runs `exp` on the true model `robot`, writing under `out`. Trials already
/// in the folder's `trials.csv` are kept and skipped; the rest run on
/// `options.threads` rayon workers and are written in enumeration order as
/// they finish, so an interrupted run loses at most the trials in flight
/// and those finished after the oldest of them (no more than
/// [`RunOptions::ahead`] per lane of the workers' batches), and a rerun
/// completes it to exactly the same files. `progress(done, total)` is
/// called after each trial is written.
///
/// # Errors
/// [`ExperimentError::Mismatch`] if the folder holds another configuration's
/// results; I/O errors; [`ExperimentError::Trial`] if a trial cannot be set up.
pub fn run(
    exp: &Experiment,
    robot: &Model,
    out: &Path,
    options: &RunOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RunReport, ExperimentError> {
    let start = Instant::now();
    exp.validate()?;
    exp.validate_for(robot)?;
    let dir = experiment_dir(out, exp, options.shard);
    std::fs::create_dir_all(&dir).map_err(io(&dir))?;
    check_manifest(&dir, exp)?;

    let width = options.batch.unwrap_or_else(default_batch);
    if !BATCH_WIDTHS.contains(&width) {
        return Err(unsupported_width(exp, width));
    }
    // This shard's trials, by position: computed from their index, never listed.
    let space = TrialSpace::new(exp)?;
    let shard = options.shard.unwrap_or(Shard { k: 1, n: 1 });
    let total = shard.count(space.len());
    let trial_at = |pos: usize| space.trial(shard.index(pos)).expect("positions below the count are trials");
    let tables: Vec<Table> =
        Table::ALL.into_iter().filter(|t| *t != Table::Timeseries || exp.timeseries_every.is_some()).collect();

    // Resume: the committed trials must be a prefix of this shard's order.
    let done = repair_and_read_trials(&dir.join(Table::Trials.file()), &Table::Trials.header_with(exp.is_realistic()))?;
    for (k, &i) in done.iter().enumerate() {
        let expected = (k < total).then(|| shard.index(k));
        if expected != Some(i) {
            return Err(ExperimentError::Mismatch {
                path: dir.join(Table::Trials.file()),
                message: format!(
                    "row {} holds trial {i}, expected trial {expected:?} of this experiment and shard",
                    k + 2
                ),
            });
        }
    }
    let keep: HashSet<usize> = done.iter().copied().collect();
    for t in &tables {
        if *t != Table::Trials {
            filter_table(&dir.join(t.file()), &t.header_with(exp.is_realistic()), &keep)?;
        }
    }
    let _lock = lock_folder(&dir)?;
    let mut writer = Writer::open(&dir, &tables, exp.is_realistic())?;
    let skipped = done.len();
    progress(skipped, total);

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(options.threads)
        .build()
        .map_err(|e| ExperimentError::Invalid { experiment: exp.name.clone(), message: format!("thread pool: {e}") })?;
    let (tx, rx) = mpsc::channel::<(usize, Result<TrialOutput, ExperimentError>)>();
    let n_todo = total - skipped;
    // Stop writing after this many trials (tests of interruption), as if killed.
    let n_write = options.max_new_trials.map_or(n_todo, |m| m.min(n_todo));
    let stop = AtomicBool::new(false);
    // The trials are handed out one at a time in order, each worker
    // streaming them through its batch's lanes as lanes free up. A result
    // waits in the reorder buffer below for the earlier trials still in
    // flight; no trial is handed out more than `ahead` lane-loads past the
    // first one not yet written, so however unequal the trials' lengths
    // the buffer stays short and an interrupted run loses at most that
    // many finished trials besides the ones in flight. (A lane then waits
    // until the trial holding the writer back ends.) A trial's numbers do
    // not depend on its lane or neighbours (the batched plant is
    // bit-identical per lane), so neither the width nor the thread count
    // changes a file.
    let window = options.ahead.unwrap_or(DEFAULT_AHEAD).max(1) * width * pool.current_num_threads();
    let next_trial = AtomicUsize::new(0);
    let written_so_far = AtomicUsize::new(0);
    let mut written = 0;
    let result = std::thread::scope(|scope| -> Result<(), ExperimentError> {
        let (stop, next_trial, written_so_far, trial_at) = (&stop, &next_trial, &written_so_far, &trial_at);
        scope.spawn(move || {
            pool.scope(|s| {
                for _ in 0..pool.current_num_threads() {
                    let tx = tx.clone();
                    s.spawn(move |_| {
                        // Positions relative to the first trial not yet done;
                        // none while the window past the writer is full.
                        let mut next = || {
                            let ahead = next_trial.load(Ordering::Relaxed);
                            if stop.load(Ordering::Relaxed)
                                || ahead >= n_todo
                                || ahead >= written_so_far.load(Ordering::Relaxed) + window
                            {
                                return None;
                            }
                            let pos = next_trial.fetch_add(1, Ordering::Relaxed);
                            (pos < n_todo).then(|| (pos, trial_at(skipped + pos)))
                        };
                        // After an error or an interruption the writer stops
                        // reading (and sets `stop`): then the rest is moot.
                        let mut done = |pos, out| {
                            if tx.send((pos, out)).is_err() {
                                stop.store(true, Ordering::Relaxed);
                            }
                        };
                        // The stream ends when this worker's lanes are empty
                        // and nothing can be handed out: for good, or until
                        // the writer catches up with a trial of the other
                        // workers.
                        loop {
                            run_trials(width, exp, robot, &mut next, &mut done);
                            if stop.load(Ordering::Relaxed) || next_trial.load(Ordering::Relaxed) >= n_todo {
                                break;
                            }
                            std::thread::sleep(std::time::Duration::from_millis(1));
                        }
                    });
                }
            });
        });
        let halt = || stop.store(true, Ordering::Relaxed);
        // Reorder buffer: write position `written` as soon as it is here.
        let mut pending: BTreeMap<usize, TrialOutput> = BTreeMap::new();
        for (pos, res) in rx.iter() {
            if written == n_write {
                break;
            }
            pending.insert(pos, res.inspect_err(|_| halt())?);
            while written < n_write
                && let Some(out) = pending.remove(&written)
            {
                writer.write(&rows(&exp.name, &out, exp.is_realistic())).inspect_err(|_| halt())?;
                written += 1;
                written_so_far.store(written, Ordering::Relaxed);
                progress(skipped + written, total);
            }
            if written == n_write {
                break;
            }
        }
        halt();
        Ok(())
    });
    result?;
    Ok(RunReport { dir, total, skipped, ran: written, wall_seconds: start.elapsed().as_secs_f64() })
}

/// Takes an exclusive advisory lock on `<dir>/.lock` for the life of the
/// returned file, so that two sweeps never append to the same folder. The
/// operating system drops the lock when the process ends, however it ends,
/// so an interrupted sweep never leaves a stale lock behind.
fn lock_folder(dir: &Path) -> Result<std::fs::File, ExperimentError> {
    let path = dir.join(".lock");
    let file = std::fs::OpenOptions::new().create(true).truncate(false).write(true).open(&path).map_err(io(&path))?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => {
            Err(ExperimentError::Mismatch { path, message: "another sweep is writing to this folder right now".into() })
        }
        Err(std::fs::TryLockError::Error(e)) => Err(ExperimentError::Io { path, source: e }),
    }
}

/// Writes `experiment.toml`, or checks that the one there is this experiment.
fn check_manifest(dir: &Path, exp: &Experiment) -> Result<(), ExperimentError> {
    let path = dir.join("experiment.toml");
    let text = exp.to_toml();
    if path.exists() {
        let old = std::fs::read_to_string(&path).map_err(io(&path))?;
        if old != text {
            let fields = differing_fields(&old, &text);
            return Err(ExperimentError::Mismatch {
                path,
                message: format!(
                    "this folder holds results of a different configuration of `{}` ({}); they are kept: use another --out folder for this configuration",
                    exp.name,
                    describe_differences(&fields, "here", "now")
                ),
            });
        }
    } else {
        std::fs::write(&path, text).map_err(io(&path))?;
    }
    Ok(())
}

/// One setting that differs between two experiment files: its dotted path
/// (`trajectory.amplitudes`, `cases.sigmas`) and its two values as TOML.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FieldDifference {
    /// Dotted path of the setting.
    pub field: String,
    /// Its value in the first file (`<absent>` if not set).
    pub first: String,
    /// Its value in the second file.
    pub second: String,
}

/// The settings that differ between two experiments given as TOML text, in
/// key order (files that do not parse as TOML differ as a whole).
pub fn differing_fields(a: &str, b: &str) -> Vec<FieldDifference> {
    fn walk(path: &str, a: Option<&toml::Value>, b: Option<&toml::Value>, out: &mut Vec<FieldDifference>) {
        match (a, b) {
            (Some(toml::Value::Table(x)), Some(toml::Value::Table(y))) => {
                let keys: std::collections::BTreeSet<&String> = x.keys().chain(y.keys()).collect();
                for k in keys {
                    let p = if path.is_empty() { k.clone() } else { format!("{path}.{k}") };
                    walk(&p, x.get(k), y.get(k), out);
                }
            }
            (x, y) if x == y => {}
            (x, y) => {
                let show = |v: Option<&toml::Value>| v.map_or_else(|| "<absent>".to_string(), |v| v.to_string());
                out.push(FieldDifference { field: path.to_string(), first: show(x), second: show(y) });
            }
        }
    }
    let mut out = Vec::new();
    match (a.parse::<toml::Table>(), b.parse::<toml::Table>()) {
        (Ok(x), Ok(y)) => walk("", Some(&toml::Value::Table(x)), Some(&toml::Value::Table(y)), &mut out),
        _ => out.push(FieldDifference {
            field: "<file>".into(),
            first: "unreadable".into(),
            second: "unreadable".into(),
        }),
    }
    out
}

fn describe_differences(fields: &[FieldDifference], first: &str, second: &str) -> String {
    let shown: Vec<String> =
        fields.iter().take(6).map(|d| format!("`{}` is {} {first}, {} {second}", d.field, d.first, d.second)).collect();
    let more = if fields.len() > 6 { format!(" and {} more", fields.len() - 6) } else { String::new() };
    format!("{}{more}", shown.join("; "))
}

/// Joins the shards of experiment `name` found under `<out>/shards/` into
/// `<out>/<name>/`, after checking that they are all there, all complete,
/// and run with the same configuration. The configuration is the one the
/// shards recorded (their `experiment.toml`), so nothing needs repeating.
/// Returns it with the number of trials.
///
/// # Errors
/// [`ExperimentError::Mismatch`] for missing or incomplete shards, for
/// shards run with different configurations (naming the settings that
/// differ), or for a destination holding another configuration's results.
pub fn merge(name: &str, out: &Path) -> Result<(Experiment, usize), ExperimentError> {
    let root = out.join("shards");
    let entries = std::fs::read_dir(&root).map_err(io(&root))?;
    let mut found: Vec<(Shard, PathBuf)> = Vec::new();
    for e in entries {
        let e = e.map_err(io(&root))?;
        let folder = e.file_name().to_string_lossy().to_string();
        let Some(shard) = folder.split_once("-of-").and_then(|(k, n)| format!("{k}/{n}").parse::<Shard>().ok()) else {
            continue;
        };
        let dir = e.path().join(name);
        if dir.exists() {
            found.push((shard, dir));
        }
    }
    let mismatch = |message: String| ExperimentError::Mismatch { path: root.clone(), message };
    let Some(n) = found.first().map(|(s, _)| s.n) else {
        return Err(mismatch(format!("no shards of `{name}` found")));
    };
    if found.iter().any(|(s, _)| s.n != n) {
        return Err(mismatch(format!("shards of `{name}` were made with different N")));
    }
    found.sort_by_key(|(s, _)| s.k);
    let ks: Vec<usize> = found.iter().map(|(s, _)| s.k).collect();
    if ks != (1..=n).collect::<Vec<_>>() {
        return Err(mismatch(format!("shards of `{name}`: found {ks:?} of 1..={n}")));
    }
    // The configuration, from the shards themselves; all must agree.
    let mut texts = Vec::with_capacity(found.len());
    for (_, dir) in &found {
        let path = dir.join("experiment.toml");
        texts.push(std::fs::read_to_string(&path).map_err(io(&path))?);
    }
    for (k, text) in texts.iter().enumerate().skip(1) {
        if *text != texts[0] {
            let fields = differing_fields(&texts[0], text);
            return Err(mismatch(format!(
                "shards of `{name}` were run with different configurations: {}; re-run shard {k1}/{n} with the settings of the others (its results are kept)",
                describe_differences(&fields, &format!("in shard 1/{n}"), &format!("in shard {}/{n}", k + 1)),
                k1 = k + 1
            )));
        }
    }
    let exp = Experiment::from_toml_file(&found[0].1.join("experiment.toml"))?;
    if exp.name != name {
        return Err(mismatch(format!("the shards' experiment.toml names `{}`, not `{name}`", exp.name)));
    }
    let all = TrialSpace::new(&exp)?.len();
    for (shard, dir) in &found {
        let want = shard.count(all);
        let have =
            repair_and_read_trials(&dir.join(Table::Trials.file()), &Table::Trials.header_with(exp.is_realistic()))?
                .len();
        if have != want {
            return Err(mismatch(format!(
                "shard {}/{} of `{name}` is incomplete: {have} of {want} trials",
                shard.k, n
            )));
        }
    }
    let dest = out.join(name);
    std::fs::create_dir_all(&dest).map_err(io(&dest))?;
    check_manifest(&dest, &exp)?;
    let dirs: Vec<PathBuf> = found.into_iter().map(|(_, d)| d).collect();
    let count = merge_tables(&dirs, &dest, exp.is_realistic())?;
    Ok((exp, count))
}
