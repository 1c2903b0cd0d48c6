//! Records whose sample times jitter (a bag recorded on the wall clock: each message stamped
//! when it was published) put onto a uniform grid, as the replay needs: commands are held
//! (zero-order hold: the last command written at or before the grid time is the one the
//! actuator had), measurements and auxiliary channels are interpolated linearly.

use crate::timeseries::{ChannelKind, TimeSeries};

/// Largest relative deviation of a sample interval from the median interval [-].
pub fn jitter(time: &[f64]) -> f64 {
    let d = intervals(time);
    let med = median(&d);
    d.iter()
        .map(|v| ((v - med) / med).abs())
        .fold(0.0, f64::max)
}

fn intervals(time: &[f64]) -> Vec<f64> {
    time.windows(2).map(|w| w[1] - w[0]).collect()
}

fn median(x: &[f64]) -> f64 {
    let mut s = x.to_vec();
    s.sort_by(|a, b| a.total_cmp(b));
    s.get(s.len() / 2).copied().unwrap_or(0.0)
}

/// `ts` on the uniform grid t₀ + k·Δ (Δ the median interval) over its span, and a sentence
/// saying what was done (largest jitter and largest gap, which the grid bridges).
pub fn to_uniform(ts: &TimeSeries) -> (TimeSeries, String) {
    let d = intervals(&ts.time);
    let dt = median(&d);
    let (t0, t1) = (ts.time[0], ts.time[ts.time.len() - 1]);
    let n = ((t1 - t0) / dt).floor() as usize + 1;
    let grid: Vec<f64> = (0..n).map(|k| t0 + k as f64 * dt).collect();
    let gap = d.iter().copied().fold(0.0, f64::max);
    let channels = ts
        .channels
        .iter()
        .map(|c| {
            let mut out = c.clone();
            out.values = resample(&ts.time, &c.values, &grid, c.kind == ChannelKind::Command);
            out
        })
        .collect();
    let note = format!(
        "sample intervals jitter by up to {:.0} % of the median {:.3e} s (largest gap {:.3e} s): resampled onto a uniform grid of {n} samples (commands held, measurements interpolated linearly)",
        100.0 * jitter(&ts.time),
        dt,
        gap
    );
    (
        TimeSeries {
            time: grid,
            channels,
        },
        note,
    )
}

/// Values `y` at times `t` (increasing) resampled at `grid` (increasing, within the span):
/// held (`hold`) or linearly interpolated.
fn resample(t: &[f64], y: &[f64], grid: &[f64], hold: bool) -> Vec<f64> {
    let mut i = 0;
    grid.iter()
        .map(|&g| {
            while i + 1 < t.len() && t[i + 1] <= g {
                i += 1;
            }
            if hold || i + 1 >= t.len() {
                return y[i];
            }
            let f = ((g - t[i]) / (t[i + 1] - t[i])).clamp(0.0, 1.0);
            y[i] + f * (y[i + 1] - y[i])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::timeseries::Channel;

    /// A ramp measured on jittered times comes back on the grid exactly (linear), a command
    /// holds its last value, and the note names the jitter.
    #[test]
    fn jittered_ramp_resamples_exactly() {
        let time: Vec<f64> = (0..1000)
            .map(|i| i as f64 * 1e-3 + if i % 3 == 1 { 3e-4 } else { 0.0 })
            .collect();
        let ramp: Vec<f64> = time.iter().map(|t| 2.0 * t).collect();
        let steps: Vec<f64> = (0..1000).map(|i| (i / 100) as f64).collect();
        let ts = TimeSeries {
            time: time.clone(),
            channels: vec![
                Channel {
                    kind: ChannelKind::Measurement,
                    name: "x".into(),
                    unit: "m".into(),
                    values: ramp,
                },
                Channel {
                    kind: ChannelKind::Command,
                    name: "u".into(),
                    unit: "V".into(),
                    values: steps,
                },
            ],
        };
        assert!((jitter(&time) - 0.3).abs() < 1e-6);
        let (u, note) = to_uniform(&ts);
        assert!(note.contains("30 %"), "{note}");
        assert!(jitter(&u.time) < 1e-9);
        for (t, y) in u.time.iter().zip(&u.channels[0].values) {
            assert!((y - 2.0 * t).abs() < 1e-12);
        }
        // Grid time 0.1003 s lies after the step written at sample 100 (t = 0.1003 s).
        let k = u.time.iter().position(|t| *t > 0.1004).unwrap();
        assert_eq!(u.channels[1].values[k], 1.0);
        assert_eq!(u.channels[1].values[k - 2], 0.0);
    }
}
