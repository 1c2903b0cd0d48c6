//! On-target status per axis (a PI controller's ONT? with its settle window and settle time):
//! an axis is on target once its reference has reached the target and its error has stayed
//! within the window for the settle time without a break.

/// On-target state of all axes.
#[derive(Debug, Clone, PartialEq)]
pub struct OnTarget {
    /// Window per axis: |target − measured| at most this (m or rad).
    pub window: Vec<f64>,
    /// Time the error must stay within the window [s].
    pub settle_s: f64,
    inside_s: Vec<f64>,
}

impl OnTarget {
    /// Windows (positive) per axis and settle time `settle_s` ≥ 0 [s].
    pub fn new(window: &[f64], settle_s: f64) -> Result<Self, String> {
        if window.iter().any(|w| !(w.is_finite() && *w > 0.0)) || !(settle_s >= 0.0) {
            return Err(format!(
                "on-target windows {window:?} must be positive and the settle time {settle_s} s non-negative"
            ));
        }
        Ok(OnTarget {
            window: window.to_vec(),
            settle_s: settle_s.min(1e9),
            inside_s: vec![0.0; window.len()],
        })
    }

    /// One period `dt` [s] with per-axis `error` (target − measured) and whether the slewed
    /// reference has `arrived` at the target; returns the per-axis on-target flags.
    pub fn update(&mut self, error: &[f64], arrived: bool, dt: f64) -> Vec<bool> {
        for (i, t) in self.inside_s.iter_mut().enumerate() {
            let e = error.get(i).copied().unwrap_or(f64::NAN);
            *t = if arrived && e.abs() <= self.window[i] {
                *t + dt
            } else {
                0.0
            };
        }
        self.flags()
    }

    /// Per-axis flags as of the last update.
    pub fn flags(&self) -> Vec<bool> {
        // Half a period of tolerance: the time is a sum of periods.
        self.inside_s
            .iter()
            .map(|t| *t > 0.0 && *t + 1e-9 >= self.settle_s)
            .collect()
    }

    /// How long each axis has been inside its window [s].
    pub fn inside_s(&self) -> &[f64] {
        &self.inside_s
    }

    /// Forget the history (new target).
    pub fn restart(&mut self) {
        self.inside_s.fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn on_target_after_the_settle_time_inside_the_window_and_reset_by_a_break() {
        let dt = 1e-3;
        let mut o = OnTarget::new(&[50e-9, 1e-6], 0.01).unwrap();
        // Inside for 9 ms: not yet; the 10th millisecond: on target.
        for _ in 0..9 {
            assert_eq!(o.update(&[10e-9, 0.0], true, dt), vec![false, false]);
        }
        assert_eq!(o.update(&[10e-9, 0.0], true, dt), vec![true, true]);
        // One sample out of the window restarts the axis' clock.
        assert_eq!(o.update(&[60e-9, 0.0], true, dt), vec![false, true]);
        // Not arrived (still slewing): nobody is on target.
        assert_eq!(o.update(&[0.0, 0.0], false, dt), vec![false, false]);
        assert!(OnTarget::new(&[0.0], 0.01).is_err());
    }
}
