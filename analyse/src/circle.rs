//! Paper 000's circle test from a recorded series: the same metrics and windows as the live
//! run (core `circle_run`), with the run's timing recovered from the set-points alone.
//!
//! The revolution is the longest stretch where `cmd:x`, `cmd:y` move (pauses of up to
//! `MAX_PAUSE_S` allowed: a node-recorded set-point is held between its updates, and a loaded
//! machine delays some by several periods; the paper's dwells are seconds). Its
//! set-points give the circle (least-squares centre and radius, core::metrics::roundness) and
//! the angular rate ω (straight-line fit of the unwrapped angle); the start time is where that
//! line leaves the start point, t_c = mean(t_k − φ_k/ω), and the end is t_c + 2π/|ω|. As in
//! `circle_run`: i0, i1 = the samples nearest t_c and t_c + 2π/|ω|, W = round(homing window /
//! Δt), metrics (core::metrics::circle) over samples [i0 − W, i1 + W) of `meas:x`, `meas:y`.
//! 1st-DLM variation: δ_pr,i = k_s/k_pr · (nominal output − port displacement) of chain i
//! (`aux:ppca_i.output` − `meas:ppca_i`, as `stage_sim` computes it, k_s the PPCA–preload series
//! stiffness), max − min over the revolution, worst chain.

use std::ops::Range;

use flexstage_core::metrics::circle::{circle_metrics, first_dlm_variation, CircleMetrics};
use flexstage_core::metrics::roundness::least_squares_circle;
use flexstage_core::timeseries::{ChannelKind, TimeSeries};

use crate::AnalyseError;

/// Longest pause of the set-point inside the revolution [s].
pub(crate) const MAX_PAUSE_S: f64 = 0.1;

/// Settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CircleOptions {
    /// Homing averaging window at each end [s] (paper runs: 5 s).
    pub homing_window_s: f64,
    /// k_s/k_pr of the chains [-], for the 1st-DLM variation; None = not computed.
    pub preload_ratio: Option<f64>,
}

impl Default for CircleOptions {
    fn default() -> Self {
        CircleOptions {
            homing_window_s: 5.0,
            preload_ratio: None,
        }
    }
}

/// The circle test found in a series.
#[derive(Debug, Clone, PartialEq)]
pub struct CircleAnalysis {
    /// Paper metrics on `meas:x`, `meas:y`.
    pub metrics: CircleMetrics,
    /// 1st-DLM variation [m] (None without actuator_state + joint_states or a ratio).
    pub first_dlm_variation_m: Option<f64>,
    /// Commanded centre [m].
    pub centre: [f64; 2],
    /// Commanded radius [m].
    pub radius_m: f64,
    /// Tangential speed |ω|·R [m/s].
    pub speed_m_s: f64,
    /// Start of the revolution t_c [s].
    pub start_s: f64,
    /// Revolution period 2π/|ω| [s].
    pub period_s: f64,
    /// Samples of the revolution.
    pub revolution: Range<usize>,
    /// Homing window [samples].
    pub window: usize,
}

fn values<'a>(s: &'a TimeSeries, kind: ChannelKind, name: &str) -> Option<&'a [f64]> {
    s.get(kind, name).map(|c| c.values.as_slice())
}

fn nearest(time: &[f64], t: f64) -> usize {
    let k = time.partition_point(|&x| x < t);
    if k == 0 {
        0
    } else if k >= time.len() {
        time.len() - 1
    } else if (time[k] - t).abs() < (t - time[k - 1]).abs() {
        k
    } else {
        k - 1
    }
}

/// Every stretch of moving set-points, pauses of ≤ MAX_PAUSE_S bridged, in time order.
pub(crate) fn motion_stretches(time: &[f64], cx: &[f64], cy: &[f64]) -> Vec<Range<usize>> {
    let mut out: Vec<Range<usize>> = Vec::new();
    for k in 1..cx.len() {
        if cx[k] != cx[k - 1] || cy[k] != cy[k - 1] {
            match out.last_mut() {
                Some(r) if time[k] - time[r.end - 1] <= MAX_PAUSE_S => r.end = k + 1,
                _ => out.push(k..k + 1),
            }
        }
    }
    out
}

/// The longest stretch of moving set-points (the first of equal ones).
fn longest_motion(time: &[f64], cx: &[f64], cy: &[f64]) -> Option<Range<usize>> {
    let mut best: Option<Range<usize>> = None;
    for r in motion_stretches(time, cx, cy) {
        if best.as_ref().is_none_or(|b| r.len() > b.len()) {
            best = Some(r);
        }
    }
    best
}

/// Find the circle revolution and compute the paper metrics; Ok(None) if the series has no
/// set-point circle.
pub fn analyse_circle(
    s: &TimeSeries,
    opts: &CircleOptions,
) -> Result<Option<CircleAnalysis>, AnalyseError> {
    let (Some(cx), Some(cy), Some(mx), Some(my)) = (
        values(s, ChannelKind::Command, "x"),
        values(s, ChannelKind::Command, "y"),
        values(s, ChannelKind::Measurement, "x"),
        values(s, ChannelKind::Measurement, "y"),
    ) else {
        return Ok(None);
    };
    let Some(run) = longest_motion(&s.time, cx, cy) else {
        return Ok(None);
    };
    if run.len() < 50 || run.start == 0 {
        return Ok(None);
    }
    let pts: Vec<[f64; 2]> = run.clone().map(|k| [cx[k], cy[k]]).collect();
    let lsc = least_squares_circle(&pts)
        .map_err(|e| AnalyseError::Metric(format!("circle set-points: {e}")))?;
    let (c, r) = (lsc.centre, lsc.radius_m);
    let resid = pts
        .iter()
        .map(|p| ((p[0] - c[0]).hypot(p[1] - c[1]) - r).abs())
        .fold(0.0, f64::max);
    // Unwrapped angle from the start point (the held set-point before the motion).
    let a0 = (cy[run.start - 1] - c[1]).atan2(cx[run.start - 1] - c[0]);
    let mut phi = Vec::with_capacity(run.len());
    let mut prev = 0.0;
    for p in &pts {
        let a = (p[1] - c[1]).atan2(p[0] - c[0]) - a0;
        let mut d = a - prev;
        d -= (d / std::f64::consts::TAU).round() * std::f64::consts::TAU;
        prev += d;
        phi.push(prev);
    }
    let sweep = phi.last().copied().unwrap_or(0.0).abs();
    if resid > 1e-3 * r || sweep < 0.95 * std::f64::consts::TAU {
        return Ok(None);
    }
    let t: Vec<f64> = run.clone().map(|k| s.time[k]).collect();
    let n = t.len() as f64;
    let (tm, pm) = (t.iter().sum::<f64>() / n, phi.iter().sum::<f64>() / n);
    let sxy: f64 = t.iter().zip(&phi).map(|(a, b)| (a - tm) * (b - pm)).sum();
    let sxx: f64 = t.iter().map(|a| (a - tm) * (a - tm)).sum();
    let omega = sxy / sxx;
    let start_s = t
        .iter()
        .zip(&phi)
        .map(|(tk, pk)| tk - pk / omega)
        .sum::<f64>()
        / n;
    let period_s = std::f64::consts::TAU / omega.abs();
    let mut dts: Vec<f64> = s.time.windows(2).map(|w| w[1] - w[0]).collect();
    dts.sort_by(f64::total_cmp);
    let dt = dts[dts.len() / 2];
    let i0 = nearest(&s.time, start_s);
    let i1 = nearest(&s.time, start_s + period_s).max(i0 + 1);
    let w = (opts.homing_window_s / dt).round() as usize;
    if w == 0 || i0 < w {
        return Err(AnalyseError::Metric(format!(
            "circle: the dwell before the revolution ({:.3} s) is shorter than the homing window {} s",
            s.time[i0] - s.time[0],
            opts.homing_window_s
        )));
    }
    // A closing window cut short by the record's end would average samples of the circle
    // itself into the end position (a record stopped 0.7 s into a 1.5 s dwell gave 760 nm
    // "homing" on a stage that homes to 3 nm).
    if i1 + w > s.len() {
        return Err(AnalyseError::Metric(format!(
            "circle: the dwell after the revolution ({:.3} s) is shorter than the homing window {} s",
            s.time[s.len() - 1] - s.time[i1.min(s.len() - 1)],
            opts.homing_window_s
        )));
    }
    let sel: Vec<[f64; 2]> = (i0 - w..i1 + w).map(|k| [mx[k], my[k]]).collect();
    let metrics = circle_metrics(&sel, c, r, w).map_err(|e| AnalyseError::Metric(e.to_string()))?;
    let first_dlm_variation_m = match opts.preload_ratio {
        Some(ratio) => dlm_variation(s, i0..i1.min(s.len()), ratio)?,
        None => None,
    };
    Ok(Some(CircleAnalysis {
        metrics,
        first_dlm_variation_m,
        centre: c,
        radius_m: r,
        speed_m_s: omega.abs() * r,
        start_s,
        period_s,
        revolution: i0..i1.min(s.len()),
        window: w,
    }))
}

/// δ_pr variation over `range` from `aux:ppca_i.output` and `meas:ppca_i`, if recorded.
fn dlm_variation(
    s: &TimeSeries,
    range: Range<usize>,
    ratio: f64,
) -> Result<Option<f64>, AnalyseError> {
    let mut chains = Vec::new();
    for i in 1..=3 {
        let (Some(out), Some(port)) = (
            values(s, ChannelKind::Aux, &format!("ppca_{i}.output")),
            values(s, ChannelKind::Measurement, &format!("ppca_{i}")),
        ) else {
            return Ok(None);
        };
        chains.push(
            range
                .clone()
                .map(|k| ratio * (out[k] - port[k]))
                .collect::<Vec<f64>>(),
        );
    }
    first_dlm_variation(&chains)
        .map(Some)
        .map_err(|e| AnalyseError::Metric(e.to_string()))
}

/// Radial error ‖p − c‖ − R [m] against the angle about c [rad] over the revolution.
pub fn radial_error_vs_angle(s: &TimeSeries, a: &CircleAnalysis) -> Vec<(f64, f64)> {
    let (Some(mx), Some(my)) = (
        values(s, ChannelKind::Measurement, "x"),
        values(s, ChannelKind::Measurement, "y"),
    ) else {
        return Vec::new();
    };
    a.revolution
        .clone()
        .map(|k| {
            let (dx, dy) = (mx[k] - a.centre[0], my[k] - a.centre[1]);
            (
                dy.atan2(dx).rem_euclid(std::f64::consts::TAU),
                dx.hypot(dy) - a.radius_m,
            )
        })
        .collect()
}
