//! Loop period and overruns of a fixed-rate node, reported on /diagnostics twice a second
//! (controller and stage_sim of the tripod and hexapod sets).

/// Counts late ticks of a loop.
#[derive(Debug, Clone)]
pub struct LoopStats {
    period_s: f64,
    every: u64,
    k: u64,
    overruns: u64,
    worst_late_s: f64,
}

impl LoopStats {
    /// For a loop at `rate_hz` [Hz].
    pub fn new(rate_hz: f64) -> Self {
        LoopStats {
            period_s: 1.0 / rate_hz,
            every: ((rate_hz / 2.0).round() as u64).max(1),
            k: 0,
            overruns: 0,
            worst_late_s: 0.0,
        }
    }

    /// Record one tick that was `late_s` [s] late; every half second the values to report.
    pub fn record(&mut self, late_s: f64) -> Option<Vec<(&'static str, String)>> {
        self.worst_late_s = self.worst_late_s.max(late_s);
        if late_s > 0.5 * self.period_s {
            self.overruns += 1;
        }
        self.k += 1;
        (self.k % self.every == 1).then(|| {
            vec![
                ("period_s", format!("{:.6}", self.period_s)),
                ("overruns", self.overruns.to_string()),
                ("worst_late_s", format!("{:.6}", self.worst_late_s)),
            ]
        })
    }
}
