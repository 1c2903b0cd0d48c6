//! The trajectory node's wave generator player: a `core::wave` generator sampled once per
//! node tick (tick k is servo time k / rate_hz after the start, as a controller's wave
//! generator counts servo cycles), its values mapped onto the stage's pose components, its
//! trigger events turned into messages for the `wave_trigger` topic.

use flexstage_core::wave::params::WaveParams;
use flexstage_core::wave::{TriggerEvent, TriggerKind, WaveGenerator};
use flexstage_msgs::{DiagnosticArray, DiagnosticStatus, KeyValue};

use crate::shell::header;

/// A running wave.
#[derive(Debug, Clone)]
pub struct WavePlayer {
    gen: WaveGenerator,
    axes: Vec<usize>,
    k: u64,
}

/// One tick of a running wave.
#[derive(Debug, Clone, PartialEq)]
pub struct WaveTick {
    /// Set-point per task axis [m or rad] (axes the wave does not drive stay 0).
    pub setpoint: Vec<f64>,
    /// Tick index from the start [-].
    pub tick: u64,
    /// Trigger events on this tick.
    pub events: Vec<TriggerEvent>,
    /// The last cycle has ended.
    pub finished: bool,
}

impl WavePlayer {
    /// Start `p`'s wave at `rate_hz` [Hz] on a stage with `dof` task axes.
    pub fn new(p: &WaveParams, rate_hz: f64, dof: usize) -> Result<Self, String> {
        Ok(WavePlayer {
            gen: p.generator(rate_hz, dof).map_err(|e| e.to_string())?,
            axes: p.task_axes(),
            k: 0,
        })
    }

    /// Duration of one pass in servo time [s].
    pub fn cycle_s(&self) -> f64 {
        self.gen.cycle_s()
    }

    /// The next tick.
    pub fn next(&mut self, dof: usize) -> WaveTick {
        let s = self.gen.sample(self.k);
        let mut setpoint = vec![0.0; dof];
        for (c, a) in self.axes.iter().enumerate() {
            if let (Some(v), Some(d)) = (setpoint.get_mut(*a), s.d.get(c)) {
                *v = d[0];
            }
        }
        let tick = WaveTick {
            setpoint,
            tick: self.k,
            events: s.events,
            finished: s.finished,
        };
        self.k += 1;
        tick
    }
}

/// Name of a trigger event's kind as published: `cycle_start`, `point`, `end`.
fn kind_name(k: &TriggerKind) -> (&'static str, String) {
    match k {
        TriggerKind::CycleStart => ("cycle_start", String::new()),
        TriggerKind::Point(i) => ("point", i.to_string()),
        TriggerKind::End => ("end", String::new()),
    }
}

/// The `wave_trigger` message of a tick's events, stamped `t` [s] like the tick's set-point
/// (one status per event: message = kind; values kind, point, cycle, tick).
pub fn trigger_msg(ns: &str, t: f64, frame: &str, events: &[TriggerEvent]) -> DiagnosticArray {
    let kv = |k: &str, v: String| KeyValue {
        key: k.into(),
        value: v,
    };
    DiagnosticArray {
        header: header(t, frame),
        status: events
            .iter()
            .map(|e| {
                let (kind, point) = kind_name(&e.kind);
                DiagnosticStatus {
                    level: DiagnosticStatus::OK,
                    name: format!("{}/wave", ns.trim_end_matches('/')),
                    message: kind.into(),
                    hardware_id: "flexstage-sim".into(),
                    values: vec![
                        kv("kind", kind.into()),
                        kv("point", point),
                        kv("cycle", e.cycle.to_string()),
                        kv("tick", e.tick.to_string()),
                    ],
                }
            })
            .collect(),
    }
}
