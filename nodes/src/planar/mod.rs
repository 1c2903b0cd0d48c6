//! The planar 3-DOF stage (paper 000) as ROS 2 nodes in namespace `/planar_3dof`.
//!
//! | topic | type | from → to | rate | QoS |
//! |---|---|---|---|---|
//! | `setpoint` | geometry_msgs/PoseStamped | user, `trajectory` → `controller` | on demand / 1.24 kHz | reliable |
//! | `pose` | geometry_msgs/PoseStamped | `sensor_fusion` → `controller`, user | 1.24 kHz | best effort |
//! | `task_command` | flexstage_msgs/TaskCommand | `controller` → `kinematics` | 1.24 kHz | reliable |
//! | `actuator_command` | flexstage_msgs/ActuatorCommand | `kinematics` → `ppca_driver` | 1.24 kHz | reliable |
//! | `actuator_state` | flexstage_msgs/ActuatorState | `ppca_driver` → `stage_sim` | 1.24 kHz | best effort |
//! | `sensors` | flexstage_msgs/SensorReadings | `stage_sim` → `sensor_fusion` | 1.24 kHz | best effort |
//! | `joint_states` | sensor_msgs/JointState | `stage_sim` → user | 124 Hz | best effort |
//! | `/diagnostics` | diagnostic_msgs/DiagnosticArray | all | 2 Hz and on events | reliable |
//!
//! Poses on `setpoint` and `pose` are relative to the stage's home: the pose with every PPCA at
//! half stroke (the PPCAs only push, so the rest pose is a corner of the workspace). x, y in m,
//! yaw of the orientation = θz in rad.

pub mod controller;
pub mod data_recorder;
pub mod kinematics;
pub mod limits;
pub mod ppca_driver;
pub mod sensor_fusion;
pub mod stage_sim;

/// The trajectory node in this stage's namespace.
pub mod trajectory {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;

    /// Run until `stop`.
    pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), crate::NodeError> {
        crate::trajectory::run_in(super::NAMESPACE, argv, stop)
    }
}

use flexstage_core::stages::planar_3dof::setup::PlanarSetup;
use flexstage_core::stages::planar_3dof::static_calibration::StaticCalibration;
use flexstage_msgs::{Point, Pose, PoseStamped, Quaternion};

use crate::shell::header;
use crate::NodeError;

/// Namespace of the stage.
pub const NAMESPACE: &str = "/planar_3dof";
/// Seed of the start-up calibration, shared by every node so that all agree on home (and
/// with the discovery replay model, which runs the same calibration).
pub use flexstage_core::stages::planar_3dof::setup::CALIBRATION_SEED;

/// The embedded stage model.
pub fn setup() -> Result<PlanarSetup, NodeError> {
    PlanarSetup::embedded().map_err(NodeError::from)
}

/// The stage's workspace-test calibration (deterministic, so every node gets the same home).
pub fn calibration(s: &PlanarSetup) -> Result<StaticCalibration, NodeError> {
    s.calibrate(CALIBRATION_SEED).map_err(NodeError::from)
}

/// (x, y, θ) → PoseStamped.
pub fn to_pose(t: f64, p: [f64; 3]) -> PoseStamped {
    PoseStamped {
        header: header(t, "planar_3dof_home"),
        pose: Pose {
            position: Point {
                x: p[0],
                y: p[1],
                z: 0.0,
            },
            orientation: Quaternion::from_yaw(p[2]),
        },
    }
}

/// PoseStamped → (x, y, θ).
pub fn from_pose(m: &PoseStamped) -> [f64; 3] {
    [
        m.pose.position.x,
        m.pose.position.y,
        m.pose.orientation.to_rpy()[2],
    ]
}
