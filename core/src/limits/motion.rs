//! The loop's supervision beyond its control law, per axis: the slew-limited reference toward
//! the accepted target, the on-target status and the divergence guard, kept together so that a
//! parameter change rebuilds them without losing the reference or a trip.

use super::divergence::DivergenceGuard;
use super::on_target::OnTarget;
use super::slew::Slew;

/// The per-axis settings of [`Motion`] (units of each axis: m or rad).
#[derive(Debug, Clone, Copy)]
pub struct MotionLimits<'a> {
    /// Slew-rate limit per axis [m/s or rad/s].
    pub slew_rate: &'a [f64],
    /// On-target window per axis [m or rad].
    pub window: &'a [f64],
    /// Time inside the window before an axis is on target [s].
    pub settle_time_s: f64,
    /// Tracking error per axis that counts as diverging [m or rad].
    pub divergence_error: &'a [f64],
    /// Consecutive periods over the bound that trip [-].
    pub divergence_periods: u32,
}

/// Target, slew-limited reference, on-target flags, last tracking error and the guard.
#[derive(Debug, Clone)]
pub struct Motion {
    /// Accepted target per axis.
    pub target: Vec<f64>,
    /// Slew-limited reference toward the target.
    pub slew: Slew,
    /// On-target status.
    pub on_target: OnTarget,
    /// Divergence guard.
    pub guard: DivergenceGuard,
    /// On-target flag per axis (last update).
    pub flags: Vec<bool>,
    /// Last tracking error per axis (target − measured).
    pub error: Vec<f64>,
}

impl Motion {
    /// At rest at zero on every axis; errors name the bad setting.
    pub fn new(l: &MotionLimits) -> Result<Self, String> {
        let n = l.slew_rate.len();
        Ok(Motion {
            target: vec![0.0; n],
            slew: Slew::new(l.slew_rate, &vec![0.0; n])?,
            on_target: OnTarget::new(l.window, l.settle_time_s)?,
            guard: DivergenceGuard::new(l.divergence_error, l.divergence_periods)?,
            flags: vec![false; n],
            error: vec![0.0; n],
        })
    }

    /// Re-arm a tripped guard with the reference restarting at `home` (the safe state's
    /// position), as a new accepted set-point does.
    pub fn rearm_at(&mut self, home: &[f64]) {
        self.guard.rearm();
        self.slew.reset(home);
    }

    /// Take new settings; the reference and a trip are kept (a trip until the next accepted
    /// set-point re-arms it).
    pub fn retune(&mut self, l: &MotionLimits) -> Result<(), String> {
        let (reference, tripped) = (
            self.slew.reference().to_vec(),
            self.guard.tripped().is_some(),
        );
        self.slew = Slew::new(l.slew_rate, &reference)?;
        self.on_target = OnTarget::new(l.window, l.settle_time_s)?;
        let mut g = DivergenceGuard::new(l.divergence_error, l.divergence_periods)?;
        if tripped {
            let zero = vec![0.0; self.target.len()];
            let _ = g.update(&zero, Some("kept over a parameter change".into()));
        }
        self.guard = g;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_retune_keeps_the_reference_and_the_trip() {
        let l = MotionLimits {
            slew_rate: &[1e-3, 1e-3, 0.05],
            window: &[0.2e-6, 0.2e-6, 10e-6],
            settle_time_s: 0.02,
            divergence_error: &[30e-6, 30e-6, 1e-3],
            divergence_periods: 2,
        };
        let mut m = Motion::new(&l).unwrap();
        m.target = vec![10e-6, 0.0, 0.0];
        let r = m.slew.step(&m.target, 1e-3).to_vec();
        // 1 mm/s for 1 ms: 1 µm of the 10 µm.
        assert!((r[0] - 1e-6).abs() < 1e-15, "{r:?}");
        for _ in 0..3 {
            let _ = m.guard.update(&[1e-3, 0.0, 0.0], None);
        }
        assert!(m.guard.tripped().is_some());
        m.retune(&MotionLimits {
            settle_time_s: 0.05,
            ..l
        })
        .unwrap();
        assert_eq!(m.slew.reference()[0], r[0]);
        assert!(m.guard.tripped().is_some());
    }
}
