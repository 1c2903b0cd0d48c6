//! `sensor_fusion`: three-probe pose recovery (paper 000 Eqs. 2–3, exact inverse of the probe
//! geometry) from `sensors` to `pose`, relative to the stage's home.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::planar_3dof::fusion::ProbeLayout;
use flexstage_msgs::{PoseStamped, SensorReadings};
use serde::{Deserialize, Serialize};

use crate::flag_span::FlagSpan;
use crate::lockstep::next_inputs;
use crate::shell::{sensor_qos, Rate, Shell};
use crate::NodeError;

/// Parameters of the fusion node.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct FusionParams {
    /// Loop rate [Hz].
    pub rate_hz: f64,
    /// Use the paper's small-angle formulas instead of the exact inverse.
    pub small_angle: bool,
}

impl Default for FusionParams {
    fn default() -> Self {
        FusionParams {
            rate_hz: 1240.0,
            small_angle: false,
        }
    }
}

fn validate(p: &FusionParams) -> Result<(), String> {
    if p.rate_hz > 0.0 && p.rate_hz <= 20_000.0 {
        Ok(())
    } else {
        Err(format!("rate_hz = {} must be in (0, 20000]", p.rate_hz))
    }
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) =
        Shell::start::<FusionParams>("sensor_fusion", super::NAMESPACE, argv, validate, stop)?;
    let s = super::setup()?;
    let home = super::calibration(&s)?.p0;
    let layout = ProbeLayout::from_model(&s.model)?;
    let sub = sh.subscription::<SensorReadings>("sensors", &sensor_qos())?;
    let pose_pub = sh.publisher::<PoseStamped>("pose", &sensor_qos())?;
    let mut rate = Rate::new(params.get().0.rate_hz);
    let mut span = FlagSpan::default();
    while !sh.stopping() {
        for m in next_inputs(&sh, &sub, &mut rate) {
            let ok = m.value.len() == 3 && m.value.iter().all(|v| v.is_finite());
            span.update(
                &sh,
                m.header.stamp.as_secs(),
                !ok,
                || format!("probe readings flagged or malformed ({:?}; need 3 finite values); pose not updated, the controller holds", m.value),
                "probe readings valid again",
            );
            if ok {
                let r = [m.value[0], m.value[1], m.value[2]];
                let p = if params.get().0.small_angle {
                    layout.fuse(r)
                } else {
                    layout.fuse_exact(r)
                };
                let rel = [p[0] - home[0], p[1] - home[1], p[2] - home[2]];
                let mut out = super::to_pose(m.header.stamp.as_secs(), rel);
                out.header.stamp = m.header.stamp;
                sh.sent(pose_pub.publish(out));
            }
        }
    }
    Ok(())
}
