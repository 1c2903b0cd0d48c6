//! The launcher's supervision of a running node set, as ROS 2 launch does it: a node that exits
//! is reported (`[launch] node controller exited: …` on stderr) and the others keep running,
//! unless the node is to be respawned (`respawn`, after `respawn_delay_s`) or its exit shuts
//! the whole set down (`shutdown_on_exit`, as `on_exit=Shutdown()`). The set ends on `stop`,
//! on such a shutdown, or when every node has ended.

use std::process::{Child, Command};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::{ExitPolicy, NodeSpec, Programs};
use crate::NodeError;

/// Longest wait for one lifecycle transition of a bring-up (nodes may still be starting).
const BRING_UP_STEP: Duration = Duration::from_secs(30);

enum Running {
    Process(Child),
    Thread(JoinHandle<Result<(), String>>),
}

struct Slot {
    spec: NodeSpec,
    running: Option<Running>,
    respawn_at: Option<Instant>,
}

fn start(
    spec: &NodeSpec,
    programs: Option<&Programs>,
    stop: &Arc<AtomicBool>,
) -> Result<Running, NodeError> {
    let role = spec.role;
    match programs {
        None => {
            let (run, argv, s) = (spec.run, spec.argv.clone(), stop.clone());
            std::thread::Builder::new()
                .name(role.into())
                .spawn(move || run(&argv, s).map_err(|e| format!("{role}: {e}")))
                .map(Running::Thread)
                .map_err(|e| NodeError::Core(format!("{role}: cannot start thread: {e}")))
        }
        Some(p) => {
            let mut cmd = match p {
                Programs::MultiCall(exe) => {
                    let mut c = Command::new(exe);
                    c.args(["node", role]);
                    c
                }
                Programs::RoleBinaries(dir) => Command::new(dir.join(role)),
            };
            cmd.args(&spec.argv)
                .spawn()
                .map(Running::Process)
                .map_err(|e| NodeError::Core(format!("cannot start node {role}: {e}")))
        }
    }
}

/// The exit of a node that has ended, if it has: Ok for a clean end, Err describing it.
fn ended(r: &mut Running) -> Option<Result<(), String>> {
    match r {
        Running::Process(c) => match c.try_wait() {
            Ok(Some(st)) if st.success() => Some(Ok(())),
            Ok(Some(st)) => Some(Err(st.to_string())),
            _ => None,
        },
        Running::Thread(h) if h.is_finished() => Some(Ok(())),
        Running::Thread(_) => None,
    }
}

/// Bring managed nodes up in a thread of their own (the set keeps being supervised meanwhile).
fn bring_up(
    managed: Vec<(String, bool)>,
    stop: &Arc<AtomicBool>,
) -> JoinHandle<Result<(), NodeError>> {
    let s = stop.clone();
    std::thread::spawn(move || crate::lifecycle::client::bring_up(&managed, s, BRING_UP_STEP))
}

/// Run `specs` (threads if `programs` is None) under `policy` until the set ends.
pub(super) fn run(
    stage: &str,
    specs: Vec<NodeSpec>,
    programs: Option<&Programs>,
    policy: &ExitPolicy,
    stop: Arc<AtomicBool>,
) -> Result<(), NodeError> {
    let mut slots = Vec::new();
    for spec in specs {
        let running = Some(start(&spec, programs, &stop)?);
        slots.push(Slot {
            spec,
            running,
            respawn_at: None,
        });
    }
    let managed = |s: &[Slot]| -> Vec<(String, bool)> {
        s.iter()
            .filter_map(|s| s.spec.managed.map(|d| (s.spec.fqn.clone(), d)))
            .collect()
    };
    let mut bring_ups = vec![bring_up(managed(&slots), &stop)];
    let mut result: Result<(), NodeError> = Ok(());
    let mut failed: Vec<String> = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        for h in std::mem::take(&mut bring_ups) {
            if !h.is_finished() {
                bring_ups.push(h);
            } else if let Ok(Err(e)) = h.join() {
                if !stop.load(Ordering::Relaxed) {
                    result = Err(NodeError::Core(format!("bringing {stage} up: {e}")));
                    stop.store(true, Ordering::Relaxed);
                }
            }
        }
        for slot in slots.iter_mut() {
            let role = slot.spec.role;
            let Some(r) = slot.running.as_mut() else {
                continue;
            };
            let Some(mut how) = ended(r) else { continue };
            if let Some(Running::Thread(h)) = slot.running.take() {
                how = h
                    .join()
                    .unwrap_or_else(|_| Err(format!("{role}: panicked")));
            }
            slot.running = None;
            if stop.load(Ordering::Relaxed) {
                continue;
            }
            let what = match &how {
                Ok(()) => format!("node {role} exited"),
                Err(e) => format!("node {role} exited: {e}"),
            };
            if ExitPolicy::matches(&policy.shutdown_on_exit, role) {
                eprintln!("[launch] {what}; shutting the set down (--shutdown-on-exit)");
                result = Err(NodeError::Core(what));
                stop.store(true, Ordering::Relaxed);
            } else if ExitPolicy::matches(&policy.respawn, role) {
                eprintln!(
                    "[launch] {what}; respawning in {} s",
                    policy.respawn_delay_s
                );
                slot.respawn_at =
                    Some(Instant::now() + Duration::from_secs_f64(policy.respawn_delay_s.max(0.0)));
            } else {
                eprintln!("[launch] {what}; the other nodes keep running");
                if how.is_err() {
                    failed.push(what);
                }
            }
        }
        for slot in slots.iter_mut() {
            if slot.respawn_at.is_some_and(|t| Instant::now() >= t) && !stop.load(Ordering::Relaxed)
            {
                slot.respawn_at = None;
                slot.running = Some(start(&slot.spec, programs, &stop)?);
                if let Some(d) = slot.spec.managed {
                    bring_ups.push(bring_up(vec![(slot.spec.fqn.clone(), d)], &stop));
                }
            }
        }
        if slots
            .iter()
            .all(|s| s.running.is_none() && s.respawn_at.is_none())
        {
            break;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    stop.store(true, Ordering::Relaxed);
    shut_down(&mut slots);
    for h in bring_ups {
        let _ = h.join();
    }
    if result.is_ok() && !failed.is_empty() {
        result = Err(NodeError::Core(failed.join("; ")));
    }
    result
}

/// Stop every running node: SIGINT to the processes (each shuts down cleanly), SIGKILL after
/// a grace period of 2 s; the threads see the stop flag.
fn shut_down(slots: &mut [Slot]) {
    for s in slots.iter() {
        if let Some(Running::Process(c)) = &s.running {
            let _ = Command::new("kill")
                .arg("-INT")
                .arg(c.id().to_string())
                .status();
        }
    }
    for s in slots.iter_mut() {
        match s.running.take() {
            Some(Running::Process(mut c)) => {
                for _ in 0..100 {
                    if matches!(c.try_wait(), Ok(Some(_))) {
                        break;
                    }
                    std::thread::sleep(Duration::from_millis(20));
                }
                let _ = c.kill();
                let _ = c.wait();
            }
            Some(Running::Thread(h)) => {
                let _ = h.join();
            }
            None => {}
        }
    }
}
