//! The friction experiments as data: their extra CSV columns, the joint
//! modes, and clear errors for bad joint parameters, limits, delays and
//! noise levels.

use nac_experiments::*;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("nac-realism-test-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A short version of an experiment: one draw, one round of 1 s.
fn short(mut e: Experiment) -> Experiment {
    e.draws = 1;
    e.trajectory = TrajectorySpec { period: 1.0, amplitudes: vec![0.3], joints: None };
    e
}

fn run_to(exp: &Experiment, out: &Path) -> String {
    let robot = load_robot(exp, &root()).unwrap();
    run(exp, &robot, out, &RunOptions { threads: 2, ..RunOptions::default() }, &mut |_, _| {}).unwrap();
    std::fs::read_to_string(out.join(&exp.name).join("trials.csv")).unwrap()
}

#[test]
fn friction_trials_have_the_extra_columns_and_every_mode() {
    let mut exp = short(paper::friction());
    exp.cases = Cases::Noise { sigmas: vec![0.1] };
    exp.laws.truncate(4);
    let out = tmp("modes");
    let text = run_to(&exp, &out);
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), format!("{TRIALS_HEADER},{TRIALS_EXTRA_COLUMNS}"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // 2 modes x 4 laws; no-adaptation in the adapted pass holds the guess.
    assert_eq!(rows.len(), 8);
    let n = TRIALS_HEADER.split(',').count();
    let modes: Vec<(&str, &str)> = rows.iter().map(|r| (r[3], r[n])).collect();
    assert_eq!(
        modes,
        vec![
            ("no-adaptation", "none"),
            ("euclidean", "none"),
            ("const-pullback", "none"),
            ("natural", "none"),
            ("no-adaptation", "fixed"),
            ("euclidean", "adapted"),
            ("const-pullback", "adapted"),
            ("natural", "adapted")
        ]
    );
    for r in &rows {
        let adapted = r[n] == "adapted";
        // joint_inv_gamma equals the law's gain when adapted, 0 otherwise.
        assert_eq!(r[n + 1].parse::<f64>().unwrap(), if adapted { r[5].parse().unwrap() } else { 0.0 }, "{r:?}");
        // min_joint_param is empty unless adapted, and starts at the 0.01 guess.
        assert_eq!(r[n + 2].is_empty(), !adapted, "{r:?}");
        if adapted && r[3] == "natural" {
            assert!(r[n + 2].parse::<f64>().unwrap() > 0.0);
        }
        assert_eq!((r[n + 3], r[n + 4], r[n + 5]), ("0", "0", "0"), "no saturation, noise or delay: {r:?}");
    }
    // The paper's experiments keep their header.
    assert!(!paper::fig1().is_realistic() && exp.is_realistic());
}

#[test]
fn robustness_cases_share_draws_and_record_noise_and_delay() {
    let mut noise = short(paper::friction_noise());
    noise.laws = vec!["natural".into()];
    noise.cases = Cases::Sensing { sigma: 0.1, noise_deg: vec![0.0, 0.01] };
    let text = run_to(&noise, &tmp("noise"));
    let rows: Vec<Vec<String>> = text.lines().skip(1).map(|l| l.split(',').map(String::from).collect()).collect();
    let n = TRIALS_HEADER.split(',').count();
    assert_eq!(rows.len(), 2);
    assert_eq!(rows[0][7], rows[1][7], "both noise levels start from the same estimate (seed)");
    assert_eq!((rows[0][n + 4].as_str(), rows[1][n + 4].as_str()), ("0", "0.01"));
    assert_ne!(rows[0][8], rows[1][8], "encoder noise changes the tracking error");
    let mut delay = short(paper::friction_delay());
    delay.laws = vec!["euclidean".into()];
    delay.cases = Cases::Delay { sigma: 0.1, ticks: vec![0, 3] };
    let text = run_to(&delay, &tmp("delay"));
    let last: Vec<&str> = text.lines().map(|l| l.rsplit(',').next().unwrap()).collect();
    assert_eq!(last, vec!["delay_ticks", "0", "3"]);
}

#[test]
fn joint_gain_cases_scale_the_joint_gain_only() {
    let mut exp = short(paper::friction_gains());
    exp.laws = vec!["euclidean".into()];
    exp.cases = Cases::JointGain { sigma: 0.1, multipliers: vec![1.0, 100.0] };
    let text = run_to(&exp, &tmp("jgain"));
    let n = TRIALS_HEADER.split(',').count();
    let rows: Vec<Vec<&str>> = text.lines().skip(1).map(|l| l.split(',').collect()).collect();
    let gains: Vec<(f64, f64)> = rows.iter().map(|r| (r[5].parse().unwrap(), r[n + 1].parse().unwrap())).collect();
    assert_eq!(gains, vec![(5e-5, 5e-5), (5e-5, 5e-3)]);
}

fn error_of(exp: &Experiment) -> String {
    let robot = load_robot(exp, &root()).unwrap();
    match run(exp, &robot, &tmp("bad"), &RunOptions::default(), &mut |_, _| {}) {
        Ok(_) => panic!("{} should have been refused", exp.name),
        Err(e) => e.to_string(),
    }
}

#[test]
fn bad_joint_parameters_limits_delays_and_noise_are_named() {
    // A negative armature: the error names the joint and the setting.
    let mut exp = short(paper::friction());
    let mut joints = exp.plant.joints.clone().unwrap();
    joints.armature = PerJoint::Each(vec![0.2, 0.1, -0.05, 0.0, 0.0, 0.0, 0.0]);
    exp.plant.joints = Some(joints);
    let e = error_of(&exp);
    assert!(e.contains("shoulder_yaw_joint") && e.contains("armature -0.05") && e.contains("plant.joints"), "{e}");
    // A negative Coulomb guess, and a wrong length.
    let mut exp = short(paper::friction());
    exp.joint_adaptation.as_mut().unwrap().guess.coulomb = PerJoint::All(-1.0);
    let e = error_of(&exp);
    assert!(e.contains("coulomb -1") && e.contains("joint_adaptation.guess"), "{e}");
    let mut exp = short(paper::friction());
    exp.joint_adaptation.as_mut().unwrap().guess.viscous = PerJoint::Each(vec![0.1; 6]);
    assert!(error_of(&exp).contains("6 entries, the robot has 7 joints"));
    // A non-positive torque limit names the joint.
    let mut exp = short(paper::friction());
    exp.plant.torque_limits = TorqueLimits::Values(PerJoint::Each(vec![10.0, 10.0, 10.0, 0.0, 10.0, 10.0, 10.0]));
    let e = error_of(&exp);
    assert!(e.contains("elbow") && e.contains("torque limit"), "{e}");
    // A negative delay and a non-finite noise level, from TOML.
    let dir = tmp("badtoml");
    let good = paper::friction_delay().to_toml();
    let p = dir.join("delay.toml");
    std::fs::write(&p, good.replace("ticks = [0, 1, 2, 4, 8]", "ticks = [0, -2]")).unwrap();
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("delay -2 ticks") && e.contains("non-negative"), "{e}");
    let p = dir.join("plantdelay.toml");
    std::fs::write(&p, good.replace("[plant]\n", "[plant]\ndelay_ticks = -1\n")).unwrap();
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("delay_ticks") && e.contains("-1"), "{e}");
    let noisy = paper::friction_noise().to_toml();
    let p = dir.join("noise.toml");
    std::fs::write(&p, noisy.replace("noise_deg = [0.0, 0.005, 0.02, 0.05, 0.1]", "noise_deg = [0.0, nan]")).unwrap();
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("encoder noise levels") && e.contains("NaN"), "{e}");
    let p = dir.join("noise2.toml");
    std::fs::write(&p, noisy.replace("noise_deg = 0.0\n", "noise_deg = inf\n")).unwrap();
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("plant.sensing") && e.contains("noise"), "{e}");
    // A TOML negative viscous friction names the joint when the robot is known.
    let p = dir.join("visc.toml");
    let text = paper::friction().to_toml().replacen("viscous = [0.9,", "viscous = [-0.9,", 1);
    std::fs::write(&p, text).unwrap();
    let exp = Experiment::from_toml_file(&p).unwrap();
    let e = error_of(&exp);
    assert!(e.contains("base_yaw_joint") && e.contains("viscous -0.9"), "{e}");
}
