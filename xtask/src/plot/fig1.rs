//! Fig. 1: tracking error and fraction of inconsistent time versus the noise
//! level `sigma` of the initial estimate, per law, from `fig1/trials.csv`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{
    BandPoint, Drawn, Figure, Fonts, LegendEntry, MARKER_PX, Mark, draw_band_runs, draw_marks, draw_mesh, err,
    expect_single, fmt_value, frame, key, labels_for_height, law_color, law_marker, lin_axis, linear_ticks, log_axis,
    log_bounds_px, mark_rows, marks_height, marks_legend, save,
};
use super::{Law, PlotError};
use nac_experiments::results::{Summary, summarize};
use nac_experiments::results::{Trial, read_trials};

/// The statistics of one law at one noise level.
struct SigmaPoint {
    sigma: f64,
    /// RMS error [deg] of the trials that did not diverge.
    rms: Option<Summary>,
    /// Inconsistent time [%] of all trials with a finite value.
    inconsistent_pct: Option<Summary>,
    total: usize,
    diverged: usize,
}

/// The points of one law, sorted by sigma.
struct LawSeries {
    law: Law,
    inv_gamma: f64,
    points: Vec<SigmaPoint>,
    diverged: usize,
}

fn build(trials: &[Trial]) -> Vec<LawSeries> {
    let mut out = Vec::new();
    for law in Law::ALL {
        let mut by_sigma: BTreeMap<u64, Vec<&Trial>> = BTreeMap::new();
        for t in trials.iter().filter(|t| t.law == law) {
            by_sigma.entry(key(t.sigma)).or_default().push(t);
        }
        let Some(first) = by_sigma.values().next().and_then(|v| v.first()) else { continue };
        let inv_gamma = first.inv_gamma;
        let points: Vec<SigmaPoint> = by_sigma
            .into_iter()
            .map(|(k, rows)| {
                let rms: Vec<f64> = rows.iter().filter(|t| !t.diverged).map(|t| t.rms_deg).collect();
                let pct: Vec<f64> = rows
                    .iter()
                    .filter(|t| t.frac_inconsistent.is_finite())
                    .map(|t| 100.0 * t.frac_inconsistent)
                    .collect();
                SigmaPoint {
                    sigma: f64::from_bits(k),
                    rms: summarize(&rms),
                    inconsistent_pct: summarize(&pct),
                    total: rows.len(),
                    diverged: rows.iter().filter(|t| t.diverged).count(),
                }
            })
            .collect();
        let diverged = points.iter().map(|p| p.diverged).sum();
        out.push(LawSeries { law, inv_gamma, points, diverged });
    }
    out
}

/// Renders `fig1_rms` and `fig1_consistency` from `dir/trials.csv`.
pub(crate) fn render(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let path = dir.join("trials.csv");
    let trials = read_trials(&path)?;
    for law in Law::ALL {
        let rows = || trials.iter().filter(move |t| t.law == law);
        let context = format!("law `{}`", law.key());
        expect_single(&path, "inv_gamma", &context, rows().map(|t| t.inv_gamma.to_string()))?;
        expect_single(&path, "case", &context, rows().map(|t| t.case.clone()))?;
    }
    let series = build(&trials);
    let mut written = save(&RmsFigure { series: &series }, &dir.join("fig1_rms"))?;
    written.extend(save(&ConsistencyFigure { series: &series }, &dir.join("fig1_consistency"))?);
    Ok(written)
}

/// Range and ticks of the sigma axis, and the per-law horizontal offset
/// that keeps overlapping markers visible.
fn sigma_axis(series: &[LawSeries]) -> (f64, f64, Vec<f64>, f64) {
    let mut sigmas: Vec<f64> = series.iter().flat_map(|s| s.points.iter().map(|p| p.sigma)).collect();
    sigmas.sort_by(f64::total_cmp);
    sigmas.dedup();
    let (min, max) = (sigmas[0], sigmas[sigmas.len() - 1]);
    let step = sigmas.windows(2).map(|w| w[1] - w[0]).fold(f64::INFINITY, f64::min);
    let step = if step.is_finite() { step } else { 0.1f64.max(min * 0.5) };
    let pad = 0.6 * step;
    let ticks = if sigmas.len() <= 9 { sigmas.clone() } else { linear_ticks(min, max, 8) };
    (min - pad, max + pad, ticks, 0.06 * step)
}

fn dodge(series: &[LawSeries], law: Law, offset: f64) -> f64 {
    let i = series.iter().position(|s| s.law == law).unwrap_or(0) as f64;
    (i - (series.len() as f64 - 1.0) / 2.0) * offset
}

fn gains_caption(series: &[LawSeries]) -> String {
    let gains: Vec<String> = series
        .iter()
        .filter(|s| s.law != Law::NoAdaptation)
        .map(|s| format!("{}\u{a0}{}", s.law.label(), fmt_value(s.inv_gamma)))
        .collect();
    let draws = series.iter().flat_map(|s| s.points.iter().map(|p| p.total)).max().unwrap_or(0);
    if gains.is_empty() {
        format!("Up to {draws} draws per σ.")
    } else {
        format!("Up to {draws} draws per σ. Adaptation speed 1/γ: {}.", gains.join(", "))
    }
}

struct RmsFigure<'a> {
    series: &'a [LawSeries],
}

impl Figure for RmsFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let fonts = Fonts::SINGLE;
        let (x0, x1, ticks, offset) = sigma_axis(self.series);
        let marks: Vec<Mark> = self
            .series
            .iter()
            .flat_map(|s| {
                let dx = dodge(self.series, s.law, offset);
                s.points.iter().map(move |p| Mark { x: p.sigma + dx, count: p.diverged, law: s.law })
            })
            .filter(|m| m.count > 0)
            .collect();
        let mut legend: Vec<LegendEntry> = self.series.iter().map(|s| LegendEntry::law(s.law, s.diverged)).collect();
        let excluded = if marks.is_empty() {
            "diverged trials excluded"
        } else {
            legend.push(marks_legend());
            "diverged trials excluded and counted at the top edge"
        };
        let caption =
            [format!("Lines: mean over draws; bands: 10th–90th percentile; {excluded}."), gains_caption(self.series)];
        let body = frame(root, fonts, "Fig. 1(a): tracking error vs. initial-estimate noise", &legend, &caption)?;
        let values: Vec<f64> = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().filter_map(|p| p.rms))
            .flat_map(|r| [r.p10, r.mean, r.p90])
            .collect();
        let plot_h = f64::from(body.dim_in_pixel().1) - 120.0;
        let top_px = marks_height(mark_rows(&marks), fonts).max(MARKER_PX);
        let (y0, y1) = log_bounds_px(&values, top_px, MARKER_PX, plot_h);
        let mut chart = ChartBuilder::on(&body)
            .margin_left(20)
            .margin_right(50)
            .margin_top(10)
            .x_label_area_size(110)
            .y_label_area_size(150)
            .build_cartesian_2d(
                lin_axis(x0, x1, ticks),
                log_axis(y0, y1, labels_for_height(body.dim_in_pixel().1 - 110, fonts)),
            )
            .map_err(err)?;
        draw_mesh(&mut chart, fonts, "Noise level σ of the initial estimate", "Joint tracking RMS error [deg]")?;
        for s in self.series {
            let dx = dodge(self.series, s.law, offset);
            let pts: Vec<Option<BandPoint>> = s
                .points
                .iter()
                .map(|p| p.rms.map(|r| BandPoint { x: p.sigma + dx, lo: r.p10, mid: r.mean, hi: r.p90 }))
                .collect();
            draw_band_runs(&mut chart, &pts, law_color(s.law), law_marker(s.law), 4)?;
        }
        draw_marks(&mut chart, &marks, fonts)?;
        Ok(())
    }
}

struct ConsistencyFigure<'a> {
    series: &'a [LawSeries],
}

impl Figure for ConsistencyFigure<'_> {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let fonts = Fonts::SINGLE;
        let legend: Vec<LegendEntry> = self.series.iter().map(|s| LegendEntry::law(s.law, 0)).collect();
        let caption = [
            "Lines: mean over all draws (diverged ones up to divergence); bands: 10th–90th percentile.".to_owned(),
            gains_caption(self.series),
        ];
        let body = frame(root, fonts, "Fig. 1(b): time with a physically inconsistent estimate", &legend, &caption)?;
        let (x0, x1, ticks, offset) = sigma_axis(self.series);
        let mut chart = ChartBuilder::on(&body)
            .margin_left(20)
            .margin_right(50)
            .margin_top(10)
            .x_label_area_size(110)
            .y_label_area_size(150)
            .build_cartesian_2d(lin_axis(x0, x1, ticks), lin_axis(-4.0, 104.0, linear_ticks(0.0, 100.0, 5)))
            .map_err(err)?;
        draw_mesh(&mut chart, fonts, "Noise level σ of the initial estimate", "Time inconsistent [%]")?;
        for s in self.series {
            let dx = dodge(self.series, s.law, offset);
            let pts: Vec<Option<BandPoint>> = s
                .points
                .iter()
                .map(|p| p.inconsistent_pct.map(|r| BandPoint { x: p.sigma + dx, lo: r.p10, mid: r.mean, hi: r.p90 }))
                .collect();
            draw_band_runs(&mut chart, &pts, law_color(s.law), law_marker(s.law), 4)?;
        }
        Ok(())
    }
}
