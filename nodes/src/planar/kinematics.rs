//! `kinematics`: the DLM compensator (paper 000 Eqs. 4–9, 18–23 with the workspace-test
//! correction) from `task_command` (relative to home) to `actuator_command` (PPCA set-points,
//! always within the stroke).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::planar_3dof::compensator::DlmCompensator;
use flexstage_msgs::{ActuatorCommand, DiagnosticStatus, TaskCommand};
use serde::{Deserialize, Serialize};

use crate::lockstep::next_input;
use crate::shell::{header, reliable_qos, Rate, Shell};
use crate::NodeError;

/// Parameters of the compensator node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct KinematicsParams {
    /// Loop rate [Hz].
    pub rate_hz: f64,
    /// "exact" nonlinear inverse kinematics or "linear" at home.
    pub mapping: String,
}

impl Default for KinematicsParams {
    fn default() -> Self {
        KinematicsParams {
            rate_hz: 1240.0,
            mapping: "exact".into(),
        }
    }
}

fn validate(p: &KinematicsParams) -> Result<(), String> {
    if !(p.rate_hz > 0.0 && p.rate_hz <= 20_000.0) {
        return Err(format!("rate_hz = {} must be in (0, 20000]", p.rate_hz));
    }
    if p.mapping != "exact" && p.mapping != "linear" {
        return Err(format!(
            "mapping = {:?} must be \"exact\" or \"linear\"",
            p.mapping
        ));
    }
    Ok(())
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<KinematicsParams>("kinematics", super::NAMESPACE, argv, validate, stop)?;
    let s = super::setup()?;
    let cal = super::calibration(&s)?;
    let comp = DlmCompensator::new(s.kin.clone(), s.sim.ppca.closed_loop_stroke_m, Some(&cal))?;
    let home = comp.working_pose();
    let sub = sh.subscription::<TaskCommand>("task_command", &reliable_qos())?;
    let pub_ = sh.publisher::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let names: Vec<String> = (1..=3).map(|i| format!("ppca_{i}")).collect();
    let mut rate = Rate::new(params.get().0.rate_hz);
    while !sh.stopping() {
        if let (Some(m), _) = next_input(&sh, &sub, &mut rate) {
            let t = m.header.stamp.as_secs();
            if m.value.len() != 3 {
                sh.diagnose(
                    t,
                    DiagnosticStatus::WARN,
                    &format!(
                        "task command with {} values rejected (need x, y, theta_z)",
                        m.value.len()
                    ),
                    &[],
                );
            } else {
                let target = [
                    home[0] + m.value[0],
                    home[1] + m.value[1],
                    home[2] + m.value[2],
                ];
                let r = if params.get().0.mapping == "linear" {
                    comp.linear(target)
                } else {
                    comp.exact(target)
                };
                match r {
                    Ok(sp) => {
                        if sp.clamped {
                            sh.diagnose(
                                t,
                                DiagnosticStatus::WARN,
                                "PPCA set-point clamped to the stroke",
                                &[],
                            );
                        }
                        sh.sent(pub_.publish(ActuatorCommand {
                            header: header(t, ""),
                            name: names.clone(),
                            setpoint: sp.ppca.to_vec(),
                        }));
                    }
                    Err(e) => sh.diagnose(
                        t,
                        DiagnosticStatus::WARN,
                        &format!("task command rejected: {e}"),
                        &[],
                    ),
                }
            }
        }
    }
    Ok(())
}
