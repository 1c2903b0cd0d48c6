//! The drivers' command watchdog and safe state, shared by the planar `ppca_driver`, the
//! tripod's `apa_driver` and the hexapod's `hydraulic_valve_driver`: no command for `limit`
//! periods → safe state: the last drive values are held for `hold_s`, then ramped linearly to
//! zero over `ramp_s`; a new command leaves the safe state.

/// The watchdog of one driver (any number of channels).
#[derive(Debug, Clone)]
pub struct Watchdog {
    limit: u32,
    hold_s: f64,
    ramp_s: f64,
    silent: u32,
    since: Option<f64>,
    from: Vec<f64>,
}

impl Watchdog {
    /// Trip after `limit` silent periods [-]; hold `hold_s` [s], ramp over `ramp_s` [s].
    pub fn new(limit: u32, hold_s: f64, ramp_s: f64) -> Self {
        Watchdog {
            limit,
            hold_s,
            ramp_s,
            silent: 0,
            since: None,
            from: Vec::new(),
        }
    }

    /// A command arrived; true if this ends a safe state.
    pub fn fed(&mut self) -> bool {
        self.silent = 0;
        self.since.take().is_some()
    }

    /// A period without a command at time `t` [s], the drive now `current`; true if this
    /// period enters the safe state.
    pub fn starve(&mut self, t: f64, current: &[f64]) -> bool {
        self.silent = self.silent.saturating_add(1);
        if self.silent >= self.limit && self.since.is_none() {
            self.since = Some(t);
            self.from = current.to_vec();
            return true;
        }
        false
    }

    /// [`Self::starve`], and on entering the safe state its WARN on /diagnostics and rosout.
    /// A node that is not active (lifecycle) enters the safe state on this period.
    pub fn starve_reported(&mut self, sh: &crate::shell::Shell, t: f64, current: &[f64]) {
        let inactive = !sh.active();
        if inactive {
            self.silent = self.silent.max(self.limit.saturating_sub(1));
        }
        if self.starve(t, current) {
            let msg = if inactive {
                format!(
                    "not active (lifecycle): safe state (hold {} s, then ramp to 0 in {} s)",
                    self.hold_s, self.ramp_s
                )
            } else {
                format!("watchdog: {}", self.describe())
            };
            sh.diagnose(t, flexstage_msgs::DiagnosticStatus::WARN, &msg, &[]);
        }
    }

    /// Periods without a command so far [-].
    pub fn silent_periods(&self) -> u32 {
        self.silent
    }

    /// In the safe state.
    pub fn safe(&self) -> bool {
        self.since.is_some()
    }

    /// The safe-state drive at time `t` [s] (None outside the safe state): held, then ramped.
    pub fn output(&self, t: f64) -> Option<Vec<f64>> {
        let t0 = self.since?;
        let f = ((t - t0 - self.hold_s) / self.ramp_s).clamp(0.0, 1.0);
        Some(self.from.iter().map(|v| v * (1.0 - f)).collect())
    }

    /// The documented policy, for diagnostics.
    pub fn describe(&self) -> String {
        format!(
            "no command for {} periods; safe state (hold {} s, then ramp to 0 in {} s)",
            self.silent, self.hold_s, self.ramp_s
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn trips_after_the_limit_holds_then_ramps_and_a_command_clears_it() {
        let mut w = Watchdog::new(3, 0.5, 2.0);
        assert!(!w.starve(0.0, &[10.0, -4.0]) && !w.starve(0.1, &[10.0, -4.0]));
        assert!(w.starve(0.2, &[10.0, -4.0]));
        assert!(w.safe() && !w.starve(0.3, &[1.0, 1.0]));
        assert_eq!(w.output(0.6).unwrap(), vec![10.0, -4.0]);
        let mid = w.output(0.2 + 0.5 + 1.0).unwrap();
        assert!((mid[0] - 5.0).abs() < 1e-12 && (mid[1] + 2.0).abs() < 1e-12);
        assert_eq!(w.output(10.0).unwrap(), vec![0.0, 0.0]);
        assert!(w.fed() && !w.safe() && w.output(10.0).is_none());
    }
}
