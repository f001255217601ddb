//! `nac.sweep`: a whole experiment (a TOML file) on rayon workers, written
//! as CSV, with the GIL released.

use crate::convert::{experiment_error, os_error};
use crate::input;
use nac_experiments::{Experiment, RunOptions, load_robot, run};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::path::PathBuf;

/// Runs the experiment described by the TOML file `experiment` into
/// `out_dir/<name>/` (`trials.csv`, `rounds.csv`, ...), exactly as
/// `cargo xtask sweep --experiment FILE` does: trials seeded from
/// (seed, case, draw), written in trial order, so the files do not depend
/// on `threads` (0: one per core) or `batch` (1, 4 or 8 lanes of
/// the batched plant; default 8 with AVX-512, else 4). A folder with some trials already done
/// is resumed. The experiment's `robot` path, when relative, is taken from
/// `root` (default: the current directory). Runs without holding the GIL.
///
/// Returns `{"dir", "total", "skipped", "ran", "wall_seconds"}`. Raises
/// `OSError` for files that cannot be read or written and `ValueError` for
/// an invalid experiment.
#[pyfunction]
#[pyo3(signature = (experiment, out_dir, *, threads = 0, batch = None, root = None))]
pub(crate) fn sweep<'py>(
    py: Python<'py>,
    experiment: PathBuf,
    out_dir: PathBuf,
    threads: i64,
    batch: Option<i64>,
    root: Option<PathBuf>,
) -> PyResult<Bound<'py, PyDict>> {
    let threads = input::count("threads", threads)?;
    let batch = batch.map(|b| input::count("batch", b)).transpose()?;
    let root = match root {
        Some(r) => r,
        // The working directory can be gone (removed under the process) or
        // unreadable: a file-system failure, so `OSError` like every other.
        None => std::env::current_dir().map_err(|e| os_error(&e, format!("current directory: {e}")))?,
    };
    let options = RunOptions { threads, batch, ..RunOptions::default() };
    let report = py
        .detach(|| -> Result<_, nac_experiments::ExperimentError> {
            let exp = Experiment::from_toml_file(&experiment)?;
            let robot = load_robot(&exp, &root)?;
            run(&exp, &robot, &out_dir, &options, &mut |_, _| {})
        })
        .map_err(experiment_error)?;
    let d = PyDict::new(py);
    d.set_item("dir", report.dir.display().to_string())?;
    d.set_item("total", report.total)?;
    d.set_item("skipped", report.skipped)?;
    d.set_item("ran", report.ran)?;
    d.set_item("wall_seconds", report.wall_seconds)?;
    Ok(d)
}
