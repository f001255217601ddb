//! Figure renderer for the reproduction of Lee, Wensing and Park,
//! "A Natural Adaptive Control Law for Robot Manipulators" (ICRA 2018), sec. V.
//!
//! The renderer reads **CSV files only**: the sweeps (`nac-experiments`) write
//! one folder per experiment under an output directory (default `target/nac`),
//! and [`plot_all`] turns each folder that exists into PNG and SVG figures
//! written next to the data:
//!
//! | folder  | reads                                         | writes                                   |
//! |---------|-----------------------------------------------|------------------------------------------|
//! | `fig1`  | `trials.csv`                                  | `fig1_rms.{png,svg}`, `fig1_consistency.{png,svg}` |
//! | `fig2`  | `rounds.csv` (+ `trials.csv` if present)      | `fig2.{png,svg}`                         |
//! | `fig3`  | `rounds.csv`, `timeseries.csv` (+ `trials.csv` if present) | `fig3.{png,svg}`            |
//! | `gains` | `trials.csv`                                  | `gains.{png,svg}`                        |
//! | `friction` | `trials.csv` (with the extra columns)      | `friction.{png,svg}`                     |
//! | `friction-noise`, `-delay`, `-gains` | `trials.csv` (with the extra columns) | `<folder>.{png,svg}` |
//! | `bad-prior` | its own `trials.csv`, `rounds.csv` | `bad_prior.{png,svg}` |
//!
//! The column layout of each file is described in `nac_experiments::results`, the one reader of the results (shared with the summary tables, so a figure and a table cannot disagree). Columns are
//! found by header name, so extra columns are ignored. Every error names the
//! file, the 1-based line (the header is line 1) and the column at fault.
//!
//! Statistics conventions (shared by all figures and the summary, see `nac_experiments::results::stats`): lines are
//! the mean over draws; shaded bands are the 10th-90th percentile over draws
//! (linear interpolation between order statistics); trials flagged
//! `diverged=true` are excluded from both, counted in the legend and marked
//! with a cross and their count at the top edge where they diverged (per
//! sigma, round or gain; in Fig. 3's time series, at the last sample).
//!
//! Each figure shows only the laws present in its data, in the fixed order
//! of [`Law::ALL`], with a fixed colour and marker per law.
//!
//! Text is rendered with the DejaVu Sans font embedded in the `dejavu` crate,
//! registered once under the family name `sans-serif`, so no system font
//! library is needed.

mod bad_prior;
mod common;
mod fig1;
mod fig2;
mod fig3;
mod friction;
mod gains;

pub use nac_experiments::results::Law;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// Everything that can go wrong while reading the CSV files or writing the
/// figures. Messages name the file and, where it applies, the 1-based line
/// (the header is line 1, the first data row line 2) and the column.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// A CSV file is absent, unreadable or malformed (the shared reader's
    /// error, naming the file, line and column).
    #[error(transparent)]
    Read(#[from] nac_experiments::results::ResultsError),
    /// Writing a figure failed.
    #[error("{}: {source}", .path.display())]
    Io {
        /// The file being written.
        path: PathBuf,
        /// The underlying IO error.
        source: std::io::Error,
    },
    /// The rows are individually valid but do not fit the figure, e.g. one
    /// law appears with several adaptation gains in an experiment that expects
    /// one.
    #[error("{}: {message}", .path.display())]
    Inconsistent {
        /// The CSV file.
        path: PathBuf,
        /// What does not fit.
        message: String,
    },
    /// Drawing or encoding a figure failed.
    #[error("cannot render {}: {message}", .path.display())]
    Render {
        /// The figure file being written.
        path: PathBuf,
        /// The plotting backend's message.
        message: String,
    },
    /// The embedded font could not be registered with plotters.
    #[error("cannot register the embedded DejaVu Sans font with plotters")]
    Font,
}

/// One experiment folder under the output directory.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Experiment {
    /// Fig. 1: tracking error and consistency versus noise level.
    Fig1,
    /// Fig. 2: tracking error over a sequence of rounds of varied amplitude.
    Fig2,
    /// Fig. 3: adaptation of an unknown payload on the last link.
    Fig3,
    /// Sensitivity of the tracking error to the adaptation gain `1/gamma`.
    Gains,
    /// Links only vs. links and joint parameters with friction and armature.
    Friction,
    /// Tracking error vs. encoder noise on the realistic plant.
    FrictionNoise,
    /// Tracking error vs. control delay on the realistic plant.
    FrictionDelay,
    /// Tracking error vs. the joint parameters' gain.
    FrictionGains,
    /// Wrong payload guesses: direct, composite and indirect schemes.
    BadPrior,
}

impl Experiment {
    /// All experiments, in the order [`plot_all`] renders them.
    pub const ALL: [Experiment; 9] = [
        Experiment::Fig1,
        Experiment::Fig2,
        Experiment::Fig3,
        Experiment::Gains,
        Experiment::Friction,
        Experiment::FrictionNoise,
        Experiment::FrictionDelay,
        Experiment::FrictionGains,
        Experiment::BadPrior,
    ];

    /// The folder name under the output directory (`fig1`, ..., `gains`).
    pub fn dir_name(self) -> &'static str {
        match self {
            Experiment::Fig1 => "fig1",
            Experiment::Fig2 => "fig2",
            Experiment::Fig3 => "fig3",
            Experiment::Gains => "gains",
            Experiment::Friction => "friction",
            Experiment::FrictionNoise => "friction-noise",
            Experiment::FrictionDelay => "friction-delay",
            Experiment::FrictionGains => "friction-gains",
            Experiment::BadPrior => "bad-prior",
        }
    }
}

/// Renders the figures of every experiment folder that exists under
/// `out_dir` and returns the paths written (PNG and SVG of each figure).
///
/// Folders that do not exist are skipped without error; a folder that exists
/// but lacks a required CSV, or holds a malformed one, is an error.
pub fn plot_all(out_dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let mut written = Vec::new();
    for experiment in Experiment::ALL {
        if out_dir.join(experiment.dir_name()).is_dir() {
            written.extend(plot_experiment(out_dir, experiment)?);
        }
    }
    Ok(written)
}

/// Renders the figures of one experiment from `out_dir/<folder>/*.csv` into
/// the same folder and returns the paths written. Unlike [`plot_all`], a
/// missing folder is an error (its CSV files are reported missing).
pub fn plot_experiment(out_dir: &Path, experiment: Experiment) -> Result<Vec<PathBuf>, PlotError> {
    register_fonts()?;
    let dir = out_dir.join(experiment.dir_name());
    match experiment {
        Experiment::Fig1 => fig1::render(&dir),
        Experiment::Fig2 => fig2::render(&dir),
        Experiment::Fig3 => fig3::render(&dir),
        Experiment::Gains => gains::render(&dir),
        Experiment::Friction => friction::render_friction(&dir),
        Experiment::FrictionNoise => friction::render_sweep(&dir, "noise"),
        Experiment::FrictionDelay => friction::render_sweep(&dir, "delay"),
        Experiment::FrictionGains => friction::render_sweep(&dir, "gains"),
        Experiment::BadPrior => bad_prior::render(&dir),
    }
}

/// Registers DejaVu Sans (regular, bold, oblique) under the family
/// `sans-serif`, once per process.
fn register_fonts() -> Result<(), PlotError> {
    use plotters::style::{FontStyle, register_font};
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        register_font("sans-serif", FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && register_font("sans-serif", FontStyle::Bold, dejavu::sans::bold()).is_ok()
            && register_font("sans-serif", FontStyle::Oblique, dejavu::sans::oblique()).is_ok()
            && register_font("sans-serif", FontStyle::Italic, dejavu::sans::oblique()).is_ok()
    });
    if ok { Ok(()) } else { Err(PlotError::Font) }
}

/// Usage of the `plot` subcommand.
pub const PLOT_HELP: &str = "\
cargo xtask plot [--out DIR]

Renders the figures (PNG and SVG) of every experiment folder found under DIR
(fig1, fig2, fig3, gains, friction*, bad-prior) from its CSV files, and prints the files written.

Options:
  --out DIR   output directory of the sweeps [default: target/nac under the
              workspace root]
  -h, --help  print this help
";

/// The default output directory: `target/nac` under the workspace root
/// (the parent of the `xtask` crate), independent of the current directory.
pub fn default_out_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap_or_else(|| Path::new(".")).join("target").join("nac")
}

/// Entry point of `cargo xtask plot [--out DIR]`; `args` are the arguments
/// after `plot`. Prints each file written, one per line, on stdout.
///
/// Returns an error message (for stderr) on bad arguments, when no
/// experiment folder exists under the output directory, or when plotting
/// fails.
pub fn run_plot(args: &[String]) -> Result<(), String> {
    let mut out_dir = None;
    let mut iter = args.iter();
    while let Some(arg) = iter.next() {
        match arg.as_str() {
            "-h" | "--help" => {
                print!("{PLOT_HELP}");
                return Ok(());
            }
            "--out" => match iter.next() {
                Some(dir) => out_dir = Some(PathBuf::from(dir)),
                None => return Err(format!("`--out` needs a directory\n\n{PLOT_HELP}")),
            },
            other => match other.strip_prefix("--out=") {
                Some(dir) => out_dir = Some(PathBuf::from(dir)),
                None => return Err(format!("unexpected argument `{other}`\n\n{PLOT_HELP}")),
            },
        }
    }
    let out_dir = out_dir.unwrap_or_else(default_out_dir);
    let written = plot_all(&out_dir).map_err(|e| e.to_string())?;
    if written.is_empty() {
        let names: Vec<&str> = Experiment::ALL.iter().map(|e| e.dir_name()).collect();
        return Err(format!("nothing to plot: none of {} exists under {}", names.join(", "), out_dir.display()));
    }
    for path in &written {
        println!("{}", path.display());
    }
    Ok(())
}
