//! `cargo xtask`: project automation for nac.

use std::process::ExitCode;

const HELP: &str = "\
cargo xtask <command>

Commands:
  help        print this help
  plot        render the figures from the sweeps' CSV files (`cargo xtask plot --help`)
";

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match args.first().map(String::as_str) {
        None | Some("help" | "--help" | "-h") => {
            print!("{HELP}");
            ExitCode::SUCCESS
        }
        Some("plot") => match xtask::plot::run_plot(&args[1..]) {
            Ok(()) => ExitCode::SUCCESS,
            Err(message) => {
                eprintln!("error: {message}");
                ExitCode::FAILURE
            }
        },
        Some(other) => {
            eprintln!("error: unknown command `{other}`\n\n{HELP}");
            ExitCode::from(2)
        }
    }
}
