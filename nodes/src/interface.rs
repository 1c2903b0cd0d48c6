//! The topics of every stage's node set, as data: name, message type, who publishes and who
//! subscribes, rate and QoS. docs/nodes.md is rendered from these tables
//! ([`crate::interface_doc`]); a test compares the node sources' publisher/subscription
//! declarations with them, and the rclpy peer tests check the live graph against them, so the
//! reference cannot drift from the nodes.

use flexstage_msgs::{
    ActuatorCommand, ActuatorState, Clock, DiagnosticArray, JointState, PoseStamped, RosMessage,
    SensorReadings, TaskCommand,
};
use ros2_client::qos::{History, Reliability};
use ros2_client::QosProfile;

use crate::dds::{reliable_qos, sensor_qos, setpoint_qos};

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

const DIAGNOSTICS: Topic = Topic {
    name: "/diagnostics",
    ty: ty::<DiagnosticArray>(),
    content: "status, limits, watchdogs, loop statistics",
    publishers: &[EVERY_NODE],
    subscribers: &[USER],
    rate: "2 Hz + on events",
    qos: Qos::Reliable,
};

const CLOCK: Topic = Topic {
    name: "/clock",
    ty: ty::<Clock>(),
    content: "simulated time, with `stage_sim -p publish_clock:=true`; followed by nodes started with `-p use_sim_time:=true`",
    publishers: &["stage_sim"],
    subscribers: &[EVERY_NODE, USER],
    rate: "every step",
    qos: Qos::Reliable,
};

const fn setpoint(content: &'static str) -> Topic {
    Topic {
        name: "setpoint",
        ty: ty::<PoseStamped>(),
        content,
        publishers: &[USER, "trajectory"],
        subscribers: &["controller"],
        rate: "on demand",
        qos: Qos::Setpoint,
    }
}

const fn wave_trigger(subscribers: &'static [&'static str]) -> Topic {
    Topic {
        name: "wave_trigger",
        ty: ty::<DiagnosticArray>(),
        content: "wave generator trigger events (cycle_start, point, end; cycle, tick), stamped like their tick's set-point",
        publishers: &["trajectory"],
        subscribers,
        rate: "on demand",
        qos: Qos::Reliable,
    }
}

/// The planar 3-DOF stage (paper 000).
pub const PLANAR: StageInterface = StageInterface {
    stage: "planar_3dof",
    namespace: "/planar_3dof",
    nodes: &[
        "stage_sim",
        "ppca_driver",
        "sensor_fusion",
        "kinematics",
        "controller",
        "trajectory",
    ],
    topics: &[
        setpoint("x, y [m], yaw = θz [rad], relative to home; each one checked and counted"),
        wave_trigger(&["controller", USER]),
        Topic {
            name: "pose",
            ty: ty::<PoseStamped>(),
            content: "fused probe pose x, y, θz relative to home",
            publishers: &["sensor_fusion"],
            subscribers: &["controller", USER],
            rate: "1.24 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "task_command",
            ty: ty::<TaskCommand>(),
            content: "task-space command x, y, θz",
            publishers: &["controller"],
            subscribers: &["kinematics"],
            rate: "1.24 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "on_target",
            ty: ty::<DiagnosticArray>(),
            content: "per axis x, y, θz: on_target, error, target, inside_s (window + settle time)",
            publishers: &["controller"],
            subscribers: &[USER],
            rate: "124 Hz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_command",
            ty: ty::<ActuatorCommand>(),
            content: "ppca_1..3 nominal displacement [m]",
            publishers: &["kinematics"],
            subscribers: &["ppca_driver", "controller"],
            rate: "1.24 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_state",
            ty: ty::<ActuatorState>(),
            content: "PPCA output [m], SGS reading [m], drive, status",
            publishers: &["ppca_driver"],
            subscribers: &["stage_sim"],
            rate: "1.24 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "sensors",
            ty: ty::<SensorReadings>(),
            content: "probe_1..3 [m]",
            publishers: &["stage_sim"],
            subscribers: &["sensor_fusion", "controller"],
            rate: "1.24 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "joint_states",
            ty: ty::<JointState>(),
            content: "ppca_1..3 [m], tree hinges [rad]",
            publishers: &["stage_sim"],
            subscribers: &[USER],
            rate: "124 Hz",
            qos: Qos::Sensor,
        },
        DIAGNOSTICS,
        CLOCK,
    ],
};

/// The 1-DOF DFM stage (paper 003).
pub const DFM: StageInterface = StageInterface {
    stage: "dfm_1dof",
    namespace: "/dfm_1dof",
    nodes: &[
        "stage_sim",
        "vcm_driver",
        "sensor_fusion",
        "kinematics",
        "controller",
        "trajectory",
    ],
    topics: &[
        setpoint("position.x [m]"),
        wave_trigger(&[USER]),
        Topic {
            name: "pose",
            ty: ty::<PoseStamped>(),
            content: "encoder position x [m]",
            publishers: &["sensor_fusion"],
            subscribers: &["controller", USER],
            rate: "2 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "task_command",
            ty: ty::<TaskCommand>(),
            content: "force on x [N]",
            publishers: &["controller"],
            subscribers: &["kinematics"],
            rate: "2 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "on_target",
            ty: ty::<DiagnosticArray>(),
            content: "axis x: on_target, error, target, inside_s (window + settle time)",
            publishers: &["controller"],
            subscribers: &[USER],
            rate: "100 Hz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_command",
            ty: ty::<ActuatorCommand>(),
            content: "vcm coil current [A]",
            publishers: &["kinematics"],
            subscribers: &["vcm_driver"],
            rate: "2 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_state",
            ty: ty::<ActuatorState>(),
            content: "coil force [N], current [A], status",
            publishers: &["vcm_driver"],
            subscribers: &["stage_sim"],
            rate: "2 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "sensors",
            ty: ty::<SensorReadings>(),
            content: "encoder [m]",
            publishers: &["stage_sim"],
            subscribers: &["sensor_fusion"],
            rate: "2 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "joint_states",
            ty: ty::<JointState>(),
            content: "secondary_slide, motion_head_slide [m, m/s]",
            publishers: &["stage_sim"],
            subscribers: &[USER],
            rate: "200 Hz",
            qos: Qos::Sensor,
        },
        DIAGNOSTICS,
        CLOCK,
    ],
};

/// The APA tripod (paper 001).
pub const TRIPOD: StageInterface = StageInterface {
    stage: "tripod_3axis",
    namespace: "/tripod_3axis",
    nodes: &[
        "stage_sim",
        "apa_driver",
        "sensor_fusion",
        "kinematics",
        "controller",
        "trajectory",
    ],
    topics: &[
        setpoint("z [m], roll = θx, pitch = θy [rad], relative to rest"),
        wave_trigger(&[USER]),
        Topic {
            name: "pose",
            ty: ty::<PoseStamped>(),
            content: "fused z, θx, θy",
            publishers: &["sensor_fusion"],
            subscribers: &[USER],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "state_estimate",
            ty: ty::<SensorReadings>(),
            content: "z, θx, θy and their 1st and 2nd derivatives",
            publishers: &["sensor_fusion"],
            subscribers: &["controller"],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "task_command",
            ty: ty::<TaskCommand>(),
            content: "flat command y, ẏ, ÿ, y⃛ of z, θx, θy",
            publishers: &["controller"],
            subscribers: &["kinematics"],
            rate: "1 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "on_target",
            ty: ty::<DiagnosticArray>(),
            content:
                "per axis z, θx, θy: on_target, error, target, inside_s (window + settle time)",
            publishers: &["controller"],
            subscribers: &[USER],
            rate: "100 Hz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_command",
            ty: ty::<ActuatorCommand>(),
            content: "apa_a..c voltage [V]",
            publishers: &["kinematics"],
            subscribers: &["apa_driver"],
            rate: "1 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_state",
            ty: ty::<ActuatorState>(),
            content: "applied voltage [V], status",
            publishers: &["apa_driver"],
            subscribers: &["stage_sim", "controller"],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "sensors",
            ty: ty::<SensorReadings>(),
            content: "sg_a..c [m], accel_a..c [m/s²]",
            publishers: &["stage_sim"],
            subscribers: &["sensor_fusion"],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "joint_states",
            ty: ty::<JointState>(),
            content: "all 15 movable URDF joints: platform_z [m], platform_theta_x/y [rad]; flexure_1/3/4_a..c [rad], apa_a..c [m]",
            publishers: &["stage_sim"],
            subscribers: &[USER],
            rate: "100 Hz",
            qos: Qos::Sensor,
        },
        DIAGNOSTICS,
        CLOCK,
    ],
};

/// The hydraulic hexapod beside a CNC coarse axis (paper 002).
pub const HEXAPOD: StageInterface = StageInterface {
    stage: "hexapod_6dof",
    namespace: "/hexapod_6dof",
    nodes: &[
        "stage_sim",
        "hydraulic_valve_driver",
        "cnc_coarse_axis",
        "sensor_fusion",
        "kinematics",
        "controller",
        "trajectory",
    ],
    topics: &[
        setpoint("x, y, z [m], roll, pitch, yaw [rad], relative to home"),
        wave_trigger(&[USER]),
        Topic {
            name: "pose",
            ty: ty::<PoseStamped>(),
            content: "Δ = R_m⁻¹·probes − home",
            publishers: &["sensor_fusion"],
            subscribers: &["controller", USER],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "task_command",
            ty: ty::<TaskCommand>(),
            content: "pose command",
            publishers: &["controller"],
            subscribers: &["kinematics"],
            rate: "1 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "on_target",
            ty: ty::<DiagnosticArray>(),
            content: "per axis x, y, z, roll, pitch, yaw: on_target, error, target, inside_s (window + settle time)",
            publishers: &["controller"],
            subscribers: &[USER],
            rate: "100 Hz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_command",
            ty: ty::<ActuatorCommand>(),
            content: "leg1..6_actuator elongation [m]",
            publishers: &["kinematics"],
            subscribers: &["hydraulic_valve_driver"],
            rate: "1 kHz",
            qos: Qos::Reliable,
        },
        Topic {
            name: "actuator_state",
            ty: ty::<ActuatorState>(),
            content: "coil current [A], LVDT [m], pressure demand [Pa], status",
            publishers: &["hydraulic_valve_driver"],
            subscribers: &["stage_sim", "controller"],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "sensors",
            ty: ty::<SensorReadings>(),
            content: "lvdt_1..6 [m], probe_1..6 [m], gauge_1..6 [Pa]",
            publishers: &["stage_sim"],
            subscribers: &["sensor_fusion", "hydraulic_valve_driver"],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "coarse_axis",
            ty: ty::<SensorReadings>(),
            content: "programmed x, y, z; true and measured error [m]",
            publishers: &["cnc_coarse_axis"],
            subscribers: &["controller", USER],
            rate: "100 Hz",
            qos: Qos::Sensor,
        },
        Topic {
            name: "joint_states",
            ty: ty::<JointState>(),
            content: "all 27 movable URDF joints: leg1..6_base_weld_rx/ry/rz [rad], leg1..6_actuator (leg length change) [m], leg1_top_weld_rx/ry/rz [rad]",
            publishers: &["stage_sim"],
            subscribers: &[USER],
            rate: "100 Hz",
            qos: Qos::Sensor,
        },
        DIAGNOSTICS,
        CLOCK,
    ],
};

/// Every stage's node set, in the order the reference lists them.
pub const STAGES: [StageInterface; 4] = [PLANAR, DFM, TRIPOD, HEXAPOD];

/// The node set of `stage`, if it has one.
pub fn of(stage: &str) -> Option<&'static StageInterface> {
    STAGES.iter().find(|s| s.stage == stage)
}
