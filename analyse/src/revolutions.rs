//! Repeated circles (a soak's trajectory node cycling the circle program): each revolution is
//! cut out with the dwells around it and analysed on its own as paper 000's circle test
//! ([`analyse_circle`]), so a long run gives the same metrics revolution after revolution, or
//! shows where they drift.
//!
//! The cut: the set-points' motion stretches (as in [`analyse_circle`]) alternate approach,
//! revolution, approach, …; stretch j is analysed on the samples from the end of stretch j − 1
//! to the start of stretch j + 1, which holds the dwell before it, the stretch and the dwell
//! after it. Stretches shorter than half the longest are the approaches and are skipped; a
//! long stretch that is no circle, or whose dwells are too short, is an error naming its time
//! (except where the recording's start or end cuts it).

use flexstage_core::timeseries::{Channel, ChannelKind, TimeSeries};

use crate::circle::{analyse_circle, motion_stretches, CircleAnalysis, CircleOptions};
use crate::AnalyseError;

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

/// Every circle revolution of `s` in time order, each with the paper metrics over its own
/// homing windows; `revolution` indexes `s`. Empty if the set-points trace no circle.
pub fn analyse_revolutions(
    s: &TimeSeries,
    opts: &CircleOptions,
) -> Result<Vec<CircleAnalysis>, AnalyseError> {
    let (Some(cx), Some(cy)) = (
        s.get(ChannelKind::Command, "x"),
        s.get(ChannelKind::Command, "y"),
    ) else {
        return Ok(Vec::new());
    };
    let stretches = motion_stretches(&s.time, &cx.values, &cy.values);
    let longest = stretches.iter().map(|r| r.len()).max().unwrap_or(0);
    let mut out = Vec::new();
    for (j, r) in stretches.iter().enumerate() {
        if 2 * r.len() < longest {
            continue;
        }
        let from = if j == 0 { 0 } else { stretches[j - 1].end };
        let to = stretches.get(j + 1).map_or(s.len(), |n| n.start);
        if to <= from || r.start <= from {
            continue;
        }
        match analyse_circle(&slice(s, from..to), opts) {
            Ok(Some(mut a)) => {
                a.revolution = a.revolution.start + from..a.revolution.end + from;
                out.push(a);
            }
            Ok(None) if j == 0 || j + 1 == stretches.len() => {}
            Ok(None) => {
                return Err(AnalyseError::Metric(format!(
                    "motion at {:.3} s: not a whole circle revolution",
                    s.time[r.start]
                )))
            }
            // The recording's start or end cut this revolution's dwell: not a whole test.
            Err(_) if j == 0 || j + 1 == stretches.len() => {}
            Err(e) => {
                return Err(AnalyseError::Metric(format!(
                    "revolution at {:.3} s: {e}",
                    s.time[r.start]
                )))
            }
        }
    }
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

    #[test]
    fn every_revolution_of_repeated_cycles_is_found_with_its_own_metrics() {
        let s = cycles(4, 5e-9);
        let opts = CircleOptions {
            homing_window_s: 1.0,
            preload_ratio: None,
        };
        let revs = analyse_revolutions(&s, &opts).unwrap();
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
    fn a_series_without_circles_gives_none() {
        let mut s = cycles(1, 0.0);
        for c in &mut s.channels {
            c.values.iter_mut().for_each(|v| *v = 0.0);
        }
        let opts = CircleOptions::default();
        assert!(analyse_revolutions(&s, &opts).unwrap().is_empty());
    }
}
