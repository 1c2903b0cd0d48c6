//! The figures of `flexstage discover --report DIR` (issue 8 step 5), drawn with the analyse
//! crate's line charts (SVG + PNG, embedded font) and linked from discovery.md:
//!
//! | file | panels (one per measured channel, at most 6) |
//! |---|---|
//! | `overlay` | measured, nominal-simulated and extended-simulated vs time; training/held-out boundary |
//! | `overlay_zoom` | the same over 1000 samples about the held-out start |
//! | `residual` | measured − simulated before (nominal) and after (extended) vs time; ±2σ noise-floor band |
//! | `residual_after` | the extended model's residual alone, on its own scale, ±2σ band |
//! | `residual_diagnostics` | autocorrelation of the noise-normalised held-out residual before/after, lags 1…50, ±1.96/√n band |
//! | `residual_spectrum` | amplitude spectrum of the residual before/after (Hann window), dB re 1 display unit |
//!
//! The simulated channels are re-run here from the models (the engine does not keep them):
//! the nominal model with its own effects, the extended model with the accepted ones.

use std::path::Path;

use flexstage_analyse::plot::line::{thin, thin_log_x, Curve, LineChart, LogX, Panel};
use flexstage_analyse::plot::{display_scale, save, Chart};
use flexstage_core::discovery::data::Prepared;
use flexstage_core::discovery::diagnostics::spectrum;
use flexstage_core::discovery::evidence::residual;
use flexstage_core::discovery::markdown::{Figure, Section};
use flexstage_core::discovery::model::ReplayModel;
use flexstage_core::discovery::simulate::simulate;
use flexstage_core::timeseries::TimeSeries;

/// At most this many channels are drawn (one panel each).
const MAX_PANELS: usize = 6;
/// Points per curve handed to the chart (min/max per bucket, so spikes survive).
const POINTS: usize = 4000;
/// Autocorrelation lags shown.
const LAGS: usize = 50;
/// Log-spaced frequency cells of the spectrum figure.
const LOG_CELLS: usize = 1500;
/// Samples in the zoomed overlay.
const ZOOM: usize = 1000;
/// Width of every figure [px]; height grows with the panels.
const WIDTH: u32 = 1200;

fn max_abs<'a>(v: impl IntoIterator<Item = &'a f64>) -> f64 {
    v.into_iter()
        .filter(|x| x.is_finite())
        .fold(0.0, |m, x| m.max(x.abs()))
}

/// (t, k·y) thinned to [`POINTS`].
fn series(t: &[f64], y: &[f64], k: f64) -> Vec<(f64, f64)> {
    let p: Vec<(f64, f64)> = t.iter().zip(y).map(|(&t, &v)| (t, v * k)).collect();
    thin(&p, POINTS)
}

fn curve(label: &str, points: Vec<(f64, f64)>) -> Curve {
    Curve {
        label: label.into(),
        points,
    }
}

/// A closed rectangle x0..x1 × −h..h drawn as one curve (the chart has no fill primitive).
fn band(label: &str, x0: f64, x1: f64, h: f64) -> Curve {
    curve(label, vec![(x0, h), (x1, h), (x1, -h), (x0, -h), (x0, h)])
}

/// Vertical lines at the training-part boundaries inside the record, spanning `lo..hi`.
fn boundaries(t: &[f64], train: (usize, usize), lo: f64, hi: f64) -> Vec<Curve> {
    let n = t.len();
    let mut out = Vec::new();
    for (i, label) in [(train.0, "training starts"), (train.1, "held-out starts")] {
        if i > 0 && i < n {
            out.push(curve(label, vec![(t[i], lo), (t[i], hi)]));
        }
    }
    out
}

/// Autocorrelation r_k = c_k / c_0 of `x` (mean removed) for k = 0..=lags.
fn autocorrelation(x: &[f64], lags: usize) -> Vec<f64> {
    let n = x.len();
    let m = x.iter().sum::<f64>() / n.max(1) as f64;
    let d: Vec<f64> = x.iter().map(|v| v - m).collect();
    let c0: f64 = d.iter().map(|v| v * v).sum();
    (0..=lags.min(n.saturating_sub(1)))
        .map(|k| {
            if c0 > 0.0 {
                d[k..].iter().zip(&d).map(|(a, b)| a * b).sum::<f64>() / c0
            } else {
                0.0
            }
        })
        .collect()
}

/// Amplitude spectrum [dB re 1 display unit]: a sinusoid of amplitude A reads 20·log10(A·k).
/// [`spectrum`] is the Hann-windowed power |X|² of the first n ≤ 2¹⁸ samples; the Hann
/// window's coherent gain is n/2, so A = 2|X|/(n/2) = 4√P/n. Thinned on log-spaced frequency
/// cells (min and max of each), so the log axis shows the low decades and every peak.
fn amplitude_db(x: &[f64], dt_s: f64, k: f64) -> Vec<(f64, f64)> {
    let (f, p) = spectrum(x, dt_s);
    let n = x.len().min(1 << 18) as f64;
    let db = |p: f64| 20.0 * (4.0 * p.sqrt() / n * k).max(1e-12).log10();
    let pts: Vec<(f64, f64)> = f
        .iter()
        .zip(&p)
        .skip(1)
        .map(|(&f, &p)| (f, db(p)))
        .collect();
    thin_log_x(&pts, LOG_CELLS)
}

/// The level white noise of rms σ reads in [`amplitude_db`]: E|X|² = σ²·Σw² = σ²·3n/8 for
/// the Hann window, so 4√(3n/8)·σ/n.
fn white_floor(x: &[f64], dt_s: f64, sigma: f64, k: f64) -> Curve {
    let n = x.len().min(1 << 18) as f64;
    let db = 20.0
        * (4.0 * (3.0 * n / 8.0).sqrt() * sigma / n * k)
            .max(1e-12)
            .log10();
    let f_max = 0.5 / dt_s;
    let f_min = 1.0 / (x.len().min(1 << 18).next_power_of_two() as f64 * dt_s);
    curve("white noise at the floor σ", vec![(f_min, db), (f_max, db)])
}

/// Legends on the top panel only (every panel has the same curves).
fn legend_once(mut panels: Vec<Panel>) -> Vec<Panel> {
    for p in panels.iter_mut().skip(1) {
        for c in &mut p.curves {
            c.label.clear();
        }
    }
    panels
}

fn held(x: &[f64], train: (usize, usize)) -> Vec<f64> {
    x[..train.0].iter().chain(&x[train.1..]).copied().collect()
}

fn height(panels: usize) -> u32 {
    60 + 230 * panels.max(1) as u32
}

fn save_png(
    chart: &impl Chart,
    panels: usize,
    dir: &Path,
    stem: &str,
    section: Section,
    caption: String,
) -> Result<Figure, String> {
    save(chart, &dir.join(stem), (WIDTH, height(panels))).map_err(|e| e.to_string())?;
    Ok(Figure {
        section,
        file: format!("{stem}.png"),
        caption,
    })
}

/// Draw the figures of a discovery of `model` on `ts` (extended model `extended`, training
/// fractions `train`) into `dir`; returns them for [`flexstage_core::discovery::markdown::render`].
pub fn write_figures(
    model: &ReplayModel,
    extended: &ReplayModel,
    ts: &TimeSeries,
    train: (f64, f64),
    dir: &Path,
) -> Result<Vec<Figure>, String> {
    let mut data = Prepared::new(model, ts, train).map_err(|e| e.to_string())?;
    let unsim = |m: &ReplayModel| {
        simulate(m, &m.effects, &data.sig)
            .ok_or_else(|| format!("figures: model {} cannot be simulated", m.id))
    };
    let nominal_sim = unsim(model)?;
    let ext = unsim(extended)?.meas;
    let before = residual(&data, &nominal_sim.meas);
    flexstage_core::discovery::staircase::estimate_noise(model, &mut data, &nominal_sim);
    let nominal = nominal_sim.meas;
    let after = residual(&data, &ext);
    let t = &data.sig.time;
    let (t0, t1) = (t[0], t[t.len() - 1]);
    let shown: Vec<usize> = (0..model.sensors.len().min(MAX_PANELS)).collect();
    let more = if model.sensors.len() > MAX_PANELS {
        format!(" (first {MAX_PANELS} of {} channels)", model.sensors.len())
    } else {
        String::new()
    };
    let mut overlay = Vec::new();
    // A window of ZOOM samples about the held-out start, where single cycles are visible.
    let n = t.len();
    let centre = if data.train.1 < n {
        data.train.1
    } else {
        data.train.0
    };
    let lo = centre.saturating_sub(ZOOM / 2).min(n.saturating_sub(ZOOM));
    let zoom_window = lo..(lo + ZOOM).min(n);
    let mut zoom = Vec::new();
    let mut resid = Vec::new();
    let mut resid_after = Vec::new();
    let mut acf = Vec::new();
    let mut spec = Vec::new();
    let mut spec_units: Vec<String> = Vec::new();
    for &s in &shown {
        let sensor = &model.sensors[s];
        let (k, u) = display_scale(&sensor.unit, max_abs(&data.meas[s]));
        let panel = |w: std::ops::Range<usize>| {
            let m = series(&t[w.clone()], &data.meas[s][w.clone()], k);
            let (lo, hi) = m
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                    (a.min(p.1), b.max(p.1))
                });
            let mut curves = vec![
                curve("measured", m),
                curve(
                    "nominal model",
                    series(&t[w.clone()], &nominal[s][w.clone()], k),
                ),
                curve(
                    "extended model",
                    series(&t[w.clone()], &ext[s][w.clone()], k),
                ),
            ];
            curves.extend(boundaries(t, data.train, lo, hi).into_iter().filter(|c| {
                let x = c.points[0].0;
                x >= t[w.start] && x <= t[w.end - 1]
            }));
            Panel {
                y_label: format!("{} [{u}]", sensor.name),
                curves,
            }
        };
        overlay.push(panel(0..t.len()));
        zoom.push(panel(zoom_window.clone()));
        let (k, u) = display_scale(&sensor.unit, max_abs(&before[s]).max(max_abs(&after[s])));
        let sigma = data.sigma[s];
        // The band first, so the residuals are drawn over it.
        let mut curves = vec![
            band("±2σ noise floor", t0, t1, 2.0 * sigma * k),
            curve("before (nominal)", series(t, &before[s], k)),
            curve("after (extended)", series(t, &after[s], k)),
        ];
        let r = max_abs(&before[s]) * k;
        curves.extend(boundaries(t, data.train, -r, r));
        resid.push(Panel {
            y_label: format!("{} [{u}]", sensor.name),
            curves,
        });
        // After alone, on its own scale: is what is left white noise at the floor?
        let (k, u) = display_scale(&sensor.unit, max_abs(&after[s]).max(2.0 * sigma));
        let mut curves = vec![
            curve("after (extended)", series(t, &after[s], k)),
            band("±2σ noise floor", t0, t1, 2.0 * sigma * k),
        ];
        let r = max_abs(&after[s]).max(2.0 * sigma) * k;
        curves.extend(boundaries(t, data.train, -r, r));
        resid_after.push(Panel {
            y_label: format!("{} [{u}]", sensor.name),
            curves,
        });

        let norm =
            |r: &[f64]| -> Vec<f64> { held(r, data.train).iter().map(|v| v / sigma).collect() };
        let (hb, ha) = (norm(&before[s]), norm(&after[s]));
        let lag_curve = |label: &str, x: &[f64]| {
            curve(
                label,
                autocorrelation(x, LAGS)
                    .into_iter()
                    .enumerate()
                    .skip(1)
                    .map(|(i, r)| (i as f64, r))
                    .collect(),
            )
        };
        acf.push(Panel {
            y_label: format!("{} [-]", sensor.name),
            curves: vec![
                band(
                    "±1.96/√n (white)",
                    1.0,
                    LAGS as f64,
                    1.96 / (hb.len() as f64).sqrt(),
                ),
                lag_curve("before (nominal)", &hb),
                lag_curve("after (extended)", &ha),
            ],
        });

        // Scaled by the noise floor, so every channel of a unit kind (m, rad) shares one
        // reference and the title can name it.
        let (k, u) = display_scale(&sensor.unit, sigma);
        if !spec_units.contains(&u) {
            spec_units.push(u.clone());
        }
        spec.push(Panel {
            // The reference unit goes to the title: "<name> [dB re 1 µrad]" overflows the axis.
            y_label: format!("{} [dB]", sensor.name),
            curves: vec![
                curve(
                    "before (nominal)",
                    amplitude_db(&before[s], data.sig.dt_s, k),
                ),
                curve(
                    "after (extended)",
                    amplitude_db(&after[s], data.sig.dt_s, k),
                ),
                // Last, so the noisy spectra do not hide it.
                white_floor(&before[s], data.sig.dt_s, sigma, k),
            ],
        });
    }
    let chart = |title: String, x_label: &str, panels: Vec<Panel>| LineChart {
        title,
        x_label: x_label.into(),
        panels: legend_once(panels),
    };
    let id = &model.id;
    let np = shown.len();
    Ok(vec![
        save_png(
            &chart(
                format!("{id}: measured vs simulated{more}"),
                "t [s]",
                overlay,
            ),
            np,
            dir,
            "overlay",
            Section::MeasuredVsSimulated,
            "Measured vs nominal-simulated vs extended-simulated channels over time; vertical line: start of the held-out part".into(),
        )?,
        save_png(
            &chart(
                format!(
                    "{id}: measured vs simulated, {:.3}–{:.3} s{more}",
                    t[zoom_window.start],
                    t[zoom_window.end - 1]
                ),
                "t [s]",
                zoom,
            ),
            np,
            dir,
            "overlay_zoom",
            Section::MeasuredVsSimulated,
            format!("The same, zoomed to {} samples about the start of the held-out part", zoom_window.len()),
        )?,
        save_png(
            &chart(
                format!("{id}: residual (measured − simulated) before and after{more}"),
                "t [s]",
                resid,
            ),
            np,
            dir,
            "residual",
            Section::MeasuredVsSimulated,
            "Residual measured − simulated with the nominal (before) and the extended (after) model; box: ±2σ of the sensor noise floor".into(),
        )?,
        save_png(
            &chart(
                format!("{id}: residual after (extended model){more}"),
                "t [s]",
                resid_after,
            ),
            np,
            dir,
            "residual_after",
            Section::MeasuredVsSimulated,
            "Residual with the extended model alone, on its own scale; box: ±2σ of the sensor noise floor".into(),
        )?,
        save_png(
            &chart(
                format!("{id}: autocorrelation of the noise-normalised held-out residual{more}"),
                "lag [samples]",
                acf,
            ),
            np,
            dir,
            "residual_diagnostics",
            Section::ResidualDiagnostics,
            format!("Autocorrelation of the noise-normalised held-out residual, lags 1–{LAGS}, before and after; box: ±1.96/√n, where a white residual stays"),
        )?,
        save_png(
            &LogX(chart(
                format!(
                    "{id}: residual amplitude spectrum [dB re 1 {}]{more}",
                    spec_units.join(" or 1 ")
                ),
                "f [Hz]",
                spec,
            )),
            np,
            dir,
            "residual_spectrum",
            Section::ResidualDiagnostics,
            "Amplitude spectrum of the residual (Hann window, first ≤ 2¹⁸ samples), before and after; spectral peaks = unmodelled periodic content".into(),
        )?,
    ])
}
