//! The papers' figures for what a bag contains (`flexstage analyse <bag> --plots DIR`):
//!
//! | file | when | figure |
//! |---|---|---|
//! | `circle_radial_error` | circle | radial tracking error vs angle (paper 000 Figs. 18, 20) |
//! | `circle_polar_radius` | circle | measured radius vs angle, polar |
//! | `circle_roundness` | circle | roundness polar profile about the LSC, raw and 50 UPR (paper 002 Fig. 18) |
//! | `preload_displacement` | circle + actuator_state + joint_states | δ_pr of each chain vs time (paper 000 Fig. 19) |
//! | `driving_error` | `cmd:<a>` + `meas:<a>.sensor` | command − embedded sensor (paper 000 Figs. 21, 22) |
//! | `step_response_<axis>` | steps | command, measurement and error vs time (step / pyramid) |
//! | `scan_<axis>` | scans | r, y and r − y over the evaluated periods |
//!
//! [`bode_chart`] draws an identified response (measured points + second-order fit).

use std::f64::consts::PI;
use std::path::{Path, PathBuf};

use flexstage_core::metrics::roundness::roundness;
use flexstage_core::stages::dfm_1dof::identify::{FrfPoint, SecondOrderFit};
use flexstage_core::timeseries::{ChannelKind, TimeSeries};

use crate::circle::radial_error_vs_angle;
use crate::plot::bode::{BodeChart, Response};
use crate::plot::line::{Curve, LineChart, Panel};
use crate::plot::polar::{PolarChart, PolarCurve};
use crate::plot::{display_scale, save};
use crate::{AnalyseError, Analysis};

const SIZE: (u32, u32) = (1000, 620);
const POLAR: (u32, u32) = (940, 700);

fn max_abs(v: impl Iterator<Item = f64>) -> f64 {
    v.fold(0.0, |m, x| m.max(x.abs()))
}

fn chan<'a>(s: &'a TimeSeries, kind: ChannelKind, name: &str) -> Option<&'a [f64]> {
    s.get(kind, name).map(|c| c.values.as_slice())
}

/// Write every figure the analysis supports into `dir` (created); returns the files.
pub fn write_figures(a: &Analysis, dir: &Path) -> Result<Vec<PathBuf>, AnalyseError> {
    std::fs::create_dir_all(dir)
        .map_err(|e| AnalyseError::Plot(format!("{}: {e}", dir.display())))?;
    let s = &a.series.series;
    let mut out = Vec::new();
    if let Some(c) = &a.circle {
        let mut e = radial_error_vs_angle(s, c);
        e.sort_by(|a, b| a.0.total_cmp(&b.0));
        let binned = bin_mean(&e, 360);
        let (k, u) = display_scale("m", max_abs(e.iter().map(|p| p.1)));
        let deg = |p: &[(f64, f64)]| p.iter().map(|&(a, v)| (a.to_degrees(), v * k)).collect();
        let title = format!(
            "Radial tracking error, {:.0} µm circle at {:.2} µm/s",
            2e6 * c.radius_m,
            c.speed_m_s * 1e6
        );
        let ch = LineChart::single(
            &title,
            "angle about the circle centre [°]",
            &format!("radial error ‖p − c‖ − R [{u}]"),
            vec![
                Curve {
                    label: "measured (fused probes)".into(),
                    points: deg(&e),
                },
                Curve {
                    label: "mean per 1°".into(),
                    points: deg(&binned),
                },
            ],
        );
        out.extend(save(&ch, &dir.join("circle_radial_error"), SIZE)?);
        let radius = |p: &[(f64, f64)]| {
            p.iter()
                .map(|&(a, v)| (a, (c.radius_m + v) * 1e6))
                .collect()
        };
        let polar = PolarChart {
            title: "Measured radius vs angle".into(),
            value_label: "radius [µm]".into(),
            curves: vec![
                PolarCurve {
                    label: "measured".into(),
                    points: radius(&e),
                },
                PolarCurve {
                    label: "mean per 1°".into(),
                    points: radius(&binned),
                },
            ],
        };
        out.extend(save(&polar, &dir.join("circle_polar_radius"), POLAR)?);
        let (mx, my) = (
            chan(s, ChannelKind::Measurement, "x").unwrap_or_default(),
            chan(s, ChannelKind::Measurement, "y").unwrap_or_default(),
        );
        let pts: Vec<[f64; 2]> = c.revolution.clone().map(|i| [mx[i], my[i]]).collect();
        let raw = roundness(&pts, 720, None).map_err(|e| AnalyseError::Metric(e.to_string()))?;
        let f50 =
            roundness(&pts, 720, Some(50.0)).map_err(|e| AnalyseError::Metric(e.to_string()))?;
        let (k, u) = display_scale("m", raw.peak_to_valley_m);
        let curve = |r: &flexstage_core::metrics::roundness::Roundness, name: &str| PolarCurve {
            label: format!("{name}: RONt {:.1} {u}", r.peak_to_valley_m * k),
            points: r
                .profile
                .angles_rad
                .iter()
                .zip(&r.profile.deviations_m)
                .map(|(&ang, &d)| (ang, d * k))
                .collect(),
        };
        let polar = PolarChart {
            title: "Roundness profile about the least-squares circle".into(),
            value_label: format!("deviation [{u}]"),
            curves: vec![curve(&raw, "unfiltered"), curve(&f50, "50 UPR Gaussian")],
        };
        out.extend(save(&polar, &dir.join("circle_roundness"), POLAR)?);
        if let (Some(ratio), Some(_)) = (a.preload_ratio, c.first_dlm_variation_m) {
            let mut curves = Vec::new();
            for i in 1..=3 {
                if let (Some(o), Some(p)) = (
                    chan(s, ChannelKind::Aux, &format!("ppca_{i}.output")),
                    chan(s, ChannelKind::Measurement, &format!("ppca_{i}")),
                ) {
                    curves.push(Curve {
                        label: format!("chain {i}"),
                        points: (0..s.len())
                            .map(|j| (s.time[j], ratio * (o[j] - p[j]) * 1e9))
                            .collect(),
                    });
                }
            }
            let ch = LineChart::single(
                "External preload displacement δ_pr",
                "t [s]",
                "δ_pr [nm]",
                curves,
            );
            out.extend(save(&ch, &dir.join("preload_displacement"), SIZE)?);
        }
    }
    let mut driving = Vec::new();
    for cmd in s.of_kind(ChannelKind::Command) {
        if let Some(sensor) = chan(s, ChannelKind::Measurement, &format!("{}.sensor", cmd.name)) {
            driving.push((cmd, sensor));
        }
    }
    if !driving.is_empty() {
        let unit = driving[0].0.unit.clone();
        let errs: Vec<Vec<f64>> = driving
            .iter()
            .map(|(c, m)| c.values.iter().zip(m.iter()).map(|(a, b)| a - b).collect())
            .collect();
        let (k, u) = display_scale(&unit, max_abs(errs.iter().flatten().copied()));
        let curves = driving
            .iter()
            .zip(&errs)
            .map(|((c, _), e)| Curve {
                label: c.name.clone(),
                points: s.time.iter().zip(e).map(|(&t, &v)| (t, v * k)).collect(),
            })
            .collect();
        let ch = LineChart::single(
            "Actuator driving error (command − embedded sensor)",
            "t [s]",
            &format!("driving error [{u}]"),
            curves,
        );
        out.extend(save(&ch, &dir.join("driving_error"), SIZE)?);
    }
    let mut axes: Vec<&str> = a.steps.iter().map(|st| st.axis.as_str()).collect();
    axes.dedup();
    for axis in axes {
        out.extend(response_figure(
            s,
            axis,
            "Step response",
            &format!("step_response_{axis}"),
            None,
            dir,
        )?);
    }
    for sc in &a.scans {
        let title = format!(
            "Scan {:.2} Hz, max |r − y| over {} periods",
            sc.frequency_hz, sc.periods
        );
        out.extend(response_figure(
            s,
            &sc.axis,
            &title,
            &format!("scan_{}", sc.axis),
            Some((sc.from_s, sc.to_s)),
            dir,
        )?);
    }
    Ok(out)
}

/// Mean of `p` (angle [rad], value) in `bins` equal angular cells (empty cells left out).
fn bin_mean(p: &[(f64, f64)], bins: usize) -> Vec<(f64, f64)> {
    let mut sum = vec![(0.0, 0usize); bins];
    for &(a, v) in p {
        let b = ((a / (2.0 * PI) * bins as f64) as usize).min(bins - 1);
        sum[b].0 += v;
        sum[b].1 += 1;
    }
    sum.iter()
        .enumerate()
        .filter(|(_, s)| s.1 > 0)
        .map(|(b, s)| ((b as f64 + 0.5) * 2.0 * PI / bins as f64, s.0 / s.1 as f64))
        .collect()
}

/// Command and measurement (top) and their difference (bottom) of one axis.
fn response_figure(
    s: &TimeSeries,
    axis: &str,
    title: &str,
    file: &str,
    span: Option<(f64, f64)>,
    dir: &Path,
) -> Result<Vec<PathBuf>, AnalyseError> {
    let (Some(c), Some(m)) = (
        s.get(ChannelKind::Command, axis),
        s.get(ChannelKind::Measurement, axis),
    ) else {
        return Ok(Vec::new());
    };
    let idx: Vec<usize> = (0..s.len())
        .filter(|&k| span.is_none_or(|(a, b)| s.time[k] >= a && s.time[k] < b))
        .collect();
    let (k, u) = display_scale(&c.unit, max_abs(c.values.iter().copied()));
    let err: Vec<f64> = idx.iter().map(|&i| c.values[i] - m.values[i]).collect();
    let (ke, ue) = display_scale(&c.unit, max_abs(err.iter().copied()));
    let series = |v: &[f64], kk: f64| idx.iter().map(|&i| (s.time[i], v[i] * kk)).collect();
    let ch = LineChart {
        title: format!("{title}, axis {axis}"),
        x_label: "t [s]".into(),
        panels: vec![
            Panel {
                y_label: format!("{axis} [{u}]"),
                curves: vec![
                    Curve {
                        label: "command r".into(),
                        points: series(&c.values, k),
                    },
                    Curve {
                        label: "measured y".into(),
                        points: series(&m.values, k),
                    },
                ],
            },
            Panel {
                y_label: format!("r − y [{ue}]"),
                curves: vec![Curve {
                    label: String::new(),
                    points: idx
                        .iter()
                        .zip(&err)
                        .map(|(&i, &e)| (s.time[i], e * ke))
                        .collect(),
                }],
            },
        ],
    };
    save(&ch, &dir.join(file), (1000, 720))
}

/// Bode chart of measured frequency-response points and, optionally, a second-order fit
/// (core dfm_1dof::identify), magnitude in dB re 1 `unit`.
pub fn bode_chart(
    title: &str,
    unit: &str,
    points: &[FrfPoint],
    fit: Option<&SecondOrderFit>,
) -> BodeChart {
    let db = |h: f64| 20.0 * h.log10();
    let mut responses = vec![Response {
        label: "measured (stepped sine)".into(),
        points: points
            .iter()
            .map(|p| (p.f, db(p.h.norm()), p.h.arg().to_degrees()))
            .collect(),
        markers: true,
    }];
    if let Some(g) = fit {
        let (f0, f1) = (
            points.first().map_or(1.0, |p| p.f),
            points.last().map_or(10.0, |p| p.f),
        );
        let pts = (0..400)
            .map(|i| {
                let f = f0 * (f1 / f0).powf(i as f64 / 399.0);
                let h = g.eval(2.0 * PI * f);
                (f, db(h.norm()), h.arg().to_degrees())
            })
            .collect();
        responses.push(Response {
            label: format!(
                "fit b/(s² + a₁s + a₀): f_n {:.2} Hz, ζ {:.4}",
                g.omega_n() / (2.0 * PI),
                g.zeta()
            ),
            points: pts,
            markers: false,
        });
    }
    BodeChart {
        title: title.into(),
        magnitude_label: format!("magnitude [dB re 1 {unit}]"),
        responses,
    }
}
