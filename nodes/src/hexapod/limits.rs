//! The hexapod controller's limits as the node shell uses them: the pure checks are
//! `flexstage_core::limits::hexapod` (workspace box, leg reach, pose-gain margin, live rule);
//! here the message's finiteness and the pose mapping.

pub use flexstage_core::limits::hexapod::{HexapodLimits, AXIS_NAMES};
use flexstage_core::limits::setpoint::Refusal;
use flexstage_core::stages::hexapod_6dof::params::ControllerParams;
use flexstage_core::stages::hexapod_6dof::HexapodSetup;
use flexstage_msgs::PoseStamped;

use crate::pose_axes::from_pose;
use crate::NodeError;

/// Limits of `s` with the start-up parameters `file` (its hardware values).
pub fn new(s: &HexapodSetup, file: &ControllerParams) -> Result<HexapodLimits, NodeError> {
    HexapodLimits::new(s, file).map_err(|e| NodeError::Params(format!("controller: {e}")))
}

/// The set-point (x, y, z, roll, pitch, yaw) of `raw` (finite, then the core's checks with
/// `margin` kept free inside the box), or why it is refused.
pub fn setpoint(
    l: &HexapodLimits,
    p: &ControllerParams,
    margin: &[f64; 6],
    raw: &PoseStamped,
) -> Result<[f64; 6], Refusal> {
    crate::setpoint_guard::finite(raw)?;
    let v = from_pose(&super::AXES, &raw.pose);
    l.check_setpoint(p, margin, std::array::from_fn(|i| v[i]))
}
