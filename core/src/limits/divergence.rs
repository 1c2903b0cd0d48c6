//! Divergence guard: trips when the loop is leaving its limits (an unstable loop, a gain
//! wrongly accepted, a fault in the plant), so the node can fall back to its safe state before
//! the stage runs into the actuator stops. Trips when the measured pose is outside the hard
//! limits, or when an axis' tracking error stays above its bound for `periods` periods in a
//! row *without the pose moving toward the reference* by half that bound over those periods.
//!
//! Why the progress test: a healthy loop lags a slewing reference by its velocity error
//! (the DFM's ZN loop 1.1–1.7 mm behind a 50 mm/s slew), so a bound on the error alone must
//! sit above the largest lag of every legal move, which loosens it for the faults it is for.
//! A loop that lags is moving toward its reference; one that is stuck (saturated, blocked,
//! wound up), running away or ringing above the bound is not — over an above-bound stretch of
//! a ring the error grows and falls back, so the pose ends no nearer than it began.

/// The guard's state.
#[derive(Debug, Clone, PartialEq)]
pub struct DivergenceGuard {
    /// Largest tracking error per axis before it counts [m or rad].
    pub error_limit: Vec<f64>,
    /// Consecutive periods over the bound without progress that trip [-].
    pub periods: u32,
    over: u32,
    /// The pose when the current above-bound stretch began [m or rad].
    start: Vec<f64>,
    tripped: Option<String>,
}

impl DivergenceGuard {
    /// A guard with positive error bounds and at least one period.
    pub fn new(error_limit: &[f64], periods: u32) -> Result<Self, String> {
        if error_limit.iter().any(|e| !(e.is_finite() && *e > 0.0)) || periods == 0 {
            return Err(format!(
                "divergence bounds {error_limit:?} must be positive and periods {periods} ≥ 1"
            ));
        }
        Ok(DivergenceGuard {
            error_limit: error_limit.to_vec(),
            periods,
            over: 0,
            start: Vec::new(),
            tripped: None,
        })
    }

    /// One period: per-axis tracking `error` (reference − pose), the measured `pose` it was
    /// taken on (same axes and units) and `outside` = the pose is outside the hard limits
    /// (with its reason). Returns the reason once, at the trip.
    pub fn update(
        &mut self,
        error: &[f64],
        pose: &[f64],
        outside: Option<String>,
    ) -> Option<String> {
        if self.tripped.is_some() {
            return None;
        }
        let over = |(e, l): (&f64, &f64)| !(e.abs() <= *l);
        let any_over = error.iter().zip(&self.error_limit).any(over);
        if !any_over {
            self.over = 0;
        } else if self.over == 0 {
            self.over = 1;
            self.start = pose.to_vec();
        } else {
            self.over += 1;
        }
        let why = match outside {
            Some(o) => Some(format!("pose outside the hard limits: {o}")),
            None if any_over && self.over >= self.periods => self.judge(error, pose),
            None => None,
        };
        self.tripped = why.clone();
        why
    }

    /// At the end of an above-bound stretch of `periods`: the reason when an axis over its
    /// bound has not moved toward the reference by half the bound (NaN never counts as
    /// progress); otherwise a new stretch starts here.
    fn judge(&mut self, error: &[f64], pose: &[f64]) -> Option<String> {
        let stuck = error
            .iter()
            .zip(&self.error_limit)
            .zip(pose.iter().zip(&self.start))
            .enumerate()
            .find(|(_, ((e, l), (y, y0)))| {
                !(e.abs() <= **l) && !((*y - *y0) * e.signum() >= 0.5 * **l)
            });
        match stuck {
            Some((i, ((e, l), (y, y0)))) => Some(format!(
                "axis {i} tracking error {e:.3e} above {l:.3e} for {} periods, the pose {:.3e} \
                 nearer the reference (less than half the bound)",
                self.over,
                (y - y0) * e.signum()
            )),
            None => {
                self.over = 1;
                self.start = pose.to_vec();
                None
            }
        }
    }

    /// Trip for a cause found outside this guard (a saturation guard, a measurement that is
    /// not valid), with its reason; a trip already held is kept. Whether it tripped now.
    pub fn trip(&mut self, why: &str) -> bool {
        if self.tripped.is_some() {
            return false;
        }
        self.tripped = Some(why.to_string());
        true
    }

    /// The reason of the trip, while tripped.
    pub fn tripped(&self) -> Option<&str> {
        self.tripped.as_deref()
    }

    /// Re-arm (after the cause was removed).
    pub fn rearm(&mut self) {
        self.tripped = None;
        self.over = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trips_on_persistent_error_or_leaving_the_limits_and_rearms() {
        let mut g = DivergenceGuard::new(&[10e-6, 1e-3], 3).unwrap();
        let still = [0.0, 0.0];
        assert!(g.update(&[20e-6, 0.0], &still, None).is_none());
        assert!(g.update(&[20e-6, 0.0], &still, None).is_none());
        // A sample back inside restarts the count.
        assert!(g.update(&[1e-6, 0.0], &still, None).is_none());
        assert!(g.update(&[20e-6, 0.0], &still, None).is_none());
        assert!(g.update(&[f64::NAN, 0.0], &still, None).is_none());
        let why = g.update(&[20e-6, 0.0], &still, None).unwrap();
        assert!(why.contains("axis 0") && why.contains("3 periods"), "{why}");
        assert!(g.tripped().is_some() && g.update(&[20e-6, 0.0], &still, None).is_none());
        g.rearm();
        assert!(g
            .update(&[0.0, 0.0], &still, Some("r = 95 um".into()))
            .unwrap()
            .contains("95 um"));
        // A cause found elsewhere trips once; the first reason is kept.
        g.rearm();
        assert!(g.trip("saturated") && !g.trip("again"));
        assert_eq!(g.tripped(), Some("saturated"));
    }

    /// A loop lagging a slewing reference (error constant above the bound, the pose moving
    /// toward the reference) never trips; the same error with the pose stuck, running away
    /// or making less than half the bound of progress trips after `periods`.
    #[test]
    fn a_lag_that_makes_progress_does_not_trip_a_stuck_or_runaway_pose_does() {
        let (l, n) = (1e-3, 50);
        let run = |v: f64| {
            let mut g = DivergenceGuard::new(&[l], n).unwrap();
            (0..10 * n).find_map(|k| {
                // Reference at 50 mm/s, the pose `v` [m/s] from 0, 2 ms periods.
                let t = k as f64 * 2e-3;
                let (r, y) = (1.5e-3 + 50e-3 * t, v * t);
                g.update(&[r - y], &[y], None).map(|w| (k, w))
            })
        };
        // Following at the slew rate: 1.5 mm behind for 1 s, never a trip.
        assert_eq!(run(50e-3), None);
        // Stuck: trips at the end of the first stretch.
        let (k, why) = run(0.0).unwrap();
        assert_eq!(k + 1, n, "{why}");
        assert!(why.contains("nearer the reference"), "{why}");
        // Running away from the reference.
        assert_eq!(run(-10e-3).map(|t| t.0 + 1), Some(n));
        // Moving toward it, but by less than half the bound per stretch (0.4 mm in 0.1 s).
        assert!(run(4e-3).is_some());
        // Just over half the bound per stretch: progress.
        let ok = 0.5 * l / (n as f64 * 2e-3) * 1.05;
        assert_eq!(run(ok), None);
    }

    /// A ring around a still reference whose swings stay above the bound longer than
    /// `periods` trips: over such a stretch the pose ends farther from the reference than it
    /// began.
    #[test]
    fn a_ring_above_the_bound_trips() {
        let (l, n) = (1e-3, 50);
        let mut g = DivergenceGuard::new(&[l], n).unwrap();
        // 3 mm amplitude at 2 Hz, 2 ms periods: ~200 ms above the bound per half cycle.
        let tripped = (0..1000).find_map(|k| {
            let y = 3e-3 * (2.0 * std::f64::consts::PI * 2.0 * k as f64 * 2e-3).sin();
            g.update(&[-y], &[y], None)
        });
        assert!(tripped.is_some());
    }
}
