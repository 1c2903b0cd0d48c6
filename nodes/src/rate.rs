//! The fixed-rate loop clock of the node shells (wall clock; under `use_sim_time` the shell's
//! `tick` drives it from /clock instead).

use std::time::{Duration, Instant};

/// A fixed-rate loop clock on the wall clock: `wait()` sleeps to the next tick and returns
/// the overrun of the previous period [s] (0 if on time).
pub struct Rate {
    pub(crate) period: Duration,
    next: Instant,
    start: Instant,
    pub(crate) sim_next: Option<f64>,
}

impl Rate {
    /// Loop at `hz`.
    pub fn new(hz: f64) -> Self {
        let period = Duration::from_secs_f64(1.0 / hz);
        let now = Instant::now();
        Rate {
            period,
            next: now + period,
            start: now,
            sim_next: None,
        }
    }

    /// Seconds since the loop started.
    pub fn elapsed(&self) -> f64 {
        self.start.elapsed().as_secs_f64()
    }

    /// Sleep until the next tick; returns how late this tick was [s].
    pub fn wait(&mut self) -> f64 {
        let now = Instant::now();
        let late = if now > self.next {
            (now - self.next).as_secs_f64()
        } else {
            0.0
        };
        if now < self.next {
            std::thread::sleep(self.next - now);
        }
        self.next += self.period;
        if late > self.period.as_secs_f64() {
            // A whole period or more behind (the CPU was taken): skip the missed ticks instead
            // of running them back to back, which would only repeat stale inputs and make a
            // watchdog count a burst of empty periods in a few microseconds.
            let missed = (late / self.period.as_secs_f64()).floor() as u32;
            self.next += self.period * missed;
        }
        late
    }
}
