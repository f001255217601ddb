//! End-to-end tests of the figure renderer on synthetic CSV files.
//!
//! Each test writes its own folder under `target/tmp/nac-plot-tests/`
//! (cargo's `CARGO_TARGET_TMPDIR`; removed at the start of the test and left
//! in place afterwards, so the figures can be inspected).

use std::fmt::Write as _;
use std::fs;
use std::path::{Path, PathBuf};

use nac_experiments::results::ResultsError;
use xtask::plot::{Law, PlotError, plot_all};

/// A fresh, empty directory for one test.
fn scratch(name: &str) -> PathBuf {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("nac-plot-tests").join(name);
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    dir
}

/// A small deterministic generator (SplitMix64) for synthetic noise.
struct Rng(u64);

impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    fn uniform(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Log-normal factor with median 1 and log-std `s`.
    fn lognormal(&mut self, s: f64) -> f64 {
        let (u1, u2) = (self.uniform().max(1e-12), self.uniform());
        let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
        (s * z).exp()
    }
}

const TRIALS_HEADER: &str = "experiment,case,law,sigma,inv_gamma,draw,seed,rms_deg,rms_last_round_deg,\
frac_inconsistent,final_divergence,diverged,diverged_reason,redraws,max_torque,wall_seconds";
const ROUNDS_HEADER: &str = "experiment,case,law,sigma,inv_gamma,draw,round,amplitude,rms_deg";

fn default_gain(law: Law) -> f64 {
    law.paper_inv_gamma().unwrap_or(0.0)
}

/// Typical RMS error [deg] of a law at noise level `sigma`.
fn typical_rms(law: Law, sigma: f64) -> f64 {
    match law {
        Law::NoAdaptation => 2.0 + 25.0 * sigma,
        Law::Euclidean => 0.6 + 4.0 * sigma,
        Law::ConstPullback => 0.05 + 0.6 * sigma,
        Law::Natural => 0.04 + 0.45 * sigma,
        Law::NaturalExactInverse => 0.042 + 0.44 * sigma,
        Law::NaturalRetraction => 0.038 + 0.46 * sigma,
    }
}

fn trial_row(
    out: &mut String,
    exp: &str,
    case: &str,
    law: Law,
    sigma: f64,
    inv_gamma: f64,
    draw: u64,
    rms: f64,
    frac: f64,
    diverged: bool,
) {
    let (divergence, reason) = if diverged { ("inf", "state not finite") } else { ("0.25", "") };
    writeln!(
        out,
        "{exp},{case},{},{sigma},{inv_gamma},{draw},{},{rms},{rms},{frac},{divergence},{diverged},{reason},0,150.5,1.25",
        law.key(),
        1000 + draw
    )
    .unwrap();
}

fn write_fig1(dir: &Path) {
    write_fig1_with(dir, 3);
}

/// Fig. 1 data where the first `diverged_draws` Euclidean draws at the
/// largest sigma diverged (the first of them with an infinite error).
fn write_fig1_with(dir: &Path, diverged_draws: u64) {
    let mut rng = Rng(1);
    let mut csv = format!("{TRIALS_HEADER},extra_column\n");
    let mut body = String::new();
    for law in Law::PAPER {
        for k in 1..=8 {
            let sigma = 0.05 * f64::from(k);
            for draw in 0..20 {
                let diverged = law == Law::Euclidean && k == 8 && draw < diverged_draws;
                let rms = match (diverged, draw) {
                    (true, 0) => f64::INFINITY,
                    (true, _) => 1.0e7,
                    _ => typical_rms(law, sigma) * rng.lognormal(0.25),
                };
                let frac = if law == Law::Euclidean { 0.9 + 0.09 * rng.uniform() } else { 0.0 };
                let frac = if diverged { f64::NAN } else { frac };
                trial_row(&mut body, "fig1", "", law, sigma, default_gain(law), draw, rms, frac, diverged);
            }
        }
    }
    // Append the extra column to every data line.
    for line in body.lines() {
        csv.push_str(line);
        csv.push_str(",x\n");
    }
    fs::create_dir_all(dir.join("fig1")).unwrap();
    fs::write(dir.join("fig1/trials.csv"), csv).unwrap();
}

fn amplitude_of(round: u32) -> f64 {
    [0.4, 0.6, 0.8, 1.0, 1.2][((round - 1) % 5) as usize]
}

fn write_fig2(dir: &Path) {
    let mut rng = Rng(2);
    let mut rounds = format!("{ROUNDS_HEADER}\n");
    let mut trials = format!("{TRIALS_HEADER}\n");
    for law in Law::PAPER {
        for draw in 0..10 {
            let diverged = law == Law::Euclidean && draw == 9;
            for round in 1..=15u32 {
                let a = amplitude_of(round);
                let learn = (-(f64::from(round) - 1.0) / 2.0).exp();
                let rms = match law {
                    Law::NoAdaptation => 7.5 + 6.0 * a,
                    Law::Euclidean => (1.5 + 2.0 * learn) * a,
                    Law::ConstPullback => (0.25 + 2.5 * learn) * a,
                    _ => (0.2 + 2.5 * learn) * a,
                } * rng.lognormal(0.15);
                let rms = if diverged && round > 10 { f64::INFINITY } else { rms };
                writeln!(rounds, "fig2,,{},0.4,{},{draw},{round},{a},{rms}", law.key(), default_gain(law)).unwrap();
            }
            let frac = if law == Law::Euclidean { 0.95 } else { 0.0 };
            trial_row(&mut trials, "fig2", "", law, 0.4, default_gain(law), draw, 1.0, frac, diverged);
        }
    }
    fs::create_dir_all(dir.join("fig2")).unwrap();
    fs::write(dir.join("fig2/rounds.csv"), rounds).unwrap();
    fs::write(dir.join("fig2/trials.csv"), trials).unwrap();
}

fn write_fig3(dir: &Path) {
    write_fig3_with(dir, None);
}

/// Fig. 3 data; with `diverge_at = Some(t)`, the No-adaptation trial of
/// `Ellipsoid2` diverged at time `t`, as in the real output: its rounds stop
/// at the round it reached and its time series at `t`.
fn write_fig3_with(dir: &Path, diverge_at: Option<f64>) {
    let mut rounds = format!("{ROUNDS_HEADER}\n");
    let mut series = String::from("experiment,case,law,draw,t,rms_inst_deg\n");
    let mut trials = format!("{TRIALS_HEADER}\n");
    for (c, case) in ["Sphere", "Ellipsoid1", "Ellipsoid2"].into_iter().enumerate() {
        let scale = [1.0, 3.0, 8.0][c];
        for law in Law::PAPER {
            let (floor, rate): (f64, f64) = match law {
                Law::NoAdaptation => (9.0, 0.0),
                Law::Euclidean => (0.5, 0.02),
                Law::ConstPullback => (0.15, 0.06),
                _ => (0.05, 0.15),
            };
            let rms_at = |t: f64| {
                let env = scale * (floor + (3.0 - floor.min(3.0)) * (-rate * t).exp());
                env * (1.0 - (-t / 0.3).exp()) * (0.75 + 0.25 * (2.0 * std::f64::consts::PI * t / 5.0).sin().abs())
            };
            let end = diverge_at.filter(|_| case == "Ellipsoid2" && law == Law::NoAdaptation);
            for round in 1..=10u32 {
                let t = 5.0 * f64::from(round) - 2.5;
                if end.is_some_and(|end| 5.0 * f64::from(round - 1) > end) {
                    break;
                }
                writeln!(rounds, "fig3,{case},{},0,{},0,{round},0.8,{}", law.key(), default_gain(law), rms_at(t))
                    .unwrap();
            }
            for i in 0..=5000 {
                let t = f64::from(i) * 0.01;
                if end.is_some_and(|end| t > end) {
                    break;
                }
                writeln!(series, "fig3,{case},{},0,{t},{}", law.key(), rms_at(t)).unwrap();
            }
            let rms = if end.is_some() { 31.1 } else { rms_at(25.0) };
            trial_row(&mut trials, "fig3", case, law, 0.0, default_gain(law), 0, rms, 0.0, end.is_some());
        }
    }
    fs::create_dir_all(dir.join("fig3")).unwrap();
    fs::write(dir.join("fig3/rounds.csv"), rounds).unwrap();
    fs::write(dir.join("fig3/timeseries.csv"), series).unwrap();
    fs::write(dir.join("fig3/trials.csv"), trials).unwrap();
}

fn write_gains(dir: &Path) {
    let mut rng = Rng(4);
    let mut csv = format!("{TRIALS_HEADER}\n");
    for sigma in [0.2, 0.4] {
        for draw in 0..10 {
            let rms = typical_rms(Law::NoAdaptation, sigma) * rng.lognormal(0.2);
            trial_row(&mut csv, "gains", "", Law::NoAdaptation, sigma, 0.0, draw, rms, 0.0, false);
        }
        for law in [Law::Euclidean, Law::ConstPullback, Law::Natural] {
            let best = default_gain(law);
            for k in -3..=2 {
                let g = best * 10f64.powi(k);
                for draw in 0..10 {
                    // Error falls with the gain until the discretisation limit.
                    let slow = typical_rms(law, sigma) * 10f64.powf(-0.4 * f64::from(k));
                    let diverged = k >= 2 && (law == Law::Euclidean || draw < 2);
                    let rms = if diverged { f64::INFINITY } else { slow * rng.lognormal(0.2) };
                    trial_row(&mut csv, "gains", "", law, sigma, g, draw, rms, 0.0, diverged);
                }
            }
        }
    }
    fs::create_dir_all(dir.join("gains")).unwrap();
    fs::write(dir.join("gains/trials.csv"), csv).unwrap();
}

/// The header of `trials.csv` as the sweeps write it (a leading `trial`
/// column, more columns than the renderer reads).
const REAL_TRIALS_HEADER: &str = "trial,experiment,case,law,sigma,inv_gamma,draw,seed,rms_deg,rms_last_round_deg,\
frac_inconsistent,final_divergence,final_param_error,max_torque,diverged,diverged_at,diverged_reason,redraws,ticks";

/// Gains data with all six laws, in the layout of the real `trials.csv`.
/// The natural law's three steppings nearly coincide at small gains; at the
/// largest gain the explicit Euler step diverges most often.
fn write_gains_all_laws(dir: &Path) {
    let mut rng = Rng(6);
    let mut csv = format!("{REAL_TRIALS_HEADER}\n");
    let mut trial = 0;
    let mut row = |csv: &mut String, law: Law, sigma: f64, g: f64, draw: u64, rms: f64, diverged: bool| {
        let (rms, at, reason) = if diverged {
            (31.5, "0.873", "tracking error 180.4 deg exceeds the bound 180.0 deg")
        } else {
            (rms, "", "")
        };
        writeln!(
            csv,
            "{trial},gains,,{},{sigma},{g},{draw},{},{rms},{rms},0,inf,0.5,24.1,{diverged},{at},{reason},5,20000",
            law.key(),
            7000 + draw
        )
        .unwrap();
        trial += 1;
    };
    for sigma in [0.2, 0.4] {
        for draw in 0..8 {
            row(
                &mut csv,
                Law::NoAdaptation,
                sigma,
                0.0,
                draw,
                typical_rms(Law::NoAdaptation, sigma) * rng.lognormal(0.2),
                false,
            );
        }
        for law in Law::ALL.into_iter().skip(1) {
            let best = default_gain(law);
            for k in -2..=2 {
                let g = best * 10f64.powi(k);
                for draw in 0..8 {
                    let slow = typical_rms(law, sigma) * 10f64.powf(-0.4 * f64::from(k));
                    let diverged = k == 2
                        && match law {
                            Law::Euclidean => true,
                            Law::Natural => draw < 3,
                            Law::NaturalExactInverse => draw < 1,
                            _ => false,
                        };
                    row(&mut csv, law, sigma, g, draw, slow * rng.lognormal(0.2), diverged);
                }
            }
        }
    }
    fs::create_dir_all(dir.join("gains")).unwrap();
    fs::write(dir.join("gains/trials.csv"), csv).unwrap();
}

/// The text of every `<text>` element of an SVG, trimmed.
fn svg_texts(path: &Path) -> Vec<String> {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    text.split("<text")
        .skip(1)
        .filter_map(|t| t.split_once('>')?.1.split_once("</text>"))
        .map(|(t, _)| t.trim().to_owned())
        .collect()
}

/// The law labels found in the SVG's texts (a legend entry may carry a
/// ` (n diverged)` suffix), in [`Law::ALL`] order.
fn laws_in_svg(path: &Path) -> Vec<Law> {
    let texts = svg_texts(path);
    Law::ALL
        .into_iter()
        .filter(|law| {
            let label = law.label();
            texts.iter().any(|t| t == label || t.strip_prefix(label).is_some_and(|rest| rest.ends_with(" diverged)")))
        })
        .collect()
}

/// Asserts that `path` is a PNG of the expected size with real content.
fn check_png(path: &Path) {
    let bytes = fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(bytes.starts_with(b"\x89PNG\r\n\x1a\n"), "{}: not a PNG", path.display());
    assert_eq!(&bytes[12..16], b"IHDR");
    let width = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let height = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    assert_eq!((width, height), (1600, 1000), "{}", path.display());
    assert!(bytes.len() > 30_000, "{}: only {} bytes", path.display(), bytes.len());
    assert!(bytes.ends_with(b"IEND\xaeB`\x82"), "{}: truncated PNG", path.display());
}

/// Asserts that `path` is an SVG holding each of `labels`.
fn check_svg(path: &Path, labels: &[&str]) {
    let text = fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(text.contains("<svg"), "{}: not an SVG", path.display());
    for label in labels {
        assert!(text.contains(label), "{}: lacks `{label}`", path.display());
    }
}

#[test]
fn renders_all_four_experiments() {
    let dir = scratch("all");
    write_fig1(&dir);
    write_fig2(&dir);
    write_fig3(&dir);
    write_gains(&dir);
    let written = plot_all(&dir).unwrap();
    let expected = [
        "fig1/fig1_rms.png",
        "fig1/fig1_rms.svg",
        "fig1/fig1_consistency.png",
        "fig1/fig1_consistency.svg",
        "fig2/fig2.png",
        "fig2/fig2.svg",
        "fig3/fig3.png",
        "fig3/fig3.svg",
        "gains/gains.png",
        "gains/gains.svg",
    ];
    let expected: Vec<PathBuf> = expected.iter().map(|p| dir.join(p)).collect();
    assert_eq!(written, expected);
    for path in &written {
        if path.extension().is_some_and(|e| e == "png") {
            check_png(path);
        }
    }
    let all_laws = ["No-adaptation", "Euclidean", "Const. pullback", "Natural"];
    for svg in ["fig1/fig1_rms.svg", "fig1/fig1_consistency.svg", "fig2/fig2.svg", "fig3/fig3.svg", "gains/gains.svg"] {
        check_svg(&dir.join(svg), &all_laws);
    }
    check_svg(&dir.join("fig1/fig1_rms.svg"), &["[deg]", "3 diverged"]);
    check_svg(&dir.join("fig3/fig3.svg"), &["Sphere", "Ellipsoid1", "Ellipsoid2", "[s]"]);
    // Only the laws in the data are shown: no entry for the other natural steppings.
    for svg in ["fig1/fig1_rms.svg", "fig1/fig1_consistency.svg", "fig2/fig2.svg", "fig3/fig3.svg", "gains/gains.svg"] {
        assert_eq!(laws_in_svg(&dir.join(svg)), Law::PAPER, "{svg}");
        let text = fs::read_to_string(dir.join(svg)).unwrap();
        assert!(!text.contains("exact P") && !text.contains("retraction"), "{svg}");
    }
}

#[test]
fn gains_with_all_six_laws() {
    let dir = scratch("gains-six-laws");
    write_gains_all_laws(&dir);
    let written = plot_all(&dir).unwrap();
    assert_eq!(written, vec![dir.join("gains/gains.png"), dir.join("gains/gains.svg")]);
    check_png(&written[0]);
    let svg = &written[1];
    assert_eq!(laws_in_svg(svg), Law::ALL);
    check_svg(svg, &["Natural (exact P⁻¹ step)", "Natural (retraction)", "diverged (count)", "σ = 0.2", "σ = 0.4"]);
    let texts = svg_texts(svg);
    // The caption names each adaptive law's default gain, the new ones included.
    let caption: String = texts.iter().filter(|t| !t.starts_with("Lines")).cloned().collect::<Vec<_>>().join(" ");
    assert!(caption.contains("Natural (exact P⁻¹ step)\u{a0}1") && caption.contains("Natural (retraction)\u{a0}1"));
    // Divergence counts at the largest gain: Euclidean 8, Natural 3, exact P⁻¹ 1 (per panel).
    for count in ["8", "3", "1"] {
        assert!(texts.iter().filter(|t| *t == count).count() >= 2, "count {count}: {texts:?}");
    }
}

#[test]
fn new_laws_have_distinct_keys_labels_and_paper_gains() {
    assert_eq!(Law::ALL.len(), 6);
    assert_eq!(&Law::ALL[..4], &Law::PAPER);
    assert_eq!(Law::from_key("natural-exact-inverse"), Some(Law::NaturalExactInverse));
    assert_eq!(Law::from_key("natural-retraction"), Some(Law::NaturalRetraction));
    assert_eq!(Law::NaturalExactInverse.label(), "Natural (exact P⁻¹ step)");
    assert_eq!(Law::NaturalRetraction.label(), "Natural (retraction)");
    assert_eq!(Law::NaturalExactInverse.paper_inv_gamma(), Some(1.0));
    assert_eq!(Law::NaturalRetraction.paper_inv_gamma(), Some(1.0));
    // Plotting order: the new steppings come right after `natural`.
    assert!(Law::Natural < Law::NaturalExactInverse && Law::NaturalExactInverse < Law::NaturalRetraction);
}

#[test]
fn fig3_with_a_trial_that_diverged_early() {
    let dir = scratch("fig3-diverged");
    write_fig3_with(&dir, Some(1.117));
    let written = plot_all(&dir).unwrap();
    assert_eq!(written.len(), 2);
    check_png(&written[0]);
    check_svg(&written[1], &["No-adaptation (1 diverged)", "diverged (count)"]);
    assert_eq!(laws_in_svg(&written[1]), Law::PAPER);
}

#[test]
fn missing_folders_are_skipped() {
    let dir = scratch("partial");
    assert_eq!(plot_all(&dir).unwrap(), Vec::<PathBuf>::new());
    assert_eq!(plot_all(&dir.join("does-not-exist")).unwrap(), Vec::<PathBuf>::new());
    write_gains(&dir);
    let written = plot_all(&dir).unwrap();
    assert_eq!(written, vec![dir.join("gains/gains.png"), dir.join("gains/gains.svg")]);
}

#[test]
fn columns_are_found_by_name() {
    let dir = scratch("column-order");
    write_fig2(&dir);
    // Reverse the column order of rounds.csv.
    let path = dir.join("fig2/rounds.csv");
    let text = fs::read_to_string(&path).unwrap();
    let reversed: Vec<String> = text.lines().map(|l| l.split(',').rev().collect::<Vec<_>>().join(",")).collect();
    fs::write(&path, reversed.join("\n") + "\n").unwrap();
    let written = plot_all(&dir).unwrap();
    assert_eq!(written.len(), 2);
    check_png(&written[0]);
}

#[test]
fn a_law_that_always_diverges_at_one_sigma_still_renders() {
    let dir = scratch("all-diverged");
    write_fig1_with(&dir, 20);
    let written = plot_all(&dir).unwrap();
    assert_eq!(written.len(), 4);
    check_svg(&written[1], &["Euclidean (20 diverged)"]);
}

/// Runs `plot_all` on `dir` and returns the error message.
fn error_of(dir: &Path) -> (PlotError, String) {
    let e = plot_all(dir).expect_err("plotting should fail");
    let message = e.to_string();
    (e, message)
}

#[test]
fn bad_number_names_file_line_and_column() {
    let dir = scratch("bad-number");
    write_fig1(&dir);
    let path = dir.join("fig1/trials.csv");
    let text = fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    // Line 17 of the file is data row 16; break its `rms_deg` (column 8).
    let mut fields: Vec<String> = lines[16].split(',').map(str::to_owned).collect();
    fields[7] = "abc".to_owned();
    lines[16] = fields.join(",");
    fs::write(&path, lines.join("\n") + "\n").unwrap();
    let (e, message) = error_of(&dir);
    assert!(matches!(e, PlotError::Read(ResultsError::Parse { line: 17, .. })), "{e:?}");
    let expected = format!("{} line 17: column `rms_deg`: cannot parse `abc` as a number", path.display());
    assert_eq!(message, expected);
}

#[test]
fn missing_column_is_named() {
    let dir = scratch("missing-column");
    write_fig2(&dir);
    let path = dir.join("fig2/rounds.csv");
    let text = fs::read_to_string(&path).unwrap();
    fs::write(&path, text.replacen("amplitude", "amp", 1)).unwrap();
    let (_, message) = error_of(&dir);
    assert!(message.starts_with(&format!("{} line 1: missing column `amplitude`", path.display())), "{message}");
}

#[test]
fn wrong_field_count_names_the_line() {
    let dir = scratch("field-count");
    write_gains(&dir);
    let path = dir.join("gains/trials.csv");
    let mut text = fs::read_to_string(&path).unwrap();
    text.push_str("gains,,natural,0.2,1\n");
    let n_lines = text.lines().count();
    fs::write(&path, text).unwrap();
    let (e, message) = error_of(&dir);
    assert!(matches!(e, PlotError::Read(ResultsError::Malformed { .. })), "{e:?}");
    assert!(message.starts_with(&format!("{} line {n_lines}: ", path.display())), "{message}");
}

#[test]
fn invalid_values_are_rejected() {
    for (name, from, to, column) in [
        ("unknown-law", ",natural,", ",natural-euler,", "law"),
        ("bad-bool", ",false,", ",maybe,", "diverged"),
        ("negative-sigma", "fig1,,natural,0.05,", "fig1,,natural,-0.05,", "sigma"),
    ] {
        let dir = scratch(name);
        write_fig1(&dir);
        let path = dir.join("fig1/trials.csv");
        let text = fs::read_to_string(&path).unwrap();
        let line = text.lines().position(|l| l.contains(from)).unwrap() + 1;
        fs::write(&path, text.replacen(from, to, 1)).unwrap();
        let (_, message) = error_of(&dir);
        let prefix = format!("{} line {line}: column `{column}`: ", path.display());
        assert!(message.starts_with(&prefix), "{name}: {message}");
    }
}

#[test]
fn unknown_law_lists_the_accepted_names() {
    let dir = scratch("unknown-law-message");
    write_fig1(&dir);
    let path = dir.join("fig1/trials.csv");
    let text = fs::read_to_string(&path).unwrap();
    fs::write(&path, text.replacen(",natural,", ",newton,", 1)).unwrap();
    let (e, message) = error_of(&dir);
    assert!(matches!(e, PlotError::Read(ResultsError::Parse { .. })), "{e:?}");
    assert!(message.contains("cannot parse `newton` as a law ("), "{message}");
    for law in Law::ALL {
        assert!(message.contains(&format!("`{}`", law.key())), "{message} lacks {}", law.key());
    }
}

#[test]
fn missing_csv_in_existing_folder_is_an_error() {
    let dir = scratch("missing-file");
    fs::create_dir_all(dir.join("fig1")).unwrap();
    let (e, message) = error_of(&dir);
    assert!(matches!(e, PlotError::Read(ResultsError::MissingFile { .. })), "{e:?}");
    assert!(message.contains(&dir.join("fig1/trials.csv").display().to_string()), "{message}");

    let dir = scratch("missing-timeseries");
    write_fig3(&dir);
    fs::remove_file(dir.join("fig3/timeseries.csv")).unwrap();
    let (_, message) = error_of(&dir);
    assert!(message.contains("fig3/timeseries.csv"), "{message}");
}

#[test]
fn empty_and_header_only_files_are_errors() {
    let dir = scratch("empty");
    fs::create_dir_all(dir.join("fig1")).unwrap();
    fs::write(dir.join("fig1/trials.csv"), "").unwrap();
    let (_, message) = error_of(&dir);
    assert!(message.contains("line 1: missing column `case`"), "{message}");
    fs::write(dir.join("fig1/trials.csv"), format!("{TRIALS_HEADER}\n")).unwrap();
    let (e, _) = error_of(&dir);
    assert!(matches!(e, PlotError::Read(ResultsError::Empty { .. })), "{e:?}");
}

#[test]
fn several_gains_for_one_law_in_fig1_is_an_error() {
    let dir = scratch("several-gains");
    write_fig1(&dir);
    let path = dir.join("fig1/trials.csv");
    let mut text = fs::read_to_string(&path).unwrap();
    text.push_str("fig1,,natural,0.05,2,99,1,0.1,0.1,0,0,false,,0,1,1,x\n");
    fs::write(&path, text).unwrap();
    let (e, message) = error_of(&dir);
    assert!(matches!(e, PlotError::Inconsistent { .. }), "{e:?}");
    assert!(message.contains("`inv_gamma`") && message.contains("natural"), "{message}");
}

#[test]
fn plot_subcommand_parses_its_arguments() {
    let dir = scratch("cli");
    write_gains(&dir);
    let args = ["--out".to_owned(), dir.display().to_string()];
    xtask::plot::run_plot(&args).unwrap();
    assert!(dir.join("gains/gains.png").is_file());
    assert!(xtask::plot::run_plot(&["--bogus".to_owned()]).unwrap_err().contains("unexpected argument"));
    assert!(xtask::plot::run_plot(&["--out".to_owned()]).unwrap_err().contains("needs a directory"));
    let empty = scratch("cli-empty");
    let message = xtask::plot::run_plot(&[format!("--out={}", empty.display())]).unwrap_err();
    assert!(message.contains("nothing to plot"), "{message}");
}

/// A small `bad-prior` folder: two guesses, two payloads, three schemes,
/// four rounds (one trial diverged).
fn write_bad_prior(dir: &Path) {
    let d = dir.join("bad-prior");
    fs::create_dir_all(&d).unwrap();
    let mut trials = String::from(nac_experiments::bad_prior::BAD_PRIOR_TRIALS_HEADER);
    trials.push('\n');
    let mut rounds = String::from(nac_experiments::bad_prior::BAD_PRIOR_ROUNDS_HEADER);
    rounds.push('\n');
    for (g, guess) in ["paper", "far"].iter().enumerate() {
        for (p, payload) in ["Sphere", "Ellipsoid1"].iter().enumerate() {
            for (l, law) in ["natural", "composite-natural", "indirect-initial"].iter().enumerate() {
                let diverged = g == 1 && l == 0;
                let rms: Vec<f64> =
                    (1..=4).map(|r| (5.0 + 3.0 * g as f64 + p as f64) / f64::from(r * r) / (1.0 + l as f64)).collect();
                let last = if diverged { f64::NAN } else { rms[3] };
                let conv = if diverged { String::new() } else { "3".into() };
                writeln!(
                    trials,
                    "{guess},{},{},{payload},{law},4,{},{last},{},{conv},0,1.0,{diverged},0,0,0",
                    1.0 + 3.0 * g as f64 + p as f64,
                    2.0 + g as f64,
                    rms[0],
                    rms[0]
                )
                .unwrap();
                for (r, v) in rms.iter().enumerate() {
                    let v = if diverged && r > 0 { f64::NAN } else { *v };
                    writeln!(rounds, "{guess},{payload},{law},{},{v}", r + 1).unwrap();
                }
            }
        }
    }
    fs::write(d.join("trials.csv"), trials).unwrap();
    fs::write(d.join("rounds.csv"), rounds).unwrap();
}

#[test]
fn renders_bad_prior_and_names_bad_rows() {
    let dir = scratch("bad-prior");
    write_bad_prior(&dir);
    let written = plot_all(&dir).unwrap();
    assert_eq!(written, vec![dir.join("bad-prior/bad_prior.png"), dir.join("bad-prior/bad_prior.svg")]);
    check_png(&written[0]);
    check_svg(&written[1], &["natural", "composite-natural", "indirect-initial", "Sphere", "Ellipsoid1", "far"]);
    // A negative RMS is refused, naming the file, line and column.
    let path = dir.join("bad-prior/rounds.csv");
    let text = fs::read_to_string(&path).unwrap().replacen(",natural,2,", ",natural,2,-", 1);
    fs::write(&path, text).unwrap();
    let e = plot_all(&dir).unwrap_err().to_string();
    assert!(e.contains("rounds.csv line 3") && e.contains("rms_deg"), "{e}");
}
