//! Which topics the recorder subscribes to: the stage's known topics (name, type, the QoS
//! their publishers offer), narrowed by the `topics` list and the `regex`.

use flexstage_rosbag::qos::Reliability;

use super::RecorderParams;
use crate::shell::Shell;
use crate::NodeError;

/// The topics every stage's node set publishes: (name relative to the stage namespace or
/// absolute, type, offered reliability, offered depth) — what the node shells create.
pub const STAGE_TOPICS: &[(&str, &str, Reliability, u32)] = &[
    (
        "setpoint",
        "geometry_msgs/msg/PoseStamped",
        Reliability::Reliable,
        10,
    ),
    (
        "pose",
        "geometry_msgs/msg/PoseStamped",
        Reliability::BestEffort,
        5,
    ),
    (
        "task_command",
        "flexstage_msgs/msg/TaskCommand",
        Reliability::Reliable,
        10,
    ),
    (
        "actuator_command",
        "flexstage_msgs/msg/ActuatorCommand",
        Reliability::Reliable,
        10,
    ),
    (
        "actuator_state",
        "flexstage_msgs/msg/ActuatorState",
        Reliability::BestEffort,
        5,
    ),
    (
        "sensors",
        "flexstage_msgs/msg/SensorReadings",
        Reliability::BestEffort,
        5,
    ),
    (
        "joint_states",
        "sensor_msgs/msg/JointState",
        Reliability::BestEffort,
        5,
    ),
    (
        "/clock",
        "rosgraph_msgs/msg/Clock",
        Reliability::Reliable,
        10,
    ),
    (
        "/diagnostics",
        "diagnostic_msgs/msg/DiagnosticArray",
        Reliability::Reliable,
        10,
    ),
];

/// The topics to record: (resolved name, type, reliability, depth).
pub fn select_topics(
    sh: &Shell,
    p: &RecorderParams,
) -> Result<Vec<(String, &'static str, Reliability, u32)>, NodeError> {
    let known: Vec<_> = STAGE_TOPICS
        .iter()
        .map(|(n, t, r, d)| (sh.resolve(n), *t, *r, *d))
        .collect();
    let mut out = Vec::new();
    if p.topics.is_empty() {
        out = known.clone();
    } else {
        for want in &p.topics {
            let full = sh.resolve(want);
            let k = known.iter().find(|k| k.0 == full).ok_or_else(|| {
                NodeError::Params(format!(
                    "recorder topics: {full} is not a topic of the stage (known: {})",
                    known
                        .iter()
                        .map(|k| k.0.as_str())
                        .collect::<Vec<_>>()
                        .join(", ")
                ))
            })?;
            out.push(k.clone());
        }
    }
    let re = regex::Regex::new(&p.regex).map_err(|e| NodeError::Params(e.to_string()))?;
    out.retain(|k| re.is_match(&k.0));
    if out.is_empty() {
        return Err(NodeError::Params(format!(
            "recorder: no topic selected (topics {:?}, regex {:?})",
            p.topics, p.regex
        )));
    }
    Ok(out)
}
