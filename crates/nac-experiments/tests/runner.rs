//! The sweep machinery: determinism across thread counts, resume after an
//! interrupted run, shards merging to the unsharded result, and errors.

use nac_experiments::*;
use std::path::{Path, PathBuf};

fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn tmp(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR")).join(format!("nac-exp-test-{name}"));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A small but complete experiment: 2 noise levels x 3 draws x 4 laws, one
/// short round, with a time series.
fn small() -> Experiment {
    let mut e = paper::fig1();
    e.name = "small".into();
    e.draws = 3;
    e.cases = Cases::Noise { sigmas: vec![0.1, 0.4] };
    e.trajectory = TrajectorySpec { period: 1.0, amplitudes: vec![0.3, 0.2], joints: None };
    e.timeseries_every = Some(50);
    e
}

fn read(dir: &Path, file: &str) -> String {
    std::fs::read_to_string(dir.join(file)).unwrap()
}

fn files(dir: &Path) -> Vec<String> {
    ["trials.csv", "rounds.csv", "timeseries.csv", "experiment.toml"].iter().map(|f| read(dir, f)).collect()
}

fn run_to(exp: &Experiment, out: &Path, options: &RunOptions) -> RunReport {
    let robot = load_robot(exp, &root()).unwrap();
    run(exp, &robot, out, options, &mut |_, _| {}).unwrap()
}

#[test]
fn same_seed_gives_identical_files_whatever_the_thread_count() {
    let exp = small();
    let (a, b) = (tmp("det1"), tmp("det2"));
    let ra = run_to(&exp, &a, &RunOptions { threads: 1, ..RunOptions::default() });
    let rb = run_to(&exp, &b, &RunOptions { threads: 2, ..RunOptions::default() });
    assert_eq!((ra.total, ra.ran), (24, 24));
    assert_eq!(rb.ran, 24);
    assert_eq!(files(&a.join("small")), files(&b.join("small")));
    let trials = read(&a.join("small"), "trials.csv");
    assert_eq!(trials.lines().count(), 25);
    assert!(trials.starts_with(TRIALS_HEADER));
    // Per-round rows: 2 rounds per trial.
    assert_eq!(read(&a.join("small"), "rounds.csv").lines().count(), 1 + 48);
    // A different seed changes the numbers.
    let c = tmp("det3");
    let mut other = exp.clone();
    other.seed += 1;
    run_to(&other, &c, &RunOptions::default());
    assert_ne!(read(&c.join("small"), "trials.csv"), trials);
}

#[test]
fn the_batch_width_and_the_thread_count_leave_every_file_unchanged() {
    let exp = small();
    let scalar = tmp("width1");
    run_to(&exp, &scalar, &RunOptions { threads: 1, batch: Some(1), ..RunOptions::default() });
    let want = files(&scalar.join("small"));
    // Every width the sweep is compiled for, on one and two threads, and the
    // machine's default.
    let mut cases: Vec<(usize, Option<usize>)> =
        BATCH_WIDTHS.iter().flat_map(|&w| [(2, Some(w)), (1, Some(w))]).collect();
    cases.push((2, None));
    for (threads, batch) in cases {
        let out = tmp(&format!("width-{threads}-{batch:?}"));
        let r = run_to(&exp, &out, &RunOptions { threads, batch, ..RunOptions::default() });
        assert_eq!(r.ran, 24);
        assert_eq!(files(&out.join("small")), want, "threads {threads}, batch {batch:?}");
    }
    // An interrupted batched sweep resumes to the same files with another width.
    let part = tmp("width-resume");
    run_to(&exp, &part, &RunOptions { threads: 2, batch: Some(8), max_new_trials: Some(5), ..RunOptions::default() });
    let r = run_to(&exp, &part, &RunOptions { threads: 1, batch: Some(4), ..RunOptions::default() });
    assert_eq!((r.skipped, r.ran), (5, 19));
    assert_eq!(files(&part.join("small")), want);
    // A width the sweep is not built for is refused.
    let robot = load_robot(&exp, &root()).unwrap();
    for width in [2, 3, 16] {
        let opts = RunOptions { batch: Some(width), ..RunOptions::default() };
        let e = run(&exp, &robot, &tmp(&format!("width{width}")), &opts, &mut |_, _| {}).unwrap_err();
        assert!(e.to_string().contains(&format!("batch width {width}")), "{e}");
    }
}

#[test]
fn trials_of_unequal_lengths_stream_through_the_lanes_to_the_same_files() {
    // A tight divergence bound stops trials at many different ticks, so the
    // lanes of a batch are refilled at different times.
    let mut exp = small();
    exp.name = "uneven".into();
    exp.draws = 5;
    exp.sim.max_tracking_error_deg = 0.9;
    let scalar = tmp("uneven1");
    run_to(&exp, &scalar, &RunOptions { threads: 1, batch: Some(1), ..RunOptions::default() });
    let want = files(&scalar.join("uneven"));
    let ticks: std::collections::BTreeSet<&str> =
        want[0].lines().skip(1).map(|l| l.rsplit(',').next().unwrap()).collect();
    assert!(ticks.len() >= 5, "trials end at {ticks:?} ticks");
    // With the workers held one trial per lane ahead of the writer, lanes
    // wait for the writer and streams end and start again: the same files.
    for (threads, width, ahead) in
        [(1, 4, None), (2, 4, None), (1, 8, None), (2, 8, None), (2, 4, Some(1)), (1, 1, Some(1))]
    {
        let out = tmp(&format!("uneven-{threads}-{width}-{ahead:?}"));
        let r = run_to(&exp, &out, &RunOptions { threads, batch: Some(width), ahead, ..RunOptions::default() });
        assert_eq!(r.ran, 40);
        assert_eq!(files(&out.join("uneven")), want, "threads {threads}, width {width}, ahead {ahead:?}");
    }
}

#[test]
fn a_huge_study_starts_at_once_in_any_shard_and_an_overflowing_one_is_refused() {
    // 2 x 999999999 x 4 trials: listing them would need hundreds of GB.
    let mut exp = small();
    exp.draws = 999_999_999;
    exp.timeseries_every = None;
    let space = TrialSpace::new(&exp).unwrap();
    assert_eq!(space.len(), 2 * 999_999_999 * 4);
    let last = space.trial(space.len() - 1).unwrap();
    assert_eq!(
        (last.case_index, last.draw, last.law),
        (1, 999_999_998, *exp.adaptation_laws().unwrap().last().unwrap())
    );
    assert!(space.trial(space.len()).is_none());
    let out = tmp("huge");
    let shard = Shard { k: 1000, n: 1000 };
    let r = run_to(&exp, &out, &RunOptions { shard: Some(shard), max_new_trials: Some(3), ..RunOptions::default() });
    assert_eq!((r.total, r.ran), (shard.count(space.len()), 3));
    assert_eq!(r.total, 7_999_999);
    let trials = read(&shard.dir(&out).join("small"), "trials.csv");
    let first: Vec<&str> = trials.lines().skip(1).map(|l| l.split(',').next().unwrap()).collect();
    assert_eq!(first, ["999", "1999", "2999"]);
    // A count that does not fit 64 bits.
    exp.draws = usize::MAX / 2;
    let e = TrialSpace::new(&exp).unwrap_err();
    assert!(matches!(e, ExperimentError::TooManyTrials { .. }), "{e}");
    assert!(e.to_string().contains("too many trials") && e.to_string().contains("small"), "{e}");
    let robot = load_robot(&exp, &root()).unwrap();
    assert!(matches!(
        run(&exp, &robot, &tmp("overflow"), &RunOptions::default(), &mut |_, _| {}),
        Err(ExperimentError::TooManyTrials { .. })
    ));
}

#[test]
fn an_interrupted_sweep_resumes_without_loss_or_duplication() {
    let exp = small();
    let full = tmp("full");
    run_to(&exp, &full, &RunOptions::default());
    let part = tmp("part");
    // Stop after 7 trials, as if killed...
    let r = run_to(&exp, &part, &RunOptions { max_new_trials: Some(7), threads: 2, ..RunOptions::default() });
    assert_eq!(r.ran, 7);
    // ...in the middle of writing: the next trial's rounds are on disk but not
    // its trials row, and a trials row is cut in half.
    let dir = part.join("small");
    let full_rounds = read(&full.join("small"), "rounds.csv");
    let extra: String = full_rounds.lines().filter(|l| l.starts_with("7,")).map(|l| format!("{l}\n")).collect();
    std::fs::write(dir.join("rounds.csv"), read(&dir, "rounds.csv") + &extra).unwrap();
    let full_trials = read(&full.join("small"), "trials.csv");
    let row7 = full_trials.lines().find(|l| l.starts_with("7,")).unwrap();
    std::fs::write(dir.join("trials.csv"), read(&dir, "trials.csv") + &row7[..row7.len() / 2]).unwrap();
    let r = run_to(&exp, &part, &RunOptions::default());
    assert_eq!((r.skipped, r.ran), (7, 17));
    assert_eq!(files(&dir), files(&full.join("small")));
    // Running again does nothing.
    let r = run_to(&exp, &part, &RunOptions::default());
    assert_eq!((r.skipped, r.ran), (24, 0));
    assert_eq!(files(&dir), files(&full.join("small")));
}

#[test]
fn shards_merge_to_the_unsharded_result() {
    let exp = small();
    let whole = tmp("whole");
    run_to(&exp, &whole, &RunOptions::default());
    let sharded = tmp("sharded");
    for k in 1..=3 {
        let r = run_to(&exp, &sharded, &RunOptions { shard: Some(Shard { k, n: 3 }), ..RunOptions::default() });
        assert_eq!(r.total, 8);
    }
    // The configuration comes from the shards: only the name is needed.
    let (recorded, n) = merge(&exp.name, &sharded).unwrap();
    assert_eq!((recorded, n), (exp.clone(), 24));
    assert_eq!(files(&sharded.join("small")), files(&whole.join("small")));
}

#[test]
fn shards_of_different_configurations_name_the_differing_fields() {
    let exp = small();
    let out = tmp("mixedshards");
    run_to(&exp, &out, &RunOptions { shard: Some(Shard { k: 1, n: 2 }), ..RunOptions::default() });
    let mut other = exp.clone();
    other.draws = 2;
    other.seed = 7;
    run_to(&other, &out, &RunOptions { shard: Some(Shard { k: 2, n: 2 }), ..RunOptions::default() });
    let e = merge(&exp.name, &out).unwrap_err();
    assert!(matches!(e, ExperimentError::Mismatch { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("`draws` is 3 in shard 1/2, 2 in shard 2/2") && msg.contains("`seed`"), "{msg}");
    assert!(!msg.contains("delete"), "{msg}");
    assert!(!out.join("small").exists(), "nothing merged");
}

#[test]
fn incomplete_or_missing_shards_are_refused() {
    let exp = small();
    let out = tmp("badshards");
    run_to(&exp, &out, &RunOptions { shard: Some(Shard { k: 1, n: 2 }), ..RunOptions::default() });
    let e = merge(&exp.name, &out).unwrap_err().to_string();
    assert!(e.contains("[1] of 1..=2"), "{e}");
    run_to(
        &exp,
        &out,
        &RunOptions { shard: Some(Shard { k: 2, n: 2 }), max_new_trials: Some(2), ..RunOptions::default() },
    );
    let e = merge(&exp.name, &out).unwrap_err().to_string();
    assert!(e.contains("incomplete: 2 of 12"), "{e}");
    assert!("0/3".parse::<Shard>().is_err() && "4/3".parse::<Shard>().is_err() && "x".parse::<Shard>().is_err());
}

#[test]
fn a_changed_configuration_is_not_mixed_into_old_results() {
    let exp = small();
    let out = tmp("mismatch");
    run_to(&exp, &out, &RunOptions { max_new_trials: Some(2), ..RunOptions::default() });
    let mut changed = exp.clone();
    changed.draws = 4;
    let robot = load_robot(&changed, &root()).unwrap();
    let e = run(&changed, &robot, &out, &RunOptions::default(), &mut |_, _| {}).unwrap_err();
    assert!(matches!(e, ExperimentError::Mismatch { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("experiment.toml") && msg.contains("different configuration"), "{msg}");
    assert!(msg.contains("`draws` is 3 here, 4 now") && !msg.contains("delete"), "{msg}");
}

#[test]
fn experiments_round_trip_through_toml_and_match_the_bundled_files() {
    for name in paper::BUILT_IN {
        let exp = paper::built_in(name).unwrap();
        let back: Experiment = toml::from_str(&exp.to_toml()).unwrap();
        assert_eq!(back, exp);
        let file = root().join("assets/experiments").join(format!("{name}.toml"));
        let loaded = Experiment::from_toml_file(&file).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(loaded, exp, "assets/experiments/{name}.toml differs from the built-in; regenerate it");
    }
}

#[test]
fn bad_experiments_get_clear_errors() {
    let e = paper::built_in("fig9").unwrap_err().to_string();
    assert!(e.contains("fig9") && e.contains("fig1, fig2, fig3, gains"), "{e}");
    let dir = tmp("badtoml");
    let write = |name: &str, text: &str| {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let good = paper::fig1().to_toml();
    // A typo in a key: serde names the unknown field and toml the line.
    let p = write("typo.toml", &good.replace("draws =", "drawz ="));
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("typo.toml") && e.contains("drawz") && e.contains("line"), "{e}");
    // A wrong type.
    let p = write("type.toml", &good.replace("draws = 100", "draws = \"many\""));
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("type.toml") && e.contains("draws"), "{e}");
    // An unknown law.
    let p = write("law.toml", &good.replace("\"natural\"", "\"naturall\""));
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("unknown law `naturall`"), "{e}");
    // A negative noise level.
    let p = write("sigma.toml", &good.replace("0.05", "-0.05"));
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("noise levels"), "{e}");
    // An unknown integrator.
    let p = write("int.toml", &good.replace("semi-implicit-euler", "leapfrog"));
    let e = Experiment::from_toml_file(&p).unwrap_err().to_string();
    assert!(e.contains("leapfrog"), "{e}");
    // A missing file.
    let e = Experiment::from_toml_file(&dir.join("nope.toml")).unwrap_err().to_string();
    assert!(e.contains("nope.toml"), "{e}");
}

#[test]
fn bad_prior_matches_its_bundled_file_and_does_not_depend_on_the_thread_count_or_batch() {
    let exp = paper::bad_prior();
    let file = root().join("assets/experiments/bad-prior.toml");
    let loaded = nac_experiments::BadPriorExperiment::from_toml_file(&file).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(loaded, exp, "assets/experiments/bad-prior.toml differs from the built-in; regenerate it");
    // A small version: one guess, two payloads, a direct and an indirect scheme, one round.
    let mut small = exp.clone();
    small.rounds = 1;
    small.guesses.truncate(1);
    small.payloads.truncate(2);
    small.laws = vec!["natural".into(), "composite-natural".into(), "indirect-current".into()];
    let robot = nac_multibody::Model::from_urdf_file(root().join(&small.robot)).unwrap();
    let mut texts = Vec::new();
    let mut dirs = Vec::new();
    // Every compiled width (one trial at a time, batches of 4: 4 + 2 trials,
    // of 8: all 6) and the default.
    let mut cases: Vec<(usize, Option<usize>)> =
        BATCH_WIDTHS.iter().enumerate().map(|(k, &w)| (1 + k % 2, Some(w))).collect();
    cases.push((2, None));
    for (threads, batch) in cases {
        let out = small.run(&robot, threads, batch).unwrap();
        let dir = tmp(&format!("bad-prior-{threads}-{batch:?}"));
        dirs.push(dir.clone());
        let written = small.write(&robot, &out, &dir).unwrap();
        texts.push((
            std::fs::read_to_string(written.join("trials.csv")).unwrap(),
            std::fs::read_to_string(written.join("rounds.csv")).unwrap(),
        ));
    }
    for t in &texts[1..] {
        assert_eq!(&texts[0], t);
    }
    assert_eq!(texts[0].0.lines().count(), 1 + 2 * 3);
    assert!(small.run(&robot, 1, Some(3)).is_err(), "a batch width that is not compiled is refused");
    // The summary reads them back.
    let md = nac_experiments::summary::bad_prior_section(&dirs[0]).unwrap();
    assert!(md.contains("## bad-prior") && md.contains("indirect-current"), "{md}");
}
