//! Line chart: several curves against a common x axis, one or more stacked panels.

use plotters::coord::ranged1d::ValueFormatter;
use plotters::coord::types::RangedCoordf64;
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

/// At most 2·`cells` points of `p` (x > 0, ascending) for a [`LogX`] chart: min and max of each
/// of `cells` equal steps in log x (index-based [`thin`] would merge the low decades).
pub fn thin_log_x(p: &[(f64, f64)], cells: usize) -> Vec<(f64, f64)> {
    let (Some(first), Some(last)) = (p.first(), p.last()) else {
        return vec![];
    };
    let (l0, l1) = (first.0.ln(), last.0.ln());
    let step = ((l1 - l0) / cells as f64).max(1e-12);
    let mut out = Vec::new();
    let mut i = 0;
    while i < p.len() {
        let cell = ((p[i].0.ln() - l0) / step).floor();
        let mut j = i;
        while j < p.len() && ((p[j].0.ln() - l0) / step).floor() == cell {
            j += 1;
        }
        let c = &p[i..j];
        let lo = c
            .iter()
            .copied()
            .fold(c[0], |a, b| if b.1 < a.1 { b } else { a });
        let hi = c
            .iter()
            .copied()
            .fold(c[0], |a, b| if b.1 > a.1 { b } else { a });
        if c.len() == 1 {
            out.push(c[0]);
        } else if lo.0 <= hi.0 {
            out.extend([lo, hi]);
        } else {
            out.extend([hi, lo]);
        }
        i = j;
    }
    out
}

impl Chart for LineChart {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        self.draw_axes(area, false)
    }
}

/// A [`LineChart`] drawn with a logarithmic x axis (e.g. spectra against frequency); points
/// with x ≤ 0 are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct LogX(pub LineChart);

impl Chart for LogX {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        self.0.draw_axes(area, true)
    }
}

impl LineChart {
    fn draw_axes<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        log_x: bool,
    ) -> Result<(), String> {
        let area = area.titled(&self.title, (FAMILY, 22)).map_err(e2s)?;
        let panels = area.split_evenly((self.panels.len().max(1), 1));
        let xs = self
            .panels
            .iter()
            .flat_map(|p| p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.0)))
            .filter(|&x| !log_x || x > 0.0)
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                (a.min(x), b.max(x))
            });
        let xs = if xs.0 < xs.1 {
            xs
        } else if log_x {
            (1.0, 10.0)
        } else {
            padded_range([xs.0].into_iter())
        };
        for (i, (p, pa)) in self.panels.iter().zip(panels.iter()).enumerate() {
            let ys = padded_range(p.curves.iter().flat_map(|c| c.points.iter().map(|q| q.1)));
            let last = i + 1 == self.panels.len();
            let mut b = ChartBuilder::on(pa);
            b.margin(12)
                .x_label_area_size(if last { 45 } else { 25 })
                .y_label_area_size(85);
            let x_label = if last {
                Some(self.x_label.as_str())
            } else {
                None
            };
            if log_x {
                let ch = b
                    .build_cartesian_2d((xs.0..xs.1).log_scale(), ys.0..ys.1)
                    .map_err(e2s)?;
                draw_panel(ch, p, x_label, |x| x > 0.0)?;
            } else {
                let ch = b.build_cartesian_2d(xs.0..xs.1, ys.0..ys.1).map_err(e2s)?;
                draw_panel(ch, p, x_label, |_| true)?;
            }
        }
        Ok(())
    }
}

/// Mesh, curves and legend of one panel on either x-axis kind; `keep` filters the x values.
fn draw_panel<'a, DB: DrawingBackend + 'a, X: Ranged<ValueType = f64> + ValueFormatter<f64>>(
    mut ch: ChartContext<'a, DB, Cartesian2d<X, RangedCoordf64>>,
    p: &Panel,
    x_label: Option<&str>,
    keep: impl Fn(f64) -> bool,
) -> Result<(), String> {
    let mut mesh = ch.configure_mesh();
    mesh.y_desc(&p.y_label)
        .label_style((FAMILY, 15))
        .axis_desc_style((FAMILY, 17))
        .light_line_style(WHITE.mix(0.0));
    if let Some(l) = x_label {
        mesh.x_desc(l);
    }
    mesh.draw().map_err(e2s)?;
    for (k, c) in p.curves.iter().enumerate() {
        let col = COLOURS[k % COLOURS.len()];
        // Thick polylines of dense noisy data spike in the bitmap backend: 1 px then.
        let width = if c.points.len() > 600 { 1 } else { 2 };
        let pts: Vec<(f64, f64)> = c.points.iter().copied().filter(|q| keep(q.0)).collect();
        ch.draw_series(LineSeries::new(thin(&pts, 4000), col.stroke_width(width)))
            .map_err(e2s)?
            .label(&c.label)
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 22, y)], col.stroke_width(3)));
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
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_thinning_keeps_the_low_decades_and_every_peak() {
        // 2¹⁷ bins from 0.01 Hz to 1310 Hz, flat at 0 with one spike at bin 100 000.
        let p: Vec<(f64, f64)> = (1..=131_072)
            .map(|k| (k as f64 * 0.01, if k == 100_000 { 40.0 } else { 0.0 }))
            .collect();
        let t = thin_log_x(&p, 500);
        assert!(t.len() <= 1000, "{} points", t.len());
        // The first decade (0.01–0.1 Hz: 10 bins) is kept point by point.
        assert_eq!(t.iter().filter(|q| q.0 < 0.1).count(), 9);
        assert!(t.iter().any(|q| q.1 == 40.0 && (q.0 - 1000.0).abs() < 1e-9));
        assert!(t.windows(2).all(|w| w[0].0 <= w[1].0), "x ascending");
    }
}
