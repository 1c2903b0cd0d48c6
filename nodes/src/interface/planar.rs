//! The planar node set's topics.

use super::common::{
    actuator_command, actuator_state, joint_states, on_target, pose, sensors, setpoint,
    task_command, wave_trigger, CLOCK, DIAGNOSTICS,
};
use super::{StageInterface, USER};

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
        pose(
            "fused probe pose x, y, θz relative to home",
            &["controller", USER],
            "1.24 kHz",
        ),
        task_command("task-space command x, y, θz", "1.24 kHz"),
        on_target(
            "per axis x, y, θz: on_target, error, target, inside_s (window + settle time)",
            "124 Hz",
        ),
        actuator_command(
            "ppca_1..3 nominal displacement [m]",
            &["ppca_driver", "controller"],
            "1.24 kHz",
        ),
        actuator_state(
            "PPCA output [m], SGS reading [m], drive, status",
            &["ppca_driver"],
            &["stage_sim"],
            "1.24 kHz",
        ),
        sensors(
            "probe_1..3 [m]",
            &["sensor_fusion", "controller"],
            "1.24 kHz",
        ),
        joint_states("ppca_1..3 [m], tree hinges [rad]", "124 Hz"),
        DIAGNOSTICS,
        CLOCK,
    ],
};
