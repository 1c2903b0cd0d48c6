//! CDR payloads of the message types flexstage knows → typed messages. A payload is the
//! 4-byte encapsulation header (0x00 0x00 = CDR big endian, 0x00 0x01 = CDR little endian;
//! XCDR1, what ROS 2 and `rosbags` write) followed by the plain CDR body; anything else is an
//! error naming the encapsulation, never a panic.

use flexstage_msgs::{
    ActuatorCommand, ActuatorState, Clock, DiagnosticArray, JointState, PoseStamped, RosMessage,
    SensorReadings, TaskCommand,
};
use serde::Deserialize;

/// A decoded message of a known type.
#[derive(Debug, Clone, PartialEq)]
pub enum Decoded {
    /// geometry_msgs/msg/PoseStamped.
    Pose(PoseStamped),
    /// sensor_msgs/msg/JointState.
    JointState(JointState),
    /// diagnostic_msgs/msg/DiagnosticArray.
    Diagnostics(DiagnosticArray),
    /// rosgraph_msgs/msg/Clock.
    Clock(Clock),
    /// flexstage_msgs/msg/ActuatorCommand.
    ActuatorCommand(ActuatorCommand),
    /// flexstage_msgs/msg/ActuatorState.
    ActuatorState(ActuatorState),
    /// flexstage_msgs/msg/SensorReadings.
    SensorReadings(SensorReadings),
    /// flexstage_msgs/msg/TaskCommand.
    TaskCommand(TaskCommand),
}

impl Decoded {
    /// The header stamp [s], if the type has a header.
    pub fn stamp_s(&self) -> Option<f64> {
        let h = match self {
            Decoded::Pose(m) => &m.header,
            Decoded::JointState(m) => &m.header,
            Decoded::Diagnostics(m) => &m.header,
            Decoded::ActuatorCommand(m) => &m.header,
            Decoded::ActuatorState(m) => &m.header,
            Decoded::SensorReadings(m) => &m.header,
            Decoded::TaskCommand(m) => &m.header,
            Decoded::Clock(c) => return Some(c.clock.as_secs()),
        };
        Some(h.stamp.as_secs())
    }
}

/// "pkg/msg/Name" with the `msg/` part optional (ROS 1 style names in some tools).
fn normalise(type_name: &str) -> String {
    let parts: Vec<&str> = type_name.split('/').collect();
    match parts.as_slice() {
        [pkg, name] => format!("{pkg}/msg/{name}"),
        _ => type_name.to_string(),
    }
}

/// Whether [`decode`] knows `type_name`.
pub fn is_known(type_name: &str) -> bool {
    let t = normalise(type_name);
    [
        PoseStamped::type_name(),
        JointState::type_name(),
        DiagnosticArray::type_name(),
        Clock::type_name(),
        ActuatorCommand::type_name(),
        ActuatorState::type_name(),
        SensorReadings::type_name(),
        TaskCommand::type_name(),
    ]
    .contains(&t)
}

fn body<'de, M: Deserialize<'de>>(data: &'de [u8]) -> Result<M, String> {
    if data.len() < 4 {
        return Err(format!(
            "payload of {} bytes is shorter than the 4-byte CDR encapsulation header",
            data.len()
        ));
    }
    let r = match (data[0], data[1]) {
        (0, 1) => cdr_encoding::from_bytes::<M, byteorder::LittleEndian>(&data[4..]),
        (0, 0) => cdr_encoding::from_bytes::<M, byteorder::BigEndian>(&data[4..]),
        (a, b) => {
            return Err(format!(
                "encapsulation 0x{a:02x}{b:02x} is not plain CDR (0x0000 or 0x0001)"
            ))
        }
    };
    r.map(|(m, _)| m).map_err(|e| format!("CDR: {e}"))
}

/// Decode `data` of type `type_name`: Ok(None) for a type this reader does not know.
pub fn decode(type_name: &str, data: &[u8]) -> Result<Option<Decoded>, String> {
    let t = normalise(type_name);
    let d = if t == PoseStamped::type_name() {
        Decoded::Pose(body(data)?)
    } else if t == JointState::type_name() {
        Decoded::JointState(body(data)?)
    } else if t == DiagnosticArray::type_name() {
        Decoded::Diagnostics(body(data)?)
    } else if t == Clock::type_name() {
        Decoded::Clock(body(data)?)
    } else if t == ActuatorCommand::type_name() {
        Decoded::ActuatorCommand(body(data)?)
    } else if t == ActuatorState::type_name() {
        Decoded::ActuatorState(body(data)?)
    } else if t == SensorReadings::type_name() {
        Decoded::SensorReadings(body(data)?)
    } else if t == TaskCommand::type_name() {
        Decoded::TaskCommand(body(data)?)
    } else {
        return Ok(None);
    };
    Ok(Some(d))
}

#[cfg(test)]
mod tests {
    use super::*;
    use flexstage_msgs::{Header, Time};

    fn encode<M: serde::Serialize>(m: &M) -> Vec<u8> {
        let mut d = vec![0u8, 1, 0, 0];
        d.extend(cdr_encoding::to_vec::<M, byteorder::LittleEndian>(m).unwrap());
        d
    }

    #[test]
    fn round_trips_and_rejects_bad_payloads() {
        let js = JointState {
            header: Header {
                stamp: Time {
                    sec: 3,
                    nanosec: 250_000_000,
                },
                frame_id: "base".into(),
            },
            name: vec!["ppca_1".into(), "hinge_a".into()],
            position: vec![1.5e-6, -2e-4],
            velocity: vec![],
            effort: vec![],
        };
        let d = decode("sensor_msgs/msg/JointState", &encode(&js)).unwrap();
        assert_eq!(d, Some(Decoded::JointState(js.clone())));
        assert_eq!(d.unwrap().stamp_s(), Some(3.25));
        // ROS 1 style name, big-endian body.
        let mut be = vec![0u8, 0, 0, 0];
        be.extend(cdr_encoding::to_vec::<JointState, byteorder::BigEndian>(&js).unwrap());
        assert_eq!(
            decode("sensor_msgs/JointState", &be).unwrap(),
            Some(Decoded::JointState(js.clone()))
        );
        assert_eq!(decode("std_msgs/msg/String", &encode(&js)).unwrap(), None);
        assert!(!is_known("std_msgs/msg/String") && is_known("rosgraph_msgs/msg/Clock"));
        let full = encode(&js);
        let e = decode("sensor_msgs/msg/JointState", &full[..full.len() - 9]).unwrap_err();
        assert!(e.starts_with("CDR"), "{e}");
        assert!(decode("sensor_msgs/msg/JointState", &[0, 1]).is_err());
        let mut xcdr2 = full.clone();
        xcdr2[1] = 7;
        assert!(decode("sensor_msgs/msg/JointState", &xcdr2)
            .unwrap_err()
            .contains("0x0007"));
    }
}
