//! Regression guard for the paper's Figures 1-3: shortened versions of the
//! three experiments (same seeds, laws, gains, controller and plant; fewer
//! draws and rounds) must reproduce the files in `tests/golden/`, written by
//! the code as it was before joint friction, armature and the realistic
//! plant were added (commit 68b1a40). Every new feature is off by default,
//! so nothing here may change beyond rounding; anything more is a
//! regression of Figures 1-3.
//!
//! What "beyond rounding" means: `experiment.toml`, and in the CSV files
//! every column that is not a measured quantity (trial, case, law, sigma,
//! seeds, the fraction of inconsistent ticks, divergence flags, redraws,
//! tick counts, times), must be byte-identical; the measured quantities
//! (RMS errors, the final divergence and parameter error, the largest
//! torque) must agree to 1e-9 relative. The plant's forward dynamics was
//! made faster after these files were written (issue 10: fused
//! multiply-adds, vector sines, the joint's column read off the articulated
//! inertia), which changed these quantities by at most 4.3e-14 relative for
//! the RMS errors and 8e-12 for the instantaneous errors and divergences:
//! every printed table and figure is unchanged. (`tests/golden/` was left
//! as 68b1a40 wrote it.)
//!
//! To re-bless after an intended change of the figures (say why in the
//! commit): `NAC_BLESS_GOLDEN=1 cargo test -p nac-experiments --test figures_regression`.

use nac_experiments::*;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn golden() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/golden")
}

/// The three figures, shortened: Fig. 1 at two noise levels, one draw, one
/// round; Fig. 2 one draw, two rounds; Fig. 3 all three payloads, one round.
fn shortened() -> Vec<Experiment> {
    let mut f1 = paper::fig1();
    f1.draws = 1;
    f1.cases = Cases::Noise { sigmas: vec![0.1, 0.4] };
    f1.trajectory.amplitudes.truncate(1);
    let mut f2 = paper::fig2();
    f2.draws = 1;
    f2.trajectory.amplitudes.truncate(2);
    let mut f3 = paper::fig3();
    f3.trajectory.amplitudes.truncate(1);
    vec![f1, f2, f3]
}

const FILES: [&str; 4] = ["trials.csv", "rounds.csv", "timeseries.csv", "experiment.toml"];

#[test]
fn figures_1_to_3_match_the_golden_files() {
    let out = std::env::temp_dir().join(format!("nac-golden-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let bless = std::env::var_os("NAC_BLESS_GOLDEN").is_some();
    for exp in shortened() {
        let robot = load_robot(&exp, &root()).unwrap();
        run(&exp, &robot, &out, &RunOptions { threads: 2, ..RunOptions::default() }, &mut |_, _| {}).unwrap();
        for file in FILES {
            let made = out.join(&exp.name).join(file);
            let want = golden().join(&exp.name).join(file);
            if !made.exists() {
                assert!(!want.exists(), "{}: the run no longer writes {file}", exp.name);
                continue;
            }
            let made = std::fs::read_to_string(&made).unwrap();
            if bless {
                std::fs::create_dir_all(want.parent().unwrap()).unwrap();
                std::fs::write(&want, &made).unwrap();
                continue;
            }
            let want_text = std::fs::read_to_string(&want)
                .unwrap_or_else(|e| panic!("{}: {e} (bless with NAC_BLESS_GOLDEN=1)", want.display()));
            if file.ends_with(".csv") {
                compare_csv(&format!("{}/{file}", exp.name), &made, &want_text);
            } else {
                assert_eq!(made, want_text, "{}/{file} differs from the golden file", exp.name);
            }
        }
    }
    std::fs::remove_dir_all(&out).ok();
}

/// The measured quantities, compared to 1e-9 relative; every other column
/// must be byte-identical.
const MEASURED: [&str; 6] =
    ["rms_deg", "rms_last_round_deg", "final_divergence", "final_param_error", "max_torque", "rms_inst_deg"];

/// Compares a CSV file with its golden version, cell by cell (see the
/// module's documentation), and names the first cell at fault.
fn compare_csv(what: &str, made: &str, want: &str) {
    let (made_lines, want_lines): (Vec<&str>, Vec<&str>) = (made.lines().collect(), want.lines().collect());
    assert_eq!(made_lines.len(), want_lines.len(), "{what}: number of lines");
    assert_eq!(made_lines[0], want_lines[0], "{what}: header");
    let header: Vec<&str> = want_lines[0].split(',').collect();
    for (row, (m, w)) in made_lines.iter().zip(&want_lines).enumerate().skip(1) {
        let (mc, wc): (Vec<&str>, Vec<&str>) = (m.split(',').collect(), w.split(',').collect());
        assert_eq!(mc.len(), wc.len(), "{what} line {}: number of cells", row + 1);
        for ((col, a), b) in header.iter().zip(&mc).zip(&wc) {
            if a == b {
                continue;
            }
            let close = MEASURED.contains(col)
                && match (a.parse::<f64>(), b.parse::<f64>()) {
                    (Ok(x), Ok(y)) => (x - y).abs() <= 1e-9 * x.abs().max(y.abs()),
                    _ => false,
                };
            assert!(close, "{what} line {}, column `{col}`: made {a}, golden {b}\nmade: {m}\nwant: {w}", row + 1);
        }
    }
}

#[test]
fn figures_1_to_3_are_byte_identical_with_every_realistic_plant_feature_set_to_off() {
    // Issue 8's features written out at their "off" values (zero armature
    // and friction for every joint, no torque limits, no delay, links-only
    // adaptation) must run the paper's plant exactly: every CSV is
    // byte-identical to the default run's, not merely close. Only
    // `experiment.toml` differs, as it records the settings.
    let base = std::env::temp_dir().join(format!("nac-off-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&base);
    for exp in shortened() {
        let mut off = exp.clone();
        off.plant = PlantSpec {
            joints: Some(JointValues {
                armature: PerJoint::All(0.0),
                viscous: PerJoint::Each(vec![0.0; 7]),
                coulomb: PerJoint::All(0.0),
            }),
            torque_limits: TorqueLimits::Named("none".into()),
            delay_ticks: 0,
            ..PlantSpec::default()
        };
        off.joint_adaptation = None;
        assert!(!off.plant.is_ideal(), "the settings must be written out, not defaulted");
        let robot = load_robot(&exp, &root()).unwrap();
        let opts = RunOptions { threads: 2, ..RunOptions::default() };
        for (e, dir) in [(&exp, "default"), (&off, "off")] {
            run(e, &robot, &base.join(dir), &opts, &mut |_, _| {}).unwrap();
        }
        let read = |dir: &str, file: &str| std::fs::read_to_string(base.join(dir).join(&exp.name).join(file)).ok();
        for file in ["rounds.csv", "timeseries.csv"] {
            let (default, off) = (read("default", file), read("off", file));
            let expected = file != "timeseries.csv" || exp.timeseries_every.is_some();
            assert_eq!(default.is_some(), expected, "{}: {file} written or not", exp.name);
            assert!(default == off, "{}/{file} changed with the features written out as off", exp.name);
        }
        // `trials.csv` of an experiment with plant settings has the extra
        // columns after the paper's (which must be unchanged), here at their
        // "off" values.
        let (default, off) = (read("default", "trials.csv").unwrap(), read("off", "trials.csv").unwrap());
        assert_eq!(default.lines().count(), off.lines().count(), "{}/trials.csv: rows", exp.name);
        for (row, (d, o)) in default.lines().zip(off.lines()).enumerate() {
            let extra = o.strip_prefix(d).and_then(|rest| rest.strip_prefix(','));
            let want = if row == 0 { TRIALS_EXTRA_COLUMNS } else { "none,0,,0,0,0" };
            assert_eq!(extra, Some(want), "{}/trials.csv line {}:\n{d}\n{o}", exp.name, row + 1);
        }
    }
    std::fs::remove_dir_all(&base).ok();
}
