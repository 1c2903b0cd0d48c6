//! Real-time scheduling of a node's loop, where the system permits it (as ros2_control's
//! controller manager does): the thread that starts a node on the wall clock asks for
//! `SCHED_FIFO` at priority `FLEXSTAGE_RT_PRIORITY` (default 10; 0 keeps the normal scheduler).
//! Threads it starts afterwards (the node's DDS and spinner threads) inherit the policy, so
//! CPU hogs at normal priority on the same cores cannot delay the loop by more than the
//! kernel's scheduling latency. Without the privilege (`EPERM`) the node runs as before and
//! says so once on stderr. Every loop sleeps between periods, and the kernel's real-time
//! throttling (95 % of each second by default) bounds what a runaway loop could take.

use std::sync::atomic::{AtomicBool, Ordering};

/// Default `SCHED_FIFO` priority of the node loops [1..=99].
pub const DEFAULT_PRIORITY: i32 = 10;

/// The priority asked for: `FLEXSTAGE_RT_PRIORITY` (0 = none), else [`DEFAULT_PRIORITY`].
pub fn requested_priority() -> Result<i32, String> {
    match std::env::var("FLEXSTAGE_RT_PRIORITY") {
        Err(_) => Ok(DEFAULT_PRIORITY),
        Ok(s) => s
            .trim()
            .parse::<i32>()
            .ok()
            .filter(|p| (0..=99).contains(p))
            .ok_or_else(|| format!("FLEXSTAGE_RT_PRIORITY={s:?} is not a priority 0..=99")),
    }
}

/// Put the calling thread under `SCHED_FIFO` at `priority` (0: leave it). Returns whether it
/// now runs real-time (a refusal is reported once on stderr).
pub fn raise_current_thread(priority: i32) -> bool {
    static WARNED: AtomicBool = AtomicBool::new(false);
    if priority == 0 {
        return false;
    }
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: pthread_self() is the calling thread; `param` lives across the call.
    let rc = unsafe { libc::pthread_setschedparam(libc::pthread_self(), libc::SCHED_FIFO, &param) };
    if rc != 0 && !WARNED.swap(true, Ordering::Relaxed) {
        eprintln!(
            "flexstage: SCHED_FIFO {priority} not permitted (error {rc}); node loops run at normal priority"
        );
    }
    rc == 0
}
