//! `cargo xtask help` names every built-in experiment, each one accepted by
//! `show`, so the list cannot drift from `nac_experiments::paper::BUILT_IN`
//! (and `bad-prior`, which runs apart from that list); an unknown name is
//! refused with the same list.

use nac_experiments::paper;
use std::process::Command;

/// `paper::BUILT_IN` and `bad-prior`, in the order the commands list them.
fn every_built_in() -> Vec<&'static str> {
    let mut names = paper::BUILT_IN.to_vec();
    names.push("bad-prior");
    names
}

#[test]
fn help_names_every_built_in_experiment() {
    let out = Command::new(env!("CARGO_BIN_EXE_xtask")).arg("help").output().unwrap();
    assert!(out.status.success());
    let help = String::from_utf8(out.stdout).unwrap();
    let paragraph = help
        .split("\n\n")
        .find(|p| p.starts_with("Built-in experiments:"))
        .unwrap_or_else(|| panic!("no `Built-in experiments:` paragraph:\n{help}"));
    let words: Vec<&str> =
        paragraph.split(|c: char| !(c.is_ascii_alphanumeric() || c == '-')).filter(|w| !w.is_empty()).collect();
    for name in every_built_in() {
        assert!(words.contains(&name), "`{name}` missing from:\n{paragraph}");
        // `show NAME` prints it, so the name is one the commands accept.
        let show = Command::new(env!("CARGO_BIN_EXE_xtask")).args(["show", name]).output().unwrap();
        assert!(show.status.success() && !show.stdout.is_empty(), "show {name}");
    }
}

#[test]
fn an_unknown_experiment_is_refused_with_every_built_in_name() {
    for args in [&["show", "nope"][..], &["sweep", "--experiment", "nope", "--out", "target/nac-help-test"]] {
        let out = Command::new(env!("CARGO_BIN_EXE_xtask")).args(args).output().unwrap();
        assert!(!out.status.success(), "{args:?} succeeded");
        let err = String::from_utf8(out.stderr).unwrap();
        assert!(err.contains("unknown experiment `nope`"), "{args:?}: {err}");
        let listed =
            err.split("built in: ").nth(1).and_then(|r| r.split(')').next()).unwrap_or_else(|| panic!("{err}"));
        let listed: Vec<&str> = listed.split(", ").collect();
        assert_eq!(listed, every_built_in(), "{args:?}");
    }
}
