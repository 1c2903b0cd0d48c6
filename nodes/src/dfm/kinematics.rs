//! `kinematics`: the 1-DOF map from the task force on x [N] to the VCM coil-current set-point
//! I = F/K_f [A] (`task_command` → `actuator_command`).

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_msgs::{ActuatorCommand, DiagnosticStatus, TaskCommand};
use serde::{Deserialize, Serialize};

use crate::lockstep::next_input;
use crate::shell::{header, reliable_qos, Rate, Shell};
use crate::NodeError;

/// Parameters of the DFM kinematics node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DfmKinematicsParams {
    /// Loop rate [Hz].
    pub rate_hz: f64,
}

impl Default for DfmKinematicsParams {
    fn default() -> Self {
        DfmKinematicsParams {
            rate_hz: super::DEFAULT_RATE_HZ,
        }
    }
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<DfmKinematicsParams>(
        "kinematics",
        super::NAMESPACE,
        argv,
        |p| super::check_rate(p.rate_hz),
        stop,
    )?;
    let kf = super::setup()?.chain().force_constant;
    let sub = sh.subscription::<TaskCommand>("task_command", &reliable_qos())?;
    let pub_ = sh.publisher::<ActuatorCommand>("actuator_command", &reliable_qos())?;
    let mut rate = Rate::new(params.get().0.rate_hz);
    while !sh.stopping() {
        if let (Some(m), _) = next_input(&sh, &sub, &mut rate) {
            match m.value.first() {
                Some(f) if f.is_finite() => {
                    sh.sent(pub_.publish(ActuatorCommand {
                        header: header(m.header.stamp.as_secs(), ""),
                        name: vec!["vcm".into()],
                        setpoint: vec![f / kf],
                    }));
                }
                _ => sh.diagnose(
                    m.header.stamp.as_secs(),
                    DiagnosticStatus::WARN,
                    "task command rejected: needs one finite force",
                    &[],
                ),
            }
        }
    }
    Ok(())
}
