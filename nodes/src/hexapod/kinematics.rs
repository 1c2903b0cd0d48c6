//! `kinematics`: the pose command (relative to home) on `task_command` → the six leg
//! elongation references d = d_bias + R_d,real·Δ on `actuator_command` (paper 002 Eq. 18 with
//! the FE influence factors, or the nominal Eq. 9 R_d with `mapping: nominal`).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::hexapod_6dof::geometry::LEGS;
use flexstage_msgs::{ActuatorCommand, DiagnosticStatus, TaskCommand};
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use crate::shell::{header, reliable_qos, take_last, Rate, Shell};
use crate::NodeError;

/// Parameters of the hexapod kinematics node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HexapodKinematicsParams {
    /// "fe": R_d,real = K⁻¹·R_d (Eq. 18); "nominal": R_d (Eq. 9).
    pub mapping: String,
}

impl Default for HexapodKinematicsParams {
    fn default() -> Self {
        HexapodKinematicsParams {
            mapping: "fe".into(),
        }
    }
}

pub(crate) fn validate(p: &HexapodKinematicsParams) -> Result<(), String> {
    if p.mapping == "fe" || p.mapping == "nominal" {
        Ok(())
    } else {
        Err(format!(
            "mapping = {:?} must be \"fe\" or \"nominal\"",
            p.mapping
        ))
    }
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<HexapodKinematicsParams>(
        "kinematics",
        super::NAMESPACE,
        argv,
        validate,
        stop,
    )?;
    let s = super::setup()?;
    let m_fe = super::pose_to_legs(&s, false)?;
    let m_nom = super::pose_to_legs(&s, true)?;
    let d_bias = Vector6::repeat(super::bias_elongation(&s));
    let sub = sh.subscription::<TaskCommand>("task_command", &reliable_qos())?;
    let out = sh.publisher::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let names: Vec<String> = (0..LEGS).map(super::leg_joint).collect();
    let mut rate = Rate::new(1.0 / s.dt_s());
    while !sh.stopping() {
        if let Some(m) = take_last(&sub) {
            let t = m.header.stamp.as_secs();
            if m.value.len() == 6 && m.value.iter().all(|v| v.is_finite()) {
                let pose = Vector6::from_fn(|i, _| m.value[i]);
                let map = if params.get().0.mapping == "nominal" {
                    &m_nom
                } else {
                    &m_fe
                };
                let d = d_bias + map * pose;
                sh.sent(out.publish(ActuatorCommand {
                    header: header(t, ""),
                    name: names.clone(),
                    setpoint: d.iter().copied().collect(),
                }));
            } else {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    &format!("task command with {} values rejected (need x, y, z, roll, pitch, yaw, finite)", m.value.len()),
                    &[],
                );
            }
        }
        sh.tick(&mut rate);
    }
    Ok(())
}
