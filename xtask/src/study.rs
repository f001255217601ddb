//! `cargo xtask sweep | merge | reproduce | show`: running the study.

use clap::{Args, Parser, Subcommand};
use indicatif::{ProgressBar, ProgressStyle};
use nac_experiments::{Experiment, RunOptions, Shard, load_robot, merge, paper, run, summary};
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
    /// Join the shards written by `sweep --shard K/N` into the main output.
    Merge(SelectArgs),
    /// Sweep every experiment, plot, and write summary.md.
    Reproduce(ReproduceArgs),
    /// Print an experiment as TOML (a starting point for your own).
    Show {
        /// Built-in name (fig1, fig2, fig3, gains, friction, friction-noise, friction-delay, friction-gains).
        name: String,
    },
}

#[derive(Args, Debug)]
struct SelectArgs {
    /// A built-in experiment (fig1, fig2, fig3, gains, friction, friction-noise,
    /// friction-delay, friction-gains), all, or a path to an experiment TOML file.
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
}

#[derive(Args, Debug)]
struct SweepArgs {
    #[command(flatten)]
    select: SelectArgs,
    /// Worker threads (default: one per core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Trials stepped together on the batched plant, one per SIMD lane
    /// (1 = scalar plant; 2, 4, 8 or 16). Results are identical for every width.
    #[arg(long, default_value_t = nac_experiments::DEFAULT_BATCH)]
    batch: usize,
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
    /// (1 = scalar plant; 2, 4, 8 or 16). Results are identical for every width.
    #[arg(long, default_value_t = nac_experiments::DEFAULT_BATCH)]
    batch: usize,
}

impl SelectArgs {
    fn out(&self) -> PathBuf {
        self.out.clone().unwrap_or_else(|| default_out(self.quick))
    }

    fn experiments(&self) -> Result<Vec<Experiment>, String> {
        let mut list = if self.experiment == "all" {
            paper::BUILT_IN.iter().map(|n| paper::built_in(n).expect("built-in")).collect()
        } else if paper::BUILT_IN.contains(&self.experiment.as_str()) {
            vec![paper::built_in(&self.experiment).expect("built-in")]
        } else if self.experiment.ends_with(".toml") {
            vec![Experiment::from_toml_file(Path::new(&self.experiment)).map_err(|e| e.to_string())?]
        } else {
            return Err(paper::built_in(&self.experiment).unwrap_err().to_string() + ", or a path to a .toml file");
        };
        for e in &mut list {
            if self.quick {
                *e = paper::quick(e.clone());
            }
            if let Some(d) = self.draws {
                if d == 0 {
                    return Err("--draws must be at least 1".into());
                }
                e.draws = d;
            }
        }
        Ok(list)
    }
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
            let out = a.select.out();
            for exp in a.select.experiments()? {
                sweep_one(
                    &exp,
                    &out,
                    &RunOptions { threads: a.threads, shard: a.shard, batch: Some(a.batch), max_new_trials: None },
                )?;
            }
            Ok(())
        }
        Command::Merge(a) => {
            let out = a.out();
            for exp in a.experiments()? {
                let n = merge(&exp, &out).map_err(|e| e.to_string())?;
                println!("merged {n} trials of {} into {}", exp.name, out.join(&exp.name).display());
            }
            Ok(())
        }
        Command::Reproduce(a) => reproduce(&a),
        Command::Show { name } => {
            print!("{}", paper::built_in(&name).map_err(|e| e.to_string())?.to_toml());
            Ok(())
        }
    }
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

fn reproduce(a: &ReproduceArgs) -> Result<(), String> {
    let select = SelectArgs { experiment: "all".into(), quick: a.quick, draws: None, out: a.out.clone() };
    let out = select.out();
    let start = Instant::now();
    let mut timings = Vec::new();
    for exp in select.experiments()? {
        let t = sweep_one(
            &exp,
            &out,
            &RunOptions { threads: a.threads, shard: None, batch: Some(a.batch), max_new_trials: None },
        )?;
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
    md += &format!(
        "\nSweeps {sweeps:.1} s, total {:.1} s on {threads} worker threads, batch width {}{} (sweeps resume: a rerun only runs missing trials, so this is the time of this invocation).\n",
        start.elapsed().as_secs_f64(),
        a.batch,
        if a.quick { ", --quick" } else { "" }
    );
    println!("sweep times (batch width {}, {threads} worker threads):", a.batch);
    for (name, t) in &timings {
        println!("  {name:>8}: {t:7.1} s");
    }
    println!("  {:>8}: {sweeps:7.1} s", "sweeps");
    let path = out.join("summary.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    println!("wrote {} ({:.1} s in all)", path.display(), start.elapsed().as_secs_f64());
    Ok(())
}
