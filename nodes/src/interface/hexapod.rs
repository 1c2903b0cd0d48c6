//! The hexapod node set's topics.

use flexstage_msgs::SensorReadings;

use super::common::{
    actuator_command, actuator_state, joint_states, on_target, pose, sensors, setpoint,
    task_command, wave_trigger, CLOCK, DIAGNOSTICS,
};
use super::{ty, Qos, StageInterface, Topic, USER};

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
        pose("Δ = R_m⁻¹·probes − home", &["controller", USER], "1 kHz"),
        task_command("pose command", "1 kHz"),
        on_target("per axis x, y, z, roll, pitch, yaw: on_target, error, target, inside_s (window + settle time)", "100 Hz"),
        actuator_command("leg1..6_actuator elongation [m]", &["hydraulic_valve_driver"], "1 kHz"),
        actuator_state("coil current [A], LVDT [m], pressure demand [Pa], status", &["hydraulic_valve_driver"], &["stage_sim", "controller"], "1 kHz"),
        sensors("lvdt_1..6 [m], probe_1..6 [m], gauge_1..6 [Pa]", &["sensor_fusion", "hydraulic_valve_driver"], "1 kHz"),
        Topic {
            name: "coarse_axis",
            ty: ty::<SensorReadings>(),
            content: "programmed x, y, z; true and measured error [m]",
            publishers: &["cnc_coarse_axis"],
            subscribers: &["controller", USER],
            rate: "100 Hz",
            qos: Qos::Sensor,
        },
        joint_states("all 27 movable URDF joints: leg1..6_base_weld_rx/ry/rz [rad], leg1..6_actuator (leg length change) [m], leg1_top_weld_rx/ry/rz [rad]", "100 Hz"),
        DIAGNOSTICS,
        CLOCK,
    ],
};
