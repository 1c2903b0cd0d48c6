//! The per-axis on-target status a controller publishes on its `on_target` topic
//! (diagnostic_msgs/DiagnosticArray): one status per axis, named `<ns>/<axis>`, with the values
//! `on_target`, `error`, `target` and `inside_s`, so that a client waiting for a move can tell
//! its own target from the previous one (docs/limits.md, "move and wait").

use flexstage_core::limits::motion::Motion;
use flexstage_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};
use ros2_client::Publisher;

use crate::refusals::Refusals;
use crate::shell::{header, Shell};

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

/// In period `k`, every tenth one, `m`'s statuses of axes `names` on `status` at `t` [s] in
/// `frame` (the topic runs at a tenth of the loop rate).
pub fn publish_every_tenth(
    sh: &Shell,
    status: &Publisher<DiagnosticArray>,
    k: u64,
    t: f64,
    frame: &str,
    names: &[&str],
    m: &Motion,
) {
    if k % 10 == 0 {
        sh.sent(status.publish(DiagnosticArray {
            header: header(t, frame),
            status: statuses(&sh.namespace, names, m),
        }));
    }
}

/// What a controller's running report says of its motion: every axis on target, refusals so
/// far, divergence guard tripped.
pub fn motion_report(m: &Motion, refusals: &Refusals) -> [(&'static str, String); 3] {
    [
        ("on_target", m.flags.iter().all(|f| *f).to_string()),
        ("refused_total", refusals.count().to_string()),
        ("tripped", m.guard.tripped().is_some().to_string()),
    ]
}
