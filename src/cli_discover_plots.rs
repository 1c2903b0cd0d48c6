//! The figures of `flexstage discover --report DIR`, drawn with the analyse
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

use std::ops::Range;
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

/// The traces the figures draw: the prepared record (noise floor estimated from the nominal
/// residual), both models' simulated channels and their residuals.
struct Traces<'a> {
    model: &'a ReplayModel,
    data: Prepared,
    nominal: Vec<Vec<f64>>,
    ext: Vec<Vec<f64>>,
    before: Vec<Vec<f64>>,
    after: Vec<Vec<f64>>,
}

impl<'a> Traces<'a> {
    fn new(
        model: &'a ReplayModel,
        extended: &ReplayModel,
        ts: &TimeSeries,
        train: (f64, f64),
    ) -> Result<Self, String> {
        let mut data = Prepared::new(model, ts, train).map_err(|e| e.to_string())?;
        let unsim = |m: &ReplayModel| {
            simulate(m, &m.effects, &data.sig)
                .ok_or_else(|| format!("figures: model {} cannot be simulated", m.id))
        };
        let nominal_sim = unsim(model)?;
        let ext = unsim(extended)?.meas;
        let before = residual(&data, &nominal_sim.meas);
        flexstage_core::discovery::staircase::estimate_noise(model, &mut data, &nominal_sim);
        let after = residual(&data, &ext);
        Ok(Traces {
            model,
            data,
            nominal: nominal_sim.meas,
            ext,
            before,
            after,
        })
    }

    fn time(&self) -> &[f64] {
        &self.data.sig.time
    }

    /// Channel `s` measured, nominal- and extended-simulated over the samples `w`, with the
    /// training boundaries that fall inside it.
    fn signal_panel(&self, s: usize, w: Range<usize>) -> Panel {
        let (t, d) = (self.time(), &self.data);
        let sensor = &self.model.sensors[s];
        let (k, u) = display_scale(&sensor.unit, max_abs(&d.meas[s]));
        let m = series(&t[w.clone()], &d.meas[s][w.clone()], k);
        let (lo, hi) = m
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), p| {
                (a.min(p.1), b.max(p.1))
            });
        let mut curves = vec![
            curve("measured", m),
            curve(
                "nominal model",
                series(&t[w.clone()], &self.nominal[s][w.clone()], k),
            ),
            curve(
                "extended model",
                series(&t[w.clone()], &self.ext[s][w.clone()], k),
            ),
        ];
        curves.extend(boundaries(t, d.train, lo, hi).into_iter().filter(|c| {
            let x = c.points[0].0;
            x >= t[w.start] && x <= t[w.end - 1]
        }));
        Panel {
            y_label: format!("{} [{u}]", sensor.name),
            curves,
        }
    }

    /// Channel `s`'s residual before and after over the ±2σ noise band.
    fn residual_panel(&self, s: usize) -> Panel {
        let (t, d) = (self.time(), &self.data);
        let (before, after) = (&self.before[s], &self.after[s]);
        let sensor = &self.model.sensors[s];
        let (k, u) = display_scale(&sensor.unit, max_abs(before).max(max_abs(after)));
        let sigma = d.sigma[s];
        // The band first, so the residuals are drawn over it.
        let mut curves = vec![
            band("±2σ noise floor", t[0], t[t.len() - 1], 2.0 * sigma * k),
            curve("before (nominal)", series(t, before, k)),
            curve("after (extended)", series(t, after, k)),
        ];
        let r = max_abs(before) * k;
        curves.extend(boundaries(t, d.train, -r, r));
        Panel {
            y_label: format!("{} [{u}]", sensor.name),
            curves,
        }
    }

    /// Channel `s`'s residual after alone, on its own scale: is what is left white noise at
    /// the floor?
    fn residual_after_panel(&self, s: usize) -> Panel {
        let (t, d) = (self.time(), &self.data);
        let after = &self.after[s];
        let sensor = &self.model.sensors[s];
        let sigma = d.sigma[s];
        let (k, u) = display_scale(&sensor.unit, max_abs(after).max(2.0 * sigma));
        let mut curves = vec![
            curve("after (extended)", series(t, after, k)),
            band("±2σ noise floor", t[0], t[t.len() - 1], 2.0 * sigma * k),
        ];
        let r = max_abs(after).max(2.0 * sigma) * k;
        curves.extend(boundaries(t, d.train, -r, r));
        Panel {
            y_label: format!("{} [{u}]", sensor.name),
            curves,
        }
    }

    /// Autocorrelation of channel `s`'s noise-normalised held-out residual before and after.
    fn autocorrelation_panel(&self, s: usize) -> Panel {
        let d = &self.data;
        let sigma = d.sigma[s];
        let norm = |r: &[f64]| -> Vec<f64> { held(r, d.train).iter().map(|v| v / sigma).collect() };
        let (hb, ha) = (norm(&self.before[s]), norm(&self.after[s]));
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
        Panel {
            y_label: format!("{} [-]", self.model.sensors[s].name),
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
        }
    }

    /// Amplitude spectrum of channel `s`'s residual before and after, and its reference unit.
    /// Scaled by the noise floor, so every channel of a unit kind (m, rad) shares one
    /// reference and the title can name it.
    fn spectrum_panel(&self, s: usize) -> (Panel, String) {
        let d = &self.data;
        let sensor = &self.model.sensors[s];
        let sigma = d.sigma[s];
        let (k, u) = display_scale(&sensor.unit, sigma);
        let panel = Panel {
            // The reference unit goes to the title: "<name> [dB re 1 µrad]" overflows the axis.
            y_label: format!("{} [dB]", sensor.name),
            curves: vec![
                curve(
                    "before (nominal)",
                    amplitude_db(&self.before[s], d.sig.dt_s, k),
                ),
                curve(
                    "after (extended)",
                    amplitude_db(&self.after[s], d.sig.dt_s, k),
                ),
                // Last, so the noisy spectra do not hide it.
                white_floor(&self.before[s], d.sig.dt_s, sigma, k),
            ],
        };
        (panel, u)
    }

    /// A window of [`ZOOM`] samples about the held-out start, where single cycles are visible.
    fn zoom_window(&self) -> Range<usize> {
        let n = self.time().len();
        let train = self.data.train;
        let centre = if train.1 < n { train.1 } else { train.0 };
        let lo = centre.saturating_sub(ZOOM / 2).min(n.saturating_sub(ZOOM));
        lo..(lo + ZOOM).min(n)
    }
}

/// The panels of every figure, one per shown channel.
#[derive(Default)]
struct Panels {
    overlay: Vec<Panel>,
    zoom: Vec<Panel>,
    resid: Vec<Panel>,
    resid_after: Vec<Panel>,
    acf: Vec<Panel>,
    spec: Vec<Panel>,
    /// Reference units of the spectra, in order of first appearance.
    spec_units: Vec<String>,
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
    let tr = Traces::new(model, extended, ts, train)?;
    let t = tr.time();
    let shown = model.sensors.len().min(MAX_PANELS);
    let zoom_window = tr.zoom_window();
    let mut p = Panels::default();
    for s in 0..shown {
        p.overlay.push(tr.signal_panel(s, 0..t.len()));
        p.zoom.push(tr.signal_panel(s, zoom_window.clone()));
        p.resid.push(tr.residual_panel(s));
        p.resid_after.push(tr.residual_after_panel(s));
        p.acf.push(tr.autocorrelation_panel(s));
        let (panel, u) = tr.spectrum_panel(s);
        if !p.spec_units.contains(&u) {
            p.spec_units.push(u);
        }
        p.spec.push(panel);
    }
    let zoom_span = (
        t[zoom_window.start],
        t[zoom_window.end - 1],
        zoom_window.len(),
    );
    save_all(model, p, shown, zoom_span, dir)
}

/// Save the six figures of [`write_figures`] from their panels (`shown` channels; the zoom
/// window from, to [s] and its samples).
fn save_all(
    model: &ReplayModel,
    p: Panels,
    np: usize,
    (zoom_from, zoom_to, zoom_samples): (f64, f64, usize),
    dir: &Path,
) -> Result<Vec<Figure>, String> {
    let more = if model.sensors.len() > MAX_PANELS {
        format!(" (first {MAX_PANELS} of {} channels)", model.sensors.len())
    } else {
        String::new()
    };
    let chart = |title: String, x_label: &str, panels: Vec<Panel>| LineChart {
        title,
        x_label: x_label.into(),
        panels: legend_once(panels),
    };
    let id = &model.id;
    Ok(vec![
        save_png(
            &chart(
                format!("{id}: measured vs simulated{more}"),
                "t [s]",
                p.overlay,
            ),
            np,
            dir,
            "overlay",
            Section::MeasuredVsSimulated,
            "Measured vs nominal-simulated vs extended-simulated channels over time; vertical line: start of the held-out part".into(),
        )?,
        save_png(
            &chart(
                format!("{id}: measured vs simulated, {zoom_from:.3}–{zoom_to:.3} s{more}"),
                "t [s]",
                p.zoom,
            ),
            np,
            dir,
            "overlay_zoom",
            Section::MeasuredVsSimulated,
            format!("The same, zoomed to {zoom_samples} samples about the start of the held-out part"),
        )?,
        save_png(
            &chart(
                format!("{id}: residual (measured − simulated) before and after{more}"),
                "t [s]",
                p.resid,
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
                p.resid_after,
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
                p.acf,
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
                    p.spec_units.join(" or 1 ")
                ),
                "f [Hz]",
                p.spec,
            )),
            np,
            dir,
            "residual_spectrum",
            Section::ResidualDiagnostics,
            "Amplitude spectrum of the residual (Hann window, first ≤ 2¹⁸ samples), before and after; spectral peaks = unmodelled periodic content".into(),
        )?,
    ])
}
