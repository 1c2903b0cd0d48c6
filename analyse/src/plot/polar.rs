//! Polar chart of a quantity against angle, drawn like a roundness chart (paper 002 Fig. 18):
//! the value axis runs outwards from an inner ring (the lowest grid value) to the outer ring,
//! so small deviations of a large radius stay visible. Rings are labelled with their value,
//! spokes every 30° with the angle.

use plotters::coord::Shift;
use plotters::prelude::*;

use super::{e2s, Chart, COLOURS, FAMILY};

/// One curve: (angle [rad], value [axis unit]).
#[derive(Debug, Clone, PartialEq)]
pub struct PolarCurve {
    /// Legend text.
    pub label: String,
    /// Points.
    pub points: Vec<(f64, f64)>,
}

/// The chart.
#[derive(Debug, Clone, PartialEq)]
pub struct PolarChart {
    /// Title.
    pub title: String,
    /// Value label with unit, e.g. "radial error [nm]".
    pub value_label: String,
    /// Curves.
    pub curves: Vec<PolarCurve>,
}

/// Inner radius of the value axis [fraction of the outer ring].
const INNER: f64 = 0.25;

/// Grid values covering [lo, hi]: 1-2-5 steps, 4–8 rings.
fn rings(lo: f64, hi: f64) -> Vec<f64> {
    let span = (hi - lo).max(1e-300);
    let raw = span / 5.0;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| span / s <= 6.0)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).floor() * step;
    let mut v = Vec::new();
    let mut x = first;
    while x < hi + step * 0.999 {
        v.push(x);
        x += step;
    }
    v
}

impl Chart for PolarChart {
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String> {
        let area = area.titled(&self.title, (FAMILY, 22)).map_err(e2s)?;
        let (w, h) = area.dim_in_pixel();
        // A square plot on the left, legend and axis note on the right.
        let side = w.min(h) as i32;
        let (plot, side_area) = area.split_horizontally(side);
        let (lo, hi) = self
            .curves
            .iter()
            .flat_map(|c| c.points.iter().map(|p| p.1))
            .filter(|v| v.is_finite())
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
        let (lo, hi) = if lo < hi {
            (lo, hi)
        } else {
            (lo - 1.0, lo + 1.0)
        };
        let grid = rings(lo, hi);
        let (g0, g1) = (grid[0], *grid.last().unwrap_or(&hi));
        let rad = |v: f64| INNER + (1.0 - INNER) * (v - g0) / (g1 - g0);
        let mut ch = ChartBuilder::on(&plot)
            .margin(28)
            .build_cartesian_2d(-1.08..1.08f64, -1.08..1.08f64)
            .map_err(e2s)?;
        let grey = RGBColor(170, 170, 170);
        for (i, &g) in grid.iter().enumerate() {
            let r = rad(g);
            let ring: Vec<(f64, f64)> = (0..=360)
                .map(|k| {
                    let a = (k as f64).to_radians();
                    (r * a.cos(), r * a.sin())
                })
                .collect();
            let style = if i == 0 || i + 1 == grid.len() {
                BLACK.stroke_width(1)
            } else {
                grey.stroke_width(1)
            };
            ch.draw_series(std::iter::once(PathElement::new(ring, style)))
                .map_err(e2s)?;
            let a = 75f64.to_radians();
            ch.draw_series(std::iter::once(Text::new(
                format!("{}", trim(g)),
                (r * a.cos() + 0.01, r * a.sin()),
                (FAMILY, 13).into_font().color(&RGBColor(60, 60, 60)),
            )))
            .map_err(e2s)?;
        }
        for k in 0..12 {
            let a = (30.0 * k as f64).to_radians();
            ch.draw_series(std::iter::once(PathElement::new(
                vec![(INNER * a.cos(), INNER * a.sin()), (a.cos(), a.sin())],
                grey.stroke_width(1),
            )))
            .map_err(e2s)?;
            let anchor = (1.04 * a.cos() - 0.045, 1.04 * a.sin() + 0.02);
            ch.draw_series(std::iter::once(Text::new(
                format!("{}°", 30 * k),
                anchor,
                (FAMILY, 13),
            )))
            .map_err(e2s)?;
        }
        for (k, c) in self.curves.iter().enumerate() {
            let col = COLOURS[k % COLOURS.len()];
            let mut pts: Vec<(f64, f64)> = c
                .points
                .iter()
                .map(|&(a, v)| (rad(v) * a.cos(), rad(v) * a.sin()))
                .collect();
            if let Some(&p0) = pts.first() {
                pts.push(p0);
            }
            // Thick polylines of dense noisy data spike in the bitmap backend: 1 px then.
            let width = if pts.len() > 600 { 1 } else { 2 };
            ch.draw_series(std::iter::once(PathElement::new(
                super::line::thin_path(&pts, 6000),
                col.stroke_width(width),
            )))
            .map_err(e2s)?;
        }
        // Side panel: axis note and legend.
        let (_, sh) = side_area.dim_in_pixel();
        let mut y = (sh / 3) as i32;
        side_area
            .draw(&Text::new(self.value_label.clone(), (5, y), (FAMILY, 16)))
            .map_err(e2s)?;
        y += 22;
        side_area
            .draw(&Text::new(
                format!("rings {} … {}", trim(g0), trim(g1)),
                (5, y),
                (FAMILY, 14),
            ))
            .map_err(e2s)?;
        for (k, c) in self.curves.iter().enumerate() {
            y += 26;
            let col = COLOURS[k % COLOURS.len()];
            side_area
                .draw(&PathElement::new(
                    vec![(5, y + 8), (30, y + 8)],
                    col.stroke_width(3),
                ))
                .map_err(e2s)?;
            side_area
                .draw(&Text::new(c.label.clone(), (36, y), (FAMILY, 14)))
                .map_err(e2s)?;
        }
        Ok(())
    }
}

/// A grid value without float noise.
fn trim(v: f64) -> String {
    let s = format!("{:.6}", v);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.into()
    }
}
