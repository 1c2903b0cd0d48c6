//! The 1-DOF DFM stage (paper 003) as ROS 2 nodes in namespace `/dfm_1dof`.
//!
//! | topic | type | from → to | rate | QoS |
//! |---|---|---|---|---|
//! | `setpoint` | geometry_msgs/PoseStamped (position.x [m]) | user, `trajectory` → `controller` | on demand | reliable |
//! | `pose` | geometry_msgs/PoseStamped | `sensor_fusion` → `controller`, user | `rate_hz` | best effort |
//! | `task_command` | flexstage_msgs/TaskCommand (force on x [N]) | `controller` → `kinematics` | `rate_hz` | reliable |
//! | `actuator_command` | flexstage_msgs/ActuatorCommand (coil current [A]) | `kinematics` → `vcm_driver` | `rate_hz` | reliable |
//! | `actuator_state` | flexstage_msgs/ActuatorState (force [N], current [A]) | `vcm_driver` → `stage_sim` | `rate_hz` | best effort |
//! | `sensors` | flexstage_msgs/SensorReadings (encoder [m]) | `stage_sim` → `sensor_fusion` | `rate_hz` | best effort |
//! | `joint_states` | sensor_msgs/JointState (secondary_slide, motion_head_slide [m, m/s]) | `stage_sim` → user | `rate_hz`/10 | best effort |
//!
//! The node set runs at `rate_hz` (default 2 kHz, the paper's DS1104 ran 10 kHz in-process):
//! the controller tunes itself by Ziegler–Nichols on the simulated loop at its own rate and
//! loop delay at start-up (`dfm_1dof::ziegler_nichols`), unless gains are given.
//! The physics splits as the hardware does: `vcm_driver` = DAC + amplifier (current limit),
//! `stage_sim` = coil force into the two-mass mechanics, back-EMF damping through the
//! amplifier's output resistance, encoder.

pub mod controller;
pub mod kinematics;
pub mod limits;
pub mod sensor_fusion;
pub mod stage_sim;
pub mod vcm_driver;

use flexstage_core::stages::dfm_1dof::params::{DfmParams, NODE_RATE_HZ};
use flexstage_core::stages::dfm_1dof::DfmSetup;

use crate::NodeError;

/// Namespace of the stage.
pub const NAMESPACE: &str = "/dfm_1dof";
const URDF: &str = flexstage_core::stages::dfm_1dof::stage::URDF.text;
const PARAMS: &str = flexstage_core::stages::dfm_1dof::stage::PARAMS.text;

/// The embedded DFM model and parameters.
pub fn setup() -> Result<DfmSetup, NodeError> {
    DfmSetup::load(URDF, "urdf/dfm_1dof.urdf", PARAMS, "params/dfm_1dof.yaml")
        .map_err(NodeError::from)
}

/// Default node rate [Hz].
pub const DEFAULT_RATE_HZ: f64 = NODE_RATE_HZ;

/// Validate a node's live section (`stage_sim`, `vcm_driver`, `controller` of
/// params/dfm_1dof.yaml) with the core's rules: the message names the key and the reason.
fn check_section(set: impl FnOnce(&mut DfmParams)) -> Result<(), String> {
    let mut p = DfmParams::default();
    set(&mut p);
    // The core error reads "{source}: node …: parameter …"; the shell names source and node.
    p.validate().map_err(|e| {
        let m = e.to_string();
        m.find("parameter ")
            .map_or(m.clone(), |i| m[i..].to_string())
    })
}

fn check_rate(r: f64) -> Result<(), String> {
    if r > 0.0 && r <= 20_000.0 {
        Ok(())
    } else {
        Err(format!("rate_hz = {r} must be in (0, 20000]"))
    }
}

/// The trajectory node in this stage's namespace (axes default [x]).
pub mod trajectory {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;

    /// Run until `stop`.
    pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), crate::NodeError> {
        crate::trajectory::run_with_defaults(super::NAMESPACE, argv, stop, "[x]", None)
    }
}
