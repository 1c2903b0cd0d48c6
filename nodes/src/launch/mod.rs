//! Start a stage's node set: as separate processes (`flexstage node <role>`, the multi-call
//! binary started from its own path) or as threads of one process (`embedded`). Each node gets
//! its own name and only the arguments meant for it ([`args`]). As in ROS 2 launch, a node
//! that exits is reported and the others keep running (the drivers then hold and ramp to
//! zero), unless it is to be respawned or its exit shuts the set down ([`ExitPolicy`]); SIGINT
//! stops all. The drivers and controllers start as managed (lifecycle) nodes and are brought
//! up in order: all configured, then the drivers activated, then the controllers; a respawned
//! managed node is brought up again.

mod args;
mod policy;
mod supervise;

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

pub use args::{node_specs, NodeSpec};
pub use policy::ExitPolicy;

use crate::{dfm, hexapod, planar, tripod, NodeError, NodeMain};

/// The nodes of a stage: (name, entry point).
pub fn stage_nodes(stage: &str) -> Result<Vec<(&'static str, NodeMain)>, NodeError> {
    match stage {
        "planar_3dof" => Ok(vec![
            ("stage_sim", planar::stage_sim::run as NodeMain),
            ("ppca_driver", planar::ppca_driver::run),
            ("sensor_fusion", planar::sensor_fusion::run),
            ("kinematics", planar::kinematics::run),
            ("controller", planar::controller::run),
            ("trajectory", planar::trajectory::run),
        ]),
        "dfm_1dof" => Ok(vec![
            ("stage_sim", dfm::stage_sim::run as NodeMain),
            ("vcm_driver", dfm::vcm_driver::run),
            ("sensor_fusion", dfm::sensor_fusion::run),
            ("kinematics", dfm::kinematics::run),
            ("controller", dfm::controller::run),
            ("trajectory", dfm::trajectory::run),
        ]),
        "tripod_3axis" => Ok(vec![
            ("stage_sim", tripod::stage_sim::run as NodeMain),
            ("apa_driver", tripod::apa_driver::run),
            ("sensor_fusion", tripod::sensor_fusion::run),
            ("kinematics", tripod::kinematics::run),
            ("controller", tripod::controller::run),
            ("trajectory", tripod::trajectory::run),
        ]),
        "hexapod_6dof" => Ok(vec![
            ("stage_sim", hexapod::stage_sim::run as NodeMain),
            ("hydraulic_valve_driver", hexapod::hydraulic_valve_driver::run),
            ("cnc_coarse_axis", hexapod::cnc_coarse_axis::run),
            ("sensor_fusion", hexapod::sensor_fusion::run),
            ("kinematics", hexapod::kinematics::run),
            ("controller", hexapod::controller::run),
            ("trajectory", hexapod::trajectory::run),
        ]),
        other => Err(NodeError::Core(format!(
            "no node set for stage {other:?} (available: planar_3dof, dfm_1dof, tripod_3axis, hexapod_6dof)"
        ))),
    }
}

/// How the launcher starts a node process.
#[derive(Debug, Clone)]
pub enum Programs {
    /// `EXE node <role> …`: the multi-call `flexstage` binary (normally the launcher's own
    /// path, `std::env::current_exe`).
    MultiCall(PathBuf),
    /// `DIR/<role> …`: one binary per role (the nodes crate's role binaries).
    RoleBinaries(PathBuf),
}

/// Threads of this process, until `stop` (or until every node has ended).
pub fn embedded(
    stage: &str,
    extra_args: &[String],
    policy: &ExitPolicy,
    stop: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    let specs = node_specs(stage, extra_args, policy)?;
    supervise::run(stage, specs, None, policy, stop)
}

/// [`embedded`] with arguments per role appended to each node's own (`args_of(role)`, e.g.
/// `publish_clock` for stage_sim and `use_sim_time` for the others), the default exit policy.
pub fn embedded_with(
    stage: &str,
    args_of: impl Fn(&str) -> Vec<String>,
    stop: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    let policy = ExitPolicy::default();
    let mut specs = node_specs(stage, &[], &policy)?;
    for s in &mut specs {
        s.argv.extend(args_of(s.role));
    }
    supervise::run(stage, specs, None, &policy, stop)
}

/// Separate processes, each started by `programs`, until `stop` (or every node has ended).
pub fn processes(
    stage: &str,
    programs: &Programs,
    extra_args: &[String],
    policy: &ExitPolicy,
    stop: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    let specs = node_specs(stage, extra_args, policy)?;
    supervise::run(stage, specs, Some(programs), policy, stop)
}
