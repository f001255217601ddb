//! Which link makes the Euclidean law's estimate inconsistent? Figure 1's
//! trials (the same seeds, estimates, gains and plant as `cargo xtask
//! sweep --experiment fig1 [--robot URDF]`), Euclidean law only, with every
//! control tick recorded; per adapted link, the fraction of ticks at which
//! its own estimate `f(phi_hat_i)` is not positive-definite (its smallest
//! relative eigenvalue, `Record::consistency`, is `<= 0`), next to the
//! fraction for the whole arm that the sweep reports (`frac_inconsistent`:
//! some link inconsistent).
//!
//! A diagnostic for `docs/results.md` (why claim C2 holds on the WAM and not
//! on the Panda or the UR5), not part of the study:
//!
//! `cargo run --release -p nac-experiments --example inconsistency_by_link -- [URDF] [DRAWS]`
//!
//! (default: the bundled WAM, 5 draws, at sigma 0.1 and 0.4).

use nac_control::{Adaptation, AdaptationLaw, AdaptiveController, Plant, simulate};
use nac_experiments::robots::{self, ForRobot};
use nac_experiments::{ExperimentError, TrialSpace, models, paper};
use nac_multibody::Model;
use std::path::Path;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let urdf = args.first().cloned().unwrap_or_else(|| root.join(paper::WAM_URDF).display().to_string());
    let draws: usize = match args.get(1) {
        Some(s) => s.parse().map_err(|e| format!("DRAWS `{s}`: {e}"))?,
        None => 5,
    };
    let robot = Model::from_urdf_file(&urdf).map_err(|e| e.to_string())?;
    let wam = Path::new(&urdf).file_name() == Path::new(paper::WAM_URDF).file_name();
    let exp = if wam {
        paper::fig1()
    } else {
        match robots::for_robot(&paper::fig1(), &robot, &urdf, None).map_err(|e| e.to_string())? {
            ForRobot::Run(e) => *e,
            ForRobot::Skip { reason } => return Err(reason),
        }
    };
    let sigmas = [0.1, 0.4];
    let links = exp.adapted_links(robot.nv()).map_err(|e| e.to_string())?;
    let space = TrialSpace::new(&exp).map_err(|e| e.to_string())?;
    // Per sigma: ticks, ticks with some link inconsistent (from the record,
    // and the sweep's own metric), and per link.
    let mut ticks = [0usize; 2];
    let mut any = [0usize; 2];
    let mut metric = [0.0f64; 2];
    let mut per_link = [vec![0usize; links.len()], vec![0usize; links.len()]];
    let mut trials = [0usize; 2];
    for index in 0..space.len() {
        let Some(trial) = space.trial(index) else { continue };
        let Some(s) = sigmas.iter().position(|&x| (x - trial.sigma).abs() < 1e-12) else { continue };
        if trial.law != AdaptationLaw::Euclidean || trial.draw >= draws {
            continue;
        }
        let (truth, estimate, _) = models(&exp, &robot, &trial).map_err(|e: ExperimentError| e.to_string())?;
        let mut config = exp.sim_config().map_err(|e| e.to_string())?;
        config.record_every = Some(1);
        let adaptation = Adaptation::new(trial.law, trial.inv_gamma, &estimate, &links).map_err(|e| e.to_string())?;
        let mut controller =
            AdaptiveController::new(exp.control_law(robot.nv()), adaptation, estimate, 1.0 / config.control_rate)
                .map_err(|e| e.to_string())?;
        let mut plant = Plant::new(truth, config.integrator);
        let out = simulate(&mut plant, &mut controller, &exp.reference(), &config).map_err(|e| e.to_string())?;
        let record = out.record.ok_or("no record")?;
        let m = record.n_adapted;
        for sample in record.consistency.chunks(m) {
            ticks[s] += 1;
            if sample.iter().any(|&c| c <= 0.0) {
                any[s] += 1;
            }
            for (k, &c) in sample.iter().enumerate() {
                if c <= 0.0 {
                    per_link[s][k] += 1;
                }
            }
        }
        metric[s] += out.metrics.frac_inconsistent;
        trials[s] += 1;
    }
    println!("{} ({} Euclidean trials per sigma, 1/gamma as in fig1)", robot.name(), trials[0]);
    println!();
    print!("| sigma | whole arm (record) | whole arm (sweep metric) |");
    for &k in &links {
        print!(" {} |", robot.body_name(k));
    }
    println!();
    println!("|---|---:|---:|{}", "---:|".repeat(links.len()));
    for s in 0..2 {
        if ticks[s] == 0 {
            continue;
        }
        let pct = |c: usize| 100.0 * c as f64 / ticks[s] as f64;
        print!("| {} | {:.1} % | {:.1} % |", sigmas[s], pct(any[s]), 100.0 * metric[s] / trials[s] as f64);
        for &c in &per_link[s] {
            print!(" {:.1} % |", pct(c));
        }
        println!();
    }
    Ok(())
}
