//! Summary statistics of finished experiments, and the paper's claims
//! checked against them (the tables of `summary.md`).

use crate::ExperimentError;
use crate::error::io;
use crate::results::{ResultsError, Summary, read_extended_trials, read_rounds, read_trials, summarize};
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// One row of `trials.csv`, as the shared reader gives it
/// ([`crate::results::read_trials`]).
pub use crate::results::Trial as TrialRow;

/// One row of `rounds.csv` ([`crate::results::read_rounds`]).
pub use crate::results::Round as RoundRow;

/// One row of the `trials.csv` of a friction experiment, with the extra
/// columns ([`crate::results::read_extended_trials`]).
pub use crate::results::ExtendedTrial as FrictionRow;

/// Mean, standard deviation, median and percentiles of a sample: the
/// statistics the figures draw ([`crate::results::Summary`]).
pub type Stats = Summary;

/// The [`Stats`] of `xs` (all zero for an empty sample).
pub fn stats(xs: &[f64]) -> Stats {
    summarize(xs).unwrap_or(Summary::EMPTY)
}

/// Reads a results file through the shared reader; a file with a header
/// but no rows yet (a sweep that has only started) gives no rows.
fn rows_of<T>(read: Result<Vec<T>, ResultsError>) -> Result<Vec<T>, ExperimentError> {
    match read {
        Ok(rows) => Ok(rows),
        Err(ResultsError::Empty { .. }) => Ok(Vec::new()),
        Err(e) => Err(e.into()),
    }
}

/// The paper's order of the laws, then any others alphabetically.
fn law_order(law: &str) -> (usize, String) {
    let k = ["no-adaptation", "euclidean", "const-pullback", "natural", "natural-exact-inverse", "natural-retraction"]
        .iter()
        .position(|l| *l == law)
        .unwrap_or(9);
    (k, law.to_string())
}

/// Statistics of one group of trials.
#[derive(Clone, Debug, PartialEq)]
pub struct Group {
    /// Law.
    pub law: String,
    /// Case label (payload, or empty).
    pub case: String,
    /// Noise level.
    pub sigma: f64,
    /// `1/gamma`.
    pub inv_gamma: f64,
    /// RMS statistics over trials that did not diverge.
    pub rms: Stats,
    /// Last-round RMS statistics over trials that did not diverge.
    pub rms_last: Stats,
    /// Mean fraction of time inconsistent (all trials).
    pub frac_inconsistent: f64,
    /// Largest fraction of time inconsistent.
    pub max_frac_inconsistent: f64,
    /// Trials stopped early.
    pub diverged: usize,
    /// Trials.
    pub trials: usize,
    /// Mean link redraws per draw.
    pub redraws: f64,
}

/// Groups trials by (law, case, sigma, 1/gamma) and computes their statistics,
/// in a stable order.
pub fn groups(rows: &[TrialRow]) -> Vec<Group> {
    // Key: (law order, case, sigma bits, 1/gamma bits).
    type Key = ((usize, String), String, u64, u64);
    let mut map: BTreeMap<Key, Vec<&TrialRow>> = BTreeMap::new();
    for r in rows {
        map.entry((law_order(r.law.key()), r.case.clone(), r.sigma.to_bits(), r.inv_gamma.to_bits()))
            .or_default()
            .push(r);
    }
    let mut out: Vec<Group> = map
        .into_iter()
        .map(|((law, case, s, g), rs)| {
            let ok: Vec<&&TrialRow> = rs.iter().filter(|r| !r.diverged).collect();
            Group {
                law: law.1,
                case,
                sigma: f64::from_bits(s),
                inv_gamma: f64::from_bits(g),
                rms: stats(&ok.iter().map(|r| r.rms_deg).collect::<Vec<_>>()),
                rms_last: stats(&ok.iter().map(|r| r.rms_last_round_deg).collect::<Vec<_>>()),
                frac_inconsistent: rs.iter().map(|r| r.frac_inconsistent).sum::<f64>() / rs.len() as f64,
                max_frac_inconsistent: rs.iter().map(|r| r.frac_inconsistent).fold(0.0, f64::max),
                diverged: rs.len() - ok.len(),
                trials: rs.len(),
                redraws: rs.iter().map(|r| r.redraws as f64).sum::<f64>() / rs.len() as f64,
            }
        })
        .collect();
    out.sort_by(|a, b| {
        (a.case.as_str(), a.sigma, law_order(&a.law), a.inv_gamma)
            .partial_cmp(&(b.case.as_str(), b.sigma, law_order(&b.law), b.inv_gamma))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

/// A claim of the paper (or one of ours), and whether our numbers support it.
#[derive(Clone, Debug, PartialEq)]
pub struct Claim {
    /// Where it is made.
    pub source: &'static str,
    /// The claim, in our words.
    pub text: &'static str,
    /// `Some(true)` holds, `Some(false)` does not hold, `None` not checkable
    /// (missing data).
    pub holds: Option<bool>,
    /// The numbers behind the verdict.
    pub evidence: String,
}

fn mean_rms(gs: &[Group], law: &str, pick: impl Fn(&Group) -> bool) -> Option<f64> {
    gs.iter().find(|g| g.law == law && pick(g)).filter(|g| g.rms.n > 0).map(|g| g.rms.mean)
}

/// Claims about Figure 1 (sec. V-A).
pub fn fig1_claims(gs: &[Group]) -> Vec<Claim> {
    let mut sigmas: Vec<f64> = gs.iter().map(|g| g.sigma).collect();
    sigmas.sort_by(f64::total_cmp);
    sigmas.dedup();
    let mut ok = !sigmas.is_empty();
    let mut ev = String::new();
    for &s in &sigmas {
        let at = |l: &str| mean_rms(gs, l, |g| g.sigma == s);
        match (at("natural"), at("const-pullback"), at("euclidean"), at("no-adaptation")) {
            (Some(n), Some(c), Some(e), Some(z)) => {
                let holds = n.max(c) < e.min(z);
                ok &= holds;
                let _ = write!(
                    ev,
                    "sigma {s}: natural {n:.3}, const. pullback {c:.3}, Euclidean {e:.3}, none {z:.3}{}; ",
                    if holds { "" } else { " (fails)" }
                );
            }
            _ => ok = false,
        }
    }
    let eu: Vec<&Group> = gs.iter().filter(|g| g.law == "euclidean").collect();
    let eu_mean =
        if eu.is_empty() { None } else { Some(eu.iter().map(|g| g.frac_inconsistent).sum::<f64>() / eu.len() as f64) };
    let eu_min = eu.iter().map(|g| g.frac_inconsistent).fold(f64::INFINITY, f64::min);
    let geo_max = gs
        .iter()
        .filter(|g| g.law == "natural" || g.law == "const-pullback")
        .map(|g| g.max_frac_inconsistent)
        .fold(0.0, f64::max);
    let nat_better = sigmas.iter().filter(|&&s| {
        matches!((mean_rms(gs, "natural", |g| g.sigma == s), mean_rms(gs, "const-pullback", |g| g.sigma == s)), (Some(n), Some(c)) if n < c)
    }).count();
    vec![
        Claim {
            source: "sec. V-A, Fig. 1",
            text: "Natural and Const. pullback track better (lower mean RMS) than Euclidean and No-adaptation at every noise level",
            holds: (!sigmas.is_empty()).then_some(ok),
            evidence: ev.trim_end_matches("; ").to_string(),
        },
        Claim {
            source: "sec. V-A",
            text: "Euclidean estimates are physically inconsistent for over 90 % of the operation time",
            holds: eu_mean.map(|m| m > 0.9),
            evidence: eu_mean.map_or("no Euclidean trials".into(), |m| {
                format!("mean {:.1} % over noise levels, lowest level {:.1} %", 100.0 * m, 100.0 * eu_min)
            }),
        },
        Claim {
            source: "sec. V-A",
            text: "Natural and Const. pullback estimates are always physically consistent",
            holds: gs.iter().any(|g| g.law == "natural" || g.law == "const-pullback").then_some(geo_max == 0.0),
            evidence: format!("largest fraction of time inconsistent in any trial: {:.3} %", 100.0 * geo_max),
        },
        Claim {
            source: "ours",
            text: "Natural has a lower mean RMS than Const. pullback",
            holds: (!sigmas.is_empty()).then_some(nat_better == sigmas.len()),
            evidence: format!("at {nat_better} of {} noise levels", sigmas.len()),
        },
    ]
}

fn round_means(rounds: &[RoundRow], law: &str, case: &str) -> BTreeMap<usize, f64> {
    let mut acc: BTreeMap<usize, (f64, usize)> = BTreeMap::new();
    for r in rounds.iter().filter(|r| r.law.key() == law && r.case == case) {
        let e = acc.entry(r.round as usize).or_default();
        e.0 += r.rms_deg;
        e.1 += 1;
    }
    acc.into_iter().map(|(k, (s, n))| (k, s / n as f64)).collect()
}

/// Claims about Figure 2.
pub fn fig2_claims(rounds: &[RoundRow]) -> Vec<Claim> {
    let nat = round_means(rounds, "natural", "");
    let cp = round_means(rounds, "const-pullback", "");
    let eu = round_means(rounds, "euclidean", "");
    let none = round_means(rounds, "no-adaptation", "");
    let later: Vec<usize> = eu.keys().copied().filter(|&k| k > 1).collect();
    let beats = |m: &BTreeMap<usize, f64>| {
        later.iter().filter(|k| matches!((m.get(k), eu.get(k)), (Some(a), Some(b)) if a < b)).count()
    };
    let (bn, bc) = (beats(&nat), beats(&cp));
    let none_min = none.values().copied().fold(f64::INFINITY, f64::min);
    vec![
        Claim {
            source: "sec. V-A, Fig. 2",
            text: "After the first round, Natural and Const. pullback keep a lower error than Euclidean in every round",
            holds: (!later.is_empty()).then_some(bn == later.len() && bc == later.len()),
            evidence: format!("Natural lower in {bn} of {} later rounds, Const. pullback in {bc}", later.len()),
        },
        Claim {
            source: "Fig. 2 caption",
            text: "No-adaptation exceeds 7 deg RMS in every round",
            holds: (!none.is_empty()).then_some(none_min > 7.0),
            evidence: format!("smallest per-round mean {none_min:.2} deg"),
        },
    ]
}

/// Claims about Figure 3 (sec. V-B).
pub fn fig3_claims(rounds: &[RoundRow]) -> Vec<Claim> {
    let laws = ["no-adaptation", "euclidean", "const-pullback", "natural"];
    // Per law: mean RMS over rounds, and RMS of the last round.
    type PerLaw<'a> = BTreeMap<&'a str, f64>;
    let summary = |case: &str| -> Option<(PerLaw<'_>, PerLaw<'_>)> {
        let mut all = BTreeMap::new();
        let mut last = BTreeMap::new();
        for l in laws {
            let m = round_means(rounds, l, case);
            if m.is_empty() {
                return None;
            }
            all.insert(l, m.values().sum::<f64>() / m.len() as f64);
            last.insert(l, *m.values().last().unwrap());
        }
        Some((all, last))
    };
    let best = |m: &BTreeMap<&str, f64>| {
        m.iter().min_by(|a, b| a.1.total_cmp(b.1)).map(|(l, _)| l.to_string()).unwrap_or_default()
    };
    let mut claims = Vec::new();
    let mut ev = String::new();
    let mut ok = true;
    let mut any = false;
    for case in ["Sphere", "Ellipsoid2"] {
        if let Some((all, last)) = summary(case) {
            any = true;
            let holds = best(&all) == "natural" && best(&last) == "natural";
            ok &= holds;
            let _ = write!(
                ev,
                "{case}: lowest mean over rounds {} ({:.3} deg natural), lowest last round {}; ",
                best(&all),
                all["natural"],
                best(&last)
            );
        }
    }
    claims.push(Claim {
        source: "sec. V-B, Fig. 3",
        text: "For Sphere and Ellipsoid2, Natural has the best transient (mean over rounds) and the best final error",
        holds: any.then_some(ok),
        evidence: ev.trim_end_matches("; ").to_string(),
    });
    if let Some((all, last)) = summary("Ellipsoid1") {
        claims.push(Claim {
            source: "sec. V-B",
            text: "For Ellipsoid1 (pipe-shaped, far from the sphere guess) Natural does not converge better than the others",
            holds: Some(best(&last) != "natural"),
            evidence: format!(
                "lowest last-round error: {} ({:.3} deg; Natural {:.3}, Const. pullback {:.3}); lowest mean over rounds: {}",
                best(&last),
                last[best(&last).as_str()],
                last["natural"],
                last["const-pullback"],
                best(&all)
            ),
        });
    }
    let none = round_means(rounds, "no-adaptation", "Ellipsoid2");
    let none_min = none.values().copied().fold(f64::INFINITY, f64::min);
    claims.push(Claim {
        source: "Fig. 3 caption",
        text: "With Ellipsoid2, No-adaptation's mean RMS exceeds 70 deg in every round",
        holds: (!none.is_empty()).then_some(none_min > 70.0),
        evidence: format!("smallest per-round RMS {none_min:.2} deg"),
    });
    claims
}

/// Our claims about the gain study.
pub fn gains_claims(gs: &[Group], paper_gain: impl Fn(&str) -> f64) -> Vec<Claim> {
    let mut ev = String::new();
    let mut ok = true;
    let mut any = false;
    let mut sigmas: Vec<f64> = gs.iter().map(|g| g.sigma).collect();
    sigmas.sort_by(f64::total_cmp);
    sigmas.dedup();
    for &s in &sigmas {
        for law in ["euclidean", "const-pullback", "natural", "natural-exact-inverse", "natural-retraction"] {
            let cands: Vec<&Group> =
                gs.iter().filter(|g| g.law == law && g.sigma == s && g.diverged == 0 && g.rms.n > 0).collect();
            let Some(best) = cands.iter().min_by(|a, b| a.rms.mean.total_cmp(&b.rms.mean)) else { continue };
            any = true;
            let ratio = best.inv_gamma / paper_gain(law);
            let close = (0.3..=3.5).contains(&ratio);
            ok &= close;
            let _ = write!(
                ev,
                "sigma {s} {law}: best 1/gamma {:.3e} ({ratio:.2} x paper, {:.3} deg); ",
                best.inv_gamma, best.rms.mean
            );
        }
    }
    vec![Claim {
        source: "ours",
        text: "Each law's paper gain is within a factor of about 3 of its best gain on the grid (among gains with no diverged trial)",
        holds: any.then_some(ok),
        evidence: ev.trim_end_matches("; ").to_string(),
    }]
}

fn verdict(h: Option<bool>) -> &'static str {
    match h {
        Some(true) => "holds",
        Some(false) => "does not hold",
        None => "not checked (no data)",
    }
}

fn fmt_stats(s: &Stats) -> String {
    if s.n == 0 { "- | - | -".into() } else { format!("{:.3} | {:.3} | {:.3}", s.mean, s.std, s.median) }
}

/// The three claims of sec. V-A checked on one robot's Figure 1 (the
/// cross-robot table of `summary.md` and `docs/results.md`):
/// C1 Natural and Const. pullback below Euclidean (mean RMS) at every
/// sigma; C2 Euclidean inconsistent over 90 % of the time (mean over noise
/// levels); C3 Natural and Const. pullback never inconsistent.
#[derive(Clone, Debug, PartialEq)]
pub struct RobotClaims {
    /// The robot (its URDF file name without extension).
    pub robot: String,
    /// Draws per noise level and law (the smallest group).
    pub draws: usize,
    /// C1, C2, C3: whether each holds (`None`: no data) and the numbers.
    pub claims: [(Option<bool>, String); 3],
}

/// Checks C1-C3 (see [`RobotClaims`]) on the groups of a Figure 1 run.
pub fn robot_claims(robot: &str, gs: &[Group]) -> RobotClaims {
    let mut sigmas: Vec<f64> = gs.iter().map(|g| g.sigma).collect();
    sigmas.sort_by(f64::total_cmp);
    sigmas.dedup();
    // C1: the ratio Euclidean / max(Natural, Const. pullback) at each sigma.
    let ratios: Vec<Option<(f64, f64)>> = sigmas
        .iter()
        .map(|&s| {
            let at = |l: &str| mean_rms(gs, l, |g| g.sigma == s);
            match (at("natural"), at("const-pullback"), at("euclidean")) {
                (Some(n), Some(c), Some(e)) => Some((s, e / n.max(c))),
                _ => None,
            }
        })
        .collect();
    let c1 = if sigmas.is_empty() || ratios.iter().any(Option::is_none) {
        (None, "no data".to_string())
    } else {
        let r: Vec<(f64, f64)> = ratios.into_iter().flatten().collect();
        let lo = r.iter().copied().min_by(|a, b| a.1.total_cmp(&b.1)).expect("non-empty");
        let hi = r.iter().copied().max_by(|a, b| a.1.total_cmp(&b.1)).expect("non-empty");
        let fails: Vec<String> = r.iter().filter(|x| x.1 <= 1.0).map(|x| format!("{}", x.0)).collect();
        (
            Some(fails.is_empty()),
            format!(
                "Euclidean / worse of the two: {:.2} (sigma {}) to {:.2} (sigma {}){}",
                lo.1,
                lo.0,
                hi.1,
                hi.0,
                if fails.is_empty() { String::new() } else { format!("; fails at sigma {}", fails.join(", ")) }
            ),
        )
    };
    let eu: Vec<&Group> = gs.iter().filter(|g| g.law == "euclidean").collect();
    let c2 = if eu.is_empty() {
        (None, "no Euclidean trials".to_string())
    } else {
        let mean = eu.iter().map(|g| g.frac_inconsistent).sum::<f64>() / eu.len() as f64;
        let lo = eu.iter().map(|g| g.frac_inconsistent).fold(f64::INFINITY, f64::min);
        let hi = eu.iter().map(|g| g.frac_inconsistent).fold(0.0, f64::max);
        (Some(mean > 0.9), format!("mean {:.1} %, by sigma {:.1} to {:.1} %", 100.0 * mean, 100.0 * lo, 100.0 * hi))
    };
    let geo: Vec<&Group> = gs.iter().filter(|g| g.law == "natural" || g.law == "const-pullback").collect();
    let c3 = if geo.is_empty() {
        (None, "no trials".to_string())
    } else {
        let worst = geo.iter().map(|g| g.max_frac_inconsistent).fold(0.0, f64::max);
        let trials: usize = geo.iter().map(|g| g.trials).sum();
        (
            Some(worst == 0.0),
            format!("largest fraction of time inconsistent {:.3} % over {trials} trials", 100.0 * worst),
        )
    };
    RobotClaims {
        robot: robot.to_string(),
        draws: gs.iter().map(|g| g.trials).min().unwrap_or(0),
        claims: [c1, c2, c3],
    }
}

/// The cross-robot table of claims C1-C3 as Markdown.
pub fn robots_table(rows: &[RobotClaims]) -> String {
    let mut s = String::from(
        "| robot | draws | C1: Natural, Const. pullback below Euclidean at every sigma | C2: Euclidean inconsistent > 90 % of the time | C3: Natural, Const. pullback never inconsistent |\n|---|---|---|---|---|\n",
    );
    for r in rows {
        let cell = |(h, e): &(Option<bool>, String)| format!("**{}**: {}", verdict(*h), e.replace('|', "/"));
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            r.robot,
            r.draws,
            cell(&r.claims[0]),
            cell(&r.claims[1]),
            cell(&r.claims[2])
        );
    }
    s
}

/// The robot of a finished Figure 1 folder: the file name (without
/// extension) of the `robot` its `experiment.toml` records.
fn robot_of(fig1: &Path) -> Option<String> {
    let exp = crate::Experiment::from_toml_file(&fig1.join("experiment.toml")).ok()?;
    Path::new(&exp.robot).file_stem().map(|s| s.to_string_lossy().to_string())
}

/// C1-C3 for the Figure 1 run under `out` and for every robot folder
/// `out/<robot>/fig1` (the layout of `sweep --robot`), in that order.
///
/// # Errors
/// Errors of the shared reader for unreadable files.
pub fn cross_robot_claims(out: &Path) -> Result<Vec<RobotClaims>, ExperimentError> {
    let mut dirs = vec![out.join("fig1")];
    if let Ok(entries) = std::fs::read_dir(out) {
        let mut more: Vec<std::path::PathBuf> =
            entries.flatten().map(|e| e.path().join("fig1")).filter(|d| d.join("trials.csv").is_file()).collect();
        more.sort();
        dirs.extend(more);
    }
    let mut rows = Vec::new();
    for dir in dirs {
        let path = dir.join("trials.csv");
        if !path.is_file() {
            continue;
        }
        let trials = rows_of(read_trials(&path))?;
        if trials.is_empty() {
            continue;
        }
        let robot = robot_of(&dir).unwrap_or_else(|| dir.display().to_string());
        rows.push(robot_claims(&robot, &groups(&trials)));
    }
    Ok(rows)
}

/// Writes the tables of one experiment's groups as Markdown.
pub fn groups_table(gs: &[Group]) -> String {
    let mut s = String::from(
        "| case | sigma | law | 1/gamma | trials | diverged | RMS mean | std | median (deg) | last round mean (deg) | inconsistent (% time) | link redraws per draw |\n|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for g in gs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {:.3e} | {} | {} | {} | {} | {:.1} | {:.1} |",
            if g.case.is_empty() { "-" } else { &g.case },
            g.sigma,
            g.law,
            g.inv_gamma,
            g.trials,
            g.diverged,
            fmt_stats(&g.rms),
            if g.rms_last.n == 0 { "-".into() } else { format!("{:.3}", g.rms_last.mean) },
            100.0 * g.frac_inconsistent,
            g.redraws
        );
    }
    s
}

/// Writes claims as a Markdown table.
pub fn claims_table(claims: &[Claim]) -> String {
    let mut s = String::from("| source | claim | verdict | our numbers |\n|---|---|---|---|\n");
    for c in claims {
        let _ =
            writeln!(s, "| {} | {} | **{}** | {} |", c.source, c.text, verdict(c.holds), c.evidence.replace('|', "/"));
    }
    s
}

/// Per-round mean RMS per law (for fig2 and fig3), as a Markdown table.
pub fn rounds_table(rounds: &[RoundRow], case: &str) -> String {
    let laws = ["no-adaptation", "euclidean", "const-pullback", "natural"];
    let means: Vec<BTreeMap<usize, f64>> = laws.iter().map(|l| round_means(rounds, l, case)).collect();
    let mut amps: BTreeMap<usize, f64> = BTreeMap::new();
    for r in rounds.iter().filter(|r| r.case == case) {
        amps.insert(r.round as usize, r.amplitude);
    }
    let mut s = String::from(
        "| round | amplitude (rad) | No-adaptation | Euclidean | Const. pullback | Natural |\n|---|---|---|---|---|---|\n",
    );
    for (round, amp) in amps {
        let cells: Vec<String> =
            means.iter().map(|m| m.get(&round).map_or("-".into(), |v| format!("{v:.3}"))).collect();
        let _ = writeln!(s, "| {round} | {amp} | {} |", cells.join(" | "));
    }
    s
}

/// The Markdown summary of every experiment folder present under `out`.
///
/// # Errors
/// [`ExperimentError::Csv`] or I/O errors for unreadable files.
pub fn summary_markdown(out: &Path) -> Result<String, ExperimentError> {
    let mut s = String::from(
        "# Reproduction summary\n\nGenerated by `cargo xtask reproduce` from the CSV files next to this file. RMS statistics are over trials that did not diverge; the fraction of time inconsistent is over all trials. Paper: Lee, Wensing and Park, ICRA 2018, sec. V.\n\n",
    );
    let mut claims = Vec::new();
    let exp_dirs = ["fig1", "fig2", "fig3", "gains"];
    for name in exp_dirs {
        let dir = out.join(name);
        let trials_path = dir.join("trials.csv");
        if !trials_path.exists() {
            continue;
        }
        let trials = rows_of(read_trials(&trials_path))?;
        if trials.is_empty() {
            continue;
        }
        let gs = groups(&trials);
        let _ = writeln!(s, "## {name}\n\n{}", groups_table(&gs));
        let rounds_path = dir.join("rounds.csv");
        let rounds = if rounds_path.exists() { rows_of(read_rounds(&rounds_path))? } else { Vec::new() };
        match name {
            "fig1" => claims.extend(fig1_claims(&gs)),
            "fig2" => {
                let _ = writeln!(s, "Per-round mean RMS (deg):\n\n{}", rounds_table(&rounds, ""));
                claims.extend(fig2_claims(&rounds));
            }
            "fig3" => {
                for case in ["Sphere", "Ellipsoid1", "Ellipsoid2"] {
                    let _ = writeln!(s, "Per-round RMS (deg), {case}:\n\n{}", rounds_table(&rounds, case));
                }
                claims.extend(fig3_claims(&rounds));
            }
            "gains" => claims.extend(gains_claims(&gs, |l| {
                nac_control::AdaptationLaw::from_name(l).map_or(1.0, |l| l.paper_inv_gamma())
            })),
            _ => {}
        }
        let timing = dir.join("timing.csv");
        if timing.exists() {
            let text = std::fs::read_to_string(&timing).map_err(io(&timing))?;
            let total: f64 = text.lines().skip(1).filter_map(|l| l.split(',').nth(1)?.parse::<f64>().ok()).sum();
            let _ = writeln!(s, "Wall time summed over trials (each on one worker thread): {total:.1} s.\n");
        }
    }
    let friction = friction_section(out)?;
    if !friction.0.is_empty() {
        s += &friction.0;
        claims.extend(friction.1);
    }
    s += &bad_prior_section(out)?;
    let _ = writeln!(s, "## The paper's claims, checked\n\n{}", claims_table(&claims));
    let robots = cross_robot_claims(out)?;
    if !robots.is_empty() {
        let _ = writeln!(
            s,
            "## Across robots: the claims of sec. V-A on each arm's Figure 1\n\nEach robot's own `fig1` (this folder's, and `<robot>/fig1` written by `sweep --robot`); the trajectory of other robots is fitted to their joint limits (see `nac_experiments::robots`).\n\n{}",
            robots_table(&robots)
        );
    }
    Ok(s)
}

/// Statistics of friction trials grouped by case, sigma, law and joint mode.
struct FrictionGroup {
    case: String,
    sigma: f64,
    law: String,
    mode: String,
    trials: usize,
    diverged: usize,
    rms: Stats,
    rms_last: Stats,
    inconsistent: f64,
    min_joint: Option<f64>,
    saturated: f64,
}

fn friction_groups(rows: &[FrictionRow]) -> Vec<FrictionGroup> {
    type Key = (String, u64, (usize, String), String);
    let mut map: BTreeMap<Key, Vec<&FrictionRow>> = BTreeMap::new();
    for r in rows {
        let t = &r.trial;
        map.entry((t.case.clone(), t.sigma.to_bits(), law_order(t.law.key()), r.joint_params.clone()))
            .or_default()
            .push(r);
    }
    let mut out: Vec<FrictionGroup> = map
        .into_iter()
        .map(|((case, s, law, mode), rs)| {
            let ok: Vec<&&FrictionRow> = rs.iter().filter(|r| !r.trial.diverged).collect();
            FrictionGroup {
                case,
                sigma: f64::from_bits(s),
                law: law.1,
                mode,
                trials: rs.len(),
                diverged: rs.len() - ok.len(),
                rms: stats(&ok.iter().map(|r| r.trial.rms_deg).collect::<Vec<_>>()),
                rms_last: stats(&ok.iter().map(|r| r.trial.rms_last_round_deg).collect::<Vec<_>>()),
                inconsistent: rs.iter().map(|r| r.trial.frac_inconsistent).sum::<f64>() / rs.len() as f64,
                min_joint: rs.iter().filter_map(|r| r.min_joint_param).reduce(f64::min),
                saturated: rs.iter().map(|r| r.saturated_frac).sum::<f64>() / rs.len() as f64,
            }
        })
        .collect();
    // Cases in the order they were run (numeric where they are numbers).
    out.sort_by(|a, b| {
        let num = |c: &str| c.split_whitespace().find_map(|w| w.trim_start_matches('x').parse::<f64>().ok());
        (num(&a.case), a.sigma, law_order(&a.law), a.mode.clone())
            .partial_cmp(&(num(&b.case), b.sigma, law_order(&b.law), b.mode.clone()))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    out
}

fn friction_table(gs: &[FrictionGroup]) -> String {
    let mut s = String::from(
        "| case | sigma | law | joint params | trials | diverged | RMS mean | std | median (deg) | last round mean (deg) | inconsistent (% time) | smallest joint parameter | saturated (% ticks) |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for g in gs {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {} | {} | {:.1} | {} | {:.1} |",
            if g.case.is_empty() { "-" } else { &g.case },
            g.sigma,
            g.law,
            g.mode,
            g.trials,
            g.diverged,
            fmt_stats(&g.rms),
            if g.rms_last.n == 0 { "-".into() } else { format!("{:.3}", g.rms_last.mean) },
            100.0 * g.inconsistent,
            g.min_joint.map_or("-".into(), |m| format!("{m:.3e}")),
            100.0 * g.saturated
        );
    }
    s
}

fn mean_of(gs: &[FrictionGroup], law: &str, mode: &str, pick: impl Fn(&FrictionGroup) -> bool) -> Option<f64> {
    gs.iter().find(|g| g.law == law && g.mode == mode && pick(g)).filter(|g| g.rms.n > 0).map(|g| g.rms.mean)
}

/// Claims about the friction experiments (ours, issue 8).
fn friction_claims(main: &[FrictionGroup], gains: &[FrictionGroup], all: &[FrictionRow]) -> Vec<Claim> {
    let mut claims = Vec::new();
    let mut sigmas: Vec<f64> = main.iter().map(|g| g.sigma).collect();
    sigmas.dedup();
    for (mode, text) in [
        ("adapted", "Links and joint parameters adapted: Natural below Euclidean and Const. pullback at every sigma"),
        ("none", "Links only, friction uncompensated: Natural below Euclidean and Const. pullback at every sigma"),
    ] {
        let mut holds = Some(!sigmas.is_empty());
        let mut ev = Vec::new();
        for &s in &sigmas {
            let at = |law| mean_of(main, law, mode, |g| g.sigma == s);
            match (at("natural"), at("euclidean"), at("const-pullback")) {
                (Some(n), Some(e), Some(c)) => {
                    holds = holds.map(|h| h && n < e && n < c);
                    ev.push(format!("sigma {s}: {n:.2} vs {e:.2} / {c:.2}"));
                }
                _ => {
                    holds = None;
                    ev.push(format!("sigma {s}: a law is missing or all its trials diverged"));
                }
            }
        }
        claims.push(Claim { source: "friction (ours)", text, holds, evidence: ev.join("; ") });
    }
    // Positivity of the joint parameters: the retraction in every trial, the
    // Euler step (which can overshoot once a run has blown up) in trials
    // that completed.
    let min_of = |law: &str, completed_only: bool| {
        all.iter()
            .filter(|r| r.trial.law.key() == law && !(completed_only && r.trial.diverged))
            .filter_map(|r| r.min_joint_param)
            .reduce(f64::min)
    };
    let (retr, euler, e) = (min_of("natural-retraction", false), min_of("natural", true), min_of("euclidean", false));
    let fmt = |v: Option<f64>| v.map_or("-".into(), |v| format!("{v:.3e}"));
    claims.push(Claim {
        source: "friction (ours)",
        text: "The natural law keeps every adapted joint parameter positive (retraction step: in every trial; \
               Euler step: in every completed trial); the Euclidean law does not always",
        holds: match (retr, euler, e) {
            (Some(r), Some(n), Some(e)) => Some(r > 0.0 && n > 0.0 && e < 0.0),
            _ => None,
        },
        evidence: format!(
            "smallest adapted joint parameter: natural (retraction) {}, natural (Euler, completed trials) {}, \
             Euclidean {}",
            fmt(retr),
            fmt(euler),
            fmt(e)
        ),
    });
    // One gain for links and joints.
    if !gains.is_empty() {
        let mult = |g: &FrictionGroup| {
            g.case.split_whitespace().find_map(|w| w.trim_start_matches('x').parse::<f64>().ok()).unwrap_or(1.0)
        };
        let mut ev = Vec::new();
        let mut ratios = Vec::new();
        for law in ["euclidean", "const-pullback", "natural"] {
            let at_one = gains.iter().find(|g| g.law == law && mult(g) == 1.0 && g.rms.n > 0).map(|g| g.rms.mean);
            let best = gains
                .iter()
                .filter(|g| g.law == law && g.rms.n > 0 && g.diverged == 0)
                .map(|g| (g.rms.mean, mult(g)))
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let (Some(one), Some((b, m))) = (at_one, best) {
                ratios.push((law, one / b));
                ev.push(format!("{law}: {one:.2} at x1, best {b:.2} at x{m}"));
            }
        }
        let r = |l: &str| ratios.iter().find(|(law, _)| *law == l).map(|(_, r)| *r);
        claims.push(Claim {
            source: "friction (ours)",
            text: "One gain serves links and joints for the natural law (its single gain within 1.5x of its best joint \
                   gain), while the Euclidean law needs a separate, larger joint gain (its single gain more than \
                   1.5x worse than its best)",
            holds: match (r("natural"), r("euclidean")) {
                (Some(n), Some(e)) => Some(n <= 1.5 && e > 1.5),
                _ => None,
            },
            evidence: ev.join("; "),
        });
    }
    claims
}

/// The Markdown sections of the friction experiments present under `out`,
/// and their claims.
fn friction_section(out: &Path) -> Result<(String, Vec<Claim>), ExperimentError> {
    let mut s = String::new();
    let mut main = Vec::new();
    let mut gains = Vec::new();
    let mut all = Vec::new();
    for name in ["friction", "friction-noise", "friction-delay", "friction-gains"] {
        let path = out.join(name).join("trials.csv");
        if !path.exists() {
            continue;
        }
        let rows = rows_of(read_extended_trials(&path))?;
        let gs = friction_groups(&rows);
        let _ = writeln!(s, "## {name}\n\n{}", friction_table(&gs));
        match name {
            "friction" => main = gs,
            "friction-gains" => gains = gs,
            _ => {}
        }
        all.extend(rows);
    }
    if s.is_empty() {
        return Ok((s, Vec::new()));
    }
    Ok((s, friction_claims(&main, &gains, &all)))
}

/// The `bad-prior` section: the guesses' distances, the RMS per round of
/// every scheme, convergence and consistency, and the Ellipsoid1 comparison.
/// Empty if the experiment has not been run.
///
/// # Errors
/// A malformed CSV file.
pub fn bad_prior_section(out: &Path) -> Result<String, ExperimentError> {
    use crate::results::{read_bad_prior_rounds, read_bad_prior_trials};
    let dir = out.join("bad-prior");
    let trials_path = dir.join("trials.csv");
    if !trials_path.exists() {
        return Ok(String::new());
    }
    let trials = rows_of(read_bad_prior_trials(&trials_path))?;
    let rounds = rows_of(read_bad_prior_rounds(&dir.join("rounds.csv")))?;
    let mut s = String::from(
        "## bad-prior\n\nThe setting of Fig. 3 (last link adapted, the three 3 kg payloads as truths) from wrong guesses of the load. Distance of a guess from a truth, on the last link's pseudo-inertia: the affine-invariant distance `d = |log(P^-1/2 P* P^-1/2)|_F` and the log-det divergence `D(P* || P)`. A trial converges at the first round from which every round's RMS is within 10 % of the last round's. `inconsistent` counts the control ticks with a physically inconsistent estimate.\n\n",
    );
    let order = |v: &mut Vec<String>, x: &str| {
        if !v.iter().any(|y| y == x) {
            v.push(x.to_string());
        }
    };
    let (mut guesses, mut payloads, mut laws) = (Vec::new(), Vec::new(), Vec::new());
    for t in &trials {
        order(&mut guesses, &t.guess);
        order(&mut payloads, &t.payload);
        order(&mut laws, &t.law);
    }
    let find = |g: &str, p: &str, l: &str| trials.iter().find(|t| t.guess == g && t.payload == p && t.law == l);
    let round_of = |g: &str, p: &str, l: &str, r: u32| {
        rounds.iter().find(|x| x.guess == g && x.payload == p && x.law == l && x.round == r).map(|x| x.rms_deg)
    };
    let n_rounds = rounds.iter().map(|r| r.round).max().unwrap_or(0);
    let shown: Vec<u32> = [1, 2, 5].into_iter().filter(|&r| r < n_rounds).chain(std::iter::once(n_rounds)).collect();
    let f = |x: Option<f64>| {
        x.map_or("-".to_string(), |v| if v.is_finite() { format!("{v:.3}") } else { "diverged".into() })
    };
    // Distances.
    s += "Distance of each guess from each truth (affine-invariant d / divergence D):\n\n| guess |";
    for p in &payloads {
        let _ = write!(s, " {p} |");
    }
    s += "\n|---|";
    s += &"---|".repeat(payloads.len());
    s += "\n";
    for g in &guesses {
        let _ = write!(s, "| {g} |");
        for p in &payloads {
            match trials.iter().find(|t| &t.guess == g && &t.payload == p) {
                Some(t) => {
                    let _ = write!(s, " {:.2} / {:.2} |", t.geodesic, t.divergence);
                }
                None => s += " - |",
            }
        }
        s += "\n";
    }
    s += "\n";
    for p in &payloads {
        let _ = write!(s, "RMS per round (deg), {p}:\n\n| guess | law |");
        for r in &shown {
            let _ = write!(s, " round {r} |");
        }
        s += " converges at round | inconsistent |\n|---|---|";
        s += &"---|".repeat(shown.len() + 2);
        s += "\n";
        for g in &guesses {
            for l in &laws {
                let Some(t) = find(g, p, l) else { continue };
                let _ = write!(s, "| {g} | {l} |");
                for &r in &shown {
                    let _ = write!(s, " {} |", f(round_of(g, p, l, r)));
                }
                let conv = t.converge_round.map_or("-".to_string(), |c| c.to_string());
                let _ = writeln!(s, " {conv} | {} |", t.inconsistent_ticks);
            }
        }
        s += "\n";
    }
    // The paper's question.
    if payloads.iter().any(|p| p == "Ellipsoid1") {
        s += "Ellipsoid1, the case the paper found hardest for the direct natural law: for each guess, the scheme with the lowest RMS in each shown round, and each scheme's last-round RMS on Ellipsoid1 relative to its own on Sphere (1 = no harder than the sphere).\n\n| guess |";
        for r in &shown {
            let _ = write!(s, " best in round {r} |");
        }
        for l in &laws {
            let _ = write!(s, " {l}: E1/Sphere |");
        }
        s += "\n|---|";
        s += &"---|".repeat(shown.len() + laws.len());
        s += "\n";
        for g in &guesses {
            let _ = write!(s, "| {g} |");
            for &r in &shown {
                let best = laws
                    .iter()
                    .filter_map(|l| round_of(g, "Ellipsoid1", l, r).filter(|v| v.is_finite()).map(|v| (l, v)))
                    .min_by(|a, b| a.1.total_cmp(&b.1));
                match best {
                    Some((l, v)) => {
                        let _ = write!(s, " {l} ({v:.3}) |");
                    }
                    None => s += " - |",
                }
            }
            for l in &laws {
                let e1 = find(g, "Ellipsoid1", l).map(|t| t.rms_last);
                let sp = find(g, "Sphere", l).map(|t| t.rms_last);
                match (e1, sp) {
                    (Some(a), Some(b)) if a.is_finite() && b.is_finite() && b > 0.0 => {
                        let _ = write!(s, " {:.2} |", a / b);
                    }
                    _ => s += " - |",
                }
            }
            s += "\n";
        }
        s += "\n";
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn statistics() {
        let s = stats(&[1.0, 2.0, 3.0, 10.0]);
        assert_eq!((s.n, s.mean, s.median), (4, 4.0, 2.5));
        assert!((s.std - ((9.0f64 + 4.0 + 1.0 + 36.0) / 3.0).sqrt()).abs() < 1e-12);
        assert_eq!(stats(&[]).n, 0);
        assert_eq!(stats(&[5.0]).std, 0.0);
    }

    fn row(law: &str, sigma: f64, rms: f64, frac: f64) -> TrialRow {
        TrialRow {
            case: String::new(),
            law: crate::results::Law::from_key(law).unwrap(),
            sigma,
            inv_gamma: 1.0,
            draw: 0,
            rms_deg: rms,
            rms_last_round_deg: rms,
            frac_inconsistent: frac,
            final_divergence: 1.0,
            diverged: false,
            redraws: 0,
            line: 2,
        }
    }

    #[test]
    fn fig1_claims_follow_the_numbers() {
        let good = vec![
            row("no-adaptation", 0.1, 5.0, 0.0),
            row("euclidean", 0.1, 2.0, 0.95),
            row("const-pullback", 0.1, 0.3, 0.0),
            row("natural", 0.1, 0.2, 0.0),
        ];
        let c = fig1_claims(&groups(&good));
        assert_eq!(c.iter().map(|c| c.holds).collect::<Vec<_>>(), vec![Some(true), Some(true), Some(true), Some(true)]);
        let bad = vec![
            row("no-adaptation", 0.1, 5.0, 0.0),
            row("euclidean", 0.1, 0.1, 0.5),
            row("const-pullback", 0.1, 0.3, 0.01),
            row("natural", 0.1, 0.4, 0.0),
        ];
        let c = fig1_claims(&groups(&bad));
        assert_eq!(
            c.iter().map(|c| c.holds).collect::<Vec<_>>(),
            vec![Some(false), Some(false), Some(false), Some(false)]
        );
    }

    #[test]
    fn robot_claims_follow_the_numbers() {
        let mut rows = Vec::new();
        for (sigma, eu) in [(0.1, 1.0), (0.4, 3.0)] {
            rows.push(row("euclidean", sigma, eu, 0.95));
            rows.push(row("const-pullback", sigma, 0.5, 0.0));
            rows.push(row("natural", sigma, 0.4, 0.0));
        }
        let r = robot_claims("arm", &groups(&rows));
        assert_eq!(r.claims.iter().map(|c| c.0).collect::<Vec<_>>(), vec![Some(true); 3]);
        assert!(r.claims[0].1.contains("2.00 (sigma 0.1) to 6.00 (sigma 0.4)"), "{}", r.claims[0].1);
        assert_eq!(r.draws, 1);
        // Euclidean below Const. pullback at one sigma, mostly consistent,
        // and one Natural trial inconsistent for 1 % of its time.
        rows[0] = row("euclidean", 0.1, 0.45, 0.2);
        rows[2] = row("natural", 0.1, 0.4, 0.01);
        let r = robot_claims("arm", &groups(&rows));
        assert_eq!(r.claims.iter().map(|c| c.0).collect::<Vec<_>>(), vec![Some(false); 3]);
        assert!(r.claims[0].1.contains("fails at sigma 0.1"), "{}", r.claims[0].1);
        assert!(r.claims[2].1.contains("1.000 %"), "{}", r.claims[2].1);
        let table = robots_table(&[r]);
        assert_eq!(table.lines().count(), 3);
        assert!(table.contains("| arm | 1 | **does not hold**"), "{table}");
    }

    fn friction_row(law: &str, mode: &str, sigma: f64, case: &str, rms: f64, min: Option<f64>) -> FrictionRow {
        FrictionRow {
            trial: TrialRow { case: case.into(), ..row(law, sigma, rms, 0.0) },
            joint_params: mode.into(),
            joint_inv_gamma: 1.0,
            min_joint_param: min,
            saturated_frac: 0.0,
            noise_deg: 0.0,
            delay_ticks: 0,
        }
    }

    #[test]
    fn friction_claims_follow_the_numbers() {
        let mut rows = Vec::new();
        let laws = [
            ("euclidean", 3.0, 5.0),
            ("const-pullback", 4.0, 20.0),
            ("natural", 2.0, 15.0),
            ("natural-retraction", 2.1, 16.0),
        ];
        for (law, a, n) in laws {
            rows.push(friction_row(law, "adapted", 0.1, "", a, Some(if law == "euclidean" { -0.1 } else { 0.01 })));
            rows.push(friction_row(law, "none", 0.1, "", n, None));
        }
        let gains = vec![
            friction_row("euclidean", "adapted", 0.1, "joint gain x1", 3.0, Some(0.01)),
            friction_row("euclidean", "adapted", 0.1, "joint gain x100", 1.0, Some(0.01)),
            friction_row("natural", "adapted", 0.1, "joint gain x1", 2.0, Some(0.01)),
            friction_row("natural", "adapted", 0.1, "joint gain x100", 1.9, Some(0.01)),
        ];
        let c = friction_claims(&friction_groups(&rows), &friction_groups(&gains), &rows);
        let verdicts: Vec<Option<bool>> = c.iter().map(|c| c.holds).collect();
        // Adapted: natural best; none: natural not best; positivity; one gain.
        assert_eq!(verdicts, vec![Some(true), Some(false), Some(true), Some(true)], "{c:?}");
        assert!(c[3].evidence.contains("natural: 2.00 at x1, best 1.90 at x100"), "{}", c[3].evidence);
    }
}
