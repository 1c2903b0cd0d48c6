//! Divergence guard: trips when the loop is leaving its limits (an unstable loop, a gain
//! wrongly accepted, a fault in the plant), so the node can fall back to its safe state before
//! the stage runs into the actuator stops. Trips when the measured pose is outside the hard
//! limits, or when an axis' tracking error exceeds its bound for `periods` periods in a row.

/// The guard's state.
#[derive(Debug, Clone, PartialEq)]
pub struct DivergenceGuard {
    /// Largest tracking error per axis before it counts (m or rad).
    pub error_limit: Vec<f64>,
    /// Consecutive periods over the bound that trip [-].
    pub periods: u32,
    over: u32,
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
            tripped: None,
        })
    }

    /// One period: per-axis tracking `error` and `outside` = the measured pose is outside the
    /// hard limits (with its reason). Returns the reason once, at the trip.
    pub fn update(&mut self, error: &[f64], outside: Option<String>) -> Option<String> {
        if self.tripped.is_some() {
            return None;
        }
        let worst = error
            .iter()
            .zip(&self.error_limit)
            .enumerate()
            .find(|(_, (e, l))| !(e.abs() <= **l));
        self.over = if worst.is_some() { self.over + 1 } else { 0 };
        let why = match (outside, worst) {
            (Some(o), _) => Some(format!("pose outside the hard limits: {o}")),
            (None, Some((i, (e, l)))) if self.over >= self.periods => Some(format!(
                "axis {i} tracking error {e:.3e} above {l:.3e} for {} periods",
                self.over
            )),
            _ => None,
        };
        self.tripped = why.clone();
        why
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
        assert!(g.update(&[20e-6, 0.0], None).is_none());
        assert!(g.update(&[20e-6, 0.0], None).is_none());
        // A sample back inside restarts the count.
        assert!(g.update(&[1e-6, 0.0], None).is_none());
        assert!(g.update(&[20e-6, 0.0], None).is_none());
        assert!(g.update(&[f64::NAN, 0.0], None).is_none());
        let why = g.update(&[20e-6, 0.0], None).unwrap();
        assert!(why.contains("axis 0") && why.contains("3 periods"), "{why}");
        assert!(g.tripped().is_some() && g.update(&[20e-6, 0.0], None).is_none());
        g.rearm();
        assert!(g
            .update(&[0.0, 0.0], Some("r = 95 um".into()))
            .unwrap()
            .contains("95 um"));
        // A cause found elsewhere trips once; the first reason is kept.
        g.rearm();
        assert!(g.trip("saturated") && !g.trip("again"));
        assert_eq!(g.tripped(), Some("saturated"));
    }
}
