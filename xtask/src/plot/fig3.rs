//! Fig. 3: adaptation of an unknown payload on the last link, one column per
//! payload case: mean RMS error per round (top) and the instantaneous RMS
//! error over time (bottom), from `fig3/rounds.csv` and
//! `fig3/timeseries.csv` (and `fig3/trials.csv`, if present, to leave out
//! the rounds of diverged trials).

use std::collections::{BTreeSet, HashSet};
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{
    Drawn, Figure, Fonts, LegendEntry, MARKER_PX, clamp_y, decimate, draw_band_series, draw_line, draw_marks,
    draw_mesh, err, expect_single, frame, labels_for_height, law_color, law_marker, lin_axis, linear_ticks, log_axis,
    log_bounds, log_bounds_px, mark_rows, marks_height, marks_legend, nice_floor, panel_header, panel_letter, save,
};
use super::fig2::{RoundSeries, diverged_trials, round_marks, round_points, round_series, round_ticks};
use super::{Law, PlotError};
use nac_experiments::results::{Round, Sample, read_rounds, read_timeseries};

/// The payload cases of the paper, in its panel order.
const PAPER_CASES: [&str; 3] = ["Sphere", "Ellipsoid1", "Ellipsoid2"];

/// Samples kept per time series after min/max decimation.
const BUCKETS: usize = 1500;

/// Samples `(t, value)` of a time series.
type Points = Vec<(f64, f64)>;

/// The data of one column (payload case).
struct Column {
    case: String,
    rounds: Vec<RoundSeries>,
    /// Per law: the decimated `(t, rms)` samples of the draw shown.
    series: Vec<(Law, Points)>,
    /// Per law whose draw shown diverged: its last finite sample.
    ended: Vec<(Law, (f64, f64))>,
}

/// Renders `fig3` from `dir/rounds.csv` and `dir/timeseries.csv`.
pub(crate) fn render(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let rounds_path = dir.join("rounds.csv");
    let rounds = read_rounds(&rounds_path)?;
    let samples = read_timeseries(&dir.join("timeseries.csv"))?;
    let diverged = diverged_trials(dir)?;
    let diverged_draws: HashSet<(Law, &str, u64)> =
        diverged.iter().map(|(law, case, _, _, draw)| (*law, case.as_str(), *draw)).collect();

    let found: BTreeSet<&str> =
        rounds.iter().map(|r| r.case.as_str()).chain(samples.iter().map(|s| s.case.as_str())).collect();
    let mut cases: Vec<String> = PAPER_CASES.iter().filter(|c| found.contains(*c)).map(|c| (*c).to_owned()).collect();
    cases.extend(found.iter().filter(|c| !PAPER_CASES.contains(c)).map(|c| (*c).to_owned()));

    let mut columns = Vec::new();
    for case in cases {
        let case_rounds: Vec<&Round> = rounds.iter().filter(|r| r.case == case).collect();
        for law in Law::ALL {
            let context = format!("case `{case}`, law `{}`", law.key());
            let gains = case_rounds.iter().filter(|r| r.law == law).map(|r| r.inv_gamma.to_string());
            expect_single(&rounds_path, "inv_gamma", &context, gains)?;
        }
        let mut series = Vec::new();
        let mut ended = Vec::new();
        for law in Law::ALL {
            let of_law = || samples.iter().filter(|s| s.case == case && s.law == law);
            let Some(draw) = of_law().map(|s| s.draw).min() else { continue };
            let mut points: Vec<(f64, f64)> =
                of_law().filter(|s| s.draw == draw).map(|s: &Sample| (s.t, s.rms_inst_deg)).collect();
            points.sort_by(|a, b| a.0.total_cmp(&b.0));
            let blew_up = points.iter().any(|p| !p.1.is_finite());
            let last = points.iter().rev().find(|p| p.1.is_finite()).copied();
            if let Some(last) = last.filter(|_| blew_up || diverged_draws.contains(&(law, case.as_str(), draw))) {
                ended.push((law, last));
            }
            series.push((law, decimate(&points, BUCKETS)));
        }
        columns.push(Column { rounds: round_series(&case_rounds, &diverged), case, series, ended });
    }
    let several_draws = samples.iter().any(|s| s.draw != samples[0].draw);
    save(&Fig3 { columns, several_draws }, &dir.join("fig3"))
}

struct Fig3 {
    columns: Vec<Column>,
    several_draws: bool,
}

impl Fig3 {
    fn any_divergence(&self) -> bool {
        self.columns.iter().any(|c| !c.ended.is_empty() || c.rounds.iter().any(|s| !s.diverged_in.is_empty()))
    }

    fn legend(&self) -> Vec<LegendEntry> {
        let mut legend: Vec<LegendEntry> = Law::ALL
            .into_iter()
            .filter(|law| {
                self.columns
                    .iter()
                    .any(|c| c.rounds.iter().any(|s| s.law == *law) || c.series.iter().any(|s| s.0 == *law))
            })
            .map(|law| {
                let excluded = self.columns.iter().flat_map(|c| &c.rounds).filter(|s| s.law == law).map(|s| s.excluded);
                LegendEntry::law(law, excluded.sum())
            })
            .collect();
        if self.any_divergence() {
            legend.push(marks_legend());
        }
        legend
    }
}

impl Figure for Fig3 {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let fonts = Fonts::MULTI;
        let draws_note = if self.several_draws {
            "Bottom: instantaneous RMS over joints of the lowest-numbered draw per case and law"
        } else {
            "Bottom: instantaneous RMS over joints of the tracking error"
        };
        let (top_note, bottom_note) = if self.any_divergence() {
            (
                "; diverged trials excluded and counted (×) in the round they diverged.",
                ", up to the divergence (×) if it diverged.",
            )
        } else {
            (".", ".")
        };
        let top_stat = if self.several_draws {
            "Top: mean RMS per round over draws (bands: 10th–90th percentile)"
        } else {
            "Top: RMS per round"
        };
        let caption = [format!("{top_stat}{top_note}"), format!("{draws_note}{bottom_note}")];
        let body =
            frame(root, fonts, "Fig. 3: adaptation of an unknown payload on the last link", &self.legend(), &caption)?;
        let panels = body.split_evenly((1, self.columns.len().max(1)));
        for (i, (column, area)) in self.columns.iter().zip(&panels).enumerate() {
            let rest = panel_header(area, fonts, &format!("({}) {}", panel_letter(i), column.case), 40)?;
            let h = rest.dim_in_pixel().1;
            let (top, bottom) = rest.split_vertically(h * 46 / 100);
            let y_desc = if self.several_draws { "Mean RMS [deg]" } else { "RMS per round [deg]" };
            draw_rounds(&top, column, fonts, y_desc)?;
            draw_time(&bottom, column, fonts)?;
        }
        Ok(())
    }
}

fn draw_rounds<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    column: &Column,
    fonts: Fonts,
    y_desc: &str,
) -> Drawn {
    let marks = round_marks(&column.rounds);
    let n = column
        .rounds
        .iter()
        .flat_map(|s| s.rounds.last().map(|r| r.0))
        .chain(marks.iter().map(|m| m.x as u32))
        .max()
        .unwrap_or(1);
    let values: Vec<f64> =
        column.rounds.iter().flat_map(|s| s.rounds.iter()).flat_map(|(_, s)| [s.p10, s.mean, s.p90]).collect();
    let plot_h = f64::from(area.dim_in_pixel().1) - 98.0;
    let top_px = marks_height(mark_rows(&marks), fonts).max(MARKER_PX);
    let (y0, y1) = log_bounds_px(&values, top_px, MARKER_PX, plot_h);
    let ticks = if n <= 12 { round_ticks(n) } else { linear_ticks(1.0, f64::from(n), 6) };
    let mut chart = ChartBuilder::on(area)
        .margin_left(8)
        .margin_right(22)
        .margin_top(6)
        .margin_bottom(12)
        .x_label_area_size(80)
        .y_label_area_size(100)
        .build_cartesian_2d(
            lin_axis(0.5, f64::from(n) + 0.5, ticks),
            log_axis(y0, y1, labels_for_height(area.dim_in_pixel().1 - 90, fonts)),
        )
        .map_err(err)?;
    draw_mesh(&mut chart, fonts, "Round", y_desc)?;
    for s in &column.rounds {
        draw_band_series(&mut chart, &round_points(s), law_color(s.law), law_marker(s.law), 1, 3)?;
    }
    draw_marks(&mut chart, &marks, fonts)?;
    Ok(())
}

fn draw_time<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, column: &Column, fonts: Fonts) -> Drawn {
    let t_max = column.series.iter().flat_map(|s| s.1.last().map(|p| p.0)).fold(0.0, f64::max).max(1e-9);
    let t_min = column.series.iter().flat_map(|s| s.1.first().map(|p| p.0)).fold(t_max, f64::min).min(0.0);
    // Extend to the next tick if it is just past the last sample (t = 19.99 s -> 20 s).
    let span = t_max - t_min;
    let t_max = linear_ticks(t_min, t_max + 0.02 * span, 5).last().copied().filter(|t| *t > t_max).unwrap_or(t_max);
    // Log axis: start a little below the 1st percentile of the positive
    // values, and at most 5 decades below the maximum; smaller values
    // (the error is 0 at the start) are drawn at the bottom edge.
    let mut positive: Vec<f64> =
        column.series.iter().flat_map(|s| s.1.iter().map(|p| p.1)).filter(|v| *v > 0.0).collect();
    positive.sort_by(f64::total_cmp);
    let (mut y0, y1) = log_bounds(positive.iter().copied());
    if let (Some(&p1), Some(&max)) = (positive.get(positive.len() / 100), positive.last()) {
        y0 = y0.max(nice_floor(p1 / 1.25)).max(nice_floor(max * 1e-5));
    }
    let mut chart = ChartBuilder::on(area)
        .margin_left(8)
        .margin_right(22)
        .margin_top(6)
        .x_label_area_size(80)
        .y_label_area_size(100)
        .build_cartesian_2d(
            lin_axis(t_min, t_max, linear_ticks(t_min, t_max, 5)),
            log_axis(y0, y1, labels_for_height(area.dim_in_pixel().1 - 90, fonts)),
        )
        .map_err(err)?;
    draw_mesh(&mut chart, fonts, "Time [s]", "RMS error [deg]")?;
    for (law, points) in &column.series {
        draw_line(&mut chart, points, law_color(*law).stroke_width(3))?;
    }
    // A cross where a diverged draw ends.
    for &(law, (t, v)) in &column.ended {
        let at = (t, clamp_y(&chart, v));
        chart.draw_series(std::iter::once(Cross::new(at, 11, law_color(law).stroke_width(4)))).map_err(err)?;
    }
    Ok(())
}
