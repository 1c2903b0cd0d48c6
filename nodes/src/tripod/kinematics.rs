//! `kinematics`: the model inversion of the flatness law, V1 = K_m1·y⃛ + K_m2·ÿ + K_m3·ẏ + K_m4·y
//! (paper 001 Eq. 30; T_f between platform and lines and the line dynamics are inside the K_m),
//! from the flat command on `task_command` to the APA voltages on `actuator_command`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::tripod_3axis::flatness::FlatnessGains;
use flexstage_core::stages::tripod_3axis::reference::RefSample;
use flexstage_msgs::{ActuatorCommand, DiagnosticStatus, TaskCommand};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::shell::{header, reliable_qos, take_last, Rate, Shell};
use crate::NodeError;

/// Parameters of the tripod kinematics node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TripodKinematicsParams {
    /// Loop rate [Hz].
    pub rate_hz: f64,
}

impl Default for TripodKinematicsParams {
    fn default() -> Self {
        TripodKinematicsParams {
            rate_hz: flexstage_core::stages::tripod_3axis::params::NODE_RATE_HZ,
        }
    }
}

/// Axis names of the flat command on `task_command`: y, ẏ, ÿ, y⃛ of z, θx, θy.
pub const FLAT_AXES: [&str; 12] = [
    "z",
    "theta_x",
    "theta_y",
    "z_dot",
    "theta_x_dot",
    "theta_y_dot",
    "z_ddot",
    "theta_x_ddot",
    "theta_y_ddot",
    "z_dddot",
    "theta_x_dddot",
    "theta_y_dddot",
];

/// The flat command as the 12 values of `task_command`.
pub fn to_values(w: &RefSample) -> Vec<f64> {
    [w.y, w.yd, w.ydd, w.yddd]
        .iter()
        .flat_map(|v| v.iter().copied())
        .collect()
}

fn from_values(v: &[f64]) -> RefSample {
    let g = |k: usize| Vector3::new(v[3 * k], v[3 * k + 1], v[3 * k + 2]);
    RefSample {
        y: g(0),
        yd: g(1),
        ydd: g(2),
        yddd: g(3),
    }
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<TripodKinematicsParams>(
        "kinematics",
        super::NAMESPACE,
        argv,
        |p| {
            if p.rate_hz > 0.0 && p.rate_hz <= 20_000.0 {
                Ok(())
            } else {
                Err(format!("rate_hz = {} must be in (0, 20000]", p.rate_hz))
            }
        },
        stop,
    )?;
    let gains = FlatnessGains::new(&super::setup()?.model)?;
    let sub = sh.subscription::<TaskCommand>("task_command", &reliable_qos())?;
    let out = sh.publisher::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let names: Vec<String> = super::APA_JOINTS.iter().map(|n| n.to_string()).collect();
    let mut rate = Rate::new(params.get().0.rate_hz);
    while !sh.stopping() {
        if let Some(m) = take_last(&sub) {
            let t = m.header.stamp.as_secs();
            if m.value.len() == 12 && m.value.iter().all(|v| v.is_finite()) {
                let v = gains.voltage(&from_values(&m.value));
                sh.sent(out.publish(ActuatorCommand {
                    header: header(t, ""),
                    name: names.clone(),
                    setpoint: v.iter().copied().collect(),
                }));
            } else {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    &format!(
                        "task command with {} values rejected (need the 12 finite values {:?})",
                        m.value.len(),
                        FLAT_AXES
                    ),
                    &[],
                );
            }
        }
        sh.tick(&mut rate);
    }
    Ok(())
}
