//! Regression guard for the paper's Figures 1-3: shortened versions of the
//! three experiments (same seeds, laws, gains, controller and plant; fewer
//! draws and rounds) must produce byte-identical CSV files and
//! `experiment.toml` to those in `tests/golden/`, which were written by the
//! code as it was before joint friction, armature and the realistic plant
//! were added (commit 68b1a40). Every new feature is off by default, so
//! nothing here may change; a difference is a regression of Figures 1-3.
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
fn figures_1_to_3_are_byte_identical_to_the_golden_files() {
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
            if made != want_text {
                let line = made.lines().zip(want_text.lines()).position(|(a, b)| a != b);
                panic!(
                    "{}/{file} differs from the golden file (first differing line {:?}):\nmade: {:?}\nwant: {:?}",
                    exp.name,
                    line.map(|l| l + 1),
                    line.and_then(|l| made.lines().nth(l)),
                    line.and_then(|l| want_text.lines().nth(l)),
                );
            }
        }
    }
    std::fs::remove_dir_all(&out).ok();
}
