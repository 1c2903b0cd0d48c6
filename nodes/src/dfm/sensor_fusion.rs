//! `sensor_fusion`: the encoder reading as the motion head's pose (x) on `pose`.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_msgs::{DiagnosticStatus, PoseStamped, SensorReadings};
use serde::{Deserialize, Serialize};

use crate::lockstep::next_inputs;
use crate::pose_axes::{to_pose, Axis};
use crate::shell::{header, sensor_qos, Rate, Shell};
use crate::NodeError;

/// Parameters of the DFM fusion node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DfmFusionParams {
    /// Loop rate [Hz].
    pub rate_hz: f64,
}

impl Default for DfmFusionParams {
    fn default() -> Self {
        DfmFusionParams {
            rate_hz: super::DEFAULT_RATE_HZ,
        }
    }
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<DfmFusionParams>(
        "sensor_fusion",
        super::NAMESPACE,
        argv,
        |p| super::check_rate(p.rate_hz),
        stop,
    )?;
    let sub = sh.subscription::<SensorReadings>("sensors", &sensor_qos())?;
    let pose = sh.publisher::<PoseStamped>("pose", &sensor_qos())?;
    let mut rate = Rate::new(params.get().0.rate_hz);
    while !sh.stopping() {
        for m in next_inputs(&sh, &sub, &mut rate) {
            match m.value.first() {
                Some(x) if x.is_finite() => {
                    let mut out = PoseStamped {
                        header: header(0.0, "home"),
                        pose: to_pose(&[Axis::X], &[*x]),
                    };
                    out.header.stamp = m.header.stamp;
                    sh.sent(pose.publish(out));
                }
                _ => sh.diagnose(
                    m.header.stamp.as_secs(),
                    DiagnosticStatus::WARN,
                    "encoder reading malformed; pose not updated",
                    &[],
                ),
            }
        }
    }
    Ok(())
}
