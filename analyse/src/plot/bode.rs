//! Bode chart: magnitude [dB] and phase [°] against frequency [Hz] on a log axis, measured
//! points (markers) and model curves (lines).

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{e2s, padded_range, Chart, COLOURS, FAMILY};

/// A frequency response: (f [Hz], |H| [dB], ∠H [°]).
#[derive(Debug, Clone, PartialEq)]
pub struct Response {
    /// Legend text.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64, f64)>,
    /// Draw as markers (measured) instead of a line (model).
    pub markers: bool,
}

/// The chart.
#[derive(Debug, Clone, PartialEq)]
pub struct BodeChart {
    /// Title.
    pub title: String,
    /// Magnitude label with unit, e.g. "|x/F| [dB re 1 m/N]".
    pub magnitude_label: String,
    /// Responses.
    pub responses: Vec<Response>,
}

impl Chart for BodeChart {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = area.titled(&self.title, (FAMILY, 22)).map_err(e2s)?;
        let (top, bottom) = {
            let (_, h) = area.dim_in_pixel();
            area.split_vertically((h as f64 * 0.55) as u32)
        };
        let all = || self.responses.iter().flat_map(|r| r.points.iter());
        let (f0, f1) = all().fold((f64::INFINITY, 0.0f64), |(a, b), p| {
            (a.min(p.0), b.max(p.0))
        });
        let (f0, f1) = if f0 > 0.0 && f1 > f0 {
            (f0, f1)
        } else {
            (1.0, 10.0)
        };
        let mags = padded_range(all().map(|p| p.1));
        let phs = padded_range(all().map(|p| p.2));
        let panels = [
            (&top, mags, self.magnitude_label.as_str(), 1usize),
            (&bottom, phs, "phase [°]", 2usize),
        ];
        for (pa, ys, label, which) in panels {
            let mut ch = ChartBuilder::on(pa)
                .margin(12)
                .x_label_area_size(if which == 2 { 45 } else { 25 })
                .y_label_area_size(85)
                .build_cartesian_2d((f0..f1).log_scale(), ys.0..ys.1)
                .map_err(e2s)?;
            let mut mesh = ch.configure_mesh();
            mesh.y_desc(label)
                .label_style((FAMILY, 15))
                .axis_desc_style((FAMILY, 17));
            if which == 2 {
                mesh.x_desc("frequency [Hz]");
            }
            mesh.draw().map_err(e2s)?;
            for (k, r) in self.responses.iter().enumerate() {
                let col = COLOURS[k % COLOURS.len()];
                let pts: Vec<(f64, f64)> = r
                    .points
                    .iter()
                    .map(|p| (p.0, if which == 1 { p.1 } else { p.2 }))
                    .collect();
                let anno = if r.markers {
                    ch.draw_series(pts.iter().map(|&p| Circle::new(p, 4, col.filled())))
                        .map_err(e2s)?
                } else {
                    ch.draw_series(LineSeries::new(pts, col.stroke_width(2)))
                        .map_err(e2s)?
                };
                if which == 1 {
                    anno.label(&r.label).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(3))
                    });
                }
            }
            if which == 1 {
                ch.configure_series_labels()
                    .position(SeriesLabelPosition::LowerLeft)
                    .label_font((FAMILY, 15))
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .draw()
                    .map_err(e2s)?;
            }
        }
        Ok(())
    }
}
