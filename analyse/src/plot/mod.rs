//! A small generic plot module: [`line::LineChart`] (x–y curves with units), [`polar::PolarChart`]
//! (a quantity against angle, roundness-chart style) and [`bode::BodeChart`] (magnitude and
//! phase against log frequency). Each chart is drawn to SVG and PNG by [`save`]. Text uses the
//! embedded DejaVu Sans (assets/, Bitstream Vera licence), so PNGs render the same on a
//! machine without system fonts.
//!
//! Values are given in the unit printed on the axis: use [`display_scale`] to turn SI values
//! into nm, µm, µrad, … first.

pub mod bode;
pub mod line;
pub mod polar;

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::AnalyseError;

static FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");

/// Font family registered for every chart.
pub const FAMILY: &str = "sans-serif";

fn ensure_font() -> Result<(), AnalyseError> {
    static DONE: OnceLock<bool> = OnceLock::new();
    let ok = *DONE
        .get_or_init(|| plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_ok());
    if ok {
        Ok(())
    } else {
        Err(AnalyseError::Plot(
            "embedded font DejaVuSans.ttf is invalid".into(),
        ))
    }
}

/// Curve colours (colour-blind-safe Okabe–Ito order).
pub const COLOURS: [RGBColor; 6] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
];

/// A chart drawable on any plotters backend.
pub trait Chart {
    /// Draw on `area`.
    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> Result<(), String>;
}

/// Write `chart` as `<stem>.svg` and `<stem>.png` of `size` pixels; returns both paths.
pub fn save(
    chart: &impl Chart,
    stem: &Path,
    size: (u32, u32),
) -> Result<Vec<PathBuf>, AnalyseError> {
    ensure_font()?;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let err = |p: &Path, e: String| AnalyseError::Plot(format!("{}: {e}", p.display()));
    {
        let area = SVGBackend::new(&svg, size).into_drawing_area();
        area.fill(&WHITE).map_err(|e| err(&svg, e.to_string()))?;
        chart.draw(&area).map_err(|e| err(&svg, e))?;
        area.present().map_err(|e| err(&svg, e.to_string()))?;
    }
    {
        let area = BitMapBackend::new(&png, size).into_drawing_area();
        area.fill(&WHITE).map_err(|e| err(&png, e.to_string()))?;
        chart.draw(&area).map_err(|e| err(&png, e))?;
        area.present().map_err(|e| err(&png, e.to_string()))?;
    }
    // The bitmap backend reports write failures only on present; check the files exist.
    for p in [&svg, &png] {
        if !p.exists() {
            return Err(err(p, "not written".into()));
        }
    }
    Ok(vec![svg, png])
}

/// Factor and unit label to show SI values of `unit` whose magnitude is about `max_abs`:
/// m → nm/µm/mm, rad → µrad/mrad, others unchanged.
pub fn display_scale(unit: &str, max_abs: f64) -> (f64, String) {
    match unit {
        "m" if max_abs < 2e-6 => (1e9, "nm".into()),
        "m" if max_abs < 2e-3 => (1e6, "µm".into()),
        "m" => (1e3, "mm".into()),
        "rad" if max_abs < 2e-3 => (1e6, "µrad".into()),
        "rad" => (1e3, "mrad".into()),
        u => (1.0, u.to_string()),
    }
}

/// Range [lo, hi] of `values` widened by 5 % (and made non-empty).
pub fn padded_range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (lo, hi) = values
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        lo.abs().max(1.0) * 0.05
    };
    (lo - pad, hi + pad)
}

pub(crate) fn e2s<E: std::fmt::Debug>(e: E) -> String {
    format!("{e:?}")
}
