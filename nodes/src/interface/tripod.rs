//! The tripod node set's topics.

use flexstage_msgs::SensorReadings;

use super::common::{
    actuator_command, actuator_state, joint_states, on_target, pose, sensors, setpoint,
    task_command, wave_trigger, CLOCK, DIAGNOSTICS,
};
use super::{ty, Qos, StageInterface, Topic, USER};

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
        pose("fused z, θx, θy", &[USER], "1 kHz"),
        Topic {
            name: "state_estimate",
            ty: ty::<SensorReadings>(),
            content: "z, θx, θy and their 1st and 2nd derivatives",
            publishers: &["sensor_fusion"],
            subscribers: &["controller"],
            rate: "1 kHz",
            qos: Qos::Sensor,
        },
        task_command("flat command y, ẏ, ÿ, y⃛ of z, θx, θy", "1 kHz"),
        on_target("per axis z, θx, θy: on_target, error, target, inside_s (window + settle time)", "100 Hz"),
        actuator_command("apa_a..c voltage [V]", &["apa_driver"], "1 kHz"),
        actuator_state("applied voltage [V], status", &["apa_driver"], &["stage_sim", "controller"], "1 kHz"),
        sensors("sg_a..c [m], accel_a..c [m/s²]", &["sensor_fusion"], "1 kHz"),
        joint_states("all 15 movable URDF joints: platform_z [m], platform_theta_x/y [rad]; flexure_1/3/4_a..c [rad], apa_a..c [m]", "100 Hz"),
        DIAGNOSTICS,
        CLOCK,
    ],
};
