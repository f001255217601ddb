//! Sensitivity of the tracking error to the adaptation speed `1/gamma`,
//! per adaptive law and noise level, from `gains/trials.csv`.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{
    BandPoint, Chart, Drawn, Figure, Fonts, LegendEntry, MARKER_PX, Mark, Sample, draw_band_runs, draw_marks,
    draw_mesh, err, expect_single, fmt_value, frame, key, labels_for_height, law_color, law_marker, log_axis,
    log_bounds_px, mark_rows, marks_height, marks_legend, nice_ceil, nice_floor, panel_header, save,
};
use super::{Law, PlotError};
use nac_experiments::results::{Summary, summarize};
use nac_experiments::results::{Trial, read_trials};

/// Statistics of one law at one gain.
struct GainPoint {
    inv_gamma: f64,
    /// RMS [deg] of the trials that did not diverge.
    rms: Option<Summary>,
    diverged: usize,
    total: usize,
}

/// One panel: a noise level.
struct Panel {
    sigma: f64,
    /// Adaptive laws, points sorted by gain.
    laws: Vec<(Law, Vec<GainPoint>)>,
    /// Mean RMS of No-adaptation at this sigma, if present.
    reference: Option<Summary>,
}

fn build(trials: &[Trial]) -> Vec<Panel> {
    let mut by_sigma: BTreeMap<u64, Vec<&Trial>> = BTreeMap::new();
    for t in trials {
        by_sigma.entry(key(t.sigma)).or_default().push(t);
    }
    by_sigma
        .into_iter()
        .map(|(sigma, rows)| {
            let mut laws = Vec::new();
            for law in Law::ALL.into_iter().filter(|l| l.paper_inv_gamma().is_some()) {
                let mut by_gain: BTreeMap<u64, Vec<&Trial>> = BTreeMap::new();
                for t in rows.iter().filter(|t| t.law == law && t.inv_gamma > 0.0) {
                    by_gain.entry(key(t.inv_gamma)).or_default().push(t);
                }
                if by_gain.is_empty() {
                    continue;
                }
                let points = by_gain
                    .into_iter()
                    .map(|(g, ts)| {
                        let rms: Vec<f64> = ts.iter().filter(|t| !t.diverged).map(|t| t.rms_deg).collect();
                        GainPoint {
                            inv_gamma: f64::from_bits(g),
                            rms: summarize(&rms),
                            diverged: ts.iter().filter(|t| t.diverged).count(),
                            total: ts.len(),
                        }
                    })
                    .collect();
                laws.push((law, points));
            }
            let reference: Vec<f64> =
                rows.iter().filter(|t| t.law == Law::NoAdaptation && !t.diverged).map(|t| t.rms_deg).collect();
            Panel { sigma: f64::from_bits(sigma), laws, reference: summarize(&reference) }
        })
        .collect()
}

/// Renders `gains` from `dir/trials.csv`.
pub(crate) fn render(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let path = dir.join("trials.csv");
    let trials = read_trials(&path)?;
    for law in Law::ALL {
        let context = format!("law `{}`", law.key());
        expect_single(&path, "case", &context, trials.iter().filter(|t| t.law == law).map(|t| t.case.clone()))?;
    }
    save(&Gains { panels: build(&trials) }, &dir.join("gains"))
}

impl Panel {
    /// The divergence marks: per law and gain, the number of diverged trials.
    fn marks(&self) -> Vec<Mark> {
        self.laws
            .iter()
            .flat_map(|(law, pts)| pts.iter().map(|g| Mark { x: g.inv_gamma, count: g.diverged, law: *law }))
            .filter(|m| m.count > 0)
            .collect()
    }
}

struct Gains {
    panels: Vec<Panel>,
}

impl Gains {
    fn laws(&self) -> Vec<Law> {
        Law::ALL.into_iter().filter(|l| self.panels.iter().any(|p| p.laws.iter().any(|(law, _)| law == l))).collect()
    }
}

impl Figure for Gains {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let fonts = Fonts::MULTI;
        let laws = self.laws();
        let mut legend = Vec::new();
        if self.panels.iter().any(|p| p.reference.is_some()) {
            legend.push(LegendEntry {
                label: Law::NoAdaptation.label().to_owned(),
                color: law_color(Law::NoAdaptation),
                sample: Sample::Dashed,
            });
        }
        legend.extend(laws.iter().map(|&law| LegendEntry::law(law, 0)));
        legend
            .push(LegendEntry { label: "paper's 1/γ".to_owned(), color: RGBColor(40, 40, 40), sample: Sample::Ring });
        if self.panels.iter().any(|p| !p.marks().is_empty()) {
            legend.push(marks_legend());
        }
        let defaults: Vec<String> = laws
            .iter()
            .filter_map(|l| l.paper_inv_gamma().map(|g| format!("{}\u{a0}{}", l.label(), fmt_value(g))))
            .collect();
        let draws = self
            .panels
            .iter()
            .flat_map(|p| p.laws.iter().flat_map(|(_, pts)| pts.iter().map(|g| g.total)))
            .max()
            .unwrap_or(0);
        let caption = [
            format!(
                "Lines: mean over up to {draws} draws; bands: 10th–90th percentile; diverged trials excluded \
                 and counted at the top edge."
            ),
            format!("Rings and dotted lines: the paper's 1/γ ({}).", defaults.join(", ")),
        ];
        let body = frame(root, fonts, "Tracking error vs. adaptation speed 1/γ", &legend, &caption)?;

        // One x range for all panels, covering the sweep and the paper's gains.
        let gains = self
            .panels
            .iter()
            .flat_map(|p| p.laws.iter().flat_map(|(_, pts)| pts.iter().map(|g| g.inv_gamma)))
            .chain(laws.iter().filter_map(|l| l.paper_inv_gamma()));
        let (g_lo, g_hi) = gains.fold((f64::INFINITY, 0.0f64), |(lo, hi), g| (lo.min(g), hi.max(g)));
        let (x0, x1) = if g_hi > 0.0 { (nice_floor(g_lo / 2.0), nice_ceil(g_hi * 2.0)) } else { (0.1, 10.0) };

        let cols = self.panels.len().clamp(1, 3);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(&areas) {
            draw_panel(area, panel, fonts, (x0, x1))?;
        }
        Ok(())
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, panel: &Panel, fonts: Fonts, x: (f64, f64)) -> Drawn {
    let rest = panel_header(area, fonts, &format!("σ = {}", fmt_value(panel.sigma)), 50)?;
    let values: Vec<f64> = panel
        .laws
        .iter()
        .flat_map(|(_, pts)| pts.iter().filter_map(|g| g.rms))
        .flat_map(|s| [s.p10, s.mean, s.p90])
        .chain(panel.reference.map(|r| r.mean))
        .collect();
    let height = rest.dim_in_pixel().1;
    // Room for the markers and rings, and for the divergence marks at the top.
    let marks = panel.marks();
    let plot_h = f64::from(height) - 98.0;
    let top_px = marks_height(mark_rows(&marks), fonts).max(MARKER_PX + 8.0);
    let (y0, y1) = log_bounds_px(&values, top_px, MARKER_PX + 8.0, plot_h);
    let mut chart = ChartBuilder::on(&rest)
        .margin_left(10)
        .margin_right(30)
        .margin_top(8)
        .x_label_area_size(90)
        .y_label_area_size(120)
        .build_cartesian_2d(log_axis(x.0, x.1, 9), log_axis(y0, y1, labels_for_height(height - 100, fonts)))
        .map_err(err)?;
    draw_mesh(&mut chart, fonts, "Adaptation speed 1/γ", "Joint tracking RMS error [deg]")?;

    // Dotted vertical lines at the paper's gains (one per distinct value).
    let mut defaults: Vec<f64> = panel.laws.iter().filter_map(|(l, _)| l.paper_inv_gamma()).collect();
    defaults.sort_by(f64::total_cmp);
    defaults.dedup();
    for g in defaults {
        let grey = RGBColor(70, 70, 70);
        chart.draw_series(DashedLineSeries::new(vec![(g, y0), (g, y1)], 4, 8, grey.stroke_width(2))).map_err(err)?;
    }
    if let Some(r) = panel.reference {
        let grey = law_color(Law::NoAdaptation);
        chart
            .draw_series(DashedLineSeries::new(vec![(x.0, r.mean), (x.1, r.mean)], 18, 10, grey.stroke_width(3)))
            .map_err(err)?;
    }
    for (law, points) in &panel.laws {
        draw_law(&mut chart, *law, points)?;
    }
    draw_marks(&mut chart, &marks, fonts)
}

fn draw_law<DB: DrawingBackend>(chart: &mut Chart<'_, DB>, law: Law, points: &[GainPoint]) -> Drawn {
    let color = law_color(law);
    // A gain where every trial diverged has no mean and breaks the line.
    let pts: Vec<Option<BandPoint>> =
        points.iter().map(|g| g.rms.map(|s| BandPoint { x: g.inv_gamma, lo: s.p10, mid: s.mean, hi: s.p90 })).collect();
    draw_band_runs(chart, &pts, color, law_marker(law), 3)?;
    // Ring around the point at the paper's gain.
    if let Some(default) = law.paper_inv_gamma() {
        let at = points.iter().find(|g| (g.inv_gamma / default - 1.0).abs() < 1e-6).and_then(|g| g.rms);
        if let Some(s) = at {
            chart
                .draw_series(std::iter::once(Circle::new((default, s.mean), 20, color.stroke_width(4))))
                .map_err(err)?;
        }
    }
    Ok(())
}
