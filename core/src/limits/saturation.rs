//! Following error while saturated: what a servo drive reports as a following-error fault,
//! for the case the divergence guard cannot see. While the command is limited (the
//! controller's own clamp, or a driver reporting its output at the end of its range) the loop
//! has no authority left to correct an error; a plant the model does not cover — an actuator
//! with its leads swapped — then sits against the limit, and the limit itself keeps the
//! tracking error inside `divergence_error`, so that guard never trips. A healthy loop
//! saturates only for the transient of a move, and at the edge of the reachable set only by
//! the model error the reach check's stroke margin leaves room for. This guard trips when the
//! command has been limited for `periods` consecutive periods while an axis' tracking error
//! stays above its `saturation_error` (a drive's following-error window, apart from its
//! in-position window): the loop cannot reach its reference.

/// Consecutive saturated periods with an axis off its reference.
#[derive(Debug, Clone, PartialEq)]
pub struct SaturationGuard {
    /// Per-axis tracking error above which a saturated period counts (m or rad).
    pub error_limit: Vec<f64>,
    /// Consecutive saturated periods off the reference that trip [-].
    pub periods: u32,
    count: u32,
}

impl SaturationGuard {
    /// A guard with positive error bounds per axis and at least one period; errors name the
    /// bad setting.
    pub fn new(error_limit: &[f64], periods: u32) -> Result<Self, String> {
        if error_limit.iter().any(|w| !(w.is_finite() && *w > 0.0)) || periods == 0 {
            return Err(format!(
                "saturation guard: saturation_error {error_limit:?} must be positive and saturation_periods {periods} ≥ 1"
            ));
        }
        Ok(SaturationGuard {
            error_limit: error_limit.to_vec(),
            periods,
            count: 0,
        })
    }

    /// One closed-loop period: whether the command was limited (`saturated`) and the per-axis
    /// tracking `error` (reference − measured, m or rad). The reason, once, when the count
    /// reaches `periods` (the count then restarts).
    pub fn update(&mut self, saturated: bool, error: &[f64]) -> Option<String> {
        let off = error
            .iter()
            .zip(&self.error_limit)
            .enumerate()
            .find(|(_, (e, w))| !(e.abs() <= **w));
        let Some((i, (e, w))) = off.filter(|_| saturated) else {
            self.count = 0;
            return None;
        };
        self.count += 1;
        if self.count < self.periods {
            return None;
        }
        let n = std::mem::take(&mut self.count);
        Some(format!(
            "command saturated for {n} periods with axis {i} tracking error {e:.3e} above {w:.3e}: the loop cannot reach its reference (following error)"
        ))
    }

    /// Saturated periods counted so far in the present stretch [-].
    pub fn count(&self) -> u32 {
        self.count
    }

    /// Start the count afresh (a trip, a re-arm).
    pub fn reset(&mut self) {
        self.count = 0;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trips_after_the_periods_of_saturation_off_target_and_not_otherwise() {
        // The tripod's bounds (2 µm, 30 µrad, 30 µrad) and 200 periods.
        let mut g = SaturationGuard::new(&[2e-6, 30e-6, 30e-6], 200).unwrap();
        // Saturated but near the reference (an APA at its limit short of the target by what
        // the stroke margin allows): no trip.
        for _ in 0..1000 {
            assert!(g.update(true, &[1.9e-6, -29e-6, 0.0]).is_none());
        }
        // Off the reference but not saturated (a move's transient the loop still corrects).
        for _ in 0..1000 {
            assert!(g.update(false, &[3e-6, 0.0, 0.0]).is_none());
        }
        // 199 saturated periods off, one unsaturated period: the count restarts.
        for _ in 0..199 {
            assert!(g.update(true, &[3e-6, 0.0, 0.0]).is_none());
        }
        assert_eq!(g.count(), 199);
        assert!(g.update(false, &[3e-6, 0.0, 0.0]).is_none());
        assert_eq!(g.count(), 0);
        // 200 in a row trip, naming the axis and its error; the count restarts.
        for k in 1..200 {
            assert!(g.update(true, &[0.0, 0.0, -40e-6]).is_none(), "period {k}");
        }
        let why = g.update(true, &[0.0, 0.0, -40e-6]).unwrap();
        assert!(
            why.contains("200 periods") && why.contains("axis 2") && why.contains("-4.000e-5"),
            "{why}"
        );
        assert_eq!(g.count(), 0);
        // A NaN error counts as off the reference.
        g.update(true, &[f64::NAN, 0.0, 0.0]);
        assert_eq!(g.count(), 1);
        g.reset();
        assert_eq!(g.count(), 0);
        assert!(SaturationGuard::new(&[0.0, 1.0, 1.0], 5).is_err());
        assert!(SaturationGuard::new(&[1.0], 0).is_err());
    }
}
