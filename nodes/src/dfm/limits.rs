//! The DFM controller's limits as the node shell uses them: the pure checks are
//! `flexstage_core::limits::dfm` (±max_offset_m, soft limits, stroke margin, gain margin,
//! live rule); here the message's finiteness and the live rule boxed for the parameter
//! service.

use flexstage_core::control::pid::PidGains;
pub use flexstage_core::limits::dfm::DfmLimits;
use flexstage_core::limits::setpoint::Refusal;
use flexstage_core::stages::dfm_1dof::params::ControllerParams;
use flexstage_core::stages::dfm_1dof::DfmSetup;
use flexstage_msgs::PoseStamped;

use crate::pose_axes::{from_pose, Axis};
use crate::NodeError;

/// Limits of `s` with the start-up parameters `file` and the start-up gains.
pub fn new(
    s: &DfmSetup,
    file: &ControllerParams,
    start_gains: PidGains,
) -> Result<DfmLimits, NodeError> {
    DfmLimits::new(s, file, start_gains).map_err(|e| NodeError::Params(format!("controller: {e}")))
}

/// The set-point x [m] of `raw` (finite, then the core's checks), or why it is refused.
pub fn setpoint(l: &DfmLimits, p: &ControllerParams, raw: &PoseStamped) -> Result<f64, Refusal> {
    crate::setpoint_guard::finite(raw)?;
    l.check_setpoint(p, from_pose(&[Axis::X], &raw.pose)[0])
}
