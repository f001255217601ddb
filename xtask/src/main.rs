//! `cargo xtask`: project automation for nac.

use std::process::ExitCode;

const HELP: &str = "\
cargo xtask <command>

Commands:
  help        print this help
  sweep       run experiments: [--experiment NAME|all|FILE.toml] [--draws N]
              [--quick] [--threads N] [--batch K] [--shard K/N] [--out DIR]
              [--robot URDF] [--payload-frame NAME]  (resumable)
  merge       join the shards of `sweep --shard K/N` runs, with the configuration
              they recorded: [--experiment NAME|all] [--robot URDF] [--out DIR]
  plot        render the figures from the sweeps' CSV files: [--out DIR]
  reproduce   sweep all experiments, plot, and write summary.md: [--quick] [--draws N]
              [--threads N] [--batch K] [--out DIR] [--robot URDF] [--payload-frame NAME]
  summary     write summary.md from the CSV files only: [--out DIR]
  show NAME   print a built-in experiment as TOML
  inspect URDF  what the loader makes of a robot file: joints, masses, consistency
              margins, centre-of-mass offsets, warnings
  identify    identify inertial parameters from data: --robot URDF --data FILE.csv --out DIR
              [--prior URDF] [--gamma G] [--ellipsoids]  (writes params.csv, identified.urdf, report.md)
  record      simulate an exciting run and write its samples: --robot URDF --out FILE.csv
              [--noise STD] [--seconds S] [--rate HZ] [--seed N] [--no-qdd]

Built-in experiments: fig1, fig2, fig3, gains (the paper's study and our gain study),
friction, friction-noise, friction-delay, friction-gains (joint friction and armature),
bad-prior (Fig. 3's payloads from wrong guesses of the load). With --robot, the
friction experiments and bad-prior are skipped: they need the WAM's joint values
and tool plate.

Outputs go to target/nac/ (target/nac-quick/ with --quick); with --robot R other
than the WAM, to target/nac/<R's file name>/ with the same layout. `cargo xtask` runs
in the dev profile, which the workspace optimises like release (Cargo.toml), so it
shares its build with `cargo test --workspace`.
";

fn report(result: Result<(), String>) -> ExitCode {
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) if message.is_empty() => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("error: {message}");
            ExitCode::FAILURE
        }
    }
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("help" | "--help" | "-h") => {
            print!("{HELP}");
            ExitCode::SUCCESS
        }
        Some("plot") => report(xtask::plot::run_plot(&args[1..])),
        Some("identify") => report(xtask::identify::run_identify(&args[1..])),
        Some("record") => report(xtask::identify::run_record(&args[1..])),
        Some("inspect") => report(xtask::inspect::run_inspect(&args[1..])),
        Some("sweep" | "merge" | "reproduce" | "show" | "summary") => report(xtask::study::run_study(&args)),
        Some(other) => {
            eprintln!("error: unknown command `{other}`\n\n{HELP}");
            ExitCode::from(2)
        }
    }
}
