//! The hydraulic hexapod with its CNC coarse axis (paper 002) as ROS 2 nodes in namespace
//! `/hexapod_6dof`.
//!
//! | topic | type | from → to | rate | QoS |
//! |---|---|---|---|---|
//! | `setpoint` | geometry_msgs/PoseStamped (x, y, z [m], roll α, pitch β, yaw γ [rad]) | user, `trajectory` → `controller` | on demand | reliable |
//! | `pose` | geometry_msgs/PoseStamped (from the six probes) | `sensor_fusion` → `controller`, user | 1 kHz | best effort |
//! | `task_command` | flexstage_msgs/TaskCommand (pose command x, y, z, roll, pitch, yaw) | `controller` → `kinematics` | 1 kHz | reliable |
//! | `actuator_command` | flexstage_msgs/ActuatorCommand (leg elongation references [m]) | `kinematics` → `hydraulic_valve_driver` | 1 kHz | reliable |
//! | `actuator_state` | flexstage_msgs/ActuatorState (coil current [A], LVDT [m], pressure demand [Pa], status) | `hydraulic_valve_driver` → `stage_sim`, `controller` | 1 kHz | best effort |
//! | `sensors` | flexstage_msgs/SensorReadings (lvdt_1..6, probe_1..6 [m], gauge_1..6 [Pa]) | `stage_sim` → `sensor_fusion`, `hydraulic_valve_driver` | 1 kHz | best effort |
//! | `coarse_axis` | flexstage_msgs/SensorReadings (programmed x, y, z; error x, y, z; measured error x, y, z [m]) | `cnc_coarse_axis` → `controller` (fine-feed correction), user | 100 Hz | best effort |
//! | `joint_states` | sensor_msgs/JointState (all 27 movable URDF joints: legN_base_weld_rx/ry/rz [rad], legN_actuator [m], leg1_top_weld_rx/ry/rz [rad]) | `stage_sim` → user | 100 Hz | best effort |
//! | `/diagnostics` | diagnostic_msgs/DiagnosticArray | all | 2 Hz and on events | reliable |
//!
//! Poses are relative to home: the platform with every leg at the operating pressure
//! (`controller.bias_pressure_pa`, 125 bar, mid-range so the platform moves both ways), as the
//! nominal map puts it. Two loops: the leg loops (PI on each LVDT, paper Fig. 13: 11 rad/s, 50°)
//! run in `hydraulic_valve_driver` (the servo-valve amplifier with its LVDT), and the
//! `controller` closes an outer integral loop on the probe-measured pose
//! (`pose_gain_per_s`), which removes what the nominal pose→legs map gets wrong (real geometry,
//! influence matrix, leg hysteresis). The node set steps at T0 = `controller.sample_time_s`
//! (1 ms), the paper's PC period.

pub mod cnc_coarse_axis;
pub mod controller;
pub mod hydraulic_valve_driver;
pub mod kinematics;
pub mod limits;
pub mod sensor_fusion;
pub mod stage_sim;

use flexstage_core::stages::hexapod_6dof::params::HexapodParams;
use flexstage_core::stages::hexapod_6dof::HexapodSetup;
use nalgebra::{Matrix6, Vector6};

use crate::pose_axes::Axis;
use crate::NodeError;

/// Namespace of the stage.
pub const NAMESPACE: &str = "/hexapod_6dof";
/// Frame of `setpoint` and `pose`: the platform at home.
pub const FRAME: &str = "hexapod_6dof_home";
/// Task axes: the six pose components (dx, dy, dz, α, β, γ) of paper 002.
pub const AXES: [Axis; 6] = [
    Axis::X,
    Axis::Y,
    Axis::Z,
    Axis::Roll,
    Axis::Pitch,
    Axis::Yaw,
];
/// Names of the task axes on `task_command`.
pub const AXIS_NAMES: [&str; 6] = ["x", "y", "z", "roll", "pitch", "yaw"];
const URDF: &str = flexstage_core::stages::hexapod_6dof::stage::URDF.text;
const PARAMS: &str = flexstage_core::stages::hexapod_6dof::stage::PARAMS.text;

/// The embedded stage (URDF and params/hexapod_6dof.yaml as compiled in).
pub fn setup() -> Result<HexapodSetup, NodeError> {
    HexapodSetup::load(
        URDF,
        "urdf/hexapod_6dof.urdf",
        PARAMS,
        "params/hexapod_6dof.yaml",
    )
    .map_err(NodeError::from)
}

/// URDF joint (and actuator name) of leg `i` (0-based).
pub fn leg_joint(i: usize) -> String {
    format!("leg{}_actuator", i + 1)
}

/// Validate one node's section as part of the embedded parameters (`put` writes the section
/// into them): the core's rules, naming the key.
fn validate_in(put: impl FnOnce(&mut HexapodParams)) -> Result<(), String> {
    let mut p = setup().map_err(|e| e.to_string())?.params;
    p.source_name = "node parameters".into();
    put(&mut p);
    p.validate().map_err(|e| e.to_string())
}

/// The pose → leg elongation map: R_d,real = K⁻¹·R_d with the paper's FE influence factors
/// (Eq. 18), or the nominal R_d (Eq. 9) [m/m, m/rad].
pub fn pose_to_legs(s: &HexapodSetup, nominal: bool) -> Result<Matrix6<f64>, NodeError> {
    if nominal {
        Ok(s.rd())
    } else {
        s.rd_real_fe().map_err(NodeError::from)
    }
}

/// Leg elongation at the operating pressure, rising branch of the nominal leg [m].
pub fn bias_elongation(s: &HexapodSetup) -> f64 {
    flexstage_core::limits::hexapod_reach::bias_elongation(s, s.params.controller.bias_pressure_pa)
}

/// Home: the pose the nominal map gives for every leg at the operating elongation [m, rad].
pub fn home_pose(s: &HexapodSetup) -> Result<Vector6<f64>, NodeError> {
    let m = pose_to_legs(s, false)?;
    m.try_inverse()
        .map(|mi| mi * Vector6::repeat(bias_elongation(s)))
        .ok_or_else(|| NodeError::Core("hexapod_6dof: R_d,real is singular".into()))
}

/// The trajectory node in this stage's namespace (axes default: all six).
pub mod trajectory {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;

    /// Run until `stop`.
    pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), crate::NodeError> {
        crate::trajectory::run_with_defaults(
            super::NAMESPACE,
            argv,
            stop,
            "[x, y, z, roll, pitch, yaw]",
            Some(1000.0),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::LiveParams;
    use flexstage_core::stages::hexapod_6dof::params::{
        CncParams, ControllerParams, StageSimParams, ValveDriverParams,
    };

    use crate::params::test_util::{load_err, with_file};

    #[test]
    fn every_node_reads_its_section_of_the_params_file_and_bad_keys_are_named() {
        let f = concat!(env!("CARGO_MANIFEST_DIR"), "/../params/hexapod_6dof.yaml");
        let a = with_file(f);
        let sim =
            LiveParams::<StageSimParams>::load("stage_sim", NAMESPACE, &a, stage_sim::validate);
        assert_eq!(sim.ok().unwrap().get().0.seed, 2001);
        let v = LiveParams::<ValveDriverParams>::load(
            "hydraulic_valve_driver",
            NAMESPACE,
            &a,
            hydraulic_valve_driver::validate,
        )
        .ok()
        .unwrap()
        .get()
        .0;
        assert_eq!((v.watchdog_periods, v.relief_pressure_pa), (20, 250.0e5));
        let c =
            LiveParams::<ControllerParams>::load("controller", NAMESPACE, &a, controller::validate)
                .ok()
                .unwrap()
                .get()
                .0;
        assert_eq!((c.pose_gain_per_s, c.sample_time_s), (2.0, 1e-3));
        let n = LiveParams::<CncParams>::load(
            "cnc_coarse_axis",
            NAMESPACE,
            &a,
            cnc_coarse_axis::validate,
        );
        assert_eq!(n.ok().unwrap().get().0.publish_every, 10);
        let k = LiveParams::<kinematics::HexapodKinematicsParams>::load(
            "kinematics",
            NAMESPACE,
            &a,
            kinematics::validate,
        );
        assert_eq!(k.ok().unwrap().get().0.mapping, "fe");
        let dir = std::env::temp_dir().join(format!("flexstage-hexapod-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.yaml");
        std::fs::write(
            &bad,
            "hydraulic_valve_driver:\n  ros__parameters:\n    relief_bar: 200\ncontroller:\n  ros__parameters:\n    pose_gain_per_s: fast\n",
        )
        .unwrap();
        let b = with_file(bad.to_str().unwrap());
        let e = load_err(LiveParams::<ValveDriverParams>::load(
            "hydraulic_valve_driver",
            NAMESPACE,
            &b,
            hydraulic_valve_driver::validate,
        ));
        assert!(
            e.contains(bad.to_str().unwrap()) && e.contains("relief_bar"),
            "{e}"
        );
        let e = load_err(LiveParams::<ControllerParams>::load(
            "controller",
            NAMESPACE,
            &b,
            controller::validate,
        ));
        assert!(
            e.contains(bad.to_str().unwrap()) && e.contains("pose_gain_per_s"),
            "{e}"
        );
        // A range rule: an outer loop as fast as the leg loops is refused.
        let mut fast = a.clone();
        fast.params.push(("pose_gain_per_s".into(), "20.0".into()));
        let e = load_err(LiveParams::<ControllerParams>::load(
            "controller",
            NAMESPACE,
            &fast,
            controller::validate,
        ));
        assert!(
            e.contains("pose_gain_per_s") && e.contains("crossover"),
            "{e}"
        );
    }
}
