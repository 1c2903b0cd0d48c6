//! The APA tripod (paper 001) as ROS 2 nodes in namespace `/tripod_3axis`.
//!
//! | topic | type | from → to | rate | QoS |
//! |---|---|---|---|---|
//! | `setpoint` | geometry_msgs/PoseStamped (z [m], roll = θx, pitch = θy [rad]) | user, `trajectory` → `controller` | on demand | reliable |
//! | `pose` | geometry_msgs/PoseStamped (z, θx, θy from the fusion) | `sensor_fusion` → user | 1 kHz | best effort |
//! | `state_estimate` | flexstage_msgs/SensorReadings (z, θx, θy, their rates and accelerations) | `sensor_fusion` → `controller` | 1 kHz | best effort |
//! | `task_command` | flexstage_msgs/TaskCommand (flat-output command w: y, ẏ, ÿ, y⃛ of z, θx, θy) | `controller` → `kinematics` | 1 kHz | reliable |
//! | `actuator_command` | flexstage_msgs/ActuatorCommand (APA voltages a, b, c [V]) | `kinematics` → `apa_driver` | 1 kHz | reliable |
//! | `actuator_state` | flexstage_msgs/ActuatorState (applied voltages [V], status) | `apa_driver` → `stage_sim`, `controller` | 1 kHz | best effort |
//! | `sensors` | flexstage_msgs/SensorReadings (strain gauges sg_a..c [m], accelerometers accel_a..c [m/s²]) | `stage_sim` → `sensor_fusion` | 1 kHz | best effort |
//! | `joint_states` | sensor_msgs/JointState (all 15 movable URDF joints: platform_z, platform_theta_x, platform_theta_y [m, rad]; per line flexure_1, apa [m], flexure_3, flexure_4 [rad]) | `stage_sim` → user | 100 Hz | best effort |
//! | `/diagnostics` | diagnostic_msgs/DiagnosticArray | all | 2 Hz and on events | reliable |
//!
//! The flatness law (paper 001 Eqs. 32–33) is split where the maths splits: `controller` forms
//! the task-space flat command w = y_ref + K_fl·(error integral and derivatives)
//! ([`flexstage_core::stages::tripod_3axis::flatness::FlatnessController::flat_command`]),
//! `kinematics` inverts the model, V1 = K_m1·y⃛ + K_m2·ÿ + K_m3·ẏ + K_m4·y (Eq. 30, T_f and the
//! line dynamics inside the K_m). Step set-points go through the C³ smoother first. Pose is
//! relative to the platform at rest (0 V). The node set runs at 1 kHz (the paper's DS1103 ran
//! 10 kHz in-process); the capacitance-based hysteresis compensator (Eqs. 36–40) is not in the
//! node set: its one-sample voltage memory assumes a loop without transport delay, and the
//! integral of the flatness law removes the static hysteresis error.

pub mod apa_driver;
pub mod controller;
pub mod kinematics;
pub mod limits;
pub mod sensor_fusion;
pub mod stage_sim;

use flexstage_core::rules::{BadParam, Section};
use flexstage_core::stages::tripod_3axis::TripodSetup;

use crate::pose_axes::Axis;
use crate::NodeError;

/// Namespace of the stage.
pub const NAMESPACE: &str = "/tripod_3axis";
/// Frame of `setpoint` and `pose`: the platform at rest.
pub const FRAME: &str = "tripod_3axis_rest";
/// Task axes (z, θx, θy).
pub const AXES: [Axis; 3] = [Axis::Z, Axis::Roll, Axis::Pitch];
/// URDF joints of the platform's three DOF.
pub use flexstage_core::stages::tripod_3axis::joints::PLATFORM_JOINTS;
/// URDF joints (and actuator names) of the three APAs, lines a, b, c.
pub const APA_JOINTS: [&str; 3] = ["apa_a", "apa_b", "apa_c"];
const URDF: &str = flexstage_core::stages::tripod_3axis::stage::URDF.text;
const PARAMS: &str = flexstage_core::stages::tripod_3axis::stage::PARAMS.text;

/// The embedded stage (URDF and params/tripod_3axis.yaml as compiled in).
pub fn setup() -> Result<TripodSetup, NodeError> {
    TripodSetup::load(
        URDF,
        "urdf/tripod_3axis.urdf",
        PARAMS,
        "params/tripod_3axis.yaml",
    )
    .map_err(NodeError::from)
}

/// A node section's rule check as a parameter-service reason.
fn checked(node: &str, check: impl FnOnce(&Section) -> Result<(), BadParam>) -> Result<(), String> {
    check(&Section::new("ROS parameters", node)).map_err(|e| e.to_string())
}

/// The trajectory node in this stage's namespace (axes default [z, roll, pitch]).
pub mod trajectory {
    use std::sync::atomic::AtomicBool;
    use std::sync::Arc;

    /// Run until `stop`.
    pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), crate::NodeError> {
        crate::trajectory::run_with_defaults(
            super::NAMESPACE,
            argv,
            stop,
            "[z, roll, pitch]",
            Some(1000.0),
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::LiveParams;
    use flexstage_core::stages::tripod_3axis::params::{
        ApaDriverParams, ControllerParams, FusionParams, StageSimParams,
    };

    use crate::params::test_util::{load_err, with_file};

    #[test]
    fn every_node_reads_its_section_of_the_params_file_and_bad_keys_are_named() {
        let f = concat!(env!("CARGO_MANIFEST_DIR"), "/../params/tripod_3axis.yaml");
        let a = with_file(f);
        let sim =
            LiveParams::<StageSimParams>::load("stage_sim", NAMESPACE, &a, stage_sim::validate);
        assert_eq!(sim.ok().unwrap().get().0.physics_substeps, 2);
        let drv =
            LiveParams::<ApaDriverParams>::load("apa_driver", NAMESPACE, &a, apa_driver::validate)
                .ok()
                .unwrap()
                .get()
                .0;
        assert_eq!((drv.watchdog_periods, drv.apa.voltage_max_v), (20, 150.0));
        let c =
            LiveParams::<ControllerParams>::load("controller", NAMESPACE, &a, controller::validate)
                .ok()
                .unwrap()
                .get()
                .0;
        assert_eq!((c.k_fl_per_s, c.rate_hz), ([200.0; 3], 1000.0));
        let fu = LiveParams::<FusionParams>::load(
            "sensor_fusion",
            NAMESPACE,
            &a,
            sensor_fusion::validate,
        );
        assert_eq!(fu.ok().unwrap().get().0.observer_bandwidth_hz, 100.0);
        let dir = std::env::temp_dir().join(format!("flexstage-tripod-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let bad = dir.join("bad.yaml");
        std::fs::write(
            &bad,
            "apa_driver:\n  ros__parameters:\n    watchdog_period: 5\ncontroller:\n  ros__parameters:\n    stale_periods: soon\n",
        )
        .unwrap();
        let b = with_file(bad.to_str().unwrap());
        let e = load_err(LiveParams::<ApaDriverParams>::load(
            "apa_driver",
            NAMESPACE,
            &b,
            apa_driver::validate,
        ));
        assert!(
            e.contains(bad.to_str().unwrap()) && e.contains("watchdog_period"),
            "{e}"
        );
        let e = load_err(LiveParams::<ControllerParams>::load(
            "controller",
            NAMESPACE,
            &b,
            controller::validate,
        ));
        assert!(
            e.contains(bad.to_str().unwrap()) && e.contains("stale_periods"),
            "{e}"
        );
        // A range rule: a 100 Hz controller would miss the electrical pole.
        let mut low = a.clone();
        low.params.push(("rate_hz".into(), "100.0".into()));
        let e = load_err(LiveParams::<ControllerParams>::load(
            "controller",
            NAMESPACE,
            &low,
            controller::validate,
        ));
        assert!(e.contains("rate_hz") && e.contains("1000"), "{e}");
    }
}
