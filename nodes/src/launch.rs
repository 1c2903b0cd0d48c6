//! Start a stage's node set: as separate processes (the node binaries next to the current
//! executable) or as threads of one process (`embedded`, no ROS installation needed). SIGINT
//! stops all; a node that dies is reported and the launcher exits non-zero. The drivers and
//! controllers start as managed (lifecycle) nodes and are brought up in order: all configured,
//! then the drivers activated, then the controllers.

use std::process::{Child, Command};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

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

/// Longest wait for one lifecycle transition of the bring-up (nodes may still be starting).
const BRING_UP_STEP: Duration = Duration::from_secs(30);

/// Whether `role` is a managed node, and if so whether it is a driver (activated first).
fn managed_role(role: &str) -> Option<bool> {
    if role.ends_with("_driver") {
        Some(true)
    } else if role == "controller" {
        Some(false)
    } else {
        None
    }
}

/// The managed nodes of `stage`: (fully qualified name, is a driver).
fn managed_nodes(stage: &str) -> Result<Vec<(String, bool)>, NodeError> {
    Ok(stage_nodes(stage)?
        .into_iter()
        .filter_map(|(role, _)| managed_role(role).map(|d| (format!("/{stage}/{role}"), d)))
        .collect())
}

/// Configure the managed nodes of `stage`, activate its drivers, then its controllers. An
/// error stops the set; a stop (SIGINT) during the bring-up is not an error.
fn bring_up(stage: &str, stop: &Arc<AtomicBool>) -> Result<(), NodeError> {
    match crate::lifecycle::client::bring_up(&managed_nodes(stage)?, stop.clone(), BRING_UP_STEP) {
        Ok(()) => Ok(()),
        Err(_) if stop.load(Ordering::Relaxed) => Ok(()),
        Err(e) => {
            stop.store(true, Ordering::Relaxed);
            Err(NodeError::Core(format!("bringing {stage} up: {e}")))
        }
    }
}

/// `--managed` for the managed roles (the node's own argument, before `--ros-args`).
fn managed_flag(role: &str) -> Vec<String> {
    match managed_role(role) {
        Some(_) => vec!["--managed".into()],
        None => Vec::new(),
    }
}

/// `--params-file params/<stage>.yaml` if that file exists (run from the repository): every
/// node reads its section of the stage's file; otherwise the compiled-in copy gives the values.
fn stage_params_file(stage: &str) -> Vec<String> {
    let file = format!("params/{stage}.yaml");
    if std::path::Path::new(&file).exists() {
        [
            "--ros-args".into(),
            "--params-file".into(),
            file,
            "--".into(),
        ]
        .to_vec()
    } else {
        Vec::new()
    }
}

/// Threads of this process, until `stop`; returns the first node error.
pub fn embedded(
    stage: &str,
    extra_args: &[String],
    stop: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    embedded_with(stage, |_| extra_args.to_vec(), stop)
}

/// [`embedded`] with arguments per role (`args_of(role)`, e.g. `publish_clock` for stage_sim
/// and `use_sim_time` for the others).
pub fn embedded_with(
    stage: &str,
    args_of: impl Fn(&str) -> Vec<String>,
    stop: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    let mut handles = Vec::new();
    for (name, run) in stage_nodes(stage)? {
        let s = stop.clone();
        let args = [managed_flag(name), stage_params_file(stage), args_of(name)].concat();
        let h = std::thread::Builder::new()
            .name(name.into())
            .spawn(move || run(&args, s).map_err(|e| format!("{name}: {e}")))
            .map_err(|e| NodeError::Core(format!("{name}: cannot start thread: {e}")))?;
        handles.push((name, h));
    }
    let mut result = bring_up(stage, &stop);
    // A node that returns (error or not) before stop is a failure of the set.
    loop {
        if let Some(i) = handles.iter().position(|(_, h)| h.is_finished()) {
            let (name, h) = handles.remove(i);
            let r = h
                .join()
                .unwrap_or_else(|_| Err(format!("{name}: panicked")));
            if !stop.load(Ordering::Relaxed) && result.is_ok() {
                result = Err(NodeError::Core(
                    r.err()
                        .unwrap_or_else(|| format!("{name}: stopped unexpectedly")),
                ));
                stop.store(true, Ordering::Relaxed);
            }
        }
        if handles.is_empty() {
            return result;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Separate processes; `bin_dir` holds the node binaries.
pub fn processes(
    stage: &str,
    bin_dir: &std::path::Path,
    extra_args: &[String],
    stop: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    let mut children: Vec<(&str, Child)> = Vec::new();
    for (name, _) in stage_nodes(stage)? {
        let exe = bin_dir.join(name);
        // Each role binary learns its stage from --stage and its namespace from __ns.
        let mut args: Vec<String> = vec!["--stage".into(), stage.into()];
        args.extend(managed_flag(name));
        args.extend([
            "--ros-args".into(),
            "-r".into(),
            format!("__ns:=/{stage}"),
            "--".into(),
        ]);
        args.extend(stage_params_file(stage));
        args.extend(extra_args.iter().cloned());
        let child = Command::new(&exe)
            .args(&args)
            .spawn()
            .map_err(|e| NodeError::Core(format!("cannot start {}: {e}", exe.display())))?;
        children.push((name, child));
    }
    let mut result = bring_up(stage, &stop);
    while !stop.load(Ordering::Relaxed) {
        for (name, c) in children.iter_mut() {
            if let Ok(Some(st)) = c.try_wait() {
                result = Err(NodeError::Core(format!("node {name} exited ({st})")));
                stop.store(true, Ordering::Relaxed);
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    for (_, c) in children.iter_mut() {
        // SIGINT so that each node shuts down cleanly; kill after a grace period.
        let _ = Command::new("kill")
            .arg("-INT")
            .arg(c.id().to_string())
            .status();
    }
    for (_, c) in children.iter_mut() {
        for _ in 0..100 {
            if matches!(c.try_wait(), Ok(Some(_))) {
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = c.kill();
        let _ = c.wait();
    }
    result
}
