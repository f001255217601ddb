//! `cargo xtask`: project automation for nac.

use std::process::ExitCode;

const HELP: &str = "\
cargo xtask <command>

Commands:
  help        print this help
  sweep       run experiments: [--experiment NAME|all|FILE.toml] [--draws N]
              [--quick] [--threads N] [--batch K] [--shard K/N] [--out DIR]  (resumable)
  merge       join the shards of `sweep --shard K/N` runs: [--experiment ...] [--out DIR]
  plot        render the figures from the sweeps' CSV files: [--out DIR]
  reproduce   sweep all experiments, plot, and write summary.md: [--quick] [--threads N] [--batch K] [--out DIR]
  show NAME   print a built-in experiment as TOML

Built-in experiments: fig1, fig2, fig3, gains (the paper's study and our gain study),
friction, friction-noise, friction-delay, friction-gains (joint friction and armature).

Outputs go to target/nac/ (target/nac-quick/ with --quick). `cargo xtask` runs in
the dev profile, which the workspace optimises like release (Cargo.toml), so it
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
        Some("sweep" | "merge" | "reproduce" | "show") => report(xtask::study::run_study(&args)),
        Some(other) => {
            eprintln!("error: unknown command `{other}`\n\n{HELP}");
            ExitCode::from(2)
        }
    }
}
