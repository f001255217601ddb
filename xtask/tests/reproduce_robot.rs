//! `cargo xtask reproduce --quick --draws 1 --robot assets/robots/panda.urdf`
//! end to end, through the built binary as a user runs it: the experiments
//! that run on another robot write the WAM's layout under `OUT/panda/`
//! (CSV files, figures, summary.md with its cross-robot table), and the
//! WAM-only ones (the friction experiments, bad-prior) are skipped and said
//! so, not failed. About 10 s of sweeps on two threads.

use nac_experiments::{ROUNDS_HEADER, TIMESERIES_HEADER, TIMING_HEADER, TRIALS_HEADER, paper};
use std::path::Path;
use std::process::Command;

/// The built-in experiments that need the WAM: its joint friction and
/// armature (friction*), or its tool plate (bad-prior, not in BUILT_IN).
fn wam_only(name: &str) -> bool {
    name.starts_with("friction")
}

#[test]
fn reproduce_on_the_panda_writes_the_layout_and_reports_the_skipped() {
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nac-xtask-reproduce-robot");
    let _ = std::fs::remove_dir_all(&out);
    let run = Command::new(env!("CARGO_BIN_EXE_xtask"))
        .args(["reproduce", "--quick", "--draws", "1", "--threads", "2", "--robot", "assets/robots/panda.urdf"])
        .arg("--out")
        .arg(&out)
        .current_dir(xtask::study::workspace_root())
        .output()
        .unwrap();
    let stdout = String::from_utf8(run.stdout).unwrap();
    assert!(run.status.success(), "{stdout}\n{}", String::from_utf8_lossy(&run.stderr));

    let entries: Vec<String> =
        std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().to_string()).collect();
    assert_eq!(entries, ["panda"], "only the robot's folder, the WAM's place left alone");
    let dir = out.join("panda");

    // Every built-in experiment either ran into its folder or was skipped
    // with its reason; the WAM-only ones are the skipped ones.
    assert!(paper::BUILT_IN.iter().any(|n| wam_only(n)) && paper::BUILT_IN.iter().any(|n| !wam_only(n)));
    for name in paper::BUILT_IN {
        let skipped = stdout.contains(&format!("skipped: `{name}` uses the WAM's joint armature and friction"));
        if wam_only(name) {
            assert!(skipped, "{name} skipped and said so:\n{stdout}");
            assert!(!dir.join(name).exists(), "{name}");
            continue;
        }
        assert!(!skipped, "{name}");
        let exp = dir.join(name);
        let trials = std::fs::read_to_string(exp.join("trials.csv")).unwrap();
        let mut lines = trials.lines();
        assert_eq!(lines.next(), Some(TRIALS_HEADER), "{name}: the usual columns");
        let rows: Vec<&str> = lines.collect();
        assert!(!rows.is_empty() && rows.iter().all(|r| r.split(',').nth(1) == Some(name)), "{name}: {trials}");
        let rounds = std::fs::read_to_string(exp.join("rounds.csv")).unwrap();
        assert_eq!(rounds.lines().next(), Some(ROUNDS_HEADER), "{name}");
        let timing = std::fs::read_to_string(exp.join("timing.csv")).unwrap();
        assert_eq!(timing.lines().next(), Some(TIMING_HEADER), "{name}");
        let toml = std::fs::read_to_string(exp.join("experiment.toml")).unwrap();
        assert!(toml.contains("robot = \"assets/robots/panda.urdf\""), "{name}: {toml}");
        assert!(stdout.contains(&format!("{name}: {} trials (0 already done", rows.len())), "{name}: {stdout}");
    }
    let fig1 = std::fs::read_to_string(dir.join("fig1/trials.csv")).unwrap();
    assert_eq!(fig1.lines().count(), 1 + 8 * 4, "8 noise levels x 4 laws x 1 draw");
    let series = std::fs::read_to_string(dir.join("fig3/timeseries.csv")).unwrap();
    assert_eq!(series.lines().next(), Some(TIMESERIES_HEADER));
    assert!(stdout.contains("skipped: bad-prior (its loads are placed on the WAM's tool plate)"), "{stdout}");
    assert!(!dir.join("bad-prior").exists());

    // The figures: real PNG files (and their SVGs).
    for f in ["fig1/fig1_rms", "fig1/fig1_consistency", "fig2/fig2", "fig3/fig3", "gains/gains"] {
        let png = std::fs::read(dir.join(format!("{f}.png"))).unwrap_or_else(|e| panic!("{f}.png: {e}"));
        assert!(png.starts_with(b"\x89PNG\r\n\x1a\n") && png.len() > 10_000, "{f}.png: {} bytes", png.len());
        assert!(dir.join(format!("{f}.svg")).is_file(), "{f}.svg");
    }

    // summary.md: the experiments that ran, the claims, the cross-robot
    // table with the Panda's row, and this run's times; nothing of the
    // skipped experiments.
    let md = std::fs::read_to_string(dir.join("summary.md")).unwrap();
    for section in
        ["## fig1\n", "## fig2\n", "## fig3\n", "## gains\n", "## The paper's claims, checked", "## This run"]
    {
        assert!(md.contains(section), "{section}:\n{md}");
    }
    let across = md.split("## Across robots").nth(1).unwrap_or_else(|| panic!("no cross-robot section:\n{md}"));
    assert!(across.contains("| panda | 1 | **"), "{across}");
    assert!(!md.contains("## friction") && !md.contains("## bad-prior\n"), "{md}");
    // The timing table lists what ran, not the skipped experiments.
    let run = md.split("## This run").nth(1).unwrap();
    assert!(run.contains("| fig1 |"), "{run}");
    assert!(!run.contains("| bad-prior |") && !run.contains("| friction"), "{run}");
}
