//! Rust types of the ROS 2 messages flexstage publishes and subscribes. Field order and types
//! follow the .msg definitions exactly, because CDR is positional: serde serialises the
//! fields in declaration order, which `ros2-client` (and the bag writer) turn into XCDR1
//! little-endian bytes. `tests/cdr_layout.rs` checks our bytes against a decoder that only
//! knows the .msg text.
//!
//! .msg constants are `u8` associated constants, not Rust enums (see docs/design.md).

use serde::{Deserialize, Serialize};

pub mod definitions;
pub mod lifecycle;
pub mod type_hash;

/// ROS type name of a message, "pkg/msg/Name", and its package and short name.
pub trait RosMessage {
    /// Package, e.g. "geometry_msgs".
    const PACKAGE: &'static str;
    /// Type name, e.g. "PoseStamped".
    const NAME: &'static str;

    /// "pkg/msg/Name".
    fn type_name() -> String {
        format!("{}/msg/{}", Self::PACKAGE, Self::NAME)
    }

    /// The `ros2msg` schema text with all dependencies (for bags).
    fn schema_text() -> String {
        definitions::schema_text(&format!("{}/{}", Self::PACKAGE, Self::NAME))
            .expect("every RosMessage has a definition")
    }

    /// The RIHS01 type hash (REP-2011) of the type, from its definition.
    fn type_hash() -> String {
        type_hash::known_type_hash(&Self::type_name())
            .expect("every RosMessage has a parsable definition")
    }
}

macro_rules! ros_message {
    ($t:ty, $pkg:literal, $name:literal) => {
        impl RosMessage for $t {
            const PACKAGE: &'static str = $pkg;
            const NAME: &'static str = $name;
        }
    };
}

/// builtin_interfaces/msg/Time.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Time {
    /// Seconds [s].
    pub sec: i32,
    /// Nanoseconds [ns], < 1e9.
    pub nanosec: u32,
}

impl Time {
    /// From seconds [s] (non-negative, finite; saturates otherwise).
    pub fn from_secs(t: f64) -> Self {
        let t = if t.is_finite() { t.max(0.0) } else { 0.0 };
        let sec = t.floor();
        let mut nanosec = ((t - sec) * 1e9).round() as u32;
        let mut sec = sec as i32;
        if nanosec >= 1_000_000_000 {
            sec += 1;
            nanosec -= 1_000_000_000;
        }
        Time { sec, nanosec }
    }

    /// To seconds [s].
    pub fn as_secs(&self) -> f64 {
        self.sec as f64 + self.nanosec as f64 * 1e-9
    }
}
ros_message!(Time, "builtin_interfaces", "Time");

/// std_msgs/msg/Header.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Time stamp.
    pub stamp: Time,
    /// Frame id.
    pub frame_id: String,
}
ros_message!(Header, "std_msgs", "Header");

/// geometry_msgs/msg/Point [m].
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Point {
    /// x [m].
    pub x: f64,
    /// y [m].
    pub y: f64,
    /// z [m].
    pub z: f64,
}

/// geometry_msgs/msg/Quaternion.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Quaternion {
    /// x.
    pub x: f64,
    /// y.
    pub y: f64,
    /// z.
    pub z: f64,
    /// w.
    pub w: f64,
}

impl Default for Quaternion {
    fn default() -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: 0.0,
            w: 1.0,
        }
    }
}

impl Quaternion {
    /// Rotation about z by `yaw` [rad].
    pub fn from_yaw(yaw: f64) -> Self {
        Quaternion {
            x: 0.0,
            y: 0.0,
            z: (yaw / 2.0).sin(),
            w: (yaw / 2.0).cos(),
        }
    }

    /// Roll, pitch, yaw [rad] (ZYX convention, REP 103).
    pub fn to_rpy(&self) -> [f64; 3] {
        let Quaternion { x, y, z, w } = *self;
        let roll = (2.0 * (w * x + y * z)).atan2(1.0 - 2.0 * (x * x + y * y));
        let pitch = (2.0 * (w * y - z * x)).clamp(-1.0, 1.0).asin();
        let yaw = (2.0 * (w * z + x * y)).atan2(1.0 - 2.0 * (y * y + z * z));
        [roll, pitch, yaw]
    }

    /// From roll, pitch, yaw [rad].
    pub fn from_rpy(r: f64, p: f64, y: f64) -> Self {
        let (sr, cr) = (r / 2.0).sin_cos();
        let (sp, cp) = (p / 2.0).sin_cos();
        let (sy, cy) = (y / 2.0).sin_cos();
        Quaternion {
            x: sr * cp * cy - cr * sp * sy,
            y: cr * sp * cy + sr * cp * sy,
            z: cr * cp * sy - sr * sp * cy,
            w: cr * cp * cy + sr * sp * sy,
        }
    }
}

/// geometry_msgs/msg/Pose.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// Position [m].
    pub position: Point,
    /// Orientation.
    pub orientation: Quaternion,
}

/// geometry_msgs/msg/PoseStamped.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct PoseStamped {
    /// Header.
    pub header: Header,
    /// Pose.
    pub pose: Pose,
}
ros_message!(PoseStamped, "geometry_msgs", "PoseStamped");

/// sensor_msgs/msg/JointState.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Header.
    pub header: Header,
    /// Joint names (URDF).
    pub name: Vec<String>,
    /// Positions [rad or m].
    pub position: Vec<f64>,
    /// Velocities [rad/s or m/s].
    pub velocity: Vec<f64>,
    /// Efforts [N·m or N].
    pub effort: Vec<f64>,
}
ros_message!(JointState, "sensor_msgs", "JointState");

/// rosgraph_msgs/msg/Clock.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Clock {
    /// Simulated time.
    pub clock: Time,
}
ros_message!(Clock, "rosgraph_msgs", "Clock");

/// diagnostic_msgs/msg/KeyValue.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct KeyValue {
    /// Key.
    pub key: String,
    /// Value.
    pub value: String,
}

/// diagnostic_msgs/msg/DiagnosticStatus.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticStatus {
    /// OK, WARN, ERROR or STALE.
    pub level: u8,
    /// Name of the component.
    pub name: String,
    /// Human-readable message.
    pub message: String,
    /// Hardware id.
    pub hardware_id: String,
    /// Values.
    pub values: Vec<KeyValue>,
}

impl DiagnosticStatus {
    /// Level OK.
    pub const OK: u8 = 0;
    /// Level WARN.
    pub const WARN: u8 = 1;
    /// Level ERROR.
    pub const ERROR: u8 = 2;
    /// Level STALE.
    pub const STALE: u8 = 3;
}

/// diagnostic_msgs/msg/DiagnosticArray.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct DiagnosticArray {
    /// Header.
    pub header: Header,
    /// Statuses.
    pub status: Vec<DiagnosticStatus>,
}
ros_message!(DiagnosticArray, "diagnostic_msgs", "DiagnosticArray");

/// flexstage_msgs/msg/ActuatorCommand.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ActuatorCommand {
    /// Header.
    pub header: Header,
    /// Actuator names.
    pub name: Vec<String>,
    /// Set-points (SI per actuator kind).
    pub setpoint: Vec<f64>,
}
ros_message!(ActuatorCommand, "flexstage_msgs", "ActuatorCommand");

/// flexstage_msgs/msg/ActuatorState.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ActuatorState {
    /// Header.
    pub header: Header,
    /// Actuator names.
    pub name: Vec<String>,
    /// Output into the mechanism [m or N].
    pub output: Vec<f64>,
    /// Embedded sensor reading [m].
    pub sensor: Vec<f64>,
    /// Drive quantity [V, A or Pa].
    pub drive: Vec<f64>,
    /// OK, CLAMPED or SAFE_STATE per actuator.
    pub status: Vec<u8>,
}

impl ActuatorState {
    /// Status: normal.
    pub const OK: u8 = 0;
    /// Status: a limit clamped the command.
    pub const CLAMPED: u8 = 1;
    /// Status: watchdog safe state.
    pub const SAFE_STATE: u8 = 2;
}
ros_message!(ActuatorState, "flexstage_msgs", "ActuatorState");

/// flexstage_msgs/msg/SensorReadings.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct SensorReadings {
    /// Header.
    pub header: Header,
    /// Sensor names.
    pub name: Vec<String>,
    /// Readings [SI].
    pub value: Vec<f64>,
}
ros_message!(SensorReadings, "flexstage_msgs", "SensorReadings");

/// flexstage_msgs/msg/TaskCommand.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct TaskCommand {
    /// Header.
    pub header: Header,
    /// Axis names.
    pub axis: Vec<String>,
    /// Values [m or rad].
    pub value: Vec<f64>,
}
ros_message!(TaskCommand, "flexstage_msgs", "TaskCommand");

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn time_round_trips_and_carries_nanoseconds() {
        let t = Time::from_secs(12.000_000_999_6);
        assert_eq!(
            t,
            Time {
                sec: 12,
                nanosec: 1000
            }
        );
        assert!((Time::from_secs(3.25).as_secs() - 3.25).abs() < 1e-12);
        assert_eq!(Time::from_secs(f64::NAN), Time::default());
    }

    #[test]
    fn quaternion_yaw_round_trip() {
        for y in [-3.0, -0.2, 0.0, 1e-3, 2.5] {
            let q = Quaternion::from_yaw(y);
            assert!((q.to_rpy()[2] - y).abs() < 1e-12);
            let q2 = Quaternion::from_rpy(0.01, -0.02, y);
            let rpy = q2.to_rpy();
            assert!(
                (rpy[0] - 0.01).abs() < 1e-12
                    && (rpy[1] + 0.02).abs() < 1e-12
                    && (rpy[2] - y).abs() < 1e-12
            );
        }
    }
}
