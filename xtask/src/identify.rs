//! `cargo xtask identify` and `cargo xtask record`: geometric identification
//! of a robot's inertial parameters from a samples file, and a simulated
//! exciting run to try it on.

use crate::samples_csv::{read_samples, write_samples};
use clap::Parser;
use nac_control::{Adaptation, AdaptationLaw, AdaptiveController, ControlLaw, Desired, Integrator, Plant};
use nac_identify::{BoundingEllipsoid, Dataset, IdentifyOptions, Samples, TorqueForm, identify, least_squares};
use nac_multibody::{Model, SignFunction};
use nac_spd::Vec10;
use std::fmt::Write;
use std::path::PathBuf;

/// The sign function assumed for the robot file's Coulomb friction.
const SIGN: SignFunction = SignFunction::Tanh { velocity_scale: 0.05 };

/// The filter bandwidth of the filtered form (rad/s), used without `qdd`.
pub const FILTER_BANDWIDTH: f64 = 20.0;

#[derive(Parser, Debug)]
#[command(name = "cargo xtask identify", about = "Identify inertial parameters from a samples file")]
struct IdentifyArgs {
    /// The robot (structure; its inertials are the default prior).
    #[arg(long)]
    robot: PathBuf,
    /// The samples: CSV with header t, q0.., qd0.., [qdd0..,] tau0..
    #[arg(long)]
    data: PathBuf,
    /// Output folder for params.csv, identified.urdf and report.md.
    #[arg(long)]
    out: PathBuf,
    /// A URDF whose inertials are the prior (default: the robot's own).
    #[arg(long)]
    prior: Option<PathBuf>,
    /// Weight of the log-det divergence to the prior.
    #[arg(long, default_value_t = 1e-6)]
    gamma: f64,
    /// Keep each link inside the prior's equivalent ellipsoid scaled by 2
    /// (log-barrier on tr(Q P) >= 0).
    #[arg(long)]
    ellipsoids: bool,
}

#[derive(Parser, Debug)]
#[command(name = "cargo xtask record", about = "Simulate an exciting run and write its samples file")]
struct RecordArgs {
    /// The robot (the simulated plant is its URDF model).
    #[arg(long)]
    robot: PathBuf,
    /// The samples file to write.
    #[arg(long)]
    out: PathBuf,
    /// Standard deviation of Gaussian noise added to the recorded torques (N m).
    #[arg(long, default_value_t = 0.0)]
    noise: f64,
    /// Duration (s).
    #[arg(long, default_value_t = 20.0)]
    seconds: f64,
    /// Sample (and control) rate (Hz).
    #[arg(long, default_value_t = 200.0)]
    rate: f64,
    /// Seed of the noise.
    #[arg(long, default_value_t = 1)]
    seed: u64,
    /// Leave out the qdd columns (identification then uses the filtered form).
    #[arg(long)]
    no_qdd: bool,
}

fn load(path: &PathBuf) -> Result<Model, String> {
    Model::from_urdf_file(path).map_err(|e| e.to_string())
}

/// `cargo xtask identify ...`.
///
/// # Errors
/// A message naming the file, line, column or link at fault.
pub fn run_identify(args: &[String]) -> Result<(), String> {
    let a = IdentifyArgs::try_parse_from(std::iter::once("identify".to_string()).chain(args.iter().cloned()))
        .map_err(|e| e.to_string())?;
    let robot = load(&a.robot)?;
    let prior_model = match &a.prior {
        Some(p) => {
            let m = load(p)?;
            if m.nv() != robot.nv() {
                return Err(format!("the prior {} has {} joints, the robot {}", p.display(), m.nv(), robot.nv()));
            }
            m
        }
        None => robot.clone(),
    };
    let n = robot.nv();
    let links: Vec<usize> = (0..n).collect();
    let samples = read_samples(&a.data, n, 10 * n).map_err(|e| e.to_string())?;
    let form = if samples.qdd.is_some() {
        TorqueForm::Acceleration
    } else {
        TorqueForm::Filtered { bandwidth: FILTER_BANDWIDTH }
    };
    let data = Dataset::new(&robot, &samples, &links, form, None, SIGN).map_err(|e| e.to_string())?;
    let prior: Vec<Vec10> = links.iter().map(|&i| *prior_model.link_params(i)).collect();
    let ellipsoids = if a.ellipsoids {
        let mut e = Vec::with_capacity(n);
        for (k, p) in prior.iter().enumerate() {
            e.push(BoundingEllipsoid::equivalent(p, 2.0).ok_or_else(|| {
                format!(
                    "link `{}`: the prior has no equivalent ellipsoid (degenerate mass distribution)",
                    robot.body_name(k)
                )
            })?);
        }
        // A small barrier weight: the barrier biases the fit by O(mu).
        Some((e, 1e-3 * a.gamma))
    } else {
        None
    };
    let options = IdentifyOptions { gamma: a.gamma, ellipsoids: ellipsoids.clone(), ..IdentifyOptions::default() };
    let started = std::time::Instant::now();
    let id = identify(&robot, &data, &prior, &options).map_err(|e| e.to_string())?;
    let elapsed = started.elapsed().as_secs_f64();
    let ls = least_squares(&data);
    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    let write = |name: &str, text: String| {
        let path = a.out.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))
    };
    write("params.csv", params_csv(&robot, &id.params))?;
    let mut identified = robot.clone();
    for (k, &i) in links.iter().enumerate() {
        identified.set_link_params(i, &id.params[k]);
    }
    write("identified.urdf", identified.to_urdf_string().map_err(|e| e.to_string())?)?;
    let x: Vec<f64> = id.params.iter().flat_map(|p| p.iter().copied()).collect();
    let xls: Vec<f64> = ls.params.iter().flat_map(|p| p.iter().copied()).collect();
    let xprior: Vec<f64> = prior.iter().flat_map(|p| p.iter().copied()).collect();
    let mut r = String::new();
    let _ = writeln!(r, "# Identification of `{}`\n", robot.name());
    let _ = writeln!(
        r,
        "Data: `{}`, {} samples, {} torque equations, {} unknowns; form: {}.",
        a.data.display(),
        samples.len(),
        data.rows(),
        data.cols(),
        match form {
            TorqueForm::Acceleration => "inverse-dynamics regressor (qdd given)".to_string(),
            TorqueForm::Filtered { bandwidth } =>
                format!("filtered momentum form, bandwidth {bandwidth} rad/s (no qdd)"),
        }
    );
    let _ = writeln!(
        r,
        "Prior: `{}`; gamma = {:e}{}.\n",
        a.prior.as_ref().unwrap_or(&a.robot).display(),
        a.gamma,
        if a.ellipsoids {
            "; bounding ellipsoids: the prior's equivalent ellipsoids scaled by 2, barrier weight gamma / 1000"
        } else {
            ""
        }
    );
    // A NaN decrement means the last Newton system could not be factored
    // (an iterate next to the cone's boundary): say so instead of printing NaN.
    let decrement = if id.newton.newton_decrement.is_nan() {
        "not available (the Newton system at the last iterate could not be factored; the iterate is returned unconverged)".to_string()
    } else {
        format!("{:.3e}", id.newton.newton_decrement)
    };
    let _ = writeln!(
        r,
        "Newton: {} iterations, converged: {}, |grad J| = {:.3e}, lambda^2/2 = {}, J = {:.6e} (data {:.6e}, divergence {:.6e}); {:.3} s.\n",
        id.newton.iterations,
        id.newton.converged,
        id.newton.gradient_norm,
        decrement,
        id.objective.total,
        id.objective.data,
        id.objective.divergence,
        elapsed
    );
    let _ = writeln!(r, "## Fit on the data\n\n| estimate | RMS torque residual (N m) | relative |\n|---|---|---|");
    for (name, v) in [("prior", &xprior), ("geometric", &x), ("least squares (min-norm)", &xls)] {
        let (rms, rel) = data.fit(v);
        let _ = writeln!(r, "| {name} | {rms:.4e} | {rel:.4e} |");
    }
    let _ = writeln!(r, "\nLeast squares: numerical rank {} of {}.\n", ls.rank, data.cols());
    let _ = writeln!(
        r,
        "## Consistency per link\n\nSmallest eigenvalue of the pseudo-inertia relative to the largest (negative: not physically consistent){}.\n",
        if a.ellipsoids { "; ellipsoid margin tr(Q P) (negative: mass outside)" } else { "" }
    );
    let _ = writeln!(
        r,
        "| link | geometric | least squares |{}\n|---|---|---|{}",
        if a.ellipsoids { " ellipsoid margin |" } else { "" },
        if a.ellipsoids { "---|" } else { "" }
    );
    for (k, &i) in links.iter().enumerate() {
        let mut row = format!("| {} | {:.4e} | {:.4e} |", robot.body_name(i), id.margins[k], ls.margins[k]);
        if let Some((e, _)) = &ellipsoids {
            let _ = write!(row, " {:.4e} |", e[k].margin(&id.params[k]));
        }
        let _ = writeln!(r, "{row}");
    }
    let inconsistent = ls.margins.iter().filter(|&&m| m.is_nan() || m <= 0.0).count();
    let _ = writeln!(
        r,
        "\nLeast squares leaves {inconsistent} of {n} links inconsistent; the geometric estimate none (by construction)."
    );
    write("report.md", r)?;
    println!(
        "identified {} links in {} Newton iterations{} ({:.3} s): relative fit {:.3e}; wrote {}",
        n,
        id.newton.iterations,
        if id.newton.converged { "" } else { ", NOT converged (see report.md)" },
        elapsed,
        id.fit_relative,
        a.out.display()
    );
    Ok(())
}

/// `params.csv`: a row per body, `body, m, hx, hy, hz, Ixx, Iyy, Izz, Ixy, Iyz, Izx`
/// (the project's phi order, in the body frame).
pub fn params_csv(model: &Model, params: &[Vec10]) -> String {
    let mut s = String::from("body,m,hx,hy,hz,Ixx,Iyy,Izz,Ixy,Iyz,Izx\n");
    for (i, p) in params.iter().enumerate() {
        let values: Vec<String> = p.iter().map(|x| format!("{x:?}")).collect();
        let _ = writeln!(s, "{},{}", model.body_name(i), values.join(","));
    }
    s
}

/// A sum of three sines per joint, amplitude `0.5 rad` in all, frequencies
/// spread over joints (an exciting trajectory for identification).
pub fn exciting_reference(t: f64, n: usize, out: &mut Desired) {
    for j in 0..n {
        let (mut q, mut qd, mut qdd) = (0.0, 0.0, 0.0);
        for (k, mult) in [1.0, 2.3, 3.7].iter().enumerate() {
            let w = 0.8 * mult * (1.0 + 0.13 * j as f64);
            let a = 0.5 / (1.0 + k as f64) / 1.83;
            let p = 0.7 * j as f64 + 1.3 * k as f64;
            q += a * ((w * t + p).sin() - p.sin());
            qd += a * w * (w * t + p).cos();
            qdd -= a * w * w * (w * t + p).sin();
        }
        out.q[j] = q;
        out.qd[j] = qd;
        out.qdd[j] = qdd;
    }
}

/// Simulates the robot tracking [`exciting_reference`] with the Slotine-Li
/// controller on its true model (no adaptation), the plant integrated by RK4
/// at ten times the sample rate, and returns the samples (torque = the
/// command held over the following interval, plus noise).
///
/// # Errors
/// A message if the simulation fails.
pub fn record_samples(
    robot: &Model,
    seconds: f64,
    rate: f64,
    noise: f64,
    seed: u64,
    with_qdd: bool,
) -> Result<Samples, String> {
    use rand::SeedableRng;
    use rand_distr::Distribution;
    if !(rate > 0.0 && seconds > 0.0 && noise >= 0.0) {
        return Err(format!("rate {rate}, seconds {seconds} and noise {noise} must be positive (noise may be 0)"));
    }
    let n = robot.nv();
    let dt = 1.0 / rate;
    let adaptation = Adaptation::new(AdaptationLaw::NoAdaptation, 0.0, robot, &[]).map_err(|e| e.to_string())?;
    let mut c =
        AdaptiveController::new(ControlLaw::paper(), adaptation, robot.clone(), dt).map_err(|e| e.to_string())?;
    let mut plant = Plant::new(robot.clone(), Integrator::Rk4);
    let mut d = Desired::zeros(n);
    exciting_reference(0.0, n, &mut d);
    plant.reset(&d.q, &d.qd).map_err(|e| e.to_string())?;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let normal = rand_distr::Normal::new(0.0, 1.0).map_err(|e| e.to_string())?;
    let steps = (seconds * rate).round() as usize;
    let mut s = Samples { n, qdd: with_qdd.then(Vec::new), ..Samples::default() };
    let zero = vec![0.0; n];
    for k in 0..steps {
        let t = k as f64 * dt;
        exciting_reference(t, n, &mut d);
        let (q, qd) = (plant.q().to_vec(), plant.qd().to_vec());
        let u = c.tick(&q, &qd, &zero, &d).map_err(|e| e.to_string())?.to_vec();
        let qdd = plant.acceleration(&u).map_err(|e| e.to_string())?.to_vec();
        s.t.push(t);
        s.q.extend(&q);
        s.qd.extend(&qd);
        if let Some(a) = &mut s.qdd {
            a.extend(&qdd);
        }
        s.tau.extend(u.iter().map(|x| x + noise * normal.sample(&mut rng)));
        for _ in 0..10 {
            plant.step(&u, dt / 10.0).map_err(|e| e.to_string())?;
        }
    }
    Ok(s)
}

/// `cargo xtask record ...`.
///
/// # Errors
/// A message naming the file or setting at fault.
pub fn run_record(args: &[String]) -> Result<(), String> {
    let a = RecordArgs::try_parse_from(std::iter::once("record".to_string()).chain(args.iter().cloned()))
        .map_err(|e| e.to_string())?;
    let robot = load(&a.robot)?;
    let s = record_samples(&robot, a.seconds, a.rate, a.noise, a.seed, !a.no_qdd)?;
    write_samples(&a.out, &s).map_err(|e| e.to_string())?;
    println!("wrote {} samples of {} joints to {}", s.len(), robot.nv(), a.out.display());
    Ok(())
}
