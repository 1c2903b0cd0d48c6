//! The wave generator: plays a [`WaveTable`] at the servo rate, scaled by an amplitude and
//! shifted by an offset, stretched by the table rate (each table second lasts `table_rate`
//! servo seconds, as a controller's table-rate divider does), for a number of cycles; and
//! says on which servo tick each trigger point falls. A pure function of the tick index, so
//! a node sampling on its own timer and an in-process loop see the same wave and the same
//! trigger ticks.

use super::table::{TablePoint, WaveTable};
use super::WaveError;

/// What a trigger event marks.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum TriggerKind {
    /// Start of a cycle (cycle 0 = start of the wave).
    CycleStart,
    /// A chosen point of the table, by its index in the trigger list.
    Point(usize),
    /// End of the last cycle.
    End,
}

/// A trigger event.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TriggerEvent {
    /// What it marks.
    pub kind: TriggerKind,
    /// Cycle it belongs to [-].
    pub cycle: u64,
    /// Servo tick on which it fires (the first tick at or after its time) [-].
    pub tick: u64,
}

/// One servo tick of the wave.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveSample {
    /// [x, ẋ, ẍ, x⃛] per component in servo time [unit, unit/s, …].
    pub d: Vec<[f64; 4]>,
    /// Highest analytic derivative.
    pub order: usize,
    /// Triggers firing on this tick, in time order.
    pub events: Vec<TriggerEvent>,
    /// The last cycle has ended (the output holds its end value).
    pub finished: bool,
}

/// A configured generator.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveGenerator {
    table: WaveTable,
    amplitude: f64,
    offset: Vec<f64>,
    table_rate: f64,
    cycles: u64,
    triggers: Vec<f64>,
    rate_hz: f64,
}

impl WaveGenerator {
    /// Play `table` × `amplitude` + `offset` (per component, or empty = 0) at `rate_hz`
    /// [Hz], `table_rate` ≥ 1 servo seconds per table second, `cycles` passes (0 = until
    /// stopped), with trigger points at table times `triggers` [s] (each in [0, period)).
    pub fn new(
        table: WaveTable,
        amplitude: f64,
        offset: Vec<f64>,
        table_rate: f64,
        cycles: u64,
        triggers: Vec<f64>,
        rate_hz: f64,
    ) -> Result<Self, WaveError> {
        let bad = |what: String| Err(WaveError::Generator(what));
        if !(rate_hz.is_finite() && rate_hz > 0.0) {
            return bad(format!("servo rate {rate_hz} Hz must be positive"));
        }
        if !amplitude.is_finite() {
            return bad(format!("amplitude {amplitude} must be finite"));
        }
        if !(table_rate.is_finite() && (1.0..=1e6).contains(&table_rate)) {
            return bad(format!("table_rate {table_rate} must be in [1, 1e6]"));
        }
        let offset = if offset.is_empty() {
            vec![0.0; table.components()]
        } else {
            offset
        };
        if offset.len() != table.components() || offset.iter().any(|o| !o.is_finite()) {
            return bad(format!(
                "offset needs {} finite values, got {:?}",
                table.components(),
                offset
            ));
        }
        let period = table.period_s();
        if let Some(t) = triggers
            .iter()
            .find(|t| !(t.is_finite() && **t >= 0.0 && **t < period))
        {
            return bad(format!(
                "trigger point {t} s must be in [0, {period} s) (the table's period)"
            ));
        }
        if triggers.len() > 1024 {
            return bad(format!("{} trigger points: at most 1024", triggers.len()));
        }
        Ok(WaveGenerator {
            table,
            amplitude,
            offset,
            table_rate,
            cycles,
            triggers,
            rate_hz,
        })
    }

    /// The table.
    pub fn table(&self) -> &WaveTable {
        &self.table
    }

    /// Duration of one cycle in servo time [s].
    pub fn cycle_s(&self) -> f64 {
        self.table.period_s() * self.table_rate
    }

    /// Servo tick of servo time `t` [s]: the first tick at or after it (1e-9 tick of slack
    /// so that a time computed as k/rate lands on k).
    fn tick_of(&self, t: f64) -> u64 {
        (t * self.rate_hz - 1e-9).ceil().max(0.0) as u64
    }

    /// Every trigger event of cycle `c`, in time order.
    fn cycle_events(&self, c: u64) -> Vec<TriggerEvent> {
        let t0 = c as f64 * self.cycle_s();
        let mut v = vec![TriggerEvent {
            kind: TriggerKind::CycleStart,
            cycle: c,
            tick: self.tick_of(t0),
        }];
        let mut pts: Vec<(usize, f64)> = self.triggers.iter().copied().enumerate().collect();
        pts.sort_by(|a, b| a.1.total_cmp(&b.1));
        v.extend(pts.into_iter().map(|(i, tau)| TriggerEvent {
            kind: TriggerKind::Point(i),
            cycle: c,
            tick: self.tick_of(t0 + tau * self.table_rate),
        }));
        v
    }

    /// The wave on servo tick `k` (t = k/rate after the start).
    pub fn sample(&self, k: u64) -> WaveSample {
        let t = k as f64 / self.rate_hz;
        let cycle_s = self.cycle_s();
        let c = (t / cycle_s).floor() as u64;
        let finished = self.cycles > 0 && c >= self.cycles;
        let (cycle, tau) = if finished {
            (self.cycles - 1, self.table.period_s())
        } else {
            (c, (t - c as f64 * cycle_s) / self.table_rate)
        };
        let TablePoint { d, order } = self.table.at(tau);
        let mut events = Vec::new();
        // The tick may fall on events of the previous cycle too (several per tick at a
        // coarse servo rate), so look at both.
        for cc in c.saturating_sub(1)..=c {
            if self.cycles == 0 || cc < self.cycles {
                events.extend(self.cycle_events(cc).into_iter().filter(|e| e.tick == k));
            }
        }
        if self.cycles > 0 && self.tick_of(self.cycles as f64 * cycle_s) == k {
            events.push(TriggerEvent {
                kind: TriggerKind::End,
                cycle: self.cycles - 1,
                tick: k,
            });
        }
        let drift = self.table.drift();
        let scale: Vec<f64> = (0..4)
            .map(|o| self.amplitude / self.table_rate.powi(o))
            .collect();
        let d = d
            .iter()
            .enumerate()
            .map(|(i, p)| {
                let base = self.offset[i] + self.amplitude * drift[i] * cycle as f64;
                [
                    base + scale[0] * p[0],
                    scale[1] * p[1],
                    scale[2] * p[2],
                    scale[3] * p[3],
                ]
            })
            .collect();
        WaveSample {
            d,
            order,
            events,
            finished,
        }
    }
}
