//! Lockstep under simulated time. With `use_sim_time`, the node graph runs event-driven: the
//! stage_sim that owns /clock publishes its sensors for step k and waits for the actuator state
//! answering step k before it takes step k + 1; every node in between wakes on its input and
//! stamps its output with the input's stamp. The loop then has exactly one period of delay
//! whatever the CPU load, and `real_time_factor` is a cap: faster or slower than real time,
//! the simulated result does not depend on wall-clock timing.
//!
//! Waits are event-driven (ros2-client's async take, no polling) and bounded by [`WAIT_S`] of
//! wall time, so a missing peer (a killed controller, a node still starting) degrades to the
//! wall-clock behaviour (newest message, watchdogs count the misses) instead of hanging.

use std::time::{Duration, Instant};

use ros2_client::Subscription;
use serde::de::DeserializeOwned;

use crate::shell::{take_last, Rate, Shell};

/// Longest wall-clock wait for a lockstep input before the node goes on without it [s].
pub const WAIT_S: f64 = 0.05;

/// The input that drives one period of a node: on the wall clock, sleep to the next tick of
/// `rate` and take the newest message; under `use_sim_time`, wait for the next message (the
/// chain is driven by stage_sim's steps). Returns the message, if any, and the lateness of the
/// tick [s] (wall clock only).
pub fn next_input<M: DeserializeOwned + 'static>(
    sh: &Shell,
    sub: &Subscription<M>,
    rate: &mut Rate,
) -> (Option<M>, f64) {
    if !sh.use_sim_time() {
        let late = rate.wait();
        return (take_last(sub), late);
    }
    (wait_for(sh, sub, |_| true, WAIT_S), 0.0)
}

/// Every input since the last call, oldest first, for a node that transforms each sample on
/// its own (sensor fusion): on the wall clock the newest at the tick, as [`next_input`];
/// under `use_sim_time` every waiting message once one has arrived, so that when the chain
/// ran late (stage_sim went on after [`WAIT_S`]) every sample is still passed on, none
/// overwritten by the next.
pub fn next_inputs<M: DeserializeOwned + 'static>(
    sh: &Shell,
    sub: &Subscription<M>,
    rate: &mut Rate,
) -> Vec<M> {
    if !sh.use_sim_time() {
        rate.wait();
        return take_last(sub).into_iter().collect();
    }
    let end = Instant::now() + Duration::from_secs_f64(WAIT_S);
    let mut got = Vec::new();
    loop {
        while let Ok(Some((m, _))) = sub.take() {
            got.push(m);
        }
        let now = Instant::now();
        if !got.is_empty() || now >= end || sh.stopping() {
            return got;
        }
        got.extend(await_one(sub, (end - now).min(Duration::from_millis(10))));
    }
}

/// Wait at most `timeout_s` of wall time for a message on `sub` that `accept` takes; returns
/// the newest accepted one (older or rejected messages are consumed). Returns early, with
/// `None`, when the node is stopping.
pub fn wait_for<M: DeserializeOwned + 'static>(
    sh: &Shell,
    sub: &Subscription<M>,
    accept: impl Fn(&M) -> bool,
    timeout_s: f64,
) -> Option<M> {
    let end = Instant::now() + Duration::from_secs_f64(timeout_s);
    loop {
        let mut got = None;
        while let Ok(Some((m, _))) = sub.take() {
            if accept(&m) {
                got = Some(m);
            }
        }
        if got.is_some() {
            return got;
        }
        let now = Instant::now();
        if now >= end || sh.stopping() {
            return None;
        }
        // Sleep until a sample arrives (ros2-client wakes the future), at most 10 ms at a time
        // so that a stop request is seen promptly.
        if let Some(m) = await_one(sub, (end - now).min(Duration::from_millis(10))) {
            if accept(&m) {
                // Newer samples may already be queued behind it.
                return take_last(sub).filter(&accept).or(Some(m));
            }
        }
    }
}

/// The next message on `sub`, or None after `slice` of wall time (ros2-client wakes the
/// future when one arrives: no polling).
fn await_one<M: DeserializeOwned + 'static>(sub: &Subscription<M>, slice: Duration) -> Option<M> {
    smol::block_on(smol::future::or(
        async { sub.async_take().await.ok().map(|(m, _)| m) },
        async {
            smol::Timer::after(slice).await;
            None
        },
    ))
}

/// A stage_sim loop's bookkeeping, on the wall clock and in lockstep alike: overruns (a tick
/// more than half a period late), lockstep misses (no actuator state within [`WAIT_S`]: the
/// step went on with the last one, which leaves a hole in a recorded bag), and the "running"
/// status on /diagnostics every half second of simulated steps with both and the simulated
/// time.
pub struct SimLoop {
    /// Steps between two reports (half a second at the node's rate).
    report_every: u64,
    /// Wall-clock period of a step [s] (the rate times `real_time_factor`).
    period_s: f64,
    step: u64,
    overruns: u64,
    misses: u64,
}

impl SimLoop {
    /// A loop of `rate_hz` simulated steps a second run at `real_time_factor`.
    pub fn new(rate_hz: f64, real_time_factor: f64) -> Self {
        SimLoop {
            report_every: ((rate_hz / 2.0) as u64).max(1),
            period_s: 1.0 / (rate_hz * real_time_factor),
            step: 0,
            overruns: 0,
            misses: 0,
        }
    }

    /// A lockstep wait's result: counted as a miss when nothing came.
    pub fn waited<M>(&mut self, got: Option<M>) -> Option<M> {
        self.misses += u64::from(got.is_none());
        got
    }

    /// The end of a step: wait for `rate`'s next tick, count an overrun, and report at the
    /// step's `stamp` (simulated time `t` [s]) with the node's own figures `extra`.
    pub fn end_step(
        &mut self,
        sh: &Shell,
        rate: &mut Rate,
        (stamp, t): (f64, f64),
        extra: &[(&str, String)],
    ) {
        if rate.wait() > 0.5 * self.period_s {
            self.overruns += 1;
        }
        if self.step % self.report_every == 0 {
            let mut values = vec![
                ("overruns", self.overruns.to_string()),
                ("lockstep_misses", self.misses.to_string()),
            ];
            values.extend(extra.iter().map(|(k, v)| (*k, v.clone())));
            values.push(("sim_time_s", format!("{t:.3}")));
            sh.diagnose(
                stamp,
                flexstage_msgs::DiagnosticStatus::OK,
                "running",
                &values,
            );
        }
        self.step += 1;
    }
}
