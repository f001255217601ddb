//! The friction experiments (issue 8), from their `trials.csv` with the
//! extra columns:
//!
//! - `friction`: per noise level `sigma`, each law's RMS error adapting the
//!   links only (friction and armature uncompensated) and adapting links and
//!   joint parameters (no-adaptation: holding the joint guess);
//! - `friction-noise`, `friction-delay`: RMS error versus encoder noise and
//!   versus control delay on the realistic plant;
//! - `friction-gains`: RMS error versus the joint parameters' gain as a
//!   multiple of each law's own.
//!
//! Same conventions as the other figures: lines are means over draws, bands
//! the 10th-90th percentiles, diverged trials excluded and counted at the
//! top edge.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::common::{
    Axis, BandPoint, Drawn, Figure, Fonts, LegendEntry, MARKER_PX, Mark, draw_band_runs, draw_marks, draw_mesh, err,
    fmt_value, frame, key, labels_for_height, law_color, law_marker, lin_axis, linear_ticks, log_axis, log_bounds_px,
    mark_rows, marks_height, marks_legend, named_axis, panel_header, save,
};
use super::{Law, PlotError};
use nac_experiments::results::{ExtendedTrial, read_extended_trials};
use nac_experiments::results::{Summary, summarize};

/// One law's statistics at one abscissa.
struct Point {
    x: f64,
    rms: Option<Summary>,
    diverged: usize,
    total: usize,
}

/// A panel: a title and a series of points per law.
struct Panel {
    title: String,
    laws: Vec<(Law, Vec<Point>)>,
}

impl Panel {
    fn marks(&self) -> Vec<Mark> {
        self.laws
            .iter()
            .flat_map(|(law, pts)| pts.iter().map(|p| Mark { x: p.x, count: p.diverged, law: *law }))
            .filter(|m| m.count > 0)
            .collect()
    }
}

/// The kind of abscissa.
#[derive(Clone, Copy)]
enum XAxis {
    /// Two categories at x = 0 and x = 1.
    Modes,
    /// A linear axis.
    Linear,
    /// A logarithmic axis, with a ring at x = 1.
    Log,
}

struct SeriesFigure {
    title: String,
    x_desc: &'static str,
    x_axis: XAxis,
    panels: Vec<Panel>,
    caption: Vec<String>,
}

/// Groups `rows` by law and by `x(row)` into points (sorted by x).
fn series(rows: &[&ExtendedTrial], x: impl Fn(&ExtendedTrial) -> f64) -> Vec<(Law, Vec<Point>)> {
    let mut out = Vec::new();
    for law in Law::ALL {
        let mut by_x: BTreeMap<i64, (f64, Vec<&ExtendedTrial>)> = BTreeMap::new();
        for t in rows.iter().filter(|t| t.trial.law == law) {
            let v = x(t);
            // Order by value; equal values share a point.
            by_x.entry((v * 1e9).round() as i64).or_insert((v, Vec::new())).1.push(t);
        }
        if by_x.is_empty() {
            continue;
        }
        let points = by_x
            .into_values()
            .map(|(x, ts)| {
                let rms: Vec<f64> = ts.iter().filter(|t| !t.trial.diverged).map(|t| t.trial.rms_deg).collect();
                Point {
                    x,
                    rms: summarize(&rms),
                    diverged: ts.iter().filter(|t| t.trial.diverged).count(),
                    total: ts.len(),
                }
            })
            .collect();
        out.push((law, points));
    }
    out
}

fn read(dir: &Path) -> Result<(PathBuf, Vec<ExtendedTrial>), PlotError> {
    let path = dir.join("trials.csv");
    let rows = read_extended_trials(&path)?;
    Ok((path, rows))
}

const STATS: &str = "Lines: mean over draws; bands: 10th–90th percentile; diverged trials excluded and counted at the \
                     top edge.";

/// Renders `friction/`.
pub(crate) fn render_friction(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let (_, rows) = read(dir)?;
    let mut by_sigma: BTreeMap<u64, Vec<&ExtendedTrial>> = BTreeMap::new();
    for t in &rows {
        by_sigma.entry(key(t.trial.sigma)).or_default().push(t);
    }
    let panels = by_sigma
        .into_iter()
        .map(|(s, ts)| Panel {
            title: format!("σ = {}", fmt_value(f64::from_bits(s))),
            laws: series(&ts, |t| if t.joint_params == "none" { 0.0 } else { 1.0 }),
        })
        .collect();
    let fig = SeriesFigure {
        title: "WAM with armature and friction: links only vs. links and joint parameters".into(),
        x_desc: "What is adapted",
        x_axis: XAxis::Modes,
        panels,
        caption: vec![
            STATS.into(),
            "Left: link parameters only, friction and rotor inertia uncompensated. Right: links and every joint's \
             armature, viscous and Coulomb friction from a 0.01 guess (No-adaptation holds the guess)."
                .into(),
        ],
    };
    save(&fig, &dir.join("friction"))
}

/// Renders `friction-noise/`, `friction-delay/` or `friction-gains/`.
pub(crate) fn render_sweep(dir: &Path, which: &str) -> Result<Vec<PathBuf>, PlotError> {
    let (_, rows) = read(dir)?;
    let refs: Vec<&ExtendedTrial> = rows.iter().collect();
    let (title, x_desc, x_axis, laws, note) = match which {
        "noise" => (
            "Tracking error vs. encoder noise (realistic WAM plant)",
            "Encoder noise, standard deviation [deg]",
            XAxis::Linear,
            series(&refs, |t| t.noise_deg),
            "Friction, armature, torque limits, encoder quantisation; velocity from filtered finite differences; \
             links and joint parameters adapted.",
        ),
        "delay" => (
            "Tracking error vs. control delay (realistic WAM plant)",
            "Control delay [ticks of 1 ms]",
            XAxis::Linear,
            series(&refs, |t| t.delay_ticks as f64),
            "Friction, armature, torque limits, encoders with 0.005° noise; links and joint parameters adapted.",
        ),
        _ => (
            "Tracking error vs. the joint parameters' adaptation gain",
            "Joint-parameter gain 1/γ_J as a multiple of the law's 1/γ",
            XAxis::Log,
            series(&refs, |t| if t.trial.inv_gamma > 0.0 { t.joint_inv_gamma / t.trial.inv_gamma } else { 1.0 }),
            "Rings: one gain for links and joints (multiple 1). Friction plant, σ = 0.1.",
        ),
    };
    let sigma = rows.first().map_or(0.0, |t| t.trial.sigma);
    let fig = SeriesFigure {
        title: title.into(),
        x_desc,
        x_axis,
        panels: vec![Panel { title: format!("σ = {}", fmt_value(sigma)), laws }],
        caption: vec![STATS.into(), note.into()],
    };
    save(&fig, &dir.join(dir.file_name().map_or_else(|| "figure".into(), |n| n.to_string_lossy().to_string())))
}

impl SeriesFigure {
    fn laws(&self) -> Vec<Law> {
        Law::ALL.into_iter().filter(|l| self.panels.iter().any(|p| p.laws.iter().any(|(law, _)| law == l))).collect()
    }

    fn x_axis(&self, height: u32, fonts: Fonts) -> Axis {
        let xs = self.panels.iter().flat_map(|p| p.laws.iter().flat_map(|(_, pts)| pts.iter().map(|q| q.x)));
        let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        match self.x_axis {
            XAxis::Modes => named_axis(-0.35, 1.35, vec![(0.0, "links only".into()), (1.0, "links + joints".into())]),
            XAxis::Linear => {
                let pad = 0.05 * (hi - lo).max(1e-9);
                lin_axis(lo - pad, hi + pad, linear_ticks(lo, hi, 7))
            }
            XAxis::Log => {
                let _ = (height, fonts);
                log_axis(lo / 2.0, hi * 2.0, 9)
            }
        }
    }
}

impl Figure for SeriesFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let fonts = if self.panels.len() > 1 { Fonts::MULTI } else { Fonts::SINGLE };
        let laws = self.laws();
        let mut legend: Vec<LegendEntry> = laws
            .iter()
            .map(|&law| {
                let diverged = self
                    .panels
                    .iter()
                    .flat_map(|p| p.laws.iter().filter(|(l, _)| *l == law).flat_map(|(_, pts)| pts.iter()))
                    .map(|q| q.diverged)
                    .sum();
                LegendEntry::law(law, diverged)
            })
            .collect();
        if self.panels.iter().any(|p| !p.marks().is_empty()) {
            legend.push(marks_legend());
        }
        let draws = self
            .panels
            .iter()
            .flat_map(|p| p.laws.iter().flat_map(|(_, pts)| pts.iter().map(|q| q.total)))
            .max()
            .unwrap_or(0);
        let mut caption = self.caption.clone();
        caption[0] = format!("{} Up to {draws} draws per point.", caption[0]);
        let body = frame(root, fonts, &self.title, &legend, &caption)?;
        let cols = self.panels.len().clamp(1, 3);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(&areas) {
            self.draw_panel(area, panel, fonts)?;
        }
        Ok(())
    }
}

impl SeriesFigure {
    fn draw_panel<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, panel: &Panel, fonts: Fonts) -> Drawn {
        let rest = panel_header(area, fonts, &panel.title, 50)?;
        let values: Vec<f64> = panel
            .laws
            .iter()
            .flat_map(|(_, pts)| pts.iter().filter_map(|q| q.rms))
            .flat_map(|s| [s.p10, s.mean, s.p90])
            .collect();
        let height = rest.dim_in_pixel().1;
        let marks = panel.marks();
        let plot_h = f64::from(height) - 98.0;
        let top_px = marks_height(mark_rows(&marks), fonts).max(MARKER_PX + 8.0);
        let (y0, y1) = log_bounds_px(&values, top_px, MARKER_PX + 8.0, plot_h);
        let mut chart = ChartBuilder::on(&rest)
            .margin_left(10)
            .margin_right(40)
            .margin_top(8)
            .x_label_area_size(90)
            .y_label_area_size(120)
            .build_cartesian_2d(
                self.x_axis(height, fonts),
                log_axis(y0, y1, labels_for_height(height.saturating_sub(100), fonts)),
            )
            .map_err(err)?;
        draw_mesh(&mut chart, fonts, self.x_desc, "Joint tracking RMS error [deg]")?;
        for (law, points) in &panel.laws {
            let pts: Vec<Option<BandPoint>> =
                points.iter().map(|q| q.rms.map(|s| BandPoint { x: q.x, lo: s.p10, mid: s.mean, hi: s.p90 })).collect();
            draw_band_runs(&mut chart, &pts, law_color(*law), law_marker(*law), 3)?;
            if matches!(self.x_axis, XAxis::Log)
                && let Some(s) = points.iter().find(|q| (q.x - 1.0).abs() < 1e-9).and_then(|q| q.rms)
            {
                chart
                    .draw_series(std::iter::once(Circle::new((1.0, s.mean), 20, law_color(*law).stroke_width(4))))
                    .map_err(err)?;
            }
        }
        draw_marks(&mut chart, &marks, fonts)
    }
}
