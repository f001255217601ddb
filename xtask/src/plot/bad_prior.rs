//! The `bad-prior` figure: for each Fig. 3 payload, the RMS per round of
//! every scheme from the paper's guess (solid) and from the farthest guess
//! (dashed), and the last round's RMS against the guess's distance.

use std::path::{Path, PathBuf};

use plotters::coord::Shift;
use plotters::prelude::*;

use super::PlotError;
use super::common::{
    BandPoint, Drawn, Figure, Fonts, LegendEntry, Marker, Sample, draw_band_series, draw_line, draw_mesh, err, frame,
    labels_for_height, lin_axis, linear_ticks, log_axis, log_bounds, panel_header, panel_letter, save,
};
use nac_experiments::results::{BadPriorRound, BadPriorRow, read_bad_prior_rounds, read_bad_prior_trials};

/// Colour and marker of a scheme (fixed by name; unknown names grey).
fn style(law: &str) -> (RGBColor, Marker) {
    match law {
        "natural" => (RGBColor(213, 94, 0), Marker::Circle),
        "composite-natural" => (RGBColor(204, 121, 167), Marker::Star),
        "euclidean" => (RGBColor(0, 114, 178), Marker::Triangle),
        "composite-euclidean" => (RGBColor(86, 180, 233), Marker::TriangleDown),
        "indirect" | "indirect-initial" => (RGBColor(0, 158, 115), Marker::Diamond),
        "indirect-current" => (RGBColor(230, 159, 0), Marker::Square),
        _ => (RGBColor(90, 90, 90), Marker::Square),
    }
}

struct BadPriorFigure {
    trials: Vec<BadPriorRow>,
    rounds: Vec<BadPriorRound>,
    payloads: Vec<String>,
    laws: Vec<String>,
    near: String,
    far: String,
}

fn unique(items: impl Iterator<Item = String>) -> Vec<String> {
    let mut v: Vec<String> = Vec::new();
    for x in items {
        if !v.contains(&x) {
            v.push(x);
        }
    }
    v
}

/// Renders `dir/bad_prior.{png,svg}` from `dir/trials.csv` and `dir/rounds.csv`.
pub(crate) fn render(dir: &Path) -> Result<Vec<PathBuf>, PlotError> {
    let trials = read_bad_prior_trials(&dir.join("trials.csv"))?;
    let rounds = read_bad_prior_rounds(&dir.join("rounds.csv"))?;
    let payloads = unique(trials.iter().map(|t| t.payload.clone()));
    let laws = unique(trials.iter().map(|t| t.law.clone()));
    let guesses = unique(trials.iter().map(|t| t.guess.clone()));
    // The farthest guess: the largest mean distance over the payloads.
    let mean_distance = |g: &str| {
        let d: Vec<f64> = trials.iter().filter(|t| t.guess == g).map(|t| t.geodesic).collect();
        d.iter().sum::<f64>() / d.len().max(1) as f64
    };
    let near = guesses.first().cloned().unwrap_or_default();
    let far = guesses
        .iter()
        .max_by(|a, b| mean_distance(a).total_cmp(&mean_distance(b)))
        .cloned()
        .unwrap_or_else(|| near.clone());
    let figure = BadPriorFigure { trials, rounds, payloads, laws, near, far };
    save(&figure, &dir.join("bad_prior"))
}

impl Figure for BadPriorFigure {
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> Drawn {
        let fonts = Fonts::MULTI;
        let mut legend: Vec<LegendEntry> = self
            .laws
            .iter()
            .map(|l| {
                let (color, marker) = style(l);
                LegendEntry { label: l.clone(), color, sample: Sample::Line(marker) }
            })
            .collect();
        if self.far != self.near {
            legend.push(LegendEntry {
                label: format!("dashed: guess '{}'", self.far),
                color: RGBColor(60, 60, 60),
                sample: Sample::Dashed,
            });
        }
        let caption = [
            format!(
                "Top: RMS per round from the guess '{}' (solid) and '{}' (dashed). Bottom: last round's RMS against the affine-invariant distance of each guess from the truth (last link).",
                self.near, self.far
            ),
            "Last link adapted; 3 kg payloads of Fig. 3; diverged trials are left out.".to_string(),
        ];
        let body = frame(root, fonts, "Bad prior: direct, composite and indirect schemes", &legend, &caption)?;
        let panels = body.split_evenly((1, self.payloads.len().max(1)));
        for (i, (payload, area)) in self.payloads.iter().zip(&panels).enumerate() {
            let rest = panel_header(area, fonts, &format!("({}) {payload}", panel_letter(i)), 40)?;
            let h = rest.dim_in_pixel().1;
            let (top, bottom) = rest.split_vertically(h * 55 / 100);
            self.draw_rounds(&top, payload, fonts)?;
            self.draw_distance(&bottom, payload, fonts)?;
        }
        Ok(())
    }
}

impl BadPriorFigure {
    fn series(&self, guess: &str, payload: &str, law: &str) -> Vec<(f64, f64)> {
        let mut v: Vec<(f64, f64)> = self
            .rounds
            .iter()
            .filter(|r| r.guess == guess && r.payload == payload && r.law == law && r.rms_deg.is_finite())
            .map(|r| (f64::from(r.round), r.rms_deg))
            .collect();
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
        v
    }

    fn draw_rounds<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, payload: &str, fonts: Fonts) -> Drawn {
        let guesses = if self.far == self.near { vec![&self.near] } else { vec![&self.near, &self.far] };
        let all: Vec<(f64, f64)> =
            guesses.iter().flat_map(|g| self.laws.iter().flat_map(move |l| self.series(g, payload, l))).collect();
        let n = all.iter().map(|p| p.0).fold(1.0, f64::max);
        let (y0, y1) = log_bounds(all.iter().map(|p| p.1).filter(|v| *v > 0.0));
        let mut chart = ChartBuilder::on(area)
            .margin_left(8)
            .margin_right(22)
            .margin_top(6)
            .margin_bottom(12)
            .x_label_area_size(80)
            .y_label_area_size(100)
            .build_cartesian_2d(
                lin_axis(0.5, n + 0.5, linear_ticks(1.0, n, 6)),
                log_axis(y0, y1, labels_for_height(area.dim_in_pixel().1 - 90, fonts)),
            )
            .map_err(err)?;
        draw_mesh(&mut chart, fonts, "Round", "RMS per round [deg]")?;
        for l in &self.laws {
            let (color, marker) = style(l);
            let near = self.series(&self.near, payload, l);
            let points: Vec<BandPoint> = near.iter().map(|&(x, y)| BandPoint { x, lo: y, mid: y, hi: y }).collect();
            draw_band_series(&mut chart, &points, color, marker, 1, 3)?;
            if self.far != self.near {
                let far = self.series(&self.far, payload, l);
                chart.draw_series(DashedLineSeries::new(far, 12, 8, color.stroke_width(3))).map_err(err)?;
            }
        }
        Ok(())
    }

    fn draw_distance<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>, payload: &str, fonts: Fonts) -> Drawn {
        let rows: Vec<&BadPriorRow> =
            self.trials.iter().filter(|t| t.payload == payload && !t.diverged && t.rms_last.is_finite()).collect();
        let x1 = rows.iter().map(|t| t.geodesic).fold(0.0, f64::max) * 1.08 + 1e-9;
        let (y0, y1) = log_bounds(rows.iter().map(|t| t.rms_last).filter(|v| *v > 0.0));
        let mut chart = ChartBuilder::on(area)
            .margin_left(8)
            .margin_right(22)
            .margin_top(16)
            .x_label_area_size(80)
            .y_label_area_size(100)
            .build_cartesian_2d(
                lin_axis(0.0, x1, linear_ticks(0.0, x1, 5)),
                log_axis(y0, y1, labels_for_height(area.dim_in_pixel().1 - 90, fonts)),
            )
            .map_err(err)?;
        draw_mesh(&mut chart, fonts, "Distance of the guess d(P, P*)", "Last round RMS [deg]")?;
        for l in &self.laws {
            let (color, marker) = style(l);
            let mut pts: Vec<(f64, f64)> =
                rows.iter().filter(|t| &t.law == l).map(|t| (t.geodesic, t.rms_last)).collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            draw_line(&mut chart, &pts, color.stroke_width(2))?;
            let points: Vec<BandPoint> = pts.iter().map(|&(x, y)| BandPoint { x, lo: y, mid: y, hi: y }).collect();
            if points.len() >= 2 {
                draw_band_series(&mut chart, &points, color, marker, 1, 2)?;
            }
        }
        Ok(())
    }
}
