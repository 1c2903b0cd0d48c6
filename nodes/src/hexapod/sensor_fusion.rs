//! `sensor_fusion`: the six probes → platform pose, Δ = R_m⁻¹·d_m (paper 002 Eqs. 10–12, the
//! nominal probe matrix), relative to home, on `pose` (x, y, z; roll α, pitch β, yaw γ).
//! While a probe reading is flagged (out of its range, ±∞) the pose is published with every
//! field NaN (REP 117's "no valid measurement"), so that the controller knows the pose is not
//! measurable, not merely late, and trips to its safe state.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use flexstage_core::stages::hexapod_6dof::geometry::LEGS;
use flexstage_msgs::{PoseStamped, SensorReadings};
use nalgebra::Vector6;
use serde::{Deserialize, Serialize};

use crate::flag_span::FlagSpan;
use crate::pose_axes::to_pose;
use crate::shell::{header, sensor_qos, take_last, Rate, Shell};
use crate::NodeError;

/// Parameters of the hexapod fusion node.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct HexapodFusionParams {
    /// Use the paper's probe matrix (29), row 4 corrected, instead of the one computed from
    /// the URDF geometry (Eqs. 10–12).
    pub paper_rm: bool,
}

/// Run until `stop`.
pub fn run(argv: &[String], stop: Arc<AtomicBool>) -> Result<(), NodeError> {
    let (mut sh, params) = Shell::start::<HexapodFusionParams>(
        "sensor_fusion",
        super::NAMESPACE,
        argv,
        |_| Ok(()),
        stop,
    )?;
    let s = super::setup()?;
    let rm = if params.get().0.paper_rm {
        flexstage_core::stages::hexapod_6dof::probes::paper_rm()
    } else {
        s.rm()
    };
    let rm_inv = rm
        .try_inverse()
        .ok_or_else(|| NodeError::Core("hexapod_6dof: probe matrix R_m is singular".into()))?;
    let home = super::home_pose(&s)?;
    let sub = sh.subscription::<SensorReadings>("sensors", &sensor_qos())?;
    let pose = sh.publisher::<PoseStamped>("pose", &sensor_qos())?;
    let mut rate = Rate::new(1.0 / s.dt_s());
    let mut span = FlagSpan::default();
    while !sh.stopping() {
        if let Some(m) = take_last(&sub) {
            let probes = m.value.get(LEGS..2 * LEGS).unwrap_or(&[]);
            let ok = probes.len() == LEGS && probes.iter().all(|v| v.is_finite());
            span.update(
                &sh,
                m.header.stamp.as_secs(),
                !ok,
                || format!("probe readings flagged or malformed ({probes:?}; need probe_1..6, finite); pose published as NaN, the controller trips to home"),
                "probe readings valid again",
            );
            let v: Vec<f64> = match ok {
                true => (rm_inv * Vector6::from_fn(|i, _| probes[i]) - home)
                    .iter()
                    .copied()
                    .collect(),
                false => vec![f64::NAN; LEGS],
            };
            let mut out = PoseStamped {
                header: header(0.0, super::FRAME),
                pose: to_pose(&super::AXES, &v),
            };
            out.header.stamp = m.header.stamp;
            sh.sent(pose.publish(out));
        }
        sh.tick(&mut rate);
    }
    Ok(())
}
