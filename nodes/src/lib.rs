//! flexstage ROS 2 node shells. Each node is a thin loop around a core block: load params,
//! build the block, convert messages, publish on a timer. No maths here.
//!
//! DDS stays on loopback unless `FLEXSTAGE_DDS_ALL_NETWORKS=1` is set (the documented switch
//! for real networks); the domain comes from `ROS_DOMAIN_ID` (ros2-client's `Context::new()`
//! would ignore it). One DDS `Context` per node: with loopback-only participants, two nodes
//! sharing a Context do not hear each other (docs/design.md, "Pitfalls").

pub mod allocator;
pub mod dds;
pub mod dfm;
pub mod flag_span;
pub mod hexapod;
pub mod interface;
pub mod interface_doc;
pub mod lockstep;
pub mod loop_stats;
pub mod messages;
pub mod on_target_status;
pub mod params;
pub mod planar;
pub mod pose_axes;
pub mod rate;
pub mod realtime;
pub mod record_dump;
pub mod recorder;
pub mod refusals;
pub mod ros_args;
pub mod setpoint_guard;
pub mod shell;
pub mod stage_sim_fault;
pub mod trajectory;
pub mod trigger_service;
pub mod tripod;
pub mod watchdog;
pub mod wave_player;

use thiserror::Error;

/// Errors of a node shell; each names the place.
#[derive(Debug, Error)]
pub enum NodeError {
    /// Command line.
    #[error(transparent)]
    Args(#[from] ros_args::ArgsError),
    /// Parameters (file, node, key named in the message).
    #[error("parameters: {0}")]
    Params(String),
    /// The middleware.
    #[error("ROS 2 middleware: {0}")]
    Ros(String),
    /// The planar stage's model refused (the core error names the place).
    #[error(transparent)]
    Planar(#[from] flexstage_core::stages::planar_3dof::PlanarError),
    /// The DFM stage's model refused.
    #[error(transparent)]
    Dfm(#[from] flexstage_core::stages::dfm_1dof::DfmError),
    /// The tripod stage's model refused.
    #[error(transparent)]
    Tripod(#[from] flexstage_core::stages::tripod_3axis::TripodError),
    /// The hexapod stage's model refused.
    #[error(transparent)]
    Hexapod(#[from] flexstage_core::stages::hexapod_6dof::HexapodError),
    /// An actuator model refused its parameters.
    #[error(transparent)]
    Actuator(#[from] flexstage_core::actuator::ActuatorError),
    /// A trajectory could not be built.
    #[error(transparent)]
    Trajectory(#[from] flexstage_core::trajectory::TrajectoryError),
    /// A failure the launcher, the recorder or a node composes from several causes; the
    /// message names the place.
    #[error("{0}")]
    Core(String),
}

pub mod launch;
pub mod lifecycle;

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

/// A node's entry point: ROS arguments (without the program name) and the stop flag.
pub type NodeMain = fn(&[String], Arc<AtomicBool>) -> Result<(), NodeError>;

/// `main` of a node binary: SIGINT/SIGTERM set the stop flag; errors exit non-zero with the
/// message on stderr. `argv` excludes the program name.
pub fn main_with(name: &str, run: NodeMain, argv: &[String]) -> std::process::ExitCode {
    let stop = Arc::new(AtomicBool::new(false));
    let s = stop.clone();
    if let Err(e) = ctrlc::set_handler(move || s.store(true, Ordering::Relaxed)) {
        eprintln!("{name}: cannot install the signal handler: {e}");
    }
    // A node whose launcher died (killed with SIGKILL, crashed) is re-parented to init: stop
    // then, instead of running on as an orphan that nobody will stop.
    let parent = std::os::unix::process::parent_id();
    if parent != 1 {
        let s = stop.clone();
        std::thread::spawn(move || loop {
            std::thread::sleep(std::time::Duration::from_millis(100));
            if std::os::unix::process::parent_id() != parent {
                s.store(true, Ordering::Relaxed);
                return;
            }
        });
    }
    match run(argv, stop) {
        Ok(()) => std::process::ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{name}: error: {e}");
            std::process::ExitCode::FAILURE
        }
    }
}

/// The stage a node process belongs to: `--stage ID` before `--ros-args`, else the namespace
/// of `-r __ns:=/ID`, else planar_3dof.
pub fn stage_of(argv: &[String]) -> String {
    if let Some(i) = argv.iter().position(|a| a == "--stage") {
        if let Some(s) = argv.get(i + 1) {
            return s.clone();
        }
    }
    if let Ok(a) = ros_args::parse(argv) {
        if let Some(ns) = a.namespace {
            return ns.trim_start_matches('/').to_string();
        }
    }
    "planar_3dof".into()
}

/// `main` of a role binary (`stage_sim`, `controller`, …): runs that role of the stage the
/// arguments name (see [`stage_of`]).
pub fn role_main(role: &str) -> std::process::ExitCode {
    allocator::configure();
    let argv: Vec<String> = std::env::args().skip(1).collect();
    node_main(role, &argv)
}

/// Run node `role` of the stage `argv` names (see [`stage_of`]) as this process: the role
/// binaries and `flexstage node <role> …`.
pub fn node_main(role: &str, argv: &[String]) -> std::process::ExitCode {
    let stage = stage_of(argv);
    let run = match launch::stage_nodes(&stage).and_then(|n| {
        n.into_iter()
            .find(|(r, _)| *r == role)
            .map(|(_, f)| f)
            .ok_or_else(|| NodeError::Core(format!("stage {stage} has no {role} node")))
    }) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("{role}: error: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    main_with(role, run, argv)
}
