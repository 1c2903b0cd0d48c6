//! The topics of every stage's node set, as data: name, message type, who publishes and who
//! subscribes, rate and QoS. docs/nodes.md is rendered from these tables
//! ([`crate::interface_doc`]); a test compares the node sources' publisher/subscription
//! declarations with them, and the rclpy peer tests check the live graph against them, so the
//! reference cannot drift from the nodes.

use flexstage_msgs::RosMessage;
use ros2_client::qos::{History, Reliability};
use ros2_client::QosProfile;

use crate::dds::{reliable_qos, sensor_qos, setpoint_qos};

mod common;
mod dfm;
mod hexapod;
mod planar;
mod tripod;

pub use dfm::DFM;
pub use hexapod::HEXAPOD;
pub use planar::PLANAR;
pub use tripod::TRIPOD;

/// The two QoS profiles the node sets use.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Qos {
    /// Sensor streams: [`sensor_qos`].
    Sensor,
    /// Commands, set-points, diagnostics, /clock: [`reliable_qos`].
    Reliable,
    /// Set-points of a controller that checks and counts every one: [`setpoint_qos`].
    Setpoint,
}

impl Qos {
    /// The profile the nodes create their endpoints with.
    pub fn profile(self) -> QosProfile {
        match self {
            Qos::Sensor => sensor_qos(),
            Qos::Reliable => reliable_qos(),
            Qos::Setpoint => setpoint_qos(),
        }
    }

    /// As written in the reference, read from the profile itself (e.g. "reliable, keep last 10").
    pub fn describe(self) -> String {
        let p = self.profile();
        let reliability = match p.reliability {
            Reliability::Reliable { .. } => "reliable",
            Reliability::BestEffort => "best effort",
        };
        match p.history {
            History::KeepLast { depth } => format!("{reliability}, keep last {depth}"),
            History::KeepAll => format!("{reliability}, keep all"),
        }
    }

    /// The name of the function in `dds.rs` that builds the profile.
    pub fn constructor(self) -> &'static str {
        match self {
            Qos::Sensor => "sensor_qos",
            Qos::Reliable => "reliable_qos",
            Qos::Setpoint => "setpoint_qos",
        }
    }
}

/// A ROS 2 message type, taken from the Rust type the nodes serialise.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct MsgType {
    /// Package, e.g. `geometry_msgs`.
    pub package: &'static str,
    /// Type name, e.g. `PoseStamped`.
    pub name: &'static str,
}

impl MsgType {
    /// `pkg/msg/Name`, as `ros2 topic list -t` shows it.
    pub fn ros_name(&self) -> String {
        format!("{}/msg/{}", self.package, self.name)
    }
}

const fn ty<M: RosMessage>() -> MsgType {
    MsgType {
        package: M::PACKAGE,
        name: M::NAME,
    }
}

/// Who is on the other end of a topic besides the stage's own nodes.
pub const USER: &str = "user";
/// Every node of the set (used for `/diagnostics`).
pub const EVERY_NODE: &str = "every node";

/// One topic of a node set.
#[derive(Clone, Copy, Debug)]
pub struct Topic {
    /// Name relative to the stage namespace, or absolute (`/diagnostics`, `/clock`).
    pub name: &'static str,
    /// Message type.
    pub ty: MsgType,
    /// What the message carries in this stage (fields, units).
    pub content: &'static str,
    /// Publishing nodes (roles), or [`USER`] / [`EVERY_NODE`].
    pub publishers: &'static [&'static str],
    /// Subscribing nodes (roles), or [`USER`].
    pub subscribers: &'static [&'static str],
    /// Publishing rate, as text (`1.24 kHz`, `on demand`).
    pub rate: &'static str,
    /// QoS of every endpoint on the topic.
    pub qos: Qos,
}

impl Topic {
    /// Fully qualified name in namespace `ns` (e.g. `/planar_3dof`).
    pub fn qualified(&self, ns: &str) -> String {
        if self.name.starts_with('/') {
            self.name.to_string()
        } else {
            format!("{ns}/{}", self.name)
        }
    }
}

/// A stage's node set.
#[derive(Clone, Copy, Debug)]
pub struct StageInterface {
    /// Stage id.
    pub stage: &'static str,
    /// Namespace of its nodes.
    pub namespace: &'static str,
    /// Node (role) names, in launch order.
    pub nodes: &'static [&'static str],
    /// Its topics.
    pub topics: &'static [Topic],
}

/// Every stage's node set, in the order the reference lists them.
pub const STAGES: [StageInterface; 4] = [PLANAR, DFM, TRIPOD, HEXAPOD];

/// The node set of `stage`, if it has one.
pub fn of(stage: &str) -> Option<&'static StageInterface> {
    STAGES.iter().find(|s| s.stage == stage)
}
