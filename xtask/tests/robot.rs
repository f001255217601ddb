//! `cargo xtask sweep --robot` end to end (through the library entry point
//! the binary calls): another robot's results land under OUT/<robot>/ with
//! the WAM's layout and columns, and plot and summary read them.

use std::path::Path;

#[test]
fn sweep_on_the_panda_writes_the_wam_layout_under_its_own_folder() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).parent().unwrap();
    let out = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nac-xtask-robot");
    let _ = std::fs::remove_dir_all(&out);
    let panda = root.join("assets/robots/panda.urdf");
    let args: Vec<String> = ["sweep", "--experiment", "fig1", "--quick", "--draws", "1", "--threads", "2", "--robot"]
        .iter()
        .map(|s| s.to_string())
        .chain([panda.display().to_string(), "--out".into(), out.display().to_string()])
        .collect();
    xtask::study::run_study(&args).unwrap();
    let dir = out.join("panda").join("fig1");
    let trials = std::fs::read_to_string(dir.join("trials.csv")).unwrap();
    assert_eq!(trials.lines().next(), Some(nac_experiments::TRIALS_HEADER), "the usual columns");
    assert_eq!(trials.lines().count(), 1 + 8 * 4, "8 noise levels x 4 laws x 1 draw");
    for f in ["experiment.toml", "rounds.csv", "timing.csv"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
    let toml = std::fs::read_to_string(dir.join("experiment.toml")).unwrap();
    assert!(toml.contains("robot = \"assets/robots/panda.urdf\"") && toml.contains("[trajectory.joints]"), "{toml}");
    assert!(!out.join("fig1").exists(), "the WAM's place is left alone");
    // The same layout plots and summarises like the WAM's.
    let files = xtask::plot::plot_all(&out.join("panda")).unwrap();
    assert!(files.iter().any(|f| f.ends_with("fig1_rms.png")), "{files:?}");
    let md = nac_experiments::summary::summary_markdown(&out).unwrap();
    assert!(md.contains("## Across robots") && md.contains("| panda | 1 |"), "{md}");
    // Friction experiments have WAM joint values: skipped, not failed.
    let args: Vec<String> = ["sweep", "--experiment", "friction", "--robot"]
        .iter()
        .map(|s| s.to_string())
        .chain([panda.display().to_string(), "--out".into(), out.display().to_string()])
        .collect();
    xtask::study::run_study(&args).unwrap();
    assert!(!out.join("panda").join("friction").exists());
}
