//! Fig. 2: per-round tracking error over a sequence of rounds whose desired
//! amplitude varies, from `fig2/rounds.csv` (and `fig2/trials.csv`, if
//! present, to leave out the rounds of diverged trials).

use std::collections::{BTreeMap, HashSet};
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::common::{
    BandPoint, Drawn, Figure, Fonts, LegendEntry, MARKER_PX, Mark, draw_band_series, draw_marks, draw_mesh, err,
    expect_single, fmt_value, font, frame, key, labels_for_height, law_color, law_marker, lin_axis, linear_ticks,
    log_axis, log_bounds_px, mark_rows, marks_height, marks_legend, save,
};
use super::{Law, PlotError};
use nac_experiments::results::{Round, Trial, read_rounds, read_trials};
use nac_experiments::results::{Summary, summarize};

/// Identifies one trial across `trials.csv` and `rounds.csv`.
pub(crate) type TrialKey = (Law, String, u64, u64, u64);

/// The key of a trial: law, case, sigma, 1/gamma, draw.
pub(crate) fn trial_key(law: Law, case: &str, sigma: f64, inv_gamma: f64, draw: u64) -> TrialKey {
    (law, case.to_owned(), key(sigma), key(inv_gamma), draw)
}

/// Reads `dir/trials.csv` if it exists and returns the keys of the
/// diverged trials (empty if the file is absent).
pub(crate) fn diverged_trials(dir: &Path) -> Result<HashSet<TrialKey>, PlotError> {
    let path = dir.join("trials.csv");
    if !path.exists() {
        return Ok(HashSet::new());
    }
    let trials: Vec<Trial> = read_trials(&path)?;
    Ok(trials.iter().filter(|t| t.diverged).map(|t| trial_key(t.law, &t.case, t.sigma, t.inv_gamma, t.draw)).collect())
}

/// Per-round statistics of one law.
pub(crate) struct RoundSeries {
    pub(crate) law: Law,
    /// `(round, summary over draws)`, sorted by round.
    pub(crate) rounds: Vec<(u32, Summary)>,
    /// Number of distinct trials left out because they diverged or hold non-finite errors.
    pub(crate) excluded: usize,
    /// Per round, the number of the left-out trials that diverged in it: at
    /// their first non-finite round, else at the last round they reached.
    pub(crate) diverged_in: Vec<(u32, usize)>,
    /// Number of distinct draws.
    pub(crate) draws: usize,
}

/// Summarises `rounds` per law and round, leaving out whole trials that are
/// in `diverged` or that hold a non-finite round error.
pub(crate) fn round_series(rounds: &[&Round], diverged: &HashSet<TrialKey>) -> Vec<RoundSeries> {
    let mut out = Vec::new();
    for law in Law::ALL {
        let rows: Vec<&&Round> = rounds.iter().filter(|r| r.law == law).collect();
        if rows.is_empty() {
            continue;
        }
        let key_of = |r: &Round| trial_key(r.law, &r.case, r.sigma, r.inv_gamma, r.draw);
        let mut bad: HashSet<TrialKey> = rows.iter().map(|r| key_of(r)).filter(|k| diverged.contains(k)).collect();
        bad.extend(rows.iter().filter(|r| !r.rms_deg.is_finite()).map(|r| key_of(r)));
        let draws: HashSet<TrialKey> = rows.iter().map(|r| key_of(r)).collect();
        let mut by_round: BTreeMap<u32, Vec<f64>> = BTreeMap::new();
        for r in rows.iter().filter(|r| !bad.contains(&key_of(r))) {
            by_round.entry(r.round).or_default().push(r.rms_deg);
        }
        let rounds = by_round.into_iter().filter_map(|(n, v)| summarize(&v).map(|s| (n, s))).collect();
        // The round in which each left-out trial diverged.
        let mut ended: BTreeMap<TrialKey, (Option<u32>, u32)> = BTreeMap::new();
        for r in rows.iter().filter(|r| bad.contains(&key_of(r))) {
            let e = ended.entry(key_of(r)).or_insert((None, r.round));
            if !r.rms_deg.is_finite() {
                e.0 = Some(e.0.map_or(r.round, |n| n.min(r.round)));
            }
            e.1 = e.1.max(r.round);
        }
        let mut diverged_in: BTreeMap<u32, usize> = BTreeMap::new();
        for (first_bad, last) in ended.into_values() {
            *diverged_in.entry(first_bad.unwrap_or(last)).or_default() += 1;
        }
        let diverged_in = diverged_in.into_iter().collect();
        out.push(RoundSeries { law, rounds, excluded: bad.len(), diverged_in, draws: draws.len() });
    }
    out
}

/// The divergence marks of round series, one per law and round.
pub(crate) fn round_marks(series: &[RoundSeries]) -> Vec<Mark> {
    series
        .iter()
        .flat_map(|s| s.diverged_in.iter().map(|&(n, count)| Mark { x: f64::from(n), count, law: s.law }))
        .collect()
}

/// Band points (mean, 10th-90th percentile) of a round series.
pub(crate) fn round_points(series: &RoundSeries) -> Vec<BandPoint> {
    series.rounds.iter().map(|&(n, s)| BandPoint { x: f64::from(n), lo: s.p10, mid: s.mean, hi: s.p90 }).collect()
}

/// Ticks for a round axis with `n` rounds: every round up to 20, fewer beyond.
pub(crate) fn round_ticks(n: u32) -> Vec<f64> {
    if n <= 20 { (1..=n).map(f64::from).collect() } else { linear_ticks(1.0, f64::from(n), 10) }
}

/// Renders `fig2` from `dir/rounds.csv`.
pub(crate) fn render(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let path = dir.join("rounds.csv");
    let rounds = read_rounds(&path)?;
    let diverged = diverged_trials(dir)?;
    for law in Law::ALL {
        let rows = || rounds.iter().filter(move |r| r.law == law);
        let context = format!("law `{}`", law.key());
        expect_single(&path, "inv_gamma", &context, rows().map(|r| r.inv_gamma.to_string()))?;
        expect_single(&path, "sigma", &context, rows().map(|r| r.sigma.to_string()))?;
        expect_single(&path, "case", &context, rows().map(|r| r.case.clone()))?;
    }
    let mut amplitudes: BTreeMap<u32, (f64, f64)> = BTreeMap::new();
    for r in &rounds {
        let e = amplitudes.entry(r.round).or_insert((r.amplitude, r.amplitude));
        *e = (e.0.min(r.amplitude), e.1.max(r.amplitude));
    }
    let mut sigmas: Vec<f64> = rounds.iter().map(|r| r.sigma).collect();
    sigmas.sort_by(f64::total_cmp);
    sigmas.dedup();
    let all: Vec<&Round> = rounds.iter().collect();
    let figure = Fig2 { series: round_series(&all, &diverged), amplitudes, sigmas };
    save(&figure, &dir.join("fig2"))
}

struct Fig2 {
    series: Vec<RoundSeries>,
    /// Per round, the smallest and largest amplitude [rad] over all rows.
    amplitudes: BTreeMap<u32, (f64, f64)>,
    sigmas: Vec<f64>,
}

impl Figure for Fig2 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let fonts = Fonts::SINGLE;
        let marks = round_marks(&self.series);
        let mut legend: Vec<LegendEntry> = self.series.iter().map(|s| LegendEntry::law(s.law, s.excluded)).collect();
        if !marks.is_empty() {
            legend.push(marks_legend());
        }
        let sigma = match self.sigmas.as_slice() {
            [s] => format!(" (σ = {})", fmt_value(*s)),
            _ => String::new(),
        };
        let draws = self.series.iter().map(|s| s.draws).max().unwrap_or(0);
        let excluded = if marks.is_empty() {
            "diverged trials excluded"
        } else {
            "diverged trials excluded and counted (×) in the round they diverged"
        };
        let caption = [
            format!("Lines: mean over {draws} draws; bands: 10th–90th percentile; {excluded}."),
            "Grey bars: amplitude A of the desired joint trajectory in each round.".to_owned(),
        ];
        let title = format!("Fig. 2: RMS error per round, varied amplitudes{sigma}");
        let body = frame(root, fonts, &title, &legend, &caption)?;

        let n = self.amplitudes.keys().next_back().copied().unwrap_or(1);
        let (x0, x1) = (0.4, f64::from(n) + 0.6);
        let height = body.dim_in_pixel().1;
        let (top, bottom) = body.split_vertically(height * 22 / 100);

        // Amplitude strip, aligned with the main chart below.
        let a_max = self.amplitudes.values().map(|a| a.1).fold(0.0, f64::max).max(1e-9);
        // No tick at 0: it would collide with the top label of the chart below.
        let a_ticks = linear_ticks(0.0, a_max, 2).into_iter().filter(|t| *t > 0.0).collect();
        let mut strip = ChartBuilder::on(&top)
            .margin_left(20)
            .margin_right(50)
            .margin_top(10)
            .margin_bottom(14)
            .x_label_area_size(0)
            .y_label_area_size(150)
            .build_cartesian_2d(lin_axis(x0, x1, round_ticks(n)), lin_axis(0.0, a_max * 1.45, a_ticks))
            .map_err(err)?;
        draw_mesh(&mut strip, Fonts { axis: fonts.axis * 0.85, ..fonts }, "", "A [rad]")?;
        let grey = RGBColor(150, 150, 150);
        strip
            .draw_series(self.amplitudes.iter().map(|(&r, &(_, hi))| {
                let x = f64::from(r);
                Rectangle::new([(x - 0.32, 0.0), (x + 0.32, hi)], grey.filled())
            }))
            .map_err(err)?;
        if n <= 20 {
            let style = font(fonts.note).pos(Pos::new(HPos::Center, VPos::Bottom));
            strip
                .draw_series(self.amplitudes.iter().map(|(&r, &(lo, hi))| {
                    let label = if (hi - lo).abs() > 1e-9 {
                        format!("{lo}–{hi}")
                    } else {
                        fmt_value((hi * 1e6).round() / 1e6)
                    };
                    Text::new(label, (f64::from(r), hi * 1.05), style.clone())
                }))
                .map_err(err)?;
        }

        let values: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.rounds.iter().map(|r| r.1))
            .flat_map(|s| [s.p10, s.mean, s.p90])
            .collect();
        let plot_h = f64::from(bottom.dim_in_pixel().1) - 122.0;
        let top_px = marks_height(mark_rows(&marks), fonts).max(MARKER_PX);
        let (y0, y1) = log_bounds_px(&values, top_px, MARKER_PX, plot_h);
        let mut chart = ChartBuilder::on(&bottom)
            .margin_left(20)
            .margin_right(50)
            .margin_top(12)
            .x_label_area_size(110)
            .y_label_area_size(150)
            .build_cartesian_2d(
                lin_axis(x0, x1, round_ticks(n)),
                log_axis(y0, y1, labels_for_height(bottom.dim_in_pixel().1 - 110, fonts)),
            )
            .map_err(err)?;
        draw_mesh(&mut chart, fonts, "Round (one period of the desired trajectory)", "RMS error per round [deg]")?;
        for s in &self.series {
            draw_band_series(&mut chart, &round_points(s), law_color(s.law), law_marker(s.law), 1, 4)?;
        }
        draw_marks(&mut chart, &marks, fonts)?;
        Ok(())
    }
}
