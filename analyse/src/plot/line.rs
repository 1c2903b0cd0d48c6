//! Line chart: several curves against a common x axis, one or more stacked panels.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{e2s, padded_range, Chart, COLOURS, FAMILY};

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// (x, y) in the axis units.
    pub points: Vec<(f64, f64)>,
}

/// One panel: curves sharing a y axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// y-axis label with its unit, e.g. "radial error [nm]".
    pub y_label: String,
    /// Curves.
    pub curves: Vec<Curve>,
}

/// Stacked panels sharing the x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title.
    pub title: String,
    /// x-axis label with its unit, e.g. "t [s]".
    pub x_label: String,
    /// Panels, top to bottom.
    pub panels: Vec<Panel>,
}

impl LineChart {
    /// A single-panel chart.
    pub fn single(title: &str, x_label: &str, y_label: &str, curves: Vec<Curve>) -> Self {
        LineChart {
            title: title.into(),
            x_label: x_label.into(),
            panels: vec![Panel {
                y_label: y_label.into(),
                curves,
            }],
        }
    }
}

/// At most `n` points of `p`, evenly picked (keeps SVGs small; min/max of each bucket kept so
/// spikes survive).
pub fn thin(p: &[(f64, f64)], n: usize) -> Vec<(f64, f64)> {
    if p.len() <= n || n < 4 {
        return p.to_vec();
    }
    let per = p.len().div_ceil(n / 2);
    p.chunks(per)
        .flat_map(|c| {
            let lo = c
                .iter()
                .copied()
                .fold(c[0], |a, b| if b.1 < a.1 { b } else { a });
            let hi = c
                .iter()
                .copied()
                .fold(c[0], |a, b| if b.1 > a.1 { b } else { a });
            if lo.0 <= hi.0 {
                [lo, hi]
            } else {
                [hi, lo]
            }
        })
        .collect()
}

/// At most about `n` points of a path, every k-th kept (and the last).
pub fn thin_path(p: &[(f64, f64)], n: usize) -> Vec<(f64, f64)> {
    if p.len() <= n || n == 0 {
        return p.to_vec();
    }
    let k = p.len().div_ceil(n);
    let mut v: Vec<(f64, f64)> = p.iter().step_by(k).copied().collect();
    v.extend(p.last().copied());
    v
}

impl Chart for LineChart {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = area.titled(&self.title, (FAMILY, 22)).map_err(e2s)?;
        let panels = area.split_evenly((self.panels.len().max(1), 1));
        let xs = self
            .panels
            .iter()
            .flat_map(|p| p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.0)))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let xs = if xs.0 < xs.1 {
            xs
        } else {
            padded_range([xs.0].into_iter())
        };
        for (i, (p, pa)) in self.panels.iter().zip(panels.iter()).enumerate() {
            let ys = padded_range(p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.1)));
            let last = i + 1 == self.panels.len();
            let mut ch = ChartBuilder::on(pa)
                .margin(12)
                .x_label_area_size(if last { 45 } else { 25 })
                .y_label_area_size(85)
                .build_cartesian_2d(xs.0..xs.1, ys.0..ys.1)
                .map_err(e2s)?;
            let mut mesh = ch.configure_mesh();
            mesh.y_desc(&p.y_label)
                .label_style((FAMILY, 15))
                .axis_desc_style((FAMILY, 17))
                .light_line_style(WHITE.mix(0.0));
            if last {
                mesh.x_desc(&self.x_label);
            }
            mesh.draw().map_err(e2s)?;
            for (k, c) in p.curves.iter().enumerate() {
                let col = COLOURS[k % COLOURS.len()];
                // Thick polylines of dense noisy data spike in the bitmap backend: 1 px then.
                let width = if c.points.len() > 600 { 1 } else { 2 };
                ch.draw_series(LineSeries::new(
                    thin(&c.points, 4000),
                    col.stroke_width(width),
                ))
                .map_err(e2s)?
                .label(&c.label)
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(3))
                });
            }
            if p.curves.iter().any(|c| !c.label.is_empty()) {
                ch.configure_series_labels()
                    .position(SeriesLabelPosition::UpperRight)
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
