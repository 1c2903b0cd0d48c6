//! Scan error of a sinusoidal scan (paper 003, docs/papers.md §4(e)): max |r − y| over whole
//! periods of the steady periodic part, as core `dfm_1dof::scan::run_scan` evaluates it live.
//!
//! A command is a scan if its rising crossings of the mid level (max + min)/2 are evenly
//! spaced (every period within 2 % of the mean, ≥ 3 periods). The scan starts at the first
//! rising crossing t_1 with period P; the steady part begins after `settle_s` rounded up to
//! whole periods (live: `scan_settle_time`) and lasts `measure_periods` periods (live:
//! `scan_measure_periods`), or every whole period left when None.

use flexstage_core::timeseries::{ChannelKind, TimeSeries};

/// Settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScanOptions {
    /// Start-up time skipped, rounded up to whole periods [s] (params/dfm_1dof.yaml: 3 s).
    pub settle_s: f64,
    /// Periods evaluated (None = all whole periods after the settling).
    pub measure_periods: Option<usize>,
}

impl Default for ScanOptions {
    fn default() -> Self {
        ScanOptions {
            settle_s: 3.0,
            measure_periods: None,
        }
    }
}

/// A scan's error.
#[derive(Debug, Clone, PartialEq)]
pub struct ScanMetrics {
    /// Axis.
    pub axis: String,
    /// Unit.
    pub unit: String,
    /// Scan frequency 1/P [Hz].
    pub frequency_hz: f64,
    /// Command amplitude (max − min)/2 [unit].
    pub amplitude: f64,
    /// Evaluated span [s].
    pub from_s: f64,
    /// End of the evaluated span [s].
    pub to_s: f64,
    /// Whole periods evaluated.
    pub periods: usize,
    /// max |r − y| [unit].
    pub max_error: f64,
    /// RMS(r − y) [unit].
    pub rms_error: f64,
}

fn rising_crossings(time: &[f64], c: &[f64], mid: f64) -> Vec<f64> {
    (1..c.len())
        .filter(|&k| c[k - 1] < mid && c[k] >= mid)
        .map(|k| {
            let f = (mid - c[k - 1]) / (c[k] - c[k - 1]);
            time[k - 1] + f * (time[k] - time[k - 1])
        })
        .collect()
}

/// Scan error of every sinusoidal `cmd:<a>` with a `meas:<a>`.
pub fn analyse_scans(s: &TimeSeries, opts: &ScanOptions) -> Vec<ScanMetrics> {
    let mut out = Vec::new();
    for cmd in s.of_kind(ChannelKind::Command) {
        let Some(meas) = s.get(ChannelKind::Measurement, &cmd.name) else {
            continue;
        };
        let (c, y) = (&cmd.values, &meas.values);
        let (lo, hi) = c
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
                (a.min(v), b.max(v))
            });
        if hi <= lo {
            continue;
        }
        let mid = 0.5 * (lo + hi);
        let x = rising_crossings(&s.time, c, mid);
        if x.len() < 4 {
            continue;
        }
        let period = (x[x.len() - 1] - x[0]) / (x.len() - 1) as f64;
        if x.windows(2)
            .any(|w| ((w[1] - w[0]) / period - 1.0).abs() > 0.02)
        {
            continue;
        }
        let skip = (opts.settle_s / period - 1e-9).ceil().max(0.0);
        let from = x[0] + skip * period;
        let left = ((s.time[s.len() - 1] - from) / period + 1e-9)
            .floor()
            .max(0.0) as usize;
        let periods = opts.measure_periods.map_or(left, |m| m.min(left));
        if periods == 0 {
            continue;
        }
        let to = from + periods as f64 * period;
        let (mut mx, mut ss, mut n) = (0.0f64, 0.0, 0usize);
        for k in (0..s.len()).filter(|&k| s.time[k] >= from && s.time[k] < to) {
            let e = c[k] - y[k];
            mx = mx.max(e.abs());
            ss += e * e;
            n += 1;
        }
        out.push(ScanMetrics {
            axis: cmd.name.clone(),
            unit: cmd.unit.clone(),
            frequency_hz: 1.0 / period,
            amplitude: 0.5 * (hi - lo),
            from_s: from,
            to_s: to,
            periods,
            max_error: mx,
            rms_error: (ss / n.max(1) as f64).sqrt(),
        });
    }
    out
}
