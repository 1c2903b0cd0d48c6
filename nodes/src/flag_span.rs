//! Stretches of flagged readings (a sensor out of range reads ±∞, a malformed message): each
//! reported on /diagnostics once when it starts (WARN) and once when it ends (OK, with its
//! length), never per sample — a probe out of range at 1 kHz would otherwise flood it.

use flexstage_msgs::DiagnosticStatus;

use crate::shell::Shell;

/// Where the readings stand and how many were flagged.
#[derive(Debug, Default)]
pub struct FlagSpan {
    active: bool,
    in_span: u64,
    /// Flagged samples since the node started.
    pub total: u64,
}

impl FlagSpan {
    /// Take one sample at `stamp` [s]: `flagged` or not. A span's start is reported with
    /// `start()` (built only then), its end as `<ended> after N flagged samples`.
    pub fn update(
        &mut self,
        sh: &Shell,
        stamp: f64,
        flagged: bool,
        start: impl FnOnce() -> String,
        ended: &str,
    ) {
        if flagged && !self.active {
            sh.diagnose(stamp, DiagnosticStatus::WARN, &start(), &[]);
        } else if !flagged && self.active {
            let what = format!("{ended} after {} flagged samples", self.in_span);
            sh.diagnose(stamp, DiagnosticStatus::OK, &what, &[]);
            self.in_span = 0;
        }
        self.active = flagged;
        self.in_span += u64::from(flagged);
        self.total += u64::from(flagged);
    }

    /// Take one set of sensor `values` at `stamp` [s] as a stage_sim publishes them: flagged
    /// when any reads ±∞ (out of range) or NaN; the start reported with the readings, the end
    /// as "`what` back in range".
    pub fn readings(&mut self, sh: &Shell, stamp: f64, what: &str, values: &[f64]) {
        let flagged = values.iter().any(|v| !v.is_finite());
        let start = || format!("{what} out of range (readings {values:?}: ±inf flags it)");
        self.update(sh, stamp, flagged, start, &format!("{what} back in range"));
    }
}
