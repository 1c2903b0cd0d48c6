//! .msg definitions of every message type we use, for bag schemas (MCAP `ros2msg` encoding:
//! the top-level text, then for each nested type a line of 80 `=`, `MSG: pkg/Type` and its
//! text). Standard types as in ROS 2 Humble/Jazzy (comments dropped); ours from msgs/msg.

/// (full type name "pkg/msg/Name" without "/msg/" as used in `MSG:` lines, definition).
pub const DEFINITIONS: &[(&str, &str)] = &[
    ("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n"),
    ("std_msgs/Header", "builtin_interfaces/Time stamp\nstring frame_id\n"),
    ("geometry_msgs/Point", "float64 x\nfloat64 y\nfloat64 z\n"),
    ("geometry_msgs/Quaternion", "float64 x 0\nfloat64 y 0\nfloat64 z 0\nfloat64 w 1\n"),
    ("geometry_msgs/Pose", "Point position\nQuaternion orientation\n"),
    ("geometry_msgs/PoseStamped", "std_msgs/Header header\nPose pose\n"),
    ("sensor_msgs/JointState", "std_msgs/Header header\nstring[] name\nfloat64[] position\nfloat64[] velocity\nfloat64[] effort\n"),
    ("rosgraph_msgs/Clock", "builtin_interfaces/Time clock\n"),
    ("diagnostic_msgs/KeyValue", "string key\nstring value\n"),
    (
        "diagnostic_msgs/DiagnosticStatus",
        "byte OK=0\nbyte WARN=1\nbyte ERROR=2\nbyte STALE=3\nbyte level\nstring name\nstring message\nstring hardware_id\nKeyValue[] values\n",
    ),
    ("diagnostic_msgs/DiagnosticArray", "std_msgs/Header header\nDiagnosticStatus[] status\n"),
    (
        "rcl_interfaces/Log",
        "uint8 DEBUG=10\nuint8 INFO=20\nuint8 WARN=30\nuint8 ERROR=40\nuint8 FATAL=50\nbuiltin_interfaces/Time stamp\nuint8 level\nstring name\nstring msg\nstring file\nstring function\nuint32 line\n",
    ),
    // Published by ros2-client itself for every node: /parameter_events, ros_discovery_info.
    (
        "rcl_interfaces/ParameterValue",
        "uint8 type\nbool bool_value\nint64 integer_value\nfloat64 double_value\nstring string_value\nbyte[] byte_array_value\nbool[] bool_array_value\nint64[] integer_array_value\nfloat64[] double_array_value\nstring[] string_array_value\n",
    ),
    ("rcl_interfaces/Parameter", "string name\nParameterValue value\n"),
    (
        "rcl_interfaces/ParameterEvent",
        "builtin_interfaces/Time stamp\nstring node\nParameter[] new_parameters\nParameter[] changed_parameters\nParameter[] deleted_parameters\n",
    ),
    ("rmw_dds_common/Gid", "char[16] data\n"),
    (
        "rmw_dds_common/NodeEntitiesInfo",
        "string<=256 node_namespace\nstring<=256 node_name\nGid[] reader_gid_seq\nGid[] writer_gid_seq\n",
    ),
    (
        "rmw_dds_common/ParticipantEntitiesInfo",
        "Gid gid\nNodeEntitiesInfo[] node_entities_info_seq\n",
    ),
    ("lifecycle_msgs/State", "uint8 id\nstring label\n"),
    ("lifecycle_msgs/Transition", "uint8 id\nstring label\n"),
    (
        "lifecycle_msgs/TransitionEvent",
        "uint64 timestamp\nTransition transition\nState start_state\nState goal_state\n",
    ),
    ("flexstage_msgs/ActuatorCommand", include_str!("../msg/ActuatorCommand.msg")),
    ("flexstage_msgs/ActuatorState", include_str!("../msg/ActuatorState.msg")),
    ("flexstage_msgs/SensorReadings", include_str!("../msg/SensorReadings.msg")),
    ("flexstage_msgs/TaskCommand", include_str!("../msg/TaskCommand.msg")),
];

/// The definition of `pkg/Name`.
pub fn definition(name: &str) -> Option<&'static str> {
    DEFINITIONS
        .iter()
        .find(|(n, _)| *n == name)
        .map(|(_, d)| *d)
}

/// Field types of a definition that are messages, resolved to "pkg/Name" (a bare `Name`
/// is in the same package as `owner`).
fn nested(owner: &str, text: &str) -> Vec<String> {
    let pkg = owner.split('/').next().unwrap_or_default();
    let mut out = Vec::new();
    for line in text.lines() {
        let line = line.split('#').next().unwrap_or_default().trim();
        let Some(ty) = line.split_whitespace().next() else {
            continue;
        };
        if line.contains('=') && !line.contains(' ') {
            continue;
        }
        // `string<=N` is a bounded string, `T[<=N]` a bounded sequence: the bound is no type.
        let base = ty.split(['[', '<']).next().unwrap_or_default();
        let primitive = matches!(
            base,
            "bool"
                | "byte"
                | "char"
                | "float32"
                | "float64"
                | "int8"
                | "uint8"
                | "int16"
                | "uint16"
                | "int32"
                | "uint32"
                | "int64"
                | "uint64"
                | "string"
                | "wstring"
        );
        if primitive
            || base.is_empty()
            || line
                .split_whitespace()
                .nth(1)
                .map(|n| n.contains('='))
                .unwrap_or(false)
        {
            continue;
        }
        let full = if base.contains('/') {
            base.replace("/msg/", "/")
        } else {
            format!("{pkg}/{base}")
        };
        out.push(full);
    }
    out
}

/// The MCAP/rosbag2 `ros2msg` schema text of `pkg/Name`: its definition followed by every
/// nested type it depends on (depth first, each once). None if a type is unknown.
pub fn schema_text(name: &str) -> Option<String> {
    schema_text_or_missing(name, &|n| definition(n).map(str::to_string)).ok()
}

/// [`schema_text`] with the definitions of `pkg/Name` from `lookup` (e.g. installed interface
/// packages), or the first type (`pkg/Name`) whose definition `lookup` lacks.
pub fn schema_text_or_missing(
    name: &str,
    lookup: &dyn Fn(&str) -> Option<String>,
) -> Result<String, String> {
    let top = lookup(name).ok_or_else(|| name.to_string())?;
    let mut text = top.clone();
    let mut seen: Vec<String> = vec![name.to_string()];
    let mut stack: Vec<String> = nested(name, &top).into_iter().rev().collect();
    while let Some(dep) = stack.pop() {
        if seen.contains(&dep) {
            continue;
        }
        let d = lookup(&dep).ok_or_else(|| dep.clone())?;
        text.push_str(&format!("\n{}\nMSG: {dep}\n{d}", "=".repeat(80)));
        seen.push(dep.clone());
        for n in nested(&dep, &d).into_iter().rev() {
            stack.push(n);
        }
    }
    Ok(text)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pose_stamped_schema_carries_all_dependencies_once() {
        let s = schema_text("geometry_msgs/PoseStamped").unwrap();
        for dep in [
            "std_msgs/Header",
            "builtin_interfaces/Time",
            "geometry_msgs/Pose",
            "geometry_msgs/Point",
            "geometry_msgs/Quaternion",
        ] {
            assert_eq!(
                s.matches(&format!("MSG: {dep}\n")).count(),
                1,
                "{dep} in\n{s}"
            );
        }
        let d = schema_text("diagnostic_msgs/DiagnosticArray").unwrap();
        assert!(
            d.contains("MSG: diagnostic_msgs/KeyValue")
                && d.contains("MSG: diagnostic_msgs/DiagnosticStatus")
        );
        assert!(schema_text("nope/Nope").is_none());
    }
}
