//! Repeated circles (a soak's trajectory node cycling the circle program): each revolution is
//! cut out with the dwells around it and analysed on its own as paper 000's circle test
//! ([`analyse_circle`]), so a long run gives the same metrics revolution after revolution, or
//! shows where they drift.
//!
//! The cut: the set-points' motion stretches (as in [`analyse_circle`]) alternate approach,
//! revolution, approach, …; stretch j is analysed on the samples from the end of stretch j − 1
//! to the start of stretch j + 1, which holds the dwell before it, the stretch and the dwell
//! after it. Stretches shorter than half the longest are the approaches and are skipped.
//!
//! Missing data does not stop the analysis: a long stretch that is no whole circle, or whose
//! dwells are too short (a recording with lost samples splits a revolution into pieces), is a
//! [`RevolutionGap`] with its time and reason, and every stretch of the series' time base
//! without samples for longer than a set-point pause is one too, so no loss goes unreported
//! even where it falls in a dwell. Only where the recording's start or end cuts a revolution
//! is it left out without a word (it is no whole test).

use flexstage_core::timeseries::{Channel, ChannelKind, TimeSeries};

use crate::circle::{analyse_circle, motion_stretches, CircleAnalysis, CircleOptions, MAX_PAUSE_S};
use crate::AnalyseError;

/// A stretch of the series that could not be analysed as a revolution.
#[derive(Debug, Clone, PartialEq)]
pub struct RevolutionGap {
    /// Where it starts [s, series time].
    pub time_s: f64,
    /// What is missing or wrong there.
    pub reason: String,
}

/// Every revolution analysed and every gap, each in time order.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Revolutions {
    /// The whole revolutions, each with the paper metrics over its own homing windows;
    /// `revolution` indexes the series.
    pub analysed: Vec<CircleAnalysis>,
    /// Revolutions that could not be analysed and stretches without samples.
    pub gaps: Vec<RevolutionGap>,
}

/// Samples `range` of `s` (times unchanged).
fn slice(s: &TimeSeries, range: std::ops::Range<usize>) -> TimeSeries {
    TimeSeries {
        time: s.time[range.clone()].to_vec(),
        channels: s
            .channels
            .iter()
            .map(|c| Channel {
                kind: c.kind,
                name: c.name.clone(),
                unit: c.unit.clone(),
                values: c.values[range.clone()].to_vec(),
            })
            .collect(),
    }
}

/// Steps of the time base longer than a set-point pause: samples lost (or never made).
fn sample_gaps(time: &[f64]) -> Vec<RevolutionGap> {
    time.windows(2)
        .filter(|w| w[1] - w[0] > MAX_PAUSE_S)
        .map(|w| RevolutionGap {
            time_s: w[0],
            reason: format!("no samples for {:.3} s", w[1] - w[0]),
        })
        .collect()
}

/// Every circle revolution of `s` in time order and every gap; empty if the set-points
/// trace no circle.
pub fn analyse_revolutions(
    s: &TimeSeries,
    opts: &CircleOptions,
) -> Result<Revolutions, AnalyseError> {
    let (Some(cx), Some(cy)) = (
        s.get(ChannelKind::Command, "x"),
        s.get(ChannelKind::Command, "y"),
    ) else {
        return Ok(Revolutions::default());
    };
    let stretches = motion_stretches(&s.time, &cx.values, &cy.values);
    let longest = stretches.iter().map(|r| r.len()).max().unwrap_or(0);
    let mut out = Revolutions {
        analysed: Vec::new(),
        gaps: sample_gaps(&s.time),
    };
    for (j, r) in stretches.iter().enumerate() {
        if 2 * r.len() < longest {
            continue;
        }
        let from = if j == 0 { 0 } else { stretches[j - 1].end };
        let to = stretches.get(j + 1).map_or(s.len(), |n| n.start);
        if to <= from || r.start <= from {
            continue;
        }
        // The recording's start or end cuts this revolution or its dwells: not a whole test.
        let at_edge = j == 0 || j + 1 == stretches.len();
        // Samples missing anywhere in the test (the dwells included: a homing window would
        // average across them) make it no whole test.
        let missing = s.time[from..to]
            .windows(2)
            .find(|w| w[1] - w[0] > MAX_PAUSE_S);
        let reason = match missing {
            Some(w) if !at_edge => format!("no samples for {:.3} s at {:.3} s", w[1] - w[0], w[0]),
            Some(_) => continue,
            None => match analyse_circle(&slice(s, from..to), opts) {
                Ok(Some(mut a)) => {
                    a.revolution = a.revolution.start + from..a.revolution.end + from;
                    out.analysed.push(a);
                    continue;
                }
                _ if at_edge => continue,
                Ok(None) => "not a whole circle revolution".to_string(),
                Err(e) => e.to_string(),
            },
        };
        out.gaps.push(RevolutionGap {
            time_s: s.time[r.start],
            reason: format!(
                "motion {:.3}–{:.3} s: {reason}",
                s.time[r.start],
                s.time[r.end - 1]
            ),
        });
    }
    out.gaps.sort_by(|a, b| a.time_s.total_cmp(&b.time_s));
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::TAU;

    /// Repeated cycles as the trajectory node makes them: home, approach, dwell, circle,
    /// dwell, jump back home; the measurement lags the command by a constant radius error.
    fn cycles(n: usize, radial_error_m: f64) -> TimeSeries {
        let (dt, r, period, dwell, approach) = (1e-3, 10e-6, 2.0, 1.5, 0.5);
        let cycle = approach + 2.0 * dwell + period;
        let mut time = Vec::new();
        let (mut cx, mut cy, mut mx, mut my) = (vec![], vec![], vec![], vec![]);
        let total = (n as f64 * cycle / dt) as usize;
        for k in 0..total {
            let t = k as f64 * dt;
            let tc = t % cycle;
            // Centre at home, start point (r, 0): the approach moves from home to it.
            let (x, y) = if tc < approach {
                let f = 0.5 - 0.5 * (std::f64::consts::PI * tc / approach).cos();
                (f * r, 0.0)
            } else if tc < approach + dwell {
                (r, 0.0)
            } else if tc < approach + dwell + period {
                let a = TAU * (tc - approach - dwell) / period;
                (r * a.cos(), r * a.sin())
            } else {
                (r, 0.0)
            };
            let rr = (x * x + y * y).sqrt();
            let s = if rr > 0.0 {
                (rr + radial_error_m) / rr
            } else {
                1.0
            };
            time.push(t);
            cx.push(x);
            cy.push(y);
            mx.push(x * s);
            my.push(y * s);
        }
        let ch = |kind, name: &str, values| Channel {
            kind,
            name: name.into(),
            unit: "m".into(),
            values,
        };
        TimeSeries {
            time,
            channels: vec![
                ch(ChannelKind::Command, "x", cx),
                ch(ChannelKind::Command, "y", cy),
                ch(ChannelKind::Measurement, "x", mx),
                ch(ChannelKind::Measurement, "y", my),
            ],
        }
    }

    /// `s` without the samples `gone` (a recording that lost them).
    fn drop_samples(s: &mut TimeSeries, gone: std::ops::Range<usize>) {
        let keep: Vec<usize> = (0..s.len()).filter(|k| !gone.contains(k)).collect();
        s.time = keep.iter().map(|&k| s.time[k]).collect();
        for c in &mut s.channels {
            c.values = keep.iter().map(|&k| c.values[k]).collect();
        }
    }

    #[test]
    fn every_revolution_of_repeated_cycles_is_found_with_its_own_metrics() {
        let s = cycles(4, 5e-9);
        let opts = CircleOptions {
            homing_window_s: 1.0,
            preload_ratio: None,
        };
        let out = analyse_revolutions(&s, &opts).unwrap();
        assert!(out.gaps.is_empty(), "{:?}", out.gaps);
        let revs = out.analysed;
        assert_eq!(revs.len(), 4, "one per cycle");
        for (i, a) in revs.iter().enumerate() {
            // Cycle i (5.5 s long) starts its circle 2 s in.
            assert!((a.start_s - (i as f64 * 5.5 + 2.0)).abs() < 5e-3, "{a:?}");
            assert!((a.period_s - 2.0).abs() < 5e-3 && (a.radius_m - 10e-6).abs() < 1e-12);
            // Constant radial error 5 nm: accuracy 5 nm on every revolution.
            assert!(
                (a.metrics.tracking_accuracy_m - 5e-9).abs() < 0.3e-9,
                "{a:?}"
            );
            assert!(s.time[a.revolution.start] >= a.start_s - 2e-3);
        }
    }

    #[test]
    fn lost_samples_and_held_set_points_are_gaps_with_their_times_and_the_rest_is_analysed() {
        let mut s = cycles(5, 5e-9);
        // Cycle 1's circle runs 7.5–9.5 s: its set-point is held 8.0–8.3 s (set-points lost,
        // poses recorded), which leaves a piece too short for a whole revolution.
        let (k0, k1) = (8000, 8300);
        for k in k0..k1 {
            // cmd:x, cmd:y
            for c in [0, 1] {
                s.channels[c].values[k] = s.channels[c].values[k0 - 1];
            }
        }
        // Cycle 3's circle runs 18.5–20.5 s: no samples at all 19.0–19.5 s.
        drop_samples(&mut s, 19_000..19_500);
        let opts = CircleOptions {
            homing_window_s: 1.0,
            preload_ratio: None,
        };
        let out = analyse_revolutions(&s, &opts).unwrap();
        let starts: Vec<f64> = out.analysed.iter().map(|a| a.start_s).collect();
        assert_eq!(starts.len(), 3, "cycles 0, 2, 4: {starts:?} {:?}", out.gaps);
        for (a, want) in starts.iter().zip([2.0, 13.0, 24.0]) {
            assert!((a - want).abs() < 5e-3, "{starts:?}");
        }
        let held = out
            .gaps
            .iter()
            .find(|g| g.reason.contains("not a whole circle"));
        assert!(
            held.is_some_and(|g| (g.time_s - 8.3).abs() < 2e-3),
            "{:?}",
            out.gaps
        );
        let lost = out
            .gaps
            .iter()
            .find(|g| g.reason.contains("no samples for 0.50"));
        assert!(
            lost.is_some_and(|g| (g.time_s - 18.999).abs() < 2e-3),
            "{:?}",
            out.gaps
        );
    }

    #[test]
    fn samples_missing_in_a_closing_dwell_make_that_revolution_a_gap() {
        let mut s = cycles(4, 5e-9);
        // Cycle 2's circle runs 13.0–15.0 s, its closing dwell (the homing window's data)
        // 15.0–16.5 s: no samples 15.2–15.6 s.
        drop_samples(&mut s, 15_200..15_600);
        let opts = CircleOptions {
            homing_window_s: 1.0,
            preload_ratio: None,
        };
        let out = analyse_revolutions(&s, &opts).unwrap();
        let starts: Vec<f64> = out.analysed.iter().map(|a| a.start_s).collect();
        assert_eq!(starts.len(), 3, "cycles 0, 1, 3: {starts:?} {:?}", out.gaps);
        for (a, want) in starts.iter().zip([2.0, 7.5, 18.5]) {
            assert!((a - want).abs() < 5e-3, "{starts:?}");
        }
        let dwell = out
            .gaps
            .iter()
            .find(|g| g.reason.starts_with("motion") && g.reason.contains("no samples"));
        assert!(
            dwell.is_some_and(|g| (g.time_s - 13.0).abs() < 2e-3),
            "{:?}",
            out.gaps
        );
    }

    #[test]
    fn a_record_ending_inside_a_closing_dwell_leaves_that_revolution_out() {
        let mut s = cycles(3, 5e-9);
        // Cycle 2's circle runs 13.0–15.0 s, its closing dwell 15.0–16.5 s; the record stops
        // 0.6 s into it, short of the 1 s homing window.
        let n = s.len();
        drop_samples(&mut s, 15_600..n);
        let opts = CircleOptions {
            homing_window_s: 1.0,
            preload_ratio: None,
        };
        let out = analyse_revolutions(&s, &opts).unwrap();
        assert!(out.gaps.is_empty(), "{:?}", out.gaps);
        let homing: Vec<f64> = out
            .analysed
            .iter()
            .map(|a| a.metrics.homing_accuracy_m)
            .collect();
        assert_eq!(homing.len(), 2, "cycles 0 and 1 only: {homing:?}");
        // Both ends of each test sit at the start point: no homing error at all.
        assert!(homing.iter().all(|h| *h < 1e-12), "{homing:?}");
    }

    #[test]
    fn a_series_without_circles_gives_none() {
        let mut s = cycles(1, 0.0);
        for c in &mut s.channels {
            c.values.iter_mut().for_each(|v| *v = 0.0);
        }
        let opts = CircleOptions::default();
        assert_eq!(
            analyse_revolutions(&s, &opts).unwrap(),
            Revolutions::default()
        );
    }
}
