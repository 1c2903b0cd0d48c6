//! The planar controller's limits as the node shell uses them: the pure checks are
//! `flexstage_core::limits::planar` (workspace, soft limits, PPCA reach, gain and filter
//! margins, command clamp); here the message's finiteness, the stage built from the embedded
//! files, and the live rule boxed for the parameter service.

pub use flexstage_core::limits::planar::{PlanarLimits, AXES};
use flexstage_core::limits::setpoint::Refusal;
use flexstage_core::stages::planar_3dof::setup::ControllerParams;
use flexstage_msgs::PoseStamped;

use crate::NodeError;

/// Limits of the embedded stage with the start-up parameters `file` (its hardware values).
pub fn new(file: &ControllerParams) -> Result<PlanarLimits, NodeError> {
    let s = super::setup()?;
    let cal = super::calibration(&s)?;
    PlanarLimits::new(&s, &cal, file).map_err(|e| NodeError::Params(format!("controller: {e}")))
}

/// The set-point of `raw` (finite, then the core's checks), or why it is refused.
pub fn setpoint(
    l: &PlanarLimits,
    p: &ControllerParams,
    raw: &PoseStamped,
) -> Result<[f64; 3], Refusal> {
    crate::setpoint_guard::finite(raw)?;
    l.check_setpoint(p, super::from_pose(raw))
}
