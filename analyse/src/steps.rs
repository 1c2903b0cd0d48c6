//! Step metrics of a command/measurement pair (step and pyramid tests, tanh steps).
//!
//! A plateau is a stretch where the command is constant (to 1e-9 of its range) for at least
//! `min_plateau_s`; a step goes from one plateau's level r0 to the next one's r1 ≠ r0, over
//! the command's transition starting at t_s (the end of the first plateau). With Δ = r1 − r0 and
//! the band = max(`window_fraction`·|Δ|, `window_abs`):
//! - overshoot = max(0, max sign(Δ)(y − r1)) / |Δ| from t_s to the end of the second plateau;
//! - settling time = from t_s until y last enters the band (None if it leaves it again before
//!   the plateau ends);
//! - on-target time = time on the second plateau with |y − r1| ≤ band [s] (and its fraction).

use flexstage_core::metrics::step::{step_metrics, StepMetrics};
use flexstage_core::timeseries::{ChannelKind, TimeSeries};

/// Settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepOptions {
    /// Shortest plateau [s].
    pub min_plateau_s: f64,
    /// Settling band as a fraction of the step [-] (2 % by default).
    pub window_fraction: f64,
    /// Settling band floor [channel unit] (0 = none).
    pub window_abs: f64,
}

impl Default for StepOptions {
    fn default() -> Self {
        StepOptions {
            min_plateau_s: 0.05,
            window_fraction: 0.02,
            window_abs: 0.0,
        }
    }
}

/// One recorded step: where it is and its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct RecordedStep {
    /// Axis (channel name without prefix).
    pub axis: String,
    /// Unit of the channel.
    pub unit: String,
    /// Start of the transition t_s [s].
    pub start_s: f64,
    /// Level before [unit].
    pub from: f64,
    /// Level after [unit].
    pub to: f64,
    /// Overshoot (clamped at 0), band and settling from t_s to the end of the second plateau.
    pub metrics: StepMetrics,
    /// Time on target during the second plateau [s].
    pub on_target_s: f64,
    /// Second plateau's duration [s].
    pub plateau_s: f64,
}

/// Plateaus of `c` as sample ranges.
fn plateaus(time: &[f64], c: &[f64], min_s: f64) -> Vec<std::ops::Range<usize>> {
    let range = c.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let tol = 1e-9 * range;
    let mut out = Vec::new();
    let mut start = 0;
    for k in 1..=c.len() {
        if k == c.len() || (c[k] - c[start]).abs() > tol {
            if time[k - 1] - time[start] >= min_s {
                out.push(start..k);
            }
            start = k;
        }
    }
    out
}

/// Step metrics of every `cmd:<a>` with a `meas:<a>`.
pub fn analyse_steps(s: &TimeSeries, opts: &StepOptions) -> Vec<RecordedStep> {
    let mut out = Vec::new();
    for cmd in s.of_kind(ChannelKind::Command) {
        let Some(meas) = s.get(ChannelKind::Measurement, &cmd.name) else {
            continue;
        };
        let (c, y) = (&cmd.values, &meas.values);
        let p = plateaus(&s.time, c, opts.min_plateau_s);
        for w in p.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            let (r0, r1) = (c[a.start], c[b.start]);
            let delta = r1 - r0;
            if delta.abs() <= 1e-6 * c.iter().fold(0.0f64, |m, v| m.max(v.abs())) {
                continue;
            }
            let band = (opts.window_fraction * delta.abs()).max(opts.window_abs);
            let ks = a.end - 1;
            let seg = ks..b.end;
            let mut metrics = step_metrics(&s.time[seg.clone()], &y[seg], r0, r1, band);
            metrics.overshoot = metrics.overshoot.max(0.0);
            let dt = |k: usize| {
                if k + 1 < s.len() {
                    s.time[k + 1] - s.time[k]
                } else {
                    0.0
                }
            };
            let on_target_s = b
                .clone()
                .filter(|&k| (y[k] - r1).abs() <= band)
                .map(dt)
                .sum();
            out.push(RecordedStep {
                axis: cmd.name.clone(),
                unit: cmd.unit.clone(),
                start_s: s.time[ks],
                from: r0,
                to: r1,
                metrics,
                on_target_s,
                plateau_s: b.clone().map(dt).sum(),
            });
        }
    }
    out
}
