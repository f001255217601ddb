//! `cargo xtask sweep | merge | reproduce | show`: running the study.

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use nac_experiments::robots::{ForRobot, for_robot, robot_folder_name};
use nac_experiments::{BadPriorExperiment, Experiment, RunOptions, Shard, load_robot, merge, paper, run, summary};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The workspace root (xtask lives one level below it).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).parent().expect("xtask is inside the workspace").to_path_buf()
}

#[derive(Parser, Debug)]
#[command(name = "cargo xtask", about = "Run and reproduce the natural adaptive control study")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run experiments (resumable: trials already written are kept and skipped).
    Sweep(SweepArgs),
    /// Join the shards written by `sweep --shard K/N` into the main output
    /// (the configuration is read from the shards).
    Merge(MergeArgs),
    /// Sweep every experiment, plot, and write summary.md.
    Reproduce(ReproduceArgs),
    /// Write summary.md (tables, the paper's claims, the cross-robot table)
    /// from the CSV files under the output folder, without running anything.
    Summary {
        /// Output folder (default target/nac).
        #[arg(long)]
        out: Option<PathBuf>,
    },
    /// Print an experiment as TOML (a starting point for your own).
    Show {
        /// Built-in name (fig1, fig2, fig3, gains, friction, friction-noise, friction-delay, friction-gains,
        /// bad-prior).
        name: String,
    },
}

#[derive(Args, Debug)]
struct SelectArgs {
    /// A built-in experiment (fig1, fig2, fig3, gains, friction, friction-noise,
    /// friction-delay, friction-gains, bad-prior), all, or a path to an
    /// experiment TOML file.
    #[arg(long, short, default_value = "all")]
    experiment: String,
    /// Use the reduced `--quick` version of the built-in experiments.
    #[arg(long)]
    quick: bool,
    /// Override the number of random draws per case.
    #[arg(long)]
    draws: Option<usize>,
    /// Output folder (default target/nac, or target/nac-quick with --quick).
    #[arg(long)]
    out: Option<PathBuf>,
    #[command(flatten)]
    robot: RobotArgs,
}

/// Which robot the built-in experiments run on.
#[derive(Args, Debug, Clone, Default)]
pub struct RobotArgs {
    /// Run the built-in experiments on this robot (a URDF file) instead of
    /// the WAM; results go to `OUT/<robot file name>/`. Trajectories are
    /// fitted to its joint limits; experiments with WAM joint values are
    /// skipped.
    #[arg(long)]
    pub robot: Option<PathBuf>,
    /// The frame payload experiments place their loads in (default: the
    /// robot's last moving link).
    #[arg(long)]
    pub payload_frame: Option<String>,
}

#[derive(Args, Debug)]
struct MergeArgs {
    /// A built-in experiment name, or all (every one whose shards exist).
    #[arg(long, short, default_value = "all")]
    experiment: String,
    /// Merge in the default output folder of `--quick` runs.
    #[arg(long)]
    quick: bool,
    /// Output folder (default target/nac, or target/nac-quick with --quick).
    #[arg(long)]
    out: Option<PathBuf>,
    /// The robot the shards ran on (its results are under `OUT/<robot>/`).
    #[arg(long)]
    robot: Option<PathBuf>,
}

#[derive(Args, Debug)]
struct SweepArgs {
    #[command(flatten)]
    select: SelectArgs,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Trials stepped together on the batched plant, one per SIMD lane
    /// (1 = scalar plant; 4 or 8; default: 8 where the CPU has
    /// AVX-512, else 4). Results are identical for every width.
    #[arg(long)]
    batch: Option<usize>,
    /// Run only shard K of N (round-robin split of the trials), into OUT/shards/K-of-N.
    #[arg(long)]
    shard: Option<Shard>,
}

#[derive(Args, Debug)]
struct ReproduceArgs {
    /// The reduced study (a few draws; about a minute after the build).
    #[arg(long)]
    quick: bool,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Output folder (default target/nac, or target/nac-quick with --quick).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Trials stepped together on the batched plant, one per SIMD lane
    /// (1 = scalar plant; 4 or 8; default: 8 where the CPU has
    /// AVX-512, else 4). Results are identical for every width.
    #[arg(long)]
    batch: Option<usize>,
    /// Override the number of random draws per case.
    #[arg(long)]
    draws: Option<usize>,
    #[command(flatten)]
    robot: RobotArgs,
}

/// The robot of a run: the WAM (the paper's; results directly under OUT/, as
/// the docs and tests expect) or another one (results under `OUT/<name>/`).
#[derive(Clone, Debug, PartialEq)]
pub enum RobotChoice {
    /// The bundled WAM.
    Wam,
    /// Another robot.
    Other {
        /// Its path as recorded in the experiments: relative to the
        /// workspace root when inside it, else absolute.
        path: String,
        /// The folder of its results under the output folder.
        folder: String,
        /// The payload frame (default: last moving link).
        payload_frame: Option<String>,
    },
}

impl RobotChoice {
    /// Resolves `--robot` (relative to the current directory) and
    /// `--payload-frame`.
    ///
    /// # Errors
    /// A message if the file does not exist.
    pub fn resolve(robot: Option<&Path>, payload_frame: Option<&str>) -> Result<Self, String> {
        let Some(p) = robot else {
            return Ok(RobotChoice::Wam);
        };
        let root = workspace_root();
        let absolute =
            if p.is_absolute() { p.to_path_buf() } else { std::env::current_dir().map_err(|e| e.to_string())?.join(p) };
        let canonical = absolute.canonicalize().map_err(|e| format!("--robot {}: {e}", p.display()))?;
        let wam = root.join(paper::WAM_URDF).canonicalize().ok();
        if wam.as_ref() == Some(&canonical) {
            return Ok(RobotChoice::Wam);
        }
        let root = root.canonicalize().unwrap_or(root);
        let path = match canonical.strip_prefix(&root) {
            Ok(rel) => rel.display().to_string(),
            Err(_) => canonical.display().to_string(),
        };
        Ok(RobotChoice::Other {
            path,
            folder: robot_folder_name(&canonical),
            payload_frame: payload_frame.map(str::to_string),
        })
    }

    /// The folder that holds this robot's experiment folders.
    pub fn out_dir(&self, out: &Path) -> PathBuf {
        match self {
            RobotChoice::Wam => out.to_path_buf(),
            RobotChoice::Other { folder, .. } => out.join(folder),
        }
    }

    /// The built-in experiment adapted to this robot, or why it is skipped.
    ///
    /// # Errors
    /// A message if the robot cannot be loaded or the experiment does not
    /// fit it.
    pub fn adapt(&self, exp: Experiment) -> Result<ForRobot, String> {
        match self {
            RobotChoice::Wam => Ok(ForRobot::Run(Box::new(exp))),
            RobotChoice::Other { path, payload_frame, .. } => {
                let mut probe = exp.clone();
                probe.robot = path.clone();
                let model = load_robot(&probe, &workspace_root()).map_err(|e| e.to_string())?;
                for_robot(&exp, &model, path, payload_frame.as_deref()).map_err(|e| e.to_string())
            }
        }
    }
}

impl SelectArgs {
    fn out(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| default_out(self.quick))
    }

    fn robot(&self) -> Result<RobotChoice, String> {
        RobotChoice::resolve(self.robot.robot.as_deref(), self.robot.payload_frame.as_deref())
    }

    /// The experiments to run on the chosen robot (skipped ones reported).
    fn experiments_for(&self, robot: &RobotChoice) -> Result<Vec<Experiment>, String> {
        let list = self.experiments()?;
        if *robot != RobotChoice::Wam
            && !paper::BUILT_IN.contains(&self.experiment.as_str())
            && self.experiment != "all"
        {
            return Err(
                "--robot applies to the built-in experiments; in an experiment file, set `robot` instead".into()
            );
        }
        let mut out = Vec::new();
        for e in list {
            match robot.adapt(e)? {
                ForRobot::Run(e) => out.push(*e),
                ForRobot::Skip { reason } => println!("skipped: {reason}"),
            }
        }
        Ok(out)
    }

    /// The `bad-prior` experiment if the selection includes it (`all`,
    /// `bad-prior`, or a TOML file of that kind, recognised by its
    /// `guesses` list).
    fn bad_prior(&self) -> Result<Option<BadPriorExperiment>, String> {
        let exp = match self.experiment.as_str() {
            "all" | "bad-prior" => paper::bad_prior(),
            path if path.ends_with(".toml") && is_bad_prior_file(Path::new(path)) => {
                BadPriorExperiment::from_toml_file(Path::new(path)).map_err(|e| e.to_string())?
            }
            _ => return Ok(None),
        };
        Ok(Some(if self.quick { paper::quick_bad_prior(exp) } else { exp }))
    }

    fn experiments(&self) -> Result<Vec<Experiment>, String> {
        if self.experiment == "bad-prior"
            || (self.experiment.ends_with(".toml") && is_bad_prior_file(Path::new(&self.experiment)))
        {
            return Ok(Vec::new());
        }
        let mut list = if self.experiment == "all" {
            paper::BUILT_IN.iter().map(|n| paper::built_in(n).expect("built-in")).collect()
        } else if paper::BUILT_IN.contains(&self.experiment.as_str()) {
            vec![paper::built_in(&self.experiment).expect("built-in")]
        } else if self.experiment.ends_with(".toml") {
            vec![Experiment::from_toml_file(Path::new(&self.experiment)).map_err(|e| e.to_string())?]
        } else {
            return Err(unknown_experiment(&self.experiment) + ", all, or a path to a .toml file");
        };
        for e in &mut list {
            if self.quick {
                *e = paper::quick(e.clone());
            }
            if let Some(d) = self.draws {
                if d == 0 {
                    return Err("--draws must be at least 1".into());
                }
                // Payload cases are not random: they keep their single draw.
                if !matches!(e.cases, nac_experiments::Cases::Payload { .. }) {
                    e.draws = d;
                }
            }
        }
        Ok(list)
    }
}

/// Whether a TOML file holds a `bad-prior` experiment (a top-level
/// `guesses` list); unreadable files are not, and get the ordinary error.
fn is_bad_prior_file(path: &Path) -> bool {
    std::fs::read_to_string(path)
        .is_ok_and(|t| t.lines().map(str::trim_start).any(|l| l.starts_with("[[guesses]]") || l.starts_with("guesses")))
}

/// Runs the `bad-prior` experiment (on the WAM only: its loads sit on the
/// WAM's tool plate) and writes its CSV files; returns the wall time, or
/// `None` where it was skipped (another robot).
fn sweep_bad_prior(
    exp: &BadPriorExperiment,
    robot: &RobotChoice,
    out: &Path,
    threads: usize,
    batch: Option<usize>,
) -> Result<Option<f64>, String> {
    if *robot != RobotChoice::Wam {
        println!("skipped: {} (its loads are placed on the WAM's tool plate)", exp.name);
        return Ok(None);
    }
    let start = Instant::now();
    let path = workspace_root().join(&exp.robot);
    let model = nac_multibody::Model::from_urdf_file(&path).map_err(|e| format!("{}: {e}", path.display()))?;
    let outputs = exp.run(&model, threads, batch).map_err(|e| e.to_string())?;
    let dir = exp.write(&model, &outputs, out).map_err(|e| e.to_string())?;
    let t = start.elapsed().as_secs_f64();
    println!("{}: {} trials in {t:.1} s -> {}", exp.name, outputs.len(), dir.display());
    Ok(Some(t))
}

fn default_out(quick: bool) -> PathBuf {
    workspace_root().join("target").join(if quick { "nac-quick" } else { "nac" })
}

/// Runs the `sweep`, `merge`, `reproduce` and `show` commands.
///
/// # Errors
/// A message for the user.
pub fn run_study(args: &[String]) -> Result<(), String> {
    let cli =
        Cli::try_parse_from(std::iter::once("cargo xtask".to_string()).chain(args.iter().cloned())).map_err(|e| {
            // --help and --version are not errors.
            if matches!(e.kind(), clap::error::ErrorKind::DisplayHelp | clap::error::ErrorKind::DisplayVersion) {
                print!("{e}");
                return String::new();
            }
            e.to_string()
        })?;
    match cli.command {
        Command::Sweep(a) => {
            let robot = a.select.robot()?;
            let out = robot.out_dir(&a.select.out());
            for exp in a.select.experiments_for(&robot)? {
                sweep_one(
                    &exp,
                    &out,
                    &RunOptions {
                        threads: a.threads,
                        shard: a.shard,
                        batch: a.batch,
                        max_new_trials: None,
                        ahead: None,
                    },
                )?;
            }
            if let Some(exp) = a.select.bad_prior()? {
                if a.shard.is_some() {
                    println!("skipped: {} (not sharded; it takes well under a minute)", exp.name);
                } else {
                    sweep_bad_prior(&exp, &robot, &out, a.threads, a.batch)?;
                }
            }
            Ok(())
        }
        Command::Merge(a) => {
            let robot = RobotChoice::resolve(a.robot.as_deref(), None)?;
            let out = robot.out_dir(&a.out.clone().unwrap_or_else(|| default_out(a.quick)));
            let names: Vec<String> = if a.experiment == "all" {
                paper::BUILT_IN.iter().filter(|n| has_shards(&out, n)).map(|n| n.to_string()).collect()
            } else {
                vec![a.experiment.clone()]
            };
            if names.is_empty() {
                return Err(format!("no shards found under {}", out.join("shards").display()));
            }
            for name in names {
                let (exp, n) = merge(&name, &out).map_err(|e| e.to_string())?;
                println!(
                    "merged {n} trials of {} ({} draws per case, as the shards recorded) into {}",
                    exp.name,
                    exp.draws,
                    out.join(&exp.name).display()
                );
            }
            Ok(())
        }
        Command::Reproduce(a) => reproduce(&a),
        Command::Summary { out } => {
            let out = out.unwrap_or_else(|| default_out(false));
            let md = summary::summary_markdown(&out).map_err(|e| e.to_string())?;
            let path = out.join("summary.md");
            std::fs::write(&path, &md).map_err(|e| format!("{}: {e}", path.display()))?;
            print!("{md}");
            println!("wrote {}", path.display());
            Ok(())
        }
        Command::Show { name } if name == "bad-prior" => {
            print!("{}", paper::bad_prior().to_toml());
            Ok(())
        }
        Command::Show { name } => {
            print!("{}", paper::built_in(&name).map_err(|_| unknown_experiment(&name))?.to_toml());
            Ok(())
        }
    }
}

/// The error for a name that is no built-in experiment, listing them all,
/// `bad-prior` (a kind of its own, outside [`paper::BUILT_IN`]) included.
fn unknown_experiment(name: &str) -> String {
    let known = paper::BUILT_IN.iter().chain(&["bad-prior"]).copied().collect::<Vec<_>>().join(", ");
    nac_experiments::ExperimentError::UnknownExperiment { name: name.to_string(), known }.to_string()
}

fn sweep_one(exp: &Experiment, out: &Path, options: &RunOptions) -> Result<f64, String> {
    let robot = load_robot(exp, &workspace_root()).map_err(|e| e.to_string())?;
    let bar = ProgressBar::new(0);
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix:>6} [{bar:30}] {pos}/{len} trials  {per_sec}  elapsed {elapsed}  ETA {eta}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_prefix(exp.name.clone());
    let mut first = true;
    let report = run(exp, &robot, out, options, &mut |done, total| {
        if first {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
            bar.reset_eta();
            first = false;
        } else {
            bar.set_position(done as u64);
        }
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    println!(
        "{}: {} trials ({} already done, {} run) in {:.1} s -> {}",
        exp.name,
        report.total,
        report.skipped,
        report.ran,
        report.wall_seconds,
        report.dir.display()
    );
    Ok(report.wall_seconds)
}

/// Whether `out/shards/*/name` exists.
fn has_shards(out: &Path, name: &str) -> bool {
    std::fs::read_dir(out.join("shards"))
        .map(|entries| entries.flatten().any(|e| e.path().join(name).is_dir()))
        .unwrap_or(false)
}

fn reproduce(a: &ReproduceArgs) -> Result<(), String> {
    let select = SelectArgs {
        experiment: "all".into(),
        quick: a.quick,
        draws: a.draws,
        out: a.out.clone(),
        robot: a.robot.clone(),
    };
    let robot = select.robot()?;
    let out = robot.out_dir(&select.out());
    let start = Instant::now();
    let mut timings = Vec::new();
    for exp in select.experiments_for(&robot)? {
        let t = sweep_one(
            &exp,
            &out,
            &RunOptions { threads: a.threads, shard: None, batch: a.batch, max_new_trials: None, ahead: None },
        )?;
        timings.push((exp.name.clone(), t));
    }
    if let Some(exp) = select.bad_prior()?
        && let Some(t) = sweep_bad_prior(&exp, &robot, &out, a.threads, a.batch)?
    {
        timings.push((exp.name.clone(), t));
    }
    let files = crate::plot::plot_all(&out).map_err(|e| e.to_string())?;
    for f in &files {
        println!("wrote {}", f.display());
    }
    let threads = if a.threads == 0 { std::thread::available_parallelism().map_or(1, |n| n.get()) } else { a.threads };
    let mut md = summary::summary_markdown(&out).map_err(|e| e.to_string())?;
    md += "\n## This run\n\n| experiment | wall time (s) |\n|---|---|\n";
    for (name, t) in &timings {
        md += &format!("| {name} | {t:.1} |\n");
    }
    let sweeps: f64 = timings.iter().map(|(_, t)| t).sum();
    let width = a.batch.unwrap_or_else(nac_experiments::default_batch);
    md += &format!(
        "\nSweeps {sweeps:.1} s, total {:.1} s on {threads} worker threads, batch width {}{} (sweeps resume: a rerun only runs missing trials, so this is the time of this invocation).\n",
        start.elapsed().as_secs_f64(),
        width,
        if a.quick { ", --quick" } else { "" }
    );
    println!("sweep times (batch width {width}, {threads} worker threads):");
    let w = timings.iter().map(|(name, _)| name.len()).chain(["sweeps".len()]).max().unwrap_or(0);
    for (name, t) in &timings {
        println!("  {name:>w$}: {t:7.1} s");
    }
    println!("  {:>w$}: {sweeps:7.1} s", "sweeps");
    let path = out.join("summary.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {} ({:.1} s in all)", path.display(), start.elapsed().as_secs_f64());
    Ok(())
}
