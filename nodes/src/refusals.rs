//! Every refusal counted and reported: set-points (non-finite, unreachable, outside the soft
//! limits) and live parameter sets a node turns down. /diagnostics carries, at most every
//! `REPORT_S`, one status with the running totals per kind and the last reason — so a flood
//! of bad input is rate-limited on the bus yet nothing is lost: a reader that misses a status
//! still sees the totals in the next one.

use std::collections::BTreeMap;

use flexstage_msgs::DiagnosticStatus;

use crate::shell::Shell;

/// Shortest interval between two refusal reports [s].
pub const REPORT_S: f64 = 0.1;

/// Refusal counts of one node (per kind, with the last reason of each kind).
#[derive(Debug, Default)]
pub struct Refusals {
    total: BTreeMap<&'static str, u64>,
    last_by_kind: BTreeMap<&'static str, String>,
    reported: u64,
    last_report_t: Option<f64>,
    params_seen: u64,
}

impl Refusals {
    /// Count one refusal of `kind` with its reason.
    pub fn note(&mut self, kind: &'static str, reason: &str) {
        *self.total.entry(kind).or_default() += 1;
        self.last_by_kind.insert(kind, reason.to_string());
    }

    /// Take in the live-parameter refusals (running total and last reason of `LiveParams`).
    pub fn note_params(&mut self, (count, last): (u64, String)) {
        if count > self.params_seen {
            *self.total.entry("parameter").or_default() += count - self.params_seen;
            self.params_seen = count;
            self.last_by_kind.insert("parameter", last);
        }
    }

    /// All refusals so far.
    pub fn count(&self) -> u64 {
        self.total.values().sum()
    }

    /// Publish the totals if there are refusals not yet reported and the last report is at
    /// least `REPORT_S` old (node time `t` [s]).
    pub fn report(&mut self, sh: &Shell, t: f64) {
        let n = self.count();
        let due = self
            .last_report_t
            .is_none_or(|t0| t - t0 >= REPORT_S || t < t0);
        if n == self.reported || !due {
            return;
        }
        let mut values: Vec<(&str, String)> = vec![
            ("refused_total", n.to_string()),
            ("refused_since_last_report", (n - self.reported).to_string()),
        ];
        let keys: Vec<String> = self.total.keys().map(|k| format!("refused_{k}")).collect();
        for (k, v) in keys.iter().zip(self.total.values()) {
            values.push((k.as_str(), v.to_string()));
        }
        let last: Vec<String> = self
            .last_by_kind
            .iter()
            .map(|(k, r)| format!("{k} ×{}: {r}", self.total.get(k).unwrap_or(&0)))
            .collect();
        sh.diagnose(
            t,
            DiagnosticStatus::WARN,
            &format!(
                "refused {n} in total (+{}); last of each kind: {}",
                n - self.reported,
                last.join(" | ")
            ),
            &values,
        );
        self.reported = n;
        self.last_report_t = Some(t);
    }
}
