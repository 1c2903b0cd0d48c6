//! The tripod controller's limits as the node shell uses them: the pure checks are
//! `flexstage_core::limits::tripod` (workspace box, APA reach at rest, K_fl margin, live
//! rule); here the message's finiteness and the live rule boxed for the parameter service.

use flexstage_core::limits::setpoint::Refusal;
pub use flexstage_core::limits::tripod::{TripodLimits, AXIS_NAMES};
use flexstage_core::stages::tripod_3axis::params::ControllerParams;
use flexstage_core::stages::tripod_3axis::TripodSetup;
use flexstage_msgs::PoseStamped;

use crate::pose_axes::from_pose;
use crate::NodeError;

/// Limits of `s` with the start-up parameters `file` (its hardware values).
pub fn new(s: &TripodSetup, file: &ControllerParams) -> Result<TripodLimits, NodeError> {
    TripodLimits::new(s, file).map_err(|e| NodeError::Params(format!("controller: {e}")))
}

/// The set-point (z, θx, θy) of `raw` (finite, then the core's checks), or why it is refused.
pub fn setpoint(
    l: &TripodLimits,
    p: &ControllerParams,
    raw: &PoseStamped,
) -> Result<[f64; 3], Refusal> {
    crate::setpoint_guard::finite(raw)?;
    let v = from_pose(&super::AXES, &raw.pose);
    l.check_setpoint(p, [v[0], v[1], v[2]])
}
