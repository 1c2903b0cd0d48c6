//! The dfm node set's topics.

use super::common::{
    actuator_command, actuator_state, joint_states, on_target, pose, sensors, setpoint,
    task_command, wave_trigger, CLOCK, DIAGNOSTICS,
};
use super::{StageInterface, USER};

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
        pose("encoder position x [m]", &["controller", USER], "2 kHz"),
        task_command("force on x [N]", "2 kHz"),
        on_target(
            "axis x: on_target, error, target, inside_s (window + settle time)",
            "100 Hz",
        ),
        actuator_command("vcm coil current [A]", &["vcm_driver"], "2 kHz"),
        actuator_state(
            "coil force [N], current [A], status",
            &["vcm_driver"],
            &["stage_sim"],
            "2 kHz",
        ),
        sensors("encoder [m]", &["sensor_fusion"], "2 kHz"),
        joint_states("secondary_slide, motion_head_slide [m, m/s]", "200 Hz"),
        DIAGNOSTICS,
        CLOCK,
    ],
};
