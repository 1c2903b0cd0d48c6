//! The per-axis on-target status a controller publishes on its `on_target` topic
//! (diagnostic_msgs/DiagnosticArray): one status per axis, named `<ns>/<axis>`, with the values
//! `on_target`, `error`, `target` and `inside_s`, so that a client waiting for a move can tell
//! its own target from the previous one (docs/limits.md, "move and wait").

use flexstage_core::limits::motion::Motion;
use flexstage_msgs::{DiagnosticStatus, KeyValue};

/// The statuses of `m`'s axes `names` in namespace `ns`.
pub fn statuses(ns: &str, names: &[&str], m: &Motion) -> Vec<DiagnosticStatus> {
    let ns = ns.trim_end_matches('/');
    let kv = |k: &str, v: String| KeyValue {
        key: k.into(),
        value: v,
    };
    names
        .iter()
        .enumerate()
        .map(|(i, name)| {
            let on = m.flags.get(i).copied().unwrap_or(false);
            DiagnosticStatus {
                level: DiagnosticStatus::OK,
                name: format!("{ns}/{name}"),
                message: if on { "on target" } else { "moving" }.into(),
                hardware_id: "flexstage-sim".into(),
                values: vec![
                    kv("on_target", on.to_string()),
                    kv(
                        "error",
                        format!("{:.6e}", m.error.get(i).unwrap_or(&f64::NAN)),
                    ),
                    kv(
                        "target",
                        format!("{:.6e}", m.target.get(i).unwrap_or(&f64::NAN)),
                    ),
                    kv(
                        "inside_s",
                        format!("{:.4}", m.on_target.inside_s().get(i).unwrap_or(&0.0)),
                    ),
                ],
            }
        })
        .collect()
}
